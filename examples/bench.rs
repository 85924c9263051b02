//! Times every pass of the module on the current device, with the floor pass in the same run,
//! over cases that differ in what they require: the closed courtyard (every texel a surface, the
//! radius reaching far), the courtyard without its walls (about half the image sky), the
//! courtyard seen from four times as far (most texels need one or two levels), that with a
//! quarter and a twentieth of the radius (the coarse levels no texel reaches are not
//! dispatched), and the courtyard at a quarter and four times the radius. Each case also counts, on the CPU
//! reference, the AO samples that fall within each texel's radius at every level (the work the
//! scene requires) beside the samples the passes' loops walk (the work done).
//!
//! `cargo run --release --example bench -- --json bench.json`

use clap::Parser;
use glam::Vec3;
use mssao::harness::floor::FloorPass;
use mssao::harness::{synthetic, Harness, HarnessOptions, TestEngine};
use mssao::reference::{self, CpuFrame, GBuffer};
use mssao::{CoarseGrid, Estimator, HistoryTaps, Preset, Settings};
use serde_json::json;
use std::collections::BTreeMap;
use std::process::ExitCode;

#[path = "common/cli.rs"]
mod cli;

#[derive(Parser)]
struct Args {
    /// Write the results here as JSON.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    /// Frames timed per size (at least 1, after 3 warm-up frames); the median is reported.
    #[arg(long, default_value_t = 25)]
    frames: usize,
    /// Sizes, WxH (or N for N x N), comma separated; each side 1 to 16384.
    #[arg(long, default_value = "1024x1024,1920x1080", value_delimiter = ',')]
    sizes: Vec<String>,
    /// low, medium, high, ultra, or published (the defaults: the paper's parameters).
    #[arg(long, default_value = "medium")]
    preset: String,
    /// published or horizon (`Settings::estimator`) instead of the preset's.
    #[arg(long)]
    estimator: Option<String>,
    /// Turn the temporal filter off.
    #[arg(long)]
    no_temporal: bool,
    /// The temporal filter's history taps: bilinear (depth-aware, the default) or nearest
    /// (`Settings::history_taps`).
    #[arg(long, default_value = "bilinear")]
    history_taps: String,
    /// The coarse grid instead of the preset's: odd or checkerboard (`Settings::grid`).
    #[arg(long)]
    grid: Option<String>,
    /// Interleaved sampling at the coarse levels (`Settings::interleave`).
    #[arg(long)]
    interleave: bool,
    /// Turn the coarse levels' 3x3 bilateral blur off (`Settings::blur`).
    #[arg(long)]
    no_blur: bool,
    /// Finest samples instead of the preset's (0 to 32).
    #[arg(long)]
    finest_samples: Option<u32>,
    /// Cases, comma separated: courtyard, half-sky, far, far-small-radius, far-tiny-radius,
    /// small-radius, large-radius.
    #[arg(
        long,
        default_value = "courtyard,half-sky,far,far-small-radius,far-tiny-radius,small-radius,large-radius",
        value_delimiter = ','
    )]
    cases: Vec<String>,
}

/// One benchmark case: a scene, where it is seen from, and the radius of influence.
struct Case {
    name: &'static str,
    prims: Vec<synthetic::Prim>,
    eye: Vec3,
    target: Vec3,
    radius: f32,
}

fn case(name: &str) -> Result<Case, String> {
    let (_, prims, eye, target) = synthetic::courtyard();
    let courtyard = |name, radius| Case { name, prims: prims.clone(), eye, target, radius };
    let far = |name, radius| Case { name, prims: prims.clone(), eye: target + 4.0 * (eye - target), target, radius };
    Ok(match name {
        "courtyard" => courtyard("courtyard", 1.0),
        "small-radius" => courtyard("small-radius", 0.25),
        "large-radius" => courtyard("large-radius", 4.0),
        // The floor and the four walls come first: without the walls the sky shows above the
        // horizon.
        "half-sky" => Case { name: "half-sky", prims: [&prims[..1], &prims[5..]].concat(), eye, target, radius: 1.0 },
        "far" => far("far", 1.0),
        "far-small-radius" => far("far-small-radius", 0.25),
        // Far and tiny: the coarser levels reach no sample anywhere, and are not dispatched.
        "far-tiny-radius" => far("far-tiny-radius", 0.05),
        other => {
            return Err(format!(
                "unknown case {other} (courtyard, half-sky, far, far-small-radius, far-tiny-radius, small-radius or large-radius)"
            ))
        }
    })
}

/// AO samples per full-resolution pixel: (within each texel's radius, walked by the loops), summed
/// over the levels, from the CPU reference's counts on `gbuffer`. They differ by the samples
/// outside the image and the finest disk's samples on the pixel itself.
/// Also the coarse levels at which some texel's radius reaches its nearest sample (a level
/// where none does could go undispatched).
fn samples_per_pixel(
    fc: &CpuFrame,
    gbuffer: &GBuffer,
    levels: u32,
    whole_grid_levels: u32,
    settings: &Settings,
) -> (f64, f64, u32) {
    let pixels = f64::from(gbuffer.width * gbuffer.height);
    let depth: Vec<f32> = gbuffer.depth.iter().map(|&z| fc.constants.eye_depth(z)).collect();
    let mut required = 0.0f64;
    let mut walked = 0.0f64;
    for (p, _, d, n) in gbuffer.surface_texels(fc) {
        required += f64::from(reference::ao_finest(fc, gbuffer, &depth, p, d, n)[1]);
    }
    // The horizon estimator's lines walk whole lines of equal steps.
    let finest = if fc.variant.estimator == mssao::Estimator::Horizon {
        fc.variant.finest_directions() * fc.variant.finest_steps()
    } else {
        settings.finest_samples
    };
    walked += pixels * f64::from(finest);
    let mut used_levels = 1;
    for (level, next) in (1..).zip(reference::downsample_chain(fc, gbuffer, levels)) {
        let mut level_walked = 0.0f64;
        let mut reaches = false;
        // The samples pass runs on the listed tiles only.
        let (listed, tiles_x) = (reference::listed_tile_mask(fc, level, &next), next.width.div_ceil(reference::TILE));
        for y in 0..next.height as i32 {
            for x in 0..next.width as i32 {
                let i = (y as u32 * next.width + x as u32) as usize;
                let (d, n) = (next.depth[i], reference::decode_normal(next.normal[i]));
                let taken = reference::grid_samples(fc, &next, [x, y], d, n).1;
                required += f64::from(taken);
                reaches |= taken > 0.0;
                let tile = (y as u32 / reference::TILE * tiles_x + x as u32 / reference::TILE) as usize;
                if d != 0.0 && listed[tile] {
                    // The bounded loops walk the texel's grid offsets up to its radius, as
                    // glsl/level_ao.glsl bounds them: the horizon estimator's rows only
                    // within the disc, and none when its ring is empty unless the level takes
                    // its inner band. The whole walk takes the cap's pattern (the radius r_max).
                    // Not counted: the checkerboard's origin, which the bounded walk visits
                    // masked.
                    let whole = whole_grid_levels & 1 << level != 0;
                    let r = reference::projected_radius(fc, d, next.scale);
                    let horizon = settings.estimator == Estimator::Horizon;
                    let inner = reference::ring_inner_radius(fc, d, next.scale);
                    let band = fc.variant.inner_band() && next.scale == 2;
                    let walks = |o: [i32; 2]| {
                        let r = if whole { fc.constants.max_radius_pixels } else { r };
                        let square = o[0].abs() as f32 <= r.floor() && o[1].abs() as f32 <= r.floor();
                        let disc = (o[0] * o[0]) as f32 <= r * r - (o[1] * o[1]) as f32 + 1e-3;
                        square && (!horizon || (disc && (whole || band || r > inner)))
                    };
                    let offsets = reference::grid_offsets(fc, reference::grid_parity(fc, [x, y]));
                    level_walked += offsets.iter().filter(|&&o| walks(o)).count() as f64;
                    // Interleaved, level 1 walks its inner disc again, unrolled.
                    if horizon && settings.interleave && next.scale == 2 {
                        level_walked += reference::inner_walk_offsets(fc) as f64;
                    }
                }
            }
        }
        walked += level_walked;
        used_levels += u32::from(reaches);
    }
    (required / pixels, walked / pixels, used_levels)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> ExitCode {
    cli::run(run)
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if args.frames == 0 {
        return Err("--frames must be at least 1: the medians are over the timed frames".into());
    }
    // Every size is checked before the first one is timed.
    let sizes = args.sizes.iter().map(|s| cli::parse_size("--sizes", s)).collect::<Result<Vec<_>, _>>()?;
    // `published`: Settings::default(), the paper's parameters.
    let preset: Option<Preset> = if args.preset == "published" {
        None
    } else {
        Some(
            args.preset
                .parse()
                .map_err(|_| format!("--preset {}: low, medium, high, ultra or published", args.preset))?,
        )
    };
    let estimator: Option<Estimator> = args.estimator.as_deref().map(str::parse).transpose()?;
    let history_taps: HistoryTaps = args.history_taps.parse()?;
    let grid: Option<CoarseGrid> = args.grid.as_deref().map(str::parse).transpose()?;
    // A case's settings: the preset's (or the defaults') at its radius, with the options on top.
    let settings_for = |radius: f32| {
        let mut s = preset.map_or_else(Settings::default, |p| Settings::preset(p, radius));
        s.radius = radius;
        s.timestamps = true;
        if args.no_temporal {
            s.temporal_weight = None;
        }
        s.grid = grid.unwrap_or(s.grid);
        s.interleave |= args.interleave;
        s.blur &= !args.no_blur;
        s.estimator = estimator.unwrap_or(s.estimator);
        s.history_taps = history_taps;
        s.finest_samples = args.finest_samples.unwrap_or(s.finest_samples);
        s
    };
    let cases = args.cases.iter().map(|c| case(c)).collect::<Result<Vec<_>, _>>()?;
    let mut device_name = String::new();
    let mut device = String::new();
    let mut results = Vec::new();
    for (size, case) in sizes.iter().flat_map(|s| cases.iter().map(move |c| (s, c))) {
        let settings = settings_for(case.radius);
        let (w, h) = (size.width, size.height);
        let camera = synthetic::camera(case.eye, case.target, w as f32 / h as f32, 0.1, 200.0);
        let gbuffer = synthetic::raycast(&case.prims, &camera, w, h, 1.0);
        let harness = Harness::new(HarnessOptions { validation: false })?;
        device_name = harness.device_name();
        device = harness.device_and_cpu();
        let mut engine = TestEngine::new(harness, gbuffer)?;
        let mut module = engine.module(settings)?;
        let floor = FloorPass::new(&engine.h, &engine.depth, &engine.normal)?;
        let mut pass_ms: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let mut total_ms = Vec::new();
        let mut floor_ms = Vec::new();
        let mut wall_ms = Vec::new();
        for frame in 0..args.frames + 3 {
            let start = std::time::Instant::now();
            engine.frame(&mut module, 0, camera, (frame > 0).then_some(camera))?;
            let wall = start.elapsed().as_secs_f64() * 1e3;
            let timings = module.timings(0)?.ok_or("timestamps not available after the frame")?;
            let f = floor.run(&engine.h)?;
            if frame >= 3 {
                total_ms.push(timings.iter().map(|t| t.ms).sum());
                for t in timings {
                    pass_ms.entry(t.name).or_default().push(t.ms);
                }
                floor_ms.push(f);
                wall_ms.push(wall);
            }
        }
        let floor_median = median(floor_ms);
        let total = median(total_ms);
        // Submission to fence, on the CPU clock: checks the timestamps' total.
        let wall = median(wall_ms);
        let passes: BTreeMap<String, f64> = pass_ms.into_iter().map(|(k, v)| (k, median(v))).collect();
        let bytes_per_pixel = module.memory_bytes() as f64 / (w as f64 * h as f64);
        let fc = engine.constants(&module, camera)?;
        let (levels, whole_grid_levels) = (module.levels().count, module.whole_grid_levels());
        let (required, walked, used_levels) =
            samples_per_pixel(&fc, &engine.gbuffer, levels, whole_grid_levels, &settings);
        let sky = engine.gbuffer.surface_mask(&fc).iter().filter(|&&s| !s).count() as f64 / f64::from(w * h);
        println!(
            "{w}x{h} {}: total {total:.2} ms (submit to fence {wall:.2} ms), floor {floor_median:.2} ms ({:.2}x), {} levels, {bytes_per_pixel:.2} B/px; sky {:.0}%, AO samples per pixel within the radius {required:.1}, walked {walked:.1}; levels some texel reaches a sample at: {used_levels}, dispatched: {}, grid walked whole at levels {whole_grid_levels:#b}",
            case.name,
            total / floor_median,
            levels,
            100.0 * sky,
            module.levels_dispatched()
        );
        for (name, ms) in &passes {
            println!("  {name:>14}: {ms:7.3} ms");
        }
        results.push(json!({
            "case": case.name, "radius": case.radius, "sky_fraction": sky,
            "samples_within_radius_per_pixel": required, "samples_walked_per_pixel": walked,
            "levels_reaching_a_sample": used_levels, "levels_dispatched": module.levels_dispatched(),
            "whole_grid_levels": whole_grid_levels, "tiles_listed": module.listed_tiles(0).map(|t| t[..levels as usize].to_vec()),
            "width": w, "height": h, "floor_ms": floor_median, "total_ms": total,
            "ratio_to_floor": total / floor_median, "passes": passes, "submit_to_fence_ms": wall,
            "bytes_per_pixel": bytes_per_pixel, "levels": levels,
        }));
        floor.destroy(&engine.h.device);
        module.destroy();
        drop(engine.finish());
    }
    println!("device: {device}");
    if let Some(path) = args.json {
        // What every case ran with but its radius.
        let used = settings_for(1.0);
        let report = json!({ "device": device_name, "cpu": mssao::harness::cpu_model(), "preset": args.preset, "estimator": format!("{:?}", used.estimator), "temporal": !args.no_temporal, "history_taps": args.history_taps, "grid": format!("{:?}", used.grid), "interleave": used.interleave, "blur": used.blur, "finest_samples": used.finest_samples, "r_max": used.r_max, "cases": results });
        std::fs::write(&path, serde_json::to_string_pretty(&report)?)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
