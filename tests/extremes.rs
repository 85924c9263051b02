//! Numerical stability at the extremes. Every case runs on the GPU under the validation gate
//! and on the CPU reference: every output texel is finite and in [0, 1], and the two agree
//! within the module's tolerance (1e-3 unless a case says otherwise and why).

mod common;

use ash::vk;
use glam::{Mat4, Vec3};
use mssao::harness::synthetic::{self as scene, Prim, Rng};
use mssao::harness::TestEngine;
use mssao::reference::{self, GBuffer, Precision};
use mssao::{Camera, DepthConvention, Levels, OutputValue, Settings};

fn base_settings() -> Settings {
    let mut s = Settings::default();
    s.temporal_weight = None;
    s.output = OutputValue::Occlusion;
    s
}

fn sphere_on_plane() -> Vec<Prim> {
    vec![
        Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y },
        Prim::Sphere { center: Vec3::new(0.0, 1.0, 0.0), radius: 1.0 },
        Prim::Cuboid { min: Vec3::new(1.2, 0.0, -1.0), max: Vec3::new(2.0, 0.8, 0.5) },
    ]
}

fn camera_with(eye: Vec3, target: Vec3, projection: Mat4) -> Camera {
    Camera { view: Mat4::look_at_rh(eye, target, Vec3::Y), projection }
}

/// Reverse-Z with a finite far plane: near maps to 1, far to 0.
fn reverse_finite(fov: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov).tan();
    let mut m = Mat4::ZERO;
    m.x_axis.x = f / aspect;
    m.y_axis.y = f;
    m.z_axis.z = near / (far - near);
    m.z_axis.w = -1.0;
    m.w_axis.z = near * far / (far - near);
    m
}

/// Runs one frame of `g` on the GPU and the CPU and checks range, finiteness and agreement.
/// Returns the GPU output.
fn check_frame(engine: &mut TestEngine, name: &str, g: GBuffer, camera: Camera, settings: Settings) -> Vec<f32> {
    engine.gbuffer = g;
    engine.upload().unwrap();
    let mut module = engine.module(settings).unwrap_or_else(|e| panic!("{name}: {e}"));
    engine.frame(&mut module, 0, camera, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    let gpu = engine.read_output(&module).unwrap();
    let levels = module.levels().count;
    let fc = engine.constants(&module, camera).unwrap();
    let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &[]);
    for level in 1..levels as usize {
        let values = engine.read_level_ao(&module, level).unwrap();
        assert!(values.iter().flatten().all(|v| v.is_finite()), "{name}: level {level} has non-finite values");
    }
    let mut worst = (0.0f32, 0usize);
    for (i, (&a, &b)) in gpu.iter().zip(&cpu.output).enumerate() {
        assert!(a.is_finite() && (0.0..=1.0).contains(&a), "{name}: GPU texel {i} = {a}");
        assert!(b.is_finite() && (0.0..=1.0).contains(&b), "{name}: CPU texel {i} = {b}");
        if (a - b).abs() > worst.0 {
            worst = ((a - b).abs(), i);
        }
    }
    assert!(
        worst.0 <= 1e-3,
        "{name}: GPU and CPU differ by {} at texel {} (gpu {}, cpu {})",
        worst.0,
        worst.1,
        gpu[worst.1],
        cpu.output[worst.1]
    );
    eprintln!(
        "{name}: {}x{}, {levels} levels, max |gpu - cpu| {:.1e}",
        module.extent().width,
        module.extent().height,
        worst.0
    );
    module.destroy();
    gpu
}

fn engine() -> TestEngine {
    common::engine(GBuffer { width: 1, height: 1, depth: vec![1.0], normal: vec![Vec3::Z] })
}

#[test]
fn depth_conventions_and_planes() {
    let mut e = engine();
    let (w, h) = (64, 48);
    let aspect = w as f32 / h as f32;
    let (eye, target) = (Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0));
    // Standard Z with near 1e-4 and far 1e7: f32 depth keeps ~3 digits of eye depth at 5 units.
    let cam = camera_with(eye, target, Mat4::perspective_rh(1.0, aspect, 1e-4, 1e7));
    check_frame(
        &mut e,
        "near 1e-4, far 1e7",
        scene::raycast(&sphere_on_plane(), &cam, w, h, 1.0),
        cam,
        base_settings(),
    );

    let reverse = {
        let mut s = base_settings();
        s.depth = DepthConvention::Reverse;
        s
    };
    let cam = camera_with(eye, target, reverse_finite(1.0, aspect, 0.1, 100.0));
    let out =
        check_frame(&mut e, "reverse-Z finite far", scene::raycast(&sphere_on_plane(), &cam, w, h, 0.0), cam, reverse);
    assert!(out.iter().any(|&v| v > 0.01), "reverse-Z should still see occlusion");
    let cam = camera_with(eye, target, Mat4::perspective_infinite_reverse_rh(1.0, aspect, 0.1));
    check_frame(&mut e, "reverse-Z infinite far", scene::raycast(&sphere_on_plane(), &cam, w, h, 0.0), cam, reverse);

    // Depth exactly at the far plane is sky: a frame of it, and a frame with one surface texel.
    let cam = camera_with(eye, target, Mat4::perspective_rh(1.0, aspect, 0.1, 100.0));
    let sky =
        GBuffer { width: w, height: h, depth: vec![1.0; (w * h) as usize], normal: vec![Vec3::Z; (w * h) as usize] };
    let out = check_frame(&mut e, "all sky", sky.clone(), cam, base_settings());
    assert!(out.iter().all(|&v| v == 0.0), "sky has no occlusion");
    let mut single = sky;
    single.depth[(h / 2 * w + w / 2) as usize] = 0.99;
    let out = check_frame(&mut e, "one valid texel", single, cam, base_settings());
    assert!(out.iter().all(|&v| v == 0.0), "a lone texel has nothing to occlude it");
    common::assert_no_messages(e.finish());
}

#[test]
fn scale_radius_and_distance() {
    let mut e = engine();
    let (w, h) = (64, 48);
    let aspect = w as f32 / h as f32;
    // d_max from 1e-5 to 1e5 units on a unit-scale scene.
    let cam = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), aspect, 0.1, 100.0);
    let g = scene::raycast(&sphere_on_plane(), &cam, w, h, 1.0);
    for radius in [1e-5, 1e-2, 1.0, 1e2, 1e5] {
        let out = check_frame(&mut e, &format!("d_max {radius}"), g.clone(), cam, {
            let mut s = base_settings();
            s.radius = radius;
            s
        });
        if radius == 1e-5 {
            // Projects below a texel at every level: no samples, so no occlusion (and no NaN).
            assert!(out.iter().all(|&v| v == 0.0), "sub-texel radius should give 0");
        }
    }
    // Eye depths from 1e-3 to 1e6: the same scene scaled, with d_max scaled along.
    for scale in [1e-3f32, 1e3, 2e5] {
        let (prims, cam, settings) = scaled_case(scale, aspect);
        let out = check_frame(
            &mut e,
            &format!("scene scale {scale}"),
            scene::raycast(&prims, &cam, w, h, 1.0),
            cam,
            settings,
        );
        let reference_out = check_frame(&mut e, "scene scale 1", g.clone(), cam_unit(aspect), base_settings());
        let mean_diff = out.iter().zip(&reference_out).map(|(a, b)| (a - b).abs()).sum::<f32>() / out.len() as f32;
        assert!(mean_diff < 0.01, "scale {scale}: AO should not depend on units, mean difference {mean_diff}");
    }
    common::assert_no_messages(e.finish());
}

/// The sphere-on-plane scene and its camera scaled by `scale`, with the one setting in scene
/// units, the radius, scaled along: the depth threshold and the depth difference scale are
/// relative to it, so the same values must serve every unit.
fn scaled_case(scale: f32, aspect: f32) -> (Vec<Prim>, Camera, Settings) {
    let prims = sphere_on_plane()
        .into_iter()
        .map(|p| match p {
            Prim::Plane { point, normal } => Prim::Plane { point: point * scale, normal },
            Prim::Sphere { center, radius } => Prim::Sphere { center: center * scale, radius: radius * scale },
            Prim::Cuboid { min, max } => Prim::Cuboid { min: min * scale, max: max * scale },
        })
        .collect();
    let eye = Vec3::new(0.0, 2.0, 5.0) * scale;
    let cam = scene::camera(eye, Vec3::new(0.0, 0.5, 0.0) * scale, aspect, 0.05 * scale, 100.0 * scale);
    let settings = {
        let mut s = base_settings();
        s.radius = scale;
        s
    };
    (prims, cam, settings)
}

fn cam_unit(aspect: f32) -> Camera {
    scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), aspect, 0.1, 100.0)
}

/// Bilateral weights at their limits: an exponent of 0 makes the depth term 1 whatever the
/// difference, even when the scaled difference overflows to infinity (0 * log2(Inf) would be
/// NaN in the shader's exp2/log2 form); the largest exponent with the largest scale makes it 0
/// across any depth edge, and the upsample falls back to the containing texel.
#[test]
fn bilateral_weights_at_zero_and_huge_exponents_and_scales() {
    let mut e = engine();
    let (w, h) = (64, 48);
    let cam = cam_unit(w as f32 / h as f32);
    let g = scene::raycast(&sphere_on_plane(), &cam, w, h, 1.0);
    for (depth_exponent, depth_difference_scale) in [(0.0, 1e30), (0.0, f32::MAX), (64.0, 1e30), (64.0, 0.0)] {
        let settings = {
            let mut s = base_settings();
            s.depth_exponent = depth_exponent;
            s.depth_difference_scale = depth_difference_scale;
            s.normal_exponent = 0.0;
            s
        };
        let name = format!("t_z {depth_exponent}, depth difference scale {depth_difference_scale:e}");
        check_frame(&mut e, &name, g.clone(), cam, settings);
    }
    common::assert_no_messages(e.finish());
}

#[test]
fn sizes_from_one_texel_to_thousands() {
    let mut e = engine();
    for (w, h) in [(1, 1), (2, 2), (3, 5), (8192, 1), (1, 8192), (1023, 767), (2048, 2048), (4096, 4096)] {
        let cam = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0);
        let g = scene::raycast(&sphere_on_plane(), &cam, w, h, 1.0);
        check_frame(&mut e, &format!("{w}x{h}"), g, cam, base_settings());
    }
    // A one-texel image has only the full-resolution level, so Low and Medium, which take no
    // finest samples, have no level that samples: no occlusion, on the GPU and in the twin.
    for preset in mssao::Preset::ALL {
        let cam = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), 1.0, 0.1, 100.0);
        let g = scene::raycast(&sphere_on_plane(), &cam, 1, 1, 1.0);
        let mut settings = Settings::preset(preset, 1.0);
        (settings.temporal_weight, settings.output) = (None, OutputValue::Occlusion);
        let out = check_frame(&mut e, &format!("{preset:?} at 1x1"), g, cam, settings);
        if settings.finest_samples == 0 {
            assert_eq!(out, [0.0], "{preset:?} at 1x1");
        }
    }
    // More levels than a 3x5 image allows: clamped, and the reason says so.
    let cam = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::ZERO, 0.6, 0.1, 100.0);
    e.gbuffer = scene::raycast(&sphere_on_plane(), &cam, 3, 5, 1.0);
    e.upload().unwrap();
    let module = e
        .module({
            let mut s = base_settings();
            s.levels = Levels::Fixed(12);
            s
        })
        .unwrap();
    assert_eq!(module.levels().count, 4, "{}", module.levels().reason);
    module.destroy();
    common::assert_no_messages(e.finish());
}

#[test]
fn degenerate_normals_ties_and_depth_jumps() {
    let mut e = engine();
    let (w, h) = (48, 40);
    let cam = scene::camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
    // A fronto-parallel wall: every 2x2 block has four equal depths (ties in the median).
    let wall = scene::raycast(&[Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }], &cam, w, h, 1.0);
    let mut rng = Rng(3);
    let mut g = wall.clone();
    for (i, n) in g.normal.iter_mut().enumerate() {
        *n = match i % 6 {
            0 => Vec3::ZERO,                // zero length
            1 => Vec3::new(0.0, 0.0, 7.5),  // unnormalised
            2 => Vec3::new(0.0, 0.0, -1.0), // facing away
            3 => Vec3::new(1.0, 0.0, 0.0),  // exactly grazing
            4 => {
                if (i / w as usize) % 2 == 0 {
                    Vec3::X
                } else {
                    -Vec3::X
                }
            } // opposite pairs
            _ => Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32()),
        };
    }
    check_frame(&mut e, "degenerate normals on ties", g, cam, base_settings());

    // Depth jumps of 1e6 (stripes of wall at 4 and 1e6 units): the bilateral weights across
    // them underflow to exactly zero and the upsample falls back to the containing texel.
    let mut jumps = wall;
    let far_cam = Mat4::perspective_rh(60f32.to_radians(), w as f32 / h as f32, 0.1, 1e7).to_cols_array_2d();
    let far_raw = -far_cam[2][2] + far_cam[3][2] / 1e6;
    let near_raw = -far_cam[2][2] + far_cam[3][2] / 4.0;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            jumps.depth[i] = if (x / 3 + y / 2) % 2 == 0 { near_raw } else { far_raw };
            jumps.normal[i] = Vec3::Z;
        }
    }
    let cam = Camera { projection: Mat4::from_cols_array_2d(&far_cam), ..cam };
    check_frame(&mut e, "depth jumps of 1e6", jumps, cam, base_settings());
    common::assert_no_messages(e.finish());
}

#[test]
fn temporal_extremes_first_frame_cut_resize_poisoned_history_huge_translations() {
    let (w, h) = (48, 36);
    let settings = {
        let mut s = Settings::default();
        s.output = OutputValue::Occlusion;
        s
    };
    let aspect = w as f32 / h as f32;
    let cam_at = |offset: Vec3, x: f32| {
        scene::camera(Vec3::new(x, 2.0, 5.0) + offset, Vec3::new(0.0, 0.5, 0.0) + offset, aspect, 0.1, 100.0)
    };
    let g = scene::raycast(&sphere_on_plane(), &cam_at(Vec3::ZERO, 0.0), w, h, 1.0);
    let mut e = common::engine(g);
    let mut module = e.module(settings).unwrap();
    let single = |e: &TestEngine, module: &mssao::Mssao, cam: Camera| {
        let fc = e.constants(module, cam).unwrap();
        reference::run_frame(&fc, &e.gbuffer, module.levels().count, &[]).output
    };
    let max_diff = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);

    // First frame (with a previous camera given): there is no history yet, so none is used.
    let cam = cam_at(Vec3::ZERO, 0.0);
    e.frame(&mut module, 0, cam, Some(cam)).unwrap();
    assert!(max_diff(&e.read_output(&module).unwrap(), &single(&e, &module, cam)) <= 1e-3, "first frame used history");

    // A NaN and an Inf planted in history texels are gone after one frame.
    let mut history = e.read_history(&module).unwrap();
    history[10] = 0x7FC0_0000 | 1023; // NaN depth, full occlusion
    history[200] = 0x7F80_0000 | 1023; // Inf depth
    let bytes: Vec<u8> = history.iter().flat_map(|v| v.to_le_bytes()).collect();
    e.h.upload_image(module.debug_images().history, &bytes, mssao::ImageAccess::COMPUTE_STORAGE).unwrap();
    e.frame(&mut module, 1, cam, Some(cam)).unwrap();
    let out = e.read_output(&module).unwrap();
    assert!(out.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    assert!(max_diff(&out, &single(&e, &module, cam)) < 2e-3, "the poisoned texels leaked into the output");
    let clean = e.read_history(&module).unwrap();
    assert!(clean.iter().all(|&t| reference::history_depth(t).is_finite()), "poisoned history survived a frame");

    // Resize: the history is dropped, the output is the single-frame AO at the new size.
    let (w2, h2) = (37, 29);
    e.gbuffer = scene::raycast(
        &sphere_on_plane(),
        &scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w2 as f32 / h2 as f32, 0.1, 100.0),
        w2,
        h2,
        1.0,
    );
    e.upload().unwrap();
    module.resize(vk::Extent2D { width: w2, height: h2 }).unwrap();
    let cam2 = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w2 as f32 / h2 as f32, 0.1, 100.0);
    e.frame(&mut module, 0, cam2, Some(cam2)).unwrap();
    assert!(max_diff(&e.read_output(&module).unwrap(), &single(&e, &module, cam2)) <= 1e-3, "resize kept history");

    // Huge translations. A static camera 1e6 units from the origin must give exactly what it
    // gives at the origin: the AO is eye-space and the reprojection (composed in f64) is the
    // identity. This is the module's own precision.
    module.destroy();
    let mut module = e.module(settings).unwrap();
    let cam = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w2 as f32 / h2 as f32, 0.1, 100.0);
    e.gbuffer = scene::raycast(&sphere_on_plane(), &cam, w2, h2, 1.0);
    e.upload().unwrap();
    let run = |e: &mut TestEngine, module: &mut mssao::Mssao, offset: Vec3, motion: f32| {
        let mut previous = None;
        for step in 0..4 {
            let eye = Vec3::new(motion * step as f32, 2.0, 5.0);
            let local = scene::camera(eye, Vec3::new(0.0, 0.5, 0.0), w2 as f32 / h2 as f32, 0.1, 100.0);
            let moved = Camera { view: local.view * Mat4::from_translation(-offset), ..local };
            if motion != 0.0 {
                e.gbuffer = scene::raycast(&sphere_on_plane(), &local, w2, h2, 1.0);
                e.upload().unwrap();
            }
            e.frame(module, step % 2, moved, previous).unwrap();
            previous = Some(moved);
        }
        e.read_output(module).unwrap()
    };
    let origin = run(&mut e, &mut module, Vec3::ZERO, 0.0);
    let far = run(&mut e, &mut module, Vec3::splat(1e6), 0.0);
    let d = max_diff(&origin, &far);
    assert!(d <= 1e-3, "a static camera 1e6 units from the origin changes the AO by {d}");
    // Moving 1e6 units out, the f32 view matrices the engine hands in move in steps of 0.06
    // units, and a few silhouette texels reproject to a neighbour's history. That is the input's
    // precision, not the module's (engines that far out render camera-relative); the result
    // stays finite and bounded, and the numbers are reported.
    let origin = run(&mut e, &mut module, Vec3::ZERO, 0.02);
    let far = run(&mut e, &mut module, Vec3::splat(1e6), 0.02);
    assert!(far.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    let off = origin.iter().zip(&far).filter(|(a, b)| (*a - *b).abs() > 1e-3).count();
    eprintln!(
        "moving 1e6 from the origin: max {:.1e}, {off} of {} texels differ by > 1e-3",
        max_diff(&origin, &far),
        far.len()
    );
    common::finish(e, module);
}

/// fp16 storage of the level values and the output against f32, as a function of eye depth,
/// on the CPU reference (the module stores f16; these are the numbers behind that choice).
#[test]
fn f16_storage_error_against_f32_by_eye_depth() {
    let (w, h) = (160, 120);
    let aspect = w as f32 / h as f32;
    let mut lines = Vec::new();
    for scale in [1e-2f32, 1.0, 1e2, 1e4] {
        let (prims, cam, settings) = scaled_case(scale, aspect);
        let g = scene::raycast(&prims, &cam, w, h, 1.0);
        let fc = scene::cpu_frame(&settings, cam, w, h, true).unwrap();
        let half = reference::run_frame_at(Precision::Half, &fc, &g, 5, &[]).output;
        let full = reference::run_frame_at(Precision::Full, &fc, &g, 5, &[]).output;
        let max = half.iter().zip(&full).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let mean = half.iter().zip(&full).map(|(a, b)| (a - b).abs()).sum::<f32>() / half.len() as f32;
        lines.push(format!("eye depth ~{:.0e}: max {max:.1e}, mean {mean:.1e}", 5.0 * scale));
        // An f16 step is 4.9e-4 in [0.5, 1); the error stays within a few steps at every scale.
        assert!(max < 2e-3, "f16 storage error {max} at scale {scale}");
    }
    eprintln!("f16 vs f32 storage (output):\n  {}", lines.join("\n  "));
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// A random height field of boxes with random normals noise, seen from a random height.
    fn random_gbuffer(seed: u64, w: u32, h: u32, eye_height: f32) -> (GBuffer, Camera) {
        let mut rng = Rng(seed);
        let mut prims = vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }];
        for _ in 0..12 {
            let (x, z, s) = (rng.next_f32() * 6.0 - 3.0, rng.next_f32() * 6.0 - 3.0, 0.2 + rng.next_f32());
            prims.push(Prim::Cuboid { min: Vec3::new(x, 0.0, z), max: Vec3::new(x + s, s * 1.5, z + s) });
        }
        let cam = scene::camera(Vec3::new(0.5, eye_height, 5.0), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
        let mut g = scene::raycast(&prims, &cam, w, h, 1.0);
        for n in g.normal.iter_mut() {
            *n += Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5) * 0.2;
        }
        (g, cam)
    }

    fn settings_from(levels: u32, radius: f32, r_max: f32, blur: bool) -> Settings {
        let mut s = base_settings();
        s.levels = Levels::Fixed(levels);
        s.radius = radius;
        s.r_max = r_max;
        s.blur = blur;
        s
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        /// On the CPU: finite, in [0, 1], and at least every level's upsampled maximum.
        #[test]
        fn cpu_reference_is_finite_bounded_and_monotone(
            seed in 0u64..1000, w in 1u32..40, h in 1u32..40, eye_height in 0.2f32..6.0,
            levels in 1u32..7, radius in 0.01f32..5.0, r_max in 1.0f32..8.0, blur in any::<bool>(),
        ) {
            let (g, cam) = random_gbuffer(seed, w, h, eye_height);
            let settings = settings_from(levels, radius, r_max, blur);
            let levels = settings.choose_levels(w, h).count;
            let fc = scene::cpu_frame(&settings, cam, w, h, true).unwrap();
            let out = reference::run_frame(&fc, &g, levels, &[]);
            for v in &out.output {
                prop_assert!(v.is_finite() && (0.0..=1.0).contains(v), "output {}", v);
            }
            if let Some(level1) = out.chain.first() {
                for y in 0..h as i32 {
                    for x in 0..w as i32 {
                        let (d, n) = g.texel(&fc, [x, y]);
                        if d == 0.0 { continue; }
                        let up = reference::upsample_coarser(&fc, level1, &out.level_ao[0], [x, y], d, n);
                        prop_assert!(out.output[(y as u32 * w + x as u32) as usize] + 1e-3 >= up[0]);
                    }
                }
            }
        }
    }

    /// On the GPU, fewer cases: the same random G-buffers and settings agree with the CPU.
    #[test]
    fn gpu_matches_cpu_on_random_gbuffers_and_settings() {
        let mut e = engine();
        let mut rng = Rng(77);
        for case in 0..12 {
            let (w, h) = (1 + (rng.next_f32() * 60.0) as u32, 1 + (rng.next_f32() * 45.0) as u32);
            let (g, cam) = random_gbuffer(case, w, h, 0.3 + rng.next_f32() * 5.0);
            let settings = settings_from(
                1 + (rng.next_f32() * 6.0) as u32,
                0.05 + rng.next_f32() * 3.0,
                1.0 + rng.next_f32() * 7.0,
                rng.next_f32() < 0.5,
            );
            check_frame(&mut e, &format!("random case {case}"), g, cam, settings);
        }
        common::assert_no_messages(e.finish());
    }
}
