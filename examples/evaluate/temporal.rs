//! Temporal quality over a camera path: flicker on static geometry and the error where the path
//! uncovers surfaces, with and without the module's temporal filter. With `--thin`, the same
//! study on the thin-railings scene over a sub-texel path, with the peers beside the module and
//! the flicker and error measured near the thin geometry.

use ash::vk;
use glam::{Vec3, Vec4Swizzles};
use mssao::frame::FrameSequence;
use mssao::harness::peers::{Peer, PeerSsao};
use mssao::harness::raster::{GBufferPass, GpuMesh};
use mssao::harness::views::{self, View};
use mssao::harness::Harness;
use mssao::reference::CpuFrame;
use mssao::reference::GBuffer;
use mssao::{Camera, DeviceContext, HistoryTaps, ImageAccess, Mssao, OutputValue, Preset, Settings};

/// What the path study measured for one setting of the filter.
pub struct TemporalRow {
    pub config: String,
    /// RMS of AO_t(p) - AO_t-1(p reprojected) over texels visible in both frames.
    pub flicker: f64,
    /// `flicker` over the ground truth's own (noise-corrected) change on the same texels.
    pub flicker_ratio: Option<f64>,
    /// Mean |AO - ground truth| on texels newly visible in their frame.
    pub disocclusion_error: f64,
    /// Mean |AO - ground truth| on texels visible in both frames.
    pub static_error: f64,
    /// RMS of AO - ground truth on texels visible in both frames.
    pub static_rmse: f64,
    /// The thin study's measures: on the mask (near thin geometry), then on the thin geometry
    /// alone.
    pub thin: Option<[ThinMeasure; 2]>,
}

/// A series' temporal change and error on a set of texels of the thin study.
#[derive(Clone, Copy)]
pub struct ThinMeasure {
    /// RMS change against the previous frame resampled at the reprojected point.
    pub flicker: f64,
    /// `flicker` over the ground truth's own (noise-corrected) change on the same texels.
    pub flicker_ratio: Option<f64>,
    /// RMS of AO - ground truth, every frame.
    pub rmse: f64,
    /// Mean of AO - ground truth, every frame: above 0 over-occludes.
    pub bias: f64,
}

/// The ground truth on a set of texels of the thin study.
pub struct ThinTruth {
    /// Texels of the set (per frame, summed over the path), and those of them with a
    /// same-surface history tap in the previous frame.
    pub texels: usize,
    pub reprojected: usize,
    /// The ground truth's own RMS change on them, its noise removed (`None`: hidden by it), and
    /// before.
    pub flicker: Option<f64>,
    pub raw_flicker: f64,
    /// Its mean standard error on them.
    pub std_error: f64,
}

/// The study's set-up and results.
pub struct TemporalReport {
    pub width: u32,
    pub height: u32,
    pub frames: usize,
    pub rays: u32,
    /// The ground truth's own RMS change, its Monte Carlo noise removed: the geometry's true
    /// change under the moving camera (resampling at the reprojected texel included).
    /// `None` when its noise hides it.
    pub ground_truth_flicker: Option<f64>,
    /// The same before the noise is removed.
    pub ground_truth_raw_flicker: f64,
    pub ground_truth_std_error: f64,
    /// Texels visible in consecutive frames, and newly visible ones, over the whole path.
    pub static_texels: usize,
    pub disoccluded_texels: usize,
    pub rows: Vec<TemporalRow>,
    /// The thin study's ground truth on its mask (near thin geometry) and on the thin geometry
    /// alone.
    pub thin: Option<[ThinTruth; 2]>,
}

/// Which camera path, and what is measured on it.
#[derive(Clone, Copy)]
pub enum Study<'a> {
    /// Any scene: the view strafed by 1% of its distance per frame; the module alone.
    Strafe,
    /// The thin-railings scene: a sub-texel path, the peers beside the module, the flicker and
    /// error near the texels whose world point `is_thin` holds.
    Thin { is_thin: &'a dyn Fn(Vec3) -> bool, peers: &'a [Peer] },
}

/// Texels of the thin study's mask: those within this many texels (Chebyshev) of a texel on
/// thin geometry, the thin texels included: the poles, railings and wires and the wall and floor
/// they occlude, where their AO changes fastest.
pub const THIN_MASK_TEXELS: i32 = 3;

/// The thin study's path in frame `t`: the eye and target moved together, per frame 0.35 of a
/// texel sideways and 0.15 of a texel up at the poles' distance (6 units, a texel 0.0271 wide at
/// 256x256): every pole and railing crosses texel boundaries at a different frame.
pub fn thin_path_at(view: &View, t: usize, texel: f32) -> (Vec3, Vec3) {
    let step = Vec3::new(0.35 * texel, 0.15 * texel, 0.0) * t as f32;
    (view.eye + step, view.target + step)
}

/// The eye and target of frame `t`: the view's strafed sideways by 1% of their distance per
/// frame, so that foreground edges uncover what lies behind them.
fn path_at(view: &View, t: usize) -> (Vec3, Vec3) {
    let forward = view.target - view.eye;
    let side = forward.cross(Vec3::Y).normalize_or(Vec3::X) * (0.01 * forward.length() * t as f32);
    (view.eye + side, view.target + side)
}

/// One frame of the path: its G-buffer, constants, ground truth and each filter's output.
struct PathFrame {
    camera: Camera,
    g: GBuffer,
    fc: CpuFrame,
    truth: Vec<f32>,
    truth_std_error: Vec<f32>,
    /// Each module's output, then each peer's.
    outputs: Vec<Vec<f32>>,
    /// The thin study's texels on thin geometry and its mask (those near them).
    thin: Option<(Vec<bool>, Vec<bool>)>,
}

/// Where texel `p` of `frame` was in `previous`: `Some(q)` when it was visible there (on
/// screen and within 1% of the depth found there), `None` when newly visible.
fn reproject(frame: &PathFrame, previous: &PathFrame, p: [i32; 2], d: f32) -> Option<usize> {
    let (at, depth) = previous_screen_point(frame, previous, p, d)?;
    let (w, h) = (previous.g.width as i32, previous.g.height as i32);
    let q = [at.x.floor() as i32, at.y.floor() as i32];
    if q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= h {
        return None;
    }
    let found = previous.g.eye_depth(&previous.fc, q);
    (found != 0.0 && (1.0 - found / depth).abs() < 0.01).then_some((q[1] * w + q[0]) as usize)
}

/// Where the point at texel `p` of `frame` (eye depth `d`) lies on `previous`'s screen, in
/// texels, and its eye depth there; `None` behind that camera.
fn previous_screen_point(frame: &PathFrame, previous: &PathFrame, p: [i32; 2], d: f32) -> Option<(glam::Vec2, f32)> {
    let eye = frame.fc.constants.eye_position(p, 1, d);
    let world = frame.camera.view.inverse() * eye.extend(1.0);
    let prev_eye = previous.camera.view * world;
    let clip = previous.camera.projection * prev_eye;
    if clip.w <= 0.0 {
        return None;
    }
    let ndc = clip.xy() / clip.w;
    let (w, h) = (previous.g.width as f32, previous.g.height as f32);
    Some((glam::Vec2::new((ndc.x * 0.5 + 0.5) * w, (ndc.y * 0.5 + 0.5) * h), -prev_eye.z))
}

/// The previous frame's value at texel `p` of `frame` (eye depth `d`), resampled as the
/// module's history is: the four texels around its reprojected point, bilinearly weighted,
/// those not within 1% of its depth there left out. `values` are the previous frame's; returns
/// the value and the sum of its taps' squared normalised weights times `noise` (each tap's
/// variance), or `None` when no tap is on the same surface.
fn resample_previous(
    frame: &PathFrame,
    previous: &PathFrame,
    p: [i32; 2],
    d: f32,
    values: &[f32],
    noise: Option<&[f32]>,
) -> Option<(f32, f32)> {
    let (point, depth) = previous_screen_point(frame, previous, p, d)?;
    let (w, h) = (previous.g.width as i32, previous.g.height as i32);
    let at = point - 0.5;
    let base = at.floor();
    let f = at - base;
    let (mut sum, mut weights, mut taps) = (0.0f32, 0.0f32, Vec::new());
    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let q = [base.x as i32 + dx, base.y as i32 + dy];
        if q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= h {
            continue;
        }
        let found = previous.g.eye_depth(&previous.fc, q);
        if !(found != 0.0 && (1.0 - found / depth).abs() < 0.01) {
            continue;
        }
        let weight = if dx == 0 { 1.0 - f.x } else { f.x } * if dy == 0 { 1.0 - f.y } else { f.y };
        let i = (q[1] * w + q[0]) as usize;
        sum += weight * values[i];
        weights += weight;
        taps.push((weight, i));
    }
    if weights <= 0.0 {
        return None;
    }
    let variance = noise.map_or(0.0, |n| taps.iter().map(|&(wt, i)| (wt / weights).powi(2) * n[i].powi(2)).sum());
    Some((sum / weights, variance))
}

/// Texels within [`THIN_MASK_TEXELS`] of a texel of `thin`.
fn dilate(thin: &[bool], w: usize, h: usize) -> Vec<bool> {
    let r = THIN_MASK_TEXELS;
    let mut out = vec![false; thin.len()];
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            if !thin[(y * w as i32 + x) as usize] {
                continue;
            }
            for yy in (y - r).max(0)..=(y + r).min(h as i32 - 1) {
                for xx in (x - r).max(0)..=(x + r).min(w as i32 - 1) {
                    out[(yy * w as i32 + xx) as usize] = true;
                }
            }
        }
    }
    out
}

/// Runs the path: `frames` frames at `extent`, the module with its filter on (the default
/// weight) and off, ground truth per frame with `rays` rays (cached under `cache`); with
/// [`Study::Thin`] its path, the peers and the measures near thin geometry.
#[allow(clippy::too_many_arguments)]
pub fn temporal_study(
    harness: &Harness,
    view: &View,
    radius: f32,
    extent: vk::Extent2D,
    frames: usize,
    rays: u32,
    cache: &std::path::Path,
    study: Study,
) -> Result<TemporalReport, Box<dyn std::error::Error>> {
    let device = &harness.device;
    let (w, h) = (extent.width, extent.height);
    // The published estimator on 5 levels, `r_max` 8, interleaved, with 4 finest samples (the
    // Medium preset until 2026-12-19): finest samples and an interleaved grid, where rotating
    // them has samples to add.
    let on = {
        let mut s = Settings::default();
        (s.radius, s.r_max, s.finest_samples, s.interleave) = (radius, 8.0, 4, true);
        s.output = OutputValue::Occlusion;
        s
    };
    // The Medium preset: the horizon estimator on the whole grid, no finest samples; High: its
    // finest lines reach the thin geometry at full resolution.
    let preset = |preset| {
        let mut s = Settings::preset(preset, radius);
        s.output = OutputValue::Occlusion;
        s
    };
    let (medium, high) = (preset(Preset::Medium), preset(Preset::High));
    let filters = [
        ("published + 4 finest, temporal on (weight 0.6)", on),
        ("published + 4 finest, temporal on, rotated samples", {
            let mut s = on;
            s.rotate_samples = true;
            s
        }),
        ("published + 4 finest, temporal on, nearest history", {
            let mut s = on;
            s.history_taps = HistoryTaps::Nearest;
            s
        }),
        ("published + 4 finest, temporal off", {
            let mut s = on;
            s.temporal_weight = None;
            s
        }),
        ("Medium (horizon), temporal on (weight 0.6)", medium),
        ("Medium (horizon), temporal off", {
            let mut s = medium;
            s.temporal_weight = None;
            s
        }),
        ("High (horizon), temporal on (weight 0.6)", high),
        ("High (horizon), temporal off", {
            let mut s = high;
            s.temporal_weight = None;
            s
        }),
    ];
    let ctx = DeviceContext::new(&harness.instance, harness.physical_device, device);
    let mut modules = Vec::new();
    for (_, settings) in filters {
        modules.push(Mssao::new(&ctx, &mssao::harness::raster::module_config(extent, settings))?);
    }
    let gpu_mesh = GpuMesh::new(harness, &view.mesh)?;
    let mut gbuffer = GBufferPass::new(harness, extent, false)?;
    let (peers, is_thin): (&[Peer], Option<&dyn Fn(Vec3) -> bool>) = match study {
        Study::Strafe => (&[], None),
        Study::Thin { is_thin, peers } => (peers, Some(is_thin)),
    };
    let peer_passes =
        if peers.is_empty() { None } else { Some(PeerSsao::new(harness, &gbuffer.depth, &gbuffer.normal)?) };
    // A texel at the poles' distance (6 units) for the thin path.
    let texel = 2.0 * 6.0 * 30f32.to_radians().tan() / h as f32;
    let at = |t: usize| match study {
        Study::Strafe => path_at(view, t),
        Study::Thin { .. } => thin_path_at(view, t, texel),
    };
    let mut path: Vec<PathFrame> = Vec::new();
    let mut std_error = 0.0;
    // One projection for the whole path: the reprojection compares depths across frames.
    let planes = views::clip_planes(view.mesh.bounds(), (0..frames).map(|t| at(t).0), radius);
    for t in 0..frames {
        let (eye, target) = at(t);
        let camera = crate::camera_for(eye, target, w as f32 / h as f32, planes);
        let previous = path.last().map(|f| f.camera);
        harness.one_shot(|cmd| gbuffer.record(device, cmd, &gpu_mesh, &camera))?;
        let mut outputs = Vec::new();
        for module in &mut modules {
            let inputs = gbuffer.inputs(0, camera, previous);
            harness.one_shot(|cmd| module.record(cmd, &inputs))??;
            gbuffer.module_recorded();
            let bytes = harness.read_image(module.output_image(), 2, ImageAccess::COMPUTE_SAMPLED)?;
            outputs.push(
                bytes.chunks_exact(2).map(|b| mssao::reference::f16_to_f32(u16::from_le_bytes([b[0], b[1]]))).collect(),
            );
        }
        let g = gbuffer.read_back(harness)?;
        let fc = CpuFrame::new(
            &{
                let mut s = Settings::default();
                s.radius = radius;
                s
            },
            extent,
            &gbuffer.inputs(0, camera, None),
            FrameSequence::FIRST,
        )?;
        let label = format!("path frame {t}");
        let request = crate::TraceRequest {
            view,
            eye,
            target,
            label: &label,
            g: &g,
            fc: &fc,
            camera: &camera,
            radius,
            rays,
            seed: 1 + t as u64,
        };
        // The peers read the G-buffer as the modules left it (compute-sampled).
        if let Some(passes) = &peer_passes {
            for peer in peers {
                passes.run(harness, &fc.constants, *peer)?;
                outputs.push(passes.read_output(harness)?);
            }
        }
        let (gt, _) = crate::ground_truth(cache, &request)?;
        let surface = g.surface_mask(&fc);
        std_error += gt.mean_std_error(&surface) / frames as f64;
        let thin = is_thin.map(|is_thin| {
            let to_world = camera.view.inverse();
            let thin: Vec<bool> = (0..(w * h) as i32)
                .map(|i| {
                    let p = [i % w as i32, i / w as i32];
                    let d = g.eye_depth(&fc, p);
                    d != 0.0 && is_thin(to_world.transform_point3(fc.constants.eye_position(p, 1, d)))
                })
                .collect();
            let near = dilate(&thin, w as usize, h as usize);
            (thin, near)
        });
        path.push(PathFrame { camera, g, fc, truth: gt.ao, truth_std_error: gt.std_error, outputs, thin });
    }
    if let Some(passes) = peer_passes {
        passes.destroy(device);
    }
    for module in modules {
        module.destroy();
    }
    gbuffer.destroy(device);
    gpu_mesh.destroy(device);

    // Per filter: (squared change, static error, disocclusion error) summed. The ground truth's
    // squared change holds its noise: E[(dT + e_t - e_t-1)^2] = dT^2 + s_t^2 + s_t-1^2.
    let mut names: Vec<String> = filters.iter().map(|(name, _)| name.to_string()).collect();
    names.extend(peers.iter().map(|p| format!("{} {}, {}", p.name(), p.config(), p.filter())));
    let mut sums = vec![[0.0f64; 4]; names.len()];
    let (mut truth_change2, mut truth_noise2, mut statics, mut disoccluded) = (0.0f64, 0.0f64, 0usize, 0usize);
    for pair in path.windows(2) {
        let (previous, frame) = (&pair[0], &pair[1]);
        for y in 0..h as i32 {
            for x in 0..w as i32 {
                let d = frame.g.eye_depth(&frame.fc, [x, y]);
                if d == 0.0 {
                    continue;
                }
                let i = (y * w as i32 + x) as usize;
                match reproject(frame, previous, [x, y], d) {
                    Some(q) => {
                        statics += 1;
                        truth_change2 += f64::from(frame.truth[i] - previous.truth[q]).powi(2);
                        truth_noise2 += f64::from(frame.truth_std_error[i]).powi(2)
                            + f64::from(previous.truth_std_error[q]).powi(2);
                        for (s, (out, prev)) in sums.iter_mut().zip(frame.outputs.iter().zip(&previous.outputs)) {
                            s[0] += f64::from(out[i] - prev[q]).powi(2);
                            s[1] += f64::from((out[i] - frame.truth[i]).abs());
                            s[3] += f64::from(out[i] - frame.truth[i]).powi(2);
                        }
                    }
                    None => {
                        disoccluded += 1;
                        for (s, out) in sums.iter_mut().zip(&frame.outputs) {
                            s[2] += f64::from((out[i] - frame.truth[i]).abs());
                        }
                    }
                }
            }
        }
    }
    let per = |sum: f64, n: usize| if n == 0 { 0.0 } else { sum / n as f64 };
    let corrected = per(truth_change2 - truth_noise2, statics);
    let truth_flicker = (corrected > 0.0).then(|| corrected.sqrt());

    // Near thin geometry: each texel of the mask against the previous frame resampled at its
    // reprojected point as the module's history is (so that a texel on a pole one texel wide
    // is compared with the pole, not with the wall beside it where its nearest texel fell);
    // RMSE on every texel of the mask, every frame.
    // Sets: 0 the mask, 1 the thin geometry alone. Per series and set: squared change, squared
    // error and error summed; for the truth per set: squared change, its noise, standard error,
    // texels, reprojected texels.
    let mut thin_sums = vec![[[0.0f64; 3]; 2]; names.len()];
    let mut truth_sums = [[0.0f64; 3]; 2];
    let mut counts = [[0usize; 2]; 2];
    for (t, frame) in path.iter().enumerate() {
        let Some((thin, near)) = &frame.thin else { continue };
        let previous = t.checked_sub(1).map(|s| &path[s]);
        for y in 0..h as i32 {
            for x in 0..w as i32 {
                let i = (y * w as i32 + x) as usize;
                let d = frame.g.eye_depth(&frame.fc, [x, y]);
                if !near[i] || d == 0.0 {
                    continue;
                }
                let sets: &[usize] = if thin[i] { &[0, 1] } else { &[0] };
                for &k in sets {
                    counts[k][0] += 1;
                    truth_sums[k][2] += f64::from(frame.truth_std_error[i]);
                    for (s, out) in thin_sums.iter_mut().zip(&frame.outputs) {
                        s[k][1] += f64::from(out[i] - frame.truth[i]).powi(2);
                        s[k][2] += f64::from(out[i] - frame.truth[i]);
                    }
                }
                let Some(previous) = previous else { continue };
                let Some((truth_prev, truth_var)) =
                    resample_previous(frame, previous, [x, y], d, &previous.truth, Some(&previous.truth_std_error))
                else {
                    continue;
                };
                let changes: Vec<f64> = frame
                    .outputs
                    .iter()
                    .zip(&previous.outputs)
                    .map(|(out, prev)| {
                        let (v, _) = resample_previous(frame, previous, [x, y], d, prev, None).expect("the same taps");
                        f64::from(out[i] - v).powi(2)
                    })
                    .collect();
                for &k in sets {
                    counts[k][1] += 1;
                    truth_sums[k][0] += f64::from(frame.truth[i] - truth_prev).powi(2);
                    truth_sums[k][1] += f64::from(frame.truth_std_error[i]).powi(2) + f64::from(truth_var);
                    for (s, c) in thin_sums.iter_mut().zip(&changes) {
                        s[k][0] += c;
                    }
                }
            }
        }
    }
    let thin_truth: [ThinTruth; 2] = std::array::from_fn(|k| {
        let corrected = per(truth_sums[k][0] - truth_sums[k][1], counts[k][1]);
        ThinTruth {
            texels: counts[k][0],
            reprojected: counts[k][1],
            flicker: (corrected > 0.0).then(|| corrected.sqrt()),
            raw_flicker: per(truth_sums[k][0], counts[k][1]).sqrt(),
            std_error: per(truth_sums[k][2], counts[k][0]),
        }
    });

    let rows = names
        .iter()
        .zip(sums.iter().zip(&thin_sums))
        .map(|(name, (s, thin))| TemporalRow {
            config: name.clone(),
            flicker: per(s[0], statics).sqrt(),
            flicker_ratio: truth_flicker.map(|t| per(s[0], statics).sqrt() / t),
            disocclusion_error: per(s[2], disoccluded),
            static_error: per(s[1], statics),
            static_rmse: per(s[3], statics).sqrt(),
            thin: is_thin.map(|_| {
                std::array::from_fn(|k| {
                    let flicker = per(thin[k][0], counts[k][1]).sqrt();
                    ThinMeasure {
                        flicker,
                        flicker_ratio: thin_truth[k].flicker.map(|t| flicker / t),
                        rmse: per(thin[k][1], counts[k][0]).sqrt(),
                        bias: per(thin[k][2], counts[k][0]),
                    }
                })
            }),
        })
        .collect();
    Ok(TemporalReport {
        width: w,
        height: h,
        frames,
        rays,
        ground_truth_flicker: truth_flicker,
        ground_truth_raw_flicker: per(truth_change2, statics).sqrt(),
        ground_truth_std_error: std_error,
        static_texels: statics,
        disoccluded_texels: disoccluded,
        rows,
        thin: is_thin.map(|_| thin_truth),
    })
}
