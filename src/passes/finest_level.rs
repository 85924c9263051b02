//! The finest-level pass (`glsl/finest_level.comp`): AO at full resolution, upsample of
//! level 1, final combine and temporal reprojection; writes the output and the history. Without
//! the temporal filter each invocation writes a 2x2 block of pixels ([`Block::QuadWithoutTemporal`]).

use super::Binding::{Engine, FrameConstants, Reads, Writes};
use super::EngineImage::{Depth, Normal};
use super::ModuleImage::{Chain, CurrentHistory, LevelAo, Output, PreviousHistory};
use super::Relative::Coarser;
use super::{Block, Constant, Pass, RunsAt};

/// The pass.
pub static PASS: Pass = Pass {
    shader: crate::shaders::FINEST_LEVEL_COMP,
    group: 8,
    block: Block::QuadWithoutTemporal,
    runs_at: RunsAt::Finest,
    // With one level stand-ins fill level 1's bindings.
    bindings: &[
        FrameConstants,
        Engine(Depth),
        Engine(Normal),
        Reads(Chain(Coarser)),
        Reads(LevelAo(Coarser)),
        Reads(PreviousHistory),
        Writes(CurrentHistory),
        Writes(Output),
    ],
    specialization: &[
        Constant::FinestSamples,
        Constant::NormalEncoding,
        Constant::Temporal,
        Constant::Estimator,
        Constant::DepthPower,
        Constant::NormalPower,
        Constant::FinestDirections,
        Constant::Checkerboard,
    ],
    pass_constants: &[],
    timing: "finest",
};
