//! Small typed wrappers over raw `ash`: an image with its memory and view, the synchronization2
//! barrier that moves an image from one use to the next, and a compute pipeline with its one
//! descriptor set layout and push constants. Everything here is explicit: whoever creates a
//! wrapper destroys it with the same device.

use crate::error::{Result, VkContext};
use ash::vk;

/// How an image is being used at a point in the command stream: the pipeline stage and access
/// of the last (or next) use, and the layout it is (or must be) in. This is the currency of
/// every barrier the module places, and of the contract with the engine: inputs declare the
/// state they were last written in, the output is documented by the state it is left in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageAccess {
    /// Stages of the use.
    pub stage: vk::PipelineStageFlags2,
    /// Accesses of the use.
    pub access: vk::AccessFlags2,
    /// Layout during the use.
    pub layout: vk::ImageLayout,
}

impl ImageAccess {
    /// Nothing before: contents may be discarded.
    pub const UNDEFINED: Self = Self {
        stage: vk::PipelineStageFlags2::NONE,
        access: vk::AccessFlags2::NONE,
        layout: vk::ImageLayout::UNDEFINED,
    };
    /// Host reads of memory the GPU wrote (buffers only: the layout is not used).
    pub(crate) const HOST_READ: Self = Self {
        stage: vk::PipelineStageFlags2::HOST,
        access: vk::AccessFlags2::HOST_READ,
        layout: vk::ImageLayout::UNDEFINED,
    };
    /// Read and written as a storage image by compute shaders: the module's own images. Not an
    /// output access (the engine only reads the output), so public only to the harness.
    #[cfg(feature = "harness")]
    pub const COMPUTE_STORAGE: Self = Self::STORAGE;
    #[cfg(not(feature = "harness"))]
    pub(crate) const COMPUTE_STORAGE: Self = Self::STORAGE;
    const STORAGE: Self = Self {
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::SHADER_STORAGE_READ.as_raw() | vk::AccessFlags2::SHADER_STORAGE_WRITE.as_raw(),
        ),
        layout: vk::ImageLayout::GENERAL,
    };
    /// Storage reads and writes of compute shaders, and the workgroup counts of an indirect
    /// dispatch (buffers only: the layout is not used).
    pub(crate) const COMPUTE_STORAGE_AND_INDIRECT: Self = Self {
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::COMPUTE_SHADER.as_raw() | vk::PipelineStageFlags2::DRAW_INDIRECT.as_raw(),
        ),
        access: vk::AccessFlags2::from_raw(
            Self::STORAGE.access.as_raw() | vk::AccessFlags2::INDIRECT_COMMAND_READ.as_raw(),
        ),
        layout: vk::ImageLayout::GENERAL,
    };
    /// Read as a storage image (`imageLoad`) by compute shaders, in GENERAL.
    pub const COMPUTE_STORAGE_READ: Self = Self {
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::SHADER_STORAGE_READ,
        layout: vk::ImageLayout::GENERAL,
    };
    /// Sampled or fetched by compute shaders. (`SHADER_READ` rather than its subset
    /// `SHADER_SAMPLED_READ`: the same dependency, and the one validation layers of 1.3.2xx
    /// accept for SHADER_READ_ONLY_OPTIMAL without a best-practices warning.)
    pub const COMPUTE_SAMPLED: Self = Self {
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::SHADER_READ,
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    };
    /// Sampled by fragment shaders (`SHADER_READ`, as [`ImageAccess::COMPUTE_SAMPLED`]).
    pub const FRAGMENT_SAMPLED: Self = Self {
        stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        access: vk::AccessFlags2::SHADER_READ,
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    };
    /// Source of a transfer (readback).
    pub const TRANSFER_SRC: Self = Self {
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_READ,
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    };
    /// Destination of a transfer (upload).
    pub const TRANSFER_DST: Self = Self {
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_WRITE,
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
    };
    /// Written as a depth attachment by a render pass.
    pub const DEPTH_ATTACHMENT: Self = Self {
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
                | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
        ),
        layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
    };
    /// Written as a colour attachment by a render pass.
    pub const COLOR_ATTACHMENT: Self = Self {
        stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw() | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw(),
        ),
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    };
}

/// The barrier taking `image` from use `from` to use `to` (whole image, one mip, one layer).
pub fn image_barrier(
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    from: ImageAccess,
    to: ImageAccess,
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(from.stage)
        .src_access_mask(from.access)
        .old_layout(from.layout)
        .dst_stage_mask(to.stage)
        .dst_access_mask(to.access)
        .new_layout(to.layout)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(full_range(aspect))
}

/// Records one `vkCmdPipelineBarrier2` with the given image barriers (nothing if empty).
pub fn cmd_barriers(device: &ash::Device, cmd: vk::CommandBuffer, barriers: &[vk::ImageMemoryBarrier2]) {
    if barriers.is_empty() {
        return;
    }
    let dep = vk::DependencyInfo::default().image_memory_barriers(barriers);
    unsafe { device.cmd_pipeline_barrier2(cmd, &dep) };
}

pub(crate) fn full_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// Index of a memory type allowed by `type_bits` with all of `flags`.
pub(crate) fn memory_type(
    props: &vk::PhysicalDeviceMemoryProperties,
    type_bits: u32,
    flags: vk::MemoryPropertyFlags,
) -> Option<u32> {
    (0..props.memory_type_count)
        .find(|&i| type_bits & (1 << i) != 0 && props.memory_types[i as usize].property_flags.contains(flags))
}

/// A 2D image with its own device-local memory and a view of the whole image.
#[derive(Debug)]
pub struct GpuImage {
    /// The image.
    pub image: vk::Image,
    /// A view of its one mip and layer.
    pub view: vk::ImageView,
    memory: vk::DeviceMemory,
    /// Its format.
    pub format: vk::Format,
    /// Its size (read by the harness's read-backs).
    #[cfg_attr(not(feature = "harness"), allow(dead_code))]
    pub extent: vk::Extent2D,
    /// Bytes of device memory it holds.
    pub bytes: u64,
}

impl GpuImage {
    /// Creates the image, allocates and binds its memory and makes its view. On failure nothing
    /// is left behind.
    #[cfg(feature = "harness")]
    pub fn new(
        device: &ash::Device,
        memory_props: &vk::PhysicalDeviceMemoryProperties,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        let aspect = aspect_of(format);
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let image = unsafe { device.create_image(&info, None) }.vk("vkCreateImage")?;
        let requirements = unsafe { device.get_image_memory_requirements(image) };
        let Some(type_index) =
            memory_type(memory_props, requirements.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL)
        else {
            unsafe { device.destroy_image(image, None) };
            return Err(crate::Error::MissingFeature("a device-local memory type for images"));
        };
        let alloc = vk::MemoryAllocateInfo::default().allocation_size(requirements.size).memory_type_index(type_index);
        let memory = match unsafe { device.allocate_memory(&alloc, None) } {
            Ok(m) => m,
            Err(result) => {
                unsafe { device.destroy_image(image, None) };
                return Err(crate::Error::Vulkan { call: "vkAllocateMemory", result });
            }
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(full_range(aspect));
        let view = unsafe { device.bind_image_memory(image, memory, 0) }
            .and_then(|()| unsafe { device.create_image_view(&view_info, None) });
        match view {
            Ok(view) => Ok(Self { image, view, memory, format, extent, bytes: requirements.size }),
            Err(result) => {
                unsafe {
                    device.destroy_image(image, None);
                    device.free_memory(memory, None);
                }
                Err(crate::Error::Vulkan { call: "vkBindImageMemory/vkCreateImageView", result })
            }
        }
    }

    /// No image: every handle null (destroying it does nothing). Placeholders in structures
    /// that are filled step by step and torn down whole when a step fails.
    pub(crate) fn null(format: vk::Format) -> Self {
        Self {
            image: vk::Image::null(),
            view: vk::ImageView::null(),
            memory: vk::DeviceMemory::null(),
            format,
            extent: vk::Extent2D::default(),
            bytes: 0,
        }
    }

    /// Destroys view, image and memory.
    pub fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_image_view(self.view, None);
            device.destroy_image(self.image, None);
            device.free_memory(self.memory, None);
        }
    }
}

/// One image to create in [`create_images_in_one_allocation`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct ImageSpec {
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub usage: vk::ImageUsageFlags,
}

/// Creates the images and binds them all to one device-local allocation, returned beside
/// them (the images do not own it: destroy them, then free it). One allocation instead of one
/// per image keeps an engine's allocation count (`maxMemoryAllocationCount`) and the driver's
/// per-allocation overhead out of the module's cost. On failure nothing is left behind.
pub(crate) fn create_images_in_one_allocation(
    device: &ash::Device,
    memory_props: &vk::PhysicalDeviceMemoryProperties,
    specs: &[ImageSpec],
) -> Result<(Vec<GpuImage>, vk::DeviceMemory)> {
    let mut images: Vec<GpuImage> = Vec::with_capacity(specs.len());
    let mut memory = vk::DeviceMemory::null();
    let made = (|| {
        for spec in specs {
            let info = vk::ImageCreateInfo::default()
                .image_type(vk::ImageType::TYPE_2D)
                .format(spec.format)
                .extent(vk::Extent3D { width: spec.extent.width, height: spec.extent.height, depth: 1 })
                .mip_levels(1)
                .array_layers(1)
                .samples(vk::SampleCountFlags::TYPE_1)
                .tiling(vk::ImageTiling::OPTIMAL)
                .usage(spec.usage)
                .initial_layout(vk::ImageLayout::UNDEFINED);
            let image = unsafe { device.create_image(&info, None) }.vk("vkCreateImage")?;
            images.push(GpuImage { image, extent: spec.extent, ..GpuImage::null(spec.format) });
        }
        let mut offsets = Vec::with_capacity(images.len());
        let (mut size, mut type_bits) = (0u64, u32::MAX);
        for image in &mut images {
            let req = unsafe { device.get_image_memory_requirements(image.image) };
            let offset = size.next_multiple_of(req.alignment.max(1));
            offsets.push(offset);
            size = offset + req.size;
            type_bits &= req.memory_type_bits;
            image.bytes = req.size;
        }
        let type_index = memory_type(memory_props, type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL)
            .ok_or(crate::Error::MissingFeature("a device-local memory type all the module's images can share"))?;
        let alloc = vk::MemoryAllocateInfo::default().allocation_size(size.max(1)).memory_type_index(type_index);
        memory = unsafe { device.allocate_memory(&alloc, None) }.vk("vkAllocateMemory")?;
        for (image, offset) in images.iter_mut().zip(offsets) {
            unsafe { device.bind_image_memory(image.image, memory, offset) }.vk("vkBindImageMemory")?;
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image.image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(image.format)
                .subresource_range(full_range(aspect_of(image.format)));
            image.view = unsafe { device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        }
        Ok(())
    })();
    match made {
        Ok(()) => Ok((images, memory)),
        Err(e) => {
            for image in &images {
                image.destroy(device);
            }
            unsafe { device.free_memory(memory, None) };
            Err(e)
        }
    }
}

/// The aspect a view of `format` covers.
pub fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D32_SFLOAT | vk::Format::D16_UNORM | vk::Format::X8_D24_UNORM_PACK32 => vk::ImageAspectFlags::DEPTH,
        _ => vk::ImageAspectFlags::COLOR,
    }
}

/// A compute pipeline with its single descriptor set layout and push-constant range.
pub struct ComputePipeline {
    /// The pipeline.
    pub pipeline: vk::Pipeline,
    /// Its layout: one set, one push-constant range.
    pub layout: vk::PipelineLayout,
    /// The layout of its one descriptor set.
    pub set_layout: vk::DescriptorSetLayout,
    /// (descriptor type, count) of bindings 0, 1, ...: what one set of it holds.
    bindings: Vec<(vk::DescriptorType, u32)>,
    push_size: u32,
}

impl ComputePipeline {
    /// No pipeline (destroying it does nothing): a placeholder until the real one is made.
    #[cfg(feature = "harness")]
    pub(crate) fn null() -> Self {
        Self {
            pipeline: vk::Pipeline::null(),
            layout: vk::PipelineLayout::null(),
            set_layout: vk::DescriptorSetLayout::null(),
            bindings: Vec::new(),
            push_size: 0,
        }
    }

    /// Builds the pipeline from embedded SPIR-V; `bindings` are (descriptor type, count) of
    /// bindings 0, 1, ...; `specialization` gives (constant_id, value) of specialisation
    /// constants as 32-bit words (booleans as 0 or 1).
    pub fn new(
        device: &ash::Device,
        spirv: &[u32],
        bindings: &[(vk::DescriptorType, u32)],
        push_size: u32,
        immutable_sampler: Option<vk::Sampler>,
        specialization: &[(u32, u32)],
    ) -> Result<Self> {
        let samplers: Vec<vk::Sampler> = immutable_sampler.into_iter().collect();
        let binding_infos: Vec<_> = bindings
            .iter()
            .enumerate()
            .map(|(i, &(ty, count))| {
                let b = vk::DescriptorSetLayoutBinding::default()
                    .binding(i as u32)
                    .descriptor_type(ty)
                    .descriptor_count(count)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE);
                if ty == vk::DescriptorType::COMBINED_IMAGE_SAMPLER && !samplers.is_empty() {
                    // One immutable sampler repeated for each array element.
                    b.immutable_samplers(&samplers[..1])
                } else {
                    b
                }
            })
            .collect();
        let set_layout = unsafe {
            device.create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&binding_infos),
                None,
            )
        }
        .vk("vkCreateDescriptorSetLayout")?;
        let ranges = [vk::PushConstantRange { stage_flags: vk::ShaderStageFlags::COMPUTE, offset: 0, size: push_size }];
        let set_layouts = [set_layout];
        let mut layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if push_size > 0 {
            layout_info = layout_info.push_constant_ranges(&ranges);
        }
        let layout = match unsafe { device.create_pipeline_layout(&layout_info, None) } {
            Ok(l) => l,
            Err(result) => {
                unsafe { device.destroy_descriptor_set_layout(set_layout, None) };
                return Err(crate::Error::Vulkan { call: "vkCreatePipelineLayout", result });
            }
        };
        let pipeline = create_compute_pipeline(device, spirv, layout, specialization);
        match pipeline {
            Ok(pipeline) => Ok(Self { pipeline, layout, set_layout, bindings: bindings.to_vec(), push_size }),
            Err(e) => {
                unsafe {
                    device.destroy_pipeline_layout(layout, None);
                    device.destroy_descriptor_set_layout(set_layout, None);
                }
                Err(e)
            }
        }
    }

    /// Binds the pipeline and `set`, pushes `push` and dispatches enough workgroups of
    /// `group` x `group` invocations to cover `extent`.
    pub fn dispatch(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        push: &[u8],
        extent: vk::Extent2D,
        group: u32,
    ) {
        self.bind(device, cmd, set, push);
        unsafe { device.cmd_dispatch(cmd, extent.width.div_ceil(group), extent.height.div_ceil(group), 1) };
    }

    /// Binds the pipeline and `set`, pushes `push` and dispatches the workgroup counts that
    /// `buffer` holds at `offset` (written by an earlier pass: `vkCmdDispatchIndirect`).
    pub fn dispatch_indirect(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        set: vk::DescriptorSet,
        push: &[u8],
        buffer: vk::Buffer,
        offset: u64,
    ) {
        self.bind(device, cmd, set, push);
        unsafe { device.cmd_dispatch_indirect(cmd, buffer, offset) };
    }

    fn bind(&self, device: &ash::Device, cmd: vk::CommandBuffer, set: vk::DescriptorSet, push: &[u8]) {
        debug_assert_eq!(push.len() as u32, self.push_size);
        unsafe {
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout, 0, &[set], &[]);
            if !push.is_empty() {
                device.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::COMPUTE, 0, push);
            }
        }
    }

    /// Destroys pipeline, layout and set layout.
    pub fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

fn create_compute_pipeline(
    device: &ash::Device,
    spirv: &[u32],
    layout: vk::PipelineLayout,
    specialization: &[(u32, u32)],
) -> Result<vk::Pipeline> {
    let module = unsafe { device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(spirv), None) }
        .vk("vkCreateShaderModule")?;
    let entries: Vec<vk::SpecializationMapEntry> = (0u32..)
        .zip(specialization)
        .map(|(i, &(constant_id, _))| vk::SpecializationMapEntry { constant_id, offset: 4 * i, size: 4 })
        .collect();
    let data: Vec<u8> = specialization.iter().flat_map(|(_, v)| v.to_le_bytes()).collect();
    let specialization_info = vk::SpecializationInfo::default().map_entries(&entries).data(&data);
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(c"main")
        .specialization_info(&specialization_info);
    let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout);
    let result = unsafe { device.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) };
    unsafe { device.destroy_shader_module(module, None) };
    result.map(|p| p[0]).map_err(|(_, result)| crate::Error::Vulkan { call: "vkCreateComputePipelines", result })
}

/// Views a plain-old-data push-constant struct as bytes. `T` must be `#[repr(C)]` with only
/// 4-byte scalar fields (no padding).
pub fn as_bytes<T: Copy>(value: &T) -> &[u8] {
    // SAFETY: T is a #[repr(C)] struct of f32/u32/i32 fields without padding (checked by the
    // callers' size assertions); reading it as bytes is defined.
    unsafe { std::slice::from_raw_parts((value as *const T).cast::<u8>(), std::mem::size_of::<T>()) }
}

/// One image descriptor to write: `binding[array_element]` of a set.
#[derive(Clone, Copy, Debug)]
pub struct ImageDescriptor {
    /// The binding number.
    pub binding: u32,
    /// Index in an arrayed binding (0 otherwise).
    pub array_element: u32,
    /// Storage image, sampled image or combined image sampler.
    pub ty: vk::DescriptorType,
    /// The view.
    pub view: vk::ImageView,
    /// The layout the image is in when the set is used.
    pub layout: vk::ImageLayout,
}

/// Writes image descriptors into `set` in one `vkUpdateDescriptorSets` call.
pub fn write_image_descriptors(device: &ash::Device, set: vk::DescriptorSet, descriptors: &[ImageDescriptor]) {
    let infos: Vec<[vk::DescriptorImageInfo; 1]> = descriptors
        .iter()
        .map(|d| [vk::DescriptorImageInfo { sampler: vk::Sampler::null(), image_view: d.view, image_layout: d.layout }])
        .collect();
    let writes: Vec<_> = descriptors
        .iter()
        .zip(&infos)
        .map(|(d, info)| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(d.binding)
                .dst_array_element(d.array_element)
                .descriptor_type(d.ty)
                .image_info(info)
        })
        .collect();
    unsafe { device.update_descriptor_sets(&writes, &[]) };
}

/// A descriptor pool sized for `sets` sets holding `per_type` descriptors in all.
pub fn create_descriptor_pool(
    device: &ash::Device,
    max_sets: u32,
    per_type: &[(vk::DescriptorType, u32)],
) -> Result<vk::DescriptorPool> {
    let sizes: Vec<_> = per_type
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|&(ty, descriptor_count)| vk::DescriptorPoolSize { ty, descriptor_count })
        .collect();
    let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(&sizes);
    unsafe { device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")
}

/// A descriptor pool reserved for a known list of sets, which refuses, as a strict driver
/// would, any allocation beyond what it reserved: a pool sized by hand cannot come out too
/// small on one driver and pass on another that does not enforce pool sizes.
pub struct DescriptorPool {
    /// The pool.
    pub pool: vk::DescriptorPool,
    sets_left: u32,
    descriptors_left: Vec<(vk::DescriptorType, u32)>,
}

impl DescriptorPool {
    /// No pool (destroying it does nothing).
    pub(crate) fn null() -> Self {
        Self { pool: vk::DescriptorPool::null(), sets_left: 0, descriptors_left: Vec::new() }
    }

    /// A pool for `count` sets of each pipeline's layout, `(pipeline, count)`.
    pub fn for_sets(device: &ash::Device, sets: &[(&ComputePipeline, u32)]) -> Result<Self> {
        let mut descriptors_left: Vec<(vk::DescriptorType, u32)> = Vec::new();
        for &(pipeline, count) in sets {
            for &(ty, n) in &pipeline.bindings {
                match descriptors_left.iter_mut().find(|(t, _)| *t == ty) {
                    Some((_, total)) => *total += n * count,
                    None => descriptors_left.push((ty, n * count)),
                }
            }
        }
        let sets_left = sets.iter().map(|&(_, count)| count).sum();
        let pool = create_descriptor_pool(device, sets_left, &descriptors_left)?;
        Ok(Self { pool, sets_left, descriptors_left })
    }

    /// Allocates one set of `pipeline`'s layout; `ERROR_OUT_OF_POOL_MEMORY` when the set was
    /// not among those reserved.
    pub fn allocate(&mut self, device: &ash::Device, pipeline: &ComputePipeline) -> Result<vk::DescriptorSet> {
        let out_of_pool =
            crate::Error::Vulkan { call: "vkAllocateDescriptorSets", result: vk::Result::ERROR_OUT_OF_POOL_MEMORY };
        if self.sets_left == 0 {
            return Err(out_of_pool);
        }
        let mut left = self.descriptors_left.clone();
        for &(ty, n) in &pipeline.bindings {
            match left.iter_mut().find(|(t, _)| *t == ty) {
                Some((_, total)) if *total >= n => *total -= n,
                _ => return Err(out_of_pool),
            }
        }
        let set = allocate_set(device, self.pool, pipeline.set_layout)?;
        self.descriptors_left = left;
        self.sets_left -= 1;
        Ok(set)
    }

    /// Destroys the pool (and with it every set allocated from it).
    pub fn destroy(&self, device: &ash::Device) {
        unsafe { device.destroy_descriptor_pool(self.pool, None) };
    }
}

/// Allocates one set of `layout` from `pool`.
pub fn allocate_set(
    device: &ash::Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
) -> Result<vk::DescriptorSet> {
    let layouts = [layout];
    let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&layouts);
    unsafe { device.allocate_descriptor_sets(&info) }.map(|s| s[0]).vk("vkAllocateDescriptorSets")
}

/// Writes a buffer descriptor of type `ty` (`range` bytes at `offset`) into `binding` of `set`.
pub fn write_buffer_descriptor(
    device: &ash::Device,
    set: vk::DescriptorSet,
    binding: u32,
    ty: vk::DescriptorType,
    buffer: vk::Buffer,
    offset: u64,
    range: u64,
) {
    let info = [vk::DescriptorBufferInfo { buffer, offset, range }];
    let write = vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(ty)
        .buffer_info(&info);
    unsafe { device.update_descriptor_sets(&[write], &[]) };
}

/// A global memory barrier: everything `from` wrote is visible to `to`.
pub fn cmd_memory_barrier(device: &ash::Device, cmd: vk::CommandBuffer, from: ImageAccess, to: ImageAccess) {
    let barrier = vk::MemoryBarrier2::default()
        .src_stage_mask(from.stage)
        .src_access_mask(from.access)
        .dst_stage_mask(to.stage)
        .dst_access_mask(to.access);
    let dep = vk::DependencyInfo::default().memory_barriers(std::slice::from_ref(&barrier));
    unsafe { device.cmd_pipeline_barrier2(cmd, &dep) };
}
