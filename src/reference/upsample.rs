//! Twin of `glsl/upsample.glsl`.

use super::CpuFrame;
use super::{decode_normal, ChainLevel, LevelValue};
use glam::Vec3;

/// Cap of the scaled depth difference (`MAX_DEPTH_DIFFERENCE` in `glsl/common.glsl`): keeps
/// the shader's log2 finite, so that `t_z` = 0 gives a weight of 1 there too.
const MAX_DEPTH_DIFFERENCE: f32 = 1e30;

/// The bilateral weight between a texel (d, n) and a neighbour (dk, nk).
pub fn bilateral_weight(fc: &CpuFrame, d: f32, n: Vec3, dk: f32, nk: Vec3) -> f32 {
    let c = &fc.constants;
    let depth_term = 1.0 + (c.depth_difference_scale * (dk - d).abs()).min(MAX_DEPTH_DIFFERENCE);
    let normal_term = (n.dot(nk) + 1.0 + c.normal_offset) / (2.0 + c.normal_offset);
    match fc.variant.bilateral_powers {
        Some([tz, tn]) => integer_power(1.0 / depth_term, tz) * integer_power(normal_term, tn),
        None => (1.0 / depth_term).powf(c.depth_exponent) * normal_term.powf(c.normal_exponent),
    }
}

/// x^e by square and multiply, in the shader's order (twin of `integer_power`).
pub fn integer_power(mut x: f32, e: u32) -> f32 {
    let mut result = 1.0;
    for bit in 0..7 {
        if (e >> bit) & 1 != 0 {
            result *= x;
        }
        x *= x;
    }
    result
}

/// Bilateral upsample at texel `p` of the level below `coarse`: the weighted mean of the 4
/// nearest coarse texels' (max, sum, count), falling back to the texel containing `p` when
/// every weight is zero. Returns (max, sum, count).
pub fn upsample_coarser(
    fc: &CpuFrame,
    coarse: &ChainLevel,
    values: &[LevelValue],
    p: [i32; 2],
    d: f32,
    n: Vec3,
) -> [f32; 3] {
    let last = [coarse.width as i32 - 1, coarse.height as i32 - 1];
    let c0 = [((p[0] + 1) >> 1) - 1, ((p[1] + 1) >> 1) - 1];
    let f = [if p[0] & 1 == 0 { 0.75 } else { 0.25 }, if p[1] & 1 == 0 { 0.75 } else { 0.25 }];
    let value = |c: [i32; 2]| {
        let [m, a, k] = values[coarse.index(c)];
        Vec3::new(m, a * k, k)
    };
    let mut acc = Vec3::ZERO;
    let mut wsum = 0.0;
    for k in 0..4 {
        let o = [k & 1, k >> 1];
        let c = [(c0[0] + o[0]).clamp(0, last[0]), (c0[1] + o[1]).clamp(0, last[1])];
        let wb = (if o[0] == 1 { f[0] } else { 1.0 - f[0] }) * (if o[1] == 1 { f[1] } else { 1.0 - f[1] });
        let i = coarse.index(c);
        let dk = coarse.depth[i];
        let w = if dk == 0.0 { 0.0 } else { wb * bilateral_weight(fc, d, n, dk, decode_normal(coarse.normal[i])) };
        acc += w * value(c);
        wsum += w;
    }
    if wsum > 1e-30 {
        return (acc / wsum).to_array();
    }
    value([(p[0] >> 1).clamp(0, last[0]), (p[1] >> 1).clamp(0, last[1])]).to_array()
}

/// Carries the coarser levels' result up with this level's AO and sample count (twin of
/// `combine`): published (max, sum, count) in, (max, average, count) out; horizon (total,
/// total, 1) in and out, the levels adding.
pub fn combine(fc: &CpuFrame, coarser: [f32; 3], ao: f32, count: f32) -> [f32; 3] {
    if !fc.published_estimator() {
        let total = coarser[0] + ao;
        return [total, total, 1.0];
    }
    let m = coarser[0].max(ao);
    let s = coarser[1] + ao * count;
    let c = coarser[2] + count;
    [m, if c > 0.0 { s / c } else { 0.0 }, c]
}

/// The occlusion from the combined levels (twin of `final_occlusion`).
pub fn final_occlusion(fc: &CpuFrame, combined: [f32; 3]) -> f32 {
    if !fc.published_estimator() {
        combined[0].min(1.0)
    } else {
        1.0 - (1.0 - combined[0]) * (1.0 - combined[1])
    }
}
