//! The engine side of the examples and the integration tests: a mesh on the GPU, the G-buffer
//! raster pass (`glsl/harness/gbuffer.vert`/`.frag`: D32 depth, RGBA16F eye-space normals, indexed
//! draws, no culling, reverse-Z as an option) and the lit composite (`glsl/harness/lit.vert`/`.frag`:
//! ambient x AO plus one directional light, or the AO alone) that samples the module's output
//! (or a peer's) the way an engine would.

use super::{Harness, HostBuffer};
use crate::error::{Result, VkContext};
use crate::gpu::{self, GpuImage, ImageAccess, ImageDescriptor};
use crate::{Camera, FrameInputs, InputImage, OutputValue};
use ash::vk;
use glam::{Mat4, Vec3};

/// Triangles with per-vertex positions and normals: all a scene needs for AO.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions (world space).
    pub positions: Vec<Vec3>,
    /// Vertex normals (world space, unit).
    pub normals: Vec<Vec3>,
    /// Triangle list indices.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Appends `other`, transformed by `transform` (normals by its inverse transpose).
    pub fn append(&mut self, other: &Mesh, transform: Mat4) {
        let base = self.positions.len() as u32;
        let normal_matrix = glam::Mat3::from_mat4(transform).inverse().transpose();
        self.positions.extend(other.positions.iter().map(|&p| transform.transform_point3(p)));
        self.normals.extend(other.normals.iter().map(|&n| (normal_matrix * n).normalize_or_zero()));
        self.indices.extend(other.indices.iter().map(|&i| i + base));
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }
}

/// A mesh in host-visible vertex and index buffers (interleaved position, normal).
pub struct GpuMesh {
    vertices: HostBuffer,
    indices: HostBuffer,
    index_count: u32,
}

impl GpuMesh {
    /// Uploads `mesh`.
    pub fn new(h: &Harness, mesh: &Mesh) -> Result<Self> {
        let vertex_bytes: Vec<u8> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .flat_map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z])
            .flat_map(f32::to_le_bytes)
            .collect();
        let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let vertices = HostBuffer::new(h, vertex_bytes.len() as u64, vk::BufferUsageFlags::VERTEX_BUFFER)?;
        vertices.write(&h.device, &vertex_bytes);
        let indices = match HostBuffer::new(h, index_bytes.len() as u64, vk::BufferUsageFlags::INDEX_BUFFER) {
            Ok(b) => b,
            Err(e) => {
                vertices.destroy(&h.device);
                return Err(e);
            }
        };
        indices.write(&h.device, &index_bytes);
        Ok(Self { vertices, indices, index_count: mesh.indices.len() as u32 })
    }

    /// Frees the buffers.
    pub fn destroy(&self, device: &ash::Device) {
        self.vertices.destroy(device);
        self.indices.destroy(device);
    }
}

/// A Vulkan perspective projection: y flipped (framebuffer rows run down), depth in [0, 1],
/// standard (near 0, far 1) or reverse-Z with an infinite far plane.
pub fn vulkan_projection(fov_y: f32, aspect: f32, near: f32, far: f32, reverse_z: bool) -> Mat4 {
    let mut p = if reverse_z {
        Mat4::perspective_infinite_reverse_rh(fov_y, aspect, near)
    } else {
        Mat4::perspective_rh(fov_y, aspect, near, far)
    };
    p.y_axis.y = -p.y_axis.y;
    p
}

/// Depth format of the G-buffer pass.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Normal format of the G-buffer pass.
pub const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The module's configuration for this G-buffer pass's images: one frame in flight, the
/// output left for compute-shader reads.
pub fn module_config(extent: vk::Extent2D, settings: crate::Settings) -> crate::Config {
    crate::Config {
        extent,
        frames_in_flight: 1,
        depth_format: DEPTH_FORMAT,
        normal_format: Some(NORMAL_FORMAT),
        output_access: crate::ImageAccess::COMPUTE_SAMPLED,
        settings,
    }
}

/// Format of the lit image.
pub const LIT_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

struct Pipeline {
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    set_layout: vk::DescriptorSetLayout,
}

impl Pipeline {
    fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// Builds a graphics pipeline for dynamic rendering. `mesh_input` selects the interleaved
/// position + normal vertex layout (else no vertex input); `depth_compare` enables depth.
fn graphics_pipeline(
    device: &ash::Device,
    shaders: (&[u32], &[u32]),
    set_bindings: &[vk::DescriptorSetLayoutBinding],
    push_size: u32,
    color_format: vk::Format,
    mesh_input: bool,
    depth_compare: Option<vk::CompareOp>,
) -> Result<Pipeline> {
    let set_layout = unsafe {
        device.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(set_bindings), None)
    }
    .vk("vkCreateDescriptorSetLayout")?;
    let ranges =
        [vk::PushConstantRange { stage_flags: vk::ShaderStageFlags::ALL_GRAPHICS, offset: 0, size: push_size }];
    let set_layouts = [set_layout];
    let layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts).push_constant_ranges(&ranges);
    let layout = unsafe { device.create_pipeline_layout(&layout_info, None) }.vk("vkCreatePipelineLayout")?;
    let module =
        |code: &[u32]| unsafe { device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(code), None) };
    let vs = module(shaders.0).vk("vkCreateShaderModule")?;
    let fs = module(shaders.1).vk("vkCreateShaderModule")?;
    let stages = [
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vs).name(c"main"),
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(fs).name(c"main"),
    ];
    let bindings =
        [vk::VertexInputBindingDescription { binding: 0, stride: 24, input_rate: vk::VertexInputRate::VERTEX }];
    let attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 12,
        },
    ];
    let vertex_input = if mesh_input {
        vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes)
    } else {
        vk::PipelineVertexInputStateCreateInfo::default()
    };
    let input_assembly =
        vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::NONE)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(depth_compare.is_some())
        .depth_write_enable(depth_compare.is_some())
        .depth_compare_op(depth_compare.unwrap_or(vk::CompareOp::ALWAYS));
    let blend_attachments =
        [vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA)];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats = [color_format];
    let mut rendering = vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&color_formats);
    if depth_compare.is_some() {
        rendering = rendering.depth_attachment_format(DEPTH_FORMAT);
    }
    let info = vk::GraphicsPipelineCreateInfo::default()
        .push_next(&mut rendering)
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout);
    let result = unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
    unsafe {
        device.destroy_shader_module(vs, None);
        device.destroy_shader_module(fs, None);
    }
    let pipeline = result.map_err(|(_, result)| crate::Error::Vulkan { call: "vkCreateGraphicsPipelines", result })?[0];
    Ok(Pipeline { pipeline, layout, set_layout })
}

fn set_viewport(device: &ash::Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    unsafe {
        device.cmd_set_viewport(cmd, 0, &[viewport]);
        device.cmd_set_scissor(cmd, 0, &[vk::Rect2D { offset: vk::Offset2D::default(), extent }]);
    }
}

/// Refuses an extent the driver must not be handed: a zero side, or one past the device's
/// `maxImageDimension2D` (image creation with either is undefined behaviour, not an error).
fn check_extent(h: &Harness, extent: vk::Extent2D) -> Result<()> {
    let (width, height) = (extent.width, extent.height);
    if width == 0 || height == 0 {
        return Err(crate::Error::InvalidExtent { width, height, reason: "both sides must be at least 1" });
    }
    let max = h.properties.limits.max_image_dimension2_d;
    if width > max || height > max {
        return Err(crate::Error::InvalidExtent {
            width,
            height,
            reason: "larger than the device's maxImageDimension2D",
        });
    }
    Ok(())
}

/// The G-buffer raster pass with its two images.
pub struct GBufferPass {
    pipeline: Pipeline,
    /// Depth (D32_SFLOAT).
    pub depth: GpuImage,
    /// Eye-space normals (RGBA16F, w = 1 on surfaces, 0 on sky).
    pub normal: GpuImage,
    depth_access: ImageAccess,
    normal_access: ImageAccess,
    reverse_z: bool,
}

impl GBufferPass {
    /// Pipeline and images for `extent` (refused when zero or past the device limit);
    /// `reverse_z` clears depth to 0 and tests GREATER.
    pub fn new(h: &Harness, extent: vk::Extent2D, reverse_z: bool) -> Result<Self> {
        check_extent(h, extent)?;
        let compare = if reverse_z { vk::CompareOp::GREATER } else { vk::CompareOp::LESS };
        let pipeline = graphics_pipeline(
            &h.device,
            (crate::shaders::GBUFFER_VERT, crate::shaders::GBUFFER_FRAG),
            &[],
            128,
            NORMAL_FORMAT,
            true,
            Some(compare),
        )?;
        let sampled = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC;
        // What is made before a failure is destroyed, so that a refused size leaks nothing.
        let depth = match h.create_image(DEPTH_FORMAT, extent, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | sampled)
        {
            Ok(depth) => depth,
            Err(e) => {
                pipeline.destroy(&h.device);
                return Err(e);
            }
        };
        let normal = match h.create_image(NORMAL_FORMAT, extent, vk::ImageUsageFlags::COLOR_ATTACHMENT | sampled) {
            Ok(normal) => normal,
            Err(e) => {
                depth.destroy(&h.device);
                pipeline.destroy(&h.device);
                return Err(e);
            }
        };
        Ok(Self {
            pipeline,
            depth,
            normal,
            depth_access: ImageAccess::UNDEFINED,
            normal_access: ImageAccess::UNDEFINED,
            reverse_z,
        })
    }

    /// The images' extent.
    pub fn extent(&self) -> vk::Extent2D {
        self.depth.extent
    }

    /// Records the pass: clears, draws `mesh` seen by `camera`.
    pub fn record(&mut self, device: &ash::Device, cmd: vk::CommandBuffer, mesh: &GpuMesh, camera: &Camera) {
        let extent = self.extent();
        gpu::cmd_barriers(
            device,
            cmd,
            &[
                gpu::image_barrier(
                    self.depth.image,
                    vk::ImageAspectFlags::DEPTH,
                    ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..self.depth_access },
                    ImageAccess::DEPTH_ATTACHMENT,
                ),
                gpu::image_barrier(
                    self.normal.image,
                    vk::ImageAspectFlags::COLOR,
                    ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..self.normal_access },
                    ImageAccess::COLOR_ATTACHMENT,
                ),
            ],
        );
        let color = [vk::RenderingAttachmentInfo::default()
            .image_view(self.normal.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } })];
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue { depth: if self.reverse_z { 0.0 } else { 1.0 }, stencil: 0 },
            });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .color_attachments(&color)
            .depth_attachment(&depth);
        let push: [[f32; 16]; 2] = [(camera.projection * camera.view).to_cols_array(), camera.view.to_cols_array()];
        unsafe {
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.pipeline);
            set_viewport(device, cmd, extent);
            device.cmd_push_constants(
                cmd,
                self.pipeline.layout,
                vk::ShaderStageFlags::ALL_GRAPHICS,
                0,
                gpu::as_bytes(&push),
            );
            device.cmd_bind_vertex_buffers(cmd, 0, &[mesh.vertices.buffer], &[0]);
            device.cmd_bind_index_buffer(cmd, mesh.indices.buffer, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, mesh.index_count, 1, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        }
        self.depth_access = ImageAccess::DEPTH_ATTACHMENT;
        self.normal_access = ImageAccess::COLOR_ATTACHMENT;
    }

    /// The module's inputs for this frame: the images in the state the pass left them.
    pub fn inputs(&self, frame_index: usize, camera: Camera, previous_camera: Option<Camera>) -> FrameInputs {
        FrameInputs {
            frame_index,
            depth: InputImage {
                image: self.depth.image,
                view: self.depth.view,
                format: DEPTH_FORMAT,
                extent: self.depth.extent,
                last_access: self.depth_access,
            },
            normal: Some(InputImage {
                image: self.normal.image,
                view: self.normal.view,
                format: NORMAL_FORMAT,
                extent: self.normal.extent,
                last_access: self.normal_access,
            }),
            camera,
            previous_camera,
        }
    }

    /// Records that the module left both inputs in compute sampled reads (its contract).
    pub fn module_recorded(&mut self) {
        self.depth_access = ImageAccess::COMPUTE_SAMPLED;
        self.normal_access = ImageAccess::COMPUTE_SAMPLED;
    }

    /// The state the inputs are in now.
    pub fn input_state(&self) -> (ImageAccess, ImageAccess) {
        (self.depth_access, self.normal_access)
    }

    /// Reads the images back as the CPU reference's G-buffer (raw depth, eye-space normals).
    pub fn read_back(&self, h: &Harness) -> Result<crate::reference::GBuffer> {
        let depth = h.read_image(&self.depth, 4, self.depth_access)?;
        let normal = h.read_image(&self.normal, 8, self.normal_access)?;
        let half = |b: &[u8], k: usize| crate::reference::f16_to_f32(u16::from_le_bytes([b[2 * k], b[2 * k + 1]]));
        Ok(crate::reference::GBuffer {
            width: self.depth.extent.width,
            height: self.depth.extent.height,
            depth: depth.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(),
            normal: normal.chunks_exact(8).map(|b| Vec3::new(half(b, 0), half(b, 1), half(b, 2))).collect(),
        })
    }

    /// Destroys pipeline and images.
    pub fn destroy(&self, device: &ash::Device) {
        self.pipeline.destroy(device);
        self.depth.destroy(device);
        self.normal.destroy(device);
    }
}

/// `uniform Lit` of `glsl/harness/lit.frag`.
#[repr(C)]
#[derive(Clone, Copy)]
struct LitPush {
    direction: [f32; 4],
    ambient: [f32; 4],
    sun: [f32; 4],
    /// The AO image holds occlusion; show the AO alone; unused x2.
    mode: [u32; 4],
}

/// The lit composite: reads the AO and the normals in a fragment shader.
pub struct LitPass {
    pipeline: Pipeline,
    sampler: vk::Sampler,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    bound: Option<(vk::ImageView, vk::ImageView)>,
    /// The lit image (RGBA8).
    pub image: GpuImage,
    image_access: ImageAccess,
}

/// The light of the lit composite: direction it travels (eye space), ambient and sun colours.
#[derive(Clone, Copy, Debug)]
pub struct Light {
    /// Direction the light travels, eye space.
    pub direction: Vec3,
    /// Ambient colour (multiplied by accessibility).
    pub ambient: Vec3,
    /// Directional light colour.
    pub sun: Vec3,
}

impl Light {
    /// Sky-dominant light (world space): AO scales only the ambient term, so the ambient term
    /// must carry most of the light for AO to read at a glance; the sun adds shape.
    /// The sum stays under 1 in linear light, so sunlit faces keep their AO too.
    pub const SKY: Light = Light {
        direction: Vec3::new(0.3, -1.0, -0.4),
        ambient: Vec3::new(0.56, 0.58, 0.62),
        sun: Vec3::new(0.3, 0.28, 0.24),
    };

    /// The same light with its direction in the eye space of `view` (world to eye), as the
    /// composite takes it.
    pub fn in_eye_space(&self, view: Mat4) -> Light {
        Light { direction: glam::Mat3::from_mat4(view) * self.direction, ..*self }
    }
}

/// What the lit composite shows and how it reads its AO image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Composite {
    /// What the AO image holds: the module's output holds accessibility, the peers write
    /// occlusion.
    pub value: OutputValue,
    /// Show the accessibility alone, as a linear grey (not gamma-encoded), instead of the lit
    /// scene.
    pub ao_only: bool,
}

impl Default for Composite {
    /// The lit scene from the module's accessibility.
    fn default() -> Self {
        Self { value: OutputValue::Accessibility, ao_only: false }
    }
}

/// An image of accessibility 1 everywhere ([`crate::OUTPUT_FORMAT`]), left in
/// FRAGMENT_SAMPLED: what the lit composite reads to light a frame without AO.
pub fn unoccluded_image(h: &Harness, extent: vk::Extent2D) -> Result<GpuImage> {
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let image = h.create_image(crate::OUTPUT_FORMAT, extent, usage)?;
    let filled = h.one_shot(|cmd| unsafe {
        let color = vk::ImageAspectFlags::COLOR;
        let clear = ImageAccess {
            stage: vk::PipelineStageFlags2::CLEAR,
            access: vk::AccessFlags2::TRANSFER_WRITE,
            layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        };
        gpu::cmd_barriers(&h.device, cmd, &[gpu::image_barrier(image.image, color, ImageAccess::UNDEFINED, clear)]);
        let range = vk::ImageSubresourceRange::default().aspect_mask(color).level_count(1).layer_count(1);
        let one = vk::ClearColorValue { float32: [1.0; 4] };
        h.device.cmd_clear_color_image(cmd, image.image, clear.layout, &one, &[range]);
        gpu::cmd_barriers(
            &h.device,
            cmd,
            &[gpu::image_barrier(image.image, color, clear, ImageAccess::FRAGMENT_SAMPLED)],
        );
    });
    match filled {
        Ok(()) => Ok(image),
        Err(e) => {
            image.destroy(&h.device);
            Err(e)
        }
    }
}

impl LitPass {
    /// Pipeline and image for `extent` (refused when zero or past the device limit).
    pub fn new(h: &Harness, extent: vk::Extent2D) -> Result<Self> {
        check_extent(h, extent)?;
        let device = &h.device;
        let sampler =
            unsafe { device.create_sampler(&vk::SamplerCreateInfo::default(), None) }.vk("vkCreateSampler")?;
        let samplers = [sampler];
        let binding = |i| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT)
                .immutable_samplers(&samplers)
        };
        let pipeline = graphics_pipeline(
            device,
            (crate::shaders::LIT_VERT, crate::shaders::LIT_FRAG),
            &[binding(0), binding(1)],
            std::mem::size_of::<LitPush>() as u32,
            LIT_FORMAT,
            false,
            None,
        )?;
        let pool = gpu::create_descriptor_pool(device, 1, &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 2)])?;
        let set = gpu::allocate_set(device, pool, pipeline.set_layout)?;
        let image = h.create_image(
            LIT_FORMAT,
            extent,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        )?;
        Ok(Self { pipeline, sampler, pool, set, bound: None, image, image_access: ImageAccess::UNDEFINED })
    }

    /// Records the lit composite after the module: `ao` (accessibility) must be in
    /// FRAGMENT_SAMPLED (the module's `output_access`), the G-buffer's normals where the module
    /// left them.
    pub fn record(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        ao: vk::ImageView,
        gbuffer: &mut GBufferPass,
        light: &Light,
    ) {
        self.record_composite(device, cmd, ao, Composite::default(), gbuffer, light);
    }

    /// Records `composite` of `ao` (in FRAGMENT_SAMPLED, holding `composite.value`) and the
    /// G-buffer's normals (where the AO pass left them).
    pub fn record_composite(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        ao: vk::ImageView,
        composite: Composite,
        gbuffer: &mut GBufferPass,
        light: &Light,
    ) {
        let normal = &gbuffer.normal;
        if self.bound != Some((ao, normal.view)) {
            let sampled = |binding, view| ImageDescriptor {
                binding,
                array_element: 0,
                ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                view,
                layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            };
            gpu::write_image_descriptors(device, self.set, &[sampled(0, ao), sampled(1, normal.view)]);
            self.bound = Some((ao, normal.view));
        }
        let extent = self.image.extent;
        gpu::cmd_barriers(
            device,
            cmd,
            &[
                gpu::image_barrier(
                    self.image.image,
                    vk::ImageAspectFlags::COLOR,
                    ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..self.image_access },
                    ImageAccess::COLOR_ATTACHMENT,
                ),
                gpu::image_barrier(
                    normal.image,
                    vk::ImageAspectFlags::COLOR,
                    gbuffer.normal_access,
                    ImageAccess::FRAGMENT_SAMPLED,
                ),
            ],
        );
        gbuffer.normal_access = ImageAccess::FRAGMENT_SAMPLED;
        let color = [vk::RenderingAttachmentInfo::default()
            .image_view(self.image.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::DONT_CARE)
            .store_op(vk::AttachmentStoreOp::STORE)];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .color_attachments(&color);
        let mode = [u32::from(composite.value == OutputValue::Occlusion), u32::from(composite.ao_only), 0, 0];
        let push = LitPush {
            direction: light.direction.normalize().extend(0.0).to_array(),
            ambient: light.ambient.extend(0.0).to_array(),
            sun: light.sun.extend(0.0).to_array(),
            mode,
        };
        unsafe {
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.pipeline);
            set_viewport(device, cmd, extent);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.pipeline.layout,
                0,
                &[self.set],
                &[],
            );
            device.cmd_push_constants(
                cmd,
                self.pipeline.layout,
                vk::ShaderStageFlags::ALL_GRAPHICS,
                0,
                gpu::as_bytes(&push),
            );
            device.cmd_draw(cmd, 3, 1, 0, 0);
            device.cmd_end_rendering(cmd);
        }
        self.image_access = ImageAccess::COLOR_ATTACHMENT;
    }

    /// The lit image's state after `record`.
    pub fn image_access(&self) -> ImageAccess {
        self.image_access
    }

    /// Destroys everything.
    pub fn destroy(&self, device: &ash::Device) {
        self.pipeline.destroy(device);
        unsafe {
            device.destroy_descriptor_pool(self.pool, None);
            device.destroy_sampler(self.sampler, None);
        }
        self.image.destroy(device);
    }
}
