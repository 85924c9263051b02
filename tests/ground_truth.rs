//! The ray-traced ground truth against the AO definition's closed form.

use glam::{Mat4, Vec3};
use mssao::harness::ground_truth::{HeightField, TraceSettings, Tracer};
use mssao::harness::raster::Mesh;
use mssao::harness::synthetic::{self as scene, Prim};

fn quad(y: f32, up: bool, half: f32) -> Mesh {
    let n = if up { Vec3::Y } else { Vec3::NEG_Y };
    Mesh {
        positions: vec![
            Vec3::new(-half, y, -half),
            Vec3::new(half, y, -half),
            Vec3::new(half, y, half),
            Vec3::new(-half, y, half),
        ],
        normals: vec![n; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

/// The gap between the two planes and the radius of influence of the tests between them.
const GAP: f32 = 0.5;
const DMAX: f32 = 1.0;

/// Two parallel planes GAP apart (a floor and a ceiling), their tracer, and a camera between
/// them looking along them, with its `w` x `h` G-buffer and CPU constants at radius DMAX.
struct TwoPlanes {
    tracer: Tracer,
    camera: mssao::Camera,
    gbuffer: mssao::reference::GBuffer,
    constants: mssao::reference::CpuFrame,
}

fn two_planes(w: u32, h: u32) -> TwoPlanes {
    let mut mesh = quad(0.0, true, 1000.0);
    mesh.append(&quad(GAP, false, 1000.0), Mat4::IDENTITY);
    let prims = [
        Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y },
        Prim::Plane { point: Vec3::new(0.0, GAP, 0.0), normal: Vec3::NEG_Y },
    ];
    let camera = scene::camera(Vec3::new(0.0, 0.2, 0.0), Vec3::new(0.0, 0.25, -2.0), 1.0, 0.01, 100.0);
    let gbuffer = scene::raycast(&prims, &camera, w, h, 1.0);
    let settings = {
        let mut s = mssao::Settings::default();
        s.radius = DMAX;
        s
    };
    let constants = scene::cpu_frame(&settings, camera, w, h, true).unwrap();
    TwoPlanes { tracer: Tracer::new(&mesh), camera, gbuffer, constants }
}

/// Between two parallel planes `gap` apart, every point sees the other plane at distance
/// gap / cos(theta); with rho(d) = 1 - d^2/d_max^2 the definition integrates to
/// AO = 1 - u0^2 + 2 u0^2 ln(u0), u0 = gap / d_max (for gap < d_max).
#[test]
fn two_parallel_planes_match_the_closed_form_within_the_standard_error() {
    let u0 = f64::from(GAP / DMAX);
    let exact = 1.0 - u0 * u0 + 2.0 * u0 * u0 * u0.ln();
    let (w, h) = (24, 24);
    let TwoPlanes { tracer, camera, gbuffer: g, constants: engine_less } = two_planes(w, h);
    let gt = tracer.trace(&engine_less, &g, &camera, TraceSettings { radius: DMAX, rays: 1024, seed: 1 }, &|_| {});
    let surface: Vec<bool> =
        (0..(w * h) as i32).map(|i| g.texel(&engine_less, [i % w as i32, i / w as i32]).0 != 0.0).collect();
    assert!(surface.iter().filter(|&&s| s).count() > 400, "the camera should see both planes");
    let (mut sum, mut n, mut worst) = (0.0f64, 0, 0.0f64);
    for ((&ao, &se), _) in gt.ao.iter().zip(&gt.std_error).zip(&surface).filter(|(_, &s)| s) {
        worst = worst.max(((f64::from(ao) - exact) / f64::from(se)).abs());
        sum += f64::from(ao);
        n += 1;
    }
    let mean = sum / n as f64;
    let se_mean = gt.mean_std_error(&surface) / (n as f64).sqrt();
    eprintln!("exact {exact:.4}, traced mean {mean:.4} (+- {se_mean:.1e}), worst texel {worst:.1} standard errors");
    // Each texel within 5 standard errors; the mean over texels within 4 of its own error plus
    // the bias of measuring distance from the offset origin (< 1e-3 here).
    assert!(worst < 5.0, "a texel is {worst} standard errors from the closed form");
    assert!((mean - exact).abs() < 4.0 * se_mean + 1e-3, "mean {mean} vs exact {exact}");
}

/// The height-field reference traces the ground truth's rays against the depth buffer. Between
/// two parallel planes the camera sees both, so where the other plane is on screen it finds the
/// ray tracer's occlusion (catches a wrong projection or depth comparison, which would miss or
/// double the far plane); one open plane seen at a slant stays exactly open (catches rays hitting
/// their own surface's depth steps, which the texels' planar patches are there to prevent); a
/// thin shell lets rays pass behind the far plane's surface (catches the thickness being ignored).
#[test]
fn the_height_field_reference_finds_what_the_screen_shows_and_respects_its_thickness() {
    let (w, h) = (48, 48);
    let TwoPlanes { tracer, camera, gbuffer: g, constants: fc } = two_planes(w, h);
    let settings = {
        let mut s = mssao::Settings::default();
        s.radius = DMAX;
        s
    };
    let trace = TraceSettings { radius: DMAX, rays: 256, seed: 1 };
    let gt = tracer.trace(&fc, &g, &camera, trace, &|_| {});
    let thick = HeightField::new(&fc, &g, DMAX, 16).trace(&camera, trace, &|_| {});
    let thin = HeightField::new(&fc, &g, 0.02 * DMAX, 16).trace(&camera, trace, &|_| {});
    // Texels near the middle of the image and near the camera, where a ray's crossing of the
    // other plane stays on screen and spans a few texels.
    let middle: Vec<usize> = (8..40)
        .flat_map(|y| (16..32).map(move |x| (x, y)))
        .filter(|&(x, y)| (1.0..3.0).contains(&g.texel(&fc, [x as i32, y as i32]).0))
        .map(|(x, y)| y * w as usize + x)
        .collect();
    assert!(middle.len() > 100, "{} texels", middle.len());
    let mean = |ao: &[f32]| middle.iter().map(|&i| f64::from(ao[i])).sum::<f64>() / middle.len() as f64;
    let (truth, screen, shell) = (mean(&gt.ao), mean(&thick.ao), mean(&thin.ao));
    eprintln!("middle of the image: ray traced {truth:.4}, height field {screen:.4}, thin shell {shell:.4}");
    assert!((screen - truth).abs() < 0.03, "height field {screen} vs ray traced {truth}");
    assert!(shell < 0.5 * screen, "a 0.02 d_max shell should let most rays pass behind it ({shell} vs {screen})");

    let plane = [Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }];
    let slant = scene::camera(Vec3::new(0.0, 1.0, 3.0), Vec3::new(0.0, 0.0, -2.0), 1.0, 0.01, 100.0);
    let g = scene::raycast(&plane, &slant, w, h, 1.0);
    let fc = scene::cpu_frame(&settings, slant, w, h, true).unwrap();
    let open = HeightField::new(&fc, &g, DMAX, 16).trace(&slant, trace, &|_| {});
    let worst = open.ao.iter().cloned().fold(0.0f32, f32::max);
    assert!(worst == 0.0, "an open plane seen at a slant is occluded up to {worst}");
}

/// The hit distances the error breakdown splits by band are the ground truth's own rays: rho
/// summed over each texel's distances, over the ray count, is its traced AO (catches a seed,
/// ray origin or direction that differs between the two, which would split another truth).
#[test]
fn the_hit_distances_are_the_ground_truths_rays() {
    let (w, h) = (16, 16);
    let TwoPlanes { tracer, camera, gbuffer: g, constants: fc } = two_planes(w, h);
    let trace = TraceSettings { radius: DMAX, rays: 64, seed: 7 };
    let gt = tracer.trace(&fc, &g, &camera, trace, &|_| {});
    let hits = tracer.trace_hit_distances(&fc, &g, &camera, trace, &|_| {});
    assert_eq!(hits.len(), (w * h * trace.rays) as usize);
    let rho = |t: f32| if t.is_finite() { 1.0 - (t * t / (DMAX * DMAX)).min(1.0) } else { 0.0 };
    let mut occluded = 0;
    for (i, texel) in hits.chunks(trace.rays as usize).enumerate() {
        let ao = texel.iter().map(|&t| f64::from(rho(t))).sum::<f64>() / f64::from(trace.rays);
        assert!((ao - f64::from(gt.ao[i])).abs() < 1e-6, "texel {i}: {ao} from the distances, {} traced", gt.ao[i]);
        occluded += usize::from(ao > 0.0);
    }
    assert!(occluded > 100, "only {occluded} texels see the other plane");
}
