//! Twin of `glsl/downsample.comp`.

use super::CpuFrame;
use super::{decode_normal, encode_normal, ChainLevel, GBuffer};
use glam::Vec3;

/// Level 1 from the engine's G-buffer.
pub fn downsample_first(fc: &CpuFrame, g: &GBuffer) -> ChainLevel {
    downsample_with(fc, g.width, g.height, 1, |p| g.texel(fc, p))
}

/// The next level from a chain level.
pub fn downsample(fc: &CpuFrame, src: &ChainLevel) -> ChainLevel {
    downsample_with(fc, src.width, src.height, src.scale.trailing_zeros() + 1, |p| {
        let i = src.index(p);
        (src.depth[i], decode_normal(src.normal[i]))
    })
}

/// Coarse levels 1 to `levels - 1` (index i holds level i + 1, as `FrameResult::chain` does),
/// each downsampled from the one before.
pub fn downsample_chain(fc: &CpuFrame, g: &GBuffer, levels: u32) -> Vec<ChainLevel> {
    let mut chain: Vec<ChainLevel> = Vec::new();
    for _ in 1..levels {
        let next = match chain.last() {
            None => downsample_first(fc, g),
            Some(finer) => downsample(fc, finer),
        };
        chain.push(next);
    }
    chain
}

fn downsample_with(
    fc: &CpuFrame,
    src_w: u32,
    src_h: u32,
    level: u32,
    child: impl Fn([i32; 2]) -> (f32, Vec3),
) -> ChainLevel {
    let (w, h) = (src_w.div_ceil(2), src_h.div_ceil(2));
    let mut depth = Vec::with_capacity((w * h) as usize);
    let mut normal = Vec::with_capacity((w * h) as usize);
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            let mut z = [0.0f32; 4];
            let mut n = [Vec3::ZERO; 4];
            for k in 0..4 {
                let c = [(2 * x + (k & 1)).min(src_w as i32 - 1), (2 * y + (k >> 1)).min(src_h as i32 - 1)];
                let (d, nn) = child(c);
                z[k as usize] = if d == 0.0 { f32::INFINITY } else { d };
                n[k as usize] = nn;
            }
            for (a, b) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
                if z[b] < z[a] {
                    z.swap(a, b);
                    n.swap(a, b);
                }
            }
            let (mut d, nn) = if z[3] - z[0] <= fc.constants.depth_threshold {
                let sum = n[1] + n[2];
                (0.5 * (z[1] + z[2]), if sum.dot(sum) > 1e-12 { sum.normalize() } else { n[1] })
            } else {
                (z[1], n[1])
            };
            if d.is_infinite() {
                d = 0.0;
            }
            depth.push(d);
            normal.push(encode_normal(nn));
        }
    }
    ChainLevel { width: w, height: h, scale: 1 << level, depth, normal }
}

/// The median-of-4 rule against its written definition, with hand-computed values.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::synthetic::cpu_frame;
    use crate::reference::settings_with;
    use crate::Camera;
    use glam::Mat4;

    /// Level 1 of a `w` x `h` G-buffer of eye depths (0: sky) and normals, standard Z.
    fn level_one(radius: f32, w: u32, h: u32, depth: &[f32], normal: &[Vec3]) -> ChainLevel {
        let projection = Mat4::perspective_rh(1.0, w as f32 / h as f32, 0.1, 100.0);
        // The threshold is depth_threshold (1) times the radius.
        let s = settings_with(|s| s.radius = radius);
        let fc = cpu_frame(&s, Camera { view: Mat4::IDENTITY, projection }, w, h, true).unwrap();
        let c = projection.to_cols_array_2d();
        let raw = |d: f32| if d == 0.0 { 1.0 } else { c[3][2] / d - c[2][2] };
        let g =
            GBuffer { width: w, height: h, depth: depth.iter().map(|&d| raw(d)).collect(), normal: normal.to_vec() };
        downsample_first(&fc, &g)
    }

    fn unit(x: f32, y: f32) -> Vec3 {
        Vec3::new(x, y, 1.0).normalize()
    }

    #[test]
    fn a_parent_takes_the_mean_of_the_middle_children_within_the_threshold_else_the_second_nearest() {
        let n = [unit(0.1, 0.0), unit(0.0, 0.3), unit(-0.2, 0.0), unit(0.0, -0.4)];
        // (eye depths of children 0..3, d_max, the parent's depth, its normal).
        let cases = [
            // Spread 0.6 within 1: sorted 4.0, 4.1, 4.3, 4.6, the middle two (children 2, 1).
            ([4.0, 4.3, 4.1, 4.6], 1.0, 4.2, (n[1] + n[2]).normalize()),
            // Spread 1.5 beyond 1: the second nearest, 4.2 (child 2).
            ([4.0, 5.5, 4.2, 4.4], 1.0, 4.2, n[2]),
            // The same children with d_max 2 (threshold 2): the middle two, 4.2 and 4.4.
            ([4.0, 5.5, 4.2, 4.4], 2.0, 4.3, (n[2] + n[3]).normalize()),
            // A sky child sorts last and spreads them beyond any threshold: the second nearest.
            ([4.0, 0.0, 4.2, 4.4], 1e6, 4.2, n[2]),
            // Three sky children: the second nearest is sky.
            ([0.0, 0.0, 4.2, 0.0], 1.0, 0.0, n[0]),
        ];
        for (z, radius, want_depth, want_normal) in cases {
            let level = level_one(radius, 2, 2, &z, &n);
            assert_eq!((level.width, level.height, level.scale), (1, 1, 2));
            let d = level.depth[0];
            assert!((d - want_depth).abs() <= 2e-5 * want_depth, "{z:?}, d_max {radius}: depth {d}, want {want_depth}");
            if want_depth > 0.0 {
                let got = decode_normal(level.normal[0]);
                assert!(got.dot(want_normal) > 0.9999, "{z:?}, d_max {radius}: normal {got}, want {want_normal}");
            }
        }
    }

    #[test]
    fn odd_extents_clamp_the_children_to_the_last_row_and_column() {
        // 3 x 1: parent 1 has children (2, 0) twice and, clamped down, (2, 0) twice again.
        let n = [Vec3::Z, unit(0.3, 0.0), unit(0.0, 0.3)];
        let level = level_one(1.0, 3, 1, &[2.0, 2.5, 3.0], &n);
        assert_eq!((level.width, level.height), (2, 1));
        assert!((level.depth[0] - 2.25).abs() < 1e-5, "parent 0: {}", level.depth[0]);
        assert!((level.depth[1] - 3.0).abs() < 1e-5, "parent 1: {}", level.depth[1]);
        assert!(decode_normal(level.normal[1]).dot(n[2]) > 0.9999);
    }
}
