//! Twin of `glsl/temporal.glsl`.

use super::CpuFrame;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// Packs occlusion (10-bit unorm) and eye depth (top 22 bits of its float) into one texel.
pub fn pack_history(ao: f32, d: f32) -> u32 {
    (d.to_bits() & 0xFFFF_FC00) | (ao.clamp(0.0, 1.0) * 1023.0).round_ties_even() as u32
}

/// Occlusion stored in a history texel.
pub fn history_ao(h: u32) -> f32 {
    (h & 0x3FF) as f32 / 1023.0
}

/// Eye depth stored in a history texel.
pub fn history_depth(h: u32) -> f32 {
    f32::from_bits(h & 0xFFFF_FC00)
}

/// `FrameConstants::history_taps` of [`crate::HistoryTaps::Nearest`].
const HISTORY_TAPS_NEAREST: u32 = 0;

/// Whether history texel `h` holds the surface at previous eye depth `d`.
fn history_matches(fc: &CpuFrame, h: u32, d: f32) -> bool {
    (1.0 - history_depth(h) / d).abs() < fc.constants.history_depth_tolerance
}

/// Blends `ao` at eye position `pos` with the history it reprojects to, if accepted: the
/// texel it falls in, or the depth-aware bilinear footprint around it.
pub fn temporal_blend(fc: &CpuFrame, pos: Vec3, ao: f32, w: i32, h: i32, history: &[u32]) -> f32 {
    if fc.constants.history_valid == 0 {
        return ao;
    }
    let clip = Mat4::from_cols_array_2d(&fc.constants.reproject) * Vec4::new(pos.x, pos.y, pos.z, 1.0);
    if !(clip.w > 0.0) {
        return ao;
    }
    let uv = Vec2::new(clip.x / clip.w, clip.y / clip.w) * 0.5 + 0.5;
    let weight = fc.constants.history_weight;
    let on_screen = |t: Vec2| t.x >= 0.0 && t.y >= 0.0 && t.x < w as f32 && t.y < h as f32;
    let read = |t: Vec2| history[(t.y as i32 * w + t.x as i32) as usize];
    if fc.constants.history_taps == HISTORY_TAPS_NEAREST {
        let texel = (uv * Vec2::new(w as f32, h as f32)).floor();
        if !on_screen(texel) {
            return ao;
        }
        let texel = read(texel);
        if !history_matches(fc, texel, clip.w) {
            return ao;
        }
        return weight * history_ao(texel) + (1.0 - weight) * ao;
    }
    let at = uv * Vec2::new(w as f32, h as f32) - 0.5;
    let base = at.floor();
    let f = at - base;
    let (mut sum, mut weights) = (0.0f32, 0.0f32);
    for k in 0..4 {
        let o = Vec2::new((k & 1) as f32, (k >> 1) as f32);
        let texel = base + o;
        if !on_screen(texel) {
            continue;
        }
        let texel = read(texel);
        if !history_matches(fc, texel, clip.w) {
            continue;
        }
        let mix = |a: f32, b: f32, t: f32| a * (1.0 - t) + b * t;
        let tap = mix(1.0 - f.x, f.x, o.x) * mix(1.0 - f.y, f.y, o.y);
        sum += tap * history_ao(texel);
        weights += tap;
    }
    if !(weights > 0.0) {
        return ao;
    }
    weight * (sum / weights) + (1.0 - weight) * ao
}

/// The history test and the blend against their written definitions, with a reprojection
/// matrix and history written by hand.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::FrameConstants;
    use crate::passes::ShaderVariant;
    use crate::Settings;

    const W: i32 = 8;
    const H: i32 = 6;

    /// Previous clip space from current eye space: the previous camera `shift` (in eye space)
    /// from the current one, projection P00 = P11 = 1 (clip.w = -z).
    fn frame(shift: Vec3, tolerance: f32) -> CpuFrame {
        let projection = Mat4::from_cols(
            Vec4::new(1.0, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 1.0, 0.0, 0.0),
            Vec4::new(0.0, 0.0, -1.0, -1.0),
            Vec4::new(0.0, 0.0, -0.1, 0.0),
        );
        let reproject = projection * Mat4::from_translation(-shift);
        let constants = FrameConstants {
            reproject: reproject.to_cols_array_2d(),
            history_weight: 0.6,
            history_valid: 1,
            history_depth_tolerance: tolerance,
            ..Default::default()
        };
        CpuFrame { constants, variant: ShaderVariant::new(&Settings::default(), None) }
    }

    /// A history of `W` x `H` texels holding `ao` at eye depth `depth` at texel `t` only (the
    /// others full occlusion at depth 1000, which no test accepts).
    fn history(t: [i32; 2], ao: f32, depth: f32) -> Vec<u32> {
        let mut h = vec![pack_history(1.0, 1000.0); (W * H) as usize];
        h[(t[1] * W + t[0]) as usize] = pack_history(ao, depth);
        h
    }

    #[test]
    fn the_history_packs_occlusion_in_ten_bits_and_depth_in_twenty_two() {
        let t = pack_history(512.0 / 1023.0, 2.5);
        assert_eq!(history_ao(t), 512.0 / 1023.0);
        assert_eq!(history_depth(t), 2.5); // 2.5 has a short mantissa: exact
        assert!((history_depth(pack_history(0.0, 3.1)) / 3.1 - 1.0).abs() < 6.2e-5);
        assert_eq!(history_ao(pack_history(1.7, 1.0)), 1.0);
        assert_eq!(history_ao(pack_history(-0.2, 1.0)), 0.0);
    }

    #[test]
    fn the_blend_reads_the_texel_the_point_was_at_and_tests_its_depth() {
        let ao = 0.25;
        let stored = 512.0 / 1023.0;
        let blended = 0.6 * stored + 0.4 * ao;
        // (0.3, -0.2, -2): ndc (0.15, -0.1), uv (0.575, 0.45): texel (4, 2) of 8 x 6.
        let pos = Vec3::new(0.3, -0.2, -2.0);
        let fc = frame(Vec3::ZERO, 0.01);
        // Relative depth differences 0.5% accepted, 1.5% rejected, on both sides.
        for (d_prev, want) in [(2.01, blended), (1.99, blended), (2.03, ao), (1.97, ao), (4.0, ao), (0.0, ao)] {
            let got = temporal_blend(&fc, pos, ao, W, H, &history([4, 2], stored, d_prev));
            assert!((got - want).abs() < 1e-6, "previous depth {d_prev}: {got}, want {want}");
        }
        // The tolerance is the setting's: at 5%, 3% is accepted and 6% rejected.
        let fc = frame(Vec3::ZERO, 0.05);
        for (d_prev, want) in [(2.06, blended), (1.94, blended), (2.13, ao), (1.87, ao)] {
            let got = temporal_blend(&fc, pos, ao, W, H, &history([4, 2], stored, d_prev));
            assert!((got - want).abs() < 1e-6, "tolerance 5%, previous depth {d_prev}: {got}, want {want}");
        }
        // Non-finite history depths are rejected.
        for bits in [0x7FC0_0000u32, 0x7F80_0000] {
            let mut h = history([4, 2], stored, 2.0);
            h[(2 * W + 4) as usize] = bits | 1023;
            assert_eq!(temporal_blend(&fc, pos, ao, W, H, &h), ao, "history depth bits {bits:#x}");
        }
        // The previous camera 0.5 to the right: previous eye (-0.2, -0.2, -2), ndc (-0.1, -0.1),
        // uv (0.45, 0.45): texel (3, 2); the texel it is at now no longer holds it.
        let fc = frame(Vec3::X * 0.5, 0.01);
        let got = temporal_blend(&fc, pos, ao, W, H, &history([3, 2], stored, 2.0));
        assert!((got - blended).abs() < 1e-6, "moved camera: {got}, want {blended}");
        assert_eq!(temporal_blend(&fc, pos, ao, W, H, &history([4, 2], stored, 2.0)), ao);
        // The previous camera 0.2 behind: previous eye (0.3, -0.2, -2.2), ndc (0.136, -0.091),
        // uv (0.568, 0.455): texel (4, 2), whose depth is tested against the previous depth 2.2,
        // not the current 2.
        let fc = frame(Vec3::Z * 0.2, 0.01);
        let got = temporal_blend(&fc, pos, ao, W, H, &history([4, 2], stored, 2.2));
        assert!((got - blended).abs() < 1e-6, "camera moved back: {got}, want {blended}");
        assert_eq!(temporal_blend(&fc, pos, ao, W, H, &history([4, 2], stored, 2.0)), ao);
        let fc = frame(Vec3::X * 0.5, 0.01);
        // Off the previous screen (ndc x = 1.1), behind the previous camera, or no history.
        let far_right = Vec3::new(2.7, 0.0, -2.0); // previous eye x 2.2, ndc 1.1
        assert_eq!(temporal_blend(&fc, far_right, ao, W, H, &vec![pack_history(1.0, 2.0); (W * H) as usize]), ao);
        let behind = Vec3::new(0.0, 0.0, 1.0);
        assert_eq!(temporal_blend(&fc, behind, ao, W, H, &vec![pack_history(1.0, -1.0); (W * H) as usize]), ao);
        let mut off = frame(Vec3::ZERO, 0.01);
        off.constants.history_valid = 0;
        assert_eq!(temporal_blend(&off, pos, ao, W, H, &history([4, 2], stored, 2.0)), ao);
    }
}
