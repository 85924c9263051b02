//! Everything the caller can tune, validated in one place, with the published parameters as
//! defaults and four presets.

use crate::error::{Error, Result};

/// How many resolution levels to use (level 0 is full resolution).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Levels {
    /// Exactly this many (1 = single-resolution), clamped to what the extent allows.
    Fixed(u32),
    /// Every level the extent allows (up to 16); each frame dispatches the coarse levels the
    /// radius reaches at the nearest depth ([`crate::Mssao::levels_dispatched`]), so the
    /// levels follow the radius as the view projects it, at any resolution.
    AsNeeded,
    /// Just enough that the coarsest level's capped kernel (`r_max` texels of that level)
    /// covers the radius of influence projected at `reference_depth` eye units: the closest
    /// distance at which large-scale AO should still be captured whole.
    Auto {
        /// Eye depth at which the projected radius is measured.
        reference_depth: f32,
        /// The camera's vertical field of view in radians.
        fov_y: f32,
    },
}

/// The depth buffer's convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DepthConvention {
    /// Near maps to 0, far to 1; sky is depth 1.
    Standard,
    /// Near maps to 1, far (or infinity) to 0; sky is depth 0.
    Reverse,
}

/// The space the engine's normals are in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NormalSpace {
    /// Eye (view) space, as the module uses them.
    View,
    /// World space; rotated into eye space with the frame's view matrix.
    World,
}

/// The largest [`Settings::r_max`]: the coarse grid's whole walk (`glsl/level_ao.glsl`) unrolls
/// the offsets up to 8 on each axis.
pub const MAX_R_MAX: f32 = 8.0;

/// Azimuth sectors of the horizon estimator at the coarse levels (the octants of
/// `glsl/level_ao.glsl`).
pub(crate) const HORIZON_SECTORS: u32 = 8;

/// How many lines the horizon estimator's `finest_samples` form (each of
/// `finest_samples / finest_directions` steps): the most of 1, 2, 4, 8 and 16 that leaves
/// each line at least half as many steps as there are lines, so that lines and steps grow
/// together (16: 4 x 4, 64: 8 x 8, 128: 16 x 8); 1 with fewer than 2 samples.
pub(crate) fn finest_directions(finest_samples: u32) -> u32 {
    [16, 8, 4, 2].into_iter().find(|d| d * d <= 2 * finest_samples).unwrap_or(1)
}

/// Whether level 1 also integrates the finest disc from the receiver, its inner band
/// (`INNER_BAND` in `glsl/common.glsl`): with the horizon estimator's finest lines fewer than
/// its sectors (none included), each line takes one sector's share of the disc and the band
/// the rest.
pub(crate) fn inner_band(estimator: Estimator, finest_samples: u32) -> bool {
    estimator == Estimator::Horizon && finest_directions(finest_samples) < HORIZON_SECTORS
}

/// o . o of the coarse grid's offsets o in one quadrant (x > 0, y >= 0, up to the largest
/// cap), each standing for its four quarter turns.
pub(crate) fn grid_offsets_squared(grid: CoarseGrid) -> impl Iterator<Item = i32> {
    let most = MAX_R_MAX as i32;
    let quadrant = (0..=most).flat_map(move |y| (1..=most).map(move |x| [x, y]));
    quadrant.filter(move |&o| grid.has(o)).map(|[x, y]| x * x + y * y)
}

/// The smallest projected radius, in texels of coarse level `level`, at which the level adds
/// to a texel's AO (below it the level adds exactly nothing). Published: every offset within
/// the square counts, so from the diagonal (1, 1), a radius of 1. Horizon: a level adds only
/// its ring, the offsets beyond its finer level's disc, and that disc takes the texel's whole
/// radius unless the finer level is capped at `r_max`, half of it in this level's texels; so
/// the ring's nearest offset is the nearest beyond `r_max` / 2 (odd grid: sqrt(10) at `r_max` 4
/// and 5, sqrt(18) at 8; checkerboard: sqrt(8) at 4 and 5, sqrt(18) at 8), or at level 1 with
/// its inner band (`inner_band`: fewer than 8 finest lines, none included), which starts at
/// the receiver, sqrt(2).
pub(crate) fn first_sample_radius(
    estimator: Estimator,
    grid: CoarseGrid,
    r_max: f32,
    finest_samples: u32,
    level: usize,
) -> f32 {
    if estimator == Estimator::Published {
        return 1.0;
    }
    let inner = if level == 1 && inner_band(estimator, finest_samples) { 0.0 } else { 0.5 * r_max };
    let beyond = grid_offsets_squared(grid).filter(|&o2| o2 as f32 > inner * inner);
    beyond.min().map_or(f32::INFINITY, |o2| (o2 as f32).sqrt())
}

/// How each level turns its samples into occlusion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Estimator {
    /// The paper's: each level averages `rho(|v|) max(0, n . v / |v|)` over its samples, and
    /// the levels combine as `1 - (1 - max)(1 - average)`. Kept for reference: it counts every
    /// neighbour at its full cosine however little of the hemisphere it hides, so it
    /// over-occludes curved and gently concave surfaces.
    Published,
    /// The definition integrated over the horizon: per azimuth octant of the tangent plane, a
    /// sample at elevation alpha above the horizon of the nearer samples hides the band up to
    /// sin^2(alpha) at its falloff (the cosine-weighted measure of elevations being
    /// d(sin^2 alpha)), as HBAO accumulates it; each level covers the ring of screen radii its
    /// finer level does not, with the horizon below the ring read from its own inner samples,
    /// and the levels add. A sample counts only by how far it raises the horizon, so gently
    /// curved surfaces are not counted at full cosine.
    Horizon,
}

impl std::str::FromStr for Estimator {
    type Err = crate::Error;

    /// `published` or `horizon`, in any case.
    fn from_str(name: &str) -> crate::Result<Self> {
        let table = [("published", Estimator::Published), ("horizon", Estimator::Horizon)];
        parse_named("estimator", name, &table, "published or horizon")
    }
}

/// Which offsets the coarse levels sample, in texels of the level (each within the texel's
/// projected radius, capped at `r_max`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CoarseGrid {
    /// The paper's: both coordinates odd, (+-1, +-1), (+-1, +-3), ..., 12 offsets within
    /// `r_max` 4.
    Odd,
    /// Both coordinates odd or both even, the origin excluded: the checkerboard of offsets
    /// whose coordinates sum to an even number, (+-1, +-1), (+-2, 0), (0, +-2), (+-2, +-2), ...,
    /// 24 offsets within `r_max` 4. Twice the odd grid's samples at the same cap; each level's
    /// octants see twice as many of its occluders.
    Checkerboard,
}

impl std::str::FromStr for CoarseGrid {
    type Err = crate::Error;

    /// `odd` or `checkerboard`, in any case.
    fn from_str(name: &str) -> crate::Result<Self> {
        let table = [("odd", CoarseGrid::Odd), ("checkerboard", CoarseGrid::Checkerboard)];
        parse_named("grid", name, &table, "odd or checkerboard")
    }
}

impl CoarseGrid {
    /// Whether `o` is one of its offsets.
    pub(crate) fn has(self, [x, y]: [i32; 2]) -> bool {
        let odd = x & y & 1 == 1;
        let even = (x | y) & 1 == 0 && [x, y] != [0, 0];
        odd || (self == CoarseGrid::Checkerboard && even)
    }
}

/// Which texels of last frame's history the temporal filter reads at a reprojected point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum HistoryTaps {
    /// The prototype's: the texel the point falls in, accepted when its depth agrees. On
    /// geometry one to three texels wide that texel is often the background beside it (the
    /// point lies within half a texel of the edge on the wrong side of the texel's centre), so
    /// thin texels lose their history in most frames of a moving camera and flicker.
    Nearest,
    /// The four texels around the point, bilinearly weighted, those whose depth disagrees left
    /// out and the rest renormalised. A point on geometry at least a texel wide always has a
    /// texel of that geometry among its four (in each axis its footprint holds the texel
    /// centres on both sides of the point, one of which a span of a texel or more covers), so
    /// thin geometry keeps its history; the background beside it keeps its own likewise.
    DepthBilinear,
}

impl std::str::FromStr for HistoryTaps {
    type Err = crate::Error;

    /// `nearest` or `bilinear` (depth-aware), in any case.
    fn from_str(name: &str) -> crate::Result<Self> {
        let table = [("nearest", HistoryTaps::Nearest), ("bilinear", HistoryTaps::DepthBilinear)];
        parse_named("history_taps", name, &table, "nearest or bilinear")
    }
}

/// What the output image holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum OutputValue {
    /// Ambient occlusion: 0 = open, 1 = fully occluded.
    Occlusion,
    /// Accessibility, 1 - AO, the factor an engine multiplies ambient light by.
    Accessibility,
}

/// The module's settings. [`Settings::default`] gives the published parameters (Hoang & Low:
/// 5 levels, `r_max` 5, `t_z` 16 with depth differences scaled by 0.2, `t_n` 8 with the 0.1
/// offset, `d_threshold` 1, temporal weight 0.6).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Settings {
    /// Resolution levels.
    pub levels: Levels,
    /// How samples become occlusion.
    pub estimator: Estimator,
    /// `d_max`: the world-space radius of influence, in scene units (> 0).
    pub radius: f32,
    /// `r_max`: cap of the projected radius in texels of each level, in [1, 8].
    pub r_max: f32,
    /// `d_threshold` of the downsample, in units of `radius`: children whose eye depths span
    /// more than `depth_threshold * radius` are not averaged (published: 1 at a radius of 1).
    /// Relative to the radius so that the same settings give the same AO in any scene unit.
    pub depth_threshold: f32,
    /// `t_z`: exponent of the bilateral depth weight, in [0, 64].
    pub depth_exponent: f32,
    /// Depth differences in units of `radius` are multiplied by this before the depth weight:
    /// the weight's term is `1 + depth_difference_scale * |dk - d| / radius` (prototype: 0.2 at
    /// a radius of 1).
    pub depth_difference_scale: f32,
    /// `t_n`: exponent of the bilateral normal weight, in [0, 64].
    pub normal_exponent: f32,
    /// Offset of the normal weight `((n.n_i + 1 + o) / (2 + o))^t_n` that keeps it above 0.
    pub normal_offset: f32,
    /// Samples at the finest level (published: 16). The published estimator takes the first
    /// ones of a Poisson disk, 0 to 32; the horizon estimator walks them as lines from the
    /// pixel, nearest first, 0 to 128 (1, 2, 4, 8 or 16 lines, at least half as many steps
    /// each as there are lines: 16 samples are 4 lines of 4 steps, 64 8 of 8, 128 16 of 8).
    /// The finest pass costs about in proportion. With 0 the full-resolution level only
    /// upsamples the coarser levels, leaving contact occlusion within a texel of level 1 to
    /// level 1: refused with [`Levels::Fixed`]`(1)`, and where the image allows no coarse level
    /// (1x1) the output is unoccluded.
    pub finest_samples: u32,
    /// The coarse levels' offsets (the paper's, and the default: [`CoarseGrid::Odd`]).
    pub grid: CoarseGrid,
    /// 3x3 bilateral blur of each coarse level's AO.
    pub blur: bool,
    /// Interleaved sampling at the coarse levels: each texel of a 2x2 block takes a different
    /// quarter of the grid (every second offset of each class, odd or even, on each axis, by the
    /// texel's parity), and the 3x3 blur, whose 1-2-1 weights give the four parities equal
    /// shares, reassembles the whole pattern. A quarter of the coarse samples; needs `blur`. With [`Estimator::Horizon`] the
    /// result is biased low (each texel's octant horizons over its quarter are lower than over
    /// the whole grid, and the blur averages them): docs/estimators.md.
    pub interleave: bool,
    /// Temporal filter: weight of the reprojected history in [0, 1); `None` is off.
    pub temporal_weight: Option<f32>,
    /// With the temporal filter, rotate the finest Poisson disk by the golden angle every frame
    /// (and flip the interleaved parities), so that the history accumulates samples one frame
    /// does not take; without it, each frame takes the same samples.
    pub rotate_samples: bool,
    /// Reprojected depths must agree within this relative difference (prototype: 0.01).
    pub temporal_depth_tolerance: f32,
    /// Which history texels the temporal filter reads (prototype: [`HistoryTaps::Nearest`]).
    pub history_taps: HistoryTaps,
    /// Depth buffer convention.
    pub depth: DepthConvention,
    /// Space of the normal image.
    pub normals: NormalSpace,
    /// What the output stores.
    pub output: OutputValue,
    /// Record timestamp queries around every pass ([`crate::Mssao::timings`]).
    pub timestamps: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            levels: Levels::Fixed(5),
            estimator: Estimator::Published,
            radius: 1.0,
            r_max: 5.0,
            depth_threshold: 1.0,
            finest_samples: 16,
            grid: CoarseGrid::Odd,
            depth_exponent: 16.0,
            depth_difference_scale: 0.2,
            normal_exponent: 8.0,
            normal_offset: 0.1,
            blur: true,
            interleave: false,
            temporal_weight: Some(0.6),
            rotate_samples: false,
            temporal_depth_tolerance: 0.01,
            history_taps: HistoryTaps::DepthBilinear,
            depth: DepthConvention::Standard,
            normals: NormalSpace::View,
            output: OutputValue::Accessibility,
            timestamps: false,
        }
    }
}

/// Quality presets: each is [`Settings::default`] with other levels, samples, sampling and
/// estimator, chosen from the measured Pareto front of `examples/evaluate` on the built-in
/// atrium, Crytek and Dabrovic Sponza at 512x512 and 1024x1024 (lavapipe; docs/evaluation.md
/// has the tables). Each preset is more accurate than the cheaper one before it on all three
/// scenes at both sizes. RMSE below is against ray-traced ground truth at 1024x1024 (atrium / Crytek /
/// Dabrovic; 512x512 in brackets), single frames; the published parameters give 0.063 / 0.132
/// / 0.082.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Preset {
    /// The levels the radius reaches ([`Levels::AsNeeded`]), `r_max` 4, the odd grid, not
    /// interleaved, the horizon estimator, no finest samples (the full-resolution level only
    /// upsamples; level 1's inner band takes the finest disc): 0.065 / 0.124 / 0.061 (0.071 /
    /// 0.128 / 0.066), more accurate than Blizzard with 8 samples (0.079 / 0.137 / 0.073) in
    /// 0.52-0.72x its time (at 512x512 at most 0.8x in six of eight runs; docs/evaluation.md).
    /// `r_max` 4 is the smallest integer cap whose ring at the capped levels (beyond half the
    /// finer level's radius, 2 texels) gives each of the 8 sectors a sample: 8 of its 12
    /// offsets, one per sector; at 2 the ring's four diagonals reach 4 sectors, at 3 the ring
    /// is empty.
    Low,
    /// Low on the checkerboard grid ([`CoarseGrid::Checkerboard`]): 24 offsets within the cap,
    /// 16 of them in the capped levels' ring, twice Low's coarse samples: 0.058 / 0.115 / 0.053
    /// (0.067 / 0.119 / 0.060). A sector's horizon is the max over its samples, and over the
    /// odd grid's one to three it misses the highest: Low's rings are biased low, Medium's
    /// less (docs/estimators.md, "The grid's density"). `r_max` 4 follows from the same rule as
    /// Low's (at 2 and 3 the checkerboard's ring reaches 6 sectors).
    Medium,
    /// Medium with 16 finest samples (4 lines of 4 steps, each taking the place of one of the 8
    /// offsets of level 1's inner band at the cap, the band the other half): 0.057 / 0.114 /
    /// 0.051 (0.062 / 0.115 / 0.053). Its levels add their own rings, so a level the radius
    /// does not reach adds nothing and one it does is never left out, at any resolution or
    /// radius. 32 or 64 samples
    /// (8 lines, the whole disc, no band) measured less accurate than 16 on all three scenes at
    /// 1024x1024 (docs/estimators.md).
    High,
    /// `r_max` 8, the checkerboard interleaved (each texel of a 2x2 block takes a quarter of it
    /// and the blur reassembles the four), 128 finest samples (16 lines of 8 steps, the whole
    /// finest disc): 0.057 / 0.108 / 0.049 (0.060 / 0.108 / 0.048), below every peer
    /// configuration of the evaluation on the three scenes (HBAO with 16 directions of 8 steps:
    /// 0.064 / 0.116 / 0.086) in 0.68-0.84x its time. `r_max` 8 is the smallest integer cap at
    /// which every texel's quarter of the capped levels' ring (beyond 4 texels) gives each of the
    /// 8 sectors a sample (at 6 and 7 a quarter reaches 7); the larger cap's reach is what
    /// Crytek's large occluders need (on the whole checkerboard at `r_max` 4 with the same lines:
    /// 0.057 / 0.113 / 0.050). Along its lines more samples only refine the integral.
    Ultra,
}

impl Preset {
    /// Every preset, cheapest first.
    pub const ALL: [Preset; 4] = [Preset::Low, Preset::Medium, Preset::High, Preset::Ultra];
}

impl std::str::FromStr for Preset {
    type Err = crate::Error;

    /// `low`, `medium`, `high` or `ultra`, in any case.
    fn from_str(name: &str) -> crate::Result<Self> {
        let table = [("low", Preset::Low), ("medium", Preset::Medium), ("high", Preset::High), ("ultra", Preset::Ultra)];
        parse_named("preset", name, &table, "low, medium, high or ultra")
    }
}

/// The value of `table` named `name`, in any case; otherwise an error for `setting` that lists
/// the `expected` names.
fn parse_named<T: Copy>(
    setting: &'static str,
    name: &str,
    table: &[(&str, T)],
    expected: &'static str,
) -> crate::Result<T> {
    table
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|&(_, value)| value)
        .ok_or_else(|| crate::Error::InvalidSetting { name: setting, value: name.to_string(), expected })
}

impl Settings {
    /// The settings of a preset for a scene whose radius of influence is `radius` units.
    pub fn preset(preset: Preset, radius: f32) -> Self {
        let (levels, r_max, grid, finest_samples, interleave, estimator) = match preset {
            Preset::Low => (Levels::AsNeeded, 4.0, CoarseGrid::Odd, 0, false, Estimator::Horizon),
            Preset::Medium => (Levels::AsNeeded, 4.0, CoarseGrid::Checkerboard, 0, false, Estimator::Horizon),
            Preset::High => (Levels::AsNeeded, 4.0, CoarseGrid::Checkerboard, 16, false, Estimator::Horizon),
            Preset::Ultra => (Levels::AsNeeded, 8.0, CoarseGrid::Checkerboard, 128, true, Estimator::Horizon),
        };
        Self { levels, r_max, grid, finest_samples, interleave, estimator, radius, ..Self::default() }
    }

    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<()> {
        fn check(name: &'static str, value: f32, ok: bool, expected: &'static str) -> Result<()> {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(Error::InvalidSetting { name, value: value.to_string(), expected })
            }
        }
        match self.levels {
            Levels::Fixed(n) if !(1..=16).contains(&n) => {
                return Err(Error::InvalidSetting { name: "levels", value: n.to_string(), expected: "1 to 16" })
            }
            Levels::Auto { reference_depth, fov_y } => {
                check("levels.reference_depth", reference_depth, reference_depth > 0.0, "a finite eye depth > 0")?;
                check("levels.fov_y", fov_y, fov_y > 0.0 && fov_y < std::f32::consts::PI, "0 < fov_y < pi radians")?;
            }
            Levels::Fixed(_) | Levels::AsNeeded => {}
        }
        check("radius", self.radius, self.radius > 0.0, "a finite radius > 0 scene units")?;
        check("r_max", self.r_max, (1.0..=MAX_R_MAX).contains(&self.r_max), "1 to 8 texels")?;
        check("depth_threshold", self.depth_threshold, self.depth_threshold >= 0.0, ">= 0")?;
        let most = if self.estimator == Estimator::Horizon { 128 } else { 32 };
        if self.finest_samples > most || (self.finest_samples == 0 && self.levels == Levels::Fixed(1)) {
            return Err(Error::InvalidSetting {
                name: "finest_samples",
                value: self.finest_samples.to_string(),
                expected: "0 to 32 (published estimator) or 128 (horizon), and at least 1 with a single level",
            });
        }
        if self.interleave && !self.blur {
            return Err(Error::InvalidSetting {
                name: "interleave",
                value: "true".into(),
                expected: "false without the blur, which reassembles the interleaved samples",
            });
        }
        check("depth_exponent", self.depth_exponent, (0.0..=64.0).contains(&self.depth_exponent), "0 to 64")?;
        check("depth_difference_scale", self.depth_difference_scale, self.depth_difference_scale >= 0.0, ">= 0")?;
        check("normal_exponent", self.normal_exponent, (0.0..=64.0).contains(&self.normal_exponent), "0 to 64")?;
        check("normal_offset", self.normal_offset, self.normal_offset > 0.0, "> 0")?;
        if let Some(w) = self.temporal_weight {
            check("temporal_weight", w, (0.0..1.0).contains(&w), "0 <= weight < 1")?;
        }
        check("temporal_depth_tolerance", self.temporal_depth_tolerance, self.temporal_depth_tolerance > 0.0, "> 0")?;
        Ok(())
    }

}

/// The level count used for an extent, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelChoice {
    /// Levels used (1 = full resolution only).
    pub count: u32,
    /// How the count was arrived at, for logs.
    pub reason: String,
}

/// Levels an extent allows: halving (rounding up) until 1x1.
pub fn max_levels(width: u32, height: u32) -> u32 {
    32 - (width.max(height).max(1) - 1).leading_zeros() + 1
}

/// Extent of each level (level 0 first): halving, rounding up. The module's images and the
/// CPU reference both follow it.
pub fn level_extents(width: u32, height: u32, levels: u32) -> Vec<(u32, u32)> {
    let mut out = vec![(width, height)];
    for _ in 1..levels {
        let (w, h) = *out.last().unwrap();
        out.push((w.div_ceil(2), h.div_ceil(2)));
    }
    out
}

impl Settings {
    /// Chooses the level count for a full-resolution extent (for tests; the module's own
    /// choice is [`crate::Mssao::levels`]).
    #[cfg(feature = "harness")]
    pub fn choose_levels(&self, width: u32, height: u32) -> LevelChoice {
        self.level_choice(width, height)
    }

    /// Chooses the level count for a full-resolution extent.
    pub(crate) fn level_choice(&self, width: u32, height: u32) -> LevelChoice {
        let limit = max_levels(width, height);
        let (wanted, why) = match self.levels {
            Levels::Fixed(n) => (n, format!("{n} levels as set")),
            Levels::AsNeeded => {
                (limit.min(16), format!("{} levels, those the radius reaches dispatched", limit.min(16)))
            }
            Levels::Auto { reference_depth, fov_y } => {
                let proj_y = 1.0 / (0.5 * fov_y).tan();
                let pixels = 0.5 * height as f32 * proj_y * self.radius / reference_depth;
                // A radius projecting to more texels than f32 holds wants every level there is.
                let n = if pixels <= self.r_max {
                    1
                } else if pixels.is_finite() {
                    1u32.saturating_add((pixels / self.r_max).log2().ceil() as u32)
                } else {
                    limit
                };
                (
                    n,
                    format!(
                        "{n} levels: d_max {} projects to {pixels:.1} px at depth {reference_depth}, r_max {}",
                        self.radius, self.r_max
                    ),
                )
            }
        };
        if wanted > limit {
            LevelChoice {
                count: limit,
                reason: format!("{why}; clamped to {limit}, the most a {width}x{height} image allows"),
            }
        } else {
            LevelChoice { count: wanted.max(1), reason: why }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The radii from the grids' geometry, by hand: the published square holds (1, 1) from 1;
    /// a horizon ring beyond r_max / 2 = 2 or 2.5 starts at (1, 3) on the odd grid and at
    /// (2, 2) on the checkerboard, beyond 4 at (3, 3) on both; level 1 with no finest disc,
    /// or with its inner band (fewer than 8 finest lines), starts at (1, 1).
    #[test]
    fn a_level_adds_from_the_nearest_offset_of_its_ring() {
        let radius = first_sample_radius;
        let horizon = |r_max, finest, level| radius(Estimator::Horizon, CoarseGrid::Odd, r_max, finest, level);
        let checkerboard =
            |r_max, finest, level| radius(Estimator::Horizon, CoarseGrid::Checkerboard, r_max, finest, level);
        for (r_max, finest, level) in [(5.0, 0, 1), (5.0, 0, 3), (8.0, 16, 1)] {
            for grid in [CoarseGrid::Odd, CoarseGrid::Checkerboard] {
                assert_eq!(radius(Estimator::Published, grid, r_max, finest, level), 1.0);
            }
        }
        assert_eq!(horizon(4.0, 0, 1), 2f32.sqrt());
        assert_eq!(horizon(5.0, 0, 1), 2f32.sqrt());
        assert_eq!(horizon(4.0, 0, 2), 10f32.sqrt());
        assert_eq!(horizon(5.0, 0, 4), 10f32.sqrt());
        assert_eq!(checkerboard(4.0, 0, 1), 2f32.sqrt());
        assert_eq!(checkerboard(4.0, 0, 2), 8f32.sqrt());
        assert_eq!(checkerboard(5.0, 0, 2), 8f32.sqrt());
        assert_eq!(checkerboard(8.0, 128, 1), 18f32.sqrt());
        // 16 samples are 4 lines, 32 are 8.
        assert_eq!(horizon(5.0, 16, 1), 2f32.sqrt());
        assert_eq!(horizon(8.0, 16, 1), 2f32.sqrt());
        assert_eq!(horizon(5.0, 16, 2), 10f32.sqrt());
        assert_eq!(horizon(5.0, 32, 1), 10f32.sqrt());
        assert_eq!(horizon(8.0, 128, 1), 18f32.sqrt());
        assert_eq!(horizon(8.0, 128, 5), 18f32.sqrt());
        // r_max 3: the ring beyond 1.5 starts at (1, 3), beyond the cap: the level never adds.
        assert!(horizon(3.0, 0, 2) > 3.0);
        // The checkerboard's ring beyond 1.5 starts at (2, 0), within the cap.
        assert_eq!(checkerboard(3.0, 0, 2), 2.0);
    }
}
