//! The downsample pass (`glsl/downsample.comp`): chain level i from level i-1 (level 1 from the
//! engine's depth and normal), median of four children. Two passes of one shader: level 1
//! and the deeper levels are specialised apart.

use super::Binding::{self, Engine, Reads, Writes};
use super::EngineImage::{Depth, Normal};
use super::ModuleImage::{Chain, Tiles};
use super::Relative::{Finer, This};
use super::{Block, Constant, Pass, PassConstant, RunsAt};

/// The downsample writing level 1, from the engine's images.
pub static FIRST: Pass = Pass {
    shader: crate::shaders::DOWNSAMPLE_COMP,
    group: super::TILE,
    block: Block::Texel,
    runs_at: RunsAt::FirstCoarseLevel,
    // Both passes keep every binding: the SPIR-V uses those of both levels (Vulkan's static
    // use ignores specialisation). A stand-in fills the finer chain level here.
    bindings: BINDINGS,
    specialization: &[Constant::NormalEncoding],
    pass_constants: &[(PassConstant::FirstLevel, 1)],
    timing: "downsample",
};

/// The downsample writing levels 2 and deeper, each from the level below it.
pub static DEEPER: Pass = Pass {
    shader: crate::shaders::DOWNSAMPLE_COMP,
    group: super::TILE,
    block: Block::Texel,
    runs_at: RunsAt::DeeperCoarseLevels,
    // The engine's images stay bound, unread.
    bindings: BINDINGS,
    specialization: &[],
    pass_constants: &[(PassConstant::FirstLevel, 0)],
    timing: "downsample",
};

const BINDINGS: &[Binding] = &[
    Binding::FrameConstants,
    Engine(Depth),
    Engine(Normal),
    Reads(Chain(Finer)),
    Writes(Chain(This)),
    Binding::LevelPlan,
    Writes(Tiles(This)),
];

/// The downsample writing chain level `level` (1 or deeper).
pub fn at(level: usize) -> &'static Pass {
    if level == 1 {
        &FIRST
    } else {
        &DEEPER
    }
}
