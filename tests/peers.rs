//! The peer methods of the evaluation: GPU against their CPU twins, and the behaviour their
//! papers describe.

mod common;

use glam::Vec3;
use mssao::frame::{FrameConstants, FrameSequence};
use mssao::harness::peers::{peer_reference, sao_tap_statistics, Peer, PeerSsao};
use mssao::harness::synthetic::{self as scene, named_scenes, Prim};
use mssao::harness::TestEngine;
use mssao::Estimator;
use mssao::{Camera, Error};

const PEERS: [Peer; 5] = [
    Peer::Blizzard { samples: 8 },
    Peer::Blizzard { samples: 16 },
    Peer::Hbao { directions: 4, steps: 4 },
    Peer::Hbao { directions: 8, steps: 6 },
    Peer::Gtao { slices: 3, steps: 3 },
];
const SIZE: (u32, u32) = (80, 60);

fn camera_of(eye: Vec3, target: Vec3) -> Camera {
    scene::camera(eye, target, SIZE.0 as f32 / SIZE.1 as f32, 0.1, 100.0)
}

/// Uploads the scene seen from `camera` and returns the frame constants of the default settings.
fn show(engine: &mut TestEngine, prims: &[Prim], camera: Camera) -> FrameConstants {
    engine.gbuffer = scene::raycast(prims, &camera, SIZE.0, SIZE.1, 1.0);
    engine.upload().unwrap();
    let extent = ash::vk::Extent2D { width: SIZE.0, height: SIZE.1 };
    FrameConstants::new(&mssao::Settings::default(), extent, &engine.inputs(0, camera, None), FrameSequence::FIRST)
        .unwrap()
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len() as f32
}

/// Budgets out of range are refused with `Error::InvalidSetting` by the GPU runner and the CPU
/// twin alike.
fn assert_budgets_refused(peers: &PeerSsao, engine: &TestEngine, fc: &FrameConstants, bad: &[Peer]) {
    for &peer in bad {
        assert!(matches!(peers.run(&engine.h, fc, peer), Err(Error::InvalidSetting { .. })), "{peer:?}");
        assert!(matches!(peer_reference(fc, &engine.gbuffer, peer), Err(Error::InvalidSetting { .. })), "{peer:?}");
    }
}

#[test]
fn every_peer_matches_its_cpu_twin_and_behaves_as_its_paper_says() {
    let scenes = named_scenes();
    let first = scene::raycast(&scenes[0].1, &camera_of(scenes[0].2, scenes[0].3), SIZE.0, SIZE.1, 1.0);
    let mut engine = common::engine(first);
    let peers = PeerSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
    for (name, prims, eye, target) in scenes {
        let fc = show(&mut engine, &prims, camera_of(eye, target));
        for peer in PEERS {
            peers.run(&engine.h, &fc, peer).unwrap();
            let gpu = peers.read_output(&engine.h).unwrap();
            let cpu = peer_reference(&fc, &engine.gbuffer, peer).unwrap();
            let label = format!("{name}, {} {}", peer.name(), peer.config());
            assert_matches_twin(&label, &gpu, &cpu);
            let (mean_ao, darkest) = (mean(&gpu), gpu.iter().cloned().fold(0.0f32, f32::max));
            eprintln!("  mean AO {mean_ao:.3}, darkest {darkest:.3}");
            match (name, peer) {
                // Point-sampled depth sits in front of samples near a tilted plane by up to a
                // texel's depth step: Blizzard's known self-occlusion, which the horizon
                // methods mostly avoid: HBAO's samples lie on the plane but, snapped to texel
                // centres, off the direction's line, which its 10-degree angle bias mostly hides;
                // GTAO integrates from the plane's own horizon.
                ("tilted plane", Peer::Hbao { .. } | Peer::Gtao { .. }) => {
                    assert!(mean_ao < 0.02, "{label}: an open plane is occluded ({mean_ao})")
                }
                // Occlusion gathers along the corner line.
                ("inner corner", _) => assert!(darkest > 0.15, "{label}: the corner is open ({darkest})"),
                _ => {}
            }
        }
    }
    // A wall seen head-on has one depth everywhere: nothing rises above HBAO's horizon and no
    // Blizzard sample lies behind it. GTAO measures horizons from the view vector, which is
    // not the normal away from the centre: its samples, snapped to texel centres as XeGTAO
    // snaps them, leave the slice and catch a little of the plane (the same as on the tilted
    // plane).
    let fc =
        show(&mut engine, &[Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }], camera_of(4.0 * Vec3::Z, Vec3::ZERO));
    for peer in PEERS {
        peers.run(&engine.h, &fc, peer).unwrap();
        let out = peers.read_output(&engine.h).unwrap();
        match peer {
            Peer::Gtao { .. } => assert!(mean(&out) < 0.02, "GTAO on a head-on wall: mean {}", mean(&out)),
            _ => assert!(out.iter().all(|&v| v == 0.0), "{} on a head-on wall", peer.name()),
        }
    }
    peers.destroy(&engine.h.device);
    common::assert_no_messages(engine.finish());
}

#[test]
fn peer_budgets_out_of_range_are_refused() {
    let g = scene::raycast(&[], &camera_of(Vec3::Z, Vec3::ZERO), 4, 4, 1.0);
    let engine = common::engine(g);
    let peers = PeerSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
    let fc = FrameConstants::new(
        &mssao::Settings::default(),
        ash::vk::Extent2D { width: 4, height: 4 },
        &engine.inputs(0, camera_of(Vec3::Z, Vec3::ZERO), None),
        FrameSequence::FIRST,
    )
    .unwrap();
    let bad =
        [Peer::Blizzard { samples: 17 }, Peer::Hbao { directions: 0, steps: 4 }, Peer::Gtao { slices: 2, steps: 33 }];
    assert_budgets_refused(&peers, &engine, &fc, &bad);
    peers.destroy(&engine.h.device);
    common::assert_no_messages(engine.finish());
}

/// The inside of a sphere of radius R is concave everywhere and its AO has a closed form: a ray
/// at angle theta from the normal meets the sphere after t = 2 R cos(theta), so with
/// rho(t) = 1 - t^2/d_max^2 the cosine-weighted integral (1/pi) int rho(t) cos dw is
/// 2 int_0^c0 (1 - 4 R^2 c^2 / d_max^2) c dc with c0 = d_max / 2R, that is d_max^2 / (8 R^2)
/// for 2R > d_max (a Monte Carlo integration of the definition agrees to 1%). The published
/// estimator (the mean of rho cos over screen-space neighbours) counts every neighbour of a
/// gently curved surface at its full cosine, however little of the hemisphere it hides (3x to
/// 13x the closed form); the horizon estimator counts each by how far it raises its octant's
/// horizon (measured 18-24% low: the max of rho u in each level's ring takes the falloff at
/// the ring's outer part); the horizon methods integrate the hidden solid angle but their
/// falloff and bias lose the gentle rise.
/// Measured on the CPU references against the closed form, at the centre of the image.
#[test]
fn on_a_concave_sphere_interior_the_horizon_estimator_meets_the_closed_form() {
    let (w, h) = (96, 96);
    for radius_over_dmax in [1.5f32, 3.0, 6.0] {
        let camera = scene::camera(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -1.0), 1.0, 0.01, 100.0);
        let g = scene::raycast(&[Prim::Sphere { center: Vec3::ZERO, radius: radius_over_dmax }], &camera, w, h, 1.0);
        let settings = |estimator| {
            let mut s = mssao::Settings::default();
            s.radius = 1.0;
            s.estimator = estimator;
            s.output = mssao::OutputValue::Occlusion;
            s.temporal_weight = None;
            s
        };
        let closed_form = 1.0 / (8.0 * radius_over_dmax * radius_over_dmax);
        // The centre of the image, away from where the border cuts the samples short.
        let centre_mean = |ao: &[f32]| {
            let texels: Vec<f32> =
                (24..72).flat_map(|y| (24..72).map(move |x| (y, x))).map(|(y, x)| ao[y * w as usize + x]).collect();
            mean(&texels)
        };
        let mut measured = Vec::new();
        for (name, estimator) in [("published", Estimator::Published), ("horizon", Estimator::Horizon)] {
            for levels in [1, 5] {
                let fc = scene::cpu_frame(&settings(estimator), camera, w, h, false).unwrap();
                let ao = mssao::reference::run_frame(&fc, &g, levels, &[]).output;
                measured.push((format!("MSSAO {name}, {levels} level(s)"), centre_mean(&ao)));
            }
        }
        let fc = scene::cpu_frame(&settings(Estimator::Published), camera, w, h, false).unwrap();
        for peer in [Peer::Hbao { directions: 8, steps: 6 }, Peer::Gtao { slices: 3, steps: 3 }] {
            measured.push((peer.name().to_string(), centre_mean(&peer_reference(&fc.constants, &g, peer).unwrap())));
        }
        eprintln!("R = {radius_over_dmax} d_max: closed form {closed_form:.4}, {measured:?}");
        let value = |name: &str| measured.iter().find(|(n, _)| n == name).unwrap().1;
        let horizon = value("MSSAO horizon, 5 level(s)");
        assert!(
            (horizon - closed_form).abs() <= 0.3 * closed_form,
            "R = {radius_over_dmax}: horizon {horizon} not within 30% of {closed_form}"
        );
        assert!(value("MSSAO published, 5 level(s)") > 1.5 * closed_form, "R = {radius_over_dmax}: {measured:?}");
        for peer in ["HBAO", "GTAO"] {
            assert!(value(peer) < closed_form, "R = {radius_over_dmax}: {measured:?}");
        }
    }
}

/// VAO and SAO at each of their evaluation budgets.
const VOLUME_AND_SCALABLE: [Peer; 4] =
    [Peer::Vao { pairs: 4 }, Peer::Vao { pairs: 16 }, Peer::Sao { taps: 9 }, Peer::Sao { taps: 39 }];

/// A peer's GPU output against its CPU twin. Each sample lands on a texel chosen by floor() of
/// a projected or rotated offset: where GPU and CPU round one differently (their sin, cos and
/// divisions differ in the last bits), that sample of that texel changes. So the bound is on
/// the mean and on how many texels differ at all, not on the worst texel; a mismatch in a
/// tap's placement, its level, the arithmetic or the blur shows up as either.
fn assert_matches_twin(label: &str, gpu: &[f32], cpu: &[f32]) {
    assert!(gpu.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)), "{label}: out of range");
    let diffs: Vec<f32> = gpu.iter().zip(cpu).map(|(a, b)| (a - b).abs()).collect();
    let off = diffs.iter().filter(|&&d| d > 1e-3).count();
    eprintln!("{label}: mean |gpu - cpu| {:.1e}, {off} of {} texels > 1e-3", mean(&diffs), diffs.len());
    assert!(mean(&diffs) < 1e-3 && off * 100 <= diffs.len(), "{label}: {off} texels differ");
}

/// VAO and SAO on the GPU against their CPU twins on every synthetic scene, corners darker
/// than open ground (catches a sign error in the chord's inside length or in SAO's v.n, which
/// would leave the corner open), and their budgets checked.
#[test]
fn vao_and_sao_match_their_cpu_twins_and_darken_corners() {
    let scenes = named_scenes();
    let first = scene::raycast(&scenes[0].1, &camera_of(scenes[0].2, scenes[0].3), SIZE.0, SIZE.1, 1.0);
    let mut engine = common::engine(first);
    let peers = PeerSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
    for (name, prims, eye, target) in scenes {
        let fc = show(&mut engine, &prims, camera_of(eye, target));
        for peer in VOLUME_AND_SCALABLE {
            peers.run(&engine.h, &fc, peer).unwrap();
            let gpu = peers.read_output(&engine.h).unwrap();
            let label = format!("{name}, {} {}", peer.name(), peer.config());
            assert_matches_twin(&label, &gpu, &peer_reference(&fc, &engine.gbuffer, peer).unwrap());
            let darkest = gpu.iter().cloned().fold(0.0f32, f32::max);
            eprintln!("  mean AO {:.3}, darkest {darkest:.3}", mean(&gpu));
            if name == "inner corner" {
                assert!(darkest > 0.15, "{label}: the corner is open ({darkest})");
            }
        }
    }
    let fc = show(&mut engine, &[], camera_of(Vec3::Z, Vec3::ZERO));
    let bad = [Peer::Vao { pairs: 0 }, Peer::Vao { pairs: 33 }, Peer::Sao { taps: 0 }, Peer::Sao { taps: 99 }];
    assert_budgets_refused(&peers, &engine, &fc, &bad);
    peers.destroy(&engine.h.device);
    common::assert_no_messages(engine.finish());
}

/// VAO's claim: a locally flat surface fills exactly half of the sphere around its points, so
/// an open plane is unoccluded. Head-on, every chord is cut exactly at its middle: the output
/// is exactly 0 on GPU and CPU (catches chords centred anywhere but on the surface, a pair
/// whose texels are not opposite, or a missing "- 1" after doubling the fraction). Tilted, the
/// plane's depth along the pair's two rays deviates by +l and -l to first order and the
/// second-order rest only empties the sphere: still open (catches unpaired samples, which
/// give a tilted plane AO on half its texels).
#[test]
fn vao_sees_a_flat_open_plane_exactly_half_inside() {
    let plane = |normal: Vec3| [Prim::Plane { point: Vec3::ZERO, normal }];
    let head_on = plane(Vec3::Z);
    let mut engine =
        common::engine(scene::raycast(&head_on, &camera_of(4.0 * Vec3::Z, Vec3::ZERO), SIZE.0, SIZE.1, 1.0));
    let peers = PeerSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
    for pairs in [1, 4, 16, 32] {
        let peer = Peer::Vao { pairs };
        let fc = show(&mut engine, &head_on, camera_of(4.0 * Vec3::Z, Vec3::ZERO));
        peers.run(&engine.h, &fc, peer).unwrap();
        let gpu = peers.read_output(&engine.h).unwrap();
        assert!(gpu.iter().all(|&v| v == 0.0), "{pairs} pairs, head-on: GPU mean {}", mean(&gpu));
        let cpu = peer_reference(&fc, &engine.gbuffer, peer).unwrap();
        assert!(cpu.iter().all(|&v| v == 0.0), "{pairs} pairs, head-on: CPU mean {}", mean(&cpu));
        let tilted = plane(Vec3::new(0.3, 1.0, 0.2).normalize());
        let fc = show(&mut engine, &tilted, camera_of(Vec3::new(0.0, 3.0, 6.0), Vec3::ZERO));
        peers.run(&engine.h, &fc, peer).unwrap();
        let gpu = peers.read_output(&engine.h).unwrap();
        let cpu = peer_reference(&fc, &engine.gbuffer, peer).unwrap();
        eprintln!("{pairs} pairs, tilted plane: mean AO GPU {:.2e}, CPU {:.2e}", mean(&gpu), mean(&cpu));
        assert!(mean(&gpu) < 1e-3 && mean(&cpu) < 1e-3, "{pairs} pairs: a tilted open plane is occluded");
    }
    peers.destroy(&engine.h.device);
    common::assert_no_messages(engine.finish());
}

/// SAO's claim: reading coarser levels of its depth chain farther out keeps the cost per pixel
/// flat as the radius grows. At radius x1, x4 and x16 on the height field the CPU twin's taps
/// per pixel stay exactly the budget while the mean level they read rises (catches a level
/// choice that stays at 0, or a tap count that grows with the radius); GPU and CPU agree at
/// every radius (catches the shader reading another level than the twin, since the levels
/// hold different depths). GPU times are printed, not asserted (this VM's times drift).
#[test]
fn sao_keeps_its_taps_per_pixel_flat_and_reads_coarser_levels_as_the_radius_grows() {
    let (name, prims, eye, target) = named_scenes().into_iter().find(|s| s.0.contains("height field")).unwrap();
    let camera = camera_of(eye, target);
    let mut engine = common::engine(scene::raycast(&prims, &camera, SIZE.0, SIZE.1, 1.0));
    engine.upload().unwrap();
    let peers = PeerSsao::new(&engine.h, &engine.depth, &engine.normal).unwrap();
    let peer = Peer::Sao { taps: 17 };
    let extent = ash::vk::Extent2D { width: SIZE.0, height: SIZE.1 };
    let mut previous_level = -1.0;
    for scale in [1.0f32, 4.0, 16.0] {
        let settings = {
            let mut s = mssao::Settings::default();
            s.radius = scale;
            s
        };
        let fc = FrameConstants::new(&settings, extent, &engine.inputs(0, camera, None), FrameSequence::FIRST).unwrap();
        let stats = sao_tap_statistics(&fc, &engine.gbuffer, peer).unwrap();
        let times = (0..3).map(|_| peers.run(&engine.h, &fc, peer).unwrap().raw).fold(f64::INFINITY, f64::min);
        let label = format!("{name}, radius x{scale}");
        eprintln!("{label}: {stats:?}, raw pass (chain included) {times:.2} ms");
        assert_eq!(stats.taps_per_pixel, 17.0, "{label}");
        assert!(stats.mean_level > previous_level, "{label}: mean level {} after {previous_level}", stats.mean_level);
        previous_level = stats.mean_level;
        let gpu = peers.read_output(&engine.h).unwrap();
        assert_matches_twin(&label, &gpu, &peer_reference(&fc, &engine.gbuffer, peer).unwrap());
    }
    assert!(previous_level > 1.0, "at x16 the taps should mostly read coarse levels ({previous_level})");
    peers.destroy(&engine.h.device);
    common::assert_no_messages(engine.finish());
}
