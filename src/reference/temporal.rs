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
