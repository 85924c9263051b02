//! The viewer example (`examples/viewer/`) as a smoke test: a scripted run under a virtual X
//! server (`xvfb-run`, installed by `scripts/setup.sh`) with the validation gate on: a camera
//! path, a window resize, a press of every toggle key (the AO method round all four methods,
//! each reporting its GPU time), 44 frames, exit 0.

use std::path::PathBuf;
use std::process::Command;

/// `target/<profile>/examples/viewer`, built first: `cargo test --test viewer` alone builds no
/// examples, and a stale binary would test old code.
fn viewer_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    // target/<profile>/deps/viewer-<hash>
    let profile_dir = exe.parent().and_then(|deps| deps.parent()).expect("target/<profile>/deps");
    let profile = match profile_dir.file_name().and_then(|n| n.to_str()) {
        Some("debug") => "dev",
        Some(name) => name,
        None => panic!("no profile directory above {}", exe.display()),
    };
    let build = Command::new(env!("CARGO"))
        .args(["build", "--profile", profile, "--example", "viewer"])
        .output()
        .expect("cargo runs");
    assert!(build.status.success(), "building the viewer failed:\n{}", String::from_utf8_lossy(&build.stderr));
    profile_dir.join("examples").join("viewer")
}

#[test]
fn scripted_run_resizes_toggles_every_key_and_is_clean_under_validation() {
    let viewer = viewer_binary();
    // xvfb-run's default screen is 8 bits deep, which Vulkan's X11 surfaces cannot present to.
    let run = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(&viewer)
        .args(["--validate", "--script", "--frames", "44", "--size", "320x240"])
        .output();
    let output = match run {
        Ok(output) => output,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            panic!("xvfb-run is not installed: `bash scripts/setup.sh` installs it (and the X libraries winit opens)")
        }
        Err(e) => panic!("cannot run xvfb-run: {e}"),
    };
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "the viewer failed ({}):\nstdout:\n{stdout}\nstderr:\n{stderr}", output.status);
    for expected in [
        "resize: 320x240 -> 400x300 (swapchain, G-buffer, module)",
        "key O: AO off",
        "key O: AO on",
        "key V: AO-only view",
        "key V: lit view",
        "key P: preset High",
        "key P: preset Ultra",
        "key P: preset Low",
        "key X: estimator Horizon",
        "key X: estimator Published",
        "key M: Blizzard (16 samples)",
        "timing: Blizzard (16 samples) ",
        "key M: HBAO (8 directions x 6 steps)",
        "timing: HBAO (8 directions x 6 steps) ",
        "key M: GTAO (3 slices x 2x3 steps)",
        "timing: GTAO (3 slices x 2x3 steps) ",
        "key M: MSSAO",
        "viewer: 44 frames presented",
        // The title's per-pass GPU times, read back without waiting.
        "finest",
    ] {
        assert!(stdout.contains(expected), "the viewer's output lacks {expected:?}:\n{stdout}");
    }
}
