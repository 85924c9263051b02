//! The coarse-level AO pass (`glsl/coarse_ao.comp`): each texel's AO on the level's grid, for
//! levels L-1 down to 1, for [`super::coarse_level`] to blur. Two passes of one shader, which
//! take the same samples and give the same result: [`BOUNDED`] walks each texel's grid in loops
//! bounded by its own radius, [`WHOLE_GRID`] walks the cap's whole pattern unrolled, each offset
//! beyond the texel's radius masked out; `Mssao::record` picks one per level ([`GridWalk`]).
//!
//! The raw (AO, count) goes into this frame's history image, which the finest pass overwrites
//! only after every coarse level has been blurred: the split costs no memory of its own.
//! [`BOUNDED`] and [`WHOLE_GRID`] alike are dispatched indirectly over the tiles that the
//! level's downsample listed, those holding a texel whose radius reaches a sample that adds to
//! its AO.

use super::Binding::{self, FrameConstants, Reads, Writes};
use super::ModuleImage::{Chain, CurrentHistory, Tiles};
use super::Relative::This;
use super::{Block, Constant, Pass, PassConstant, RunsAt};

/// The grid walked in loops bounded by each texel's radius.
pub static BOUNDED: Pass = Pass {
    pass_constants: &[(PassConstant::WholeGrid, 0)],
    ..WALK
};

/// The grid walked unrolled over the cap's whole pattern.
pub static WHOLE_GRID: Pass = Pass {
    pass_constants: &[(PassConstant::WholeGrid, 1)],
    ..WALK
};

const WALK: Pass = Pass {
    shader: crate::shaders::COARSE_AO_COMP,
    group: super::TILE,
    block: Block::Texel,
    runs_at: RunsAt::CoarseLevels,
    bindings: BINDINGS,
    specialization: &[
        Constant::FinestDirections,
        Constant::Estimator,
        Constant::Interleave,
        Constant::GridRadius2,
        Constant::Checkerboard,
    ],
    pass_constants: &[],
    timing: "samples",
};

const BINDINGS: &[Binding] = &[FrameConstants, Reads(Chain(This)), Writes(CurrentHistory), Binding::LevelPlan, Reads(Tiles(This))];

/// How a coarse level's AO walks its grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridWalk {
    /// Loops bounded by each texel's radius ([`BOUNDED`]): the only walk of an interleaved grid.
    Bounded,
    /// The cap's whole pattern, unrolled ([`WHOLE_GRID`]).
    Whole,
}

/// The pass of `walk`.
pub fn of(walk: GridWalk) -> &'static Pass {
    match walk {
        GridWalk::Bounded => &BOUNDED,
        GridWalk::Whole => &WHOLE_GRID,
    }
}
