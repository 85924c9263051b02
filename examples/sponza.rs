//! Renders a scene through a G-buffer pass, runs MSSAO on it and writes the AO (EXR and PNG),
//! a sky-lit image, `compare.png` (lit without AO | lit with AO | AO alone) and `timings.json`.
//!
//! `cargo run --release --example sponza` renders the built-in atrium;
//! `--scene ../shared/scenes/sponza_crytek/sponza_crytek.glb --view crytek` a glTF file.

use ash::vk;
use clap::Parser;
use glam::Vec3;
use mssao::harness::output;
use mssao::harness::raster::{self, vulkan_projection, GBufferPass, GpuMesh, Light, LitPass};
use mssao::harness::{views, Harness, HarnessOptions};
use mssao::{Camera, Config, DeviceContext, ImageAccess, Mssao, Preset, Settings};
use std::path::PathBuf;
use std::process::ExitCode;

#[path = "common/cli.rs"]
mod cli;
#[path = "common/scene_args.rs"]
mod scene_args;
use scene_args::SceneArgs;

#[derive(Parser)]
#[command(about = "Render a scene's G-buffer and its MSSAO")]
struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Image size WxH (or N for N x N), each side 1 to 16384.
    #[arg(long, default_value = "1024x1024")]
    size: String,
    /// low, medium, high or ultra.
    #[arg(long, default_value = "medium")]
    preset: String,
    /// Radius of influence in scene units (default: 1/8 of the scene's bounding-box diagonal).
    #[arg(long)]
    radius: Option<f32>,
    /// Frames along a slow orbit (at least 1); the temporal filter works across them.
    #[arg(long, default_value_t = 1)]
    frames: usize,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Reverse-Z depth with an infinite far plane.
    #[arg(long)]
    reverse_z: bool,
    /// Run under the validation layer (slower).
    #[arg(long)]
    validate: bool,
    /// Also write each coarse level's combined AO (`level-N.png`: the running average).
    #[arg(long)]
    debug_levels: bool,
}

fn main() -> ExitCode {
    cli::run(run)
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let extent = cli::parse_size("--size", &args.size)?;
    if args.frames == 0 {
        return Err("--frames must be at least 1: the outputs are the last frame's".into());
    }
    let preset: Preset = args.preset.parse()?;

    if let Some(path) = &args.scene.scene {
        println!("loading {} ...", path.display());
    }
    let view = args.scene.resolve()?;
    let (mesh, eye, target) = (&view.mesh, view.eye, view.target);
    let (lo, hi) = mesh.bounds();
    let scene_name = view.name.clone();
    println!(
        "scene: {scene_name}: {} triangles, {} vertices, bounds {lo:.1}..{hi:.1}, loaded in {:.0} ms",
        mesh.triangle_count(),
        mesh.positions.len(),
        view.load_ms
    );
    let radius = args.radius.unwrap_or_else(|| view.showcase_radius());
    println!("radius of influence: {radius:.2} scene units");
    let settings = {
        let mut s = Settings::preset(preset, radius);
        s.timestamps = true;
        s
    };
    let settings = if args.reverse_z {
        {
            let mut s = settings;
            s.depth = mssao::DepthConvention::Reverse;
            s
        }
    } else {
        settings
    };

    let h = Harness::new(HarnessOptions { validation: args.validate })?;
    println!("device: {}", h.device_and_cpu());
    let gpu_mesh = GpuMesh::new(&h, mesh)?;
    let mut gbuffer = GBufferPass::new(&h, extent, args.reverse_z)?;
    let mut lit = LitPass::new(&h, extent)?;
    let ctx = DeviceContext::new(&h.instance, h.physical_device, &h.device);
    let config = {
        let mut c = Config::new(extent, mssao::harness::raster::DEPTH_FORMAT);
        c.frames_in_flight = 2;
        c.normal_format = Some(mssao::harness::raster::NORMAL_FORMAT);
        c.output_access = ImageAccess::FRAGMENT_SAMPLED;
        c.settings = settings;
        c
    };
    let mut module = Mssao::new(&ctx, &config)?;
    println!(
        "mssao: {} ({} bytes of GPU memory, {:.2} per pixel)",
        module.levels().reason,
        module.memory_bytes(),
        module.memory_bytes() as f64 / (extent.width as f64 * extent.height as f64)
    );

    let aspect = extent.width as f32 / extent.height as f32;
    let orbit_eye = |frame: usize| target + glam::Quat::from_rotation_y(frame as f32 * 0.01) * (eye - target);
    // One projection for the whole orbit, so that the temporal filter sees one depth mapping.
    let planes = views::clip_planes(mesh.bounds(), (0..args.frames).map(orbit_eye), radius);
    println!("clip planes: near {:.4}, far {:.2}", planes.near, planes.far);
    let projection = vulkan_projection(60f32.to_radians(), aspect, planes.near, planes.far, args.reverse_z);
    let orbit = |frame: usize| Camera { view: glam::Mat4::look_at_rh(orbit_eye(frame), target, Vec3::Y), projection };
    let light = Light::SKY;
    // Pass name -> per-frame ms, in the order the passes run.
    let mut timings: Vec<(String, Vec<f64>)> = Vec::new();
    let mut add_timing = |name: &str, ms: f64| match timings.iter_mut().find(|(n, _)| n == name) {
        Some((_, v)) => v.push(ms),
        None => timings.push((name.to_string(), vec![ms])),
    };
    let mut previous = None;
    // Two timestamps around the G-buffer pass: the engine's own cost, for comparison.
    let query_info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2);
    let gbuffer_queries = unsafe { h.device.create_query_pool(&query_info, None) }?;
    println!("rendering {} frame(s) at {}x{}", args.frames, extent.width, extent.height);
    for frame in 0..args.frames {
        let camera = orbit(frame);
        // The lit pass needs a light in eye space.
        let eye_light = light.in_eye_space(camera.view);
        // The G-buffer goes in its own submission: on lavapipe, rasterisation left pending in
        // the same command buffer is finished inside later compute timestamps and skews them.
        h.one_shot(|cmd| {
            unsafe {
                h.device.cmd_reset_query_pool(cmd, gbuffer_queries, 0, 2);
                h.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::TOP_OF_PIPE, gbuffer_queries, 0);
            }
            gbuffer.record(&h.device, cmd, &gpu_mesh, &camera);
            unsafe { h.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_GRAPHICS, gbuffer_queries, 1) };
        })?;
        let output = h.one_shot(|cmd| -> mssao::Result<()> {
            let output = module.record(cmd, &gbuffer.inputs(0, camera, previous))?;
            gbuffer.module_recorded();
            lit.record(&h.device, cmd, output.view, &mut gbuffer, &eye_light);
            Ok(())
        })?;
        output?;
        previous = Some(camera);
        add_timing("g-buffer (engine)", h.elapsed_ms(gbuffer_queries)?);
        if let Some(t) = module.timings(0)? {
            for pass in t {
                add_timing(&pass.name, pass.ms);
            }
        }
        if args.frames > 1 {
            let done = (frame + 1) * 30 / args.frames;
            eprint!("\r[{}{}] frame {}/{}", "#".repeat(done), " ".repeat(30 - done), frame + 1, args.frames);
        }
    }
    if args.frames > 1 {
        eprintln!();
    }

    std::fs::create_dir_all(&args.out)?;
    let ao_image = module.output_image();
    let ao: Vec<f32> = h
        .read_image(ao_image, 2, ImageAccess::FRAGMENT_SAMPLED)?
        .chunks_exact(2)
        .map(|b| mssao::reference::f16_to_f32(u16::from_le_bytes([b[0], b[1]])))
        .collect();
    output::write_exr_gray(&args.out.join("ao.exr"), extent.width, extent.height, &ao)?;
    output::write_png_gray(&args.out.join("ao.png"), extent.width, extent.height, &ao)?;
    let lit_rgba = h.read_image(&lit.image, 4, lit.image_access())?;
    output::write_png_rgba(&args.out.join("lit.png"), extent.width, extent.height, &lit_rgba)?;
    // The same frame lit with accessibility 1 everywhere: the left panel of the comparison.
    let unoccluded = raster::unoccluded_image(&h, extent)?;
    let last_light = light.in_eye_space(orbit(args.frames - 1).view);
    h.one_shot(|cmd| lit.record(&h.device, cmd, unoccluded.view, &mut gbuffer, &last_light))?;
    let unlit_rgba = h.read_image(&lit.image, 4, lit.image_access())?;
    unoccluded.destroy(&h.device);
    let ao_rgba: Vec<u8> =
        ao.iter().flat_map(|v| [(v.clamp(0.0, 1.0) * 255.0).round() as u8; 3].into_iter().chain([255])).collect();
    let (compare, compare_width, compare_height) =
        side_by_side(&[&unlit_rgba, &lit_rgba, &ao_rgba], extent.width, extent.height);
    output::write_png_rgba(&args.out.join("compare.png"), compare_width, compare_height, &compare)?;
    if args.debug_levels {
        for (i, image) in module.debug_images().level_ao.iter().enumerate() {
            // (max, average, count) in RGBA16F; write the accessibility of the running average.
            let texels = h.read_image(image, 8, ImageAccess::COMPUTE_STORAGE)?;
            let average: Vec<f32> = texels
                .chunks_exact(8)
                .map(|t| 1.0 - mssao::reference::f16_to_f32(u16::from_le_bytes([t[2], t[3]])))
                .collect();
            let name = format!("level-{}.png", i + 1);
            output::write_png_gray(&args.out.join(&name), image.extent.width, image.extent.height, &average)?;
        }
    }

    let medians: Vec<(String, f64)> = timings
        .into_iter()
        .map(|(k, mut v)| {
            v.sort_by(f64::total_cmp);
            (k, v[v.len() / 2])
        })
        .collect();
    let total: f64 = medians.iter().filter(|(k, _)| !k.starts_with("g-buffer")).map(|(_, v)| v).sum();
    println!("ms per pass (median of {} frames):", args.frames);
    for (name, ms) in &medians {
        println!("  {name:>18}: {ms:8.3}");
    }
    println!("  {:>18}: {total:8.3}", "MSSAO total");
    let json = serde_json::json!({
        "device": h.device_name(), "cpu": mssao::harness::cpu_model(), "scene": scene_name, "width": extent.width, "height": extent.height,
        "levels": module.levels().count, "frames": args.frames, "passes_ms": medians.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect::<serde_json::Map<String, serde_json::Value>>(), "total_ms": total,
    });
    std::fs::write(args.out.join("timings.json"), serde_json::to_string_pretty(&json)?)?;
    println!("wrote {}/ao.exr, ao.png, lit.png, compare.png, timings.json", args.out.display());

    unsafe { h.device.destroy_query_pool(gbuffer_queries, None) };
    module.destroy();
    lit.destroy(&h.device);
    gbuffer.destroy(&h.device);
    gpu_mesh.destroy(&h.device);
    let messages = h.finish();
    if args.validate && !messages.is_empty() {
        for m in &messages {
            eprintln!("{m}");
        }
        return Err(format!("validation reported {} messages", messages.len()).into());
    }
    Ok(())
}

/// Widest panel of `compare.png`: larger images are shrunk by a whole factor.
const MAX_PANEL_WIDTH: u32 = 512;

/// `panels` (RGBA8, `width` x `height` each) side by side, each shrunk by the least whole
/// factor that makes it at most [`MAX_PANEL_WIDTH`] wide (a box filter, dropping the last
/// rows and columns that do not fill a box); returns the image and
/// its size.
fn side_by_side(panels: &[&[u8]], width: u32, height: u32) -> (Vec<u8>, u32, u32) {
    let factor = width.div_ceil(MAX_PANEL_WIDTH);
    let (panel_width, out_height) = ((width / factor).max(1), (height / factor).max(1));
    let out_width = panel_width * panels.len() as u32;
    let mut out = vec![0u8; (out_width * out_height * 4) as usize];
    for (p, panel) in panels.iter().enumerate() {
        for y in 0..out_height {
            for x in 0..panel_width {
                let mut sum = [0u32; 4];
                for sy in y * factor..(y + 1) * factor {
                    for sx in x * factor..(x + 1) * factor {
                        let i = ((sy * width + sx) * 4) as usize;
                        for (c, total) in sum.iter_mut().enumerate() {
                            *total += u32::from(panel[i + c]);
                        }
                    }
                }
                let texels = factor * factor;
                let o = ((y * out_width + p as u32 * panel_width + x) * 4) as usize;
                for c in 0..4 {
                    out[o + c] = ((sum[c] + texels / 2) / texels) as u8;
                }
            }
        }
    }
    (out, out_width, out_height)
}
