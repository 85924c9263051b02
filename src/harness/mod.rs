//! A headless Vulkan context that plays the engine in tests, examples and benchmarks.
//!
//! This is not the engine-facing API ([`crate::Mssao`] takes the engine's own device); it is the
//! smallest engine we need to drive the module: an instance with `VK_EXT_debug_utils`, the
//! Khronos validation layer with synchronization validation, a messenger that records every
//! warning and error, one queue, and helpers for one-shot submission, upload and readback.
//!
//! The validation gate: [`Harness::finish`] destroys the device while the messenger still
//! listens (so leaked objects are reported) and returns every message recorded.

pub mod atrium;
pub mod floor;
pub mod gbuffer;
pub mod ground_truth;
pub mod metrics;
pub mod output;
pub mod peers;
pub mod raster;
pub mod scene;
pub mod synthetic;
pub mod views;

pub use gbuffer::TestEngine;

use crate::gpu::{self, GpuImage, ImageAccess};
use ash::vk;
use std::ffi::{c_char, c_void, CStr};
use std::sync::{Arc, Mutex};

/// Why a harness could not be made.
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    /// No Vulkan loader could be opened.
    #[error("no Vulkan loader: {0} (install libvulkan1 and a driver, e.g. mesa-vulkan-drivers)")]
    NoLoader(String),
    /// No physical device, or none matching `MSSAO_DEVICE`.
    #[error("no Vulkan device{0}")]
    NoDevice(String),
    /// Validation was asked for but the layer is not installed.
    #[error("VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)")]
    NoValidationLayer,
    /// A Vulkan call failed.
    #[error(transparent)]
    Vk(#[from] crate::Error),
}

/// One message from the validation layer (or the loader/driver) at warning or error severity.
#[derive(Clone, Debug)]
pub struct ValidationMessage {
    /// Warning or error.
    pub severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    /// The message id name (a VUID or a SYNC-HAZARD name).
    pub id: String,
    /// The full text.
    pub text: String,
}

impl std::fmt::Display for ValidationMessage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[{:?}] {}: {}", self.severity, self.id, self.text)
    }
}

type MessageLog = Mutex<Vec<ValidationMessage>>;

/// Options of [`Harness::new`].
#[derive(Clone, Copy, Debug)]
pub struct HarnessOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` with synchronization validation. Tests keep this on;
    /// benchmarks turn it off, since the layer costs far more time than the work it checks.
    pub validation: bool,
}

impl Default for HarnessOptions {
    fn default() -> Self {
        Self { validation: true }
    }
}

/// What [`Harness::with_surface`] needs to present to a window.
pub struct SurfaceRequest<'a> {
    /// Instance extensions the surface needs (`ash_window::enumerate_required_extensions`).
    pub instance_extensions: &'a [*const c_char],
    /// Makes the surface once the instance exists (`ash_window::create_surface`).
    pub create: &'a dyn Fn(&ash::Entry, &ash::Instance) -> Result<vk::SurfaceKHR, vk::Result>,
}

/// The surface of a presenting harness with its instance-level functions.
type Surface = (ash::khr::surface::Instance, vk::SurfaceKHR);

/// The headless engine stand-in. See the module docs.
pub struct Harness {
    _entry: ash::Entry,
    /// The instance.
    pub instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    messages: Arc<MessageLog>,
    /// The chosen physical device.
    pub physical_device: vk::PhysicalDevice,
    /// Its properties (name, limits, timestamp period).
    pub properties: vk::PhysicalDeviceProperties,
    /// Its memory types.
    pub memory_properties: vk::PhysicalDeviceMemoryProperties,
    /// The logical device, with Vulkan 1.3 synchronization2 and dynamic rendering enabled.
    pub device: ash::Device,
    /// The one graphics + compute queue.
    pub queue: vk::Queue,
    /// Its family.
    pub queue_family: u32,
    command_pool: vk::CommandPool,
    surface: Option<Surface>,
}

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

unsafe extern "system" fn record_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    let log = &*(user as *const MessageLog);
    let data = &*data;
    let text = |p: *const std::ffi::c_char| {
        if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    let message = ValidationMessage { severity, id: text(data.p_message_id_name), text: text(data.p_message) };
    log::warn!("vulkan: {message}");
    if let Ok(mut log) = log.lock() {
        log.push(message);
    }
    vk::FALSE
}

impl Harness {
    /// Opens the loader, makes the instance (with validation as asked), picks a device by
    /// preference (discrete, integrated, virtual, CPU; `MSSAO_DEVICE=<index or name part>`
    /// forces one) and makes the logical device. Logs which driver it picked.
    pub fn new(options: HarnessOptions) -> Result<Self, HarnessError> {
        Self::build(options, None, &[])
    }

    /// As [`Harness::new`] with validation and the layer's further checks `extra` beside
    /// synchronization validation (GPU-assisted validation, best practices): for the one test
    /// of each, since they slow every call or report the harness's own habits.
    pub fn with_checks(extra: &[vk::ValidationFeatureEnableEXT]) -> Result<Self, HarnessError> {
        Self::build(HarnessOptions { validation: true }, None, extra)
    }

    /// As [`Harness::new`], for presenting to a window: enables the request's instance
    /// extensions, makes the surface right after the instance, picks a queue family that can
    /// present to it and enables `VK_KHR_swapchain`. The harness owns the surface and destroys
    /// it after the device; swapchains made from it must be destroyed before [`Harness::finish`].
    pub fn with_surface(options: HarnessOptions, request: SurfaceRequest<'_>) -> Result<Self, HarnessError> {
        Self::build(options, Some(request), &[])
    }

    fn build(
        options: HarnessOptions,
        surface_request: Option<SurfaceRequest<'_>>,
        extra_checks: &[vk::ValidationFeatureEnableEXT],
    ) -> Result<Self, HarnessError> {
        let entry = unsafe { ash::Entry::load() }.map_err(|e| HarnessError::NoLoader(e.to_string()))?;
        if options.validation {
            let layers = unsafe { entry.enumerate_instance_layer_properties() }
                .map_err(|result| crate::Error::Vulkan { call: "vkEnumerateInstanceLayerProperties", result })?;
            let found = layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
            if !found {
                return Err(HarnessError::NoValidationLayer);
            }
        }
        let messages: Arc<MessageLog> = Arc::new(Mutex::new(Vec::new()));
        let app = vk::ApplicationInfo::default().application_name(c"mssao-harness").api_version(vk::API_VERSION_1_3);
        let layer_names = [VALIDATION_LAYER.as_ptr()];
        let extension_names = [ash::ext::debug_utils::NAME.as_ptr()];
        // Submit-time synchronization checks come from VK_LAYER_ENABLES (.cargo/config.toml):
        // this layer version does not take them here.
        let enabled_features: Vec<_> =
            [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION].iter().chain(extra_checks).copied().collect();
        let mut validation_features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);
        let messenger_info = || {
            vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(record_message))
                .user_data(Arc::as_ptr(&messages) as *mut c_void)
        };
        let surface_extensions = surface_request.as_ref().map_or(&[][..], |r| r.instance_extensions);
        let extension_names: Vec<_> = extension_names.iter().chain(surface_extensions).copied().collect();
        // Chained into the instance info, it also hears vkCreateInstance/vkDestroyInstance.
        let mut instance_messenger_info = messenger_info();
        let mut instance_info =
            vk::InstanceCreateInfo::default().application_info(&app).enabled_extension_names(&extension_names);
        if options.validation {
            instance_info = instance_info
                .enabled_layer_names(&layer_names)
                .push_next(&mut validation_features)
                .push_next(&mut instance_messenger_info);
        }
        let instance = unsafe { entry.create_instance(&instance_info, None) }
            .map_err(|result| crate::Error::Vulkan { call: "vkCreateInstance", result })?;
        let debug = if options.validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            match unsafe { loader.create_debug_utils_messenger(&messenger_info(), None) } {
                Ok(m) => Some((loader, m)),
                Err(result) => {
                    unsafe { instance.destroy_instance(None) };
                    return Err(crate::Error::Vulkan { call: "vkCreateDebugUtilsMessengerEXT", result }.into());
                }
            }
        } else {
            None
        };
        // From here on, a failure must tear down what exists: build the rest in a helper.
        let mut partial = PartialHarness { instance: Some(instance), debug, surface: None };
        if let Some(request) = &surface_request {
            let loader = ash::khr::surface::Instance::new(&entry, partial.instance());
            let surface = (request.create)(&entry, partial.instance())
                .map_err(|result| crate::Error::Vulkan { call: "vkCreate*SurfaceKHR", result })?;
            partial.surface = Some((loader, surface));
        }
        let (physical_device, queue_family) = pick_device(partial.instance(), partial.surface.as_ref())?;
        let instance = partial.instance();
        let properties = unsafe { instance.get_physical_device_properties(physical_device) };
        let memory_properties = unsafe { instance.get_physical_device_memory_properties(physical_device) };
        log::info!(
            "harness: using {} ({:?}, driver version {:#x})",
            properties.device_name_as_c_str().unwrap_or(c"?").to_string_lossy(),
            properties.device_type,
            properties.driver_version
        );
        let priorities = [1.0];
        let queue_infos =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        let mut features13 =
            vk::PhysicalDeviceVulkan13Features::default().synchronization2(true).dynamic_rendering(true);
        let mut features12 = vk::PhysicalDeviceVulkan12Features::default().host_query_reset(true);
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .push_next(&mut features13)
            .push_next(&mut features12);
        let swapchain_extension = [ash::khr::swapchain::NAME.as_ptr()];
        let device_extensions: &[_] = if surface_request.is_some() { &swapchain_extension } else { &[] };
        let device_info = device_info.enabled_extension_names(device_extensions);
        let device = unsafe { instance.create_device(physical_device, &device_info, None) }
            .map_err(|result| crate::Error::Vulkan { call: "vkCreateDevice", result })?;
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let command_pool = match unsafe { device.create_command_pool(&pool_info, None) } {
            Ok(p) => p,
            Err(result) => {
                unsafe { device.destroy_device(None) };
                return Err(crate::Error::Vulkan { call: "vkCreateCommandPool", result }.into());
            }
        };
        let (instance, debug, surface) = partial.take();
        Ok(Self {
            _entry: entry,
            instance,
            debug,
            messages,
            physical_device,
            properties,
            memory_properties,
            device,
            queue,
            queue_family,
            command_pool,
            surface,
        })
    }

    /// The device's name as the driver gives it.
    pub fn device_name(&self) -> String {
        self.properties.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned()
    }

    /// The device's name and, for a CPU driver (lavapipe), the CPU it runs on: a CPU driver's
    /// relative costs follow the CPU, so a timing names both.
    pub fn device_and_cpu(&self) -> String {
        if self.properties.device_type == vk::PhysicalDeviceType::CPU {
            format!("{} on {}", self.device_name(), cpu_model())
        } else {
            self.device_name()
        }
    }

    /// The window surface of [`Harness::with_surface`], with the functions to query it.
    pub fn surface(&self) -> Option<(&ash::khr::surface::Instance, vk::SurfaceKHR)> {
        self.surface.as_ref().map(|(loader, surface)| (loader, *surface))
    }

    /// Messages recorded so far (warnings and errors).
    pub fn messages(&self) -> Vec<ValidationMessage> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    /// Allocates a primary command buffer from the harness's pool.
    pub fn allocate_command_buffer(&self) -> Result<vk::CommandBuffer, crate::Error> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        unsafe { self.device.allocate_command_buffers(&info) }
            .map(|b| b[0])
            .map_err(|result| crate::Error::Vulkan { call: "vkAllocateCommandBuffers", result })
    }

    /// Frees a command buffer from [`Harness::allocate_command_buffer`].
    pub fn free_command_buffer(&self, cmd: vk::CommandBuffer) {
        unsafe { self.device.free_command_buffers(self.command_pool, &[cmd]) };
    }

    /// Records `record` into a fresh command buffer, submits it and waits for it to finish.
    pub fn one_shot<R>(&self, record: impl FnOnce(vk::CommandBuffer) -> R) -> Result<R, crate::Error> {
        let cmd = self.allocate_command_buffer()?;
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            unsafe { self.device.begin_command_buffer(cmd, &begin) }
                .map_err(|result| crate::Error::Vulkan { call: "vkBeginCommandBuffer", result })?;
            let value = record(cmd);
            unsafe { self.device.end_command_buffer(cmd) }
                .map_err(|result| crate::Error::Vulkan { call: "vkEndCommandBuffer", result })?;
            self.submit_and_wait(cmd)?;
            Ok(value)
        })();
        self.free_command_buffer(cmd);
        result
    }

    /// Submits a recorded command buffer and waits on a fence for it.
    pub fn submit_and_wait(&self, cmd: vk::CommandBuffer) -> Result<(), crate::Error> {
        let fence = unsafe { self.device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .map_err(|result| crate::Error::Vulkan { call: "vkCreateFence", result })?;
        let cmds = [cmd];
        let submit = vk::SubmitInfo::default().command_buffers(&cmds);
        let result = unsafe {
            self.device
                .queue_submit(self.queue, &[submit], fence)
                .map_err(|result| crate::Error::Vulkan { call: "vkQueueSubmit", result })
                .and_then(|()| {
                    self.device
                        .wait_for_fences(&[fence], true, u64::MAX)
                        .map_err(|result| crate::Error::Vulkan { call: "vkWaitForFences", result })
                })
        };
        unsafe { self.device.destroy_fence(fence, None) };
        result
    }

    /// A device-local 2D image with a view.
    pub fn create_image(
        &self,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
    ) -> Result<GpuImage, crate::Error> {
        GpuImage::new(&self.device, &self.memory_properties, format, extent, usage)
    }

    /// Copies `bytes` (tightly packed texels) into `image` and leaves it in `to`.
    pub fn upload_image(&self, image: &GpuImage, bytes: &[u8], to: ImageAccess) -> Result<(), crate::Error> {
        let staging = HostBuffer::new(self, bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC)?;
        staging.write(&self.device, bytes);
        let aspect = gpu::aspect_of(image.format);
        let result = self.one_shot(|cmd| unsafe {
            gpu::cmd_barriers(
                &self.device,
                cmd,
                &[gpu::image_barrier(image.image, aspect, ImageAccess::UNDEFINED, ImageAccess::TRANSFER_DST)],
            );
            self.device.cmd_copy_buffer_to_image(
                cmd,
                staging.buffer,
                image.image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[copy_region(image, aspect)],
            );
            gpu::cmd_barriers(
                &self.device,
                cmd,
                &[gpu::image_barrier(image.image, aspect, ImageAccess::TRANSFER_DST, to)],
            );
        });
        staging.destroy(&self.device);
        result
    }

    /// Reads `image` back (tightly packed texels, `texel_bytes` each); it is in `current` before
    /// and is left in `current` after.
    pub fn read_image(
        &self,
        image: &GpuImage,
        texel_bytes: usize,
        current: ImageAccess,
    ) -> Result<Vec<u8>, crate::Error> {
        let size = image.extent.width as usize * image.extent.height as usize * texel_bytes;
        let staging = HostBuffer::new(self, size as u64, vk::BufferUsageFlags::TRANSFER_DST)?;
        let aspect = gpu::aspect_of(image.format);
        let result = self.one_shot(|cmd| unsafe {
            gpu::cmd_barriers(
                &self.device,
                cmd,
                &[gpu::image_barrier(image.image, aspect, current, ImageAccess::TRANSFER_SRC)],
            );
            self.device.cmd_copy_image_to_buffer(
                cmd,
                image.image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                staging.buffer,
                &[copy_region(image, aspect)],
            );
            gpu::cmd_barriers(
                &self.device,
                cmd,
                &[gpu::image_barrier(image.image, aspect, ImageAccess::TRANSFER_SRC, current)],
            );
            let to_host = vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                .dst_access_mask(vk::AccessFlags2::HOST_READ);
            self.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().memory_barriers(std::slice::from_ref(&to_host)),
            );
        });
        let bytes = staging.read(&self.device, size);
        staging.destroy(&self.device);
        result.map(|()| bytes)
    }

    /// Milliseconds between timestamps 0 and 1 of `queries`, waiting for them (the caller has
    /// submitted and waited for the work anyway).
    pub fn elapsed_ms(&self, queries: vk::QueryPool) -> Result<f64, crate::Error> {
        Ok(self.intervals_ms(queries, 2)?[0])
    }

    /// Milliseconds between consecutive timestamps among the first `count` of `queries`,
    /// waiting for them.
    pub fn intervals_ms(&self, queries: vk::QueryPool, count: usize) -> Result<Vec<f64>, crate::Error> {
        let mut stamps = vec![0u64; count];
        let flags = vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT;
        unsafe { self.device.get_query_pool_results(queries, 0, &mut stamps, flags) }
            .map_err(|result| crate::Error::Vulkan { call: "vkGetQueryPoolResults", result })?;
        let period = f64::from(self.properties.limits.timestamp_period) * 1e-6;
        Ok(stamps.windows(2).map(|w| w[1].wrapping_sub(w[0]) as f64 * period).collect())
    }

    /// Destroys the device while the messenger still listens, then returns every message
    /// recorded over the harness's life: the validation gate. Empty means clean.
    pub fn finish(mut self) -> Vec<ValidationMessage> {
        self.destroy();
        self.messages()
    }

    fn destroy(&mut self) {
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
            self.device.destroy_device(None);
            if let Some((loader, surface)) = self.surface.take() {
                loader.destroy_surface(surface, None);
            }
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
        self.command_pool = vk::CommandPool::null();
    }
}

impl Drop for Harness {
    fn drop(&mut self) {
        if self.command_pool != vk::CommandPool::null() {
            self.destroy();
        }
    }
}

/// Owns the instance (and messenger and surface) until the harness is complete, destroying
/// them if construction fails half-way.
struct PartialHarness {
    instance: Option<ash::Instance>,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    surface: Option<Surface>,
}

impl PartialHarness {
    fn instance(&self) -> &ash::Instance {
        self.instance.as_ref().expect("instance present until taken")
    }
    fn take(
        &mut self,
    ) -> (ash::Instance, Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>, Option<Surface>) {
        (self.instance.take().expect("taken once"), self.debug.take(), self.surface.take())
    }
}

impl Drop for PartialHarness {
    fn drop(&mut self) {
        if let Some(instance) = self.instance.take() {
            unsafe {
                if let Some((loader, surface)) = self.surface.take() {
                    loader.destroy_surface(surface, None);
                }
                if let Some((loader, messenger)) = self.debug.take() {
                    loader.destroy_debug_utils_messenger(messenger, None);
                }
                instance.destroy_instance(None);
            }
        }
    }
}

/// The preferred device and its graphics + compute family (that can present to `surface`, if
/// given).
fn pick_device(instance: &ash::Instance, surface: Option<&Surface>) -> Result<(vk::PhysicalDevice, u32), HarnessError> {
    let devices = unsafe { instance.enumerate_physical_devices() }
        .map_err(|result| crate::Error::Vulkan { call: "vkEnumeratePhysicalDevices", result })?;
    let mut candidates = Vec::new();
    for (index, &pd) in devices.iter().enumerate() {
        let props = unsafe { instance.get_physical_device_properties(pd) };
        if props.api_version < vk::API_VERSION_1_3 {
            continue;
        }
        let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let presents = |family: usize| {
            surface.map_or(true, |(loader, surface)| {
                unsafe { loader.get_physical_device_surface_support(pd, family as u32, *surface) }.unwrap_or(false)
            })
        };
        let Some(family) = families.iter().enumerate().position(|(i, f)| {
            f.queue_flags.contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
                && f.timestamp_valid_bits > 0
                && presents(i)
        }) else {
            continue;
        };
        let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        let rank = match props.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 0,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 3,
            _ => 4,
        };
        candidates.push((rank, index, name, pd, family as u32));
    }
    if let Ok(wanted) = std::env::var("MSSAO_DEVICE") {
        let wanted_lower = wanted.to_lowercase();
        return candidates
            .into_iter()
            .find(|(_, index, name, ..)| {
                wanted.parse::<usize>() == Ok(*index) || name.to_lowercase().contains(&wanted_lower)
            })
            .map(|(.., pd, family)| (pd, family))
            .ok_or_else(|| HarnessError::NoDevice(format!(" matching MSSAO_DEVICE={wanted}")));
    }
    candidates.sort_by_key(|c| (c.0, c.1));
    candidates.into_iter().next().map(|(.., pd, family)| (pd, family)).ok_or_else(|| {
        let presenting = if surface.is_some() { " that can present to the window" } else { "" };
        HarnessError::NoDevice(format!(" with Vulkan 1.3 and a graphics+compute queue{presenting}"))
    })
}

fn copy_region(image: &GpuImage, aspect: vk::ImageAspectFlags) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: aspect,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D { width: image.extent.width, height: image.extent.height, depth: 1 },
    }
}

/// A host-visible, coherent buffer for staging.
pub struct HostBuffer {
    /// The buffer.
    pub buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    size: u64,
}

impl HostBuffer {
    /// A host-visible coherent buffer of `size` bytes.
    pub fn new(harness: &Harness, size: u64, usage: vk::BufferUsageFlags) -> Result<Self, crate::Error> {
        let device = &harness.device;
        let info = vk::BufferCreateInfo::default().size(size.max(4)).usage(usage);
        let buffer = unsafe { device.create_buffer(&info, None) }
            .map_err(|result| crate::Error::Vulkan { call: "vkCreateBuffer", result })?;
        let req = unsafe { device.get_buffer_memory_requirements(buffer) };
        let flags = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        let Some(type_index) = gpu::memory_type(&harness.memory_properties, req.memory_type_bits, flags) else {
            unsafe { device.destroy_buffer(buffer, None) };
            return Err(crate::Error::MissingFeature("a host-visible coherent memory type"));
        };
        let alloc = vk::MemoryAllocateInfo::default().allocation_size(req.size).memory_type_index(type_index);
        let memory = unsafe { device.allocate_memory(&alloc, None) }.map_err(|result| {
            unsafe { device.destroy_buffer(buffer, None) };
            crate::Error::Vulkan { call: "vkAllocateMemory", result }
        })?;
        if let Err(result) = unsafe { device.bind_buffer_memory(buffer, memory, 0) } {
            unsafe {
                device.destroy_buffer(buffer, None);
                device.free_memory(memory, None);
            }
            return Err(crate::Error::Vulkan { call: "vkBindBufferMemory", result });
        }
        Ok(Self { buffer, memory, size })
    }

    /// Copies `bytes` to the start of the buffer.
    pub fn write(&self, device: &ash::Device, bytes: &[u8]) {
        assert!(bytes.len() as u64 <= self.size);
        unsafe {
            let ptr =
                device.map_memory(self.memory, 0, self.size, vk::MemoryMapFlags::empty()).expect("map host buffer");
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), ptr.cast::<u8>(), bytes.len());
            device.unmap_memory(self.memory);
        }
    }

    /// Copies the first `len` bytes out.
    pub fn read(&self, device: &ash::Device, len: usize) -> Vec<u8> {
        assert!(len as u64 <= self.size);
        let mut out = vec![0u8; len];
        unsafe {
            let ptr =
                device.map_memory(self.memory, 0, self.size, vk::MemoryMapFlags::empty()).expect("map host buffer");
            std::ptr::copy_nonoverlapping(ptr.cast::<u8>(), out.as_mut_ptr(), len);
            device.unmap_memory(self.memory);
        }
        out
    }

    /// Destroys buffer and memory.
    pub fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_buffer(self.buffer, None);
            device.free_memory(self.memory, None);
        }
    }
}

/// The host CPU's model name (`lscpu`'s "Model name", from /proc/cpuinfo) with its family and
/// model numbers, which tell apart CPUs whose VMs all report "AMD EPYC"; "unknown CPU" without
/// a model name.
pub fn cpu_model() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    // The first processor's "key : value" fields, keys trimmed ("model" and "model name" differ).
    let field = |key: &str| {
        info.lines().filter_map(|l| l.split_once(':')).find(|(k, _)| k.trim() == key).map(|(_, v)| v.trim().to_owned())
    };
    match (field("model name"), field("cpu family"), field("model")) {
        (Some(name), Some(family), Some(model)) => format!("{name} (family {family}, model {model})"),
        (Some(name), _, _) => name,
        (None, _, _) => "unknown CPU".to_owned(),
    }
}
