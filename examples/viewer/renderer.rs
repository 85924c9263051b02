//! The viewer's engine: a presenting harness, a swapchain, frames in flight, the G-buffer pass,
//! the module (or a peer method) and the lit pass, whose image is blitted into the swapchain
//! image.

use ash::vk;
use glam::Mat4;
use mssao::frame::{FrameConstants, FrameSequence};
use mssao::harness::peers::{self, Peer, PeerFrame, PeerSsao, PeerTimes};
use mssao::harness::raster::{
    self, vulkan_projection, Composite, GBufferPass, GpuMesh, Light, LitPass, DEPTH_FORMAT, NORMAL_FORMAT,
};
use mssao::harness::views::{self, ClipPlanes, View};
use mssao::harness::{Harness, HarnessOptions, SurfaceRequest, ValidationMessage};
use mssao::{gpu, Camera, Config, DeviceContext, ImageAccess, Mssao, OutputValue, PassTiming, Settings};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::error::Error;
use winit::window::Window;

pub const FRAMES_IN_FLIGHT: usize = 2;
const _: () = assert!(FRAMES_IN_FLIGHT <= peers::FRAME_SLOTS, "each frame in flight needs a peer frame slot");

/// Where the AO comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AoMethod {
    /// The module.
    Mssao,
    /// A peer method of the evaluation, at its sample budget.
    Peer(Peer),
}

impl AoMethod {
    /// The method and its budget in words.
    pub fn label(&self) -> String {
        match self {
            AoMethod::Mssao => "MSSAO".to_string(),
            AoMethod::Peer(peer) => format!("{} ({})", peer.name(), peer.config()),
        }
    }
}

/// The GPU times of the latest finished frame that recorded the current AO method.
pub enum AoTimings {
    /// Each module pass.
    Mssao(Vec<PassTiming>),
    /// The peer's raw pass and blur.
    Peer(PeerTimes),
}

/// The lit image as a blit source, and the swapchain image as its destination.
const BLIT_SRC: ImageAccess = ImageAccess {
    stage: vk::PipelineStageFlags2::BLIT,
    access: vk::AccessFlags2::TRANSFER_READ,
    layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
};
const BLIT_DST: ImageAccess = ImageAccess {
    stage: vk::PipelineStageFlags2::BLIT,
    access: vk::AccessFlags2::TRANSFER_WRITE,
    layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
};
/// A freshly acquired swapchain image: the acquire semaphore is waited at the blit stage.
const ACQUIRED: ImageAccess = ImageAccess {
    stage: vk::PipelineStageFlags2::BLIT,
    access: vk::AccessFlags2::NONE,
    layout: vk::ImageLayout::UNDEFINED,
};
/// Handed to the presentation engine (the semaphore signal makes the blit visible to it).
const PRESENT: ImageAccess = ImageAccess {
    stage: vk::PipelineStageFlags2::ALL_COMMANDS,
    access: vk::AccessFlags2::NONE,
    layout: vk::ImageLayout::PRESENT_SRC_KHR,
};

/// What the frames show.
#[derive(Clone, Copy)]
pub struct ViewMode {
    /// Record the AO method and light with its AO (else with accessibility 1 everywhere).
    pub ao: bool,
    /// Show the accessibility alone instead of the lit scene.
    pub ao_only: bool,
    /// Where the AO comes from.
    pub method: AoMethod,
}

/// One frame in flight: its command buffer, the fence of its last submission and the
/// semaphore its swapchain image is acquired with.
struct FrameSlot {
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    image_available: vk::Semaphore,
    /// The AO method its last submission recorded as configured now: its timestamps can be read.
    timed: Option<AoMethod>,
}

struct Swapchain {
    handle: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    extent: vk::Extent2D,
}

/// What the engine draws at the render extent (the swapchain's).
struct Targets {
    gbuffer: GBufferPass,
    lit: LitPass,
    /// Accessibility 1 everywhere: what the lit pass reads while AO is off.
    unoccluded: gpu::GpuImage,
    /// The peer methods, reading the G-buffer's images.
    peers: PeerSsao,
}

impl Targets {
    fn new(h: &Harness, extent: vk::Extent2D) -> Result<Self, mssao::Error> {
        let gbuffer = GBufferPass::new(h, extent, false)?;
        let lit = LitPass::new(h, extent)?;
        // Once per size, outside the frame loop.
        let unoccluded = raster::unoccluded_image(h, extent)?;
        let peers = PeerSsao::new(h, &gbuffer.depth, &gbuffer.normal)?;
        Ok(Self { gbuffer, lit, unoccluded, peers })
    }

    fn destroy(&self, device: &ash::Device) {
        self.gbuffer.destroy(device);
        self.lit.destroy(device);
        self.unoccluded.destroy(device);
        self.peers.destroy(device);
    }
}

/// The viewer's Vulkan side. Destroy it with [`Renderer::finish`] before its window.
pub struct Renderer {
    harness: Harness,
    swapchain_device: ash::khr::swapchain::Device,
    surface_format: vk::SurfaceFormatKHR,
    swapchain: Swapchain,
    /// Signalled by a frame's submission, waited by its present: one per swapchain image, since
    /// only re-acquiring that image proves the previous present no longer waits on it. Grown,
    /// never shrunk, across swapchain recreations (a present may still wait on one).
    render_finished: Vec<vk::Semaphore>,
    slots: Vec<FrameSlot>,
    frame: usize,
    mesh: GpuMesh,
    targets: Targets,
    module: Mssao,
    settings: Settings,
    mode: ViewMode,
    clip: ClipPlanes,
    previous_camera: Option<Camera>,
    timings: Option<AoTimings>,
    swapchain_stale: bool,
}

/// What became of a frame.
pub enum FrameOutcome {
    /// Presented.
    Presented,
    /// Nothing drawn: the window has no area, or the swapchain was out of date (it is rebuilt
    /// before the next frame).
    Skipped,
}

fn vk_error(call: &'static str) -> impl Fn(vk::Result) -> mssao::Error {
    move |result| mssao::Error::Vulkan { call, result }
}

impl Renderer {
    /// Everything for `window`, showing `view` with `settings` (timestamps are turned on).
    pub fn new(window: &Window, view: &View, settings: Settings, validate: bool) -> Result<Self, Box<dyn Error>> {
        let display = window.display_handle()?.as_raw();
        let window_handle = window.window_handle()?.as_raw();
        let request = SurfaceRequest {
            instance_extensions: ash_window::enumerate_required_extensions(display)?,
            create: &|entry, instance| unsafe {
                ash_window::create_surface(entry, instance, display, window_handle, None)
            },
        };
        let harness = Harness::with_surface(HarnessOptions { validation: validate }, request)?;
        println!("device: {}", harness.device_and_cpu());
        let swapchain_device = ash::khr::swapchain::Device::new(&harness.instance, &harness.device);
        let surface_format = choose_surface_format(&harness)?;
        let size = window.inner_size();
        let swapchain = create_swapchain(
            &harness,
            &swapchain_device,
            surface_format,
            vk::Extent2D { width: size.width, height: size.height },
            vk::SwapchainKHR::null(),
        )?;
        let mesh = GpuMesh::new(&harness, &view.mesh)?;
        let targets = Targets::new(&harness, swapchain.extent)?;
        let settings = {
            let mut s = settings;
            s.timestamps = true;
            s
        };
        let ctx = DeviceContext::new(&harness.instance, harness.physical_device, &harness.device);
        // As the README's integration snippet: the G-buffer's formats, read by a fragment shader.
        let module = Mssao::new(&ctx, &{
            let mut c = Config::new(swapchain.extent, DEPTH_FORMAT);
            c.frames_in_flight = FRAMES_IN_FLIGHT as u32;
            c.normal_format = Some(NORMAL_FORMAT);
            c.output_access = ImageAccess::FRAGMENT_SAMPLED;
            c.settings = settings;
            c
        })?;
        let mut slots = Vec::with_capacity(FRAMES_IN_FLIGHT);
        for _ in 0..FRAMES_IN_FLIGHT {
            let cmd = harness.allocate_command_buffer()?;
            let signalled = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
            let fence = unsafe { harness.device.create_fence(&signalled, None) }.map_err(vk_error("vkCreateFence"))?;
            let image_available = unsafe { harness.device.create_semaphore(&Default::default(), None) }
                .map_err(vk_error("vkCreateSemaphore"))?;
            slots.push(FrameSlot { cmd, fence, image_available, timed: None });
        }
        let (lo, hi) = view.mesh.bounds();
        // Eyes at two opposite corners of the bounds: the far plane holds the whole scene from
        // anywhere inside it, and from the starting eye.
        let clip = views::clip_planes((lo, hi), [lo, hi, view.eye], settings.radius);
        let mut renderer = Self {
            harness,
            swapchain_device,
            surface_format,
            swapchain,
            render_finished: Vec::new(),
            slots,
            frame: 0,
            mesh,
            targets,
            module,
            settings,
            mode: ViewMode { ao: true, ao_only: false, method: AoMethod::Mssao },
            clip,
            previous_camera: None,
            timings: None,
            swapchain_stale: false,
        };
        renderer.grow_render_finished()?;
        Ok(renderer)
    }

    /// The render (and swapchain) extent.
    pub fn extent(&self) -> vk::Extent2D {
        self.swapchain.extent
    }

    /// The module's settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// GPU times of the current AO method in the latest finished frame that recorded it.
    pub fn timings(&self) -> Option<&AoTimings> {
        self.timings.as_ref()
    }

    /// The window changed size: rebuild the swapchain before the next frame.
    pub fn window_resized(&mut self) {
        self.swapchain_stale = true;
    }

    /// Shows `mode` from the next frame on.
    pub fn set_mode(&mut self, mode: ViewMode) -> Result<(), mssao::Error> {
        if mode.ao != self.mode.ao || mode.method != self.mode.method {
            // The lit pass rebinds its AO view: no frame in flight may still use the old one.
            self.wait_for_frames()?;
            self.forget_timings();
        }
        self.mode = mode;
        Ok(())
    }

    /// Applies new module settings (a preset) once the frames in flight are done with it.
    pub fn set_settings(&mut self, settings: Settings) -> Result<(), mssao::Error> {
        self.wait_for_frames()?;
        let settings = {
            let mut s = settings;
            s.timestamps = true;
            s
        };
        self.module.set_settings(settings)?;
        self.settings = settings;
        self.forget_timings();
        Ok(())
    }

    fn forget_timings(&mut self) {
        self.timings = None;
        for slot in &mut self.slots {
            slot.timed = None;
        }
    }

    /// Waits for every frame in flight (their fences): resizes and setting changes.
    fn wait_for_frames(&self) -> Result<(), mssao::Error> {
        let fences: Vec<vk::Fence> = self.slots.iter().map(|s| s.fence).collect();
        unsafe { self.harness.device.wait_for_fences(&fences, true, u64::MAX) }.map_err(vk_error("vkWaitForFences"))
    }

    fn grow_render_finished(&mut self) -> Result<(), mssao::Error> {
        while self.render_finished.len() < self.swapchain.images.len() {
            let semaphore = unsafe { self.harness.device.create_semaphore(&Default::default(), None) }
                .map_err(vk_error("vkCreateSemaphore"))?;
            self.render_finished.push(semaphore);
        }
        Ok(())
    }

    /// Rebuilds the swapchain for `window_extent` and, if the extent changed, everything sized
    /// by it (the module through `Mssao::resize`). Returns the old and new extent on a change.
    fn recreate_swapchain(
        &mut self,
        window_extent: vk::Extent2D,
    ) -> Result<Option<(vk::Extent2D, vk::Extent2D)>, mssao::Error> {
        self.wait_for_frames()?;
        let (old_handle, old_extent) = (self.swapchain.handle, self.swapchain.extent);
        self.swapchain =
            create_swapchain(&self.harness, &self.swapchain_device, self.surface_format, window_extent, old_handle)?;
        unsafe { self.swapchain_device.destroy_swapchain(old_handle, None) };
        self.swapchain_stale = false;
        self.grow_render_finished()?;
        let extent = self.swapchain.extent;
        if extent == old_extent {
            return Ok(None);
        }
        self.targets.destroy(&self.harness.device);
        self.targets = Targets::new(&self.harness, extent)?;
        self.module.resize(extent)?;
        self.previous_camera = None;
        self.forget_timings();
        Ok(Some((old_extent, extent)))
    }

    /// Draws and presents one frame seen through `view` (world to eye), first rebuilding the
    /// swapchain if it went stale. `window_extent` is the window's size now; `on_resize` hears
    /// of a swapchain rebuilt at a new extent.
    pub fn draw(
        &mut self,
        view: Mat4,
        window_extent: vk::Extent2D,
        on_resize: impl FnOnce(vk::Extent2D, vk::Extent2D),
    ) -> Result<FrameOutcome, mssao::Error> {
        if window_extent.width == 0 || window_extent.height == 0 {
            return Ok(FrameOutcome::Skipped);
        }
        if self.swapchain_stale {
            if let Some((old, new)) = self.recreate_swapchain(window_extent)? {
                on_resize(old, new);
            }
        }
        let slot_index = self.frame % FRAMES_IN_FLIGHT;
        let device = &self.harness.device;
        let slot = &self.slots[slot_index];
        unsafe { device.wait_for_fences(&[slot.fence], true, u64::MAX) }.map_err(vk_error("vkWaitForFences"))?;
        // The slot's last frame is done: its timestamps are ready without waiting.
        let finished = match slot.timed {
            None => None,
            Some(AoMethod::Mssao) => self.module.timings(slot_index)?.map(AoTimings::Mssao),
            Some(AoMethod::Peer(_)) => self.targets.peers.timings(device, slot_index)?.map(AoTimings::Peer),
        };
        if finished.is_some() {
            self.timings = finished;
        }
        let acquired = unsafe {
            self.swapchain_device.acquire_next_image(
                self.swapchain.handle,
                u64::MAX,
                slot.image_available,
                vk::Fence::null(),
            )
        };
        let image_index = match acquired {
            // Suboptimal still signals the semaphore: draw this frame, rebuild after it.
            Ok((index, suboptimal)) => {
                self.swapchain_stale |= suboptimal;
                index as usize
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.swapchain_stale = true;
                return Ok(FrameOutcome::Skipped);
            }
            Err(result) => return Err(mssao::Error::Vulkan { call: "vkAcquireNextImageKHR", result }),
        };

        let extent = self.swapchain.extent;
        let camera = Camera {
            view,
            projection: vulkan_projection(
                60f32.to_radians(),
                extent.width as f32 / extent.height as f32,
                self.clip.near,
                self.clip.far,
                false,
            ),
        };
        let cmd = slot.cmd;
        unsafe { device.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default()) }
            .map_err(vk_error("vkBeginCommandBuffer"))?;
        let targets = &mut self.targets;
        targets.gbuffer.record(device, cmd, &self.mesh, &camera);
        let inputs = targets.gbuffer.inputs(slot_index, camera, self.previous_camera);
        let (ao, value) = match (self.mode.ao, self.mode.method) {
            (false, _) => (targets.unoccluded.view, OutputValue::Accessibility),
            (true, AoMethod::Mssao) => (self.module.record(cmd, &inputs)?.view, OutputValue::Accessibility),
            (true, AoMethod::Peer(peer)) => {
                let constants = FrameConstants::new(&self.settings, extent, &inputs, FrameSequence::FIRST)?;
                let (depth_access, normal_access) = targets.gbuffer.input_state();
                let frame = PeerFrame {
                    frame_index: slot_index,
                    constants: &constants,
                    peer,
                    depth_access,
                    normal_access,
                    output_access: ImageAccess::FRAGMENT_SAMPLED,
                };
                // The peers write occlusion, as the evaluation compares them: the lit pass turns
                // it into accessibility.
                (targets.peers.record(device, cmd, &frame)?.view, OutputValue::Occlusion)
            }
        };
        if self.mode.ao {
            // The module and the peers alike leave their inputs in compute sampled reads.
            targets.gbuffer.module_recorded();
        }
        let composite = Composite { value, ao_only: self.mode.ao_only };
        let light = Light::SKY.in_eye_space(view);
        targets.lit.record_composite(device, cmd, ao, composite, &mut targets.gbuffer, &light);
        let swap_image = self.swapchain.images[image_index];
        blit_to_swapchain(device, cmd, &targets.lit, swap_image, extent);
        unsafe { device.end_command_buffer(cmd) }.map_err(vk_error("vkEndCommandBuffer"))?;

        let render_finished = self.render_finished[image_index];
        let wait = [vk::SemaphoreSubmitInfo::default().semaphore(slot.image_available).stage_mask(ACQUIRED.stage)];
        let signal = [vk::SemaphoreSubmitInfo::default()
            .semaphore(render_finished)
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&wait)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signal);
        unsafe {
            device.reset_fences(&[slot.fence]).map_err(vk_error("vkResetFences"))?;
            device.queue_submit2(self.harness.queue, &[submit], slot.fence).map_err(vk_error("vkQueueSubmit2"))?;
        }
        self.slots[slot_index].timed = self.mode.ao.then_some(self.mode.method);
        // The module's history is of its last frame: a frame without it is a camera cut.
        self.previous_camera = (self.mode.ao && self.mode.method == AoMethod::Mssao).then_some(camera);
        self.frame += 1;

        let waits = [render_finished];
        let swapchains = [self.swapchain.handle];
        let indices = [image_index as u32];
        let present =
            vk::PresentInfoKHR::default().wait_semaphores(&waits).swapchains(&swapchains).image_indices(&indices);
        match unsafe { self.swapchain_device.queue_present(self.harness.queue, &present) } {
            Ok(suboptimal) => self.swapchain_stale |= suboptimal,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.swapchain_stale = true,
            Err(result) => return Err(mssao::Error::Vulkan { call: "vkQueuePresentKHR", result }),
        }
        Ok(FrameOutcome::Presented)
    }

    /// Waits for the GPU, destroys everything (the swapchain before the harness's surface) and
    /// returns what the validation layer reported over the run.
    pub fn finish(self) -> Vec<ValidationMessage> {
        let device = &self.harness.device;
        unsafe {
            // Shutdown, not the frame loop: the presents must be done with their semaphores too.
            let _ = device.device_wait_idle();
            for slot in &self.slots {
                device.destroy_fence(slot.fence, None);
                device.destroy_semaphore(slot.image_available, None);
                self.harness.free_command_buffer(slot.cmd);
            }
            for &semaphore in &self.render_finished {
                device.destroy_semaphore(semaphore, None);
            }
            self.swapchain_device.destroy_swapchain(self.swapchain.handle, None);
        }
        self.module.destroy();
        self.targets.destroy(device);
        self.mesh.destroy(device);
        self.harness.finish()
    }
}

/// Copies the lit image into the swapchain image and hands that to the presentation engine;
/// the lit image goes back to the colour-attachment state its pass expects.
fn blit_to_swapchain(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    lit: &LitPass,
    swap_image: vk::Image,
    extent: vk::Extent2D,
) {
    let color = vk::ImageAspectFlags::COLOR;
    gpu::cmd_barriers(
        device,
        cmd,
        &[
            gpu::image_barrier(lit.image.image, color, lit.image_access(), BLIT_SRC),
            gpu::image_barrier(swap_image, color, ACQUIRED, BLIT_DST),
        ],
    );
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(color).layer_count(1);
    let corner = vk::Offset3D { x: extent.width as i32, y: extent.height as i32, z: 1 };
    let region = vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner]);
    unsafe {
        device.cmd_blit_image(
            cmd,
            lit.image.image,
            BLIT_SRC.layout,
            swap_image,
            BLIT_DST.layout,
            &[region],
            vk::Filter::NEAREST,
        );
    }
    gpu::cmd_barriers(
        device,
        cmd,
        &[
            gpu::image_barrier(lit.image.image, color, BLIT_SRC, lit.image_access()),
            gpu::image_barrier(swap_image, color, BLIT_DST, PRESENT),
        ],
    );
}

fn surface_of(h: &Harness) -> (&ash::khr::surface::Instance, vk::SurfaceKHR) {
    h.surface().expect("the viewer's harness is made with a surface")
}

/// An 8-bit UNORM format if the surface has one (the lit image is already gamma-encoded, an sRGB
/// target would encode it twice), checked for blits from the lit image.
fn choose_surface_format(h: &Harness) -> Result<vk::SurfaceFormatKHR, Box<dyn Error>> {
    let (surface_instance, surface) = surface_of(h);
    let formats = unsafe { surface_instance.get_physical_device_surface_formats(h.physical_device, surface) }
        .map_err(vk_error("vkGetPhysicalDeviceSurfaceFormatsKHR"))?;
    let unorm = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];
    let chosen = formats
        .iter()
        .find(|f| unorm.contains(&f.format) && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
        .or(formats.first())
        .copied()
        .ok_or("the surface offers no formats")?;
    let features = |format| {
        unsafe { h.instance.get_physical_device_format_properties(h.physical_device, format) }.optimal_tiling_features
    };
    if !features(chosen.format).contains(vk::FormatFeatureFlags::BLIT_DST)
        || !features(mssao::harness::raster::LIT_FORMAT).contains(vk::FormatFeatureFlags::BLIT_SRC)
    {
        return Err(format!("the device cannot blit the lit image into a {:?} swapchain", chosen.format).into());
    }
    Ok(chosen)
}

/// A FIFO swapchain of transfer-destination images at the surface's extent (`window_extent`
/// where the surface leaves it to the swapchain).
fn create_swapchain(
    h: &Harness,
    swapchain_device: &ash::khr::swapchain::Device,
    format: vk::SurfaceFormatKHR,
    window_extent: vk::Extent2D,
    old: vk::SwapchainKHR,
) -> Result<Swapchain, mssao::Error> {
    let (surface_instance, surface) = surface_of(h);
    let caps = unsafe { surface_instance.get_physical_device_surface_capabilities(h.physical_device, surface) }
        .map_err(vk_error("vkGetPhysicalDeviceSurfaceCapabilitiesKHR"))?;
    if !caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST) {
        return Err(mssao::Error::MissingFeature("swapchain images usable as transfer destinations (the blit)"));
    }
    let extent = if caps.current_extent.width != u32::MAX {
        caps.current_extent
    } else {
        vk::Extent2D {
            width: window_extent.width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
            height: window_extent.height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
        }
    };
    let mut image_count = caps.min_image_count + 1;
    if caps.max_image_count > 0 {
        image_count = image_count.min(caps.max_image_count);
    }
    let composite_alpha = [
        vk::CompositeAlphaFlagsKHR::OPAQUE,
        vk::CompositeAlphaFlagsKHR::INHERIT,
        vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
        vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
    ]
    .into_iter()
    .find(|&a| caps.supported_composite_alpha.contains(a))
    .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
    let info = vk::SwapchainCreateInfoKHR::default()
        .surface(surface)
        .min_image_count(image_count)
        .image_format(format.format)
        .image_color_space(format.color_space)
        .image_extent(extent)
        .image_array_layers(1)
        .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
        .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
        .pre_transform(caps.current_transform)
        .composite_alpha(composite_alpha)
        .present_mode(vk::PresentModeKHR::FIFO)
        .clipped(true)
        .old_swapchain(old);
    let handle = unsafe { swapchain_device.create_swapchain(&info, None) }.map_err(vk_error("vkCreateSwapchainKHR"))?;
    match unsafe { swapchain_device.get_swapchain_images(handle) } {
        Ok(images) => Ok(Swapchain { handle, images, extent }),
        Err(result) => {
            unsafe { swapchain_device.destroy_swapchain(handle, None) };
            Err(mssao::Error::Vulkan { call: "vkGetSwapchainImagesKHR", result })
        }
    }
}
