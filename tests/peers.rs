//! The peer methods of the evaluation: GPU against their CPU twins, and the behaviour their
//! papers describe.

mod common;

use glam::Vec3;
use mssao::frame::FrameConstants;
use mssao::harness::peers::{blizzard_reference, BlizzardSsao};
use mssao::harness::synthetic::{self as scene, named_scenes, Prim};

#[test]
fn blizzard_ssao_matches_its_reference_leaves_planes_open_and_darkens_corners() {
    let (w, h) = (80, 60);
    let camera_of = |eye, target| scene::camera(eye, target, w as f32 / h as f32, 0.1, 100.0);
    let scenes = named_scenes();
    let first = scene::raycast(&scenes[0].1, &camera_of(scenes[0].2, scenes[0].3), w, h, 1.0);
    let mut engine = common::engine(first);
    let settings = mssao::Settings::default();
    for (name, prims, eye, target) in scenes {
        let camera = camera_of(eye, target);
        engine.gbuffer = scene::raycast(&prims, &camera, w, h, 1.0);
        engine.upload().unwrap();
        let extent = ash::vk::Extent2D { width: w, height: h };
        let fc = FrameConstants::new(&settings, extent, 1, &engine.inputs(0, camera, None), false, 0).unwrap();
        let peer = BlizzardSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
        for samples in [8, 16] {
            peer.run(&engine.h, &fc, samples).unwrap();
            let gpu = peer.read_output(&engine.h).unwrap();
            let cpu = blizzard_reference(&fc, &engine.gbuffer, samples);
            assert!(gpu.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)), "{name}: out of range");
            // Each sample is a yes/no test at a projected texel: where GPU and CPU round a
            // projection or a depth comparison differently, one sample of one texel flips
            // (1/samples before the blur). So the bound is on the mean and on how many texels
            // differ at all, not on the worst texel.
            let diffs: Vec<f32> = gpu.iter().zip(&cpu).map(|(a, b)| (a - b).abs()).collect();
            let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
            let off = diffs.iter().filter(|&&d| d > 1e-3).count();
            eprintln!("{name}, {samples} samples: mean |gpu - cpu| {mean:.1e}, {off} of {} texels > 1e-3", diffs.len());
            assert!(mean < 1e-3 && off * 100 <= diffs.len(), "{name}: {off} texels differ, mean {mean}");
            let mean_ao = gpu.iter().sum::<f32>() / gpu.len() as f32;
            if name == "tilted plane" {
                // Point-sampled depth at the projected texel sits in front of a sample close to
                // a tilted plane by up to a texel's depth step: the method's known self-occlusion.
                eprintln!("  tilted plane self-occlusion: mean AO {mean_ao:.3}");
            }
            if name == "inner corner" {
                // Occlusion gathers along the corner line (about 0.2 there after the blur).
                let darkest = gpu.iter().cloned().fold(0.0f32, f32::max);
                eprintln!("  inner corner: mean AO {mean_ao:.3}, darkest {darkest:.3}");
                assert!(darkest > 0.15, "the corner should be occluded: darkest texel {darkest}");
            }
        }
        peer.destroy(&engine.h.device);
    }
    // A wall seen head-on has one depth everywhere: every sample flipped to its side lies in
    // front of it, so nothing is occluded, exactly.
    let camera = camera_of(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO);
    engine.gbuffer = scene::raycast(&[Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }], &camera, w, h, 1.0);
    engine.upload().unwrap();
    let fc = FrameConstants::new(
        &settings,
        ash::vk::Extent2D { width: w, height: h },
        1,
        &engine.inputs(0, camera, None),
        false,
        0,
    )
    .unwrap();
    let peer = BlizzardSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
    peer.run(&engine.h, &fc, 16).unwrap();
    let out = peer.read_output(&engine.h).unwrap();
    assert!(out.iter().all(|&v| v == 0.0), "a head-on wall is unoccluded");
    peer.destroy(&engine.h.device);
    common::assert_no_messages(engine.finish());
}
