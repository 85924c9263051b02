//! The coarse-level AO pass (`glsl/coarse_ao.comp`): each texel's AO on the level's grid, for
//! levels L-1 down to 1, for [`super::coarse_level`] to blur.
//!
//! The raw (AO, count) goes into this frame's history image, which the finest pass overwrites
//! only after every coarse level has been blurred: the split costs no memory of its own.

use super::Binding::{FrameConstants, Reads, Writes};
use super::ModuleImage::{Chain, CurrentHistory};
use super::Relative::This;
use super::{Constant, Pass, RunsAt};

/// The pass.
pub static PASS: Pass = Pass {
    shader: crate::shaders::COARSE_AO_COMP,
    group: 8,
    runs_at: RunsAt::CoarseLevels,
    bindings: &[FrameConstants, Reads(Chain(This)), Writes(CurrentHistory)],
    specialization: &[Constant::FinestSamples, Constant::Estimator, Constant::Interleave],
    timing: "samples",
};
