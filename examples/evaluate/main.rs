//! The speed/accuracy trade: MSSAO configurations timed on the device and compared with
//! ray-traced ground truth on the same G-buffer.
//!
//! `cargo run --release --example evaluate -- --scene PATH --view crytek --size 1024 --json report.json`
//! (the built-in atrium without `--scene`; `--scenes all` for the atrium and both shared
//! Sponzas; `--radius-scales 0.25,1,4` to rerun everything at scaled radii; `--quick` for a
//! small, fast run). Writes the tables, the JSON report, the Pareto plots (`--plot`, default
//! beside the report), the radius plots, the dominance summary, the error split against the
//! height-field reference and the temporal study over a camera path (`temporal.rs`); `--thin`
//! runs that study alone on the thin-railings scene, peers included.
//! `docs/evaluation.md` is the write-up of its results.

mod breakdown;
#[path = "../common/cli.rs"]
mod cli;
mod plot;
#[path = "../common/scene_args.rs"]
mod scene_args;
mod temporal;

use scene_args::SceneArgs;

use ash::vk;
use clap::Parser;
use glam::{Mat4, Vec3};
use indicatif::{ProgressBar, ProgressStyle};
use mssao::frame::FrameSequence;
use mssao::harness::floor::FloorPass;
use mssao::harness::ground_truth::{self, GroundTruth, HeightField, TraceSettings, Tracer};
use mssao::harness::metrics::{self, ErrorMetrics};
use mssao::harness::peers::{Peer, PeerSsao, PeerTimes};
use mssao::harness::raster::{vulkan_projection, GBufferPass, GpuMesh};
use mssao::harness::views::{self, ClipPlanes, View};
use mssao::harness::{output, Harness, HarnessOptions};
use mssao::reference::CpuFrame;
use mssao::reference::{GBuffer, Precision};
use mssao::{Camera, CoarseGrid, DeviceContext, Estimator, ImageAccess, Levels, Mssao, OutputValue, Preset, Settings};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// `all`: the built-in atrium and both shared Sponzas (those absent are skipped, and said
    /// so), one report; replaces --scene, --view and --camera.
    #[arg(long)]
    scenes: Option<String>,
    /// Radius scales, comma-separated: every method reruns at the view's radius times each, on
    /// the same G-buffer, with ground truth per radius.
    #[arg(long, default_value = "1")]
    radius_scales: String,
    /// March steps per ray of the height-field reference (0: no reference, no error split).
    #[arg(long, default_value_t = 16)]
    height_field_steps: u32,
    /// The height-field reference's solid behind every visible surface, in units of d_max (an
    /// object occludes a ray that passes within this behind its front); above 0.
    #[arg(long, default_value_t = 1.0)]
    height_field_thickness: f32,
    /// Image size: N (square) or WxH, each side 1 to 16384.
    #[arg(long, default_value = "1024")]
    size: String,
    /// Ground-truth rays per texel (at least 1).
    #[arg(long, default_value_t = 256)]
    rays: u32,
    /// Timed frames per configuration (at least 1; median reported).
    #[arg(long, default_value_t = 20)]
    frames: usize,
    /// Radius of influence at scale 1 (default: the view's).
    #[arg(long)]
    radius: Option<f32>,
    /// Write the report here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Ground-truth cache directory.
    #[arg(long, default_value = "out/ground-truth")]
    cache: PathBuf,
    /// Also write the ground truth and each configuration's AO and |error| as PNGs here.
    #[arg(long)]
    images: Option<PathBuf>,
    /// The Pareto plot (PNG); default: the report's path with `.png` (with several scenes or
    /// radii, one per scene and radius, `-<scene>-r<scale>` added to the stem).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Frames of the temporal study's camera path (0: no study).
    #[arg(long, default_value_t = 10)]
    path_frames: usize,
    /// Ground-truth rays per texel on the path (at least 1; traced for every frame, at half the size).
    #[arg(long, default_value_t = 128)]
    path_rays: u32,
    /// The thin-geometry study alone: the thin-railings scene (poles, railings and wires 1 to 3
    /// texels wide before a wall and a floor) at 256x256 over a sub-texel camera path of
    /// --path-frames frames, ground truth with --path-rays rays, the module with and without its
    /// temporal filter against the peers.
    #[arg(long)]
    thin: bool,
    /// Small size, few rays, few configurations: for the test suite.
    #[arg(long)]
    quick: bool,
    /// Only the MSSAO configurations whose label contains one of these, comma separated (the
    /// peers all run); with --error-breakdown, its labels ("Published Low" .. "Horizon High").
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Instead of the evaluation: the error of the presets Low, Medium and High with both
    /// estimators on the CPU reference, split by the occluders' distance band, by texel class and
    /// by sign (`breakdown.rs`), against the ground truth (--rays) and its rays' hit distances
    /// (traced once with the same seeds, cached under --cache).
    #[arg(long)]
    error_breakdown: bool,
    /// With --error-breakdown: this many finest samples in every preset instead of its own.
    #[arg(long)]
    breakdown_finest_samples: Option<u32>,
}

/// The evaluation's camera: 60 degrees vertical, standard depth between `planes`.
pub fn camera_for(eye: Vec3, target: Vec3, aspect: f32, planes: ClipPlanes) -> Camera {
    Camera {
        view: Mat4::look_at_rh(eye, target, Vec3::Y),
        projection: vulkan_projection(60f32.to_radians(), aspect, planes.near, planes.far, false),
    }
}

/// What a ground truth is traced for.
pub struct TraceRequest<'a> {
    pub view: &'a View,
    pub eye: Vec3,
    pub target: Vec3,
    /// Distinguishes traces of one view (the main image, frames of a path).
    pub label: &'a str,
    pub g: &'a GBuffer,
    pub fc: &'a CpuFrame,
    pub camera: &'a Camera,
    pub radius: f32,
    pub rays: u32,
    pub seed: u64,
}

impl<'a> TraceRequest<'a> {
    /// The trace of `view`'s main image at `radius` (label "radius R", seed 1): the one the
    /// evaluation scores against and the error breakdown splits, so both find it in the cache.
    pub fn main_image(
        view: &'a View,
        label: &'a str,
        (g, fc, camera): (&'a GBuffer, &'a CpuFrame, &'a Camera),
        radius: f32,
        rays: u32,
    ) -> Self {
        TraceRequest { view, eye: view.eye, target: view.target, label, g, fc, camera, radius, rays, seed: 1 }
    }
}

/// The cache keys' line for the G-buffer's normals, which every trace starts its rays about (a
/// sum over every 97th texel).
fn normal_key(g: &GBuffer) -> String {
    let sum: f64 = g.normal.iter().step_by(97).map(|n| f64::from(n.x + 2.0 * n.y + 3.0 * n.z)).sum();
    format!("normal sample sum {sum:.6}\n")
}

/// The cache keys' lines for the G-buffer of the traces that march its depths: a sum over every
/// 97th depth, then `normal_key`.
fn gbuffer_key(g: &GBuffer) -> String {
    let samples: f64 = g.depth.iter().step_by(97).map(|&z| f64::from(z)).sum();
    format!("depth sample sum {samples:.6}\n{}", normal_key(g))
}

/// The ground truth of a request, from `cache` when traced before (keyed by everything it
/// depends on), else traced with a progress bar and stored.
pub fn ground_truth(
    cache: &std::path::Path,
    r: &TraceRequest,
) -> Result<(GroundTruth, bool), Box<dyn std::error::Error>> {
    let (w, h) = (r.g.width, r.g.height);
    let mesh_sum: f64 = r.view.mesh.positions.iter().map(|p| f64::from(p.x + 2.0 * p.y + 3.0 * p.z)).sum();
    let key = format!(
        "mssao ground truth v1\nscene {}\ntriangles {} positions-sum {mesh_sum:.6}\neye {:?} target {:?}\nsize {w}x{h}\nradius {}\nrays {}\nprojection depth {:?} {:?}\n{}{}",
        r.view.name,
        r.view.mesh.triangle_count(),
        r.eye,
        r.target,
        r.radius,
        r.rays,
        // The depth mapping (near, far) changes the G-buffer the texels' positions are read from.
        r.camera.projection.z_axis.z,
        r.camera.projection.w_axis.z,
        // Seed 1 adds no line, so that caches traced before seeds were keyed stay valid.
        if r.seed == 1 { String::new() } else { format!("seed {}\n", r.seed) },
        normal_key(r.g),
    );
    let settings = TraceSettings { radius: r.radius, rays: r.rays, seed: r.seed };
    Ok(ground_truth::load_or_trace(cache, &key, w, h, r.rays, || {
        let tracer = Tracer::new(&r.view.mesh);
        let bar = progress_bar(u64::from(h), &format!("ground truth, {}, rows", r.label));
        let gt = tracer.trace(r.fc, r.g, r.camera, settings, &|rows| bar.set_position(rows as u64));
        bar.finish();
        gt
    })?)
}

/// The height-field reference of a request: its rays against the G-buffer with `thickness`
/// of solid behind every surface, cached under `cache` (keyed as the ground truth, plus the
/// march's parameters).
fn height_field_reference(
    cache: &std::path::Path,
    r: &TraceRequest,
    thickness: f32,
    steps: u32,
) -> Result<GroundTruth, Box<dyn std::error::Error>> {
    let (w, h) = (r.g.width, r.g.height);
    let key = format!(
        "mssao height-field reference v1\nscene {}\neye {:?} target {:?}\nsize {w}x{h}\nradius {}\nrays {}\nseed {}\nthickness {thickness}\nsteps {steps}\n{}",
        r.view.name, r.eye, r.target, r.radius, r.rays, r.seed, gbuffer_key(r.g),
    );
    let settings = TraceSettings { radius: r.radius, rays: r.rays, seed: r.seed };
    Ok(ground_truth::load_or_trace(cache, &key, w, h, r.rays, || {
        let bar = progress_bar(u64::from(h), &format!("height-field reference, {}, rows", r.label));
        let field = HeightField::new(r.fc, r.g, thickness, steps);
        let reference = field.trace(r.camera, settings, &|rows| bar.set_position(rows as u64));
        bar.finish();
        reference
    })?
    .0)
}

/// The CPU reference's frame of the default settings at `radius` (the ground truth's and the
/// metrics' reconstruction of the G-buffer).
fn frame_at_radius(radius: f32, extent: vk::Extent2D, inputs: &mssao::FrameInputs) -> mssao::Result<CpuFrame> {
    let mut settings = Settings::default();
    settings.radius = radius;
    CpuFrame::new(&settings, extent, inputs, FrameSequence::FIRST)
}

/// A progress bar on stderr: `what`, position and length, elapsed and remaining time.
fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    let style = ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed}, {eta} left)")
        .expect("a valid template")
        .progress_chars("#>-");
    bar.set_style(style);
    bar.set_message(what.to_string());
    bar
}

struct Entry {
    method: String,
    /// The configuration's label (MSSAO: as in `configurations`; peers: budget and filter).
    label: String,
    config: String,
    ms: f64,
    passes: Vec<(String, f64)>,
    error: ErrorMetrics,
    /// Against the height-field reference: the estimator's own error.
    screen_error: Option<ErrorMetrics>,
    bytes_per_pixel: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `settings` with `estimator`: the published estimator's Poisson disk holds 32 samples, so more
/// (Ultra's 128, the horizon estimator's lines) become 32.
pub fn with_estimator(mut settings: Settings, estimator: Estimator) -> Settings {
    settings.estimator = estimator;
    if estimator == Estimator::Published {
        settings.finest_samples = settings.finest_samples.min(32);
    }
    settings
}

/// The MSSAO sweep: (label, settings) at the scene's radius.
fn configurations(radius: f32, quick: bool) -> Vec<(String, Settings)> {
    let base = {
        let mut s = Settings::default();
        s.radius = radius;
        s.temporal_weight = None;
        s.output = OutputValue::Occlusion;
        s.timestamps = true;
        s
    };
    if quick {
        return vec![
            ("levels 1".into(), {
                let mut s = base;
                s.levels = Levels::Fixed(1);
                s
            }),
            ("levels 5 (default)".into(), base),
        ];
    }
    let mut out: Vec<(String, Settings)> = (1..=6)
        .map(|l| {
            (format!("levels {l}{}", if l == 5 { " (default)" } else { "" }), {
                let mut s = base;
                s.levels = Levels::Fixed(l);
                s
            })
        })
        .collect();
    for r_max in [3.0, 8.0] {
        out.push((format!("levels 5, r_max {r_max}"), {
            let mut s = base;
            s.r_max = r_max;
            s
        }));
    }
    out.push(("levels 5, no blur".into(), {
        let mut s = base;
        s.blur = false;
        s
    }));
    for finest_samples in [8, 32] {
        out.push((format!("levels 5, {finest_samples} finest samples"), {
            let mut s = base;
            s.finest_samples = finest_samples;
            s
        }));
    }
    // Candidates for the presets, and the presets themselves.
    for (levels, finest_samples) in [(4, 8), (6, 8)] {
        let settings = {
            let mut s = base;
            s.levels = Levels::Fixed(levels);
            s.finest_samples = finest_samples;
            s
        };
        out.push((format!("levels {levels}, {finest_samples} finest samples"), settings));
    }
    for preset in Preset::ALL {
        let name = format!("{preset:?}");
        let settings = {
            let mut s = Settings::preset(preset, radius);
            s.temporal_weight = None;
            s.output = OutputValue::Occlusion;
            s.timestamps = true;
            s
        };
        out.push((format!("preset {name}"), settings));
        // The other estimator with the preset's settings.
        let (other, label) = match settings.estimator {
            Estimator::Published => (Estimator::Horizon, "Horizon"),
            _ => (Estimator::Published, "Published"),
        };
        out.push((format!("{label}, preset {name}"), with_estimator(settings, other)));
    }
    // Interleaved sampling of the coarse grid (Settings::interleave), and cheaper finest disks.
    let interleaved = {
        let mut s = base;
        s.interleave = true;
        s
    };
    out.push(("levels 5, interleaved".into(), interleaved));
    // (Until 2026-12-19 the preset Low was 5 levels, interleaved, r_max 5 with no finest
    // samples, and Medium r_max 8 with 4.)
    for (levels, r_max, finest_samples) in
        [(5, 5.0, 8), (6, 5.0, 8), (5, 8.0, 8), (5, 5.0, 4), (4, 5.0, 4), (5, 8.0, 0), (5, 5.0, 0)]
    {
        let settings = {
            let mut s = interleaved;
            s.levels = Levels::Fixed(levels);
            s.r_max = r_max;
            s.finest_samples = finest_samples;
            s
        };
        out.push((format!("levels {levels}, r_max {r_max}, {finest_samples} finest samples, interleaved"), settings));
    }
    // Levels as the radius needs them (Levels::AsNeeded) at each density and finest disk.
    let as_needed = |estimator, grid, r_max, finest_samples, interleave| {
        let settings = {
            let mut s = base;
            (s.levels, s.estimator, s.grid, s.r_max, s.finest_samples, s.interleave) =
                (Levels::AsNeeded, estimator, grid, r_max, finest_samples, interleave);
            s
        };
        let name = if estimator == Estimator::Horizon { "horizon, " } else { "" };
        let lace = if interleave { ", interleaved" } else { "" };
        let board = if grid == CoarseGrid::Checkerboard { ", checkerboard" } else { "" };
        (format!("{name}as needed, r_max {r_max}, {finest_samples} finest{lace}{board}"), settings)
    };
    for estimator in [Estimator::Published, Estimator::Horizon] {
        for (r_max, finest_samples, interleave) in [
            (3.0, 0, true),
            (5.0, 0, true),
            (5.0, 4, true),
            (8.0, 4, true),
            (5.0, 16, false),
            (8.0, 16, false),
            (4.0, 0, false),
            (5.0, 0, false),
            (5.0, 2, false),
            (5.0, 4, false),
        ] {
            out.push(as_needed(estimator, CoarseGrid::Odd, r_max, finest_samples, interleave));
        }
    }
    // The horizon estimator on the odd grid at `r_max` 8, interleaved (High's and Ultra's until
    // 2026-12-20) with no finest samples and with 8 lines, and the whole grids with 8 and 16
    // lines (no inner band).
    for (r_max, finest_samples, interleave) in
        [(8.0, 0, true), (5.0, 32, false), (8.0, 32, false), (8.0, 32, true), (5.0, 128, false), (8.0, 128, false)]
    {
        out.push(as_needed(Estimator::Horizon, CoarseGrid::Odd, r_max, finest_samples, interleave));
    }
    // The checkerboard grid (Settings::grid) at Low's cap by finest lines, and at Ultra's cap
    // 8, whole and interleaved (the latter by finest lines).
    for (r_max, finest_samples, interleave) in [
        (4.0, 0, false),
        (4.0, 16, false),
        (4.0, 32, false),
        (4.0, 64, false),
        (4.0, 128, false),
        (8.0, 0, false),
        (8.0, 16, false),
        (8.0, 128, false),
        (8.0, 16, true),
        (8.0, 32, true),
        (8.0, 64, true),
        (8.0, 96, true),
        (8.0, 128, true),
    ] {
        out.push(as_needed(Estimator::Horizon, CoarseGrid::Checkerboard, r_max, finest_samples, interleave));
    }
    // The odd grid at Low's cap and at 5 (Medium's until 2026-12-20) without the coarse
    // levels' blur.
    for r_max in [4.0, 5.0] {
        let settings = {
            let mut s = base;
            (s.levels, s.estimator, s.r_max, s.finest_samples, s.interleave, s.blur) =
                (Levels::AsNeeded, Estimator::Horizon, r_max, 0, false, false);
            s
        };
        out.push((format!("horizon, as needed, r_max {r_max}, 0 finest, no blur"), settings));
    }
    // The horizon estimator (Settings::estimator) beside the published default.
    let horizon = {
        let mut s = base;
        s.estimator = Estimator::Horizon;
        s
    };
    out.push(("horizon, levels 5".into(), horizon));
    out.push(("horizon, levels 5, 4 finest samples".into(), {
        let mut s = horizon;
        s.finest_samples = 4;
        s
    }));
    out
}

/// Writes a configuration's accessibility and its |error| against the ground truth as PNGs.
fn write_images(
    dir: &std::path::Path,
    label: &str,
    (w, h): (u32, u32),
    ao: &[f32],
    truth: &[f32],
) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let stem = label.replace([' ', ',', '(', ')'], "_");
    let accessibility: Vec<f32> = ao.iter().map(|v| 1.0 - v).collect();
    let diff: Vec<f32> = ao.iter().zip(truth).map(|(a, b)| (a - b).abs()).collect();
    output::write_png_gray(&dir.join(format!("{stem}.png")), w, h, &accessibility)?;
    output::write_png_gray(&dir.join(format!("{stem}-error.png")), w, h, &diff)?;
    Ok(())
}

/// Each peer at two or three sample budgets; the second is its default (the radius plot's).
fn peer_sweep(quick: bool) -> Vec<Peer> {
    if quick {
        return vec![
            Peer::Blizzard { samples: 8 },
            Peer::Hbao { directions: 4, steps: 4 },
            Peer::Gtao { slices: 2, steps: 2 },
            Peer::Vao { pairs: 4 },
            Peer::Sao { taps: 9 },
        ];
    }
    vec![
        Peer::Blizzard { samples: 8 },
        Peer::Blizzard { samples: 16 },
        Peer::Hbao { directions: 4, steps: 4 },
        Peer::Hbao { directions: 8, steps: 6 },
        Peer::Hbao { directions: 16, steps: 8 },
        Peer::Gtao { slices: 2, steps: 2 },
        Peer::Gtao { slices: 3, steps: 3 },
        Peer::Gtao { slices: 9, steps: 3 },
        // VAO: 8 to 32 line samples (the paper's range); SAO: G3D's low (9), three.js's default
        // (17) and G3D's high quality (39) tap counts.
        Peer::Vao { pairs: 4 },
        Peer::Vao { pairs: 8 },
        Peer::Vao { pairs: 16 },
        Peer::Sao { taps: 9 },
        Peer::Sao { taps: 17 },
        Peer::Sao { taps: 39 },
    ]
}

fn main() -> ExitCode {
    cli::run(run)
}

/// The scenes of `--scenes all` that exist here: (tag, scene options).
fn all_scenes() -> Vec<(&'static str, SceneArgs)> {
    let shared = std::path::Path::new("../shared/scenes");
    let mut scenes = vec![("atrium", SceneArgs { scene: None, camera: None, view: None })];
    for (tag, file, view) in [
        ("crytek", "sponza_crytek/sponza_crytek.glb", "crytek"),
        ("dabrovic", "sponza_dabrovic/sponza.glb", "dabrovic"),
    ] {
        let path = shared.join(file);
        if path.is_file() {
            scenes.push((tag, SceneArgs { scene: Some(path), camera: None, view: Some(view.into()) }));
        } else {
            println!("skipping {tag}: {} is absent", path.display());
        }
    }
    scenes
}

/// One method's runs at one radius on one scene.
struct RadiusRun {
    scale: f32,
    radius: f32,
    entries: Vec<Entry>,
    floor_ms: f64,
    gt_rays: u32,
    gt_error: f64,
    texels: usize,
    /// The height-field reference against the ray-traced truth: what the screen cannot show.
    screen_limit: Option<ErrorMetrics>,
    /// The height-field reference's thickness, in units of d_max.
    thickness_over_radius: f32,
}

/// Everything measured on one scene.
struct SceneStudy {
    tag: String,
    name: String,
    width: u32,
    height: u32,
    runs: Vec<RadiusRun>,
    precision: Vec<(&'static str, ErrorMetrics)>,
    temporal: Option<temporal::TemporalReport>,
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = Args::parse();
    if args.quick {
        args.size = "96x64".into();
        args.rays = args.rays.min(32);
        args.frames = args.frames.min(3);
    }
    let extent = cli::parse_size("--size", &args.size)?;
    for (option, value) in [("--rays", args.rays), ("--path-rays", args.path_rays)] {
        if value == 0 {
            return Err(format!("{option} must be at least 1").into());
        }
    }
    if args.frames == 0 {
        return Err("--frames must be at least 1: the timings are medians over them".into());
    }
    if !(args.height_field_thickness.is_finite() && args.height_field_thickness > 0.0) {
        return Err(format!("--height-field-thickness must be above 0, not {}", args.height_field_thickness).into());
    }
    let scales: Vec<f32> = args
        .radius_scales
        .split(',')
        .map(|s| s.trim().parse::<f32>().ok().filter(|v| v.is_finite() && *v > 0.0))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("--radius-scales: {:?} is not a list of positive numbers", args.radius_scales))?;
    let scenes = match args.scenes.as_deref() {
        None => {
            let own = &args.scene;
            vec![("scene", SceneArgs { scene: own.scene.clone(), camera: own.camera.clone(), view: own.view.clone() })]
        }
        Some("all") => all_scenes(),
        Some(other) => return Err(format!("--scenes takes `all`, not {other:?}").into()),
    };
    let harness = Harness::new(HarnessOptions { validation: false })?;
    println!("device: {}", harness.device_and_cpu());
    if args.thin {
        return thin_study(harness, &args);
    }
    let mut studies = Vec::new();
    if args.error_breakdown {
        println!("CPU: {}", mssao::harness::cpu_model());
        for (tag, scene) in &scenes {
            let view = scene.resolve()?;
            let tag = if *tag == "scene" { scene_tag(&view.name) } else { tag.to_string() };
            breakdown_scene(&harness, &args, extent, &tag, &view)?;
        }
        drop(harness.finish());
        return Ok(());
    }
    for (tag, scene) in &scenes {
        let view = scene.resolve()?;
        let tag = if *tag == "scene" { scene_tag(&view.name) } else { tag.to_string() };
        studies.push(study_scene(&harness, &args, extent, &scales, &tag, &view)?);
    }
    let several = studies.len() > 1 || scales.len() > 1;
    let plot_path = args.plot.clone().or_else(|| args.json.as_ref().map(|p| p.with_extension("png")));
    if let Some(path) = &plot_path {
        for study in &studies {
            for run in &study.runs {
                let path =
                    if several { suffixed(path, &format!("-{}-r{}", study.tag, run.scale)) } else { path.clone() };
                let points: Vec<plot::Point> = run
                    .entries
                    .iter()
                    .map(|e| plot::Point { method: &e.method, ms: e.ms, rmse: e.error.rmse })
                    .collect();
                let title = format!(
                    "{}, {}x{}, radius x{}, {}",
                    study.tag,
                    study.width,
                    study.height,
                    run.scale,
                    harness.device_and_cpu()
                );
                plot::pareto_plot(&path, &title, &points)?;
                let front: Vec<String> =
                    plot::pareto_front(&points).iter().map(|p| format!("{} {:.1} ms", p.method, p.ms)).collect();
                println!(
                    "{} radius x{}: Pareto front: {}; wrote {}",
                    study.tag,
                    run.scale,
                    front.join(", "),
                    path.display()
                );
            }
            if scales.len() > 1 {
                let path = suffixed(path, &format!("-{}-radius", study.tag));
                plot::radius_plot(
                    &path,
                    &format!("{}, {}x{}", study.tag, study.width, study.height),
                    &radius_series(study),
                )?;
                println!("wrote {}", path.display());
            }
        }
    }
    let dominance = dominance_summary(&studies);
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&report_json(&harness, &studies, &dominance))?)?;
        println!("wrote {}", path.display());
    }
    drop(harness.finish());
    Ok(())
}

/// `--error-breakdown` on one scene: its G-buffer, ground truth and rays' hit distances (both
/// cached), then the breakdown on the CPU reference.
fn breakdown_scene(
    harness: &Harness,
    args: &Args,
    extent: vk::Extent2D,
    tag: &str,
    view: &View,
) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = (extent.width, extent.height);
    let radius = args.radius.unwrap_or(view.radius);
    println!("\nscene: {} ({} triangles), {w}x{h}, radius {radius}", view.name, view.mesh.triangle_count());
    let planes = views::clip_planes(view.mesh.bounds(), [view.eye], radius);
    let camera = camera_for(view.eye, view.target, w as f32 / h as f32, planes);
    let gpu_mesh = GpuMesh::new(harness, &view.mesh)?;
    let mut gbuffer = GBufferPass::new(harness, extent, false)?;
    harness.one_shot(|cmd| gbuffer.record(&harness.device, cmd, &gpu_mesh, &camera))?;
    let g = gbuffer.read_back(harness)?;
    let inputs = gbuffer.inputs(0, camera, None);
    let fc = frame_at_radius(radius, extent, &inputs)?;
    let label = format!("radius {radius}");
    let request = TraceRequest::main_image(view, &label, (&g, &fc, &camera), radius, args.rays);
    let (truth, _) = ground_truth(&args.cache, &request)?;
    let hits = hit_distances(&args.cache.join("hits"), &request)?;
    breakdown::error_breakdown(
        tag,
        &breakdown::Inputs {
            g: &g,
            inputs: &inputs,
            extent,
            radius,
            truth: &truth,
            hits: &hits,
            rays: args.rays,
            only: &args.only,
            finest_samples: args.breakdown_finest_samples,
        },
    )?;
    gbuffer.destroy(&harness.device);
    gpu_mesh.destroy(&harness.device);
    Ok(())
}

/// The hit distance of every ground-truth ray of a request (`Tracer::trace_hit_distances`),
/// cached under `cache` as f16 (keyed as the ground truth).
fn hit_distances(cache: &std::path::Path, r: &TraceRequest) -> Result<Vec<f32>, Box<dyn std::error::Error>> {
    use std::hash::{Hash, Hasher};
    let key = format!(
        "mssao hit distances v1\nscene {}\neye {:?} target {:?}\nsize {}x{}\nradius {}\nrays {}\nseed {}\n{}",
        r.view.name,
        r.eye,
        r.target,
        r.g.width,
        r.g.height,
        r.radius,
        r.rays,
        r.seed,
        gbuffer_key(r.g),
    );
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    key.hash(&mut hasher);
    let stem = cache.join(format!("hits-{:016x}", hasher.finish()));
    let (data_path, key_path) = (stem.with_extension("f16"), stem.with_extension("txt"));
    let expected = (r.g.width * r.g.height * r.rays) as usize;
    if std::fs::read_to_string(&key_path).is_ok_and(|k| k == key) {
        let bytes = std::fs::read(&data_path)?;
        if bytes.len() == 2 * expected {
            return Ok(bytes
                .chunks_exact(2)
                .map(|b| mssao::reference::f16_to_f32(u16::from_le_bytes([b[0], b[1]])))
                .collect());
        }
    }
    let tracer = Tracer::new(&r.view.mesh);
    let bar = progress_bar(u64::from(r.g.height), &format!("hit distances, {}, rows", r.label));
    let settings = TraceSettings { radius: r.radius, rays: r.rays, seed: r.seed };
    let hits = tracer.trace_hit_distances(r.fc, r.g, r.camera, settings, &|rows| bar.set_position(rows as u64));
    bar.finish();
    std::fs::create_dir_all(cache)?;
    let bytes: Vec<u8> = hits.iter().flat_map(|&t| mssao::reference::f32_to_f16(t).to_le_bytes()).collect();
    std::fs::write(&data_path, bytes)?;
    std::fs::write(&key_path, key)?;
    // What is returned is what a cached run reads.
    Ok(hits.iter().map(|&t| mssao::reference::f16_to_f32(mssao::reference::f32_to_f16(t))).collect())
}

/// A short name for a scene given by its file (its stem), or the atrium.
fn scene_tag(name: &str) -> String {
    match std::path::Path::new(name).file_stem() {
        Some(stem) if name.ends_with(".glb") || name.ends_with(".gltf") => stem.to_string_lossy().into_owned(),
        _ => "atrium".into(),
    }
}

/// `path` with `suffix` added to its file stem.
fn suffixed(path: &std::path::Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().map_or(String::new(), |s| s.to_string_lossy().into_owned());
    path.with_file_name(format!("{stem}{suffix}.png"))
}

/// The radius plot's lines: the MSSAO presets (or its default where the sweep has no presets)
/// and each peer's default budget (its second, or its only one), as (scale, RMSE, ms).
fn radius_series(study: &SceneStudy) -> Vec<plot::Series> {
    let first = &study.runs[0].entries;
    let has_presets = first.iter().any(|e| e.label.starts_with("preset "));
    let mut wanted: Vec<(String, String)> = Vec::new();
    for e in first {
        let chosen = if e.method == "MSSAO" {
            if has_presets {
                e.label.starts_with("preset ")
            } else {
                e.label.contains("(default)")
            }
        } else {
            let budgets: Vec<&Entry> = first.iter().filter(|o| o.method == e.method).collect();
            std::ptr::eq(budgets[budgets.len().min(2) - 1], e)
        };
        if chosen {
            wanted.push((e.method.clone(), e.label.clone()));
        }
    }
    wanted
        .into_iter()
        .map(|(method, label)| plot::Series {
            label: format!("{method} {}", label.split(',').next().unwrap_or("")),
            points: study
                .runs
                .iter()
                .filter_map(|run| {
                    let e = run.entries.iter().find(|e| e.method == method && e.label == label)?;
                    Some((f64::from(run.scale), e.error.rmse, e.ms))
                })
                .collect(),
        })
        .collect()
}

/// For each scene, radius and peer configuration: the MSSAO presets that dominate it (no
/// slower, lower RMSE). Printed and returned for the report.
fn dominance_summary(studies: &[SceneStudy]) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    for study in studies {
        for run in &study.runs {
            println!(
                "\nscene {}, radius x{}: which MSSAO preset dominates each peer (no slower, lower RMSE)",
                study.tag, run.scale
            );
            let presets: Vec<&Entry> =
                run.entries.iter().filter(|e| e.method == "MSSAO" && e.label.starts_with("preset ")).collect();
            for peer in run.entries.iter().filter(|e| e.method != "MSSAO") {
                let by: Vec<&str> = presets
                    .iter()
                    .filter(|m| m.ms <= peer.ms && m.error.rmse < peer.error.rmse)
                    .map(|m| m.label.trim_start_matches("preset "))
                    .collect();
                println!(
                    "  {:<6} {:<34} {:>8.1} ms RMSE {:.4}: {}",
                    peer.method,
                    peer.label,
                    peer.ms,
                    peer.error.rmse,
                    if by.is_empty() { "not dominated".to_string() } else { format!("dominated by {}", by.join(", ")) }
                );
                out.push(json!({
                    "scene": study.tag, "radius_scale": run.scale, "method": peer.method, "config": peer.label,
                    "ms": peer.ms, "rmse": peer.error.rmse, "dominated_by": by,
                }));
            }
        }
    }
    out
}

fn metrics_json(e: &ErrorMetrics) -> serde_json::Value {
    json!({
        "rmse": e.rmse, "bias": e.bias, "bias_open": e.bias_open, "bias_occluded": e.bias_occluded,
        "max_error": e.max_error, "ssim": e.ssim
    })
}

fn run_json(run: &RadiusRun) -> serde_json::Value {
    json!({
        "radius_scale": run.scale, "radius": run.radius, "floor_ms": run.floor_ms,
        "ground_truth": { "rays": run.gt_rays, "mean_std_error": run.gt_error, "texels": run.texels },
        "screen_limit": run.screen_limit.as_ref().map(metrics_json),
        "height_field_thickness_over_radius": run.thickness_over_radius,
        "entries": run.entries.iter().map(|e| json!({
            "method": e.method, "config": e.config, "ms": e.ms,
            "passes": e.passes.iter().map(|(n, v)| (n.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "rmse": e.error.rmse, "bias": e.error.bias, "bias_open": e.error.bias_open,
            "bias_occluded": e.error.bias_occluded, "max_error": e.error.max_error, "ssim": e.error.ssim,
            "screen_error": e.screen_error.as_ref().map(metrics_json),
            "bytes_per_pixel": e.bytes_per_pixel,
        })).collect::<Vec<_>>(),
    })
}

/// The report: the first scene's scale-1 run (or its first) at the top level, as a single run
/// writes it, every scene's every run under `scenes`, and the dominance summary.
fn report_json(harness: &Harness, studies: &[SceneStudy], dominance: &[serde_json::Value]) -> serde_json::Value {
    let scene_json = |s: &SceneStudy| {
        let main = s.runs.iter().find(|r| r.scale == 1.0).unwrap_or(&s.runs[0]);
        let mut v = run_json(main);
        let o = v.as_object_mut().expect("an object");
        o.insert("scene".into(), json!(s.name));
        o.insert("tag".into(), json!(s.tag));
        o.insert("width".into(), json!(s.width));
        o.insert("height".into(), json!(s.height));
        o.insert("runs".into(), json!(s.runs.iter().map(run_json).collect::<Vec<_>>()));
        o.insert(
            "precision".into(),
            json!(s.precision.iter().map(|(n, e)| (n.to_string(), metrics_json(e))).collect::<serde_json::Map<_, _>>()),
        );
        o.insert("temporal".into(), json!(s.temporal.as_ref().map(temporal_json)));
        v
    };
    let mut report = scene_json(&studies[0]);
    let o = report.as_object_mut().expect("an object");
    o.insert("device".into(), json!(harness.device_name()));
    o.insert("cpu".into(), json!(mssao::harness::cpu_model()));
    o.insert("scenes".into(), json!(studies.iter().map(scene_json).collect::<Vec<_>>()));
    o.insert("dominance".into(), json!(dominance));
    report
}

/// Renders `view`'s G-buffer once and evaluates every method at every radius scale on it.
fn study_scene(
    harness: &Harness,
    args: &Args,
    extent: vk::Extent2D,
    scales: &[f32],
    tag: &str,
    view: &View,
) -> Result<SceneStudy, Box<dyn std::error::Error>> {
    let (w, h) = (extent.width, extent.height);
    let device = &harness.device;
    let base_radius = args.radius.unwrap_or(view.radius);
    println!("\nscene: {} ({} triangles), {w}x{h}, radius {base_radius}", view.name, view.mesh.triangle_count());
    // The clip planes of the radius at scale 1, so that every scale shares one G-buffer.
    let planes = views::clip_planes(view.mesh.bounds(), [view.eye], base_radius);
    println!("clip planes: near {:.4}, far {:.2}", planes.near, planes.far);
    let camera = camera_for(view.eye, view.target, w as f32 / h as f32, planes);
    let gpu_mesh = GpuMesh::new(harness, &view.mesh)?;
    let mut gbuffer = GBufferPass::new(harness, extent, false)?;
    harness.one_shot(|cmd| gbuffer.record(device, cmd, &gpu_mesh, &camera))?;
    let g = gbuffer.read_back(harness)?;
    let floor = FloorPass::new(harness, &gbuffer.depth, &gbuffer.normal)?;
    let peer_passes = PeerSsao::new(harness, &gbuffer.depth, &gbuffer.normal)?;
    let mut runs = Vec::new();
    let mut main_truth = None;
    for &scale in scales {
        let radius = base_radius * scale;
        let (run, gt) = evaluate_radius(harness, args, view, &camera, &mut gbuffer, &g, &floor, &peer_passes, radius)?;
        if scale == 1.0 || main_truth.is_none() {
            main_truth = Some((radius, gt));
        }
        runs.push(RadiusRun { scale, ..run });
    }
    peer_passes.destroy(device);
    floor.destroy(device);

    // Storage precision of the intermediates: the GPU stores them as f16; the CPU reference
    // runs the default configuration with f16 and with f32 storage on the same G-buffer.
    let (radius, gt) = main_truth.expect("at least one radius scale");
    let default_settings = {
        let mut s = Settings::default();
        s.radius = radius;
        s.temporal_weight = None;
        s.output = OutputValue::Occlusion;
        s
    };
    let levels = match default_settings.levels {
        Levels::Fixed(l) => l,
        _ => 5,
    };
    let constants_inputs = gbuffer.inputs(0, camera, None);
    let precision_fc = CpuFrame::new(&default_settings, extent, &constants_inputs, FrameSequence::FIRST)?;
    let surface = g.surface_mask(&precision_fc);
    let precision: Vec<(&str, ErrorMetrics)> = [("fp16", Precision::Half), ("fp32", Precision::Full)]
        .into_iter()
        .map(|(name, p)| {
            let ao = mssao::reference::run_frame_at(p, &precision_fc, &g, levels, &[]).output;
            (name, metrics::compare(&ao, &gt.ao, &surface, w as usize, h as usize))
        })
        .collect();
    for (name, e) in &precision {
        println!(
            "CPU reference, default, {name} intermediates: RMSE {:.5}, bias {:+.5}, SSIM {:.4}",
            e.rmse, e.bias, e.ssim
        );
    }
    gbuffer.destroy(device);
    gpu_mesh.destroy(device);

    // Temporal quality over a camera path, at half the size (ground truth for every frame).
    let temporal = if args.path_frames >= 2 {
        let path_extent = vk::Extent2D { width: (w / 2).max(1), height: (h / 2).max(1) };
        let frames = if args.quick { args.path_frames.min(3) } else { args.path_frames };
        let rays = if args.quick { args.path_rays.min(16) } else { args.path_rays };
        let report = temporal::temporal_study(
            harness,
            view,
            radius,
            path_extent,
            frames,
            rays,
            &args.cache.join("path"),
            temporal::Study::Strafe,
        )?;
        print_temporal(&report);
        Some(report)
    } else {
        None
    };
    Ok(SceneStudy { tag: tag.into(), name: view.name.clone(), width: w, height: h, runs, precision, temporal })
}

/// `--thin`: the thin-geometry study, its table and (with `--json`) its report.
fn thin_study(harness: Harness, args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    use mssao::harness::synthetic;
    let (name, prims, eye, target) = synthetic::thin_railings();
    let view = View {
        name: name.into(),
        mesh: synthetic::cuboid_mesh(&prims),
        eye,
        target,
        radius: args.radius.unwrap_or(1.0),
        load_ms: 0.0,
    };
    let extent = vk::Extent2D { width: 256, height: 256 };
    let frames = if args.quick { args.path_frames.min(3) } else { args.path_frames };
    let rays = if args.quick { args.path_rays.min(16) } else { args.path_rays };
    // Floor and wall are the planes y = 0 and z = 0; everything else is thin.
    let is_thin = |p: Vec3| p.y > 0.01 && p.z > 0.01;
    // Each peer at its default budget (the radius plots').
    let peers: Vec<Peer> = peer_sweep(false)
        .into_iter()
        .filter(|p| {
            matches!(
                p,
                Peer::Blizzard { samples: 16 }
                    | Peer::Hbao { directions: 8, steps: 6 }
                    | Peer::Gtao { slices: 3, steps: 3 }
                    | Peer::Vao { pairs: 8 }
                    | Peer::Sao { taps: 17 }
            )
        })
        .collect();
    println!(
        "\nthin-geometry study: {name} ({} triangles), 256x256, radius {}",
        view.mesh.triangle_count(),
        view.radius
    );
    let report = temporal::temporal_study(
        &harness,
        &view,
        view.radius,
        extent,
        frames,
        rays,
        &args.cache.join("thin"),
        temporal::Study::Thin { is_thin: &is_thin, peers: &peers },
    )?;
    print_temporal(&report);
    if let Some(path) = &args.json {
        let o = json!({
            "device": harness.device_name(),
            "cpu": mssao::harness::cpu_model(),
            "scene": name,
            "temporal": temporal_json(&report),
        });
        std::fs::write(path, serde_json::to_string_pretty(&o)?)?;
        println!("wrote {}", path.display());
    }
    drop(harness.finish());
    Ok(())
}

/// The temporal study's report as JSON.
fn temporal_json(t: &temporal::TemporalReport) -> serde_json::Value {
    json!({
        "width": t.width, "height": t.height, "frames": t.frames, "rays": t.rays,
        "ground_truth_flicker": t.ground_truth_flicker, "ground_truth_raw_flicker": t.ground_truth_raw_flicker,
        "ground_truth_std_error": t.ground_truth_std_error,
        "static_texels": t.static_texels, "disoccluded_texels": t.disoccluded_texels,
        "thin": t.thin.as_ref().map(|sets| sets.iter().zip(["mask", "thin geometry"]).map(|(n, set)| json!({
            "set": set, "texels": n.texels, "reprojected": n.reprojected,
            "ground_truth_flicker": n.flicker, "ground_truth_raw_flicker": n.raw_flicker,
            "ground_truth_std_error": n.std_error,
        })).collect::<Vec<_>>()),
        "rows": t.rows.iter().map(|r| json!({
            "config": r.config, "flicker": r.flicker, "flicker_ratio": r.flicker_ratio,
            "static_error": r.static_error, "static_rmse": r.static_rmse, "disocclusion_error": r.disocclusion_error,
            "thin": r.thin.as_ref().map(|sets| sets.iter().map(|m| json!({
                "flicker": m.flicker, "flicker_ratio": m.flicker_ratio, "rmse": m.rmse, "bias": m.bias,
            })).collect::<Vec<_>>()),
        })).collect::<Vec<_>>(),
    })
}

fn print_temporal(report: &temporal::TemporalReport) {
    println!(
        "\ntemporal study: {} frames at {}x{}, ground truth {} rays (mean standard error {:.4}), {} static and {} newly visible texels",
        report.frames, report.width, report.height, report.rays, report.ground_truth_std_error, report.static_texels, report.disoccluded_texels
    );
    let or_dash = |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    println!(
        "ground truth's own RMS change {} (before removing its noise: {:.5})",
        or_dash(report.ground_truth_flicker, 5),
        report.ground_truth_raw_flicker
    );
    println!(
        "{:<42} {:>12} {:>12} {:>14} {:>12} {:>16}",
        "filter", "RMS change", "vs truth's", "static |err|", "static RMSE", "uncovered |err|"
    );
    for r in &report.rows {
        println!(
            "{:<42} {:>12.5} {:>12} {:>14.4} {:>12.4} {:>16.4}",
            r.config,
            r.flicker,
            or_dash(r.flicker_ratio, 3),
            r.static_error,
            r.static_rmse,
            r.disocclusion_error
        );
    }
    if let Some(sets) = &report.thin {
        for (k, (what, truth)) in ["near thin geometry (the mask)", "on thin geometry"].iter().zip(sets).enumerate() {
            println!(
                "\n{what}: {} texels over the path, {} with a same-surface history tap; ground truth's own RMS change {} (before removing its noise: {:.5}), its mean standard error {:.4}",
                truth.texels,
                truth.reprojected,
                or_dash(truth.flicker, 5),
                truth.raw_flicker,
                truth.std_error
            );
            println!("{:<42} {:>12} {:>12} {:>12} {:>12}", what, "RMS change", "vs truth's", "RMSE", "bias");
            for r in &report.rows {
                let m = r.thin.as_ref().map(|m| m[k]);
                println!(
                    "{:<42} {:>12} {:>12} {:>12} {:>12}",
                    r.config,
                    or_dash(m.map(|m| m.flicker), 5),
                    or_dash(m.and_then(|m| m.flicker_ratio), 3),
                    or_dash(m.map(|m| m.rmse), 4),
                    m.map_or("-".to_string(), |m| format!("{:+.4}", m.bias))
                );
            }
        }
    }
}

/// Every MSSAO configuration and every peer at `radius` on the G-buffer, timed in interleaved
/// rounds and scored against the ground truth (and the height-field reference) at that radius.
#[allow(clippy::too_many_arguments)]
fn evaluate_radius(
    harness: &Harness,
    args: &Args,
    view: &View,
    camera: &Camera,
    gbuffer: &mut GBufferPass,
    g: &GBuffer,
    floor: &FloorPass,
    peer_passes: &PeerSsao,
    radius: f32,
) -> Result<(RadiusRun, GroundTruth), Box<dyn std::error::Error>> {
    let device = &harness.device;
    let extent = gbuffer.depth.extent;
    let (w, h) = (extent.width, extent.height);
    let constants_inputs = gbuffer.inputs(0, *camera, None);
    let fc = frame_at_radius(radius, extent, &constants_inputs)?;
    let surface = g.surface_mask(&fc);
    let start = std::time::Instant::now();
    let label = format!("radius {radius}");
    let request = TraceRequest::main_image(view, &label, (g, &fc, camera), radius, args.rays);
    let (gt, cached) = ground_truth(&args.cache, &request)?;
    let gt_error = gt.mean_std_error(&surface);
    println!(
        "\nradius {radius}: ground truth {} rays per texel, mean standard error {gt_error:.4}, {} in {:.1} s",
        gt.rays,
        if cached { "from the cache" } else { "traced" },
        start.elapsed().as_secs_f64()
    );
    let compare = |ao: &[f32], truth: &[f32]| metrics::compare(ao, truth, &surface, w as usize, h as usize);
    let height_field = if args.height_field_steps > 0 {
        let thickness = args.height_field_thickness * radius;
        let reference =
            height_field_reference(&args.cache.join("height-field"), &request, thickness, args.height_field_steps)?;
        Some(reference)
    } else {
        None
    };
    let screen_limit = height_field.as_ref().map(|r| compare(&r.ao, &gt.ao));
    if let Some(limit) = &screen_limit {
        println!(
            "height-field reference (thickness {} d_max) against the ground truth: RMSE {:.4}, bias {:+.4}",
            args.height_field_thickness, limit.rmse, limit.bias
        );
    }
    let images = args.images.as_ref().map(|dir| dir.join(format!("r{radius}")));
    if let Some(dir) = &images {
        std::fs::create_dir_all(dir)?;
        let accessibility: Vec<f32> = gt.ao.iter().map(|v| 1.0 - v).collect();
        output::write_png_gray(&dir.join("ground-truth.png"), w, h, &accessibility)?;
    }

    let ctx = DeviceContext::new(&harness.instance, harness.physical_device, device);
    let mut configs = configurations(radius, args.quick);
    if !args.only.is_empty() {
        configs.retain(|(label, _)| args.only.iter().any(|part| label.contains(part.as_str())));
    }
    let mut modules = Vec::new();
    for (_, settings) in &configs {
        modules.push(Mssao::new(&ctx, &mssao::harness::raster::module_config(extent, *settings))?);
    }
    let peers = peer_sweep(args.quick);
    // Each round times every configuration, every peer and the floor once, so that the machine's
    // drift (20-40% over minutes on this VM) falls on all of them alike. Two warm-up rounds.
    let mut module_times: Vec<Vec<Vec<(String, f64)>>> = vec![Vec::new(); modules.len()];
    let mut peer_times: Vec<Vec<PeerTimes>> = vec![Vec::new(); peers.len()];
    let mut peer_ao: Vec<Vec<f32>> = vec![Vec::new(); peers.len()];
    let mut floor_ms = Vec::new();
    let bar = progress_bar((args.frames + 2) as u64, &format!("{}, radius {radius}, timing rounds", view.name));
    for round in 0..args.frames + 2 {
        for (module, times) in modules.iter_mut().zip(&mut module_times) {
            // A still camera after the first round, as an engine's steady state: the module then
            // leaves out the levels no texel reaches (the output is the same either way).
            let inputs = gbuffer.inputs(0, *camera, (round > 0).then_some(*camera));
            harness.one_shot(|cmd| module.record(cmd, &inputs))??;
            gbuffer.module_recorded();
            let timings = module.timings(0)?.ok_or("no timestamps")?;
            if round >= 2 {
                times.push(timings.into_iter().map(|t| (t.name, t.ms)).collect());
            }
        }
        // The peers read the G-buffer as the modules left it (compute-sampled).
        for (i, peer) in peers.iter().enumerate() {
            let times = peer_passes.run(harness, &fc.constants, *peer)?;
            if round >= 2 {
                peer_times[i].push(times);
            }
            if round == args.frames + 1 {
                peer_ao[i] = peer_passes.read_output(harness)?;
            }
        }
        let ms = floor.run(harness)?;
        if round >= 2 {
            floor_ms.push(ms);
        }
        bar.inc(1);
    }
    bar.finish();
    let mut entries = Vec::new();
    for (((label, _), module), times) in configs.iter().zip(modules).zip(module_times) {
        let out = harness.read_image(module.output_image(), 2, ImageAccess::COMPUTE_SAMPLED)?;
        let ao: Vec<f32> =
            out.chunks_exact(2).map(|b| mssao::reference::f16_to_f32(u16::from_le_bytes([b[0], b[1]]))).collect();
        if let Some(dir) = &images {
            write_images(dir, &format!("MSSAO {label}"), (w, h), &ao, &gt.ao)?;
        }
        let names: Vec<String> = times[0].iter().map(|(name, _)| name.clone()).collect();
        let passes = names
            .iter()
            .enumerate()
            .map(|(k, name)| (name.clone(), median(times.iter().map(|round| round[k].1).collect())))
            .collect();
        entries.push(Entry {
            method: "MSSAO".into(),
            label: label.clone(),
            config: format!("{label}; {}, {} dispatched", module.levels().reason, module.levels_dispatched()),
            ms: median(times.iter().map(|round| round.iter().map(|(_, ms)| ms).sum()).collect()),
            passes,
            error: compare(&ao, &gt.ao),
            screen_error: height_field.as_ref().map(|r| compare(&ao, &r.ao)),
            bytes_per_pixel: module.memory_bytes() as f64 / f64::from(w * h),
        });
        module.destroy();
    }
    for ((peer, times), ao) in peers.iter().zip(peer_times).zip(&peer_ao) {
        if let Some(dir) = &images {
            write_images(dir, &format!("{} {}", peer.name(), peer.config()), (w, h), ao, &gt.ao)?;
        }
        let label = format!("{}, {}", peer.config(), peer.filter());
        entries.push(Entry {
            method: peer.name().into(),
            config: label.clone(),
            label,
            ms: median(times.iter().map(|t| t.raw + t.blur).collect()),
            passes: vec![
                (peer.name().to_lowercase(), median(times.iter().map(|t| t.raw).collect())),
                ("blur".to_string(), median(times.iter().map(|t| t.blur).collect())),
            ],
            error: compare(ao, &gt.ao),
            screen_error: height_field.as_ref().map(|r| compare(ao, &r.ao)),
            bytes_per_pixel: peer.bytes_per_pixel(),
        });
    }
    let floor_median = median(floor_ms);

    println!(
        "\n{:<8} {:<34} {:>9} {:>8} {:>8} {:>8} {:>7} {:>11} {:>6}",
        "method", "config", "ms", "RMSE", "bias", "max", "SSIM", "vs screen", "B/px"
    );
    for e in &entries {
        let config: String = e.label.chars().take(34).collect();
        let screen = e.screen_error.map_or("-".to_string(), |s| format!("{:.4}", s.rmse));
        println!(
            "{:<8} {:<34} {:>9.2} {:>8.4} {:>8.4} {:>8.4} {:>7.4} {:>11} {:>6.2}",
            e.method,
            config,
            e.ms,
            e.error.rmse,
            e.error.bias,
            e.error.max_error,
            e.error.ssim,
            screen,
            e.bytes_per_pixel
        );
    }
    println!("floor pass: {floor_median:.2} ms; ground truth's own mean standard error {gt_error:.4}");
    let texels = surface.iter().filter(|&&s| s).count();
    let run = RadiusRun {
        scale: 1.0,
        radius,
        entries,
        floor_ms: floor_median,
        gt_rays: gt.rays,
        gt_error,
        texels,
        screen_limit,
        thickness_over_radius: args.height_field_thickness,
    };
    Ok((run, gt))
}
