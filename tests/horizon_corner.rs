//! The horizon estimator on the inner corner's closed form, on the CPU reference (the GPU twin
//! is held to it by tests/passes.rs), where the levels' split matters: at `r_max` 5 each coarse
//! level's inner disc (half the finer level's radius, 2.5 texels) holds only the 4 diagonal
//! offsets of its grid, so half the octants of the inner horizon are empty.

use glam::Vec3;
use mssao::harness::synthetic::{self as scene, Prim};
use mssao::reference;
use mssao::{Estimator, Levels, OutputValue, Settings};

/// The corner's closed form (as in tests/module.rs): a floor point at k d_max from a wall.
fn corner_closed_form(k: f32) -> f32 {
    if k >= 1.0 {
        return 0.0;
    }
    let pi = std::f32::consts::PI;
    2.0 / pi * (pi / 4.0 * (1.0 + 2.0 * k * k) - 1.5 * k * (1.0 - k * k).sqrt() - (0.5 + k * k) * k.asin())
}

/// (mean AO, mean closed form) over the corner's floor texels within d_max of the wall, away
/// from the image border, at `w` x `h` with `r_max` and `finest_samples`.
fn corner(w: u32, h: u32, r_max: f32, finest_samples: u32) -> (f32, f32) {
    let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::new(0.0, 0.0, 0.5), w as f32 / h as f32, 0.1, 100.0);
    let prims =
        [Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }];
    let g = scene::raycast(&prims, &camera, w, h, 1.0);
    let mut s = Settings::default();
    s.estimator = Estimator::Horizon;
    s.levels = Levels::Fixed(6);
    s.r_max = r_max;
    s.finest_samples = finest_samples;
    s.temporal_weight = None;
    s.output = OutputValue::Occlusion;
    let fc = scene::cpu_frame(&s, camera, w, h, true).unwrap();
    let out = reference::run_frame(&fc, &g, 6, &[]).output;
    let to_world = camera.view.inverse();
    let floor_normal = glam::Mat3::from_mat4(camera.view) * Vec3::Y;
    let margin = (w / 10) as i32;
    let (mut sum, mut truth, mut n) = (0.0, 0.0, 0.0);
    for (p, i, d, nrm) in g.surface_texels(&fc) {
        let world = to_world.transform_point3(fc.constants.eye_position(p, 1, d));
        let inside = p[0] >= margin && p[1] >= margin && p[0] < w as i32 - margin && p[1] < h as i32 - margin;
        if nrm.dot(floor_normal) < 0.99 || world.y.abs() > 1e-3 || !inside || !(0.0..1.0).contains(&world.z) {
            continue;
        }
        sum += out[i];
        truth += corner_closed_form(world.z);
        n += 1.0;
    }
    (sum / n, truth / n)
}

/// At `r_max` 5 with 16 finest samples (4 lines of 4 steps) and 6 levels, the whole grid, at
/// two resolutions: within 15% of the closed form (measured +5.6% at 128x96 and +12.2% at
/// 256x192). When an octant with no inner sample is taken to be open below the ring, the ring
/// there counts what the finer levels already counted: +10.8% and +17.4%. (With octant maxima
/// at the finest level, before d8a90d3: +18.7% and +19.2%, the mutation +23.9% and +24.4%.)
#[test]
fn a_corner_at_r_max_5_counts_no_octant_the_finer_levels_counted() {
    for (w, h) in [(128, 96), (256, 192)] {
        let (ao, truth) = corner(w, h, 5.0, 16);
        eprintln!("{w}x{h}: horizon {ao:.4}, closed form {truth:.4}, ratio {:.3}", ao / truth);
        assert!((ao / truth - 1.0).abs() < 0.15, "{w}x{h}: horizon {ao} against the closed form {truth}");
    }
}
