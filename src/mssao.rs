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
use crate::frame::{FrameConstants, FrameInputs, FrameSequence, LevelPush};
use crate::gpu::{self, ComputePipeline, DescriptorPool, GpuImage, ImageAccess, ImageSpec};
use crate::passes::{self, Binding, EngineImage, ModuleImage, Pass, ShaderVariant, Step};
use crate::settings::{level_extents, LevelChoice, Settings};
use ash::vk;

/// Format of the output image: one 16-bit float channel (AO or accessibility in [0, 1]).
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R16_SFLOAT;
/// Format of the downsampled G-buffer chain: eye depth bits + octahedral normal.
pub(crate) const CHAIN_FORMAT: vk::Format = vk::Format::R32G32_UINT;
/// Format of each coarse level's (max, average, count).
pub(crate) const LEVEL_AO_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Format of the two history images: packed occlusion and eye depth.
pub(crate) const HISTORY_FORMAT: vk::Format = vk::Format::R32_UINT;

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
/// `synchronization2` feature enabled. The module records only compute work, for the queue
/// family that writes the inputs and reads the output (the engine's graphics queue): its
/// barriers transfer no queue-family ownership.
///
/// Made with [`DeviceContext::new`]; [`DeviceContext::with_debug_utils`] adds debug names.
#[derive(Clone, Copy)]
#[non_exhaustive]
pub struct DeviceContext<'a> {
    /// The instance the device came from.
    pub instance: &'a ash::Instance,
    /// The physical device.
    pub physical_device: vk::PhysicalDevice,
    /// The logical device.
    pub device: &'a ash::Device,
    /// `VK_EXT_debug_utils` for this device, when the engine enabled it: the module then names
    /// every pipeline, image, buffer, descriptor set and query pool it creates (`mssao ...`),
    /// for RenderDoc and validation messages. `None`: no names.
    pub debug_utils: Option<&'a ash::ext::debug_utils::Device>,
}

impl<'a> DeviceContext<'a> {
    /// The engine's device, without debug names.
    pub fn new(instance: &'a ash::Instance, physical_device: vk::PhysicalDevice, device: &'a ash::Device) -> Self {
        Self { instance, physical_device, device, debug_utils: None }
    }

    /// The same, naming the module's Vulkan objects through `debug_utils` (made from the
    /// engine's instance and this device, with `VK_EXT_debug_utils` enabled on the instance).
    pub fn with_debug_utils(self, debug_utils: &'a ash::ext::debug_utils::Device) -> Self {
        Self { debug_utils: Some(debug_utils), ..self }
    }
}

/// What the module is created for. Made with [`Config::new`], then set field by field:
///
/// ```
/// # use ash::vk;
/// let mut config = mssao::Config::new(vk::Extent2D { width: 1920, height: 1080 }, vk::Format::D32_SFLOAT);
/// config.frames_in_flight = 3;
/// config.normal_format = Some(vk::Format::A2B10G10R10_UNORM_PACK32);
/// config.settings = mssao::Settings::preset(mssao::Preset::Medium, 0.5);
/// ```
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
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

impl Config {
    /// A configuration for `extent` and depth images of `depth_format`: 2 frames in flight, no
    /// normal image (normals from depth), the output read by fragment shaders
    /// ([`ImageAccess::FRAGMENT_SAMPLED`]), [`Settings::default`] (the published parameters).
    pub fn new(extent: vk::Extent2D, depth_format: vk::Format) -> Self {
        Self {
            extent,
            frames_in_flight: 2,
            depth_format,
            normal_format: None,
            output_access: ImageAccess::FRAGMENT_SAMPLED,
            settings: Settings::default(),
        }
    }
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

#[cfg(feature = "harness")]
/// The module's images for read-back: debug views and tests. All are in GENERAL, last written
/// by compute shaders, after `record`.
pub struct DebugImages<'a> {
    /// Chain levels 1..L-1 (R32G32_UINT: eye depth bits, octahedral normal).
    pub chain: &'a [GpuImage],
    /// (max, average, count) of levels 1..L-1 (R16G16B16A16_SFLOAT).
    pub level_ao: &'a [GpuImage],
    /// The history written by the last `record` (R32_UINT: packed AO and eye depth).
    pub history: &'a GpuImage,
}

/// The passes' pipelines, specialised for one variant, in the order of [`passes::ALL`].
struct Pipelines {
    variant: ShaderVariant,
    by_pass: Vec<ComputePipeline>,
}

impl Pipelines {
    fn new(device: &ash::Device, sampler: vk::Sampler, variant: ShaderVariant) -> Result<Self> {
        let mut pipelines = Self { variant, by_pass: Vec::with_capacity(passes::ALL.len()) };
        for pass in passes::ALL {
            match pass.pipeline(device, sampler, &variant) {
                Ok(p) => pipelines.by_pass.push(p),
                Err(e) => {
                    pipelines.destroy(device);
                    return Err(e);
                }
            }
        }
        Ok(pipelines)
    }

    fn of(&self, pass: &Pass) -> &ComputePipeline {
        &self.by_pass[pass.index()]
    }

    fn destroy(&self, device: &ash::Device) {
        for pipeline in &self.by_pass {
            pipeline.destroy(device);
        }
    }
}

/// What lives as long as the module: the sampler and the per-slot uniform buffer.
struct Shared {
    memory_properties: vk::PhysicalDeviceMemoryProperties,
    sampler: vk::Sampler,
    /// Per frame slot: its frame constants, then (at `level_depths_offset`) the nearest eye
    /// depth of each level that its last frame measured.
    slots: vk::Buffer,
    slot_memory: vk::DeviceMemory,
    slot_mapped: *mut u8,
    slot_stride: u64,
    level_depths_offset: u64,
}

/// Levels the per-slot nearest depths have room for (`Levels::Fixed` allows 16).
const MAX_LEVELS: usize = 16;
const LEVEL_DEPTHS_SIZE: u64 = (MAX_LEVELS * std::mem::size_of::<u32>()) as u64;
/// A level with no surface texel (the depths' reset value).
const NO_DEPTH: u32 = u32::MAX;

impl Shared {
    fn new(
        device: &ash::Device,
        memory_properties: vk::PhysicalDeviceMemoryProperties,
        limits: &vk::PhysicalDeviceLimits,
        frames: u32,
    ) -> Result<Self> {
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE);
        let sampler = unsafe { device.create_sampler(&sampler_info, None) }.vk("vkCreateSampler")?;
        let uniform_align = limits.min_uniform_buffer_offset_alignment.max(1);
        let storage_align = limits.min_storage_buffer_offset_alignment.max(1);
        let align_up = |size: u64, align: u64| size.div_ceil(align) * align;
        let level_depths_offset = align_up(std::mem::size_of::<FrameConstants>() as u64, storage_align);
        // Every handle starts null and destroying a null handle does nothing, so a failure
        // half-way destroys what exists and nothing else.
        let mut shared = Self {
            memory_properties,
            sampler,
            slots: vk::Buffer::null(),
            slot_memory: vk::DeviceMemory::null(),
            slot_mapped: std::ptr::null_mut(),
            slot_stride: align_up(level_depths_offset + LEVEL_DEPTHS_SIZE, uniform_align.max(storage_align)),
            level_depths_offset,
        };
        let made = (|| {
            let size = shared.slot_stride * u64::from(frames);
            let usage = vk::BufferUsageFlags::UNIFORM_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER;
            let info = vk::BufferCreateInfo::default().size(size).usage(usage);
            shared.slots = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
            let req = unsafe { device.get_buffer_memory_requirements(shared.slots) };
            let host = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let type_index = gpu::memory_type(&memory_properties, req.memory_type_bits, host)
                .ok_or(Error::MissingFeature("a host-visible coherent memory type for uniforms"))?;
            let alloc = vk::MemoryAllocateInfo::default().allocation_size(req.size).memory_type_index(type_index);
            shared.slot_memory = unsafe { device.allocate_memory(&alloc, None) }.vk("vkAllocateMemory")?;
            unsafe { device.bind_buffer_memory(shared.slots, shared.slot_memory, 0) }.vk("vkBindBufferMemory")?;
            shared.slot_mapped =
                unsafe { device.map_memory(shared.slot_memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()) }
                    .vk("vkMapMemory")?
                    .cast();
            for slot in 0..frames as usize {
                shared.reset_level_depths(slot);
            }
            Ok(())
        })();
        match made {
            Ok(()) => Ok(shared),
            Err(e) => {
                shared.destroy(device);
                Err(e)
            }
        }
    }

    /// Points `binding` of `set` at frame slot `slot`'s constants.
    fn write_uniform(&self, device: &ash::Device, set: vk::DescriptorSet, binding: u32, slot: u32) {
        let size = std::mem::size_of::<FrameConstants>() as u64;
        let offset = u64::from(slot) * self.slot_stride;
        gpu::write_buffer_descriptor(
            device,
            set,
            binding,
            vk::DescriptorType::UNIFORM_BUFFER,
            self.slots,
            offset,
            size,
        );
    }

    /// Points `binding` of `set` at frame slot `slot`'s nearest depths.
    fn write_level_depths(&self, device: &ash::Device, set: vk::DescriptorSet, binding: u32, slot: u32) {
        let offset = u64::from(slot) * self.slot_stride + self.level_depths_offset;
        let ty = vk::DescriptorType::STORAGE_BUFFER;
        gpu::write_buffer_descriptor(device, set, binding, ty, self.slots, offset, LEVEL_DEPTHS_SIZE);
    }

    fn level_depths_ptr(&self, slot: usize) -> *mut u32 {
        // SAFETY: the mapping covers every slot's region.
        unsafe { self.slot_mapped.add(slot * self.slot_stride as usize + self.level_depths_offset as usize).cast() }
    }

    /// The nearest eye depth of each level (index = level) that slot `slot`'s last frame
    /// measured; `None` for a level without a surface texel.
    fn level_depths(&self, slot: usize) -> [Option<f32>; MAX_LEVELS] {
        // SAFETY: the engine guarantees the GPU is done with this slot's previous frame
        // (FrameInputs::frame_index), whose last barrier made its writes visible to the host.
        let bits = unsafe { std::ptr::read_volatile(self.level_depths_ptr(slot).cast::<[u32; MAX_LEVELS]>()) };
        bits.map(|b| (b != NO_DEPTH).then(|| f32::from_bits(b)))
    }

    /// Clears slot `slot`'s nearest depths for the frame about to be recorded there.
    fn reset_level_depths(&mut self, slot: usize) {
        // SAFETY: as for level_depths; the submission makes the host write visible to the GPU.
        unsafe {
            std::ptr::write_volatile(self.level_depths_ptr(slot).cast::<[u32; MAX_LEVELS]>(), [NO_DEPTH; MAX_LEVELS])
        };
    }

    fn write_constants(&mut self, slot: usize, constants: &FrameConstants) {
        // SAFETY: the mapping covers every slot; the engine guarantees the GPU is done with
        // this slot's previous frame (FrameInputs::frame_index).
        unsafe {
            let dst = self.slot_mapped.add(slot * self.slot_stride as usize);
            std::ptr::copy_nonoverlapping(
                gpu::as_bytes(constants).as_ptr(),
                dst,
                std::mem::size_of::<FrameConstants>(),
            );
        }
    }

    fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_sampler(self.sampler, None);
            device.destroy_buffer(self.slots, None);
            device.free_memory(self.slot_memory, None);
        }
    }
}

/// Per frame in flight: its descriptor sets and what its last `record` timed.
struct FrameSlot {
    /// Per pass of [`passes::ALL`], its sets ([`Pass::set_index`]).
    sets: Vec<Vec<vk::DescriptorSet>>,
    /// The dispatches (pass, level) between the timestamps of the last `record`; empty when
    /// it wrote none.
    timed: Vec<(&'static Pass, usize)>,
}

impl FrameSlot {
    fn set(&self, pass: &Pass, level: usize, history_read: usize) -> vk::DescriptorSet {
        self.sets[pass.index()][pass.set_index(level, history_read)]
    }
}

/// What depends on the extent and the level count: the images (in one allocation), the
/// descriptor sets that point at them and the timestamp queries.
struct ExtentResources {
    chain: Vec<GpuImage>,
    level_ao: Vec<GpuImage>,
    history: Vec<GpuImage>,
    output: GpuImage,
    /// 1x1 stand-ins bound where a level has no coarser level.
    dummy_chain: GpuImage,
    dummy_ao: GpuImage,
    memory: vk::DeviceMemory,
    pool: DescriptorPool,
    slots: Vec<FrameSlot>,
    queries: vk::QueryPool,
}

impl ExtentResources {
    fn new(device: &ash::Device, shared: &Shared, pipelines: &Pipelines, config: &Config, levels: u32) -> Result<Self> {
        let extent = config.extent;
        // Transfer usage lets debug views read the images back and tests plant history texels.
        let usage =
            vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
        let spec =
            |format, (width, height): (u32, u32)| ImageSpec { format, extent: vk::Extent2D { width, height }, usage };
        let coarse = &level_extents(extent.width, extent.height, levels)[1..];
        let full = (extent.width, extent.height);
        let specs: Vec<ImageSpec> = (coarse.iter().map(|&e| spec(CHAIN_FORMAT, e)))
            .chain(coarse.iter().map(|&e| spec(LEVEL_AO_FORMAT, e)))
            .chain([spec(HISTORY_FORMAT, full), spec(HISTORY_FORMAT, full)])
            .chain([ImageSpec { usage: usage | vk::ImageUsageFlags::SAMPLED, ..spec(OUTPUT_FORMAT, full) }])
            .chain([spec(CHAIN_FORMAT, (1, 1)), spec(LEVEL_AO_FORMAT, (1, 1))])
            .collect();
        let (images, memory) = gpu::create_images_in_one_allocation(device, &shared.memory_properties, &specs)?;
        let mut images = images.into_iter();
        let mut take = |n: usize| images.by_ref().take(n).collect::<Vec<_>>();
        let (chain, level_ao, history) = (take(coarse.len()), take(coarse.len()), take(2));
        let [output, dummy_chain, dummy_ao]: [GpuImage; 3] = take(3).try_into().expect("three images left");
        // Exactly the sets create_slot allocates, from the pipelines' own binding lists.
        let sets: Vec<_> = (passes::ALL.iter().zip(&pipelines.by_pass))
            .map(|(pass, pipeline)| (pipeline, config.frames_in_flight * pass.sets_per_slot(levels as usize) as u32))
            .collect();
        let pool = DescriptorPool::for_sets(device, &sets);
        let mut resources = Self {
            chain,
            level_ao,
            history,
            output,
            dummy_chain,
            dummy_ao,
            memory,
            pool: DescriptorPool::null(),
            slots: Vec::new(),
            queries: vk::QueryPool::null(),
        };
        let made = pool.and_then(|pool| {
            resources.pool = pool;
            resources.fill(device, shared, pipelines, config, levels)
        });
        match made {
            Ok(()) => Ok(resources),
            Err(e) => {
                resources.destroy(device);
                Err(e)
            }
        }
    }

    fn fill(
        &mut self,
        device: &ash::Device,
        shared: &Shared,
        pipelines: &Pipelines,
        config: &Config,
        levels: u32,
    ) -> Result<()> {
        let query_info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(config.frames_in_flight * queries_per_slot(levels));
        self.queries = unsafe { device.create_query_pool(&query_info, None) }.vk("vkCreateQueryPool")?;
        for slot in 0..config.frames_in_flight {
            let frame_slot = self.create_slot(device, shared, pipelines, slot)?;
            self.slots.push(frame_slot);
        }
        Ok(())
    }

    fn create_slot(
        &mut self,
        device: &ash::Device,
        shared: &Shared,
        pipelines: &Pipelines,
        slot: u32,
    ) -> Result<FrameSlot> {
        let levels = self.chain.len() + 1;
        let mut frame_slot = FrameSlot { sets: Vec::new(), timed: Vec::new() };
        for (pass, pipeline) in passes::ALL.iter().zip(&pipelines.by_pass) {
            let mut sets = Vec::with_capacity(pass.sets_per_slot(levels));
            for level in pass.levels(levels) {
                for history_read in 0..pass.history_directions() {
                    let set = self.pool.allocate(device, pipeline)?;
                    let mut images = Vec::new();
                    for (binding, &what) in pass.bindings.iter().enumerate() {
                        match what {
                            Binding::FrameConstants => shared.write_uniform(device, set, binding as u32, slot),
                            Binding::LevelDepths => shared.write_level_depths(device, set, binding as u32, slot),
                            // Written each frame (Mssao::write_inputs).
                            Binding::Engine(_) => {}
                            Binding::Reads(image) | Binding::Writes(image) => {
                                images.push(passes::storage(binding, self.view(image, level, history_read)));
                            }
                        }
                    }
                    gpu::write_image_descriptors(device, set, &images);
                    sets.push(set);
                }
            }
            frame_slot.sets.push(sets);
        }
        Ok(frame_slot)
    }

    /// The view of a module image as a pass running at `level` binds it, with history image
    /// `history_read` holding last frame's history.
    fn view(&self, image: ModuleImage, level: usize, history_read: usize) -> vk::ImageView {
        // Level 0's chain is the engine's images, and the coarsest level has no coarser one:
        // the 1x1 stand-ins fill those bindings.
        let at = |images: &[GpuImage], level: usize| images.get(level.wrapping_sub(1)).map(|i| i.view);
        match image {
            ModuleImage::Chain(r) => at(&self.chain, r.of(level)).unwrap_or(self.dummy_chain.view),
            ModuleImage::LevelAo(r) => at(&self.level_ao, r.of(level)).unwrap_or(self.dummy_ao.view),
            ModuleImage::PreviousHistory => self.history[history_read].view,
            ModuleImage::CurrentHistory => self.history[1 - history_read].view,
            ModuleImage::Output => self.output.view,
        }
    }

    fn all_images(&self) -> impl Iterator<Item = &GpuImage> {
        let rest = [&self.output, &self.dummy_chain, &self.dummy_ao];
        self.chain.iter().chain(&self.level_ao).chain(&self.history).chain(rest)
    }

    fn destroy(&self, device: &ash::Device) {
        self.pool.destroy(device);
        for image in self.all_images() {
            image.destroy(device);
        }
        unsafe {
            device.free_memory(self.memory, None);
            device.destroy_query_pool(self.queries, None);
        }
    }
}

/// The MSSAO engine module. See the crate docs for the integration contract.
///
/// Call [`Mssao::destroy`] once the GPU is done with it: dropping it without doing so leaks
/// its Vulkan objects (it cannot know whether the GPU still uses them) and logs an error.
pub struct Mssao {
    device: ash::Device,
    /// The engine's debug-utils functions, when it enabled them: names the module's objects.
    debug_utils: Option<ash::ext::debug_utils::Device>,
    limits: vk::PhysicalDeviceLimits,
    config: Config,
    levels: LevelChoice,
    timestamp_period_ns: f64,
    shared: Shared,
    pipelines: Pipelines,
    resources: ExtentResources,
    /// Module images still in UNDEFINED (just created): the next record transitions them.
    images_fresh: bool,
    /// Whether the output has been handed to the engine (and may be read in output_access).
    output_handed_out: bool,
    /// Which history image holds last frame's history.
    history_read: usize,
    history_valid: bool,
    /// Frames recorded so far (wrapping): picks each frame's sample rotation.
    frames_recorded: u32,
    /// Per frame slot: whether its nearest depths were measured with the current levels.
    depths_measured: Vec<bool>,
    /// Levels the last `record` dispatched.
    levels_dispatched: u32,
    destroyed: bool,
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
        check_output_access(config.output_access)?;
        check_device(ctx, config)?;
        let props = unsafe { ctx.instance.get_physical_device_properties(ctx.physical_device) };
        check_extent(config.extent, &props.limits)?;
        let memory_properties = unsafe { ctx.instance.get_physical_device_memory_properties(ctx.physical_device) };
        let levels = config.settings.level_choice(config.extent.width, config.extent.height);
        log::info!("mssao: {}x{}, {}", config.extent.width, config.extent.height, levels.reason);
        let device = ctx.device;
        let shared = Shared::new(device, memory_properties, &props.limits, config.frames_in_flight)?;
        let variant = ShaderVariant::new(&config.settings, config.normal_format);
        let pipelines = match Pipelines::new(device, shared.sampler, variant) {
            Ok(p) => p,
            Err(e) => {
                shared.destroy(device);
                return Err(e);
            }
        };
        let resources = match ExtentResources::new(device, &shared, &pipelines, config, levels.count) {
            Ok(r) => r,
            Err(e) => {
                pipelines.destroy(device);
                shared.destroy(device);
                return Err(e);
            }
        };
        let module = Self {
            device: device.clone(),
            debug_utils: ctx.debug_utils.cloned(),
            limits: props.limits,
            config: *config,
            levels_dispatched: levels.count,
            levels,
            timestamp_period_ns: f64::from(props.limits.timestamp_period),
            shared,
            pipelines,
            resources,
            images_fresh: true,
            output_handed_out: false,
            history_read: 0,
            history_valid: false,
            frames_recorded: 0,
            depths_measured: vec![false; config.frames_in_flight as usize],
            destroyed: false,
        };
        module.name_objects();
        Ok(module)
    }

    /// Names every Vulkan object the module owns, when the engine gave debug utils. Names are
    /// a debugging aid: a failure to set one is logged, not returned.
    fn name_objects(&self) {
        let Some(debug_utils) = &self.debug_utils else { return };
        let name = |handle: u64, ty: vk::ObjectType, name: String| {
            let name = std::ffi::CString::new(name).expect("names have no NUL");
            let info = vk::DebugUtilsObjectNameInfoEXT { object_type: ty, object_handle: handle, ..Default::default() }
                .object_name(&name);
            if let Err(e) = unsafe { debug_utils.set_debug_utils_object_name(&info) } {
                log::warn!("mssao: vkSetDebugUtilsObjectNameEXT failed: {e}");
            }
        };
        use vk::Handle as _;
        let s = &self.shared;
        name(s.sampler.as_raw(), vk::ObjectType::SAMPLER, "mssao sampler".into());
        name(s.slots.as_raw(), vk::ObjectType::BUFFER, "mssao frame constants and level depths".into());
        name(s.slot_memory.as_raw(), vk::ObjectType::DEVICE_MEMORY, "mssao frame constants memory".into());
        for (pass, p) in passes::ALL.iter().zip(&self.pipelines.by_pass) {
            let what = format!("mssao {} (pass {})", pass.timing, pass.index());
            name(p.pipeline.as_raw(), vk::ObjectType::PIPELINE, what.clone());
            name(p.layout.as_raw(), vk::ObjectType::PIPELINE_LAYOUT, what.clone());
            name(p.set_layout.as_raw(), vk::ObjectType::DESCRIPTOR_SET_LAYOUT, what);
        }
        let r = &self.resources;
        let mut images: Vec<(&GpuImage, String)> = Vec::new();
        images.extend(r.chain.iter().enumerate().map(|(i, im)| (im, format!("mssao chain {}", i + 1))));
        images.extend(r.level_ao.iter().enumerate().map(|(i, im)| (im, format!("mssao level {} AO", i + 1))));
        images.extend(r.history.iter().enumerate().map(|(i, im)| (im, format!("mssao history {i}"))));
        images.push((&r.output, "mssao output".into()));
        images.push((&r.dummy_chain, "mssao 1x1 chain stand-in".into()));
        images.push((&r.dummy_ao, "mssao 1x1 AO stand-in".into()));
        for (image, what) in images {
            name(image.image.as_raw(), vk::ObjectType::IMAGE, what.clone());
            name(image.view.as_raw(), vk::ObjectType::IMAGE_VIEW, what);
        }
        name(r.memory.as_raw(), vk::ObjectType::DEVICE_MEMORY, "mssao images memory".into());
        name(r.pool.pool.as_raw(), vk::ObjectType::DESCRIPTOR_POOL, "mssao descriptor pool".into());
        name(r.queries.as_raw(), vk::ObjectType::QUERY_POOL, "mssao timestamps".into());
        for (slot, frame_slot) in r.slots.iter().enumerate() {
            for (pass, sets) in passes::ALL.iter().zip(&frame_slot.sets) {
                for (i, set) in sets.iter().enumerate() {
                    let what = format!("mssao slot {slot} {} (pass {}) set {i}", pass.timing, pass.index());
                    name(set.as_raw(), vk::ObjectType::DESCRIPTOR_SET, what);
                }
            }
        }
    }

    /// Levels the last [`Mssao::record`] dispatched: [`Mssao::levels`] less the coarse levels
    /// at which no texel's radius reached a sample in the slot's previous frame.
    pub fn levels_dispatched(&self) -> u32 {
        self.levels_dispatched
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
        self.resources.all_images().map(|i| i.bytes).sum()
    }

    #[cfg(feature = "harness")]
    /// The module's intermediate images after the last `record`, for debug views and tests.
    pub fn debug_images(&self) -> DebugImages<'_> {
        DebugImages {
            chain: &self.resources.chain,
            level_ao: &self.resources.level_ao,
            // `record` flips the read index after writing: the last written is the next read.
            history: &self.resources.history[self.history_read],
        }
    }

    #[cfg(feature = "harness")]
    /// The output image (as [`Output`] describes it after `record`).
    pub fn output_image(&self) -> &GpuImage {
        &self.resources.output
    }

    /// Rebuilds what depends on the extent (images, descriptor sets) and drops the history.
    /// The caller must ensure no submitted work that used the module is still executing (the
    /// engine waits for its frames on resize anyway); the module does not wait. On error the
    /// module is unchanged and keeps working at its old extent.
    pub fn resize(&mut self, extent: vk::Extent2D) -> Result<()> {
        self.update(extent, self.config.settings)
    }

    /// Changes the settings; rebuilds the images if the level count changes and the pipelines
    /// if a specialisation constant does. Same rule as [`Mssao::resize`] about work in flight
    /// and errors.
    pub fn set_settings(&mut self, settings: Settings) -> Result<()> {
        self.update(self.config.extent, settings)
    }

    fn update(&mut self, extent: vk::Extent2D, settings: Settings) -> Result<()> {
        settings.validate()?;
        check_extent(extent, &self.limits)?;
        let config = Config { extent, settings, ..self.config };
        let levels = settings.level_choice(extent.width, extent.height);
        let variant = ShaderVariant::new(&settings, config.normal_format);
        let respecialise = variant != self.pipelines.variant;
        let rebuild = respecialise || extent != self.config.extent || levels.count != self.levels.count;
        if rebuild {
            log::info!("mssao: rebuilding for {}x{}, {}", extent.width, extent.height, levels.reason);
            // Everything new is built before anything old is destroyed, so that a failure
            // leaves the module as it was.
            let device = &self.device;
            let new_pipelines =
                if respecialise { Some(Pipelines::new(device, self.shared.sampler, variant)?) } else { None };
            let pipelines = new_pipelines.as_ref().unwrap_or(&self.pipelines);
            let resources = match ExtentResources::new(device, &self.shared, pipelines, &config, levels.count) {
                Ok(r) => r,
                Err(e) => {
                    if let Some(p) = new_pipelines {
                        p.destroy(device);
                    }
                    return Err(e);
                }
            };
            std::mem::replace(&mut self.resources, resources).destroy(device);
            if let Some(p) = new_pipelines {
                std::mem::replace(&mut self.pipelines, p).destroy(device);
            }
            self.images_fresh = true;
            self.output_handed_out = false;
            self.history_read = 0;
            self.name_objects();
        }
        self.config = config;
        self.levels = levels;
        self.history_valid = false;
        self.depths_measured.fill(false);
        Ok(())
    }

    /// The levels to dispatch in slot `slot`: a coarse level only where some texel's radius can
    /// reach a sample there, judged at the nearest depth the slot's previous frame measured
    /// (`frames_in_flight` frames ago) with a factor of two to spare (half a texel), so that
    /// the camera may come twice as close in that time; a level that no texel reaches adds
    /// exactly nothing (its AO and count are 0). All levels on a camera cut, after a change of
    /// settings or extent, or before the slot has measured.
    fn levels_to_dispatch(&self, slot: usize, inputs: &FrameInputs, constants: &FrameConstants) -> u32 {
        let levels = self.levels.count;
        if !self.depths_measured[slot] || inputs.previous_camera.is_none() {
            return levels;
        }
        let nearest = self.shared.level_depths(slot);
        (1..levels)
            .take_while(|&level| {
                nearest[level as usize].is_some_and(|d| constants.projected_radius(d, 1 << level) >= 0.5)
            })
            .count() as u32
            + 1
    }

    /// Records one frame into `cmd` (which must be in the recording state, outside a render
    /// pass). Barriers: the inputs are taken from their `last_access` to compute sampled
    /// reads and left in SHADER_READ_ONLY_OPTIMAL (compute, sampled read); the output is left in
    /// [`Config::output_access`]. Nothing waits on the device. On error nothing is recorded.
    ///
    /// Each call rewrites the input descriptors of slot `frame_index`, so each slot may be
    /// recorded at most once per submission, and the engine may hand in new or recreated
    /// images (even with reused handles) on any frame. It also reads the levels' nearest
    /// depths the slot's previous frame measured, to leave out the coarse levels no texel
    /// reaches ([`Mssao::levels_dispatched`]); that frame is done, since the engine waited the
    /// slot's fence.
    pub fn record(&mut self, cmd: vk::CommandBuffer, inputs: &FrameInputs) -> Result<Output> {
        self.check_inputs(inputs)?;
        let extent = self.config.extent;
        let levels = self.levels.count;
        let sequence = FrameSequence { history_valid: self.history_valid, number: self.frames_recorded };
        let constants = FrameConstants::new(&self.config.settings, extent, inputs, sequence)?;
        let slot_index = inputs.frame_index;
        let dispatched = self.levels_to_dispatch(slot_index, inputs, &constants);
        self.shared.reset_level_depths(slot_index);
        self.shared.write_constants(slot_index, &constants);
        self.write_inputs(slot_index, inputs);
        let device = &self.device;
        let queries = self.resources.queries;
        let timestamps = self.config.settings.timestamps;
        let query_base = slot_index as u32 * queries_per_slot(levels);
        let mut query = query_base;
        let mut stamp = |stage: vk::PipelineStageFlags2| {
            if timestamps {
                unsafe { device.cmd_write_timestamp2(cmd, stage, queries, query) };
                query += 1;
            }
        };
        if timestamps {
            unsafe { device.cmd_reset_query_pool(cmd, queries, query_base, queries_per_slot(levels)) };
        }

        self.record_entry_barriers(cmd, inputs);
        stamp(vk::PipelineStageFlags2::COMPUTE_SHADER);
        let mut timed = std::mem::take(&mut self.resources.slots[slot_index].timed);
        timed.clear();
        let slot = &self.resources.slots[slot_index];
        let (pipelines, history_read) = (&self.pipelines, self.history_read);
        let extents = level_extents(extent.width, extent.height, levels);
        let levels = levels as usize;
        // Every pass but the last is followed by a barrier: the next pass reads what it wrote.
        let mut run = |pass: &'static Pass, level: usize, push: LevelPush, last: bool| {
            let dst = vk::Extent2D { width: push.dst_extent[0], height: push.dst_extent[1] };
            let set = slot.set(pass, level, history_read);
            pipelines.of(pass).dispatch(device, cmd, set, gpu::as_bytes(&push), dst, pass.group);
            if !last {
                gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
            }
            stamp(vk::PipelineStageFlags2::COMPUTE_SHADER);
            if timestamps {
                timed.push((pass, level));
            }
        };
        // The coarse levels no texel needs are not dispatched (levels_to_dispatch).
        let dispatched = dispatched as usize;
        let coarser = |level: usize| (level + 1 < dispatched).then(|| extents[level + 1]);
        let order = passes::frame_order(levels, dispatched);
        for (i, &step) in order.iter().enumerate() {
            let level = step.level();
            let push = match step {
                Step::Downsample(_) => LevelPush::downsample(level, extents[level], extents[level - 1]),
                Step::CoarseLevel(_) | Step::Finest => LevelPush::ao(level, extents[level], coarser(level)),
            };
            run(step.pass(), level, push, i + 1 == order.len());
        }

        let output = &self.resources.output;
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
        // The downsamples' nearest depths, for the host after this slot's fence.
        gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::HOST_READ);
        let result = Output { image: output.image, view: output.view, access: self.config.output_access };
        self.resources.slots[slot_index].timed = timed;
        self.output_handed_out = true;
        self.images_fresh = false;
        self.history_read = 1 - self.history_read;
        self.history_valid = self.config.settings.temporal_weight.is_some();
        self.frames_recorded = self.frames_recorded.wrapping_add(1);
        self.depths_measured[slot_index] = true;
        self.levels_dispatched = dispatched as u32;
        Ok(result)
    }

    /// GPU times of the passes of the last frame recorded in `frame_index`, if timestamps are
    /// on and that frame has finished; `None` otherwise. Never waits.
    pub fn timings(&self, frame_index: usize) -> Result<Option<Vec<PassTiming>>> {
        let Some(slot) = self.resources.slots.get(frame_index) else {
            return Err(Error::InvalidInput(format!("frame index {frame_index} >= frames in flight")));
        };
        if slot.timed.is_empty() {
            return Ok(None);
        }
        let mut stamps = vec![0u64; slot.timed.len() + 1];
        let first = frame_index as u32 * queries_per_slot(self.levels.count);
        match unsafe {
            self.device.get_query_pool_results(
                self.resources.queries,
                first,
                &mut stamps,
                vk::QueryResultFlags::TYPE_64,
            )
        } {
            Ok(()) => {}
            Err(vk::Result::NOT_READY) => return Ok(None),
            Err(result) => return Err(Error::Vulkan { call: "vkGetQueryPoolResults", result }),
        }
        let names = slot.timed.iter().map(|(pass, level)| pass.timing_name(*level));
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
        self.resources.destroy(&self.device);
        self.pipelines.destroy(&self.device);
        self.shared.destroy(&self.device);
        self.destroyed = true;
    }

    fn check_inputs(&self, inputs: &FrameInputs) -> Result<()> {
        if inputs.frame_index >= self.resources.slots.len() {
            return Err(Error::InvalidInput(format!(
                "frame_index {} but the module was created for {} frames in flight",
                inputs.frame_index,
                self.resources.slots.len()
            )));
        }
        let normal_format = inputs.normal.map(|n| n.format);
        if inputs.depth.format != self.config.depth_format || normal_format != self.config.normal_format {
            return Err(Error::InvalidInput(format!(
                "input formats {:?}/{:?} differ from the configured {:?}/{:?}",
                inputs.depth.format, normal_format, self.config.depth_format, self.config.normal_format
            )));
        }
        for (name, input) in [("depth", Some(&inputs.depth)), ("normal", inputs.normal.as_ref())] {
            let Some(input) = input else { continue };
            if input.view == vk::ImageView::null() || input.image == vk::Image::null() {
                return Err(Error::InvalidInput(format!("null {name} image or view")));
            }
            let e = self.config.extent;
            if input.extent != e {
                return Err(Error::InvalidInput(format!(
                    "the {name} image is {}x{} but the module is configured for {}x{} (resize it first)",
                    input.extent.width, input.extent.height, e.width, e.height
                )));
            }
        }
        Ok(())
    }

    fn write_inputs(&self, slot_index: usize, inputs: &FrameInputs) {
        // Without normals the depth view fills the normal binding: the shaders declare it, so
        // it must be valid, and they do not read it (they reconstruct normals from depth).
        let (depth, normal) = (inputs.depth.view, inputs.normal.map_or(inputs.depth.view, |n| n.view));
        let slot = &self.resources.slots[slot_index];
        for (pass, sets) in passes::ALL.iter().zip(&slot.sets) {
            let inputs: Vec<_> = (pass.bindings.iter().enumerate())
                .filter_map(|(binding, &what)| match what {
                    Binding::Engine(EngineImage::Depth) => Some(passes::sampled(binding, depth)),
                    Binding::Engine(EngineImage::Normal) => Some(passes::sampled(binding, normal)),
                    _ => None,
                })
                .collect();
            for &set in sets {
                gpu::write_image_descriptors(&self.device, set, &inputs);
            }
        }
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
        let output = &self.resources.output;
        // The output's old contents are never read: discard them, but only after the engine's
        // reads of the last frame's output are done.
        let engine_reads = if self.output_handed_out && !self.images_fresh {
            ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..self.config.output_access }
        } else {
            FRESH
        };
        barriers.push(gpu::image_barrier(output.image, color, engine_reads, ImageAccess::COMPUTE_STORAGE));
        if self.images_fresh {
            let r = &self.resources;
            let fresh = r.chain.iter().chain(&r.level_ao).chain(&r.history);
            for image in fresh.chain([&r.dummy_chain, &r.dummy_ao]) {
                barriers.push(gpu::image_barrier(image.image, color, FRESH, ImageAccess::COMPUTE_STORAGE));
            }
        }
        gpu::cmd_barriers(&self.device, cmd, &barriers);
        if !self.images_fresh {
            // Last frame's passes read and wrote the module's images: order this frame after.
            gpu::cmd_memory_barrier(&self.device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
        }
    }
}

impl Drop for Mssao {
    fn drop(&mut self) {
        if !self.destroyed {
            log::error!(
                "mssao: Mssao dropped without destroy(): its pipelines, images and descriptor pool are leaked \
                 (call destroy() once the GPU is done with it)"
            );
        }
    }
}

/// Two timestamps around the first pass and one after each further pass.
fn queries_per_slot(levels: u32) -> u32 {
    passes::dispatches_per_frame(levels as usize) as u32 + 1
}

/// The source of a newly created image's first barrier: nothing has accessed it, its contents
/// are discarded. (Its memory is a new allocation; any earlier one was freed only after the
/// engine's wait, which `resize` and `set_settings` require.)
const FRESH: ImageAccess = ImageAccess::UNDEFINED;

/// The engine's read of the output must be a read, in a layout a sampled, storage or transfer
/// read can use.
fn check_output_access(access: ImageAccess) -> Result<()> {
    let readable_layouts = [
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::ImageLayout::READ_ONLY_OPTIMAL,
        vk::ImageLayout::GENERAL,
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    ];
    let writes = vk::AccessFlags2::SHADER_WRITE
        | vk::AccessFlags2::SHADER_STORAGE_WRITE
        | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
        | vk::AccessFlags2::TRANSFER_WRITE
        | vk::AccessFlags2::HOST_WRITE
        | vk::AccessFlags2::MEMORY_WRITE;
    let problem = if !readable_layouts.contains(&access.layout) {
        Some("its layout must be SHADER_READ_ONLY_OPTIMAL, READ_ONLY_OPTIMAL, GENERAL or TRANSFER_SRC_OPTIMAL")
    } else if access.stage.is_empty() || access.access.is_empty() {
        Some("it must name the stage and access that read the output")
    } else if access.access.intersects(writes) {
        Some("the engine only reads the output: no write access")
    } else {
        None
    };
    match problem {
        None => Ok(()),
        Some(expected) => Err(Error::InvalidSetting { name: "output_access", value: format!("{access:?}"), expected }),
    }
}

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
