//! What the module builds from its settings and extent: the passes' pipelines (rebuilt when a
//! specialisation constant changes) and the extent's resources (images in one allocation, the
//! descriptor pool and every frame slot's sets, the timestamp queries).

use super::slots::Shared;
use super::timestamps::queries_per_slot;
use super::Config;
use super::{CHAIN_FORMAT, HISTORY_FORMAT, LEVEL_AO_FORMAT, OUTPUT_FORMAT, TILES_FORMAT};
use crate::error::{Result, VkContext};
use crate::gpu::{self, ComputePipeline, DescriptorPool, GpuImage, ImageSpec};
use crate::passes::{self, Binding, ModuleImage, Pass, ShaderVariant};
use crate::settings::level_extents;
use ash::vk;

/// The passes' pipelines, specialised for one variant, in the order of [`passes::ALL`].
pub(super) struct Pipelines {
    pub(super) variant: ShaderVariant,
    pub(super) by_pass: Vec<ComputePipeline>,
}

impl Pipelines {
    pub(super) fn new(device: &ash::Device, sampler: vk::Sampler, variant: ShaderVariant) -> Result<Self> {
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

    pub(super) fn of(&self, pass: &Pass) -> &ComputePipeline {
        &self.by_pass[pass.index()]
    }

    pub(super) fn destroy(&self, device: &ash::Device) {
        for pipeline in &self.by_pass {
            pipeline.destroy(device);
        }
    }
}

/// Per frame in flight: its descriptor sets and what its last `record` timed.
pub(super) struct FrameSlot {
    /// Per pass of [`passes::ALL`], its sets ([`Pass::set_index`]).
    pub(super) sets: Vec<Vec<vk::DescriptorSet>>,
    /// The dispatches (pass, level) between the timestamps of the last `record`; empty when
    /// it wrote none.
    pub(super) timed: Vec<(&'static Pass, usize)>,
}

impl FrameSlot {
    pub(super) fn set(&self, pass: &Pass, level: usize, history_read: usize) -> vk::DescriptorSet {
        self.sets[pass.index()][pass.set_index(level, history_read)]
    }
}

/// What depends on the extent and the level count: the images (in one allocation), the
/// descriptor sets that point at them and the timestamp queries.
pub(super) struct ExtentResources {
    pub(super) chain: Vec<GpuImage>,
    pub(super) level_ao: Vec<GpuImage>,
    /// Per coarse level, its samples pass's tile list (downsample.comp).
    pub(super) tiles: Vec<GpuImage>,
    pub(super) history: Vec<GpuImage>,
    pub(super) output: GpuImage,
    /// 1x1 stand-ins bound where a level has no coarser level.
    pub(super) dummy_chain: GpuImage,
    pub(super) dummy_ao: GpuImage,
    pub(super) memory: vk::DeviceMemory,
    pub(super) pool: DescriptorPool,
    pub(super) slots: Vec<FrameSlot>,
    pub(super) queries: vk::QueryPool,
}

impl ExtentResources {
    pub(super) fn new(
        device: &ash::Device,
        shared: &Shared,
        pipelines: &Pipelines,
        config: &Config,
        levels: u32,
    ) -> Result<Self> {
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
            .chain(
                coarse.iter().map(|&(w, h)| spec(TILES_FORMAT, (w.div_ceil(passes::TILE), h.div_ceil(passes::TILE)))),
            )
            .chain([spec(HISTORY_FORMAT, full), spec(HISTORY_FORMAT, full)])
            .chain([ImageSpec { usage: usage | vk::ImageUsageFlags::SAMPLED, ..spec(OUTPUT_FORMAT, full) }])
            .chain([spec(CHAIN_FORMAT, (1, 1)), spec(LEVEL_AO_FORMAT, (1, 1))])
            .collect();
        let (images, memory) = gpu::create_images_in_one_allocation(device, &shared.memory_properties, &specs)?;
        let mut images = images.into_iter();
        let mut take = |n: usize| images.by_ref().take(n).collect::<Vec<_>>();
        let (chain, level_ao, tiles, history) = (take(coarse.len()), take(coarse.len()), take(coarse.len()), take(2));
        let [output, dummy_chain, dummy_ao]: [GpuImage; 3] = take(3).try_into().expect("three images left");
        // Exactly the sets create_slot allocates, from the pipelines' own binding lists.
        let sets: Vec<_> = (passes::ALL.iter().zip(&pipelines.by_pass))
            .map(|(pass, pipeline)| (pipeline, config.frames_in_flight * pass.sets_per_slot(levels as usize) as u32))
            .collect();
        let pool = DescriptorPool::for_sets(device, &sets);
        let mut resources = Self {
            chain,
            level_ao,
            tiles,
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
                            Binding::LevelPlan => shared.write_level_plan(device, set, binding as u32, slot),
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
            ModuleImage::Tiles(r) => at(&self.tiles, r.of(level)).expect("tile lists exist at every coarse level"),
            ModuleImage::PreviousHistory => self.history[history_read].view,
            ModuleImage::CurrentHistory => self.history[1 - history_read].view,
            ModuleImage::Output => self.output.view,
        }
    }

    pub(super) fn all_images(&self) -> impl Iterator<Item = &GpuImage> {
        let rest = [&self.output, &self.dummy_chain, &self.dummy_ao];
        self.chain.iter().chain(&self.level_ao).chain(&self.tiles).chain(&self.history).chain(rest)
    }

    pub(super) fn destroy(&self, device: &ash::Device) {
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
