//! mssao used from outside the crate, as the README's "Using it from your crate" shows: its own
//! Vulkan 1.3 device under the validation layer (any message fails the run), its own G-buffer
//! from a graphics pass (D16_UNORM reverse-Z depth, world-space normals in
//! A2B10G10R10_UNORM_PACK32: neither is the harness's format), three frames in flight, the
//! module recorded after the G-buffer pass, and a fragment pass that samples the AO into a
//! colour image, with the module's objects named through VK_EXT_debug_utils. After a few frames it reads that image back and checks that the AO is neither
//! all open nor all occluded. Exits non-zero on any failure.

use ash::vk;
use mssao::glam::{Mat4, Vec3};
use mssao::{Camera, Config, DepthConvention, DeviceContext, FrameInputs, ImageAccess, InputImage, Mssao};
use mssao::{NormalSpace, Preset, Settings};
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};

const EXTENT: vk::Extent2D = vk::Extent2D { width: 160, height: 120 };
const FRAMES_IN_FLIGHT: usize = 3;
const FRAMES: usize = 8;
const DEPTH_FORMAT: vk::Format = vk::Format::D16_UNORM;
const NORMAL_FORMAT: vk::Format = vk::Format::A2B10G10R10_UNORM_PACK32;
const COLOUR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Validation messages seen; any fails the run.
static MESSAGES: AtomicUsize = AtomicUsize::new(0);

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    let text =
        if (*data).p_message.is_null() { "".into() } else { CStr::from_ptr((*data).p_message).to_string_lossy() };
    eprintln!("client: validation [{severity:?}] {text}");
    MESSAGES.fetch_add(1, Ordering::SeqCst);
    vk::FALSE
}

fn main() {
    // Submit-time synchronization checks: the layer of Vulkan SDK 1.3.239 reads them only from
    // its settings, so set them before the layer loads (no other thread runs yet).
    if std::env::var_os("VK_LAYER_ENABLES").is_none() {
        std::env::set_var("VK_LAYER_ENABLES", "VALIDATION_CHECK_ENABLE_SYNCHRONIZATION_VALIDATION_QUEUE_SUBMIT");
    }
    match run() {
        Ok(summary) if MESSAGES.load(Ordering::SeqCst) == 0 => println!("client: ok ({summary})"),
        Ok(_) => {
            eprintln!("client: FAILED: {} validation message(s)", MESSAGES.load(Ordering::SeqCst));
            std::process::exit(1);
        }
        Err(e) => {
            eprintln!("client: FAILED: {e}");
            std::process::exit(1);
        }
    }
}

/// An image with its own memory and view.
struct Image {
    image: vk::Image,
    memory: vk::DeviceMemory,
    view: vk::ImageView,
}

impl Image {
    fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_image_view(self.view, None);
            device.destroy_image(self.image, None);
            device.free_memory(self.memory, None);
        }
    }
}

struct Gpu {
    instance: ash::Instance,
    physical_device: vk::PhysicalDevice,
    memory: vk::PhysicalDeviceMemoryProperties,
    device: ash::Device,
}

impl Gpu {
    fn memory_type(&self, bits: u32, flags: vk::MemoryPropertyFlags) -> Res<u32> {
        (0..self.memory.memory_type_count)
            .find(|&i| bits & (1 << i) != 0 && self.memory.memory_types[i as usize].property_flags.contains(flags))
            .ok_or_else(|| "no suitable memory type".into())
    }

    fn image(&self, format: vk::Format, usage: vk::ImageUsageFlags, aspect: vk::ImageAspectFlags) -> Res<Image> {
        let d = &self.device;
        unsafe {
            let image = d.create_image(
                &vk::ImageCreateInfo::default()
                    .image_type(vk::ImageType::TYPE_2D)
                    .format(format)
                    .extent(EXTENT.into())
                    .mip_levels(1)
                    .array_layers(1)
                    .samples(vk::SampleCountFlags::TYPE_1)
                    .usage(usage),
                None,
            )?;
            let req = d.get_image_memory_requirements(image);
            let memory = d.allocate_memory(
                &vk::MemoryAllocateInfo::default()
                    .allocation_size(req.size)
                    .memory_type_index(self.memory_type(req.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL)?),
                None,
            )?;
            d.bind_image_memory(image, memory, 0)?;
            let view = d.create_image_view(
                &vk::ImageViewCreateInfo::default()
                    .image(image)
                    .view_type(vk::ImageViewType::TYPE_2D)
                    .format(format)
                    .subresource_range(range(aspect)),
                None,
            )?;
            Ok(Image { image, memory, view })
        }
    }

    fn shader(&self, spirv: &[u8]) -> Res<vk::ShaderModule> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))?;
        Ok(unsafe { self.device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)? })
    }

    /// A graphics pipeline for dynamic rendering, culling off, static viewport over EXTENT.
    fn pipeline(
        &self,
        layout: vk::PipelineLayout,
        vert: &[u8],
        frag: &[u8],
        colour: vk::Format,
        depth: Option<vk::Format>,
    ) -> Res<vk::Pipeline> {
        let d = &self.device;
        let (vert, frag) = (self.shader(vert)?, self.shader(frag)?);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vert).name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag)
                .name(c"main"),
        ];
        let viewports = [vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: EXTENT.width as f32,
            height: EXTENT.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        }];
        let scissors = [vk::Rect2D { offset: vk::Offset2D::default(), extent: EXTENT }];
        let blend = [vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA)];
        let colours = [colour];
        let mut rendering = vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&colours);
        if let Some(depth) = depth {
            rendering = rendering.depth_attachment_format(depth);
        }
        // Reverse-Z: near is 1, so nearer passes GREATER; the depth image is cleared to 0 (far).
        let depth_state = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(depth.is_some())
            .depth_write_enable(depth.is_some())
            .depth_compare_op(vk::CompareOp::GREATER);
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
        let assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewports(&viewports).scissors(&scissors);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth_state)
            .color_blend_state(&blend)
            .layout(layout)
            .push_next(&mut rendering);
        let pipeline = unsafe { d.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
        unsafe {
            d.destroy_shader_module(vert, None);
            d.destroy_shader_module(frag, None);
        }
        Ok(pipeline.map_err(|(_, e)| e)?[0])
    }
}

fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(aspect).level_count(1).layer_count(1)
}

/// One image barrier from `from` to `to`.
fn barrier(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    from: ImageAccess,
    to: ImageAccess,
) {
    let barriers = [vk::ImageMemoryBarrier2::default()
        .src_stage_mask(from.stage)
        .src_access_mask(from.access)
        .old_layout(from.layout)
        .dst_stage_mask(to.stage)
        .dst_access_mask(to.access)
        .new_layout(to.layout)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range(aspect))];
    unsafe { device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&barriers)) };
}

/// The state of an image that was last `last` and is now rewritten from scratch: wait for those
/// stages, discard its contents.
fn rewrite_after(last: ImageAccess) -> ImageAccess {
    ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..last }
}

fn camera(frame: usize) -> Camera {
    let angle = 0.6 + frame as f32 * 0.03;
    let eye = Vec3::new(5.0 * angle.sin(), 3.0, 5.0 * angle.cos());
    let mut projection =
        Mat4::perspective_infinite_reverse_rh(60f32.to_radians(), EXTENT.width as f32 / EXTENT.height as f32, 0.1);
    projection.y_axis.y = -projection.y_axis.y; // Vulkan's y points down
    Camera { view: Mat4::look_at_rh(eye, Vec3::new(0.0, 0.5, 0.0), Vec3::Y), projection }
}

fn run() -> Res<String> {
    let entry = unsafe { ash::Entry::load()? };
    let layers = unsafe { entry.enumerate_instance_layer_properties()? };
    if !layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)) {
        return Err("VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)".into());
    }
    let messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message));
    let sync_validation = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&sync_validation);
    let mut instance_messenger = messenger_info;
    let app = vk::ApplicationInfo::default().application_name(c"mssao-client").api_version(vk::API_VERSION_1_3);
    let layer_names = [VALIDATION_LAYER.as_ptr()];
    let extensions = [ash::ext::debug_utils::NAME.as_ptr()];
    let instance = unsafe {
        entry.create_instance(
            &vk::InstanceCreateInfo::default()
                .application_info(&app)
                .enabled_layer_names(&layer_names)
                .enabled_extension_names(&extensions)
                .push_next(&mut features)
                .push_next(&mut instance_messenger),
            None,
        )?
    };
    let debug_utils = ash::ext::debug_utils::Instance::new(&entry, &instance);
    let messenger = unsafe { debug_utils.create_debug_utils_messenger(&messenger_info, None)? };

    // The first device with Vulkan 1.3 and a graphics queue (graphics implies compute).
    let (physical_device, queue_family) = unsafe { instance.enumerate_physical_devices()? }
        .into_iter()
        .filter(|&p| unsafe { instance.get_physical_device_properties(p) }.api_version >= vk::API_VERSION_1_3)
        .find_map(|p| {
            let families = unsafe { instance.get_physical_device_queue_family_properties(p) };
            let family = families.iter().position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))?;
            Some((p, family as u32))
        })
        .ok_or("no Vulkan 1.3 device with a graphics queue")?;
    let mut vulkan13 = vk::PhysicalDeviceVulkan13Features::default().synchronization2(true).dynamic_rendering(true);
    let priorities = [1.0];
    let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
    let device = unsafe {
        instance.create_device(
            physical_device,
            &vk::DeviceCreateInfo::default().queue_create_infos(&queues).push_next(&mut vulkan13),
            None,
        )?
    };
    let gpu = Gpu {
        memory: unsafe { instance.get_physical_device_memory_properties(physical_device) },
        instance,
        physical_device,
        device,
    };
    // The engine enabled VK_EXT_debug_utils, so the module names its objects.
    let names = ash::ext::debug_utils::Device::new(&gpu.instance, &gpu.device);
    let result = frames(&gpu, &names, queue_family);
    unsafe {
        // Destroying the device while the messenger listens reports anything leaked.
        gpu.device.destroy_device(None);
        debug_utils.destroy_debug_utils_messenger(messenger, None);
        gpu.instance.destroy_instance(None);
    }
    result
}

/// Everything between device creation and destruction; destroys what it made.
fn frames(gpu: &Gpu, names: &ash::ext::debug_utils::Device, queue_family: u32) -> Res<String> {
    let d = &gpu.device;
    let queue = unsafe { d.get_device_queue(queue_family, 0) };
    let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
    let colour_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
    let depth = gpu.image(DEPTH_FORMAT, depth_usage, vk::ImageAspectFlags::DEPTH)?;
    let normal = gpu.image(NORMAL_FORMAT, colour_usage, vk::ImageAspectFlags::COLOR)?;
    let shown = gpu.image(
        COLOUR_FORMAT,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        vk::ImageAspectFlags::COLOR,
    )?;

    let push = [vk::PushConstantRange { stage_flags: vk::ShaderStageFlags::VERTEX, offset: 0, size: 64 }];
    let gbuffer_layout = unsafe {
        d.create_pipeline_layout(&vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&push), None)?
    };
    let gbuffer = gpu.pipeline(
        gbuffer_layout,
        include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer.vert.spv")),
        include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer.frag.spv")),
        NORMAL_FORMAT,
        Some(DEPTH_FORMAT),
    )?;

    let sampler = unsafe {
        d.create_sampler(
            &vk::SamplerCreateInfo::default()
                .mag_filter(vk::Filter::NEAREST)
                .min_filter(vk::Filter::NEAREST)
                .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE),
            None,
        )?
    };
    let bindings = [vk::DescriptorSetLayoutBinding::default()
        .binding(0)
        .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
        .descriptor_count(1)
        .stage_flags(vk::ShaderStageFlags::FRAGMENT)];
    let set_layout = unsafe {
        d.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings), None)?
    };
    let set_layouts = [set_layout];
    let show_layout =
        unsafe { d.create_pipeline_layout(&vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts), None)? };
    let show = gpu.pipeline(
        show_layout,
        include_bytes!(concat!(env!("OUT_DIR"), "/fullscreen.vert.spv")),
        include_bytes!(concat!(env!("OUT_DIR"), "/show_ao.frag.spv")),
        COLOUR_FORMAT,
        None,
    )?;
    let pool_sizes = [vk::DescriptorPoolSize {
        ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        descriptor_count: FRAMES_IN_FLIGHT as u32,
    }];
    let pool = unsafe {
        d.create_descriptor_pool(
            &vk::DescriptorPoolCreateInfo::default().max_sets(FRAMES_IN_FLIGHT as u32).pool_sizes(&pool_sizes),
            None,
        )?
    };
    // One set per frame slot: each is rewritten only after its slot's fence.
    let slot_layouts = [set_layout; FRAMES_IN_FLIGHT];
    let sets = unsafe {
        d.allocate_descriptor_sets(
            &vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&slot_layouts),
        )?
    };

    let readback_size = (EXTENT.width * EXTENT.height * 4) as u64;
    let readback = unsafe {
        d.create_buffer(
            &vk::BufferCreateInfo::default().size(readback_size).usage(vk::BufferUsageFlags::TRANSFER_DST),
            None,
        )?
    };
    let req = unsafe { d.get_buffer_memory_requirements(readback) };
    let host = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
    let readback_memory = unsafe {
        d.allocate_memory(
            &vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(gpu.memory_type(req.memory_type_bits, host)?),
            None,
        )?
    };
    unsafe { d.bind_buffer_memory(readback, readback_memory, 0)? };

    let command_pool = unsafe {
        d.create_command_pool(
            &vk::CommandPoolCreateInfo::default()
                .queue_family_index(queue_family)
                .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
            None,
        )?
    };
    let cmds = unsafe {
        d.allocate_command_buffers(
            &vk::CommandBufferAllocateInfo::default()
                .command_pool(command_pool)
                .level(vk::CommandBufferLevel::PRIMARY)
                .command_buffer_count(FRAMES_IN_FLIGHT as u32),
        )?
    };
    let fences: Vec<vk::Fence> = (0..FRAMES_IN_FLIGHT)
        .map(|_| unsafe { d.create_fence(&vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED), None) })
        .collect::<Result<_, _>>()?;

    // The module, as the README shows.
    let ctx = DeviceContext::new(&gpu.instance, gpu.physical_device, d).with_debug_utils(names);
    let mut settings = Settings::preset(Preset::Medium, 1.5);
    settings.depth = DepthConvention::Reverse;
    settings.normals = NormalSpace::World;
    let mut ao = Mssao::new(&ctx, &{
        let mut c = Config::new(EXTENT, DEPTH_FORMAT);
        c.frames_in_flight = FRAMES_IN_FLIGHT as u32;
        c.normal_format = Some(NORMAL_FORMAT);
        c.output_access = ImageAccess::FRAGMENT_SAMPLED;
        c.settings = settings;
        c
    })?;

    let result = (|| -> Res<String> {
        let mut previous = None;
        // What each image was last used for; the module leaves depth and normals sampled by compute.
        let mut depth_last = ImageAccess::UNDEFINED;
        let mut normal_last = ImageAccess::UNDEFINED;
        let mut shown_last = ImageAccess::UNDEFINED;
        for frame in 0..FRAMES {
            let slot = frame % FRAMES_IN_FLIGHT;
            let cmd = cmds[slot];
            unsafe {
                d.wait_for_fences(&[fences[slot]], true, u64::MAX)?;
                d.reset_fences(&[fences[slot]])?;
                d.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())?;
            }
            let cam = camera(frame);

            // The G-buffer pass.
            barrier(
                d,
                cmd,
                depth.image,
                vk::ImageAspectFlags::DEPTH,
                rewrite_after(depth_last),
                ImageAccess::DEPTH_ATTACHMENT,
            );
            barrier(
                d,
                cmd,
                normal.image,
                vk::ImageAspectFlags::COLOR,
                rewrite_after(normal_last),
                ImageAccess::COLOR_ATTACHMENT,
            );
            let normal_attachment = [vk::RenderingAttachmentInfo::default()
                .image_view(normal.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.5, 0.5, 0.5, 0.0] } })];
            let depth_attachment = vk::RenderingAttachmentInfo::default()
                .image_view(depth.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } });
            let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: EXTENT };
            let view_projection = cam.projection * cam.view;
            unsafe {
                d.cmd_begin_rendering(
                    cmd,
                    &vk::RenderingInfo::default()
                        .render_area(area)
                        .layer_count(1)
                        .color_attachments(&normal_attachment)
                        .depth_attachment(&depth_attachment),
                );
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, gbuffer);
                let bytes = std::slice::from_raw_parts(view_projection.as_ref().as_ptr() as *const u8, 64);
                d.cmd_push_constants(cmd, gbuffer_layout, vk::ShaderStageFlags::VERTEX, 0, bytes);
                d.cmd_draw(cmd, 36, 1, 0, 0);
                d.cmd_end_rendering(cmd);
            }

            // The module, right after the G-buffer pass.
            let output = ao.record(
                cmd,
                &FrameInputs {
                    frame_index: slot,
                    depth: InputImage {
                        image: depth.image,
                        view: depth.view,
                        format: DEPTH_FORMAT,
                        extent: EXTENT,
                        last_access: ImageAccess::DEPTH_ATTACHMENT,
                    },
                    normal: Some(InputImage {
                        image: normal.image,
                        view: normal.view,
                        format: NORMAL_FORMAT,
                        extent: EXTENT,
                        last_access: ImageAccess::COLOR_ATTACHMENT,
                    }),
                    camera: cam,
                    previous_camera: previous,
                },
            )?;
            (depth_last, normal_last) = (ImageAccess::COMPUTE_SAMPLED, ImageAccess::COMPUTE_SAMPLED);
            if output.access != ImageAccess::FRAGMENT_SAMPLED {
                return Err(format!("the output was left in {:?}, not the configured access", output.access).into());
            }

            // The lighting stand-in samples the AO with no barrier of its own: `record` left it so.
            let image_info =
                [vk::DescriptorImageInfo { sampler, image_view: output.view, image_layout: output.access.layout }];
            let write = vk::WriteDescriptorSet::default()
                .dst_set(sets[slot])
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(&image_info);
            unsafe { d.update_descriptor_sets(&[write], &[]) };
            barrier(
                d,
                cmd,
                shown.image,
                vk::ImageAspectFlags::COLOR,
                rewrite_after(shown_last),
                ImageAccess::COLOR_ATTACHMENT,
            );
            let shown_attachment = [vk::RenderingAttachmentInfo::default()
                .image_view(shown.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::DONT_CARE)
                .store_op(vk::AttachmentStoreOp::STORE)];
            unsafe {
                d.cmd_begin_rendering(
                    cmd,
                    &vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&shown_attachment),
                );
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, show);
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, show_layout, 0, &[sets[slot]], &[]);
                d.cmd_draw(cmd, 3, 1, 0, 0);
                d.cmd_end_rendering(cmd);
            }
            shown_last = ImageAccess::COLOR_ATTACHMENT;
            if frame == FRAMES - 1 {
                barrier(d, cmd, shown.image, vk::ImageAspectFlags::COLOR, shown_last, ImageAccess::TRANSFER_SRC);
                let region = vk::BufferImageCopy::default()
                    .image_subresource(
                        vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                    )
                    .image_extent(EXTENT.into());
                unsafe {
                    d.cmd_copy_image_to_buffer(
                        cmd,
                        shown.image,
                        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                        readback,
                        &[region],
                    );
                    // Make the copy visible to the host's read after the fence.
                    let to_host = [vk::MemoryBarrier2::default()
                        .src_stage_mask(vk::PipelineStageFlags2::COPY)
                        .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                        .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                        .dst_access_mask(vk::AccessFlags2::HOST_READ)];
                    d.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&to_host));
                }
            }
            unsafe {
                d.end_command_buffer(cmd)?;
                let submitted = [cmd];
                d.queue_submit(queue, &[vk::SubmitInfo::default().command_buffers(&submitted)], fences[slot])?;
            }
            previous = Some(cam);
        }
        unsafe { d.device_wait_idle()? };

        let grey: Vec<u8> = unsafe {
            let p = d.map_memory(readback_memory, 0, readback_size, vk::MemoryMapFlags::empty())? as *const u8;
            let bytes = std::slice::from_raw_parts(p, readback_size as usize).chunks_exact(4).map(|t| t[0]).collect();
            d.unmap_memory(readback_memory);
            bytes
        };
        // Accessibility: 1 is open (sky, the open floor), lower is occluded (the box's foot).
        let open = grey.iter().filter(|&&g| g >= 250).count();
        let occluded = grey.iter().filter(|&&g| g < 230).count();
        let mean = grey.iter().map(|&g| g as f64).sum::<f64>() / grey.len() as f64 / 255.0;
        let summary = format!(
            "{FRAMES} frames, {} open and {} occluded of {} pixels, mean accessibility {mean:.3}",
            open,
            occluded,
            grey.len()
        );
        if open == 0 || occluded == 0 {
            return Err(format!(
                "the AO is {}: {summary}",
                if open == 0 { "nowhere open" } else { "nowhere occluded" }
            )
            .into());
        }
        Ok(summary)
    })();

    unsafe {
        // Idle before destroying, also when a frame failed half-way.
        let _ = d.device_wait_idle();
        ao.destroy();
        for &f in &fences {
            d.destroy_fence(f, None);
        }
        d.destroy_command_pool(command_pool, None);
        d.destroy_buffer(readback, None);
        d.free_memory(readback_memory, None);
        d.destroy_descriptor_pool(pool, None);
        d.destroy_pipeline(show, None);
        d.destroy_pipeline_layout(show_layout, None);
        d.destroy_descriptor_set_layout(set_layout, None);
        d.destroy_sampler(sampler, None);
        d.destroy_pipeline(gbuffer, None);
        d.destroy_pipeline_layout(gbuffer_layout, None);
        for image in [&depth, &normal, &shown] {
            image.destroy(d);
        }
    }
    result
}
