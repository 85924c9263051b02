//! Temporal quality over a camera path: flicker on static geometry and the error where the path
//! uncovers surfaces, with and without the module's temporal filter.

use ash::vk;
use glam::{Vec3, Vec4Swizzles};
use mssao::frame::FrameSequence;
use mssao::harness::raster::{GBufferPass, GpuMesh};
use mssao::harness::views::{self, View};
use mssao::harness::Harness;
use mssao::reference::CpuFrame;
use mssao::reference::GBuffer;
use mssao::{Camera, DeviceContext, ImageAccess, Mssao, OutputValue, Preset, Settings};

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
    outputs: Vec<Vec<f32>>,
}

/// Where texel `p` of `frame` was in `previous`: `Some(q)` when it was visible there (on
/// screen and within 1% of the depth found there), `None` when newly visible.
fn reproject(frame: &PathFrame, previous: &PathFrame, p: [i32; 2], d: f32) -> Option<usize> {
    let eye = frame.fc.constants.eye_position(p, 1, d);
    let world = frame.camera.view.inverse() * eye.extend(1.0);
    let prev_eye = previous.camera.view * world;
    let clip = previous.camera.projection * prev_eye;
    if clip.w <= 0.0 {
        return None;
    }
    let ndc = clip.xy() / clip.w;
    let (w, h) = (previous.g.width as i32, previous.g.height as i32);
    let q = [((ndc.x * 0.5 + 0.5) * w as f32).floor() as i32, ((ndc.y * 0.5 + 0.5) * h as f32).floor() as i32];
    if q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= h {
        return None;
    }
    let found = previous.g.eye_depth(&previous.fc, q);
    (found != 0.0 && (1.0 - found / -prev_eye.z).abs() < 0.01).then_some((q[1] * w + q[0]) as usize)
}

/// Runs the path: `frames` frames at `extent`, the module with its filter on (the default
/// weight) and off, ground truth per frame with `rays` rays (cached under `cache`).
pub fn temporal_study(
    harness: &Harness,
    view: &View,
    radius: f32,
    extent: vk::Extent2D,
    frames: usize,
    rays: u32,
    cache: &std::path::Path,
) -> Result<TemporalReport, Box<dyn std::error::Error>> {
    let device = &harness.device;
    let (w, h) = (extent.width, extent.height);
    // The Medium preset: 4 finest samples and an interleaved grid, where rotating them has
    // samples to add.
    let on = {
        let mut s = Settings::preset(Preset::Medium, radius);
        s.output = OutputValue::Occlusion;
        s
    };
    let filters = [
        ("Medium, temporal on (weight 0.6)", on),
        ("Medium, temporal on, rotated samples", {
            let mut s = on;
            s.rotate_samples = true;
            s
        }),
        ("Medium, temporal off", {
            let mut s = on;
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
    let mut path: Vec<PathFrame> = Vec::new();
    let mut std_error = 0.0;
    // One projection for the whole path: the reprojection compares depths across frames.
    let planes = views::clip_planes(view.mesh.bounds(), (0..frames).map(|t| path_at(view, t).0), radius);
    for t in 0..frames {
        let (eye, target) = path_at(view, t);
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
        let (gt, _) = crate::ground_truth(cache, &request)?;
        let surface = g.surface_mask(&fc);
        std_error += gt.mean_std_error(&surface) / frames as f64;
        path.push(PathFrame { camera, g, fc, truth: gt.ao, truth_std_error: gt.std_error, outputs });
    }
    for module in modules {
        module.destroy();
    }
    gbuffer.destroy(device);
    gpu_mesh.destroy(device);

    // Per filter: (squared change, static error, disocclusion error) summed. The ground truth's
    // squared change holds its noise: E[(dT + e_t - e_t-1)^2] = dT^2 + s_t^2 + s_t-1^2.
    let mut sums = vec![[0.0f64; 4]; filters.len()];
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
    let rows = filters
        .iter()
        .zip(&sums)
        .map(|((name, _), s)| TemporalRow {
            config: name.to_string(),
            flicker: per(s[0], statics).sqrt(),
            flicker_ratio: truth_flicker.map(|t| per(s[0], statics).sqrt() / t),
            disocclusion_error: per(s[2], disoccluded),
            static_error: per(s[1], statics),
            static_rmse: per(s[3], statics).sqrt(),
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
    })
}
