//! The engine-facing contract: descriptor pools a strict driver accepts, inputs refused when
//! they do not fit, recreated inputs, barriers that several frames in one command buffer or in
//! unwaited submissions need, the engine's stated `last_access`, the temporal blend against a
//! planted history, and settings that move the output the way their definitions say.

mod common;

use ash::vk;
use glam::{Mat4, Vec3};
use mssao::harness::synthetic::{self as scene, Prim};
use mssao::harness::{HostBuffer, TestEngine};
use mssao::reference::{self, history_ao, history_depth, pack_history};
use mssao::{Camera, Error, ImageAccess, Levels, Mssao, OutputValue, Settings};

fn occlusion_settings() -> Settings {
    let mut s = Settings::default();
    s.temporal_weight = None;
    s.output = OutputValue::Occlusion;
    s
}

fn sphere_on_plane() -> Vec<Prim> {
    vec![
        Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y },
        Prim::Sphere { center: Vec3::new(0.0, 1.0, 0.0), radius: 1.0 },
    ]
}

fn camera(w: u32, h: u32) -> Camera {
    scene::camera(Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0)
}

fn engine(w: u32, h: u32) -> TestEngine {
    common::engine(scene::raycast(&sphere_on_plane(), &camera(w, h), w, h, 1.0))
}

/// Submits `cmd` without waiting for it.
fn submit(engine: &TestEngine, cmd: vk::CommandBuffer) {
    let cmds = [cmd];
    let submit = vk::SubmitInfo::default().command_buffers(&cmds);
    unsafe { engine.h.device.queue_submit(engine.h.queue, &[submit], vk::Fence::null()) }.unwrap();
}

fn begin(engine: &TestEngine) -> vk::CommandBuffer {
    let cmd = engine.h.allocate_command_buffer().unwrap();
    unsafe { engine.h.device.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default()) }.unwrap();
    cmd
}

fn end(engine: &TestEngine, cmd: vk::CommandBuffer) {
    unsafe { engine.h.device.end_command_buffer(cmd) }.unwrap();
}

#[test]
fn every_level_count_and_frame_count_allocates_within_its_reserved_pool() {
    // The module's pool refuses, as strict drivers do, any set it did not reserve; lavapipe
    // alone would accept an undersized pool.
    let e = engine(130, 70);
    for levels in [1, 2, 5, 8] {
        for frames in [1, 2, 3, 8] {
            let config = e.config(
                {
                    let mut s = occlusion_settings();
                    s.levels = Levels::Fixed(levels);
                    s
                },
                frames,
            );
            let module = Mssao::new(&e.context(), &config)
                .unwrap_or_else(|err| panic!("{levels} levels, {frames} frames in flight: {err}"));
            assert_eq!(module.levels().count, levels);
            module.destroy();
        }
    }
    common::assert_no_messages(e.finish());
}

#[test]
fn inputs_that_do_not_fit_and_bad_output_access_or_cameras_are_refused_without_recording() {
    let (w, h) = (40, 30);
    let mut e = engine(w, h);
    let mut module = e.module(occlusion_settings()).unwrap();
    let cam = camera(w, h);
    let cmd = begin(&e);
    let mut small = e.inputs(0, cam, None);
    small.depth.extent = vk::Extent2D { width: w - 1, height: h };
    let err = module.record(cmd, &small).unwrap_err();
    assert!(err.to_string().contains("depth image is 39x30"), "{err}");
    let mut small_normal = e.inputs(0, cam, None);
    small_normal.normal.as_mut().unwrap().extent = vk::Extent2D { width: w, height: h + 1 };
    let err = module.record(cmd, &small_normal).unwrap_err();
    assert!(err.to_string().contains("normal image is 40x31"), "{err}");
    for view in [Mat4::from_cols_array(&[f32::NAN; 16]), Mat4::ZERO] {
        let err = module.record(cmd, &e.inputs(0, Camera { view, ..cam }, None)).unwrap_err();
        assert!(err.to_string().contains("view matrix"), "{err}");
    }
    let temporal = {
        let mut s = occlusion_settings();
        s.temporal_weight = Some(0.5);
        s
    };
    module.set_settings(temporal).unwrap();
    e.frame(&mut module, 0, cam, None).unwrap();
    let singular = Camera { view: Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)), ..cam };
    let err = module.record(cmd, &e.inputs(1, cam, Some(singular))).unwrap_err();
    assert!(err.to_string().contains("previous camera"), "{err}");
    // Nothing was recorded: the command buffer is still valid and empty.
    end(&e, cmd);
    e.h.submit_and_wait(cmd).unwrap();
    e.h.free_command_buffer(cmd);

    for access in [ImageAccess::UNDEFINED, ImageAccess::COLOR_ATTACHMENT, ImageAccess::COMPUTE_STORAGE] {
        let config = {
            let mut c = e.config(occlusion_settings(), 2);
            c.output_access = access;
            c
        };
        match Mssao::new(&e.context(), &config) {
            Err(Error::InvalidSetting { name: "output_access", .. }) => {}
            Err(other) => panic!("{access:?}: wrong error {other}"),
            Ok(m) => {
                m.destroy();
                panic!("{access:?} accepted as the engine's read of the output");
            }
        }
    }
    let mut auto = occlusion_settings();
    auto.levels = Levels::Auto { reference_depth: 1e-30, fov_y: 1.0 };
    auto.radius = 1e38; // projects to an infinite number of texels: every level there is
    let auto_module = e.module(auto).unwrap();
    assert_eq!(auto_module.levels().count, mssao::settings::max_levels(w, h), "{}", auto_module.levels().reason);
    auto_module.destroy();
    module.destroy();
    common::assert_no_messages(e.finish());
}

#[test]
fn a_failed_resize_or_settings_change_leaves_the_module_working_as_it_was() {
    let (w, h) = (48, 36);
    let mut e = engine(w, h);
    let mut module = e.module(occlusion_settings()).unwrap();
    let cam = camera(w, h);
    e.frame(&mut module, 0, cam, None).unwrap();
    let before = e.read_output(&module).unwrap();
    let too_large = e.h.properties.limits.max_image_dimension2_d + 1;
    for extent in [vk::Extent2D { width: 0, height: h }, vk::Extent2D { width: too_large, height: h }] {
        let err = module.resize(extent).unwrap_err();
        assert!(matches!(err, Error::InvalidExtent { .. }), "{extent:?}: {err}");
    }
    let err = module
        .set_settings({
            let mut s = occlusion_settings();
            s.radius = -1.0;
            s
        })
        .unwrap_err();
    assert!(matches!(err, Error::InvalidSetting { name: "radius", .. }), "{err}");
    assert_eq!(module.extent(), vk::Extent2D { width: w, height: h });
    e.frame(&mut module, 1, cam, None).unwrap();
    assert_eq!(e.read_output(&module).unwrap(), before, "output changed after refused updates");
    module.destroy();
    common::assert_no_messages(e.finish());
}

#[test]
fn recreated_input_images_are_read_even_when_their_handles_are_reused() {
    let (w, h) = (40, 30);
    let mut e = engine(w, h);
    let mut module = e.module(occlusion_settings()).unwrap();
    let cam = camera(w, h);
    e.frame(&mut module, 0, cam, None).unwrap();
    let old_views = (e.depth.view, e.normal.view);
    // The engine recreates its G-buffer at the same size (a new render target, say) and draws
    // another scene into it.
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    e.depth.destroy(&e.h.device);
    e.normal.destroy(&e.h.device);
    let extent = vk::Extent2D { width: w, height: h };
    e.depth = e.h.create_image(mssao::harness::gbuffer::DEPTH_FORMAT, extent, usage).unwrap();
    e.normal = e.h.create_image(mssao::harness::gbuffer::NORMAL_FORMAT, extent, usage).unwrap();
    let corner =
        vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }];
    let corner_cam = scene::camera(Vec3::new(1.0, 2.5, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0);
    e.gbuffer = scene::raycast(&corner, &corner_cam, w, h, 1.0);
    e.upload().unwrap();
    println!("view handles reused by the driver: {}", old_views == (e.depth.view, e.normal.view));
    e.frame(&mut module, 0, corner_cam, None).unwrap();
    let out = e.read_output(&module).unwrap();
    let fc = e.constants(&module, corner_cam).unwrap();
    let cpu = reference::run_frame(&fc, &e.gbuffer, module.levels().count, &[]);
    let worst = out.iter().zip(&cpu.output).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(worst < 1e-3, "the module did not read the recreated images: max |gpu - cpu| {worst}");
    module.destroy();
    common::assert_no_messages(e.finish());
}

/// Three frames of a moving camera, recorded (a) all into one command buffer and (b) into
/// three submissions with no wait between them. Synchronization validation (with queue-submit
/// checks) must see no hazard: the barrier at the start of each frame orders it after the last
/// one's reads and writes of the module's images. Both must give the frame-by-frame result.
#[test]
fn frames_in_one_command_buffer_or_unwaited_submissions_are_ordered() {
    let (w, h) = (48, 32);
    let settings = {
        let mut s = Settings::default();
        s.output = OutputValue::Occlusion;
        s
    };
    let cam = |i: usize| {
        scene::camera(Vec3::new(0.1 * i as f32, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0)
    };
    let mut e = engine(w, h);
    let config = e.config(settings, 3);
    let run = |e: &mut TestEngine, one_buffer: bool| -> Vec<f32> {
        let mut module = Mssao::new(&e.context(), &config).unwrap();
        let mut cmds = Vec::new();
        let mut previous = None;
        for i in 0..3 {
            if i == 0 || !one_buffer {
                cmds.push(begin(e));
            }
            let cmd = *cmds.last().unwrap();
            module.record(cmd, &e.inputs(i, cam(i), previous)).unwrap();
            previous = Some(cam(i));
            if !one_buffer || i == 2 {
                end(e, cmd);
                submit(e, cmd);
            }
        }
        unsafe { e.h.device.queue_wait_idle(e.h.queue) }.unwrap();
        for cmd in cmds {
            e.h.free_command_buffer(cmd);
        }
        let out = e.read_output(&module).unwrap();
        module.destroy();
        out
    };
    let one_buffer = run(&mut e, true);
    let unwaited = run(&mut e, false);
    // Frame by frame, waiting for each.
    let mut module = Mssao::new(&e.context(), &config).unwrap();
    let mut previous = None;
    for i in 0..3 {
        e.frame(&mut module, i, cam(i), previous).unwrap();
        previous = Some(cam(i));
    }
    let waited = e.read_output(&module).unwrap();
    module.destroy();
    assert_eq!(one_buffer, waited, "three frames in one command buffer differ from three waited frames");
    assert_eq!(unwaited, waited, "three unwaited submissions differ from three waited frames");
    common::assert_no_messages(e.finish());
}

/// The engine writes its depth image in the same command buffer (a transfer, as a depth
/// pre-pass or copy would) and says so in `last_access`: the module's barrier must start from
/// that write, or synchronization validation reports the hazard.
#[test]
fn the_engines_stated_last_access_of_its_depth_is_where_the_barrier_starts() {
    let (w, h) = (40, 30);
    let mut e = engine(w, h);
    let mut module = e.module(occlusion_settings()).unwrap();
    let cam = camera(w, h);
    e.frame(&mut module, 0, cam, None).unwrap();
    let depth_bytes: Vec<u8> = e.gbuffer.depth.iter().flat_map(|z| z.to_le_bytes()).collect();
    let staging = HostBuffer::new(&e.h, depth_bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC).unwrap();
    staging.write(&e.h.device, &depth_bytes);
    let cmd = begin(&e);
    let device = &e.h.device;
    let depth = vk::ImageAspectFlags::DEPTH;
    mssao::gpu::cmd_barriers(
        device,
        cmd,
        &[mssao::gpu::image_barrier(e.depth.image, depth, ImageAccess::COMPUTE_SAMPLED, ImageAccess::TRANSFER_DST)],
    );
    let region = vk::BufferImageCopy {
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: depth,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_extent: vk::Extent3D { width: w, height: h, depth: 1 },
        ..Default::default()
    };
    unsafe {
        device.cmd_copy_buffer_to_image(
            cmd,
            staging.buffer,
            e.depth.image,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
        )
    };
    let mut inputs = e.inputs(1, cam, None);
    inputs.depth.last_access = ImageAccess::TRANSFER_DST;
    module.record(cmd, &inputs).unwrap();
    end(&e, cmd);
    e.h.submit_and_wait(cmd).unwrap();
    e.h.free_command_buffer(cmd);
    staging.destroy(&e.h.device);
    module.destroy();
    common::assert_no_messages(e.finish());
}

/// A history planted texel by texel: with a static camera every surface texel reprojects onto
/// itself and passes the depth test, so the output is exactly w * history + (1 - w) * current.
#[test]
fn the_temporal_blend_weighs_a_planted_history_by_the_set_weight() {
    let (w, h) = (48, 36);
    let cam = camera(w, h);
    let mut e = engine(w, h);
    for weight in [0.25, 0.6, 0.9] {
        let settings = {
            let mut s = Settings::default();
            s.output = OutputValue::Occlusion;
            s.temporal_weight = Some(weight);
            s
        };
        let mut module = e.module(settings).unwrap();
        e.frame(&mut module, 0, cam, None).unwrap();
        let current = e.read_output(&module).unwrap(); // first frame: no history blended
        let written = e.read_history(&module).unwrap();
        // Plant a known occlusion, different per texel, keeping each texel's depth.
        let planted_ao = |i: usize| ((i * 37) % 1024) as f32 / 1023.0;
        let planted: Vec<u32> =
            written.iter().enumerate().map(|(i, &t)| pack_history(planted_ao(i), history_depth(t))).collect();
        let bytes: Vec<u8> = planted.iter().flat_map(|v| v.to_le_bytes()).collect();
        e.h.upload_image(module.debug_images().history, &bytes, ImageAccess::COMPUTE_STORAGE).unwrap();
        e.frame(&mut module, 1, cam, Some(cam)).unwrap();
        let blended = e.read_output(&module).unwrap();
        let fc = e.constants(&module, cam).unwrap();
        let mut checked = 0;
        for (_, i, _, _) in e.gbuffer.surface_texels(&fc) {
            let want = weight * history_ao(planted[i]) + (1.0 - weight) * current[i];
            // f16 output: 2^-11 relative, plus the current frame's own f16 rounding.
            assert!((blended[i] - want).abs() < 1.5e-3, "w {weight}, texel {i}: {} != {want}", blended[i]);
            checked += 1;
        }
        assert!(checked > (w * h / 2) as usize, "only {checked} surface texels");
        module.destroy();
    }
    common::assert_no_messages(e.finish());
}

#[test]
fn settings_move_the_output_the_way_their_definitions_say() {
    let (w, h) = (64, 48);
    let corner_cam = scene::camera(Vec3::new(1.0, 2.5, 5.0), Vec3::new(0.0, 0.5, 0.0), w as f32 / h as f32, 0.1, 100.0);
    let corner =
        vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }];
    let mut e = common::engine(scene::raycast(&corner, &corner_cam, w, h, 1.0));
    let mean_output = |e: &mut TestEngine, settings: Settings| {
        let mut module = e.module(settings).unwrap();
        e.frame(&mut module, 0, corner_cam, None).unwrap();
        let out = e.read_output(&module).unwrap();
        module.destroy();
        out
    };
    // The radius: rho(d) = 1 - d^2 / d_max^2 grows with d_max and more occluders come in
    // reach, so every texel's occlusion can only grow; the mean grows strictly.
    let means: Vec<f32> = [0.25, 0.5, 1.0, 2.0]
        .iter()
        .map(|&radius| {
            let out = mean_output(&mut e, {
                let mut s = occlusion_settings();
                s.radius = radius;
                s
            });
            out.iter().sum::<f32>() / out.len() as f32
        })
        .collect();
    assert!(means.windows(2).all(|m| m[1] > m[0]), "mean occlusion should grow with the radius: {means:?}");
    // Accessibility is 1 - occlusion, texel by texel.
    let occlusion = mean_output(&mut e, occlusion_settings());
    let accessibility = mean_output(&mut e, {
        let mut s = occlusion_settings();
        s.output = OutputValue::Accessibility;
        s
    });
    for (o, a) in occlusion.iter().zip(&accessibility) {
        assert!((o + a - 1.0).abs() <= 1e-3, "occlusion {o} + accessibility {a} != 1");
    }

    // The depth threshold: 0 means no parent ever averages its children (it takes the second
    // nearest child's depth); a huge one means every parent of four surface children
    // averages the middle two. Checked on chain level 1 from the children's eye depths.
    for (threshold, averages) in [(0.0, false), (1e6, true)] {
        let mut module = e
            .module({
                let mut s = occlusion_settings();
                s.depth_threshold = threshold;
                s
            })
            .unwrap();
        e.frame(&mut module, 0, corner_cam, None).unwrap();
        let chain = e.read_chain(&module, 1).unwrap();
        let fc = e.constants(&module, corner_cam).unwrap();
        let mut averaged = 0;
        for y in 0..chain.height as i32 {
            for x in 0..chain.width as i32 {
                let mut z: Vec<f32> = (0..4)
                    .map(|k| e.gbuffer.eye_depth(&fc, [2 * x + (k & 1), 2 * y + (k >> 1)]))
                    .map(|d| if d == 0.0 { f32::INFINITY } else { d })
                    .collect();
                z.sort_by(f32::total_cmp);
                let got = chain.depth[(y as u32 * chain.width + x as u32) as usize];
                let want = if averages && z[3].is_finite() { 0.5 * (z[1] + z[2]) } else { z[1] };
                let want = if want.is_finite() { want } else { 0.0 };
                assert!((got - want).abs() <= 1e-6 * want, "threshold {threshold}, parent ({x}, {y}): {got} != {want}");
                averaged += usize::from(z[1] != z[2] && (got - z[1]).abs() > 1e-6 * z[1]);
            }
        }
        assert_eq!(averaged > 0, averages, "threshold {threshold}: {averaged} parents averaged");
        module.destroy();
    }
    common::assert_no_messages(e.finish());
}

#[test]
fn the_module_is_clean_under_gpu_assisted_validation() {
    // GPU-assisted validation instruments every shader and checks its descriptor accesses
    // while the frame runs; it needs no other set-up on lavapipe.
    let h = mssao::harness::Harness::with_checks(&[vk::ValidationFeatureEnableEXT::GPU_ASSISTED]).unwrap();
    let (w, h_px) = (64, 48);
    let mut e = TestEngine::new(h, scene::raycast(&sphere_on_plane(), &camera(w, h_px), w, h_px, 1.0)).unwrap();
    let mut module = e
        .module({
            let mut s = Settings::default();
            s.output = OutputValue::Occlusion;
            s
        })
        .unwrap();
    let cam = camera(w, h_px);
    e.frame(&mut module, 0, cam, None).unwrap();
    e.frame(&mut module, 1, cam, Some(cam)).unwrap();
    module.destroy();
    common::assert_no_messages(e.finish());
}

/// Best-practices checks over the module's creation, two frames and its destruction (the
/// harness's own habits before that, such as its debug extension, are not the module's).
#[test]
fn the_module_follows_the_layers_best_practices() {
    let h = mssao::harness::Harness::with_checks(&[vk::ValidationFeatureEnableEXT::BEST_PRACTICES]).unwrap();
    let (w, h_px) = (256, 256);
    let mut e = TestEngine::new(h, scene::raycast(&sphere_on_plane(), &camera(w, h_px), w, h_px, 1.0)).unwrap();
    let before = e.h.messages().len();
    let mut module = e
        .module({
            let mut s = Settings::default();
            s.output = OutputValue::Occlusion;
            s
        })
        .unwrap();
    let cam = camera(w, h_px);
    e.frame(&mut module, 0, cam, None).unwrap();
    e.frame(&mut module, 1, cam, Some(cam)).unwrap();
    module.destroy();
    let messages: Vec<_> = e.h.messages().into_iter().skip(before).collect();
    // What the module may still be told, and why it is right as it is:
    // - the 1 KiB host-visible uniform buffer is an allocation below the layer's 256 KiB
    //   advice (small-allocation) bound at offset 0 (small-dedicated-allocation): the images
    //   share one device-local allocation, the uniforms cannot join it;
    // - SPIR-V 1.6 deprecates the WorkgroupSize built-in; the shaders are SPIR-V 1.5.
    let small = |id: &str| messages.iter().filter(|m| m.id.contains(id)).count();
    assert!(small("vkAllocateMemory-small-allocation") <= 1, "more than the uniform buffer's small allocation");
    assert!(small("small-dedicated-allocation") <= 1, "more than the uniform buffer's small dedicated allocation");
    let unexpected: Vec<_> = messages
        .into_iter()
        .filter(|m| {
            !m.id.contains("vkAllocateMemory-small-allocation")
                && !m.id.contains("small-dedicated-allocation")
                && !m.id.contains("SpirvDeprecated_WorkgroupSize")
        })
        .collect();
    common::assert_no_messages(unexpected);
    drop(e.finish());
}

/// Collects the error-level log records of the module (target `mssao`).
struct ErrorLog(std::sync::Mutex<Vec<String>>);

impl log::Log for ErrorLog {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Error && metadata.target().starts_with("mssao")
    }
    fn log(&self, record: &log::Record) {
        if self.enabled(record.metadata()) {
            self.0.lock().unwrap().push(record.args().to_string());
        }
    }
    fn flush(&self) {}
}

static ERRORS: ErrorLog = ErrorLog(std::sync::Mutex::new(Vec::new()));

/// A module dropped without `destroy()` cannot free what the GPU may still use: it says so in
/// the log, and the objects it leaked are what the validation layer reports at device teardown.
#[test]
fn dropping_the_module_without_destroy_logs_an_error_and_leaks_what_the_layer_reports() {
    log::set_logger(&ERRORS).expect("the only logger of this test binary");
    log::set_max_level(log::LevelFilter::Error);
    let e = engine(16, 16);
    drop(e.module(occlusion_settings()).unwrap());
    let logged = ERRORS.0.lock().unwrap().clone();
    assert!(logged.iter().any(|m| m.contains("without destroy()")), "nothing logged: {logged:?}");
    let messages = e.finish();
    assert!(
        messages.iter().any(|m| m.text.contains("has not been destroyed") || m.id.contains("ObjectTracker")),
        "the layer saw no leaked object: {messages:?}"
    );
}
