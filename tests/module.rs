//! The module's contract: analytic properties, temporal behaviour, bad input, memory.

mod common;

use ash::vk;
use common::corner_closed_form;
use glam::Vec3;
use mssao::frame::FrameSequence;
use mssao::harness::synthetic::{self as scene, Prim};
use mssao::harness::TestEngine;
use mssao::reference::{self, history_ao, CpuFrame};
use mssao::{Camera, CoarseGrid, Error, Estimator, HistoryTaps, Levels, Mssao, OutputValue, Preset, Settings};

fn occlusion_settings() -> Settings {
    let mut s = Settings::default();
    s.temporal_weight = None;
    s.output = OutputValue::Occlusion;
    s
}

/// The floor-and-wall corner seen from the front, `size` x `size`.
fn corner_gbuffer(size: u32) -> mssao::reference::GBuffer {
    let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::ZERO, 1.0, 0.1, 100.0);
    scene::raycast(&floor_and_wall(), &camera, size, size, 1.0)
}

fn floor_and_wall() -> Vec<Prim> {
    vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }]
}

#[test]
fn an_open_plane_is_unoccluded_and_a_corner_is_bounded_by_the_definition() {
    let (w, h) = (96, 64);
    let plane_cam = scene::camera(Vec3::new(0.0, 3.0, 6.0), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
    let plane = scene::raycast(
        &[Prim::Plane { point: Vec3::ZERO, normal: Vec3::new(0.3, 1.0, 0.2).normalize() }],
        &plane_cam,
        w,
        h,
        1.0,
    );
    let mut engine = common::engine(plane);
    let mut module = engine.module(occlusion_settings()).unwrap();
    engine.frame(&mut module, 0, plane_cam, None).unwrap();
    let out = engine.read_output(&module).unwrap();
    let worst = out.iter().cloned().fold(0.0f32, f32::max);
    // Coarse levels reconstruct texel centres at averaged depths, slightly off the plane.
    assert!(worst < 0.02, "an open plane should have no occlusion, got up to {worst}");

    // A 90-degree inner corner (floor meets wall). AO of a point on the floor is at most the
    // cosine-weighted solid angle the wall covers, 1/2, reached only at the corner line; it
    // falls to 0 at distance d_max from the wall.
    let corner_cam = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::new(0.0, 0.0, 0.0), w as f32 / h as f32, 0.1, 100.0);
    engine.gbuffer = scene::raycast(&floor_and_wall(), &corner_cam, w, h, 1.0);
    engine.upload().unwrap();
    engine.frame(&mut module, 0, corner_cam, None).unwrap();
    let out = engine.read_output(&module).unwrap();
    let fc = engine.constants(&module, corner_cam).unwrap();
    let mut near_corner = Vec::new();
    let to_world = corner_cam.view.inverse();
    for (p, i, d, n) in engine.gbuffer.surface_texels(&fc) {
        let world = to_world.transform_point3(fc.constants.eye_position(p, 1, d));
        assert!((0.0..=0.5 + 1e-3).contains(&out[i]), "AO {} at {world} outside [0, 1/2]", out[i]);
        let on_floor = n.dot(glam::Mat3::from_mat4(corner_cam.view) * Vec3::Y) > 0.99;
        if on_floor && world.z > 1.5 * settings_radius() {
            assert!(out[i] < 0.03, "AO {} on the floor at {world}, beyond d_max of the wall", out[i]);
        }
        if on_floor && world.z < 0.1 {
            near_corner.push(out[i]);
        }
    }
    let mean = near_corner.iter().sum::<f32>() / near_corner.len() as f32;
    assert!(mean > 0.1, "the corner should be occluded: mean {mean} over {} texels", near_corner.len());
    common::finish(engine, module);
}

/// `s` at radius `radius`, with the temporal filter off and occlusion out, as the tests of the
/// levels and tiles a radius reaches compare single frames.
fn at_radius(mut s: Settings, radius: f32) -> Settings {
    (s.radius, s.temporal_weight, s.output) = (radius, None, OutputValue::Occlusion);
    s
}

/// The height field with sky (the synthetic scenes' fifth) at `w` x `h`: an engine holding its
/// G-buffer, and the camera that sees it.
fn height_field_with_sky(w: u32, h: u32) -> (TestEngine, Camera) {
    let (_, prims, eye, target) = scene::named_scenes().remove(4);
    let camera = scene::camera(eye, target, w as f32 / h as f32, 0.1, 100.0);
    (common::engine(scene::raycast(&prims, &camera, w, h, 1.0)), camera)
}

fn settings_radius() -> f32 {
    occlusion_settings().radius
}

#[test]
fn the_combine_is_at_least_every_levels_upsampled_maximum() {
    let (mut engine, camera) = height_field_with_sky(70, 46);
    let mut module = engine.module(occlusion_settings()).unwrap();
    engine.frame(&mut module, 0, camera, None).unwrap();
    let out = engine.read_output(&module).unwrap();
    let fc = engine.constants(&module, camera).unwrap();
    let cpu = reference::run_frame(&fc, &engine.gbuffer, module.levels().count, &[]);
    // Level 1's carried max is the max over levels 1..L-1; the finest adds its own AO.
    let level1 = &cpu.chain[0];
    let depth: Vec<f32> = engine.gbuffer.depth.iter().map(|&z| fc.constants.eye_depth(z)).collect();
    for (p, i, d, n) in engine.gbuffer.surface_texels(&fc) {
        let up = reference::upsample_coarser(&fc, level1, &cpu.level_ao[0], p, d, n);
        let own = reference::ao_finest(&fc, &engine.gbuffer, &depth, p, d, n)[0];
        let max = up[0].max(own);
        assert!(out[i] + 1e-3 >= max, "texel {p:?}: AO {} below the max over levels {max}", out[i]);
    }
    common::finish(engine, module);
}

/// Runs `frames` frames of a static camera (slots alternating, history from the second frame
/// on) and holds the GPU output to the CPU reference's within 2e-3 frame by frame. Returns
/// each frame's single-frame output (its constants, no history).
fn follow_a_static_camera(
    engine: &mut TestEngine,
    module: &mut Mssao,
    camera: Camera,
    frames: u32,
    what: &str,
) -> Vec<Vec<f32>> {
    let levels = module.levels().count;
    let extent = module.extent();
    let mut history = vec![0u32; (extent.width * extent.height) as usize];
    let mut singles = Vec::new();
    for frame in 0..frames {
        let (slot, previous) = (frame as usize % 2, (frame > 0).then_some(camera));
        engine.frame(module, slot, camera, previous).unwrap();
        let inputs = engine.inputs(slot, camera, previous);
        let sequence = FrameSequence { history_valid: frame > 0, number: frame };
        let fc = CpuFrame::new(module.settings(), extent, &inputs, sequence).unwrap();
        let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &history);
        let gpu = engine.read_output(module).unwrap();
        let diff = gpu.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
        assert!(diff <= 2e-3, "frame {frame}: GPU and CPU {what} outputs differ by {diff}");
        history = engine.read_history(module).unwrap();
        let single = FrameSequence { history_valid: false, ..sequence };
        let fc = CpuFrame::new(module.settings(), extent, &inputs, single).unwrap();
        singles.push(reference::run_frame(&fc, &engine.gbuffer, levels, &[]).output);
    }
    singles
}

#[test]
fn temporal_filter_converges_reprojects_without_drift_and_drops_history_on_a_cut() {
    let (w, h) = (64, 48);
    let prims = scene::named_scenes().remove(3).1; // sphere on plane
    let settings = {
        let mut s = Settings::default();
        s.output = OutputValue::Occlusion;
        s
    };
    let cam = |x: f32| scene::camera(Vec3::new(x, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0);
    let mut engine = common::engine(scene::raycast(&prims, &cam(0.0), w, h, 1.0));
    let mut module = engine.module(settings).unwrap();
    let levels = module.levels().count;

    // Static camera: the GPU follows the CPU reference frame by frame, and converges to the
    // single-frame AO (history and current agree).
    follow_a_static_camera(&mut engine, &mut module, cam(0.0), 6, "temporal");
    let single = {
        let fc = engine.constants(&module, cam(0.0)).unwrap();
        reference::run_frame(&fc, &engine.gbuffer, levels, &[]).output
    };
    let gpu = engine.read_output(&module).unwrap();
    let drift = gpu.iter().zip(&single).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(drift < 2e-3, "a static camera should converge to the single-frame AO; off by {drift}");

    // Moving camera, exact previous matrices: each frame's history is accepted almost
    // everywhere and the result stays within quantisation of the single-frame AO.
    for step in 1..5 {
        let (prev, cur) = (cam(0.05 * (step - 1) as f32), cam(0.05 * step as f32));
        engine.gbuffer = scene::raycast(&prims, &cur, w, h, 1.0);
        engine.upload().unwrap();
        engine.frame(&mut module, step % 2, cur, Some(prev)).unwrap();
        let fc = engine.constants(&module, cur).unwrap();
        let single = reference::run_frame(&fc, &engine.gbuffer, levels, &[]).output;
        let gpu = engine.read_output(&module).unwrap();
        let mean_err = gpu.iter().zip(&single).map(|(a, b)| (a - b).abs()).sum::<f32>() / gpu.len() as f32;
        assert!(mean_err < 3e-3, "step {step}: reprojection drifted, mean |temporal - single| = {mean_err}");
    }

    // A cut: no previous camera, so the history is ignored even though it exists.
    let far = scene::camera(Vec3::new(3.0, 1.0, 2.0), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
    engine.gbuffer = scene::raycast(&prims, &far, w, h, 1.0);
    engine.upload().unwrap();
    engine.frame(&mut module, 0, far, None).unwrap();
    let fc = engine.constants(&module, far).unwrap();
    let single = reference::run_frame(&fc, &engine.gbuffer, levels, &[]).output;
    let gpu = engine.read_output(&module).unwrap();
    let diff = gpu.iter().zip(&single).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(diff <= 1e-3, "after a cut the output must be the single-frame AO; off by {diff}");
    let written = engine.read_history(&module).unwrap();
    assert!(written.iter().zip(&single).all(|(&h, &s)| (history_ao(h) - s).abs() <= 1.0 / 1023.0 + 1e-3));
    common::finish(engine, module);
}

/// The thin-railings scene at 256x256 (its poles, railings and wires 1 to 3 texels wide) and
/// frame `t` of a sub-texel path: 0.35 of a texel sideways and 0.15 up per frame at the poles.
fn thin_camera(t: usize) -> Camera {
    let (_, _, eye, target) = scene::thin_railings();
    let step = Vec3::new(0.35, 0.15, 0.0) * scene::THIN_TEXEL * t as f32;
    scene::camera(eye + step, target + step, 1.0, 0.1, 100.0)
}

/// Whether world point `p` of the thin-railings scene lies on its thin geometry (off the floor
/// y = 0 and the wall z = 0).
fn on_thin_geometry(p: Vec3) -> bool {
    p.y > 0.01 && p.z > 0.01
}

/// Along the thin scene's sub-texel path, and over a last jump of about three texels that takes
/// the image's edge columns and rows off the previous frame, the GPU's temporal filter follows
/// its CPU twin frame by frame (each frame fed the GPU's own history) with both history
/// footprints.
#[test]
fn temporal_filter_follows_the_reference_on_thin_geometry_under_a_sub_texel_strafe_and_a_jump() {
    let prims = scene::thin_railings().1;
    let size = 256;
    for taps in [HistoryTaps::DepthBilinear, HistoryTaps::Nearest] {
        let settings = {
            let mut s = Settings::default();
            s.output = OutputValue::Occlusion;
            s.history_taps = taps;
            s
        };
        let mut engine = common::engine(scene::raycast(&prims, &thin_camera(0), size, size, 1.0));
        let mut module = engine.module(settings).unwrap();
        let levels = module.levels().count;
        let extent = module.extent();
        let mut history = vec![0u32; (size * size) as usize];
        // Frames 0 to 3 of the path, then frame 12: 3.15 texels across and 1.35 up from frame 3.
        let path = [0, 1, 2, 3, 12];
        for (t, &frame) in path.iter().enumerate() {
            let camera = thin_camera(frame);
            let previous = (t > 0).then(|| thin_camera(path[t - 1]));
            if t > 0 {
                engine.gbuffer = scene::raycast(&prims, &camera, size, size, 1.0);
                engine.upload().unwrap();
            }
            engine.frame(&mut module, t % 2, camera, previous).unwrap();
            let inputs = engine.inputs(t % 2, camera, previous);
            let sequence = FrameSequence { history_valid: t > 0, number: t as u32 };
            let fc = CpuFrame::new(module.settings(), extent, &inputs, sequence).unwrap();
            let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &history);
            let gpu = engine.read_output(&module).unwrap();
            let diff = gpu.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
            assert!(diff <= 2e-3, "{taps:?}, frame {t}: GPU and CPU temporal outputs differ by {diff}");
            history = engine.read_history(&module).unwrap();
        }
        common::finish(engine, module);
    }
}

/// Under a sub-texel strafe, texels on geometry one to three texels wide keep their history:
/// with a history of occlusion 1 at last frame's depths and current occlusion 0, the blend is
/// above 0 exactly where the history was accepted. The depth-aware bilinear footprint accepts
/// it on at least 99% of the thin texels over eight frames; the nearest texel, the prototype's,
/// loses it on a large share of them (the failure the footprint fixes, shown to be present).
#[test]
fn thin_geometry_keeps_its_history_under_a_sub_texel_strafe() {
    let prims = scene::thin_railings().1;
    let size = 256i32;
    let accepted_share = |taps: HistoryTaps| {
        let settings = {
            let mut s = Settings::default();
            s.history_taps = taps;
            s
        };
        let (mut thin, mut accepted) = (0usize, 0usize);
        for t in 1..9 {
            let (previous, camera) = (thin_camera(t - 1), thin_camera(t));
            let g_prev = scene::raycast(&prims, &previous, size as u32, size as u32, 1.0);
            let fc_prev = scene::cpu_frame(&settings, previous, size as u32, size as u32, true).unwrap();
            let history: Vec<u32> = (0..size * size)
                .map(|i| reference::pack_history(1.0, g_prev.eye_depth(&fc_prev, [i % size, i / size])))
                .collect();
            let g = scene::raycast(&prims, &camera, size as u32, size as u32, 1.0);
            let fc = cpu_frame_after(&settings, camera, previous, size as u32, t as u32);
            let to_world = camera.view.inverse();
            for (p, _, d, _) in g.surface_texels(&fc) {
                let pos = fc.constants.eye_position(p, 1, d);
                if !on_thin_geometry(to_world.transform_point3(pos)) {
                    continue;
                }
                thin += 1;
                let blended = reference::temporal_blend(&fc, pos, 0.0, size, size, &history);
                accepted += usize::from(blended > 0.0);
            }
        }
        (accepted as f64 / thin as f64, thin)
    };
    let (bilinear, thin) = accepted_share(HistoryTaps::DepthBilinear);
    let (nearest, _) = accepted_share(HistoryTaps::Nearest);
    eprintln!("history kept on {thin} thin texels: depth-aware bilinear {bilinear:.4}, nearest {nearest:.4}");
    assert!(bilinear >= 0.99, "the depth-aware footprint kept the history of only {bilinear:.4} of the thin texels");
    assert!(nearest < 0.9, "the nearest texel kept {nearest:.4} of the thin texels: the scene does not test thinness");
}

/// The CPU frame of a synthetic `size` x `size` G-buffer (D32 depth, RGBA16F normals) seen by
/// `camera`, frame `number` after `previous`, its history valid.
fn cpu_frame_after(settings: &Settings, camera: Camera, previous: Camera, size: u32, number: u32) -> CpuFrame {
    let extent = vk::Extent2D { width: size, height: size };
    let image = |format| mssao::InputImage {
        image: vk::Image::null(),
        view: vk::ImageView::null(),
        format,
        extent,
        last_access: mssao::ImageAccess::UNDEFINED,
    };
    let inputs = mssao::FrameInputs {
        frame_index: 0,
        depth: image(vk::Format::D32_SFLOAT),
        normal: Some(image(vk::Format::R16G16B16A16_SFLOAT)),
        camera,
        previous_camera: Some(previous),
    };
    CpuFrame::new(settings, extent, &inputs, FrameSequence { history_valid: true, number }).unwrap()
}

#[test]
fn rotated_samples_follow_the_reference_frame_by_frame_and_differ_between_frames() {
    // Without interleaving only the finest level's rotation (the Poisson disk's, or the
    // horizon estimator's lines) changes the samples.
    for (interleave, estimator) in
        [(false, Estimator::Published), (true, Estimator::Published), (false, Estimator::Horizon)]
    {
        rotated_samples_follow_the_reference(interleave, estimator);
    }
}

fn rotated_samples_follow_the_reference(interleave: bool, estimator: Estimator) {
    let (w, h) = (64, 48);
    let prims = scene::named_scenes().remove(3).1; // sphere on plane
    let settings = {
        let mut s = Settings::default();
        s.output = OutputValue::Occlusion;
        s.rotate_samples = true;
        s.interleave = interleave;
        s.estimator = estimator;
        s
    };
    let camera = scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0);
    let mut engine = common::engine(scene::raycast(&prims, &camera, w, h, 1.0));
    let mut module = engine.module(settings).unwrap();
    let singles = follow_a_static_camera(&mut engine, &mut module, camera, 8, "rotated temporal");
    // Each frame takes other samples: consecutive single-frame results differ on the occluded
    // texels (the open floor is 0 with any samples).
    for (frame, pair) in singles.windows(2).enumerate() {
        let occluded = pair[0].iter().zip(&pair[1]).filter(|(a, _)| **a > 0.05);
        let (n, changed) = occluded.fold((0, 0), |(n, c), (a, b)| (n + 1, c + usize::from((a - b).abs() > 2e-3)));
        eprintln!(
            "{estimator:?}, interleave {interleave}, frames {frame}, {}: {changed} of {n} occluded texels changed",
            frame + 1
        );
        assert!(changed * 2 > n, "frames {frame} and {}: {changed} of {n} occluded texels changed", frame + 1);
    }
    common::finish(engine, module);
}

/// Coarse levels at which no texel's radius reaches a sample that adds to its AO are not
/// dispatched from the slot's second frame on (the published square from a radius of 1 texel,
/// the horizon ring from its nearest offset: settings::first_sample_radius), the output is
/// exactly what every level gives (they add nothing), and a camera cut dispatches every level
/// again; for the published and the horizon estimator on the default grid, and for Low and High.
#[test]
fn levels_no_texel_reaches_are_not_dispatched_and_change_nothing() {
    let (w, h) = (96, 64);
    let (mut engine, camera) = height_field_with_sky(w, h);
    let mut module = engine.module(occlusion_settings()).unwrap();
    let mut dispatched = Vec::new();
    let with_radius = |s: Settings| at_radius(s, 0.3);
    let horizon = {
        let mut s = occlusion_settings();
        s.estimator = Estimator::Horizon;
        s
    };
    let configurations = [
        ("published", with_radius(occlusion_settings())),
        ("horizon", with_radius(horizon)),
        ("Low", with_radius(Settings::preset(Preset::Low, 0.3))),
        ("High", with_radius(Settings::preset(Preset::High, 0.3))),
    ];
    for (estimator, settings) in configurations {
        module.set_settings(settings).unwrap();
        let levels = module.levels().count;
        engine.frame(&mut module, 0, camera, None).unwrap();
        assert_eq!(module.levels_dispatched(), levels, "{estimator}: the first frame dispatches every level");
        let every_level = engine.read_output(&module).unwrap();

        let fc = engine.constants(&module, camera).unwrap();
        let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &[]);
        let expected = reference::levels_to_dispatch(&fc, &cpu.chain);
        assert!(
            1 < expected && expected < levels,
            "{estimator}: the scene should leave some levels out: {expected} of {levels}"
        );
        engine.frame(&mut module, 0, camera, Some(camera)).unwrap();
        assert_eq!(module.levels_dispatched(), expected, "{estimator}");
        let fewer = engine.read_output(&module).unwrap();
        let d = every_level.iter().zip(&fewer).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert_eq!(d, 0.0, "{estimator}: leaving out {} of {levels} levels changed the output", levels - expected);
        dispatched.push(expected);

        engine.frame(&mut module, 0, camera, None).unwrap();
        assert_eq!(module.levels_dispatched(), levels, "{estimator}: a cut dispatches every level");
    }
    eprintln!("levels dispatched at radius 0.3 (published, horizon, Low, High): {dispatched:?}");
    common::finish(engine, module);
}

/// The samples pass runs only on the tiles that hold a texel whose radius reaches a sample that
/// adds to its AO: each level's downsample lists as many tiles as the CPU twin counts, some
/// level of the scene lists some tiles and not others, and the output is the CPU reference's
/// (which computes every texel) within the 1e-3 of the other GPU-CPU comparisons.
#[test]
fn the_samples_pass_runs_on_the_tiles_whose_texels_reach_a_sample() {
    let (w, h) = (96, 64);
    let (mut engine, camera) = height_field_with_sky(w, h);
    let mut module = engine.module(occlusion_settings()).unwrap();
    // Ultra's levels add from its finest disc's edge outward (interleaved `r_max` 8 with 16
    // lines: from sqrt(18) at every level): a larger radius reaches them. It runs first, so
    // that the raw AO image holds its values where the others skip tiles; the frames alternate
    // between the two slots.
    let configurations = [
        ("Ultra", at_radius(Settings::preset(Preset::Ultra, 2.0), 2.0)),
        ("published", at_radius(occlusion_settings(), 0.3)),
        ("Low", at_radius(Settings::preset(Preset::Low, 0.3), 0.3)),
        // The checkerboard's capped rings start at (2, 2), sqrt(8), nearer than the odd grid's
        // (1, 3): taking the odd grid's first radius for it leaves out tiles whose texels add
        // (0.013 off the reference at this radius).
        ("Medium", at_radius(Settings::preset(Preset::Medium, 1.0), 1.0)),
    ];
    for (i, (name, settings)) in configurations.into_iter().enumerate() {
        let slot = i % 2;
        module.set_settings(settings).unwrap();
        let levels = module.levels().count;
        engine.frame(&mut module, slot, camera, None).unwrap();
        let output = engine.read_output(&module).unwrap();
        let fc = engine.constants(&module, camera).unwrap();
        let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &[]);
        let expected = reference::listed_tiles(&fc, &cpu.chain, levels as usize - 1);
        let listed = module.listed_tiles(slot).expect("the module has two slots");
        assert_eq!(&listed[..levels as usize], &expected[..], "{name}: tiles listed per level");
        let partly = (1..levels as usize).any(|l| {
            let tiles =
                cpu.chain[l - 1].width.div_ceil(reference::TILE) * cpu.chain[l - 1].height.div_ceil(reference::TILE);
            0 < listed[l] && listed[l] < tiles
        });
        assert!(partly, "{name}: the scene should list some tiles of a level and leave others: {expected:?}");
        eprintln!("{name}: tiles listed per level {:?}", &listed[..levels as usize]);
        let d = output.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(d <= 1e-3, "{name}: GPU and CPU reference differ by {d}");
    }
    common::finish(engine, module);
}

/// Every preset takes its levels from the view: at twice the resolution the same
/// radius projects to twice the texels and the module dispatches one level more (the CPU twin's
/// count at both sizes), more than a fixed count of 6 would allow, and the output is the CPU
/// reference's with every level the extent allows.
#[test]
fn the_horizon_presets_dispatch_the_levels_the_projected_radius_reaches_at_any_resolution() {
    let mut dispatched = Vec::new();
    for (w, h) in [(96, 64), (192, 128)] {
        let (mut engine, camera) = height_field_with_sky(w, h);
        let horizon_preset = |preset| {
            let mut s = Settings::preset(preset, 8.0);
            s.temporal_weight = None;
            s.output = OutputValue::Occlusion;
            s
        };
        let mut module = engine.module(horizon_preset(Preset::Low)).unwrap();
        for preset in Preset::ALL {
            module.set_settings(horizon_preset(preset)).unwrap();
            let levels = module.levels().count;
            assert_eq!(
                levels,
                mssao::settings::max_levels(w, h),
                "{preset:?} at {w}x{h}: every level the extent allows"
            );
            engine.frame(&mut module, 0, camera, None).unwrap();
            engine.frame(&mut module, 0, camera, Some(camera)).unwrap();
            let fc = engine.constants(&module, camera).unwrap();
            let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &[]);
            assert_eq!(
                module.levels_dispatched(),
                reference::levels_to_dispatch(&fc, &cpu.chain),
                "{preset:?} at {w}x{h}"
            );
            let out = engine.read_output(&module).unwrap();
            let d = out.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            assert!(d <= 1e-3, "{preset:?} at {w}x{h}: GPU and CPU reference differ by {d}");
            dispatched.push(module.levels_dispatched());
        }
        common::finish(engine, module);
    }
    eprintln!("levels dispatched (Low, Medium, High, Ultra at 96x64, then at 192x128): {dispatched:?}");
    let presets = Preset::ALL.len();
    for (i, preset) in Preset::ALL.iter().enumerate() {
        let (small, large) = (dispatched[i], dispatched[i + presets]);
        assert_eq!(large, small + 1, "{preset:?}: twice the resolution, one level more");
        assert!(large > 6, "{preset:?}: the radius should reach more levels than a fixed 6: {dispatched:?}");
    }
}

/// The coarse AO pass walks a level's grid whole (unrolled over the cap's pattern) where the
/// radius at the level's nearest depth reaches the cap, in loops bounded by each texel's radius
/// elsewhere, and always bounded when interleaved (the CPU twin's choice); every level whole
/// when nothing was measured. Both walks give the CPU reference's output and exactly each
/// other's (the first frame walks every level whole, the second mixes the walks), for both
/// estimators at `r_max` 5 and 8 (offsets up to 7), for an interleaved grid, and on the
/// checkerboard at `r_max` 4 and 8 (offsets up to 8), whole and interleaved.
#[test]
fn each_level_walks_its_grid_whole_where_the_radius_reaches_the_cap_and_both_walks_agree() {
    let (w, h) = (96, 64);
    let (mut engine, camera) = height_field_with_sky(w, h);
    let mut module = engine.module(occlusion_settings()).unwrap();
    // Per grid (odd, checkerboard): whether some level was walked whole, and some bounded.
    let mut walked = [[false; 2]; 2];
    let (odd, checkerboard) = (CoarseGrid::Odd, CoarseGrid::Checkerboard);
    let configurations = [
        (Estimator::Horizon, odd, false, 5.0),
        (Estimator::Published, odd, false, 5.0),
        (Estimator::Horizon, odd, false, 8.0),
        (Estimator::Published, odd, false, 8.0),
        (Estimator::Horizon, odd, true, 5.0),
        (Estimator::Horizon, checkerboard, false, 4.0),
        (Estimator::Published, checkerboard, false, 8.0),
        (Estimator::Horizon, checkerboard, false, 8.0),
        (Estimator::Horizon, checkerboard, true, 8.0),
    ];
    for (estimator, grid, interleave, r_max) in configurations {
        for radius in [2.0, 0.3] {
            let mut s = Settings::preset(Preset::Medium, radius);
            (s.estimator, s.grid, s.interleave, s.r_max, s.temporal_weight, s.output) =
                (estimator, grid, interleave, r_max, None, OutputValue::Occlusion);
            let case = format!("{estimator:?}, {grid:?}, interleave {interleave}, r_max {r_max}, radius {radius}");
            module.set_settings(s).unwrap();
            let levels = module.levels().count;
            let fc = engine.constants(&module, camera).unwrap();
            let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &[]);
            let coarse_levels = |count: u32| ((1u32 << count) - 1) & !1;
            let from_cpu =
                |out: Vec<f32>| out.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            engine.frame(&mut module, 0, camera, None).unwrap();
            let unmeasured = if interleave { 0 } else { coarse_levels(levels) };
            assert_eq!(module.whole_grid_levels(), unmeasured, "{case}: first frame");
            let first = engine.read_output(&module).unwrap();
            let d_first = from_cpu(first.clone());
            engine.frame(&mut module, 0, camera, Some(camera)).unwrap();
            let dispatched = module.levels_dispatched();
            let whole = reference::whole_grid_levels(&fc, &cpu.chain, dispatched);
            assert_eq!(module.whole_grid_levels(), whole, "{case}: second frame");
            let of_grid = &mut walked[usize::from(grid == checkerboard)];
            of_grid[0] |= whole != 0;
            of_grid[1] |= !interleave && whole != coarse_levels(dispatched);
            let second = engine.read_output(&module).unwrap();
            let between = first.iter().zip(&second).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            let d = from_cpu(second);
            let of = coarse_levels(dispatched);
            eprintln!("{case}: levels walked whole {whole:#b} of {of:#b}; GPU - CPU {d_first} (first frame), {d}");
            assert!(d_first <= 1e-3 && d <= 1e-3, "{case}: GPU and CPU reference differ by {d_first}, {d}");
            assert_eq!(between, 0.0, "{case}: the whole and the mixed walks differ");
        }
    }
    assert_eq!(walked, [[true; 2]; 2], "the cases should walk some level of each plain grid each way");
    common::finish(engine, module);
}

/// Without the temporal filter the finest pass writes 2x2 blocks of pixels from shared upsample
/// taps and gathered depths and normals, with it one pixel per invocation: on a first frame
/// (no history, the finest samples unrotated) the two must write the same output for every
/// preset, at an odd size (blocks past the edge), with normals given and rebuilt from depth.
/// The arithmetic is the same, but the driver may fuse a multiply and an add in one pipeline and
/// not the other, so a value may round to the next f16 step; a pixel or tap taken wrongly
/// moves it by far more.
#[test]
fn the_finest_pass_on_blocks_and_per_pixel_agree() {
    let (w, h) = (77, 53);
    let (mut engine, camera) = height_field_with_sky(w, h);
    // The spacing of f16 values at v (10 fraction bits; subnormals below 2^-14).
    let f16_step = |v: f32| 2f32.powi(v.max(2f32.powi(-14)).log2().floor() as i32 - 10);
    for normals_given in [true, false] {
        engine.normals_given = normals_given;
        for preset in Preset::ALL {
            let mut outputs = Vec::new();
            for temporal_weight in [None, Some(0.5)] {
                let mut s = Settings::preset(preset, settings_radius());
                (s.temporal_weight, s.output) = (temporal_weight, OutputValue::Occlusion);
                let mut module = engine.module(s).unwrap();
                engine.frame(&mut module, 0, camera, None).unwrap();
                outputs.push(engine.read_output(&module).unwrap());
                module.destroy();
            }
            let case = format!("{preset:?}, normals given {normals_given}");
            let pairs = || outputs[0].iter().zip(&outputs[1]);
            let beyond = pairs().filter(|(a, b)| (*a - *b).abs() > f16_step(a.max(**b))).count();
            let differ = pairs().filter(|(a, b)| a != b).count();
            eprintln!("{case}: {differ} pixels differ by one f16 step");
            assert_eq!(beyond, 0, "{case}: {beyond} pixels differ by more than one f16 step between blocks and pixels");
            assert!(differ * 100 <= outputs[0].len(), "{case}: {differ} pixels differ by a step, over 1%");
            let occluded = outputs[0].iter().filter(|&&v| v > 0.01).count();
            assert!(occluded > 100, "{case}: only {occluded} occluded pixels, the comparison shows little");
        }
    }
    common::assert_no_messages(engine.finish());
}

/// The rotations of any run of consecutive frames spread over the circle (the three-gap
/// theorem for multiples of the golden angle): no gap between n of them exceeds 2.7 x 2 pi / n.
#[test]
fn the_sample_rotations_of_consecutive_frames_spread_over_the_circle() {
    for start in [0u32, 1, 1000, u32::MAX - 70] {
        for n in [2u32, 3, 5, 8, 13, 32, 64] {
            let mut angles: Vec<f64> = (0..n).map(|k| mssao::frame::sample_rotation(start.wrapping_add(k))).collect();
            angles.sort_by(f64::total_cmp);
            let wrap = angles[0] + std::f64::consts::TAU - angles[n as usize - 1];
            let largest = angles.windows(2).map(|a| a[1] - a[0]).fold(wrap, f64::max);
            let bound = 2.7 * std::f64::consts::TAU / f64::from(n);
            assert!(largest < bound, "frames {start}..+{n}: a gap of {largest:.3} rad (bound {bound:.3})");
        }
    }
}

#[test]
fn bad_settings_and_inputs_give_clear_errors_and_leave_nothing_behind() {
    let g = corner_gbuffer(32);
    let mut engine = common::engine(g);
    let ctx = engine.context();
    let good = engine.config(Settings::default(), 2);
    // `good` with one field changed (Config and Settings are non-exhaustive: no struct literals).
    let with = |change: &dyn Fn(&mut mssao::Config)| {
        let mut c = good;
        change(&mut c);
        c
    };
    let with_settings = |change: &dyn Fn(&mut Settings)| {
        with(&|c| {
            c.settings = Settings::default();
            change(&mut c.settings)
        })
    };
    let cases: Vec<(mssao::Config, &str)> = vec![
        (with(&|c| c.extent = vk::Extent2D { width: 0, height: 32 }), "extent"),
        (with(&|c| c.depth_format = vk::Format::R8_UNORM), "depth format"),
        (with(&|c| c.normal_format = Some(vk::Format::R32_SFLOAT)), "normal format"),
        (with(&|c| c.frames_in_flight = 0), "frames_in_flight"),
        (with_settings(&|s| s.radius = -1.0), "radius"),
        (with_settings(&|s| s.r_max = 20.0), "r_max"),
        (with_settings(&|s| s.radius = f32::NAN), "radius"),
        (with_settings(&|s| s.temporal_weight = Some(1.0)), "temporal_weight"),
        (with_settings(&|s| s.levels = Levels::Fixed(0)), "levels"),
        (with_settings(&|s| s.finest_samples = 33), "finest_samples"),
    ];
    for (config, what) in cases {
        let err = mssao::Mssao::new(&ctx, &config).err().unwrap_or_else(|| panic!("{what}: accepted"));
        let text = err.to_string();
        assert!(text.contains(what), "{what}: the error should name it: {text}");
    }

    let mut module = engine.module(Settings::default()).unwrap();
    let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::ZERO, 1.0, 0.1, 100.0);
    // Frame index past the frames in flight; an orthographic projection; a wrong format.
    let mut bad_index = engine.inputs(5, camera, None);
    let mut ortho = engine.inputs(0, camera, None);
    ortho.camera.projection = glam::Mat4::orthographic_rh(-1.0, 1.0, -1.0, 1.0, 0.1, 10.0);
    let mut wrong_format = engine.inputs(0, camera, None);
    wrong_format.normal.as_mut().unwrap().format = vk::Format::R8G8B8A8_UNORM;
    bad_index.frame_index = 5;
    for inputs in [bad_index, ortho, wrong_format] {
        // Nothing is recorded on error: the command buffer stays valid and submits cleanly.
        let result = engine.h.one_shot(|cmd| module.record(cmd, &inputs)).unwrap();
        assert!(matches!(result, Err(Error::InvalidInput(_))), "{result:?}");
    }
    assert!(matches!(module.resize(vk::Extent2D { width: 0, height: 4 }), Err(Error::InvalidExtent { .. })));
    // The module still works after the refusals.
    engine.frame(&mut module, 0, camera, None).unwrap();
    common::finish(engine, module);
}

#[test]
fn memory_stays_within_16_bytes_per_pixel_and_levels_clamp_to_the_extent() {
    let g = corner_gbuffer(8);
    let engine = common::engine(g);
    let ctx = engine.context();
    let config = {
        let mut c = engine.config(Settings::default(), 3);
        c.extent = vk::Extent2D { width: 1920, height: 1080 };
        c
    };
    let module = mssao::Mssao::new(&ctx, &config).unwrap();
    let per_pixel = module.memory_bytes() as f64 / (1920.0 * 1080.0);
    eprintln!("1920x1080, 5 levels: {} bytes, {per_pixel:.2} per pixel", module.memory_bytes());
    assert!(per_pixel <= 16.0, "{per_pixel} bytes per pixel");
    module.destroy();

    let config = {
        let mut c = engine.config(Settings::default(), 1);
        c.settings = {
            let mut s = Settings::default();
            s.levels = Levels::Fixed(9);
            s
        };
        c
    };
    let module = mssao::Mssao::new(&ctx, &config).unwrap();
    assert_eq!(module.levels().count, 4, "an 8x8 image allows 8, 4, 2, 1: {}", module.levels().reason);
    assert!(module.levels().reason.contains("clamped"));
    common::finish(engine, module);
}

#[test]
fn changing_settings_respecialises_the_passes() {
    let (w, h) = (40, 30);
    let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::ZERO, w as f32 / h as f32, 0.1, 100.0);
    let mut engine = common::engine(scene::raycast(&floor_and_wall(), &camera, w, h, 1.0));
    let mut module = engine.module(occlusion_settings()).unwrap();
    engine.frame(&mut module, 0, camera, None).unwrap();
    // Blur off, 8 finest samples, 3 levels: pipelines and images are rebuilt, and the output
    // follows the reference for the new settings.
    let changed = {
        let mut s = occlusion_settings();
        s.blur = false;
        s.finest_samples = 8;
        s.levels = Levels::Fixed(3);
        s
    };
    module.set_settings(changed).unwrap();
    assert_eq!(module.levels().count, 3);
    engine.frame(&mut module, 1, camera, None).unwrap();
    let fc = engine.constants(&module, camera).unwrap();
    let cpu = reference::run_frame(&fc, &engine.gbuffer, 3, &[]);
    let gpu = engine.read_output(&module).unwrap();
    let diff = gpu.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(diff <= 1e-3, "after set_settings the output differs from the reference by {diff}");
    for refused in [
        {
            let mut s = changed;
            s.finest_samples = 33;
            s
        },
        {
            let mut s = changed;
            s.finest_samples = 0;
            s.levels = Levels::Fixed(1);
            s
        },
    ] {
        assert!(matches!(module.set_settings(refused), Err(Error::InvalidSetting { .. })), "{refused:?}");
    }
    common::finish(engine, module);
}

/// The definition's AO at a point of a floor whose normal is +y, with occluders given as the
/// distance along each direction to the first hit (`None`: open): (1/pi) int rho(t) cos dw,
/// by midpoint quadrature over the hemisphere, independent of the module and its reference.
fn definition_ao(d_max: f32, hit: impl Fn(Vec3) -> Option<f32>) -> f32 {
    let (n_theta, n_phi) = (256, 512);
    let mut sum = 0.0f64;
    for i in 0..n_theta {
        // cos^2 of the polar angle uniform: cosine-weighted directions, each of weight 1/n.
        let c = (((i as f64 + 0.5) / n_theta as f64).sqrt()) as f32;
        let s = (1.0 - c * c).sqrt();
        for j in 0..n_phi {
            let phi = (j as f32 + 0.5) / n_phi as f32 * std::f32::consts::TAU;
            let dir = Vec3::new(s * phi.cos(), c, s * phi.sin());
            if let Some(t) = hit(dir).filter(|&t| t < d_max) {
                sum += f64::from(1.0 - t * t / (d_max * d_max));
            }
        }
    }
    (sum / (n_theta * n_phi) as f64) as f32
}

/// Floor texels of an open plane, an inner corner and a step against the definition's value,
/// for both estimators, each within bounds around what it measured.
#[test]
fn both_estimators_follow_the_definition_on_a_plane_a_corner_and_a_step() {
    let (w, h) = (128, 96);
    let aspect = w as f32 / h as f32;
    let d_max = 1.0;
    let step_height = 0.4;
    let floor = Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y };
    // Each case: scene, camera, the definition's AO at a floor point, which texels to score.
    type Case = (&'static str, Vec<Prim>, mssao::Camera, Box<dyn Fn(Vec3) -> f32>);
    let corner_cam = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::new(0.0, 0.0, 0.5), aspect, 0.1, 100.0);
    let step_cam = scene::camera(Vec3::new(4.0, 2.5, 0.0), Vec3::new(0.5, 0.0, 0.0), aspect, 0.1, 100.0);
    let cases: Vec<Case> = vec![
        ("open plane", vec![floor], corner_cam, Box::new(|_| 0.0)),
        (
            "inner corner",
            vec![floor, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }],
            corner_cam,
            Box::new(move |p: Vec3| corner_closed_form(p.z / d_max)),
        ),
        (
            "step",
            vec![floor, Prim::Cuboid { min: Vec3::new(-20.0, 0.0, -20.0), max: Vec3::new(0.0, step_height, 20.0) }],
            step_cam,
            Box::new(move |p: Vec3| {
                definition_ao(d_max, |dir| {
                    let t = p.x / -dir.x;
                    (dir.x < 0.0 && t * dir.y < step_height).then_some(t)
                })
            }),
        ),
    ];
    // The quadrature itself against the corner's closed form.
    for k in [0.05f32, 0.3, 0.7] {
        let numeric = definition_ao(1.0, |dir| (dir.z < 0.0).then(|| k / -dir.z));
        assert!((numeric - corner_closed_form(k)).abs() < 2e-3, "k {k}: {numeric} vs {}", corner_closed_form(k));
    }
    let mut engine = common::engine(scene::raycast(&cases[0].1, &corner_cam, w, h, 1.0));
    for (name, prims, cam, truth) in &cases {
        engine.gbuffer = scene::raycast(prims, cam, w, h, 1.0);
        engine.upload().unwrap();
        let to_world = cam.view.inverse();
        let floor_normal = glam::Mat3::from_mat4(cam.view) * Vec3::Y;
        let mut report = Vec::new();
        for estimator in [mssao::Estimator::Published, mssao::Estimator::Horizon] {
            let settings = {
                let mut s = occlusion_settings();
                s.estimator = estimator;
                s.radius = d_max;
                s
            };
            let mut module = engine.module(settings).unwrap();
            engine.frame(&mut module, 0, *cam, None).unwrap();
            let out = engine.read_output(&module).unwrap();
            let fc = engine.constants(&module, *cam).unwrap();
            let (mut err, mut bias, mut mean_truth, mut count) = (0.0, 0.0, 0.0, 0);
            for (p, i, d, n) in engine.gbuffer.surface_texels(&fc) {
                let world = to_world.transform_point3(fc.constants.eye_position(p, 1, d));
                // Floor texels in front of the occluder, away from the image border, where the
                // screen shows what occludes them.
                let margin = 12;
                let inside = p[0] >= margin && p[1] >= margin && p[0] < w as i32 - margin && p[1] < h as i32 - margin;
                // The occluder's reach: within d_max of the wall (z) or of the step's face (x).
                let reach = if *name == "step" { world.x } else { world.z };
                if n.dot(floor_normal) < 0.99 || world.y.abs() > 1e-3 || !inside || !(0.0..d_max).contains(&reach) {
                    continue;
                }
                let want = truth(world);
                err += (out[i] - want).abs();
                bias += out[i] - want;
                mean_truth += want;
                count += 1;
            }
            module.destroy();
            let n = count as f32;
            report.push((estimator, err / n, bias / n, mean_truth / n, count));
        }
        eprintln!("{name}: (estimator, mean |error|, bias, mean truth, texels) {report:?}");
        let count = report[0].4;
        assert!(count > 300, "{name}: only {count} floor texels scored");
        // Bounds around what each estimator measured. Both: the open plane exactly (published:
        // every sample in the receiver's tangent plane has n . v = 0; measured 3e-4, from the
        // coarse levels' averaged depths). Published: the corner within 30% (measured mean
        // |error| 23%, bias +13%: each neighbour on the wall counts at its full cosine), the
        // step within 35% (25%, +11%). Horizon: the corner within 15% (mean |error| 8%, bias
        // +6%; the octant maxima it had over a Poisson disk measured +19%), the step within 25%
        // (17%, bias -15%: its 4 finest lines miss part of the face's azimuths).
        for (i, (estimator, corner, step)) in
            [("published", 0.30, 0.35), ("horizon", 0.15, 0.25)].into_iter().enumerate()
        {
            let (_, error, bias, mean_truth, _) = report[i];
            let bound = match *name {
                "open plane" => 1e-3,
                "inner corner" => corner * mean_truth,
                _ => step * mean_truth,
            };
            assert!(
                error < bound && bias.abs() < bound,
                "{name}, {estimator}: mean |error| {error}, bias {bias}, bound {bound}"
            );
        }
    }
    common::assert_no_messages(engine.finish());
}

/// Each pass's least GPU time over `frames` frames (the machine's other load only adds time),
/// by the name `timings` gives it.
fn pass_times(engine: &mut mssao::harness::TestEngine, settings: Settings, frames: usize) -> Vec<(String, f64)> {
    let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::ZERO, 1.0, 0.1, 100.0);
    let mut timed = settings;
    timed.timestamps = true;
    let mut module = engine.module(timed).unwrap();
    let mut rounds: Vec<Vec<(String, f64)>> = Vec::new();
    for _ in 0..frames {
        engine.frame(&mut module, 0, camera, None).unwrap();
        rounds.push(module.timings(0).unwrap().unwrap().into_iter().map(|t| (t.name, t.ms)).collect());
    }
    module.destroy();
    (0..rounds[0].len())
        .map(|k| (rounds[0][k].0.clone(), rounds.iter().map(|r| r[k].1).fold(f64::INFINITY, f64::min)))
        .collect()
}

#[test]
fn each_timing_is_named_after_the_pass_it_measured() {
    // Two frames that differ in one pass's work only: the timing that grows most must carry
    // that pass's name (a name shifted by one dispatch shows the growth beside it). Factors,
    // not milliseconds, over the median factor, so that the machine's load (tests run in
    // parallel) cannot pass for a pass. Two levels: r_max then changes level 1's samples alone.
    let mut engine = common::engine(corner_gbuffer(256));
    // First a graphics pass, as in an engine's frame: lavapipe then records a timestamp only
    // at its next flush, which a timestamp written after a barrier left one pass late.
    {
        use mssao::harness::raster::{GBufferPass, GpuMesh};
        let mesh = GpuMesh::new(&engine.h, &mssao::harness::atrium::atrium()).unwrap();
        let mut pass = GBufferPass::new(&engine.h, vk::Extent2D { width: 64, height: 64 }, false).unwrap();
        let camera = scene::camera(Vec3::new(0.0, 2.0, 4.0), Vec3::ZERO, 1.0, 0.1, 100.0);
        engine.h.one_shot(|cmd| pass.record(&engine.h.device, cmd, &mesh, &camera)).unwrap();
        pass.destroy(&engine.h.device);
        mesh.destroy(&engine.h.device);
    }
    // The horizon estimator: its samples cost more than the published one's and it takes up to
    // 128 finest samples, so that the heavier pass outweighs its fixed cost by more (with the
    // published estimator's 32 finest samples the finest pass once grew less than another pass
    // under the suite's load, and level 1's margin measured 1.47x).
    let mut light = Settings::default();
    (light.levels, light.r_max, light.finest_samples, light.estimator) = (Levels::Fixed(2), 1.0, 0, Estimator::Horizon);
    let mut more_finest_samples = light;
    more_finest_samples.finest_samples = 128;
    let mut wider_grid = light;
    (wider_grid.r_max, wider_grid.radius) = (8.0, 50.0);
    for (pass, heavier) in [("finest", more_finest_samples), ("samples 1", wider_grid)] {
        let light = pass_times(&mut engine, light, 11);
        let heavy = pass_times(&mut engine, heavier, 11);
        let names: Vec<&str> = light.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["downsample 1", "samples 1", "level 1", "finest"], "the dispatch order");
        let factors: Vec<f64> = light.iter().zip(&heavy).map(|((_, a), (_, b))| b / a).collect();
        let mut sorted = factors.clone();
        sorted.sort_by(f64::total_cmp);
        let load = 0.5 * (sorted[1] + sorted[2]);
        let growth: Vec<(&str, f64)> = names.iter().zip(&factors).map(|(&n, f)| (n, f / load)).collect();
        eprintln!("{pass}: {growth:?}");
        let grown = growth.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert_eq!(grown.0, pass, "the pass made heavier: {growth:?}");
        assert!(sorted[3] > 1.5 * sorted[2], "{pass} grew {:.2}x, the next {:.2}x: {growth:?}", sorted[3], sorted[2]);
    }
    common::assert_no_messages(engine.finish());
}
