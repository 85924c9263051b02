//! `--error-breakdown`: where the error of the presets comes from, on the CPU reference (the
//! GPU passes' twin, so no device timing), against the ray-traced ground truth split by the
//! distance of the occluder each ray hits first.
//!
//! Distance bands: each level reaches a screen radius (the finest disc `projected_radius(d, 1)`
//! pixels, level L `projected_radius(d, 2^L) 2^L` pixels); divided by the texel's pixels per
//! eye unit it is an eye-space distance, so band L holds the rays whose first hit lies between
//! level L - 1's reach and level L's, and "beyond" those between the coarsest reach and d_max
//! (what no level samples). The truth splits exactly (rho of each ray's first hit falls in one
//! band). The module is ablated: the same settings with levels 1..N (`Levels::Fixed(k)`); with
//! the horizon estimator the levels add, so k levels minus k - 1 levels is level k - 1's own
//! contribution, and with the published one it is what adding the level changes.
//!
//! Texel classes (full resolution, from the eye depths): open (truth below
//! `metrics::OPEN`) and occluded; near a depth edge (a texel within 2 whose depth differs by more
//! than d_max); thin (along x or y, texels within 3 on both sides lie more than d_max behind:
//! geometry at most 5 texels wide in front of something); behind thin (within 4 texels of a thin
//! texel, not thin, and more than d_max behind it).

use mssao::frame::{FrameInputs, FrameSequence};
use mssao::harness::ground_truth::GroundTruth;
use mssao::harness::metrics;
use mssao::reference::{CpuFrame, GBuffer};
use mssao::{Estimator, Levels, OutputValue, Preset, Settings};

/// What the breakdown reads: the G-buffer, its frame inputs, the truth and its rays' hits.
pub struct Inputs<'a> {
    pub g: &'a GBuffer,
    pub inputs: &'a FrameInputs,
    pub extent: ash::vk::Extent2D,
    pub radius: f32,
    pub truth: &'a GroundTruth,
    /// `rays` hit distances per texel (`Tracer::trace_hit_distances`).
    pub hits: &'a [f32],
    pub rays: u32,
    /// Only the configurations whose label ("Horizon High", ...) contains one of these (all
    /// when empty).
    pub only: &'a [String],
    /// The finest samples of every preset instead of its own, when given.
    pub finest_samples: Option<u32>,
}

const CLASSES: [&str; 6] = ["all", "open", "occluded", "depth edge", "thin", "behind thin"];

/// The texel classes of [`CLASSES`] (after "all") per texel, as bit masks.
fn classes(fc: &CpuFrame, g: &GBuffer, truth: &[f32], radius: f32) -> Vec<u8> {
    let (w, h) = (g.width as i32, g.height as i32);
    let depth = |x: i32, y: i32| g.eye_depth(fc, [x, y]);
    let mut thin = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let d = depth(x, y);
            if d == 0.0 {
                continue;
            }
            // Sky counts as far behind.
            let behind = |q: f32| q == 0.0 || q > d + radius;
            let side = |dx: i32, dy: i32| (1..=3).any(|k| behind(depth(x + k * dx, y + k * dy)));
            thin[(y * w + x) as usize] = (side(1, 0) && side(-1, 0)) || (side(0, 1) && side(0, -1));
        }
    }
    let mut out = vec![0u8; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let d = depth(x, y);
            if d == 0.0 {
                continue;
            }
            let mut c = if truth[i] < metrics::OPEN { 1 << 1 } else { 1 << 2 };
            let (mut edge, mut behind_thin) = (false, false);
            for dy in -4..=4 {
                for dx in -4..=4 {
                    let (qx, qy) = (x + dx, y + dy);
                    if qx < 0 || qy < 0 || qx >= w || qy >= h {
                        continue;
                    }
                    let q = depth(qx, qy);
                    if dx.abs() <= 2 && dy.abs() <= 2 && q != 0.0 && (q - d).abs() > radius {
                        edge = true;
                    }
                    if thin[(qy * w + qx) as usize] && q != 0.0 && d > q + radius {
                        behind_thin = true;
                    }
                }
            }
            if edge {
                c |= 1 << 3;
            }
            if thin[i] {
                c |= 1 << 4;
            } else if behind_thin {
                c |= 1 << 5;
            }
            out[i] = c | 1;
        }
    }
    out
}

/// Squared-error sums of one class.
#[derive(Default, Clone, Copy)]
struct Acc {
    n: f64,
    sum: f64,
    sum2: f64,
    over2: f64,
}

impl Acc {
    fn add(&mut self, e: f64) {
        self.n += 1.0;
        self.sum += e;
        self.sum2 += e * e;
        if e > 0.0 {
            self.over2 += e * e;
        }
    }
    fn rmse(&self) -> f64 {
        (self.sum2 / self.n.max(1.0)).sqrt()
    }
    fn bias(&self) -> f64 {
        self.sum / self.n.max(1.0)
    }
}

/// Prints the breakdown of the presets with both estimators as markdown tables.
pub fn error_breakdown(tag: &str, inp: &Inputs) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = (inp.g.width as usize, inp.g.height as usize);
    let texels = w * h;
    let rays = inp.rays as usize;
    let base_fc = CpuFrame::new(
        &{
            let mut s = Settings::default();
            s.radius = inp.radius;
            s
        },
        inp.extent,
        inp.inputs,
        FrameSequence::FIRST,
    )?;
    let class = classes(&base_fc, inp.g, &inp.truth.ao, inp.radius);
    let depth: Vec<f32> = inp.g.depth.iter().map(|&z| base_fc.constants.eye_depth(z)).collect();
    let total: [usize; CLASSES.len()] = std::array::from_fn(|c| class.iter().filter(|&&m| m & (1 << c) != 0).count());
    println!("\n#### {tag}, {w}x{h}: texel classes");
    println!(
        "{}",
        CLASSES
            .iter()
            .zip(total)
            .map(|(n, t)| format!("{n} {:.1}%", 100.0 * t as f64 / total[0].max(1) as f64))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let rho = |t: f32| if t.is_finite() { (1.0 - t * t / (inp.radius * inp.radius)).max(0.0) } else { 0.0 };
    let mut class_rows = Vec::new();
    let mut band_rows = Vec::new();
    for estimator in [Estimator::Published, Estimator::Horizon] {
        for preset in Preset::ALL {
            let mut settings = super::with_estimator(Settings::preset(preset, inp.radius), estimator);
            settings.temporal_weight = None;
            settings.output = OutputValue::Occlusion;
            if let Some(n) = inp.finest_samples {
                settings.finest_samples = n;
            }
            let levels = match settings.levels {
                Levels::Fixed(l) => l,
                // The levels the module dispatches on this view (from a still camera's second frame).
                _ => {
                    let allowed = settings.choose_levels(inp.extent.width, inp.extent.height).count;
                    let chain = mssao::reference::downsample_chain(&base_fc, inp.g, allowed);
                    mssao::reference::levels_to_dispatch(&base_fc, &chain)
                }
            };
            let label = format!("{estimator:?} {preset:?}");
            if !inp.only.is_empty() && !inp.only.iter().any(|part| label.contains(part.as_str())) {
                continue;
            }
            // The ablation: k = 1..levels levels (at least 2 without finest samples).
            let first = if settings.finest_samples == 0 { 2 } else { 1 };
            let mut outs: Vec<Option<Vec<f32>>> = vec![None; levels as usize + 1];
            for k in first..=levels {
                let mut s = settings;
                s.levels = Levels::Fixed(k);
                let fc = CpuFrame::new(&s, inp.extent, inp.inputs, FrameSequence::FIRST)?;
                outs[k as usize] = Some(mssao::reference::run_frame(&fc, inp.g, k, &[]).output);
            }
            let fc = CpuFrame::new(&settings, inp.extent, inp.inputs, FrameSequence::FIRST)?;
            let full = outs[levels as usize].as_ref().expect("the full run");
            // Reach of level L in eye units at depth d (0 for a finest level with no samples).
            let reach = |d: f32, level: u32| -> f32 {
                let pixels_per_unit = 0.5 * fc.constants.height * fc.constants.proj_11.abs() / d;
                let pixels = if level == 0 {
                    if settings.finest_samples == 0 {
                        0.0
                    } else {
                        fc.constants.projected_radius(d, 1)
                    }
                } else {
                    fc.constants.projected_radius(d, 1 << level) * (1 << level) as f32
                };
                (pixels / pixels_per_unit).min(inp.radius)
            };
            // Classes x (error of the full result).
            let mut acc = [Acc::default(); CLASSES.len()];
            // Bands 0..levels and beyond: truth's mean, the module's increment's mean, the
            // increment's error, and the cumulative result's error against the truth within reach.
            let bands = levels as usize + 1;
            let mut truth_band = vec![[0.0f64; CLASSES.len()]; bands];
            let mut module_band = vec![[0.0f64; CLASSES.len()]; bands];
            let mut band_err = vec![Acc::default(); bands];
            let mut cumulative_err = vec![Acc::default(); bands];
            for i in 0..texels {
                let d = depth[i];
                if d == 0.0 || class[i] == 0 {
                    continue;
                }
                let e = f64::from(full[i]) - f64::from(inp.truth.ao[i]);
                for (c, a) in acc.iter_mut().enumerate() {
                    if class[i] & (1 << c) != 0 {
                        a.add(e);
                    }
                }
                let edges: Vec<f32> = (0..levels).map(|l| reach(d, l)).collect();
                let mut tb = vec![0.0f64; bands];
                for &t in &inp.hits[i * rays..(i + 1) * rays] {
                    if !t.is_finite() {
                        continue;
                    }
                    let band = edges.iter().position(|&edge| t < edge).unwrap_or(levels as usize);
                    tb[band] += f64::from(rho(t));
                }
                let mut below = 0.0f64;
                let mut truth_within = 0.0f64;
                for b in 0..bands {
                    let t = tb[b] / rays as f64;
                    truth_within += t;
                    // Band b is level b's (b < levels): the run with b + 1 levels.
                    let (m, cumulative) = if b < levels as usize {
                        let now = outs[b + 1].as_ref().map_or(0.0, |o| f64::from(o[i]));
                        (now - below, now)
                    } else {
                        (0.0, below)
                    };
                    below = cumulative;
                    for c in 0..CLASSES.len() {
                        if class[i] & (1 << c) != 0 {
                            truth_band[b][c] += t;
                            module_band[b][c] += m;
                        }
                    }
                    band_err[b].add(m - t);
                    cumulative_err[b].add(cumulative - truth_within);
                }
            }
            let n = acc[0].n.max(1.0);
            class_rows.push(format!(
                "| {label} | {} |",
                acc.iter()
                    .map(|a| format!(
                        "{:.4} / {:+.4} / {:.0}%",
                        a.rmse(),
                        a.bias(),
                        100.0 * a.sum2 / acc[0].sum2.max(1e-30)
                    ))
                    .collect::<Vec<_>>()
                    .join(" | ")
            ));
            let sign =
                format!("over-occlusion {:.0}% of the squared error", 100.0 * acc[0].over2 / acc[0].sum2.max(1e-30));
            for b in 0..bands {
                let band = if b == 0 {
                    "finest".to_string()
                } else if b < levels as usize {
                    format!("level {b}")
                } else {
                    "beyond".to_string()
                };
                band_rows.push(format!(
                    "| {label} | {band} | {:.4} | {:.4} | {:+.4} | {:.4} | {:.4} | {:+.4} / {:+.4} |{}",
                    truth_band[b][0] / n,
                    module_band[b][0] / n,
                    band_err[b].bias(),
                    band_err[b].rmse(),
                    cumulative_err[b].rmse(),
                    (module_band[b][1] - truth_band[b][1]) / (total[1].max(1) as f64),
                    (module_band[b][2] - truth_band[b][2]) / (total[2].max(1) as f64),
                    if b == 0 { format!(" {sign}") } else { String::new() },
                ));
            }
        }
    }
    println!("\n#### {tag}: RMSE / bias / share of the squared error, by texel class");
    println!("| config | {} |", CLASSES.join(" | "));
    println!("|---|{}", "---|".repeat(CLASSES.len()));
    for r in &class_rows {
        println!("{r}");
    }
    println!("\n#### {tag}: by distance band (truth: rays whose first hit lies in the band's eye distances)");
    println!("| config | band | truth mean | module mean | band bias | band RMSE | RMSE within reach | band bias open / occluded | sign |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in &band_rows {
        println!("{r}");
    }
    Ok(())
}
