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

/// Carries the coarser levels' result up with this level's two values (twin of `combine`):
/// published, (AO, count) onto (max, sum, count) in, (max, average, count) out; horizon, the
/// levels adding in two totals (the rings beyond the finest disc, and with level 1's inner
/// band), and 1.
pub fn combine(fc: &CpuFrame, coarser: [f32; 3], [ao, count]: [f32; 2]) -> [f32; 3] {
    if !fc.published_estimator() {
        return [coarser[0] + ao, coarser[1] + count, 1.0];
    }
    let m = coarser[0].max(ao);
    let s = coarser[1] + ao * count;
    let c = coarser[2] + count;
    [m, if c > 0.0 { s / c } else { 0.0 }, c]
}

/// The finest pass's combine with its (AO, count) (twin of `combine_finest`): horizon, `share`
/// of the finest disc from its lines over the coarser rings, the rest from level 1's inner band.
pub fn combine_finest(fc: &CpuFrame, coarser: [f32; 3], ao: [f32; 2], share: f32) -> [f32; 3] {
    if fc.published_estimator() {
        return combine(fc, coarser, ao);
    }
    let total = share * (coarser[0] + ao[0]) + (1.0 - share) * coarser[1];
    [total, total, 1.0]
}

/// The occlusion from the combined levels (twin of `final_occlusion`).
pub fn final_occlusion(fc: &CpuFrame, combined: [f32; 3]) -> f32 {
    if !fc.published_estimator() {
        combined[0].min(1.0)
    } else {
        1.0 - (1.0 - combined[0]) * (1.0 - combined[1])
    }
}

/// The bilateral weights, the bilinear upsample and the two combines against their written
/// formulas, with hand-computed values.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::synthetic::cpu_frame;
    use crate::reference::{encode_normal, settings_with};
    use crate::{Camera, Estimator, Settings};
    use glam::Mat4;

    fn frame(s: &Settings) -> CpuFrame {
        let camera = Camera { view: Mat4::IDENTITY, projection: Mat4::perspective_rh(1.0, 1.5, 0.1, 100.0) };
        cpu_frame(s, camera, 24, 16, true).unwrap()
    }

    #[test]
    fn the_bilateral_weight_is_the_depth_term_times_the_normal_term() {
        // Published: (1 / (1 + 0.2 |dz| / d_max))^16 ((n . n_k + 1.1) / 2.1)^8.
        let fc = frame(&Settings::default());
        assert!(fc.variant.bilateral_powers.is_some());
        let (n, side, back) = (Vec3::Z, Vec3::X, -Vec3::Z);
        let half = Vec3::new(0.6, 0.0, 0.8); // n . n_k = 0.8
        for (d, dk, nk, want) in [
            (2.0, 2.0, n, 1.0),
            (2.0, 3.0, n, 1.2f64.powi(-16)),
            (3.0, 2.0, n, 1.2f64.powi(-16)),
            (2.0, 2.0, side, (1.1f64 / 2.1).powi(8)),
            (2.0, 2.0, back, (0.1f64 / 2.1).powi(8)),
            (2.0, 2.0, half, (1.9f64 / 2.1).powi(8)),
            (5.0, 7.5, half, 1.5f64.powi(-16) * (1.9f64 / 2.1).powi(8)),
        ] {
            let got = f64::from(bilateral_weight(&fc, d, n, dk, nk));
            assert!((got - want).abs() <= 1e-5 * want, "d {d}, d_k {dk}, n_k {nk}: {got}, want {want}");
        }
        // Fractional exponents (the powf form) with d_max 2 (depth differences scaled by
        // 0.2 / 2), offset 0.5: t_z 2.5, t_n 1.5.
        let s = settings_with(|s| {
            s.radius = 2.0;
            s.depth_exponent = 2.5;
            s.normal_exponent = 1.5;
            s.normal_offset = 0.5;
        });
        let fc = frame(&s);
        assert!(fc.variant.bilateral_powers.is_none());
        let got = f64::from(bilateral_weight(&fc, 4.0, n, 7.0, half));
        let want = 1.3f64.powf(-2.5) * (2.3f64 / 2.5).powf(1.5);
        assert!((got - want).abs() <= 1e-5 * want, "fractional: {got}, want {want}");
    }

    fn coarse_level(depth: [f32; 4], normals: [Vec3; 4]) -> ChainLevel {
        ChainLevel { width: 2, height: 2, scale: 2, depth: depth.to_vec(), normal: normals.map(encode_normal).to_vec() }
    }

    #[test]
    fn the_upsample_weighs_the_four_nearest_coarse_texels_bilinearly() {
        let fc = frame(&Settings::default());
        let level = coarse_level([3.0; 4], [Vec3::Z; 4]);
        // (max, average, count) per coarse texel; the upsample returns (max, sum, count).
        let values: Vec<LevelValue> = vec![[0.1, 0.2, 10.0], [0.3, 0.4, 20.0], [0.5, 0.1, 30.0], [0.7, 0.3, 40.0]];
        let as_sum = |v: LevelValue| Vec3::new(v[0], v[1] * v[2], v[2]);
        // Fine texel (1, 1) (centre at 1.5, coarse coordinate 0.75) is 3/4 coarse texel 0 and
        // 1/4 texel 1 on each axis; fine texel (2, 1) is 1/4, 3/4 across, 3/4, 1/4 down.
        for (p, w) in [([1, 1], [9.0, 3.0, 3.0, 1.0]), ([2, 1], [3.0, 9.0, 1.0, 3.0]), ([2, 2], [1.0, 3.0, 3.0, 9.0])] {
            let want = (0..4).map(|k| w[k] / 16.0 * as_sum(values[k])).sum::<Vec3>();
            let got = Vec3::from_array(upsample_coarser(&fc, &level, &values, p, 3.0, Vec3::Z));
            assert!((got - want).length() < 1e-5, "fine texel {p:?}: {got}, want {want}");
        }
        // At a fine texel on the image border the clamped neighbours are the border texels.
        let got = Vec3::from_array(upsample_coarser(&fc, &level, &values, [0, 0], 3.0, Vec3::Z));
        assert!((got - as_sum(values[0])).length() < 1e-5, "corner: {got}");
        // A coarse texel of another normal (n . n_k = 0) counts by ((0 + 1.1) / 2.1)^8, one of
        // sky not at all.
        let level = coarse_level([3.0, 3.0, 3.0, 0.0], [Vec3::Z, Vec3::X, Vec3::Z, Vec3::Z]);
        let wn = (1.1f32 / 2.1).powi(8);
        let w = [9.0, 3.0 * wn, 3.0, 0.0];
        let want = (0..4).map(|k| w[k] * as_sum(values[k])).sum::<Vec3>() / w.iter().sum::<f32>();
        let got = Vec3::from_array(upsample_coarser(&fc, &level, &values, [1, 1], 3.0, Vec3::Z));
        assert!((got - want).length() < 1e-4, "bilateral: {got}, want {want}");
    }

    #[test]
    fn the_published_levels_carry_max_sum_and_count_and_end_in_the_papers_combine() {
        let fc = frame(&Settings::default());
        // Coarser: max 0.3 over 10 samples summing to 2 (average 0.2); this level: 0.5 over 30.
        // max 0.5, average (2 + 15) / 40, count 40.
        let [m, a, c] = combine(&fc, [0.3, 2.0, 10.0], [0.5, 30.0]);
        assert!((m - 0.5).abs() < 1e-7 && (a - 0.425).abs() < 1e-7 && c == 40.0, "{m} {a} {c}");
        let [m, a, c] = combine(&fc, [0.6, 2.0, 10.0], [0.1, 10.0]);
        assert!((m - 0.6).abs() < 1e-7 && (a - 0.15).abs() < 1e-7 && c == 20.0, "{m} {a} {c}");
        assert_eq!(combine(&fc, [0.0; 3], [0.0; 2]), [0.0; 3], "no samples anywhere");
        // 1 - (1 - max)(1 - average): 1 - 0.5 * 0.575.
        assert!((final_occlusion(&fc, [0.5, 0.425, 40.0]) - 0.7125).abs() < 1e-6);
        assert!((final_occlusion(&fc, [0.2, 0.1, 7.0]) - 0.28).abs() < 1e-6);
        assert_eq!(final_occlusion(&fc, [0.0, 0.0, 3.0]), 0.0);
    }

    #[test]
    fn the_horizon_levels_add_and_end_at_the_whole_hemisphere() {
        let s = settings_with(|s| s.estimator = Estimator::Horizon);
        let fc = frame(&s);
        // Each total adds its own value: the rings beyond the finest disc, and with level 1's
        // inner band.
        let [m, a, c] = combine(&fc, [0.2, 0.25, 1.0], [0.3, 0.4]);
        assert!((m - 0.5).abs() < 1e-7 && (a - 0.65).abs() < 1e-7 && c == 1.0, "{m} {a} {c}");
        // The finest pass: half the disc from its lines (0.5 + 0.2), half from the band (0.65).
        let [t, t2, c] = combine_finest(&fc, [0.5, 0.65, 1.0], [0.2, 16.0], 0.5);
        assert!((t - 0.675).abs() < 1e-7 && t2 == t && c == 1.0, "{t} {t2} {c}");
        assert_eq!(combine_finest(&fc, [0.5, 0.65, 1.0], [0.2, 16.0], 1.0), [0.7, 0.7, 1.0]);
        assert_eq!(combine_finest(&fc, [0.5, 0.65, 1.0], [0.0, 0.0], 0.0), [0.65, 0.65, 1.0]);
        assert!((final_occlusion(&fc, [0.45, 0.45, 1.0]) - 0.45).abs() < 1e-7);
        assert_eq!(final_occlusion(&fc, [1.3, 1.3, 1.0]), 1.0);
    }
}
