//! Twin of `glsl/level_ao.glsl` and of the blur in `glsl/ao_coarse.comp`.

use super::upsample::bilateral_weight;
use super::{decode_normal, ChainLevel};
use crate::frame::FrameConstants;
use glam::{Vec2, Vec3};
use std::sync::OnceLock;

/// The finest level's Poisson disk, parsed from `glsl/poisson.glsl` (the single source).
pub fn poisson_disk() -> &'static [Vec2] {
    static DISK: OnceLock<Vec<Vec2>> = OnceLock::new();
    DISK.get_or_init(|| {
        include_str!("../../glsl/poisson.glsl")
            .lines()
            .filter_map(|l| l.trim().strip_prefix("vec2(")?.split(')').next().map(str::to_owned))
            .map(|pair| {
                let v: Vec<f32> = pair.split(',').map(|s| s.trim().parse().expect("poisson number")).collect();
                Vec2::new(v[0], v[1])
            })
            .collect()
    })
}

/// The falloff rho(d) = 1 - min(1, d^2 / d_max^2).
pub fn falloff(fc: &FrameConstants, dist2: f32) -> f32 {
    let dmax = fc.ao_params[0];
    1.0 - (dist2 / (dmax * dmax)).min(1.0)
}

/// Projected radius of influence in texels of a level of `scale` at eye depth `d`, capped.
pub fn projected_radius(fc: &FrameConstants, d: f32, scale: u32) -> f32 {
    let pixels_per_unit = 0.5 * fc.extent[1] / scale as f32 * fc.proj[1].abs() / d;
    fc.ao_params[1].min(fc.ao_params[0] * pixels_per_unit)
}

#[allow(clippy::too_many_arguments)]
fn ao_sample(
    fc: &FrameConstants,
    depth_at: &impl Fn([i32; 2]) -> f32,
    q: [i32; 2],
    extent: [i32; 2],
    scale: u32,
    pos: Vec3,
    n: Vec3,
    acc: &mut [f32; 2],
) {
    if q[0] < 0 || q[1] < 0 || q[0] >= extent[0] || q[1] >= extent[1] {
        return;
    }
    let dq = depth_at(q);
    acc[1] += 1.0;
    if dq == 0.0 {
        return;
    }
    let v = fc.eye_position(q, scale, dq) - pos;
    acc[0] += occlusion_term(fc, n, v);
}

/// rho(|v|) * max(0, n . v / |v|) for an occluder at offset `v`; 0 for a zero offset.
pub fn occlusion_term(fc: &FrameConstants, n: Vec3, v: Vec3) -> f32 {
    let dist2 = v.dot(v).max(1e-30);
    n.dot(v).max(0.0) / dist2.sqrt() * falloff(fc, dist2)
}

fn average(acc: [f32; 2]) -> [f32; 2] {
    [if acc[1] > 0.0 { acc[0] / acc[1] } else { 0.0 }, acc[1]]
}

/// (AO, sample count) at a coarse level's texel: the dense grid of odd offsets.
pub fn ao_grid(fc: &FrameConstants, level: &ChainLevel, p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    if d == 0.0 {
        return [0.0; 2];
    }
    let pos = fc.eye_position(p, level.scale, d);
    let r = projected_radius(fc, d, level.scale);
    let extent = [level.width as i32, level.height as i32];
    let depth_at = |q: [i32; 2]| level.depth[level.index(q)];
    let mut acc = [0.0; 2];
    for oy in (-7..=7i32).step_by(2) {
        if oy.abs() as f32 > r {
            continue;
        }
        for ox in (-7..=7i32).step_by(2) {
            if ox.abs() as f32 > r {
                continue;
            }
            ao_sample(fc, &depth_at, [p[0] + ox, p[1] + oy], extent, level.scale, pos, n, &mut acc);
        }
    }
    average(acc)
}

/// (AO, sample count) at a full-resolution texel: the Poisson disk scaled by the radius.
/// `depth` holds eye depths of the whole level.
pub fn ao_poisson(fc: &FrameConstants, depth: &[f32], w: i32, h: i32, p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    if d == 0.0 {
        return [0.0; 2];
    }
    let pos = fc.eye_position(p, 1, d);
    let r = projected_radius(fc, d, 1);
    let depth_at = |q: [i32; 2]| depth[(q[1] * w + q[0]) as usize];
    let mut acc = [0.0; 2];
    for offset in &poisson_disk()[..fc.counts[0] as usize] {
        let q = [(p[0] as f32 + 0.5 + offset.x * r).floor() as i32, (p[1] as f32 + 0.5 + offset.y * r).floor() as i32];
        if q == p {
            continue;
        }
        ao_sample(fc, &depth_at, q, [w, h], 1, pos, n, &mut acc);
    }
    average(acc)
}

/// The 3x3 bilateral blur (Gaussian 1-2-1 x depth x normal weights) of raw (AO, count) at `p`,
/// which must be a surface texel.
pub fn blur(fc: &FrameConstants, level: &ChainLevel, raw: &[[f32; 2]], p: [i32; 2]) -> f32 {
    let i = level.index(p);
    let (d, n) = (level.depth[i], decode_normal(level.normal[i]));
    let (mut acc, mut wsum) = (0.0, 0.0);
    for oy in -1..=1i32 {
        for ox in -1..=1i32 {
            let q = [p[0] + ox, p[1] + oy];
            if q[0] < 0 || q[1] < 0 || q[0] >= level.width as i32 || q[1] >= level.height as i32 {
                continue;
            }
            let j = level.index(q);
            if level.depth[j] == 0.0 {
                continue;
            }
            let g = ((2 - ox.abs()) * (2 - oy.abs())) as f32;
            let w = g * bilateral_weight(fc, d, n, level.depth[j], decode_normal(level.normal[j]));
            acc += w * raw[j][0];
            wsum += w;
        }
    }
    acc / wsum
}
