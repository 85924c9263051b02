//! Oracles that share no code with the module or its CPU reference: the reprojection, the
//! history's depth test, the projected radius and the bilateral normal weight checked end to end
//! on the GPU (under the validation gate) against what the cameras and the written formulas say,
//! each with its expected values computed here from glam's matrices and first principles, and
//! each estimator's bias at a corner and a step against the definition, in tight windows. Most
//! of the suite holds the GPU to its twin, which cannot see a formula both write wrong the same
//! way; these can. The primitives themselves are pinned by the unit tests in src/frame.rs and
//! src/reference/.

mod common;

use common::corner_closed_form;
use glam::{Mat4, Vec3};
use mssao::harness::synthetic::{self as scene, Prim};
use mssao::harness::TestEngine;
use mssao::reference::{history_ao, history_depth, pack_history, GBuffer};
use mssao::{Camera, DepthConvention, Estimator, HistoryTaps, ImageAccess, Levels, Mssao, OutputValue, Settings};

/// The default settings with `edit` applied (fields set one by one, not by a struct literal).
fn settings_with(edit: impl FnOnce(&mut Settings)) -> Settings {
    let mut s = Settings::default();
    edit(&mut s);
    s
}

const FOV_Y: f32 = std::f32::consts::FRAC_PI_3; // scene::camera's 60 degrees

/// The wall z = 0, facing +z.
fn wall() -> Vec<Prim> {
    vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }]
}

/// A camera at `eye` looking down -z, with `projection`.
fn facing_the_wall(eye: Vec3, projection: Mat4) -> Camera {
    Camera { view: Mat4::look_at_rh(eye, eye - Vec3::Z, Vec3::Y), projection }
}

/// A TAA-style jitter: `projection` followed by a shift of (jx, jy) pixels of a `w` x `h`
/// image in normalised device coordinates.
fn jittered(projection: Mat4, jx: f32, jy: f32, w: u32, h: u32) -> Mat4 {
    Mat4::from_translation(Vec3::new(2.0 * jx / w as f32, 2.0 * jy / h as f32, 0.0)) * projection
}

/// Uploads `history` as the history the module's next frame reads.
fn plant_history(e: &TestEngine, module: &Mssao, history: &[u32]) {
    let bytes: Vec<u8> = history.iter().flat_map(|v| v.to_le_bytes()).collect();
    e.h.upload_image(module.debug_images().history, &bytes, ImageAccess::COMPUTE_STORAGE).unwrap();
}

/// Eye depth of every texel of `g` as `camera`'s projection wrote it (0: sky, depth `sky`),
/// from the projection's own depth terms.
fn eye_depths(g: &GBuffer, camera: &Camera, sky: f32) -> Vec<f32> {
    let c = camera.projection.to_cols_array_2d();
    g.depth.iter().map(|&z| if z == sky { 0.0 } else { c[3][2] / (z + c[2][2]) }).collect()
}

/// A value per texel, in the history's 10-bit steps, that differs from its neighbours' (by
/// 37/1023 per texel across and 101/1023 down, modulo 1024/1023): a texel that reads the wrong
/// texel's history reads another value.
fn pattern(x: u32, y: u32) -> f32 {
    ((x * 37 + y * 101) % 1024) as f32 / 1023.0
}

/// Where the surface seen through the centre of texel (x, y) of `current` was in `previous`:
/// the continuous pixel coordinates (centres at +0.5), found by unprojecting the texel's ray,
/// hitting the wall z = 0 and projecting the hit with the previous camera.
fn previous_pixel(current: &Camera, previous: &Camera, x: u32, y: u32, w: u32, h: u32) -> [f32; 2] {
    let ndc = Vec3::new((x as f32 + 0.5) / w as f32 * 2.0 - 1.0, (y as f32 + 0.5) / h as f32 * 2.0 - 1.0, 0.0);
    let to_world = (current.projection * current.view).inverse();
    let a = to_world.project_point3(ndc.with_z(0.2));
    let b = to_world.project_point3(ndc.with_z(0.6));
    let hit = a + (b - a) * (-a.z / (b.z - a.z));
    let clip = previous.projection * previous.view * hit.extend(1.0);
    [(clip.x / clip.w + 1.0) * 0.5 * w as f32, (clip.y / clip.w + 1.0) * 0.5 * h as f32]
}

/// Reprojection end to end: the previous frame's history holds a different occlusion at every
/// texel (at its true depth), the camera moves by a known amount, and every texel of the
/// output must hold the occlusion of the texel its surface point was at, blended with the
/// current frame's single-frame AO by the weight (or that AO alone where the point was off the
/// previous screen). Standard Z, and reverse Z with an infinite far plane.
#[test]
fn the_temporal_filter_reads_history_where_each_surface_point_was() {
    let (w, h) = (64, 48);
    let aspect = w as f32 / h as f32;
    let standard = Mat4::perspective_rh(FOV_Y, aspect, 0.1, 100.0);
    let reverse = Mat4::perspective_infinite_reverse_rh(FOV_Y, aspect, 0.1);
    let eye = Vec3::new(0.0, 0.0, 4.0);
    let a = facing_the_wall(eye, standard);
    // At depth 4 a texel is 2 * 4 / (P00 * w) units across: moves of whole texels keep the
    // texel centres on texel centres.
    let texel = 2.0 * 4.0 / (standard.x_axis.x * w as f32);
    let cases: Vec<(&str, DepthConvention, Camera, Camera)> = vec![
        (
            "translation of 3 and -2 texels",
            DepthConvention::Standard,
            a,
            facing_the_wall(eye + Vec3::new(3.0, -2.0, 0.0) * texel, standard),
        ),
        (
            "translation towards the wall",
            DepthConvention::Standard,
            a,
            facing_the_wall(eye + Vec3::new(0.29, -0.19, -0.3), standard),
        ),
        (
            "rotation of about 3 texels",
            DepthConvention::Standard,
            a,
            Camera { view: Mat4::from_rotation_y(-3.0 * texel / 4.0) * a.view, ..a },
        ),
        (
            "jittered projections",
            DepthConvention::Standard,
            facing_the_wall(eye, jittered(standard, -0.3, 0.25, w, h)),
            facing_the_wall(eye, jittered(standard, 0.3, -0.35, w, h)),
        ),
        (
            "reverse Z, jittered, moving away and across",
            DepthConvention::Reverse,
            facing_the_wall(eye, jittered(reverse, 0.2, -0.3, w, h)),
            facing_the_wall(eye + Vec3::new(-0.13, 0.21, 0.4), jittered(reverse, -0.4, 0.1, w, h)),
        ),
    ];
    let weight = 0.6;
    let mut e = common::engine(scene::raycast(&wall(), &a, w, h, 1.0));
    let mut failures = Vec::new();
    for (name, convention, previous, current) in cases {
        // The nearest texel's history: the read this oracle states (the depth-tested bilinear
        // read is held to its twin in tests/module.rs).
        let settings = settings_with(|s| {
            s.output = OutputValue::Occlusion;
            s.temporal_weight = Some(weight);
            s.depth = convention;
            s.history_taps = HistoryTaps::Nearest;
        });
        let mut module = e.module(settings).unwrap();
        let sky = if convention == DepthConvention::Standard { 1.0 } else { 0.0 };
        // The previous frame's history: the pattern, at the previous camera's eye depths.
        e.gbuffer = scene::raycast(&wall(), &previous, w, h, sky);
        let depth = eye_depths(&e.gbuffer, &previous, sky);
        let planted: Vec<u32> = (0..w * h).map(|i| pack_history(pattern(i % w, i / w), depth[i as usize])).collect();
        // The current frame alone (a cut), then with the planted history.
        e.gbuffer = scene::raycast(&wall(), &current, w, h, sky);
        e.upload().unwrap();
        e.frame(&mut module, 0, current, None).unwrap();
        let single = e.read_output(&module).unwrap();
        plant_history(&e, &module, &planted);
        e.frame(&mut module, 1, current, Some(previous)).unwrap();
        let out = e.read_output(&module).unwrap();

        let (mut moved, mut off_screen, mut wrong, mut worst) = (0, 0, 0, (0.0f32, 0u32));
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let [px, py] = previous_pixel(&current, &previous, x, y, w, h);
                // Within 0.02 texel of a texel edge the texel is rounding's choice: skipped.
                let near_edge = |v: f32| (v - v.round()).abs() < 0.02;
                if near_edge(px) || near_edge(py) {
                    continue;
                }
                let (sx, sy) = (px.floor(), py.floor());
                let want = if sx >= 0.0 && sy >= 0.0 && sx < w as f32 && sy < h as f32 {
                    moved += usize::from((sx as u32, sy as u32) != (x, y));
                    weight * history_ao(planted[(sy as u32 * w + sx as u32) as usize]) + (1.0 - weight) * single[i]
                } else {
                    off_screen += 1;
                    single[i]
                };
                let err = (out[i] - want).abs();
                wrong += usize::from(err.is_nan() || err >= 1e-3);
                if err > worst.0 {
                    worst = (err, y * w + x);
                }
            }
        }
        eprintln!("{name}: {moved} texels read another texel's history, {off_screen} off screen, worst {worst:?}");
        // f16 output (2.4e-4 near 0.5) and the single frame's own f16 rounding (measured: 2.4e-4).
        if wrong > 0 {
            failures.push(format!(
                "{name}: {wrong} texels do not hold the history of where their point was; texel {} holds {}, off by {}",
                worst.1, out[worst.1 as usize], worst.0
            ));
        }
        assert!(moved > (w * h / 2) as usize, "{name}: the camera should move most texels: {moved}");
        module.destroy();
    }
    // Every case runs before any fails, so that a failure reports them all.
    assert!(failures.is_empty(), "{}", failures.join("; "));
    common::assert_no_messages(e.finish());
}

/// Disocclusion end to end, both sides of the tolerance: a static camera whose history holds
/// the right depth off by a known factor, in bands of rows. Within the tolerance the output is
/// the weighted blend; beyond it (a nearer or farther surface) it is the single-frame AO.
#[test]
fn history_from_another_surface_is_rejected_and_history_within_the_tolerance_blends() {
    let (w, h) = (48, 40);
    let camera = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0);
    let prims = vec![
        Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y },
        Prim::Sphere { center: Vec3::new(0.0, 1.0, 0.0), radius: 1.0 },
    ];
    let mut e = common::engine(scene::raycast(&prims, &camera, w, h, 1.0));
    let weight = 0.6;
    // (tolerance, depth factors accepted, factors rejected)
    let cases = [(0.01, [0.992, 1.008], [0.988, 1.012, 0.5, 1.6]), (0.05, [0.96, 1.04], [0.94, 1.06, 0.5, 1.6])];
    for (tolerance, accepted, rejected) in cases {
        // The nearest texel's history: with the bilinear read a planted neighbour whose factor
        // happens to bring it within the tolerance would stand in for the rejected texel.
        let settings = settings_with(|s| {
            s.output = OutputValue::Occlusion;
            s.temporal_weight = Some(weight);
            s.temporal_depth_tolerance = tolerance;
            s.history_taps = HistoryTaps::Nearest;
        });
        let mut module = e.module(settings).unwrap();
        e.frame(&mut module, 0, camera, None).unwrap();
        let single = e.read_output(&module).unwrap();
        let written = e.read_history(&module).unwrap();
        // Row bands of 5: each factor in turn.
        let factors: Vec<(f32, bool)> =
            accepted.iter().map(|&f| (f, true)).chain(rejected.iter().map(|&f| (f, false))).collect();
        let band = |i: usize| factors[(i / w as usize / 5) % factors.len()];
        let planted: Vec<u32> = written
            .iter()
            .enumerate()
            .map(|(i, &t)| pack_history(pattern(i as u32 % w, i as u32 / w), history_depth(t) * band(i).0))
            .collect();
        plant_history(&e, &module, &planted);
        e.frame(&mut module, 1, camera, Some(camera)).unwrap();
        let out = e.read_output(&module).unwrap();
        let (mut blended, mut kept) = (0, 0);
        for (i, &t) in written.iter().enumerate() {
            if history_depth(t) == 0.0 {
                continue; // sky
            }
            let (factor, accept) = band(i);
            let want = if accept { weight * history_ao(planted[i]) + (1.0 - weight) * single[i] } else { single[i] };
            assert!(
                (out[i] - want).abs() < 1.5e-3,
                "tolerance {tolerance}, history depth x {factor} at texel {i}: {} (single {}, history {}), want {want}",
                out[i],
                single[i],
                history_ao(planted[i])
            );
            // Only texels where the two differ tell a blend from a rejection.
            if (weight * history_ao(planted[i]) - weight * single[i]).abs() > 0.01 {
                if accept {
                    blended += 1;
                } else {
                    kept += 1;
                }
            }
        }
        eprintln!("tolerance {tolerance}: {blended} texels blended, {kept} kept their own AO");
        assert!(blended > 300 && kept > 600, "too few telling texels: {blended} blended, {kept} kept");
        module.destroy();
    }
    common::assert_no_messages(e.finish());
}

/// Odd offsets -r..r of the dense grid: 2 floor((r + 1) / 2) of them.
fn odd_offsets(r: f32) -> f32 {
    2.0 * ((r + 1.0) / 2.0).floor()
}

/// The projected radius end to end, where no cap applies: a wall facing the camera at the
/// depth where d_max projects to `r1` texels of level 1 (r1 = d_max h P11 / (4 depth), P11 =
/// 1 / tan 30 degrees), three levels, `r_max` 8. The published grid takes the odd offsets
/// within the radius on each axis, so each interior texel of level 2 counts odd_offsets(r1 / 2)^2
/// samples and level 1 adds its own odd_offsets(r1)^2. The radii lie within 10% below or above
/// an odd offset (5.25, 6.75, 3.3), so a radius 10% off in either direction changes a count.
#[test]
fn the_coarse_levels_sample_counts_follow_the_radius_projected_by_hand() {
    let mut e =
        common::engine(scene::raycast(&wall(), &scene::camera(Vec3::Z, Vec3::ZERO, 1.0, 0.1, 100.0), 8, 8, 1.0));
    let focal_y = 1.0 / (0.5 * FOV_Y).tan();
    let mut checked = 0;
    for (w, h) in [(64u32, 64u32), (96, 64), (48, 80)] {
        for r1 in [5.25f32, 6.75, 3.3] {
            let settings = settings_with(|s| {
                s.output = OutputValue::Occlusion;
                s.temporal_weight = None;
                s.levels = Levels::Fixed(3);
                s.r_max = 8.0;
            });
            let depth = settings.radius * h as f32 * focal_y / (4.0 * r1);
            let camera = scene::camera(Vec3::new(0.0, 0.0, depth), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
            e.gbuffer = scene::raycast(&wall(), &camera, w, h, 1.0);
            e.upload().unwrap();
            let mut module = e.module(settings).unwrap();
            e.frame(&mut module, 0, camera, None).unwrap();
            let r2 = r1 / 2.0;
            let own = [odd_offsets(r1).powi(2), odd_offsets(r2).powi(2)];
            for (level, want) in [(1usize, own[0] + own[1]), (2, own[1])] {
                let values = e.read_level_ao(&module, level).unwrap();
                let (lw, lh) = ((w >> level) as i32, (h >> level) as i32);
                // Interior texels: every sample of theirs (and of the coarser texels they
                // upsample) inside the level.
                let margin = [0, 8, 4][level];
                for y in margin..lh - margin {
                    for x in margin..lw - margin {
                        let count = values[(y * lw + x) as usize][2];
                        assert_eq!(
                            count, want,
                            "{w}x{h}, r1 {r1} (wall at depth {depth}): level {level} texel ({x}, {y}) counts {count} samples"
                        );
                        checked += 1;
                    }
                }
            }
            module.destroy();
        }
    }
    assert!(checked > 2000, "only {checked} texels checked");
    common::assert_no_messages(e.finish());
}

/// The bilateral normal weight end to end: a wall facing the camera at one depth (so the depth
/// weight is 1 everywhere) whose left half has normals tilted 70 degrees towards +x. The left
/// half's samples to its right rise above its tangent plane and occlude it at every level;
/// the right half (normals facing the camera) has samples only in its tangent plane, AO 0 at
/// every level of its own. What reaches the right half's texels next to the crease comes
/// through the blur and the upsample, which weigh the left half's texels by
/// ((cos 70 + 1.1) / 2.1)^8 = 0.017 against 1: it must stay a small fraction of the left's AO.
#[test]
fn the_normal_weight_keeps_coarse_ao_from_bleeding_across_a_crease() {
    let (w, h) = (64, 48);
    let camera = scene::camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
    let mut g = scene::raycast(&wall(), &camera, w, h, 1.0);
    let tilt = 70f32.to_radians();
    let crease = w / 2; // a multiple of 16: no coarse texel of 5 levels straddles it
    for (i, n) in g.normal.iter_mut().enumerate() {
        if (i as u32 % w) < crease {
            *n = Vec3::new(tilt.sin(), 0.0, tilt.cos());
        }
    }
    let mut e = common::engine(g);
    let settings = settings_with(|s| {
        s.output = OutputValue::Occlusion;
        s.temporal_weight = None;
    });
    let mut module = e.module(settings).unwrap();
    e.frame(&mut module, 0, camera, None).unwrap();
    let out = e.read_output(&module).unwrap();
    assert!(out.iter().all(|v| v.is_finite()), "non-finite output");
    let rows = 8..h - 8;
    let at = |x: u32, y: u32| out[(y * w + x) as usize];
    let mean = |xs: std::ops::Range<u32>| {
        let n = (xs.len() * rows.len()) as f32;
        rows.clone().flat_map(|y| xs.clone().map(move |x| (x, y))).map(|(x, y)| at(x, y)).sum::<f32>() / n
    };
    let left = mean(crease - 4..crease);
    let right_max = rows.clone().flat_map(|y| (crease..crease + 2).map(move |x| at(x, y))).fold(0.0f32, f32::max);
    let far_right = mean(crease + 8..w - 8);
    eprintln!("left of the crease {left}, right of it up to {right_max}, far right {far_right}");
    assert!(left > 0.2, "the tilted half should be occluded: {left}");
    assert!(far_right < 1e-3, "the half facing the camera should be open: {far_right}");
    assert!(right_max < 0.1 * left, "the left's AO bleeds across the crease: {right_max} (left {left})");
    common::finish(e, module);
}

/// The definition's AO at a floor point (normal +y) at distance `x` in front of a step face
/// (the solid x < 0 up to `height`): (1/pi) int rho(t) cos dw over the directions that hit the
/// face within d_max = 1, by midpoint quadrature over cosine-weighted directions (as
/// tests/module.rs's `definition_ao`), tabulated at `n` distances in [0, 1].
fn step_table(height: f32, n: usize) -> Vec<f32> {
    let (n_theta, n_phi) = (256, 512);
    let mut dirs = Vec::new();
    for i in 0..n_theta {
        let c = ((i as f64 + 0.5) / n_theta as f64).sqrt() as f32;
        let s = (1.0 - c * c).sqrt();
        for j in 0..n_phi {
            let phi = (j as f32 + 0.5) / n_phi as f32 * std::f32::consts::TAU;
            let dir = Vec3::new(s * phi.cos(), c, s * phi.sin());
            if dir.x < 0.0 {
                dirs.push(dir);
            }
        }
    }
    (0..n)
        .map(|k| {
            let x = k as f32 / (n - 1) as f32;
            let sum: f64 = dirs
                .iter()
                .filter_map(|d| {
                    let t = x / -d.x;
                    (t * d.y < height && t < 1.0).then(|| f64::from(1.0 - t * t))
                })
                .sum();
            (sum / (n_theta * n_phi) as f64) as f32
        })
        .collect()
}

/// Linear interpolation in a table over [0, 1]; 0 beyond it.
fn interpolate(table: &[f32], x: f32) -> f32 {
    if !(0.0..1.0).contains(&x) {
        return 0.0;
    }
    let f = x * (table.len() - 1) as f32;
    let k = f.floor() as usize;
    table[k] + (table[k + 1] - table[k]) * (f - k as f32)
}

/// An inner corner and a step against the definition (the corner's closed form, the step's
/// quadrature), with each estimator's bias tested apart from its error: the bias's sign and
/// size, relative to the mean truth, within a window around what it measured, and the mean
/// |error| within a few points of what it measured, so that both bounds are tight where the
/// whole-pipeline bounds of tests/module.rs (25-35%) are loose. Same texels and size as there.
#[test]
fn each_estimators_bias_at_a_corner_and_a_step_has_its_measured_sign_and_size() {
    let (w, h) = (128, 96);
    let aspect = w as f32 / h as f32;
    let floor = Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y };
    let step_height = 0.4;
    let step = step_table(step_height, 129);
    // The quadrature against the closed form of the corner (a step of infinite height).
    let corner_quadrature = step_table(1e6, 5);
    for (k, &q) in corner_quadrature.iter().enumerate().skip(1) {
        let x = k as f32 / 4.0;
        assert!((q - corner_closed_form(x)).abs() < 2e-3, "x {x}: {q} vs {}", corner_closed_form(x));
    }
    // The step's table is fine enough: its midpoints against the quadrature itself.
    let mid = step_table(step_height, 257);
    let interpolation = (0..256).map(|k| (interpolate(&step, k as f32 / 256.0) - mid[k]).abs()).fold(0.0, f32::max);
    assert!(interpolation < 2e-3, "the step's table interpolates within {interpolation}");

    // (name, scene, camera, the truth at a floor point and its distance from the occluder,
    // and per estimator (published, horizon) the bias window and the largest mean |error|.)
    type Case<'a> = (&'static str, Vec<Prim>, Camera, Box<dyn Fn(Vec3) -> (f32, f32) + 'a>, [(f32, f32, f32); 2]);
    let cases: Vec<Case> = vec![
        // Measured: published bias +12.7% (each neighbour on the wall counts at its full
        // cosine), mean |error| 22.7%; horizon +5.6%, 8.3% (the finest lines; +18.7% when the
        // finest level took octant maxima, before d8a90d3, and +23.9% before the coarse
        // octants without an inner sample took the others' inner horizon, 56ea8d8).
        (
            "inner corner",
            vec![floor, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }],
            scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::new(0.0, 0.0, 0.5), aspect, 0.1, 100.0),
            Box::new(|p: Vec3| (corner_closed_form(p.z), p.z)),
            [(0.10, 0.155, 0.25), (0.03, 0.08, 0.11)],
        ),
        // Measured: published +10.7%, mean |error| 25.1%; horizon -15.5%, 17.3% (its 4 finest
        // lines miss part of the face's azimuths; -2.6% with octant maxima at the finest level,
        // +2.3% before the inner horizon's fill).
        (
            "step",
            vec![floor, Prim::Cuboid { min: Vec3::new(-20.0, 0.0, -20.0), max: Vec3::new(0.0, step_height, 20.0) }],
            scene::camera(Vec3::new(4.0, 2.5, 0.0), Vec3::new(0.5, 0.0, 0.0), aspect, 0.1, 100.0),
            Box::new(|p: Vec3| (interpolate(&step, p.x), p.x)),
            [(0.085, 0.13, 0.27), (-0.18, -0.13, 0.20)],
        ),
    ];
    let mut e = common::engine(scene::raycast(&cases[0].1, &cases[0].2, w, h, 1.0));
    let mut failures = Vec::new();
    for (name, prims, camera, truth, bounds) in &cases {
        e.gbuffer = scene::raycast(prims, camera, w, h, 1.0);
        e.upload().unwrap();
        let to_world = camera.view.inverse();
        let depth = eye_depths(&e.gbuffer, camera, 1.0);
        let c = camera.projection.to_cols_array_2d();
        for (estimator, (low, high, error_bound)) in [Estimator::Published, Estimator::Horizon].into_iter().zip(*bounds)
        {
            let settings = settings_with(|s| {
                s.output = OutputValue::Occlusion;
                s.temporal_weight = None;
                s.estimator = estimator;
            });
            let mut module = e.module(settings).unwrap();
            e.frame(&mut module, 0, *camera, None).unwrap();
            let out = e.read_output(&module).unwrap();
            module.destroy();
            let (mut err, mut bias, mut total, mut count) = (0.0, 0.0, 0.0, 0);
            for y in 12..h - 12 {
                for x in 12..w - 12 {
                    let i = (y * w + x) as usize;
                    let d = depth[i];
                    if d == 0.0 {
                        continue;
                    }
                    let ndc = [(x as f32 + 0.5) / w as f32 * 2.0 - 1.0, (y as f32 + 0.5) / h as f32 * 2.0 - 1.0];
                    let eye = Vec3::new(d * (ndc[0] + c[2][0]) / c[0][0], d * (ndc[1] + c[2][1]) / c[1][1], -d);
                    let world = to_world.transform_point3(eye);
                    let (want, reach) = truth(world);
                    // Floor texels within d_max of the occluder.
                    if world.y.abs() > 1e-3 || !(0.0..1.0).contains(&reach) {
                        continue;
                    }
                    err += (out[i] - want).abs();
                    bias += out[i] - want;
                    total += want;
                    count += 1;
                }
            }
            let (err, bias) = (err / total, bias / total);
            eprintln!("{name}, {estimator:?}: {count} floor texels, relative bias {bias:+.4}, mean |error| {err:.4}");
            assert!(count > 300, "{name}, {estimator:?}: only {count} floor texels");
            if !(low..high).contains(&bias) {
                failures.push(format!("{name}, {estimator:?}: relative bias {bias} outside {low}..{high}"));
            }
            if err.is_nan() || err >= error_bound {
                failures.push(format!("{name}, {estimator:?}: relative mean |error| {err} above {error_bound}"));
            }
        }
    }
    // Every case is measured before any fails, so that a failure reports them all.
    assert!(failures.is_empty(), "{}", failures.join("; "));
    common::assert_no_messages(e.finish());
}
