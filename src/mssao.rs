//! The engine-facing module: [`Mssao`] owns its pipelines, descriptor sets, images and
//! barriers, and records one frame of MSSAO into the engine's command buffer.
//!
//! ## The frame (what [`Mssao::record`] records)
//!
//! ```text
//! engine depth + normal ─► downsample ► chain 1, tiles 1 ► downsample ► chain 2, tiles 2 …
//! chain i + tiles i               ─► coarse AO i (indirect, over the listed tiles) ─► raw AO i
//! chain + raw AO i, chain + AO i+1 ─► coarse level i ─► AO i (max, avg, count)  (i = L-1 … 1)
//! engine depth + normal, chain+AO 1, history[read] ─► finest level ─► output, history[write]
//! ```
//!
//! Every arrow is a compute dispatch followed by one memory barrier (compute to compute, and
//! after the last downsample to the indirect-command read too), in the order of
//! [`passes::frame_order`]. The raw AO of each level lives in history[write] until the finest
//! level overwrites it.
//!
//! This file: the public types, the module's lifecycle (`new`, `resize`, `set_settings`,
//! `destroy`) and `record` with its barriers. Beside it, one concern each:
//! - `slots`: the frame slots' host-visible buffer (constants ring, level plan: the nearest
//!   depths read back and the samples passes' indirect dispatches);
//! - `resources`: the pipelines and the extent's images, descriptor sets and queries;
//! - `state`: where the module stands between frames (fresh images, history, measured depths);
//! - `timestamps`: the timestamp queries and [`Mssao::timings`];
//! - `validation`: what the module refuses (device, extent, output access, frame inputs);
//! - `names`: debug names of every object it owns.

mod names;
mod resources;
mod slots;
mod state;
mod timestamps;
mod validation;

use crate::error::{Error, Result};
use crate::frame::{FrameConstants, FrameInputs, LevelPush};
#[cfg(feature = "harness")]
use crate::gpu::GpuImage;
use crate::gpu::{self, ImageAccess};
use crate::passes::{self, Binding, EngineImage, GridWalk, ShaderVariant, Step};
use crate::settings::{first_sample_radius, level_extents, LevelChoice, Settings};
use ash::vk;
use resources::{ExtentResources, Pipelines};
use slots::{Shared, MAX_LEVELS};
use state::FrameState;
use timestamps::Stamps;
use validation::{check_device, check_extent, check_output_access};

/// Format of the output image: one 16-bit float channel (AO or accessibility in [0, 1]).
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R16_SFLOAT;
/// Format of the downsampled G-buffer chain: eye depth bits + octahedral normal.
pub(crate) const CHAIN_FORMAT: vk::Format = vk::Format::R32G32_UINT;
/// Format of each coarse level's (max, average, count).
pub(crate) const LEVEL_AO_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Format of the two history images: packed occlusion and eye depth.
pub(crate) const HISTORY_FORMAT: vk::Format = vk::Format::R32_UINT;
/// Format of each coarse level's tile list: a tile's x and y in 16 bits each.
pub(crate) const TILES_FORMAT: vk::Format = vk::Format::R32_UINT;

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
    /// `downsample N` (coarse level N's depth and normals), `samples N` (its grid samples),
    /// `level N` (its blur, upsample and combine) or `finest` (the full-resolution pass).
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
    /// Fresh images, history, sample rotation, measured depths: what `record` advances.
    state: FrameState,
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
            state: FrameState::new(config.frames_in_flight, levels.count),
            levels,
            timestamp_period_ns: f64::from(props.limits.timestamp_period),
            shared,
            pipelines,
            resources,
            destroyed: false,
        };
        module.name_objects();
        Ok(module)
    }

    /// Levels the last [`Mssao::record`] dispatched: [`Mssao::levels`] less the coarse levels
    /// at which no texel's radius reached a sample in the slot's previous frame.
    pub fn levels_dispatched(&self) -> u32 {
        self.state.levels_dispatched
    }

    #[cfg(feature = "harness")]
    /// The coarse levels whose grid the last [`Mssao::record`] walked whole (bit i: level i),
    /// for tests and the bench; the others were walked in bounded loops.
    pub fn whole_grid_levels(&self) -> u32 {
        self.state.whole_grid_levels
    }

    #[cfg(feature = "harness")]
    /// How many tiles each coarse level's samples pass ran on (index = level) in the last frame
    /// recorded into slot `slot`, for tests and the bench; read once the GPU is done with it.
    /// `None` for a slot the module does not have.
    pub fn listed_tiles(&self, slot: usize) -> Option<[u32; MAX_LEVELS]> {
        (slot < self.resources.slots.len()).then(|| self.shared.listed_tiles(slot))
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
            history: &self.resources.history[self.state.history_read],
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
            self.state.images_rebuilt();
            self.name_objects();
        }
        self.config = config;
        self.levels = levels;
        self.state.settings_changed();
        Ok(())
    }

    /// The nearest eye depth of each level that slot `slot`'s previous frame measured, which
    /// both per-frame choices read; `None` where it does not apply: before the slot has measured
    /// with the current settings and extent, and on a camera cut.
    fn measured_depths(&self, slot: usize, inputs: &FrameInputs) -> Option<[Option<f32>; MAX_LEVELS]> {
        (self.state.depths_measured[slot] && inputs.previous_camera.is_some()).then(|| self.shared.level_depths(slot))
    }

    /// The levels to dispatch, from the nearest depths the slot's previous frame measured
    /// (`frames_in_flight` frames ago, `measured_depths`): a coarse level only where some
    /// texel's radius can reach a sample that adds to its AO there
    /// (`settings::first_sample_radius`), with a factor of two to spare, so that the camera may
    /// come twice as close in that time; a level that no texel reaches adds exactly nothing
    /// (its AO and count are 0). All levels without a measurement.
    fn levels_to_dispatch(&self, nearest: Option<&[Option<f32>; MAX_LEVELS]>, constants: &FrameConstants) -> u32 {
        let levels = self.levels.count;
        let Some(nearest) = nearest else { return levels };
        let spared = |level: usize| 0.5 * self.first_sample_radius(level);
        (1..levels as usize)
            .take_while(|&level| {
                nearest[level].is_some_and(|d| constants.projected_radius(d, 1 << level) >= spared(level))
            })
            .count() as u32
            + 1
    }

    /// The radius from which coarse level `level` adds to a texel's AO under the settings
    /// (`settings::first_sample_radius`).
    fn first_sample_radius(&self, level: usize) -> f32 {
        let s = &self.config.settings;
        first_sample_radius(s.estimator, s.grid, s.r_max, s.finest_samples, level)
    }

    /// The coarse levels (bit i: level i) whose grid is walked whole, unrolled over the cap's
    /// pattern: those where some texel's radius reaches the cap at the nearest depth the slot's
    /// previous frame measured (there bounded loops walk the whole pattern too, for that texel
    /// and every texel that runs beside it in SIMD, at a loop's cost per offset). The others
    /// walk loops bounded by each texel's radius, which then take fewer offsets than the
    /// pattern holds. Every level without a measurement (as `levels_to_dispatch` dispatches
    /// every level); none for an interleaved grid, whose texels each take a quarter of it. Both
    /// walks give the same result.
    fn levels_to_walk_whole(&self, nearest: Option<&[Option<f32>; MAX_LEVELS]>, constants: &FrameConstants) -> u32 {
        if self.config.settings.interleave {
            return 0;
        }
        let walks_whole = |level: usize| match nearest {
            None => true,
            Some(nearest) => {
                nearest[level].is_some_and(|d| constants.projected_radius(d, 1 << level) >= constants.max_radius_pixels)
            }
        };
        (1..self.levels.count as usize).filter(|&level| walks_whole(level)).fold(0, |mask, level| mask | 1 << level)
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
        let constants = FrameConstants::new(&self.config.settings, extent, inputs, self.state.sequence())?;
        let slot_index = inputs.frame_index;
        let nearest = self.measured_depths(slot_index, inputs);
        let dispatched = self.levels_to_dispatch(nearest.as_ref(), &constants);
        let walk_whole = self.levels_to_walk_whole(nearest.as_ref(), &constants);
        self.shared.reset_plan(slot_index);
        self.shared.write_constants(slot_index, &constants);
        self.write_inputs(slot_index, inputs);
        let device = &self.device;
        let timestamps = self.config.settings.timestamps;
        let mut stamps = Stamps::begin(device, cmd, self.resources.queries, (slot_index, levels), timestamps);

        self.record_entry_barriers(cmd, inputs);
        stamps.stamp(vk::PipelineStageFlags2::COMPUTE_SHADER);
        let mut timed = std::mem::take(&mut self.resources.slots[slot_index].timed);
        timed.clear();
        let slot = &self.resources.slots[slot_index];
        let (pipelines, history_read) = (&self.pipelines, self.state.history_read);
        let extents = level_extents(extent.width, extent.height, levels);
        let levels = levels as usize;
        // Every pass but the last is followed by a barrier: the next pass reads what it wrote.
        // Its timestamp goes before that barrier: lavapipe, after graphics work, records a
        // timestamp only at its next flush, and a barrier after it would time the next pass.
        let shared = &self.shared;
        let mut run = |step: Step, push: LevelPush, next: Option<&Step>| {
            let (pass, level) = (step.pass(), step.level());
            let set = slot.set(pass, level, history_read);
            let (pipeline, push_bytes) = (pipelines.of(pass), gpu::as_bytes(&push));
            if let Step::CoarseAo(..) = step {
                // Over the tiles that the level's downsample listed.
                let offset = shared.dispatch_offset(slot_index, level);
                pipeline.dispatch_indirect(device, cmd, set, push_bytes, shared.slots, offset);
            } else {
                let dst = vk::Extent2D { width: push.dst_extent[0], height: push.dst_extent[1] };
                pipeline.dispatch(device, cmd, set, push_bytes, dst, pass.group * pass.block.side(&pipelines.variant));
            }
            stamps.stamp(vk::PipelineStageFlags2::COMPUTE_SHADER);
            let next_reads = match (step, next) {
                (_, None) => None,
                // The samples passes' workgroup counts, which the downsamples wrote.
                (Step::Downsample(_), Some(Step::CoarseAo(..))) => Some(ImageAccess::COMPUTE_STORAGE_AND_INDIRECT),
                (_, Some(_)) => Some(ImageAccess::COMPUTE_STORAGE),
            };
            if let Some(to) = next_reads {
                gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, to);
            }
            if timestamps {
                timed.push((pass, level));
            }
        };
        // The coarse levels no texel needs are not dispatched (levels_to_dispatch).
        let dispatched = dispatched as usize;
        let coarser = |level: usize| (level + 1 < dispatched).then(|| extents[level + 1]);
        let walk = |level: usize| if walk_whole & 1 << level != 0 { GridWalk::Whole } else { GridWalk::Bounded };
        let order = passes::frame_order(levels, dispatched, walk);
        let whole_grid_levels = (order.iter())
            .filter(|step| matches!(step, Step::CoarseAo(_, GridWalk::Whole)))
            .fold(0u32, |mask, step| mask | 1 << step.level());
        let reach_depth = |level: usize| constants.reach_depth(1 << level, self.first_sample_radius(level));
        for (i, &step) in order.iter().enumerate() {
            let level = step.level();
            let push = match step {
                Step::Downsample(_) => {
                    LevelPush::downsample(level, extents[level], extents[level - 1]).reaching(reach_depth(level))
                }
                Step::CoarseAo(..) => LevelPush::ao(level, extents[level], None),
                Step::CoarseLevel(_) => {
                    LevelPush::ao(level, extents[level], coarser(level)).reaching(reach_depth(level))
                }
                Step::Finest => LevelPush::ao(level, extents[level], coarser(level)),
            };
            run(step, push, order.get(i + 1));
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
        let temporal = self.config.settings.temporal_weight.is_some();
        self.state.recorded(slot_index, temporal, dispatched as u32, whole_grid_levels);
        Ok(result)
    }

    /// Destroys every Vulkan object the module owns. The caller must ensure the GPU is done with
    /// all work that used it.
    pub fn destroy(mut self) {
        self.resources.destroy(&self.device);
        self.pipelines.destroy(&self.device);
        self.shared.destroy(&self.device);
        self.destroyed = true;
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
        let engine_reads = if !self.state.images_fresh {
            ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..self.config.output_access }
        } else {
            FRESH
        };
        barriers.push(gpu::image_barrier(output.image, color, engine_reads, ImageAccess::COMPUTE_STORAGE));
        if self.state.images_fresh {
            let r = &self.resources;
            let fresh = r.chain.iter().chain(&r.level_ao).chain(&r.tiles).chain(&r.history);
            for image in fresh.chain([&r.dummy_chain, &r.dummy_ao]) {
                barriers.push(gpu::image_barrier(image.image, color, FRESH, ImageAccess::COMPUTE_STORAGE));
            }
        }
        gpu::cmd_barriers(&self.device, cmd, &barriers);
        if !self.state.images_fresh {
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

/// The source of a newly created image's first barrier: nothing has accessed it, its contents
/// are discarded. (Its memory is a new allocation; any earlier one was freed only after the
/// engine's wait, which `resize` and `set_settings` require.)
const FRESH: ImageAccess = ImageAccess::UNDEFINED;
