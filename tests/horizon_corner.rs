//! The horizon estimator on the inner corner's closed form, on the CPU reference (the GPU twin
//! is held to it by tests/passes.rs), where the levels' split matters: at `r_max` 5 each coarse
//! level's inner disc (half the finer level's radius, 2.5 texels) holds only the 4 diagonal
//! offsets of its grid, so half the octants of the inner horizon are empty.

mod common;

use common::corner_closed_form;
use glam::Vec3;
use mssao::harness::synthetic::{self as scene, Prim};
use mssao::reference;
use mssao::{Estimator, Levels, OutputValue, Settings};

/// One floor texel of the corner: the horizon estimator's AO, the closed form, and the
/// finest level's projected radius there.
struct FloorTexel {
    ao: f32,
    truth: f32,
    radius_texels: f32,
}

/// How the corner is sampled: the image, the estimator's grid and radius, and whether the
/// module reads the G-buffer's normals (`normals`) or reconstructs them from depth.
struct Corner {
    w: u32,
    h: u32,
    levels: u32,
    r_max: f32,
    finest_samples: u32,
    d_max: f32,
    normals: bool,
}

/// The corner's floor texels within d_max of the wall, away from the image border, with the
/// horizon estimator.
fn corner_floor(c: Corner) -> Vec<FloorTexel> {
    let Corner { w, h, levels, r_max, finest_samples, d_max, normals } = c;
    let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::new(0.0, 0.0, 0.5), w as f32 / h as f32, 0.1, 100.0);
    let prims =
        [Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }];
    let g = scene::raycast(&prims, &camera, w, h, 1.0);
    let mut s = Settings::default();
    s.estimator = Estimator::Horizon;
    s.levels = Levels::Fixed(levels);
    s.r_max = r_max;
    s.finest_samples = finest_samples;
    s.radius = d_max;
    s.temporal_weight = None;
    s.output = OutputValue::Occlusion;
    let fc = scene::cpu_frame(&s, camera, w, h, normals).unwrap();
    let out = reference::run_frame(&fc, &g, levels, &[]).output;
    let to_world = camera.view.inverse();
    let floor_normal = glam::Mat3::from_mat4(camera.view) * Vec3::Y;
    let margin = (w / 10) as i32;
    g.surface_texels(&fc)
        .filter_map(|(p, i, d, nrm)| {
            let world = to_world.transform_point3(fc.constants.eye_position(p, 1, d));
            let inside = p[0] >= margin && p[1] >= margin && p[0] < w as i32 - margin && p[1] < h as i32 - margin;
            let on_floor = nrm.dot(floor_normal) >= 0.99 && world.y.abs() <= 1e-3;
            (on_floor && inside && (0.0..d_max).contains(&world.z)).then(|| FloorTexel {
                ao: out[i],
                truth: corner_closed_form(world.z / d_max),
                radius_texels: reference::projected_radius(&fc, d, 1),
            })
        })
        .collect()
}

/// (mean AO, mean closed form) over the corner's floor at d_max 1 with 6 levels and the
/// G-buffer's normals.
fn corner(w: u32, h: u32, r_max: f32, finest_samples: u32) -> (f32, f32) {
    let floor = corner_floor(Corner { w, h, levels: 6, r_max, finest_samples, d_max: 1.0, normals: true });
    let n = floor.len() as f32;
    (floor.iter().map(|t| t.ao).sum::<f32>() / n, floor.iter().map(|t| t.truth).sum::<f32>() / n)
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

/// The finest lines integrate the definition along each line, so more samples only refine it:
/// with one level and the radius within `r_max` (the finest pass covers all of it), normals
/// from depth, the floor's mean relative |error| against the closed form falls from 4 to 16 to
/// 64 samples (measured 66%, 25%, 18%), and is below 30% at 16. Octant maxima over 16 of the
/// Poisson disk's samples (the estimator before the lines) measured 40% there. (With the
/// G-buffer's normals: 71%, 30%, 21%.)
#[test]
fn more_finest_samples_bring_the_finest_lines_closer_to_the_corner_closed_form() {
    let mut report = Vec::new();
    for finest_samples in [4, 16, 64] {
        let floor =
            corner_floor(Corner { w: 160, h: 120, levels: 1, r_max: 8.0, finest_samples, d_max: 0.3, normals: false });
        let widest = floor.iter().map(|t| t.radius_texels).fold(0.0f32, f32::max);
        assert!(floor.len() > 300 && widest < 8.0, "{} texels scored, projected radius up to {widest}", floor.len());
        let n = floor.len() as f32;
        let error = floor.iter().map(|t| (t.ao - t.truth).abs() / t.truth.max(1e-3)).sum::<f32>() / n;
        let bias = floor.iter().map(|t| t.ao - t.truth).sum::<f32>() / n;
        report.push((finest_samples, error, bias));
    }
    eprintln!("(finest samples, mean relative |error|, bias) {report:?}");
    for pair in report.windows(2) {
        assert!(pair[1].1 < pair[0].1, "more samples added error: {report:?}");
    }
    assert!(report[1].1 < 0.3, "16 samples: {report:?}");
}

/// With no finest samples the finest disc is level 1's inner band (the odd offsets within half
/// the finest radius, from the receiver, beside level 1's ring beyond it): the corner at 128x96
/// with 6 levels of the odd grid at `r_max` 5 and 8 within 15% of the closed form
/// (measured -12.5% and -6.0%). Without the band the disc is missing: -25.2% and -40.2%.
#[test]
fn with_no_finest_samples_level_1s_inner_band_covers_the_finest_disc() {
    for r_max in [5.0, 8.0] {
        let (ao, truth) = corner(128, 96, r_max, 0);
        eprintln!("r_max {r_max}: horizon {ao:.4}, closed form {truth:.4}, ratio {:.3}", ao / truth);
        assert!((ao / truth - 1.0).abs() < 0.15, "r_max {r_max}: horizon {ao} against the closed form {truth}");
    }
}
