//! The pass table: one file per compute pass, each declaring one [`Pass`] as a `static`.
//!
//! A pass declares
//! - its **shader** (SPIR-V of `glsl/<file name>.comp`), its workgroup side and the block of
//!   texels each invocation writes,
//! - the **levels it runs at** ([`RunsAt`]), which also names its timings (`downsample 3`,
//!   `samples 2`, `level 2`, `finest`),
//! - its **bindings**, in binding order: the frame constants, the engine inputs it samples, the
//!   module images it reads and writes (chain and AO of a level relative to the one it runs at,
//!   history, output),
//! - its **specialisation**: which of the shared specialisation constants its shader uses
//!   (their values from the settings), and those it sets itself, where one shader makes two
//!   passes.
//!
//! `Mssao` derives the rest from these declarations: the pipelines and their set layouts, the
//! descriptor pool's exact size (one set per level the pass runs at, two where it binds a
//! history image of the ping-pong), every descriptor write, and the names of the timings.
//!
//! | pass | shader | reads | writes |
//! |---|---|---|---|
//! | [`downsample`] | `glsl/downsample.comp` | engine depth + normal (level 1, `FIRST`) or chain level i-1 (`DEEPER`) | chain level i; its nearest depth, and its tiles that reach a sample with their workgroup count (the level plan) |
//! | [`coarse_ao`] | `glsl/coarse_ao.comp` | chain level i, its listed tiles | raw AO of level i's listed tiles (in this frame's history image), dispatched indirectly; its grid walked bounded (`BOUNDED`) or whole (`WHOLE_GRID`) |
//! | [`coarse_level`] | `glsl/coarse_level.comp` | chain + raw AO of level i, chain + AO of level i+1 | AO of level i |
//! | [`finest_level`] | `glsl/finest_level.comp` | engine depth + normal, chain + AO of level 1, history | output, history |
//!
//! **A new pass** is one file here (its `static PASS`, listed in [`ALL`] beside its `mod`
//! line), one shader in `glsl/` and one [`Step`] in [`frame_order`], which alone says in what
//! order the passes run: `Mssao::record` dispatches that order (with a barrier between
//! dispatches) and `reference::run_frame` computes it. Its CPU twin goes in `src/reference/`.

pub mod coarse_ao;
pub mod coarse_level;
pub mod downsample;
pub mod finest_level;

use crate::error::Result;
use crate::gpu::{ComputePipeline, ImageDescriptor};
use crate::settings::{CoarseGrid, Estimator, Settings};
pub use coarse_ao::GridWalk;
use ash::vk;
use std::ops::Range;

/// The side of a tile of the samples pass's indirect dispatch, in texels of its level: the
/// workgroup of both the downsample that lists the tiles and the samples pass.
pub const TILE: u32 = 8;

/// Every pass, in the order their pipelines are created.
pub static ALL: [&Pass; 6] = [
    &downsample::FIRST,
    &downsample::DEEPER,
    &coarse_ao::BOUNDED,
    &coarse_ao::WHOLE_GRID,
    &coarse_level::PASS,
    &finest_level::PASS,
];

/// One dispatch of a frame: a pass at a level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Chain level `level` (1 or deeper) from the level below it.
    Downsample(usize),
    /// Coarse level `level`'s AO on its grid (1 or deeper), walked as the second field says.
    CoarseAo(usize, GridWalk),
    /// Coarse level `level` (1 or deeper): blur of its AO, upsample of the coarser level, combine.
    CoarseLevel(usize),
    /// The full-resolution level: AO, upsample of level 1, final combine, temporal filter.
    Finest,
}

impl Step {
    /// The pass it dispatches.
    pub fn pass(self) -> &'static Pass {
        match self {
            Step::Downsample(level) => downsample::at(level),
            Step::CoarseAo(_, walk) => coarse_ao::of(walk),
            Step::CoarseLevel(_) => &coarse_level::PASS,
            Step::Finest => &finest_level::PASS,
        }
    }

    /// The level it runs at (0: full resolution).
    pub fn level(self) -> usize {
        match self {
            Step::Downsample(level) | Step::CoarseAo(level, _) | Step::CoarseLevel(level) => level,
            Step::Finest => 0,
        }
    }
}

/// The dispatches of one frame, in order, for `levels` levels of which the first `dispatched`
/// are computed (the coarser ones no texel reaches are left out, `Mssao::levels_dispatched`):
/// the downsamples from level 1, each reading the one before, to the first level not dispatched
/// (whose nearest depth the next frame's choice reads: a level beyond it has half its radius,
/// and is not needed before it is) or the coarsest; the coarse levels
/// from the coarsest dispatched one to level 1, each its AO and then its blur, which upsamples
/// the one after; the finest level. Each pass's levels come from its [`RunsAt`]; `walk` says
/// how each coarse level's AO walks its grid.
pub fn frame_order(levels: usize, dispatched: usize, walk: impl Fn(usize) -> GridWalk) -> Vec<Step> {
    let downsamples = [&downsample::FIRST, &downsample::DEEPER]
        .into_iter()
        .flat_map(|pass| pass.levels(levels))
        .take_while(|&level| level <= dispatched);
    let coarse = coarse_level::PASS.levels(dispatched).rev();
    let finest = finest_level::PASS.levels(levels).map(|_| Step::Finest);
    downsamples
        .map(Step::Downsample)
        .chain(coarse.flat_map(|level| [Step::CoarseAo(level, walk(level)), Step::CoarseLevel(level)]))
        .chain(finest)
        .collect()
}

/// One compute pass, as its file declares it.
pub struct Pass {
    /// The compiled shader (`crate::shaders`).
    pub shader: &'static [u32],
    /// Workgroup side (`local_size_x` = `local_size_y` in the shader).
    pub group: u32,
    /// The square of texels each invocation writes.
    pub block: Block,
    /// Which levels it is dispatched at, once each.
    pub runs_at: RunsAt,
    /// Binding `i` of its one descriptor set is `bindings[i]`.
    pub bindings: &'static [Binding],
    /// The specialisation constants its shader reads whose values come from the settings.
    pub specialization: &'static [Constant],
    /// The specialisation constants it sets itself, with their values (those it sets in
    /// neither list keep the shader's defaults).
    pub pass_constants: &'static [(PassConstant, u32)],
    /// Its name in [`crate::PassTiming`]: followed by the level where it runs at several.
    pub timing: &'static str,
}

/// The square of texels each invocation of a pass writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    /// One texel.
    Texel,
    /// A 2x2 block, whose four texels share their neighbours' reads.
    Quad,
    /// A 2x2 block without the temporal filter, one texel with it: the finest pass, whose
    /// pixels share their upsample taps and G-buffer gathers but not the filter's history
    /// reads, each at the pixel's own reprojected point (`QUAD_BLOCKS` in the shader).
    QuadWithoutTemporal,
}

impl Block {
    /// Side of the square, in texels, under `variant`.
    pub fn side(self, variant: &ShaderVariant) -> u32 {
        match self {
            Block::Texel => 1,
            Block::Quad => 2,
            Block::QuadWithoutTemporal => {
                if variant.temporal {
                    1
                } else {
                    2
                }
            }
        }
    }
}

/// The levels a pass is dispatched at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunsAt {
    /// Each coarse level, 1 to L-1 (once each).
    CoarseLevels,
    /// Coarse level 1 alone (when there is one).
    FirstCoarseLevel,
    /// Coarse levels 2 to L-1.
    DeeperCoarseLevels,
    /// The finest level (full resolution) only.
    Finest,
}

/// What one binding of a pass's descriptor set holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// The frame constants (`uniform Frame`): this frame slot's part of the uniform buffer.
    FrameConstants,
    /// Each level's nearest eye depth and the indirect dispatch of its samples pass (`buffer
    /// LevelPlan`, `glsl/level_plan.glsl`), as a storage buffer: this frame slot's part of the
    /// host-visible buffer the module resets before the frame and reads back after it.
    LevelPlan,
    /// An engine input, fetched through the module's immutable nearest sampler (written each
    /// frame, since the engine may hand in new images).
    Engine(EngineImage),
    /// A module image the pass reads, as a storage image in GENERAL.
    Reads(ModuleImage),
    /// A module image the pass writes, as a storage image in GENERAL.
    Writes(ModuleImage),
}

/// The engine's inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EngineImage {
    /// The depth buffer.
    Depth,
    /// The normal buffer (without one, the depth view fills the binding and is not read).
    Normal,
}

/// The module's images, relative to the level a pass runs at. Where the level does not exist
/// (the chain of level 0 is the engine's images; the coarsest level has no coarser one) a 1x1
/// stand-in fills the binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModuleImage {
    /// The downsampled G-buffer chain of a level.
    Chain(Relative),
    /// The (max, average, count) of a level.
    LevelAo(Relative),
    /// The tiles of a level whose samples pass runs (`TILE` x `TILE` texels each), listed by
    /// its downsample.
    Tiles(Relative),
    /// Last frame's history.
    PreviousHistory,
    /// This frame's history.
    CurrentHistory,
    /// The output.
    Output,
}

/// A level relative to the one a pass runs at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relative {
    /// One level finer (twice the resolution).
    Finer,
    /// The level the pass runs at.
    This,
    /// One level coarser.
    Coarser,
}

impl Relative {
    /// The level index, relative to `level`.
    pub fn of(self, level: usize) -> usize {
        match self {
            Relative::Finer => level.wrapping_sub(1),
            Relative::This => level,
            Relative::Coarser => level + 1,
        }
    }
}

/// The specialisation constants `glsl/common.glsl` declares; the discriminant is the
/// `constant_id`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Constant {
    /// `FINEST_SAMPLES`: Poisson samples at the finest level.
    FinestSamples = 0,
    /// `NORMAL_ENCODING`: how the engine's normals are stored ([`NormalEncoding`]).
    NormalEncoding = 1,
    /// `BLUR`: the coarse levels' 3x3 bilateral blur.
    Blur = 2,
    /// `TEMPORAL`: the temporal filter.
    Temporal = 3,
    /// `ESTIMATOR`: [`Estimator`] as a number.
    Estimator = 4,
    /// `INTERLEAVE`: 2x2 interleaved sampling of the coarse grid.
    Interleave = 6,
    /// `DEPTH_POWER`: t_z when both bilateral exponents are integers, else -1.
    DepthPower = 7,
    /// `NORMAL_POWER`: t_n when both bilateral exponents are integers, else -1.
    NormalPower = 8,
    /// `FINEST_DIRECTIONS`: the horizon estimator's lines at the finest level
    /// ([`ShaderVariant::finest_directions`]).
    FinestDirections = 9,
    /// `GRID_RADIUS2`: `r_max` squared, rounded down ([`ShaderVariant::grid_radius2`]).
    GridRadius2 = 10,
    /// `CHECKERBOARD`: the coarse grid ([`ShaderVariant::grid`]) is the checkerboard.
    Checkerboard = 12,
}

/// The specialisation constants a pass sets itself, where one shader makes two passes; the
/// discriminant is the `constant_id`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassConstant {
    /// `FIRST_LEVEL` of `downsample.comp`: 1 for the pass writing level 1 from the engine's
    /// images.
    FirstLevel = 5,
    /// `WHOLE_GRID`: 1 for the coarse AO pass that walks the cap's whole pattern.
    WholeGrid = 11,
}

impl Constant {
    /// Its value under `variant` (booleans as 0 or 1).
    fn value(self, variant: &ShaderVariant) -> u32 {
        match self {
            Constant::FinestSamples => variant.finest_samples,
            Constant::NormalEncoding => variant.normal_encoding as u32,
            Constant::Blur => u32::from(variant.blur),
            Constant::Interleave => u32::from(variant.interleave),
            // -1 as the shader's int.
            Constant::DepthPower => variant.bilateral_powers.map_or(u32::MAX, |p| p[0]),
            Constant::NormalPower => variant.bilateral_powers.map_or(u32::MAX, |p| p[1]),
            Constant::Temporal => u32::from(variant.temporal),
            Constant::Estimator => variant.estimator as u32,
            Constant::FinestDirections => variant.finest_directions(),
            Constant::GridRadius2 => variant.grid_radius2,
            Constant::Checkerboard => u32::from(variant.grid == CoarseGrid::Checkerboard),
        }
    }
}

/// How the shaders decode the engine's normals (`NORMAL_ENCODING`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalEncoding {
    /// Float or snorm: the stored value is the normal.
    Signed = 0,
    /// Unorm: `n * 2 - 1`.
    Unorm = 1,
    /// No normal image: normals are reconstructed from depth.
    FromDepth = 2,
}

impl NormalEncoding {
    /// The encoding of a normal image of `format` (`None`: no normal image).
    pub fn of(format: Option<vk::Format>) -> Self {
        match format {
            None => Self::FromDepth,
            Some(vk::Format::A2B10G10R10_UNORM_PACK32 | vk::Format::R8G8B8A8_UNORM) => Self::Unorm,
            Some(_) => Self::Signed,
        }
    }
}

/// The options compiled into the pipelines: what a change of which rebuilds them. The CPU
/// reference reads the same values (`reference::CpuFrame`), not a copy in the uniform block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShaderVariant {
    /// Samples at the finest level ([`Settings::finest_samples`]).
    pub finest_samples: u32,
    /// How the engine's normals are decoded.
    pub normal_encoding: NormalEncoding,
    /// [`Settings::blur`].
    pub blur: bool,
    /// [`Settings::interleave`].
    pub interleave: bool,
    /// t_z and t_n ([`Settings::depth_exponent`], [`Settings::normal_exponent`]) when both are
    /// integers: the bilateral weights are then products.
    pub bilateral_powers: Option<[u32; 2]>,
    /// Whether the temporal filter runs ([`Settings::temporal_weight`] is set).
    pub temporal: bool,
    /// [`Settings::estimator`].
    pub estimator: Estimator,
    /// [`Settings::r_max`] squared, rounded down (1 to 64): a grid offset o (integers) lies
    /// within the cap where o . o (the horizon estimator's disc) or the larger of its squared
    /// coordinates (the published square) is at most this.
    pub grid_radius2: u32,
    /// [`Settings::grid`].
    pub grid: CoarseGrid,
}

/// Both bilateral exponents, when both are integers (validated to lie in [0, 64]).
fn bilateral_powers(settings: &Settings) -> Option<[u32; 2]> {
    let integer = |e: f32| (e.fract() == 0.0).then_some(e as u32);
    Some([integer(settings.depth_exponent)?, integer(settings.normal_exponent)?])
}

impl ShaderVariant {
    /// How many lines the horizon estimator's finest samples form
    /// (`settings::finest_directions`).
    pub fn finest_directions(&self) -> u32 {
        crate::settings::finest_directions(self.finest_samples)
    }

    /// Whether level 1 takes its inner band (`settings::inner_band`), for the CPU reference.
    #[cfg(feature = "harness")]
    pub fn inner_band(&self) -> bool {
        crate::settings::inner_band(self.estimator, self.finest_samples)
    }

    /// Steps on each of the horizon estimator's finest lines (`FINEST_STEPS`, which the shader
    /// derives itself; this is for the CPU reference and the bench).
    #[cfg(feature = "harness")]
    pub fn finest_steps(&self) -> u32 {
        self.finest_samples / self.finest_directions()
    }

    /// The variant for `settings` and the engine's normal format.
    pub fn new(settings: &Settings, normal_format: Option<vk::Format>) -> Self {
        Self {
            finest_samples: settings.finest_samples,
            normal_encoding: NormalEncoding::of(normal_format),
            blur: settings.blur,
            interleave: settings.interleave,
            bilateral_powers: bilateral_powers(settings),
            temporal: settings.temporal_weight.is_some(),
            estimator: settings.estimator,
            grid_radius2: (settings.r_max * settings.r_max) as u32,
            grid: settings.grid,
        }
    }
}

impl Pass {
    /// Its index in [`ALL`].
    pub(crate) fn index(&self) -> usize {
        ALL.iter().position(|&p| std::ptr::eq(p, self)).expect("every pass is listed in passes::ALL")
    }

    /// Builds its pipeline for `variant`; `sampler` is the immutable sampler of its engine
    /// inputs.
    pub(crate) fn pipeline(
        &self,
        device: &ash::Device,
        sampler: vk::Sampler,
        variant: &ShaderVariant,
    ) -> Result<ComputePipeline> {
        let bindings: Vec<_> = self.bindings.iter().map(|&b| (b.descriptor_type(), 1)).collect();
        let from_variant = self.specialization.iter().map(|&c| (c as u32, c.value(variant)));
        let constants: Vec<(u32, u32)> =
            from_variant.chain(self.pass_constants.iter().map(|&(c, value)| (c as u32, value))).collect();
        ComputePipeline::new(
            device,
            self.shader,
            &bindings,
            std::mem::size_of::<crate::frame::LevelPush>() as u32,
            Some(sampler),
            &constants,
        )
    }

    /// The levels it is dispatched at, for a module of `levels` levels.
    pub(crate) fn levels(&self, levels: usize) -> Range<usize> {
        match self.runs_at {
            RunsAt::CoarseLevels => 1..levels,
            RunsAt::FirstCoarseLevel => 1..levels.min(2),
            RunsAt::DeeperCoarseLevels => 2..levels.max(2),
            RunsAt::Finest => 0..1,
        }
    }

    fn first_level(&self) -> usize {
        self.levels(1).start
    }

    /// Descriptor sets per level and frame slot: two where it binds a history image, one per
    /// direction of the ping-pong (read 0 write 1, read 1 write 0), so that no shader indexes
    /// an image array by a run-time value (which would need
    /// `shaderStorageImageArrayDynamicIndexing`).
    pub(crate) fn history_directions(&self) -> usize {
        let history = |b: &Binding| match b {
            Binding::Reads(image) | Binding::Writes(image) => {
                matches!(image, ModuleImage::PreviousHistory | ModuleImage::CurrentHistory)
            }
            _ => false,
        };
        if self.bindings.iter().any(history) {
            2
        } else {
            1
        }
    }

    /// Descriptor sets per frame slot.
    pub(crate) fn sets_per_slot(&self, levels: usize) -> usize {
        self.levels(levels).len() * self.history_directions()
    }

    /// Which of its sets of a slot is bound at `level` with history image `history_read`
    /// holding last frame's history.
    pub(crate) fn set_index(&self, level: usize, history_read: usize) -> usize {
        let directions = self.history_directions();
        (level - self.first_level()) * directions + history_read % directions
    }

    /// Its name in the timings of a dispatch at `level`.
    pub(crate) fn timing_name(&self, level: usize) -> String {
        match self.runs_at {
            RunsAt::CoarseLevels | RunsAt::FirstCoarseLevel | RunsAt::DeeperCoarseLevels => {
                format!("{} {level}", self.timing)
            }
            RunsAt::Finest => self.timing.to_string(),
        }
    }
}

impl Binding {
    fn descriptor_type(self) -> vk::DescriptorType {
        match self {
            Binding::FrameConstants => vk::DescriptorType::UNIFORM_BUFFER,
            Binding::LevelPlan => vk::DescriptorType::STORAGE_BUFFER,
            Binding::Engine(_) => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            Binding::Reads(_) | Binding::Writes(_) => vk::DescriptorType::STORAGE_IMAGE,
        }
    }
}

/// A storage-image descriptor for a module image (always in GENERAL).
pub(crate) fn storage(binding: usize, view: vk::ImageView) -> ImageDescriptor {
    ImageDescriptor {
        binding: binding as u32,
        array_element: 0,
        ty: vk::DescriptorType::STORAGE_IMAGE,
        view,
        layout: vk::ImageLayout::GENERAL,
    }
}

/// A sampled descriptor for an engine input (in SHADER_READ_ONLY_OPTIMAL, where `record`'s
/// entry barrier puts it).
pub(crate) fn sampled(binding: usize, view: vk::ImageView) -> ImageDescriptor {
    ImageDescriptor {
        binding: binding as u32,
        array_element: 0,
        ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        view,
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    }
}

/// Dispatches of a frame with every level.
pub(crate) fn dispatches_per_frame(levels: usize) -> usize {
    frame_order(levels, levels, |_| GridWalk::Bounded).len()
}
