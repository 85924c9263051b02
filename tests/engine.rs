//! The module inside an engine-style frame loop: three frames in flight, the engine's own
//! G-buffer raster pass, the module, and a lit pass that samples the AO in a fragment shader;
//! 60 frames along a moving camera with a resize halfway, under synchronization validation.

mod common;

use ash::vk;
use glam::{Mat4, Quat, Vec3};
use mssao::harness::raster::{vulkan_projection, GBufferPass, GpuMesh, Light, LitPass};
use mssao::harness::{atrium, Harness};
use mssao::{Camera, Config, DeviceContext, ImageAccess, Mssao, Settings};

const FRAMES_IN_FLIGHT: usize = 3;

fn camera(frame: usize, extent: vk::Extent2D) -> Camera {
    let (eye, target) = atrium::ATRIUM_VIEW;
    let eye = target + Quat::from_rotation_y(frame as f32 * 0.02) * (eye - target);
    Camera {
        view: Mat4::look_at_rh(eye, target, Vec3::Y),
        projection: vulkan_projection(1.0, extent.width as f32 / extent.height as f32, 0.1, 200.0, false),
    }
}

struct FrameSync {
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

fn passes(h: &Harness, extent: vk::Extent2D) -> (GBufferPass, LitPass) {
    (GBufferPass::new(h, extent, false).unwrap(), LitPass::new(h, extent).unwrap())
}

#[test]
fn sixty_frames_in_flight_with_a_resize_are_clean_under_sync_validation() {
    let h = common::harness();
    let device = &h.device;
    let mesh = GpuMesh::new(&h, &atrium::atrium()).unwrap();
    let mut extent = vk::Extent2D { width: 96, height: 64 };
    let (mut gbuffer, mut lit) = passes(&h, extent);
    let ctx = DeviceContext::new(&h.instance, h.physical_device, device);
    let config = {
        let mut c = Config::new(extent, mssao::harness::raster::DEPTH_FORMAT);
        c.frames_in_flight = FRAMES_IN_FLIGHT as u32;
        c.normal_format = Some(mssao::harness::raster::NORMAL_FORMAT);
        c.output_access = ImageAccess::FRAGMENT_SAMPLED;
        c.settings = {
            let mut s = Settings::default();
            s.timestamps = true;
            s
        };
        c
    };
    let mut module = Mssao::new(&ctx, &config).unwrap();
    let frames: Vec<FrameSync> = (0..FRAMES_IN_FLIGHT)
        .map(|_| FrameSync {
            cmd: h.allocate_command_buffer().unwrap(),
            fence: unsafe {
                device.create_fence(&vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED), None)
            }
            .unwrap(),
        })
        .collect();
    let light = Light { direction: Vec3::new(0.3, -1.0, -0.2), ambient: Vec3::splat(0.7), sun: Vec3::splat(0.3) };
    let mut previous: Option<Camera> = None;
    let mut timed_frames = 0;
    for frame in 0..60 {
        let slot = frame % FRAMES_IN_FLIGHT;
        let sync = &frames[slot];
        unsafe {
            device.wait_for_fences(&[sync.fence], true, u64::MAX).unwrap();
            device.reset_fences(&[sync.fence]).unwrap();
        }
        // The slot's previous frame is done: its timestamps can be read without waiting.
        if frame >= FRAMES_IN_FLIGHT && module.timings(slot).unwrap().is_some() {
            timed_frames += 1;
        }
        if frame == 30 {
            // The engine's resize: wait for the frames in flight, rebuild what depends on size.
            unsafe { device.device_wait_idle().unwrap() };
            gbuffer.destroy(device);
            lit.destroy(device);
            extent = vk::Extent2D { width: 75, height: 49 };
            (gbuffer, lit) = passes(&h, extent);
            module.resize(extent).unwrap();
            previous = None;
        }
        let cam = camera(frame, extent);
        unsafe {
            device.begin_command_buffer(sync.cmd, &vk::CommandBufferBeginInfo::default()).unwrap();
        }
        gbuffer.record(device, sync.cmd, &mesh, &cam);
        let output = module.record(sync.cmd, &gbuffer.inputs(slot, cam, previous)).unwrap();
        gbuffer.module_recorded();
        assert_eq!(output.access, ImageAccess::FRAGMENT_SAMPLED);
        lit.record(device, sync.cmd, output.view, &mut gbuffer, &light);
        unsafe {
            device.end_command_buffer(sync.cmd).unwrap();
            let cmds = [sync.cmd];
            device.queue_submit(h.queue, &[vk::SubmitInfo::default().command_buffers(&cmds)], sync.fence).unwrap();
        }
        previous = Some(cam);
    }
    unsafe { device.device_wait_idle().unwrap() };
    assert!(timed_frames > 40, "timestamps were readable for only {timed_frames} frames");

    // The lit image shows surfaces (not all sky) and the AO darkens some of them.
    let ao = h.read_image(module.output_image(), 2, ImageAccess::FRAGMENT_SAMPLED).unwrap();
    let ao: Vec<f32> =
        ao.chunks_exact(2).map(|b| mssao::reference::f16_to_f32(u16::from_le_bytes([b[0], b[1]]))).collect();
    assert_eq!(ao.len(), (extent.width * extent.height) as usize);
    assert!(ao.iter().all(|v| (0.0..=1.0).contains(v)), "accessibility outside [0, 1]");
    assert!(ao.iter().any(|&v| v < 0.9), "no occlusion anywhere in the atrium");

    for f in &frames {
        unsafe { device.destroy_fence(f.fence, None) };
        h.free_command_buffer(f.cmd);
    }
    module.destroy();
    lit.destroy(device);
    gbuffer.destroy(device);
    mesh.destroy(device);
    common::assert_clean(h);
}
