//! The coarse-level pass (`glsl/coarse_level.comp`): grid AO, blur, upsample of the coarser
//! level and combine, for levels L-1 down to 1.

use super::Binding::{FrameConstants, Reads, Writes};
use super::ModuleImage::{Chain, LevelAo};
use super::Relative::{Coarser, This};
use super::{Constant, Pass, RunsAt};

/// The pass.
pub static PASS: Pass = Pass {
    shader: crate::shaders::COARSE_LEVEL_COMP,
    group: 16,
    runs_at: RunsAt::CoarseLevels,
    // At the coarsest level stand-ins fill the coarser level's bindings.
    bindings: &[
        FrameConstants,
        Reads(Chain(This)),
        Reads(Chain(Coarser)),
        Reads(LevelAo(Coarser)),
        Writes(LevelAo(This)),
    ],
    specialization: &[
        Constant::FinestSamples,
        Constant::Blur,
        Constant::Estimator,
        Constant::Interleave,
        Constant::DepthPower,
        Constant::NormalPower,
    ],
    timing: "level",
};
