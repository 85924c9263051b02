//! The coarse-level pass (`glsl/coarse_level.comp`): the blur of the level's raw AO (from
//! [`super::coarse_ao`]), the upsample of the coarser level and the combine, for levels L-1
//! down to 1.

use super::Binding::{FrameConstants, Reads, Writes};
use super::ModuleImage::{Chain, CurrentHistory, LevelAo};
use super::Relative::{Coarser, This};
use super::{Block, Constant, Pass, RunsAt};

/// The pass.
pub static PASS: Pass = Pass {
    shader: crate::shaders::COARSE_LEVEL_COMP,
    group: 8,
    // The four texels of a block share 16 blur taps (36 apart) and 9 upsample taps (16).
    block: Block::Quad,
    runs_at: RunsAt::CoarseLevels,
    // At the coarsest level stand-ins fill the coarser level's bindings.
    bindings: &[
        FrameConstants,
        Reads(Chain(This)),
        Reads(CurrentHistory),
        Reads(Chain(Coarser)),
        Reads(LevelAo(Coarser)),
        Writes(LevelAo(This)),
    ],
    specialization: &[Constant::Blur, Constant::Estimator, Constant::DepthPower, Constant::NormalPower],
    pass_constants: &[],
    timing: "level",
};
