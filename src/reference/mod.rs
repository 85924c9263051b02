//! The CPU reference: every GPU pass in Rust with the same semantics (same sample patterns,
//! same rounding of coordinates at odd sizes, same encodings of the intermediate images), so
//! tests can compare the two texel by texel. One file per stage, each named after its shader
//! include; [`run_frame`] composes them in the order `Mssao::record` dispatches them
//! (`passes::frame_order`).

// `!(x > y)` is deliberate throughout: NaN must fail these tests, as it does in the shaders.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod ao;
mod downsample;
mod encoding;
mod temporal;
mod upsample;

pub use ao::{
    ao_finest, ao_grid, blur, finest_line_share, grid_offsets, grid_parity, grid_samples, inner_walk_offsets,
    line_directions, poisson_disk, projected_radius, ring_inner_radius,
};
pub use downsample::{downsample, downsample_chain, downsample_first};
pub use encoding::{decode_normal, encode_normal, f16_round, f16_to_f32, f32_to_f16, safe_normal};
pub use temporal::{history_ao, history_depth, pack_history, temporal_blend};
pub use upsample::{combine, combine_finest, final_occlusion, upsample_coarser};

use crate::frame::{FrameConstants, FrameInputs, FrameSequence};
use crate::passes::{NormalEncoding, ShaderVariant, Step};
pub use crate::settings::level_extents;
use crate::settings::Settings;
use glam::Vec3;

/// A frame as the CPU reference reads it: the uniform block the shaders get and the options
/// their pipelines are compiled with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CpuFrame {
    /// What the shaders read from `uniform Frame`.
    pub constants: FrameConstants,
    /// What the shaders get as specialisation constants.
    pub variant: ShaderVariant,
}

impl CpuFrame {
    /// The frame the module would run for `settings`, `inputs` (their normal format picks the
    /// variant's normal encoding) and a full-resolution `extent`.
    pub fn new(
        settings: &Settings,
        extent: ash::vk::Extent2D,
        inputs: &FrameInputs,
        sequence: FrameSequence,
    ) -> crate::Result<Self> {
        Ok(Self {
            constants: FrameConstants::new(settings, extent, inputs, sequence)?,
            variant: ShaderVariant::new(settings, inputs.normal.map(|n| n.format)),
        })
    }

    /// Whether the frame uses the published estimator, whose levels combine by the paper's
    /// heuristic rather than adding.
    pub fn published_estimator(&self) -> bool {
        self.variant.estimator == crate::Estimator::Published
    }
}

/// The engine's G-buffer as the module sees it: raw depth-buffer values and decoded normals
/// (already mapped to [-1, 1] for unorm formats, still in the engine's space).
#[derive(Clone, Debug)]
pub struct GBuffer {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Depth-buffer values, row-major.
    pub depth: Vec<f32>,
    /// Normals, row-major.
    pub normal: Vec<Vec3>,
}

impl GBuffer {
    /// Eye depth and eye-space normal of texel `p`, as the shaders read them: the normal
    /// decoded, or reconstructed from the depths around `p` when the frame has no normal image.
    pub fn texel(&self, fc: &CpuFrame, p: [i32; 2]) -> (f32, Vec3) {
        let d = self.eye_depth(fc, p);
        if fc.variant.normal_encoding == NormalEncoding::FromDepth {
            let at = |dx: i32, dy: i32| self.eye_depth(fc, [p[0] + dx, p[1] + dy]);
            let n = normal_from_depths(fc, p, if d > 0.0 { d } else { 1.0 }, at(-1, 0), at(1, 0), at(0, -1), at(0, 1));
            return (d, n);
        }
        let i = (p[1] as u32 * self.width + p[0] as u32) as usize;
        let m = glam::Mat3::from_mat4(glam::Mat4::from_cols_array_2d(&fc.constants.normal_to_view));
        let n = safe_normal(m * self.normal[i], fc.constants.eye_position(p, 1, d.max(1.0)));
        (d, n)
    }

    /// Every surface texel (not sky) in row order: (texel, index, eye depth, normal) as
    /// [`GBuffer::texel`] reads them.
    pub fn surface_texels<'a>(&'a self, fc: &'a CpuFrame) -> impl Iterator<Item = ([i32; 2], usize, f32, Vec3)> + 'a {
        let w = self.width as i32;
        (0..(self.width * self.height) as usize).filter_map(move |i| {
            let p = [i as i32 % w, i as i32 / w];
            let (d, n) = self.texel(fc, p);
            (d != 0.0).then_some((p, i, d, n))
        })
    }

    /// Whether each texel (row order) is a surface, not sky.
    pub fn surface_mask(&self, fc: &CpuFrame) -> Vec<bool> {
        let w = self.width as i32;
        (0..(self.width * self.height) as i32).map(|i| self.eye_depth(fc, [i % w, i / w]) != 0.0).collect()
    }

    /// Eye depth of texel `p`; 0 (sky) outside the image.
    pub fn eye_depth(&self, fc: &CpuFrame, p: [i32; 2]) -> f32 {
        if p[0] < 0 || p[1] < 0 || p[0] >= self.width as i32 || p[1] >= self.height as i32 {
            return 0.0;
        }
        fc.constants.eye_depth(self.depth[(p[1] as u32 * self.width + p[0] as u32) as usize])
    }
}

/// Twin of `normal_from_depths()` in `glsl/common.glsl`.
pub fn normal_from_depths(fc: &CpuFrame, p: [i32; 2], d: f32, left: f32, right: f32, up: f32, down: f32) -> Vec3 {
    let at = |dx: i32, dy: i32, depth: f32| fc.constants.eye_position([p[0] + dx, p[1] + dy], 1, depth);
    let c = at(0, 0, d);
    let use_right = right != 0.0 && (left == 0.0 || (right - d).abs() < (d - left).abs());
    let use_down = down != 0.0 && (up == 0.0 || (down - d).abs() < (d - up).abs());
    let dx = if use_right {
        at(1, 0, right) - c
    } else if left != 0.0 {
        c - at(-1, 0, left)
    } else {
        Vec3::ZERO
    };
    let dy = if use_down {
        at(0, 1, down) - c
    } else if up != 0.0 {
        c - at(0, -1, up)
    } else {
        Vec3::ZERO
    };
    let n = dx.cross(dy);
    safe_normal(if n.dot(c) > 0.0 { -n } else { n }, c)
}

/// One level of the downsampled chain, as the GPU stores it: eye depth (0 = sky) and the
/// octahedral-packed normal of each texel.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainLevel {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// 2^level.
    pub scale: u32,
    /// Eye depths, row-major.
    pub depth: Vec<f32>,
    /// Packed normals, row-major.
    pub normal: Vec<u32>,
}

impl ChainLevel {
    pub(crate) fn index(&self, p: [i32; 2]) -> usize {
        (p[1] as u32 * self.width + p[0] as u32) as usize
    }
}

/// A level's (max, average, count) after the combine, as stored (rounded to f16).
pub type LevelValue = [f32; 3];

/// Everything one frame computes.
#[derive(Clone, Debug)]
pub struct FrameResult {
    /// Levels 1..L-1 of the chain.
    pub chain: Vec<ChainLevel>,
    /// (max, average, count) of levels 1..L-1.
    pub level_ao: Vec<Vec<LevelValue>>,
    /// The output image's values (occlusion or accessibility as set).
    pub output: Vec<f32>,
    /// The history this frame writes (the module writes it only with the temporal filter).
    pub history: Vec<u32>,
}

/// The default settings with `edit` applied, for the unit tests: fields set one by one, not
/// by a struct literal.
#[cfg(test)]
pub(crate) fn settings_with(edit: impl FnOnce(&mut Settings)) -> Settings {
    let mut s = Settings::default();
    edit(&mut s);
    s
}

/// How the reference stores the per-level values and the output between stages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// Rounded to f16, as the module's RGBA16F level images and R16F output store them.
    Half,
    /// Kept in f32: the ideal the f16 storage is measured against.
    Full,
}

impl Precision {
    fn store(self, v: f32) -> f32 {
        match self {
            Precision::Half => f16_round(v),
            Precision::Full => v,
        }
    }
}

/// The levels the module dispatches in a frame whose slot's previous frame had `chain` (twin of
/// `Mssao::levels_to_dispatch`): level 1 onwards while the radius at the level's nearest
/// depth reaches half the radius from which the level adds to a texel's AO.
pub fn levels_to_dispatch(fc: &CpuFrame, chain: &[ChainLevel]) -> u32 {
    let spared = |level: usize| 0.5 * first_sample_radius(fc, level);
    let reached = (1..)
        .zip(chain)
        .take_while(|&(l, level)| {
            nearest_depth(level).is_some_and(|d| fc.constants.projected_radius(d, level.scale) >= spared(l))
        })
        .count();
    reached as u32 + 1
}

/// The coarse levels (bit i: level i) of the first `dispatched` whose grid the module walks
/// whole in a frame whose slot's previous frame had `chain` (twin of `Mssao::levels_to_walk_whole`): those
/// where the radius at the level's nearest depth reaches the cap, none when interleaved.
pub fn whole_grid_levels(fc: &CpuFrame, chain: &[ChainLevel], dispatched: u32) -> u32 {
    let r_max = fc.constants.max_radius_pixels;
    let reaches_cap = |level: &ChainLevel| {
        nearest_depth(level).is_some_and(|d| fc.constants.projected_radius(d, level.scale) >= r_max)
    };
    (chain.iter().enumerate().take(dispatched as usize - 1))
        .filter(|&(_, level)| !fc.variant.interleave && reaches_cap(level))
        .fold(0, |mask, (i, _)| mask | 1 << (i + 1))
}

/// The side of the samples pass's tiles, in texels of their level.
pub use crate::passes::TILE;

/// The tiles (`TILE` x `TILE` texels) of each coarse level (index = level; 0 for level
/// 0) that its downsample lists for the samples pass (twin of the count in the plan,
/// `Mssao::listed_tiles`), for the first `downsampled` coarse levels of `chain`.
pub fn listed_tiles(fc: &CpuFrame, chain: &[ChainLevel], downsampled: usize) -> Vec<u32> {
    let listed = |(l, level)| listed_tile_mask(fc, l, level).iter().filter(|&&listed| listed).count() as u32;
    std::iter::once(0).chain((1..).zip(chain).take(downsampled).map(listed)).collect()
}

/// Per tile of coarse level `l` (`level`; row-major, `TILE` x `TILE` texels), whether its
/// downsample lists it for the samples pass: some texel of it lies within the level's reach
/// depth, up to which a texel's radius reaches a sample that adds to its AO.
pub fn listed_tile_mask(fc: &CpuFrame, l: usize, level: &ChainLevel) -> Vec<bool> {
    let reach = fc.constants.reach_depth(level.scale, first_sample_radius(fc, l));
    let reaches = |[x0, y0]: [u32; 2]| {
        (y0..(y0 + TILE).min(level.height)).any(|y| {
            (x0..(x0 + TILE).min(level.width)).any(|x| {
                let d = level.depth[(y * level.width + x) as usize];
                d > 0.0 && d <= reach
            })
        })
    };
    let tiles_x = level.width.div_ceil(TILE);
    (0..level.height.div_ceil(TILE))
        .flat_map(|ty| (0..tiles_x).map(move |tx| [tx * TILE, ty * TILE]))
        .map(reaches)
        .collect()
}

/// The radius from which coarse level `l` adds to a texel's AO (`settings::first_sample_radius`).
fn first_sample_radius(fc: &CpuFrame, l: usize) -> f32 {
    let v = &fc.variant;
    crate::settings::first_sample_radius(v.estimator, v.grid, fc.constants.max_radius_pixels, v.finest_samples, l)
}

fn nearest_depth(level: &ChainLevel) -> Option<f32> {
    level.depth.iter().copied().filter(|&d| d > 0.0).reduce(f32::min)
}

/// One whole frame on the CPU as the module computes it (f16 storage): downsample, coarse
/// levels from the coarsest up, the finest level with temporal reprojection against `history`
/// (read when the constants say so).
pub fn run_frame(fc: &CpuFrame, gbuffer: &GBuffer, levels: u32, history: &[u32]) -> FrameResult {
    run_frame_at(Precision::Half, fc, gbuffer, levels, history)
}

/// [`run_frame`] with the chosen storage precision.
pub fn run_frame_at(
    precision: Precision,
    fc: &CpuFrame,
    gbuffer: &GBuffer,
    levels: u32,
    history: &[u32],
) -> FrameResult {
    let mut chain: Vec<ChainLevel> = Vec::new();
    // Index i holds coarse level i + 1, as `chain` does.
    let mut level_ao: Vec<Vec<LevelValue>> = vec![Vec::new(); (levels as usize).saturating_sub(1)];
    let mut raw_ao = Vec::new();
    let mut result = None;
    // Every level is computed: those the module leaves out add exactly nothing.
    // Either walk of the grid takes the same samples (coarse_ao.comp); ao_grid is both.
    for step in crate::passes::frame_order(levels as usize, levels as usize, |_| crate::passes::GridWalk::Bounded) {
        match step {
            Step::Downsample(level) => {
                let next = match chain.last() {
                    None => downsample_first(fc, gbuffer),
                    Some(prev) => downsample(fc, prev),
                };
                debug_assert_eq!(next.scale, 1 << level);
                chain.push(next);
            }
            Step::CoarseAo(level, _) => raw_ao = coarse_ao(precision, fc, &chain[level - 1]),
            Step::CoarseLevel(level) => {
                let i = level - 1;
                let coarser = chain.get(i + 1).map(|c| (c, level_ao[i + 1].as_slice()));
                level_ao[i] = coarse_level(precision, fc, &chain[i], &raw_ao, coarser);
            }
            Step::Finest => {
                let coarser = chain.first().map(|c| (c, level_ao[0].as_slice()));
                result = Some(finest_level(precision, fc, gbuffer, coarser, history));
            }
        }
    }
    let (output, history) = result.expect("every frame ends with the finest level");
    FrameResult { chain, level_ao, output, history }
}

/// The coarse-level AO pass (`coarse_ao.comp`): each texel's two values on the grid
/// (`ao_grid`), stored at `precision` (`raw_ao.glsl` packs both as f16).
pub fn coarse_ao(precision: Precision, fc: &CpuFrame, level: &ChainLevel) -> Vec<[f32; 2]> {
    let (w, h) = (level.width as i32, level.height as i32);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| [x, y]))
        .map(|p| {
            let i = level.index(p);
            ao_grid(fc, level, p, level.depth[i], decode_normal(level.normal[i])).map(|v| precision.store(v))
        })
        .collect()
}

/// The coarse-level pass (`coarse_level.comp`): blur of the level's `raw` AO ([`coarse_ao`]),
/// upsample, combine; values stored at `precision`.
pub fn coarse_level(
    precision: Precision,
    fc: &CpuFrame,
    level: &ChainLevel,
    raw: &[[f32; 2]],
    coarser: Option<(&ChainLevel, &[LevelValue])>,
) -> Vec<LevelValue> {
    let (w, h) = (level.width as i32, level.height as i32);
    let mut out = Vec::with_capacity(raw.len());
    for y in 0..h {
        for x in 0..w {
            let p = [x, y];
            let i = level.index(p);
            let d = level.depth[i];
            if d == 0.0 {
                out.push([0.0; 3]);
                continue;
            }
            let n = decode_normal(level.normal[i]);
            let ao = if fc.variant.blur { blur(fc, level, raw, p) } else { raw[i] };
            let up = coarser.map_or([0.0; 3], |(c, v)| upsample_coarser(fc, c, v, p, d, n));
            let [m, a, c] = combine(fc, up, ao);
            out.push([m, a, c].map(|v| precision.store(v)));
        }
    }
    out
}

/// The finest-level pass (`finest_level.comp`): Poisson AO, upsample of level 1, final combine,
/// temporal blend. Returns the output values and the history written.
pub fn finest_level(
    precision: Precision,
    fc: &CpuFrame,
    gbuffer: &GBuffer,
    coarser: Option<(&ChainLevel, &[LevelValue])>,
    history: &[u32],
) -> (Vec<f32>, Vec<u32>) {
    let (w, h) = (gbuffer.width as i32, gbuffer.height as i32);
    let depth: Vec<f32> = gbuffer.depth.iter().map(|&z| fc.constants.eye_depth(z)).collect();
    let mut output = Vec::with_capacity(depth.len());
    let mut history_out = Vec::with_capacity(depth.len());
    for y in 0..h {
        for x in 0..w {
            let p = [x, y];
            let (d, n) = gbuffer.texel(fc, p);
            let mut occlusion = 0.0;
            if d != 0.0 {
                let pos = fc.constants.eye_position(p, 1, d);
                let ao = ao_finest(fc, gbuffer, &depth, p, d, n);
                let up = coarser.map_or([0.0; 3], |(c, v)| upsample_coarser(fc, c, v, p, d, n));
                let combined = combine_finest(fc, up, ao, finest_line_share(fc, d, coarser.is_some()));
                occlusion = temporal_blend(fc, pos, final_occlusion(fc, combined), w, h, history);
            }
            history_out.push(pack_history(occlusion, d));
            let value = if fc.constants.output_accessibility != 0 { 1.0 - occlusion } else { occlusion };
            output.push(precision.store(value));
        }
    }
    (output, history_out)
}
