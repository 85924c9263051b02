//! Each GPU pass against its CPU reference on synthetic G-buffers, under the validation gate,
//! for every input format the module takes and for normals reconstructed from depth.

mod common;

use ash::vk;
use mssao::frame::FrameSequence;
use mssao::harness::synthetic::{self as scene, named_scenes};
use mssao::harness::TestEngine;
use mssao::reference::{self, decode_normal, CpuFrame};
use mssao::{CoarseGrid, OutputValue, Settings};

const W: u32 = 77; // odd sizes: every level rounds up
const H: u32 = 53;

fn settings() -> Settings {
    let mut s = Settings::default();
    s.temporal_weight = None;
    s.output = OutputValue::Occlusion;
    s
}

fn with_samples(finest_samples: u32) -> Settings {
    let mut s = settings();
    s.finest_samples = finest_samples;
    s
}

/// Largest |a - b| and where.
fn max_diff(a: impl IntoIterator<Item = f32>, b: impl IntoIterator<Item = f32>) -> (f32, usize) {
    a.into_iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .enumerate()
        .fold((0.0, 0), |m, (i, d)| if d > m.0 { (d, i) } else { m })
}

/// Runs one frame of every named scene and compares chain, levels and output with the CPU.
fn compare_all_passes(depth_format: vk::Format, normal_format: vk::Format, normals_given: bool, settings: Settings) {
    let label = format!(
        "{depth_format:?}/{normal_format:?}{}, {} finest samples",
        if normals_given { "" } else { " (from depth)" },
        settings.finest_samples
    );
    let camera_of = |eye, target| scene::camera(eye, target, W as f32 / H as f32, 0.1, 100.0);
    let scenes = named_scenes();
    let first = scene::raycast(&scenes[0].1, &camera_of(scenes[0].2, scenes[0].3), W, H, 1.0);
    let mut engine = TestEngine::with_formats(common::harness(), first, depth_format, normal_format).unwrap();
    engine.normals_given = normals_given;
    for (name, prims, eye, target) in scenes {
        let camera = camera_of(eye, target);
        engine.gbuffer = scene::raycast(&prims, &camera, W, H, 1.0);
        engine.upload().unwrap();
        let mut module = engine.module(settings).unwrap();
        let levels = module.levels().count;
        engine.frame(&mut module, 0, camera, None).unwrap();

        let inputs = engine.inputs(0, camera, None);
        let fc = CpuFrame::new(&settings, module.extent(), &inputs, FrameSequence::FIRST).unwrap();
        let cpu = reference::run_frame(&fc, &engine.gbuffer, levels, &[]);
        if name.contains("open sky") {
            // The coarse passes' sky path is exercised by whole workgroups: level 1 has a
            // 16x16 tile (four of their 8x8 workgroups) of sky only.
            let level1 = &cpu.chain[0];
            let sky_tile = |(tx, ty): (u32, u32)| {
                (ty * 16..((ty + 1) * 16).min(level1.height)).all(|y| {
                    (tx * 16..((tx + 1) * 16).min(level1.width))
                        .all(|x| level1.depth[(y * level1.width + x) as usize] == 0.0)
                })
            };
            let tiles =
                (0..level1.height.div_ceil(16)).flat_map(|ty| (0..level1.width.div_ceil(16)).map(move |tx| (tx, ty)));
            assert!(tiles.filter(|&t| sky_tile(t)).count() > 0, "{name}: no tile of sky at level 1");
        }

        for level in 1..levels as usize {
            let gpu = engine.read_chain(&module, level).unwrap();
            let want = &cpu.chain[level - 1];
            assert_eq!((gpu.width, gpu.height), (want.width, want.height), "{label} {name}: level {level} extent");
            let mut depth_mismatch = 0;
            for i in 0..gpu.depth.len() {
                let (a, b) = (gpu.depth[i], want.depth[i]);
                if (a - b).abs() > 1e-5 * b.max(1.0) {
                    depth_mismatch += 1;
                } else if b != 0.0 {
                    let dot = decode_normal(gpu.normal[i]).dot(decode_normal(want.normal[i]));
                    assert!(dot > 0.9999, "{label} {name}: level {level} texel {i}: normals differ (dot {dot})");
                }
            }
            assert_eq!(depth_mismatch, 0, "{label} {name}: level {level}: {depth_mismatch} depths differ");

            let gpu_ao = engine.read_level_ao(&module, level).unwrap();
            let want_ao = &cpu.level_ao[level - 1];
            for c in 0..2 {
                let (d, i) = max_diff(gpu_ao.iter().map(|v| v[c]), want_ao.iter().map(|v| v[c]));
                assert!(
                    d <= 1e-3,
                    "{label} {name}: level {level} channel {c}: max diff {d} at texel {i}: gpu {:?} cpu {:?}",
                    gpu_ao[i],
                    want_ao[i]
                );
            }
            let (d, i) = max_diff(gpu_ao.iter().map(|v| v[2]), want_ao.iter().map(|v| v[2]));
            assert!(d <= 1e-3 * want_ao[i][2].max(1.0), "{label} {name}: level {level} count: diff {d} at {i}");
        }
        let out = engine.read_output(&module).unwrap();
        let (d, i) = max_diff(out.iter().copied(), cpu.output.iter().copied());
        assert!(
            d <= 1e-3,
            "{label} {name}: output max diff {d} at ({}, {}): gpu {} cpu {}",
            i as u32 % W,
            i as u32 / W,
            out[i],
            cpu.output[i]
        );
        let mean = out.iter().sum::<f32>() / out.len() as f32;
        eprintln!("{label} {name}: {levels} levels, mean AO {mean:.4}, max |gpu - cpu| {d:.2e}");
        module.destroy();
    }
    common::assert_no_messages(engine.finish());
}

#[test]
fn every_pass_matches_the_cpu_reference() {
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, settings());
}

#[test]
fn zero_eight_and_thirty_two_finest_samples_match_the_cpu_reference() {
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, with_samples(0));
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, with_samples(8));
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, with_samples(32));
}

#[test]
fn interleaved_coarse_sampling_matches_the_cpu_reference_for_both_estimators() {
    let interleaved = {
        let mut s = settings();
        s.interleave = true;
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, interleaved);
    let horizon = {
        let mut s = interleaved;
        s.estimator = mssao::Estimator::Horizon;
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, horizon);
}

/// The checkerboard grid's walk (its even offsets, the origin left out) against the CPU
/// reference: both estimators, whole and interleaved, at `r_max` 8 (its largest offsets).
#[test]
fn the_checkerboard_grid_matches_the_cpu_reference() {
    for estimator in [mssao::Estimator::Published, mssao::Estimator::Horizon] {
        for interleave in [false, true] {
            let mut s = settings();
            (s.grid, s.r_max, s.estimator, s.interleave) = (CoarseGrid::Checkerboard, 8.0, estimator, interleave);
            compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, s);
        }
    }
}

/// What the 3x3 blur reassembles: the four parities of a 2x2 block take disjoint quarters of
/// the grid whose union is the whole grid, for every `r_max`.
#[test]
fn the_interleaved_parities_partition_the_grid() {
    let camera = scene::camera(glam::Vec3::new(0.0, 1.0, 3.0), glam::Vec3::ZERO, 1.0, 0.1, 100.0);
    for r_max in [1.0, 2.5, 3.0, 5.0, 8.0] {
        let full = {
            let mut s = settings();
            s.r_max = r_max;
            s
        };
        // The odd offsets -largest..=largest, largest the largest odd integer not above r_max.
        let largest = (r_max as usize - 1) | 1;
        let per_axis = largest + 1;
        let fc = scene::cpu_frame(&full, camera, W, H, false).unwrap();
        let mut whole = reference::grid_offsets(&fc, [0, 0]);
        assert_eq!(whole.len(), per_axis * per_axis, "r_max {r_max}: the whole grid");
        let fc = scene::cpu_frame(
            &{
                let mut s = full;
                s.interleave = true;
                s
            },
            camera,
            W,
            H,
            false,
        )
        .unwrap();
        // Dealt out in turn per axis: parity 0 takes the first, third, ... offset.
        let share = |parity: i32| if parity == 0 { per_axis.div_ceil(2) } else { per_axis / 2 };
        let mut dealt: Vec<[i32; 2]> = Vec::new();
        for parity in [[0, 0], [1, 0], [0, 1], [1, 1]] {
            let quarter = reference::grid_offsets(&fc, parity);
            assert_eq!(quarter.len(), share(parity[0]) * share(parity[1]), "r_max {r_max} parity {parity:?}");
            dealt.extend(quarter);
        }
        whole.sort();
        dealt.sort();
        assert_eq!(dealt, whole, "r_max {r_max}: the parities' offsets are not a partition of the grid");
        // The checkerboard: every offset within r_max whose coordinates are both odd or both
        // even, but the origin; its parities too partition it.
        let checkerboard = |interleave: bool| {
            let mut s = full;
            (s.grid, s.interleave) = (CoarseGrid::Checkerboard, interleave);
            scene::cpu_frame(&s, camera, W, H, false).unwrap()
        };
        let reach = r_max as i32;
        let square = (-reach..=reach).flat_map(|y| (-reach..=reach).map(move |x| [x, y]));
        let mut expected: Vec<[i32; 2]> = square.filter(|&[x, y]| (x - y) % 2 == 0 && [x, y] != [0, 0]).collect();
        let mut whole = reference::grid_offsets(&checkerboard(false), [0, 0]);
        let fc = checkerboard(true);
        let quarters = [[0, 0], [1, 0], [0, 1], [1, 1]].map(|parity| reference::grid_offsets(&fc, parity));
        let mut dealt = quarters.concat();
        for quarter in &quarters {
            // A quarter of each class, give or take a row and a column.
            let quarter_of_whole = whole.len() as f32 / 4.0;
            assert!((quarter.len() as f32 - quarter_of_whole).abs() <= 2.0 * per_axis as f32 + 2.0, "r_max {r_max}");
        }
        for offsets in [&mut expected, &mut whole, &mut dealt] {
            offsets.sort();
        }
        assert_eq!(whole, expected, "r_max {r_max}: the whole checkerboard");
        assert_eq!(dealt, expected, "r_max {r_max}: the checkerboard's parities' offsets are not a partition of it");
    }
}

#[test]
fn fractional_bilateral_exponents_match_the_cpu_reference() {
    let fractional = {
        let mut s = settings();
        s.depth_exponent = 15.5;
        s.normal_exponent = 7.25;
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, fractional);
}

/// The bilateral weight's two forms, independently of the reference: integer exponents take
/// products, others exp2 and log2; exponents 1e-3 apart give the same output on the GPU (a
/// wrong power in the products, shared by the twin, would not).
#[test]
fn integer_and_fractional_bilateral_exponents_agree() {
    let camera =
        scene::camera(glam::Vec3::new(1.0, 2.5, 5.0), glam::Vec3::new(0.0, 0.5, 0.0), W as f32 / H as f32, 0.1, 100.0);
    let prims = named_scenes().remove(4).1; // height field with sky
    let mut engine = common::engine(scene::raycast(&prims, &camera, W, H, 1.0));
    let mut outputs = Vec::new();
    for (depth_exponent, normal_exponent) in [(16.0, 8.0), (16.001, 8.001), (3.0, 5.0), (3.001, 4.999)] {
        let mut module = engine
            .module({
                let mut s = settings();
                s.depth_exponent = depth_exponent;
                s.normal_exponent = normal_exponent;
                s
            })
            .unwrap();
        engine.frame(&mut module, 0, camera, None).unwrap();
        outputs.push(engine.read_output(&module).unwrap());
        module.destroy();
    }
    for (pair, exponents) in outputs.chunks(2).zip(["16, 8", "3, 5"]) {
        let (d, i) = max_diff(pair[0].iter().copied(), pair[1].iter().copied());
        assert!(d <= 1e-3, "t_z, t_n = {exponents}: products and exp2/log2 differ by {d} at texel {i}");
    }
    let (d, _) = max_diff(outputs[0].iter().copied(), outputs[2].iter().copied());
    assert!(d > 1e-2, "the exponents do not change the output ({d})");
    common::assert_no_messages(engine.finish());
}

#[test]
fn the_horizon_estimator_matches_the_cpu_reference_with_given_and_reconstructed_normals() {
    let horizon = {
        let mut s = settings();
        s.estimator = mssao::Estimator::Horizon;
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, horizon);
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, false, horizon);
    // The finest lines: 4 of 2 steps, 16 of 8 (the most), and 18 samples as 4 lines of 4 steps.
    for finest_samples in [8, 128, 18] {
        compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, {
            let mut s = horizon;
            s.finest_samples = finest_samples;
            s
        });
    }
    // Inner discs of one and of twelve offsets, and the rows' disc bounds at other radii.
    for r_max in [3.0, 8.0] {
        compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, {
            let mut s = horizon;
            s.r_max = r_max;
            s
        });
    }
    // No finest samples: level 1's inner band takes the whole finest disc (the finest pass's
    // share is 0).
    let no_finest = {
        let mut s = horizon;
        s.finest_samples = 0;
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, no_finest);
    // High: 4 lines take the place of 4 of the checkerboard band's 8 offsets at the cap; and
    // on an interleaved odd grid at `r_max` 8 (High until 2026-12-20), whose level 1 walks its
    // inner disc whole.
    let high = {
        let mut s = Settings::preset(mssao::Preset::High, horizon.radius);
        (s.temporal_weight, s.output) = (None, OutputValue::Occlusion);
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, high);
    let interleaved = {
        let mut s = high;
        (s.grid, s.r_max, s.interleave) = (CoarseGrid::Odd, 8.0, true);
        s
    };
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, true, interleaved);
}

#[test]
fn normals_reconstructed_from_depth_match_the_cpu_reference() {
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R16G16B16A16_SFLOAT, false, settings());
}

#[test]
fn every_input_format_matches_the_cpu_reference() {
    compare_all_passes(vk::Format::D16_UNORM, vk::Format::R8G8B8A8_UNORM, true, settings());
    compare_all_passes(vk::Format::X8_D24_UNORM_PACK32, vk::Format::A2B10G10R10_UNORM_PACK32, true, settings());
    compare_all_passes(vk::Format::D32_SFLOAT, vk::Format::R8G8B8A8_SNORM, true, settings());
}

/// The horizon estimator's finest lines: every count of them the pass takes from the table is
/// evenly spaced over the turn (and up to 8 of them none lies along a row, a column or a
/// diagonal, where texel rounding would repeat samples), and every sample count splits into
/// the most lines that leave each line at least half as many steps as there are lines.
#[test]
fn the_finest_lines_are_evenly_spaced_and_grow_with_their_steps() {
    let table = reference::line_directions();
    assert_eq!(table.len(), 16);
    for lines in [1usize, 2, 4, 8, 16] {
        let taken: Vec<glam::Vec2> = (0..lines).map(|i| table[i * (table.len() / lines)]).collect();
        for (i, d) in taken.iter().enumerate() {
            assert!((d.length() - 1.0).abs() < 1e-6, "{lines} lines: direction {i} is not a unit vector");
            let next = taken[(i + 1) % lines];
            let turn = d.perp_dot(next).atan2(d.dot(next)).rem_euclid(std::f32::consts::TAU);
            let even = std::f32::consts::TAU / lines as f32;
            assert!((turn - even).abs() < 1e-5 || lines == 1, "{lines} lines: {turn} between {i} and the next");
            let along_grid = d.x.abs() < 1e-6 || d.y.abs() < 1e-6 || (d.x.abs() - d.y.abs()).abs() < 1e-6;
            assert!(lines == 16 || !along_grid, "{lines} lines: direction {i} {d} lies along the grid");
        }
    }
    let settings = |finest_samples| {
        let mut s = mssao::Settings::default();
        (s.estimator, s.finest_samples) = (mssao::Estimator::Horizon, finest_samples);
        s
    };
    let lines_and_steps = |samples| {
        let variant = mssao::passes::ShaderVariant::new(&settings(samples), None);
        (variant.finest_directions(), variant.finest_steps())
    };
    for samples in 0..=128u32 {
        let (lines, steps) = lines_and_steps(samples);
        assert!([1, 2, 4, 8, 16].contains(&lines), "{samples} samples: {lines} lines");
        // Whole lines of equal steps, leaving fewer samples unused than there are lines.
        assert!(lines * steps <= samples && samples - lines * steps < lines, "{samples}: {lines} x {steps}");
        assert!(samples < 2 || 2 * steps >= lines, "{samples} samples: {lines} lines of {steps} steps");
        // The most such lines: twice as many would leave each fewer than half as many steps.
        let more = 2 * lines;
        assert!(lines == 16 || 2 * (samples / more) < more, "{samples} samples: {more} lines would do");
    }
    for (samples, want) in [(4, (2, 2)), (16, (4, 4)), (64, (8, 8)), (128, (16, 8))] {
        assert_eq!(lines_and_steps(samples), want, "{samples} samples");
    }
}

/// The Poisson table from first principles, not against the reference (which parses the same
/// table): every point inside the unit disk, and every prefix the shader may take (1 to 32
/// samples) spread like a Poisson disk of that many points. For n points in the unit disk the
/// densest packing has spacing sqrt(2 pi / (sqrt 3 n)) and the thinnest covering a radius of
/// sqrt(2 pi / (3 sqrt 3 n)); a Poisson disk reaches at least half that spacing and covers
/// within twice that radius.
#[test]
fn the_poisson_table_is_in_the_unit_disk_and_every_prefix_is_well_spread() {
    let disk = reference::poisson_disk();
    assert_eq!(disk.len(), 32);
    assert!(disk.iter().all(|p| p.length() <= 1.0), "a point outside the unit disk");
    let probes: Vec<glam::Vec2> = (0..64 * 64)
        .map(|i| glam::Vec2::new((i % 64) as f32 / 31.5 - 1.0, (i / 64) as f32 / 31.5 - 1.0))
        .filter(|p| p.length() <= 1.0)
        .collect();
    for n in [4usize, 8, 16, 32] {
        let prefix = &disk[..n];
        let packing = (2.0 * std::f32::consts::PI / (3f32.sqrt() * n as f32)).sqrt();
        let covering = (2.0 * std::f32::consts::PI / (3.0 * 3f32.sqrt() * n as f32)).sqrt();
        let spacing = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .map(|(i, j)| prefix[i].distance(prefix[j]))
            .fold(f32::MAX, f32::min);
        let gap =
            probes.iter().map(|q| prefix.iter().map(|p| p.distance(*q)).fold(f32::MAX, f32::min)).fold(0.0, f32::max);
        println!(
            "{n} points: spacing {spacing:.3} (packing {packing:.3}), largest gap {gap:.3} (covering {covering:.3})"
        );
        assert!(spacing >= 0.5 * packing, "{n} points: spacing {spacing} < half the packing's {packing}");
        assert!(gap <= 2.0 * covering, "{n} points: a gap of {gap} > twice the covering radius {covering}");
    }
}
