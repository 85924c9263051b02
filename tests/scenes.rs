//! Scenes end to end: glTF loading (and refusing bad files), the built-in atrium, the raster
//! G-buffer pass against the CPU, clip planes that follow the scene's units, and the examples
//! themselves (under the validation gate, and refusing bad options).

mod common;

use ash::vk;
use glam::{Mat4, Vec3};
use mssao::harness::raster::LitPass;
use mssao::harness::raster::{vulkan_projection, GBufferPass, GpuMesh, Mesh};
use mssao::harness::{atrium, scene, views};
use mssao::ImageAccess;
use std::path::{Path, PathBuf};

/// The shared scenes, or `None` after saying the calling test is skipped. The notice goes to
/// the process's stderr directly: `eprintln!` in a test is captured and shown only on failure,
/// which would let a skip pass silently.
fn shared_scenes(test: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/scenes");
    if dir.is_dir() {
        Some(dir)
    } else {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "SKIPPED {test}: ../shared/scenes is absent");
        None
    }
}

fn check_mesh(name: &str, mesh: &Mesh) {
    assert!(!mesh.indices.is_empty(), "{name}: no triangles");
    assert_eq!(mesh.indices.len() % 3, 0, "{name}");
    assert_eq!(mesh.positions.len(), mesh.normals.len(), "{name}");
    assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()), "{name}: index out of range");
    assert!(mesh.positions.iter().all(|p| p.is_finite()), "{name}: non-finite position");
    // Every vertex of a non-degenerate triangle has a unit normal (the file's, or generated
    // where the file's is zero); vertices no triangle uses may keep a zero one.
    let mut used = vec![false; mesh.positions.len()];
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
        if (b - a).cross(c - a).length_squared() > 0.0 {
            t.iter().for_each(|&i| used[i as usize] = true);
        }
    }
    let bad = (0..used.len()).filter(|&i| used[i] && (mesh.normals[i].length() - 1.0).abs() > 1e-3).count();
    assert_eq!(bad, 0, "{name}: {bad} vertices of real triangles lack a unit normal");
}

#[test]
fn the_shared_samples_load_with_their_triangle_counts() {
    let Some(dir) = shared_scenes("the_shared_samples_load_with_their_triangle_counts") else { return };
    let expected = [
        ("sponza_crytek/sponza_crytek.glb", Some(236_809)),
        ("sponza_dabrovic/sponza.glb", Some(66_454)),
        ("samples/Box.gltf", Some(12)),
        ("samples/Duck.glb", Some(4_212)),
        ("samples/sw_cube.gltf", None),
        ("samples/sw_suzanne.gltf", None),
        ("samples/sw_teapot.gltf", None),
        ("samples/sw_sampleroom.gltf", None),
        ("samples/sw_samplebuilding.gltf", None),
    ];
    for (file, triangles) in expected {
        let start = std::time::Instant::now();
        let loaded = scene::load(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        eprintln!(
            "{file}: {} triangles in {:.0} ms",
            loaded.mesh.triangle_count(),
            start.elapsed().as_secs_f64() * 1e3
        );
        check_mesh(file, &loaded.mesh);
        if let Some(t) = triangles {
            assert_eq!(loaded.mesh.triangle_count(), t, "{file}");
        }
    }
}

#[test]
fn the_built_in_atrium_is_a_closed_courtyard_of_unit_normals() {
    let mesh = atrium::atrium();
    check_mesh("atrium", &mesh);
    assert!(mesh.triangle_count() > 5_000, "{} triangles", mesh.triangle_count());
    let (lo, hi) = mesh.bounds();
    assert!(lo.y < 0.0 && hi.y > 8.0 && (hi.x - lo.x) > 16.0 && (hi.z - lo.z) > 28.0, "bounds {lo}..{hi}");
}

/// Writes `bytes` to a fresh file under the target directory and loads it.
fn load_bytes(name: &str, bytes: &[u8]) -> Result<scene::LoadedScene, scene::SceneError> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    scene::load(&path)
}

fn gltf_with(mode: u32, indices: &[u16], positions: &[[f32; 3]]) -> Vec<u8> {
    let mut buffer: Vec<u8> = positions.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let index_offset = buffer.len();
    buffer.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    while buffer.len() % 4 != 0 {
        buffer.push(0);
    }
    let b64 = base64(&buffer);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"mode":{mode}}}]}}],
        "buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{b64}"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{plen}}},{{"buffer":0,"byteOffset":{index_offset},"byteLength":{ilen}}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{pc},"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]}},
                     {{"bufferView":1,"componentType":5123,"count":{ic},"type":"SCALAR"}}]}}"#,
        len = buffer.len(),
        plen = positions.len() * 12,
        ilen = indices.len() * 2,
        pc = positions.len(),
        ic = indices.len(),
    )
    .into_bytes()
}

fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n =
            (u32::from(c[0]) << 16) | (u32::from(*c.get(1).unwrap_or(&0)) << 8) | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[test]
fn strips_and_fans_convert_and_bad_files_give_errors_that_name_the_file() {
    let quad = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    let strip = load_bytes("strip.gltf", &gltf_with(5, &[0, 1, 2, 3], &quad)).unwrap();
    assert_eq!(strip.mesh.triangle_count(), 2);
    // Generated normals (the file has none) face +z or -z consistently for a planar strip.
    assert!(strip.mesh.normals.iter().all(|n| n.z.abs() > 0.999), "{:?}", strip.mesh.normals);
    let fan = load_bytes("fan.gltf", &gltf_with(6, &[0, 1, 3, 2], &quad)).unwrap();
    assert_eq!(fan.mesh.triangle_count(), 2);

    let refused: Vec<(&str, Vec<u8>, &str)> = vec![
        ("points.gltf", gltf_with(0, &[0, 1, 2], &quad), "not triangles"),
        ("lines.gltf", gltf_with(1, &[0, 1], &quad), "not triangles"),
        ("bad-index.gltf", gltf_with(4, &[0, 1, 9], &quad), "index 9"),
        ("not-gltf.glb", b"definitely not a model".to_vec(), "not a valid glTF"),
    ];
    for (name, bytes, what) in refused {
        let err = load_bytes(name, &bytes).expect_err(name).to_string();
        assert!(err.contains(name) && err.contains(what), "{name}: {err}");
    }
    let missing = scene::load(Path::new("/nonexistent/scene.glb")).unwrap_err().to_string();
    assert!(missing.contains("/nonexistent/scene.glb"), "{missing}");

    // Truncated and corrupted copies of the shared samples: errors, never a panic.
    let Some(dir) = shared_scenes("strips_and_fans_convert_and_bad_files_give_errors_that_name_the_file") else {
        return;
    };
    for file in ["samples/Duck.glb", "samples/Box.gltf", "sponza_dabrovic/sponza.glb"] {
        let bytes = std::fs::read(dir.join(file)).unwrap();
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        for fraction in [0.0, 0.1, 0.5, 0.9, 0.999] {
            let cut = (bytes.len() as f64 * fraction) as usize;
            let result = load_bytes(&format!("cut-{cut}-{name}"), &bytes[..cut]);
            assert!(result.is_err(), "{file} cut at {cut} bytes loaded");
        }
        let mut rng = mssao::harness::synthetic::Rng(9);
        for trial in 0..20 {
            let mut corrupt = bytes.clone();
            for _ in 0..8 {
                let i = (rng.next_f32() * corrupt.len() as f32) as usize % corrupt.len();
                corrupt[i] ^= 0x5A;
            }
            // Either loads (the flips hit vertex data) or is refused; it must not panic.
            if let Ok(loaded) = load_bytes(&format!("corrupt-{trial}-{name}"), &corrupt) {
                assert!(loaded.mesh.indices.iter().all(|&i| (i as usize) < loaded.mesh.positions.len()));
            }
        }
    }
}

#[test]
fn non_finite_positions_are_refused_at_load_naming_the_file_and_the_vertex() {
    for (name, bad) in [("nan-position.gltf", f32::NAN), ("inf-position.gltf", f32::INFINITY)] {
        let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, bad, 0.0]];
        let err = load_bytes(name, &gltf_with(4, &[0, 1, 2], &positions)).expect_err(name).to_string();
        assert!(err.contains(name) && err.contains("POSITION 2") && err.contains("not finite"), "{name}: {err}");
    }
}

/// `gltf_with`'s file with `from` replaced by `to` in its JSON.
fn gltf_edited(positions: &[[f32; 3]], from: &str, to: &str) -> Vec<u8> {
    let json = String::from_utf8(gltf_with(4, &[0, 1, 2], positions)).unwrap();
    assert!(json.contains(from), "{from} not in the file");
    json.replacen(from, to, 1).into_bytes()
}

#[test]
fn accessors_and_views_past_their_buffers_are_reported_as_overruns() {
    let triangle = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let cases = [
        // Four positions in a view that holds three.
        (
            "position-overrun.gltf",
            r#""count":3,"type":"VEC3""#,
            r#""count":4,"type":"VEC3""#,
            "accessor 0 (POSITION) overruns",
        ),
        // Four indices in a view that holds three (the reader would silently read none).
        (
            "index-overrun.gltf",
            r#""count":3,"type":"SCALAR""#,
            r#""count":4,"type":"SCALAR""#,
            "accessor 1 (indices) overruns",
        ),
        // A view 100 bytes longer than the buffer.
        (
            "view-overrun.gltf",
            r#""byteOffset":0,"byteLength":36"#,
            r#""byteOffset":0,"byteLength":136"#,
            "overruns buffer 0",
        ),
    ];
    for (name, from, to, what) in cases {
        let err = load_bytes(name, &gltf_edited(&triangle, from, to)).expect_err(name).to_string();
        assert!(err.contains(name) && err.contains(what), "{name}: {err}");
    }
}

#[test]
fn the_raster_passes_refuse_a_zero_extent_before_the_driver_sees_it() {
    let h = common::harness();
    for (width, height) in [(0, 0), (0, 16), (16, 0), (u32::MAX, 16)] {
        let extent = vk::Extent2D { width, height };
        let refused = |result: Result<(), mssao::Error>| match result {
            Err(mssao::Error::InvalidExtent { .. }) => {}
            other => panic!("{width}x{height}: {other:?}"),
        };
        refused(GBufferPass::new(&h, extent, false).map(|p| p.destroy(&h.device)));
        refused(LitPass::new(&h, extent).map(|p| p.destroy(&h.device)));
    }
    common::assert_clean(h);
}

/// Renders `mesh` from `eye` towards `target` through the G-buffer pass with the examples' clip
/// planes; returns the eye depth of every texel (0 on sky).
fn eye_depths(h: &mssao::harness::Harness, mesh: &Mesh, eye: Vec3, target: Vec3, radius: f32) -> Vec<f32> {
    let extent = vk::Extent2D { width: 96, height: 64 };
    let planes = views::clip_planes(mesh.bounds(), [eye], radius);
    let camera = mssao::Camera {
        view: Mat4::look_at_rh(eye, target, Vec3::Y),
        projection: vulkan_projection(1.0, 1.5, planes.near, planes.far, false),
    };
    let gpu_mesh = GpuMesh::new(h, mesh).unwrap();
    let mut pass = GBufferPass::new(h, extent, false).unwrap();
    h.one_shot(|cmd| pass.record(&h.device, cmd, &gpu_mesh, &camera)).unwrap();
    let depth = h.read_image(&pass.depth, 4, ImageAccess::DEPTH_ATTACHMENT).unwrap();
    pass.destroy(&h.device);
    gpu_mesh.destroy(&h.device);
    let p = camera.projection.to_cols_array_2d();
    depth
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .map(|d| if d == 1.0 { 0.0 } else { p[3][2] / (p[2][2] + d) })
        .collect()
}

#[test]
fn the_atrium_in_centimetres_renders_the_same_geometry_as_in_metres() {
    let h = common::harness();
    let metres = atrium::atrium();
    let mut centimetres = Mesh::default();
    centimetres.append(&metres, Mat4::from_scale(Vec3::splat(100.0)));
    let (eye, target) = atrium::ATRIUM_VIEW;
    let m = eye_depths(&h, &metres, eye, target, 1.0);
    let cm = eye_depths(&h, &centimetres, 100.0 * eye, 100.0 * target, 100.0);
    let sky = |d: &[f32]| d.iter().filter(|&&z| z == 0.0).count() as f64 / d.len() as f64;
    eprintln!("sky fraction: {:.4} in metres, {:.4} in centimetres", sky(&m), sky(&cm));
    assert!((sky(&m) - sky(&cm)).abs() < 0.005, "sky {} in metres, {} in centimetres", sky(&m), sky(&cm));
    // Where both see geometry it is the same geometry: 100 times as far.
    let both: Vec<f32> = m.iter().zip(&cm).filter(|(a, b)| **a > 0.0 && **b > 0.0).map(|(a, b)| b / a).collect();
    let off = both.iter().filter(|r| (*r / 100.0 - 1.0).abs() > 1e-3).count();
    assert!(off * 200 < both.len(), "{off} of {} texels are not 100 times as far", both.len());
    common::assert_clean(h);
}

#[test]
fn the_raster_pass_writes_the_depth_and_normals_the_cpu_expects() {
    let h = common::harness();
    let extent = vk::Extent2D { width: 64, height: 48 };
    let mut mesh = Mesh::default();
    mesh.append(&atrium::unit_cube(), Mat4::IDENTITY);
    let gpu_mesh = GpuMesh::new(&h, &mesh).unwrap();
    for reverse_z in [false, true] {
        let mut pass = GBufferPass::new(&h, extent, reverse_z).unwrap();
        let camera = mssao::Camera {
            view: Mat4::look_at_rh(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y),
            projection: vulkan_projection(0.8, 64.0 / 48.0, 0.1, 100.0, reverse_z),
        };
        h.one_shot(|cmd| pass.record(&h.device, cmd, &gpu_mesh, &camera)).unwrap();
        let depth = h.read_image(&pass.depth, 4, ImageAccess::DEPTH_ATTACHMENT).unwrap();
        let normal = h.read_image(&pass.normal, 8, ImageAccess::COLOR_ATTACHMENT).unwrap();
        let depth_at = |x: u32, y: u32| {
            let i = ((y * 64 + x) * 4) as usize;
            f32::from_le_bytes(depth[i..i + 4].try_into().unwrap())
        };
        let normal_at = |x: u32, y: u32| {
            let i = ((y * 64 + x) * 8) as usize;
            let c =
                |k: usize| mssao::reference::f16_to_f32(u16::from_le_bytes([normal[i + 2 * k], normal[i + 2 * k + 1]]));
            [c(0), c(1), c(2), c(3)]
        };
        // The front face z = 0.5 is at eye depth 2.5; the projection gives its depth value.
        let p = camera.projection.to_cols_array_2d();
        let expected = -p[2][2] + p[3][2] / 2.5;
        for (x, y) in [(32, 24), (28, 20), (36, 27)] {
            assert!(
                (depth_at(x, y) - expected).abs() < 1e-6,
                "reverse_z {reverse_z}: depth {} != {expected}",
                depth_at(x, y)
            );
            let n = normal_at(x, y);
            assert!(n[2] > 0.999 && n[3] == 1.0, "normal {n:?} should face the camera");
        }
        let sky = if reverse_z { 0.0 } else { 1.0 };
        assert_eq!(depth_at(1, 1), sky, "corner should be sky");
        assert_eq!(normal_at(1, 1)[3], 0.0, "sky normal's w is 0");
        pass.destroy(&h.device);
    }
    gpu_mesh.destroy(&h.device);
    common::assert_clean(h);
}

/// A normal is turned to the side of its triangle the camera sees, not negated wherever it leans
/// away from the camera: two quads in the plane z = 0 seen obliquely from (-3, 0, 1), the left
/// one wound to face the camera with a smooth normal (1, 0, 0.2), on its face's side but facing
/// away from the camera (which the pass negated before ac15c53), the right one wound away with
/// its normal -z (seen from behind: negated to +z). Every covered texel holds one of the two.
#[test]
fn the_raster_pass_keeps_a_leaning_normal_on_the_side_the_camera_sees() {
    let h = common::harness();
    let extent = vk::Extent2D { width: 64, height: 32 };
    let lean = Vec3::new(1.0, 0.0, 0.2).normalize();
    let quad = |x0: f32, x1: f32, n: Vec3, towards_camera: bool| {
        let positions =
            vec![Vec3::new(x0, -1.0, 0.0), Vec3::new(x1, -1.0, 0.0), Vec3::new(x1, 1.0, 0.0), Vec3::new(x0, 1.0, 0.0)];
        // Counter-clockwise seen from +z faces the camera.
        let indices = if towards_camera { vec![0, 1, 2, 0, 2, 3] } else { vec![0, 2, 1, 0, 3, 2] };
        Mesh { positions, normals: vec![n; 4], indices }
    };
    let mut mesh = quad(-1.6, -0.1, lean, true);
    mesh.append(&quad(0.1, 1.6, -Vec3::Z, false), Mat4::IDENTITY);
    let gpu_mesh = GpuMesh::new(&h, &mesh).unwrap();
    let mut pass = GBufferPass::new(&h, extent, false).unwrap();
    let eye = Vec3::new(-3.0, 0.0, 1.0);
    let camera = mssao::Camera {
        view: Mat4::look_at_rh(eye, Vec3::ZERO, Vec3::Y),
        projection: vulkan_projection(0.9, 2.0, 0.1, 100.0, false),
    };
    assert!(lean.dot(eye - Vec3::new(-0.85, 0.0, 0.0)) < 0.0, "the left quad's normal must face away from the camera");
    h.one_shot(|cmd| pass.record(&h.device, cmd, &gpu_mesh, &camera)).unwrap();
    let normal = h.read_image(&pass.normal, 8, ImageAccess::COLOR_ATTACHMENT).unwrap();
    let rotate = glam::Mat3::from_mat4(camera.view);
    let (left, right) = (rotate * lean, rotate * Vec3::Z);
    let (mut on_left, mut on_right) = (0, 0);
    for texel in normal.chunks_exact(8) {
        let c = |k: usize| mssao::reference::f16_to_f32(u16::from_le_bytes([texel[2 * k], texel[2 * k + 1]]));
        if c(3) == 0.0 {
            continue;
        }
        let n = Vec3::new(c(0), c(1), c(2));
        if n.dot(left) > 0.999 {
            on_left += 1;
        } else if n.dot(right) > 0.999 {
            on_right += 1;
        } else {
            panic!("normal {n}: neither the left quad's own {left} nor the right quad's turned {right}");
        }
    }
    assert!(on_left > 50 && on_right > 50, "texels: {on_left} on the left quad, {on_right} on the right");
    pass.destroy(&h.device);
    gpu_mesh.destroy(&h.device);
    common::assert_clean(h);
}

/// This profile's build of the example `name` (examples are built with the tests).
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let example = exe.parent().unwrap().parent().unwrap().join("examples").join(name);
    assert!(example.exists(), "{} not built", example.display());
    example
}

#[test]
fn the_example_runs_end_to_end_under_the_validation_gate() {
    let example = example("sponza");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("example-out");
    let _ = std::fs::remove_dir_all(&out);
    let status = std::process::Command::new(&example)
        .args(["--size", "80x60", "--frames", "3", "--validate", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "the example failed: {status}");
    for file in ["ao.exr", "ao.png", "lit.png", "timings.json"] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    let (w, h, ao) = mssao::harness::output::read_exr_gray(&out.join("ao.exr")).unwrap();
    assert_eq!((w, h, ao.len()), (80, 60, 4800));
    assert!(ao.iter().all(|v| (0.0..=1.0).contains(v)));
    let timings: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("timings.json")).unwrap()).unwrap();
    assert!(timings["passes_ms"]["finest"].as_f64().unwrap() > 0.0);
}

#[test]
fn the_examples_refuse_bad_options_with_an_error_line_and_status_1() {
    let cases: [(&str, &[&str], &str); 8] = [
        ("sponza", &["--size", "0x0"], "--size 0x0"),
        ("sponza", &["--size", "100000x100000"], "--size 100000x100000"),
        ("sponza", &["--frames", "0"], "--frames must be at least 1"),
        ("sponza", &["--scene", "/nonexistent/scene.glb"], "error: /nonexistent/scene.glb: cannot read"),
        ("bench", &["--frames", "0"], "--frames must be at least 1"),
        ("bench", &["--sizes", "64x64,0x8"], "--sizes 0x8"),
        ("bench", &["--history-taps", "sideways"], "nearest or bilinear"),
        ("evaluate", &["--rays", "0"], "--rays must be at least 1"),
    ];
    for (name, args, expected) in cases {
        let out = std::process::Command::new(example(name)).args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name} {args:?}: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(expected), "{name} {args:?}: {stderr}");
        assert!(!stderr.contains("panicked") && !stderr.contains(" { "), "{name} {args:?}: {stderr}");
    }
}

/// Runs the evaluate example with `args` in a fresh directory `name` (its report and its own
/// ground-truth cache there) and returns the report it wrote, and the directory.
fn evaluate_report(name: &str, args: &[&str]) -> (serde_json::Value, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let report_path = dir.join("report.json");
    let status = std::process::Command::new(example("evaluate"))
        .args(args)
        .arg("--json")
        .arg(&report_path)
        .arg("--cache")
        .arg(dir.join("cache"))
        .status()
        .unwrap();
    assert!(status.success(), "evaluate {args:?} failed: {status}");
    (serde_json::from_str(&std::fs::read_to_string(&report_path).unwrap()).unwrap(), dir)
}

#[test]
fn the_evaluation_quick_mode_writes_a_complete_report_of_finite_figures() {
    let (report, dir) = evaluate_report("evaluate-quick", &["--quick"]);
    let finite = |v: &serde_json::Value, what: &str| {
        let x = v.as_f64().unwrap_or_else(|| panic!("{what} missing: {v}"));
        assert!(x.is_finite(), "{what} = {x}");
        x
    };
    assert!(finite(&report["floor_ms"], "floor_ms") > 0.0);
    // Timings name the CPU beside the device (a CPU driver's costs follow the CPU).
    let cpu = report["cpu"].as_str().expect("cpu");
    assert!(!cpu.is_empty() && cpu != "unknown CPU", "cpu: {cpu}");
    assert!(finite(&report["ground_truth"]["rays"], "rays") > 0.0);
    finite(&report["ground_truth"]["mean_std_error"], "ground-truth standard error");
    let entries = report["entries"].as_array().expect("entries");
    assert!(entries.len() >= 2);
    for e in entries {
        for field in ["ms", "rmse", "bias", "max_error", "ssim", "bytes_per_pixel"] {
            finite(&e[field], field);
        }
        assert!(e["method"].is_string() && e["config"].is_string() && e["passes"].is_object());
        let ssim = e["ssim"].as_f64().unwrap();
        assert!((-1.0..=1.0).contains(&ssim), "SSIM {ssim}");
    }
    // A second run finds the ground truth in the cache.
    let status = std::process::Command::new(example("evaluate"))
        .args(["--quick", "--cache"])
        .arg(dir.join("cache"))
        .status()
        .unwrap();
    assert!(status.success());
    let cached_files =
        std::fs::read_dir(dir.join("cache")).unwrap().filter(|e| e.as_ref().unwrap().path().is_file()).count();
    assert!(cached_files == 3, "one cached ground truth for the main view: ao, error, key");
    // The plot and the temporal study are part of the report.
    assert!(dir.join("report.png").is_file(), "no Pareto plot");
    let temporal = &report["temporal"];
    assert!(finite(&temporal["frames"], "temporal frames") >= 2.0);
    for row in temporal["rows"].as_array().expect("temporal rows") {
        for field in ["flicker", "static_error", "disocclusion_error"] {
            finite(&row[field], field);
        }
    }
    for precision in ["fp16", "fp32"] {
        finite(&report["precision"][precision]["rmse"], "precision rmse");
    }
}

#[test]
fn the_thin_geometry_study_reports_the_module_and_the_peers_near_thin_geometry() {
    let (report, _) = evaluate_report("evaluate-thin", &["--thin", "--quick"]);
    let temporal = &report["temporal"];
    let sets = temporal["thin"].as_array().expect("the thin sets");
    assert_eq!(sets.len(), 2, "the mask and the thin geometry alone");
    for set in sets {
        let reprojected = set["reprojected"].as_u64().expect("reprojected");
        assert!(reprojected > 0 && reprojected <= set["texels"].as_u64().unwrap(), "{set}");
    }
    let rows = temporal["rows"].as_array().expect("rows");
    // The published series with the filter on (three ways) and off, the Medium and High presets
    // with it on and off, and the five peers.
    assert_eq!(rows.len(), 13, "{rows:?}");
    for row in rows {
        for m in row["thin"].as_array().expect("thin measures") {
            for field in ["flicker", "rmse"] {
                let x = m[field].as_f64().unwrap_or_else(|| panic!("{field} missing: {row}"));
                assert!(x.is_finite() && x >= 0.0, "{field} = {x} in {row}");
            }
        }
    }
}
