//! The engine-facing module: [`Mssao`] owns its pipelines, descriptor sets, images and
//! barriers, and records one frame of MSSAO into the engine's command buffer.
//!
//! ## The frame (what [`Mssao::record`] records)
//!
//! ```text
//! engine depth + normal ─► downsample ► chain 1 ► downsample ► chain 2 … chain L-1
//! chain L-1            ─► coarse level L-1 ─► AO L-1 (max, avg, count)
//! chain i, chain+AO i+1 ─► coarse level i  ─► AO i            (i = L-2 … 1)
//! engine depth + normal, chain+AO 1, history[read] ─► finest level ─► output, history[write]
//! ```
//!
//! Every arrow is a compute dispatch followed by one compute-to-compute memory barrier.

use crate::error::{Error, Result, VkContext};
use crate::frame::{FrameConstants, FrameInputs, LevelPush};
use crate::gpu::{self, ComputePipeline, GpuImage, ImageAccess};
use crate::passes::{self, coarse_level, downsample, finest_level};
use crate::settings::{LevelChoice, Settings};
use ash::vk;

/// Format of the output image: one 16-bit float channel (AO or accessibility in [0, 1]).
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R16_SFLOAT;
/// Format of the downsampled G-buffer chain: eye depth bits + octahedral normal.
pub const CHAIN_FORMAT: vk::Format = vk::Format::R32G32_UINT;
/// Format of each coarse level's (max, average, count).
pub const LEVEL_AO_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Format of the two history images: packed occlusion and eye depth.
pub const HISTORY_FORMAT: vk::Format = vk::Format::R32_UINT;

/// Depth formats the module samples.
pub const DEPTH_FORMATS: &[vk::Format] =
    &[vk::Format::D32_SFLOAT, vk::Format::D16_UNORM, vk::Format::X8_D24_UNORM_PACK32];
/// Normal formats the module decodes: float and snorm as they are, unorm as `n * 2 - 1`.
pub const NORMAL_FORMATS: &[vk::Format] = &[
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::A2B10G10R10_UNORM_PACK32,
    vk::Format::R8G8B8A8_UNORM,
    vk::Format::R8G8B8A8_SNORM,
];

/// The engine's device. The device must have been created with Vulkan 1.3's
/// `synchronization2` feature enabled; the module records only compute work, on whatever
/// queue the engine submits the command buffer to (it must support compute).
#[derive(Clone, Copy)]
pub struct DeviceContext<'a> {
    /// The instance the device came from.
    pub instance: &'a ash::Instance,
    /// The physical device.
    pub physical_device: vk::PhysicalDevice,
    /// The logical device.
    pub device: &'a ash::Device,
}

/// What the module is created for.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// Full-resolution extent of the inputs and the output.
    pub extent: vk::Extent2D,
    /// How many frames the engine has in flight (1 to 8).
    pub frames_in_flight: u32,
    /// Format of the engine's depth image (one of [`DEPTH_FORMATS`]).
    pub depth_format: vk::Format,
    /// Format of the engine's normal image (one of [`NORMAL_FORMATS`]); `None` when the engine
    /// has no normals and the module reconstructs them from depth.
    pub normal_format: Option<vk::Format>,
    /// How the engine reads the output after `record`: the module leaves it in this state and
    /// waits for these accesses before writing it again.
    pub output_access: ImageAccess,
    /// The settings.
    pub settings: Settings,
}

/// The output of one frame: the image and the state `record` left it in.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    /// The image ([`OUTPUT_FORMAT`], full resolution).
    pub image: vk::Image,
    /// Its view.
    pub view: vk::ImageView,
    /// Its state after the recorded work: [`Config::output_access`]. The engine's commands
    /// after `record` in submission order may read it in that state without a barrier.
    pub access: ImageAccess,
}

/// One pass's GPU time.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTiming {
    /// `downsample N`, `level N` or `finest`.
    pub name: String,
    /// Milliseconds between the timestamps around it.
    pub ms: f64,
}

/// The module's images for read-back: debug views and tests. All are in GENERAL, last written
/// by compute shaders, after `record`.
pub struct DebugImages<'a> {
    /// Chain levels 1..L-1 ([`CHAIN_FORMAT`]).
    pub chain: &'a [GpuImage],
    /// (max, average, count) of levels 1..L-1 ([`LEVEL_AO_FORMAT`]).
    pub level_ao: &'a [GpuImage],
    /// The history written by the last `record` ([`HISTORY_FORMAT`]).
    pub history: &'a GpuImage,
}

/// Images whose size follows the extent.
struct ExtentImages {
    chain: Vec<GpuImage>,
    level_ao: Vec<GpuImage>,
    history: Vec<GpuImage>,
    output: Option<GpuImage>,
}

impl ExtentImages {
    fn all(&self) -> impl Iterator<Item = &GpuImage> {
        self.chain.iter().chain(&self.level_ao).chain(&self.history).chain(&self.output)
    }
}

/// Per frame in flight: its descriptor sets and the engine views they point at.
struct FrameSlot {
    downsample: Vec<vk::DescriptorSet>,
    coarse: Vec<vk::DescriptorSet>,
    finest: vk::DescriptorSet,
    bound_inputs: Option<(vk::ImageView, vk::ImageView)>,
    timestamps_written: bool,
}

/// The MSSAO engine module. See the crate docs for the integration contract.
pub struct Mssao {
    device: ash::Device,
    memory_properties: vk::PhysicalDeviceMemoryProperties,
    config: Config,
    levels: LevelChoice,
    timestamp_period_ns: f64,
    sampler: vk::Sampler,
    downsample: Option<ComputePipeline>,
    coarse: Option<ComputePipeline>,
    finest: Option<ComputePipeline>,
    uniforms: vk::Buffer,
    uniform_memory: vk::DeviceMemory,
    uniform_mapped: *mut u8,
    uniform_stride: u64,
    dummy_chain: Option<GpuImage>,
    dummy_ao: Option<GpuImage>,
    images: ExtentImages,
    pool: vk::DescriptorPool,
    slots: Vec<FrameSlot>,
    queries: vk::QueryPool,
    /// Module images still in UNDEFINED (just created): the next record transitions them.
    images_fresh: bool,
    /// Whether the output has been handed to the engine (and may be read in output_access).
    output_handed_out: bool,
    history_read: u32,
    history_valid: bool,
}

// The mapped pointer is only touched through &mut self.
unsafe impl Send for Mssao {}

impl Mssao {
    /// Creates the module: validates the settings and formats against the device, creates the
    /// pipelines, the images for `config.extent` and one set of descriptors per frame in
    /// flight. On error nothing is left behind.
    pub fn new(ctx: &DeviceContext, config: &Config) -> Result<Self> {
        config.settings.validate()?;
        if !(1..=8).contains(&config.frames_in_flight) {
            return Err(Error::InvalidSetting {
                name: "frames_in_flight",
                value: config.frames_in_flight.to_string(),
                expected: "1 to 8",
            });
        }
        check_device(ctx, config)?;
        let props = unsafe { ctx.instance.get_physical_device_properties(ctx.physical_device) };
        check_extent(config.extent, &props.limits)?;
        let memory_properties = unsafe { ctx.instance.get_physical_device_memory_properties(ctx.physical_device) };
        let levels = config.settings.choose_levels(config.extent.width, config.extent.height);
        log::info!("mssao: {}x{}, {}", config.extent.width, config.extent.height, levels.reason);
        let align = props.limits.min_uniform_buffer_offset_alignment.max(1);
        let mut module = Self {
            device: ctx.device.clone(),
            memory_properties,
            config: *config,
            levels,
            timestamp_period_ns: f64::from(props.limits.timestamp_period),
            sampler: vk::Sampler::null(),
            downsample: None,
            coarse: None,
            finest: None,
            uniforms: vk::Buffer::null(),
            uniform_memory: vk::DeviceMemory::null(),
            uniform_mapped: std::ptr::null_mut(),
            uniform_stride: (std::mem::size_of::<FrameConstants>() as u64).div_ceil(align) * align,
            dummy_chain: None,
            dummy_ao: None,
            images: ExtentImages { chain: Vec::new(), level_ao: Vec::new(), history: Vec::new(), output: None },
            pool: vk::DescriptorPool::null(),
            slots: Vec::new(),
            queries: vk::QueryPool::null(),
            images_fresh: true,
            output_handed_out: false,
            history_read: 0,
            history_valid: false,
        };
        match module.create_persistent().and_then(|()| module.create_extent_resources()) {
            Ok(()) => Ok(module),
            Err(e) => {
                module.destroy_all();
                Err(e)
            }
        }
    }

    /// The level count in use and why it was chosen.
    pub fn levels(&self) -> &LevelChoice {
        &self.levels
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.config.settings
    }

    /// The full-resolution extent.
    pub fn extent(&self) -> vk::Extent2D {
        self.config.extent
    }

    /// Bytes of device memory the module's images hold (chain, per-level AO, history, output).
    pub fn memory_bytes(&self) -> u64 {
        self.images.all().chain(&self.dummy_chain).chain(&self.dummy_ao).map(|i| i.bytes).sum()
    }

    /// The module's intermediate images after the last `record`, for debug views and tests.
    pub fn debug_images(&self) -> DebugImages<'_> {
        DebugImages {
            chain: &self.images.chain,
            level_ao: &self.images.level_ao,
            // `record` flips the read index after writing: the last written is the next read.
            history: &self.images.history[self.history_read as usize],
        }
    }

    /// The output image (as [`Output`] describes it after `record`); `None` after a failed
    /// resize.
    pub fn output_image(&self) -> Option<&GpuImage> {
        self.images.output.as_ref()
    }

    /// Rebuilds what depends on the extent (images, descriptor sets) and drops the history.
    /// The caller must ensure no submitted work that used the module is still executing (the
    /// engine waits for its frames on resize anyway); the module does not wait.
    pub fn resize(&mut self, extent: vk::Extent2D) -> Result<()> {
        self.update(extent, self.config.settings)
    }

    /// Changes the settings; rebuilds the images if the level count changes. Same rule as
    /// [`Mssao::resize`] about work in flight.
    pub fn set_settings(&mut self, settings: Settings) -> Result<()> {
        self.update(self.config.extent, settings)
    }

    fn update(&mut self, extent: vk::Extent2D, settings: Settings) -> Result<()> {
        settings.validate()?;
        if extent.width == 0 || extent.height == 0 {
            return Err(Error::InvalidExtent {
                width: extent.width,
                height: extent.height,
                reason: "both sides must be at least 1",
            });
        }
        let levels = settings.choose_levels(extent.width, extent.height);
        let old_constants = specialization(&self.config);
        let rebuild = extent != self.config.extent || levels.count != self.levels.count;
        self.config.extent = extent;
        self.config.settings = settings;
        self.levels = levels;
        self.history_valid = false;
        let respecialise = specialization(&self.config) != old_constants;
        if rebuild || respecialise {
            log::info!("mssao: rebuilding for {}x{}, {}", extent.width, extent.height, self.levels.reason);
            self.destroy_extent_resources();
            // The descriptor sets come from the pipelines' set layouts: rebuilt together.
            let rebuilt = if respecialise {
                self.destroy_pipelines();
                self.create_pipelines().and_then(|()| self.create_extent_resources())
            } else {
                self.create_extent_resources()
            };
            if let Err(e) = rebuilt {
                // Leave the module empty but destroyable; record refuses until a good resize.
                self.destroy_extent_resources();
                return Err(e);
            }
        }
        Ok(())
    }

    /// Records one frame into `cmd` (which must be in the recording state, outside a render
    /// pass). Barriers: the inputs are taken from their `last_access` to compute sampled
    /// reads and left in SHADER_READ_ONLY_OPTIMAL (compute, sampled read); the output is left in
    /// [`Config::output_access`]. Nothing waits on the device. On error nothing is recorded.
    pub fn record(&mut self, cmd: vk::CommandBuffer, inputs: &FrameInputs) -> Result<Output> {
        self.check_inputs(inputs)?;
        let extent = self.config.extent;
        let levels = self.levels.count;
        let constants =
            FrameConstants::new(&self.config.settings, extent, levels, inputs, self.history_valid, self.history_read)?;
        let slot_index = inputs.frame_index;
        self.write_constants(slot_index, &constants);
        self.bind_inputs(slot_index, inputs);
        let device = &self.device;
        let timestamps = self.config.settings.timestamps;
        let query_base = slot_index as u32 * self.queries_per_slot();
        let mut query = query_base;
        let mut stamp = |stage: vk::PipelineStageFlags2| {
            if timestamps {
                unsafe { device.cmd_write_timestamp2(cmd, stage, self.queries, query) };
                query += 1;
            }
        };
        if timestamps {
            unsafe { device.cmd_reset_query_pool(cmd, self.queries, query_base, self.queries_per_slot()) };
        }

        self.record_entry_barriers(cmd, inputs);
        stamp(vk::PipelineStageFlags2::COMPUTE_SHADER);
        let slot = &self.slots[slot_index];
        let extents = crate::reference::level_extents(extent.width, extent.height, levels);
        let (downsample_pipeline, coarse_pipeline, finest_pipeline) = (
            self.downsample.as_ref().expect("created"),
            self.coarse.as_ref().expect("created"),
            self.finest.as_ref().expect("created"),
        );
        let levels = levels as usize;
        // Every pass but the last is followed by a barrier: the next pass reads what it wrote.
        let mut run = |pipeline: &ComputePipeline, set, push: LevelPush, group, last: bool| {
            let dst = vk::Extent2D { width: push.dst_extent[0], height: push.dst_extent[1] };
            pipeline.dispatch(device, cmd, set, gpu::as_bytes(&push), dst, group);
            if !last {
                gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
            }
            stamp(vk::PipelineStageFlags2::COMPUTE_SHADER);
        };
        for level in 1..levels {
            let push = LevelPush::downsample(level, extents[level], extents[level - 1]);
            run(downsample_pipeline, slot.downsample[level - 1], push, downsample::GROUP, false);
        }
        for level in (1..levels).rev() {
            let push = LevelPush::ao(level, extents[level], extents.get(level + 1).copied());
            run(coarse_pipeline, slot.coarse[level - 1], push, coarse_level::GROUP, false);
        }
        run(
            finest_pipeline,
            slot.finest,
            LevelPush::ao(0, extents[0], extents.get(1).copied()),
            finest_level::GROUP,
            true,
        );

        let output = self.images.output.as_ref().expect("created");
        gpu::cmd_barriers(
            device,
            cmd,
            &[gpu::image_barrier(
                output.image,
                vk::ImageAspectFlags::COLOR,
                ImageAccess::COMPUTE_STORAGE,
                self.config.output_access,
            )],
        );
        let result = Output { image: output.image, view: output.view, access: self.config.output_access };
        self.slots[slot_index].timestamps_written = timestamps;
        self.output_handed_out = true;
        self.images_fresh = false;
        self.history_read = 1 - self.history_read;
        self.history_valid = self.config.settings.temporal_weight.is_some();
        Ok(result)
    }

    /// GPU times of the passes of the last frame recorded in `frame_index`, if timestamps are
    /// on and that frame has finished; `None` otherwise. Never waits.
    pub fn timings(&self, frame_index: usize) -> Result<Option<Vec<PassTiming>>> {
        let Some(slot) = self.slots.get(frame_index) else {
            return Err(Error::InvalidInput(format!("frame index {frame_index} >= frames in flight")));
        };
        if !slot.timestamps_written {
            return Ok(None);
        }
        let n = self.queries_per_slot() as usize;
        let mut stamps = vec![0u64; n];
        let first = frame_index as u32 * n as u32;
        match unsafe {
            self.device.get_query_pool_results(self.queries, first, &mut stamps, vk::QueryResultFlags::TYPE_64)
        } {
            Ok(()) => {}
            Err(vk::Result::NOT_READY) => return Ok(None),
            Err(result) => return Err(Error::Vulkan { call: "vkGetQueryPoolResults", result }),
        }
        let levels = self.levels.count as usize;
        let names = (1..levels)
            .map(|l| format!("downsample {l}"))
            .chain((1..levels).rev().map(|l| format!("level {l}")))
            .chain(std::iter::once("finest".to_string()));
        Ok(Some(
            names
                .zip(stamps.windows(2))
                .map(|(name, w)| PassTiming {
                    name,
                    ms: (w[1].wrapping_sub(w[0])) as f64 * self.timestamp_period_ns * 1e-6,
                })
                .collect(),
        ))
    }

    /// Destroys every Vulkan object the module owns. The caller must ensure the GPU is done with
    /// all work that used it.
    pub fn destroy(mut self) {
        self.destroy_all();
    }

    fn queries_per_slot(&self) -> u32 {
        2 * self.levels.count
    }

    fn check_inputs(&self, inputs: &FrameInputs) -> Result<()> {
        if inputs.frame_index >= self.slots.len() {
            return Err(Error::InvalidInput(format!(
                "frame_index {} but the module was created for {} frames in flight",
                inputs.frame_index,
                self.slots.len()
            )));
        }
        if self.images.output.is_none() {
            return Err(Error::InvalidInput("the module has no images: the last resize failed".into()));
        }
        let normal_format = inputs.normal.map(|n| n.format);
        if inputs.depth.format != self.config.depth_format || normal_format != self.config.normal_format {
            return Err(Error::InvalidInput(format!(
                "input formats {:?}/{:?} differ from the configured {:?}/{:?}",
                inputs.depth.format, normal_format, self.config.depth_format, self.config.normal_format
            )));
        }
        if inputs.depth.view == vk::ImageView::null() || inputs.normal.is_some_and(|n| n.view == vk::ImageView::null())
        {
            return Err(Error::InvalidInput("null input image view".into()));
        }
        Ok(())
    }

    fn write_constants(&mut self, slot: usize, constants: &FrameConstants) {
        // SAFETY: the mapping covers every slot; the engine guarantees the GPU is done with
        // this slot's previous frame (FrameInputs::frame_index).
        unsafe {
            let dst = self.uniform_mapped.add(slot * self.uniform_stride as usize);
            std::ptr::copy_nonoverlapping(
                gpu::as_bytes(constants).as_ptr(),
                dst,
                std::mem::size_of::<FrameConstants>(),
            );
        }
    }

    fn bind_inputs(&mut self, slot_index: usize, inputs: &FrameInputs) {
        // Without normals the depth view fills the normal binding: the shaders declare it, so
        // it must be valid, and they do not read it (they reconstruct normals from depth).
        let views = (inputs.depth.view, inputs.normal.map_or(inputs.depth.view, |n| n.view));
        let slot = &mut self.slots[slot_index];
        if slot.bound_inputs == Some(views) {
            return;
        }
        // Every downsample set: the shader declares the inputs even where a level reads the
        // chain instead, and a declared descriptor must be valid.
        for &set in slot.downsample.iter().chain([&slot.finest]) {
            passes::write_engine_inputs(&self.device, set, views.0, views.1);
        }
        slot.bound_inputs = Some(views);
    }

    fn record_entry_barriers(&self, cmd: vk::CommandBuffer, inputs: &FrameInputs) {
        let color = vk::ImageAspectFlags::COLOR;
        let mut barriers = vec![gpu::image_barrier(
            inputs.depth.image,
            gpu::aspect_of(inputs.depth.format),
            inputs.depth.last_access,
            ImageAccess::COMPUTE_SAMPLED,
        )];
        if let Some(normal) = inputs.normal {
            barriers.push(gpu::image_barrier(normal.image, color, normal.last_access, ImageAccess::COMPUTE_SAMPLED));
        }
        let output = self.images.output.as_ref().expect("created");
        // The output's old contents are never read: discard them, but only after the engine's
        // reads of the last frame's output are done.
        let engine_reads = if self.output_handed_out && !self.images_fresh {
            ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..self.config.output_access }
        } else {
            FRESH
        };
        barriers.push(gpu::image_barrier(output.image, color, engine_reads, ImageAccess::COMPUTE_STORAGE));
        if self.images_fresh {
            let fresh = self.images.chain.iter().chain(&self.images.level_ao).chain(&self.images.history);
            let dummies = self.dummy_chain.iter().chain(&self.dummy_ao);
            for image in fresh.chain(dummies) {
                barriers.push(gpu::image_barrier(image.image, color, FRESH, ImageAccess::COMPUTE_STORAGE));
            }
        }
        gpu::cmd_barriers(&self.device, cmd, &barriers);
        if !self.images_fresh {
            // Last frame's passes read and wrote the module's images: order this frame after.
            gpu::cmd_memory_barrier(&self.device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
        }
    }

    /// The passes' pipelines, specialised for the configuration.
    fn create_pipelines(&mut self) -> Result<()> {
        let constants = specialization(&self.config);
        self.downsample = Some(downsample::pipeline(&self.device, self.sampler, &constants)?);
        self.coarse = Some(coarse_level::pipeline(&self.device, &constants)?);
        self.finest = Some(finest_level::pipeline(&self.device, self.sampler, &constants)?);
        Ok(())
    }

    fn destroy_pipelines(&mut self) {
        for pipeline in [self.downsample.take(), self.coarse.take(), self.finest.take()].into_iter().flatten() {
            pipeline.destroy(&self.device);
        }
    }

    fn create_persistent(&mut self) -> Result<()> {
        let device = &self.device;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE);
        self.sampler = unsafe { device.create_sampler(&sampler_info, None) }.vk("vkCreateSampler")?;
        self.create_pipelines()?;
        let device = &self.device;

        let size = self.uniform_stride * u64::from(self.config.frames_in_flight);
        let info = vk::BufferCreateInfo::default().size(size).usage(vk::BufferUsageFlags::UNIFORM_BUFFER);
        self.uniforms = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let req = unsafe { device.get_buffer_memory_requirements(self.uniforms) };
        let host = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        let type_index = gpu::memory_type(&self.memory_properties, req.memory_type_bits, host)
            .ok_or(Error::MissingFeature("a host-visible coherent memory type for uniforms"))?;
        let alloc = vk::MemoryAllocateInfo::default().allocation_size(req.size).memory_type_index(type_index);
        self.uniform_memory = unsafe { device.allocate_memory(&alloc, None) }.vk("vkAllocateMemory")?;
        unsafe { device.bind_buffer_memory(self.uniforms, self.uniform_memory, 0) }.vk("vkBindBufferMemory")?;
        self.uniform_mapped =
            unsafe { device.map_memory(self.uniform_memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()) }
                .vk("vkMapMemory")?
                .cast();

        let one = vk::Extent2D { width: 1, height: 1 };
        self.dummy_chain = Some(self.image(CHAIN_FORMAT, one, vk::ImageUsageFlags::empty())?);
        self.dummy_ao = Some(self.image(LEVEL_AO_FORMAT, one, vk::ImageUsageFlags::empty())?);
        Ok(())
    }

    fn image(&self, format: vk::Format, extent: vk::Extent2D, extra: vk::ImageUsageFlags) -> Result<GpuImage> {
        // Transfer usage lets debug views read the images back and tests plant history texels.
        let usage = vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::TRANSFER_SRC
            | vk::ImageUsageFlags::TRANSFER_DST
            | extra;
        GpuImage::new(&self.device, &self.memory_properties, format, extent, usage)
    }

    fn create_extent_resources(&mut self) -> Result<()> {
        let extent = self.config.extent;
        let levels = self.levels.count;
        let extents = crate::reference::level_extents(extent.width, extent.height, levels);
        for &(width, height) in &extents[1..] {
            let e = vk::Extent2D { width, height };
            let chain = self.image(CHAIN_FORMAT, e, vk::ImageUsageFlags::empty())?;
            self.images.chain.push(chain);
            let ao = self.image(LEVEL_AO_FORMAT, e, vk::ImageUsageFlags::empty())?;
            self.images.level_ao.push(ao);
        }
        for _ in 0..2 {
            let history = self.image(HISTORY_FORMAT, extent, vk::ImageUsageFlags::empty())?;
            self.images.history.push(history);
        }
        self.images.output = Some(self.image(OUTPUT_FORMAT, extent, vk::ImageUsageFlags::SAMPLED)?);

        let frames = self.config.frames_in_flight;
        let coarse_sets = levels - 1;
        let sets_per_slot = 2 * coarse_sets + 1;
        self.pool = gpu::create_descriptor_pool(
            &self.device,
            frames * sets_per_slot,
            &[
                (vk::DescriptorType::UNIFORM_BUFFER, frames * sets_per_slot),
                (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, frames * 4),
                (vk::DescriptorType::STORAGE_IMAGE, frames * (2 * coarse_sets + 4 * coarse_sets + 5)),
            ],
        )?;
        let query_info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(frames * self.queries_per_slot());
        self.queries = unsafe { self.device.create_query_pool(&query_info, None) }.vk("vkCreateQueryPool")?;
        for slot in 0..frames {
            let frame_slot = self.create_slot(slot as u64)?;
            self.slots.push(frame_slot);
        }
        self.images_fresh = true;
        self.output_handed_out = false;
        self.history_valid = false;
        self.history_read = 0;
        Ok(())
    }

    fn create_slot(&self, slot: u64) -> Result<FrameSlot> {
        let device = &self.device;
        let levels = self.levels.count as usize;
        let (dummy_chain, dummy_ao) =
            (self.dummy_chain.as_ref().expect("created"), self.dummy_ao.as_ref().expect("created"));
        let chain = |level: usize| self.images.chain.get(level.wrapping_sub(1)).unwrap_or(dummy_chain).view;
        let level_ao = |level: usize| self.images.level_ao.get(level.wrapping_sub(1)).unwrap_or(dummy_ao).view;
        let uniform = |set| {
            gpu::write_uniform_descriptor(
                device,
                set,
                0,
                self.uniforms,
                slot * self.uniform_stride,
                std::mem::size_of::<FrameConstants>() as u64,
            )
        };
        let mut frame_slot = FrameSlot {
            downsample: Vec::new(),
            coarse: Vec::new(),
            finest: vk::DescriptorSet::null(),
            bound_inputs: None,
            timestamps_written: false,
        };
        for level in 1..levels {
            // chain(0) is the dummy: level 1 reads the engine's images instead.
            let set = gpu::allocate_set(device, self.pool, self.downsample.as_ref().expect("created").set_layout)?;
            uniform(set);
            downsample::write_images(device, set, chain(level - 1), chain(level));
            frame_slot.downsample.push(set);
            let set = gpu::allocate_set(device, self.pool, self.coarse.as_ref().expect("created").set_layout)?;
            uniform(set);
            coarse_level::write_images(
                device,
                set,
                chain(level),
                chain(level + 1),
                level_ao(level + 1),
                level_ao(level),
            );
            frame_slot.coarse.push(set);
        }
        let set = gpu::allocate_set(device, self.pool, self.finest.as_ref().expect("created").set_layout)?;
        uniform(set);
        let history = [self.images.history[0].view, self.images.history[1].view];
        finest_level::write_images(
            device,
            set,
            chain(1),
            level_ao(1),
            history,
            self.images.output.as_ref().expect("created").view,
        );
        frame_slot.finest = set;
        Ok(frame_slot)
    }

    fn destroy_extent_resources(&mut self) {
        unsafe { self.device.destroy_descriptor_pool(self.pool, None) };
        self.pool = vk::DescriptorPool::null();
        self.slots.clear();
        for image in self.images.all() {
            image.destroy(&self.device);
        }
        self.images = ExtentImages { chain: Vec::new(), level_ao: Vec::new(), history: Vec::new(), output: None };
        unsafe { self.device.destroy_query_pool(self.queries, None) };
        self.queries = vk::QueryPool::null();
    }

    fn destroy_all(&mut self) {
        self.destroy_extent_resources();
        self.destroy_pipelines();
        let device = &self.device;
        for image in [self.dummy_chain.take(), self.dummy_ao.take()].into_iter().flatten() {
            image.destroy(device);
        }
        unsafe {
            device.destroy_sampler(self.sampler, None);
            device.destroy_buffer(self.uniforms, None);
            device.free_memory(self.uniform_memory, None);
        }
        self.sampler = vk::Sampler::null();
        self.uniforms = vk::Buffer::null();
        self.uniform_memory = vk::DeviceMemory::null();
    }
}

/// The specialisation constants of every pass (`glsl/common.glsl`): finest-level samples,
/// normal encoding, blur, temporal filter.
fn specialization(config: &Config) -> [u32; 4] {
    let encoding = match config.normal_format {
        None => crate::frame::NORMALS_FROM_DEPTH,
        Some(vk::Format::A2B10G10R10_UNORM_PACK32 | vk::Format::R8G8B8A8_UNORM) => 1,
        Some(_) => 0,
    };
    let s = &config.settings;
    [s.finest_samples, encoding, u32::from(s.blur), u32::from(s.temporal_weight.is_some())]
}

/// The source of a newly created image's first barrier: contents discarded, ordered after all
/// earlier work (its memory may have belonged to images of an earlier extent).
const FRESH: ImageAccess = ImageAccess {
    stage: vk::PipelineStageFlags2::ALL_COMMANDS,
    access: vk::AccessFlags2::MEMORY_WRITE,
    layout: vk::ImageLayout::UNDEFINED,
};

fn check_extent(extent: vk::Extent2D, limits: &vk::PhysicalDeviceLimits) -> Result<()> {
    if extent.width == 0 || extent.height == 0 {
        return Err(Error::InvalidExtent {
            width: extent.width,
            height: extent.height,
            reason: "both sides must be at least 1",
        });
    }
    if extent.width > limits.max_image_dimension2_d || extent.height > limits.max_image_dimension2_d {
        return Err(Error::InvalidExtent {
            width: extent.width,
            height: extent.height,
            reason: "larger than the device's maxImageDimension2D",
        });
    }
    Ok(())
}

fn check_device(ctx: &DeviceContext, config: &Config) -> Result<()> {
    let instance = ctx.instance;
    let pd = ctx.physical_device;
    let props = unsafe { instance.get_physical_device_properties(pd) };
    if props.api_version < vk::API_VERSION_1_3 {
        return Err(Error::MissingFeature("Vulkan 1.3 (synchronization2)"));
    }
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
    unsafe { instance.get_physical_device_features2(pd, &mut f2) };
    if f13.synchronization2 == vk::FALSE {
        return Err(Error::MissingFeature("the synchronization2 feature"));
    }
    let limits = &props.limits;
    if limits.max_compute_work_group_invocations < 256
        || limits.max_compute_work_group_size[0] < 16
        || limits.max_compute_work_group_size[1] < 16
    {
        return Err(Error::MissingFeature("16x16 compute workgroups (256 invocations)"));
    }
    if limits.max_compute_shared_memory_size < 16 * 1024 {
        return Err(Error::MissingFeature("16 KiB of compute shared memory"));
    }
    if config.settings.timestamps && limits.timestamp_compute_and_graphics == vk::FALSE {
        return Err(Error::MissingFeature("timestamps on compute queues (timestampComputeAndGraphics)"));
    }
    let features =
        |format| unsafe { instance.get_physical_device_format_properties(pd, format) }.optimal_tiling_features;
    if !DEPTH_FORMATS.contains(&config.depth_format) {
        return Err(Error::UnsupportedFormat {
            input: "depth",
            format: config.depth_format,
            reason: "the module takes D32_SFLOAT, D16_UNORM or X8_D24_UNORM_PACK32",
        });
    }
    if !features(config.depth_format).contains(vk::FormatFeatureFlags::SAMPLED_IMAGE) {
        return Err(Error::UnsupportedFormat {
            input: "depth",
            format: config.depth_format,
            reason: "the device cannot sample it",
        });
    }
    if let Some(normal_format) = config.normal_format {
        if !NORMAL_FORMATS.contains(&normal_format) {
            return Err(Error::UnsupportedFormat {
                input: "normal",
                format: normal_format,
                reason:
                    "the module takes R16G16B16A16_SFLOAT, A2B10G10R10_UNORM_PACK32, R8G8B8A8_UNORM or R8G8B8A8_SNORM",
            });
        }
        if !features(normal_format).contains(vk::FormatFeatureFlags::SAMPLED_IMAGE) {
            return Err(Error::UnsupportedFormat {
                input: "normal",
                format: normal_format,
                reason: "the device cannot sample it",
            });
        }
    }
    for (format, what) in [
        (OUTPUT_FORMAT, "storage images of R16_SFLOAT (the output)"),
        (CHAIN_FORMAT, "storage images of R32G32_UINT"),
        (LEVEL_AO_FORMAT, "storage images of R16G16B16A16_SFLOAT"),
        (HISTORY_FORMAT, "storage images of R32_UINT"),
    ] {
        if !features(format).contains(vk::FormatFeatureFlags::STORAGE_IMAGE) {
            return Err(Error::MissingFeature(what));
        }
    }
    Ok(())
}
