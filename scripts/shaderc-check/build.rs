//! Finds the `libshaderc_combined.a` that the `shaderc` crate will link, where it looks
//! (`SHADERC_LIB_DIR`, `$VULKAN_SDK/lib`, then the system's library directory), and fails the
//! build with the fix when that archive defines no glslang symbol: Debian's own lacks glslang,
//! and linking it fails later with a screen of undefined `glslang::` symbols that name no cause.

use std::path::{Path, PathBuf};

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    println!("cargo:rerun-if-env-changed=VULKAN_SDK");
    let Some(dir) = search_dir() else { return };
    let archive = dir.join("libshaderc_combined.a");
    println!("cargo:rerun-if-changed={}", archive.display());
    match std::fs::read(&archive) {
        Ok(bytes) if !defines_glslang(&bytes) => panic!(
            "\n\nmssao: {} has no glslang in it (Debian's libshaderc_combined.a lacks it), so linking \
             the shaderc crate would fail.\nFix: run mssao's scripts/setup.sh once (on Debian 12 it \
             installs a complete archive there), or set SHADERC_LIB_DIR to a directory holding a \
             complete libshaderc_combined.a, or VULKAN_SDK to a Vulkan SDK.\n\n",
            archive.display()
        ),
        Ok(_) => {}
        Err(_) => println!(
            "cargo:warning=mssao: no libshaderc_combined.a in {}: the shaderc crate links a shared \
             libshaderc or builds shaderc from source (about 11 minutes; cmake, python3, git). To \
             avoid it run scripts/setup.sh (Debian 12), or set SHADERC_LIB_DIR or VULKAN_SDK.",
            dir.display()
        ),
    }
}

/// The directory the shaderc crate (shaderc-sys 0.8) searches, in its order.
fn search_dir() -> Option<PathBuf> {
    if let Ok(dir) = std::env::var("SHADERC_LIB_DIR") {
        return Some(dir.into());
    }
    if let Ok(sdk) = std::env::var("VULKAN_SDK") {
        return Some(Path::new(&sdk).join("lib"));
    }
    if std::env::var("CARGO_CFG_TARGET_OS").ok()? != "linux" {
        return None;
    }
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").ok()?;
    let debian = PathBuf::from(format!("/usr/lib/{}-linux-gnu", if arch == "x86" { "i386" } else { &arch }));
    Some(if debian.exists() {
        debian
    } else if arch == "x86_64" && Path::new("/usr/lib64").exists() {
        "/usr/lib64".into()
    } else {
        "/usr/lib".into()
    })
}

/// Whether the archive's symbol index (GNU `ar`: the member named `/`, or `/SYM64/`) lists a
/// symbol in the `glslang` namespace; an archive without an index is given the benefit.
fn defines_glslang(archive: &[u8]) -> bool {
    const MAGIC: &[u8] = b"!<arch>\n";
    if archive.len() < MAGIC.len() + 60 || !archive.starts_with(MAGIC) {
        return true;
    }
    let header = &archive[MAGIC.len()..MAGIC.len() + 60];
    let name = std::str::from_utf8(&header[..16]).unwrap_or("").trim_end();
    let width = match name {
        "/" => 4,
        "/SYM64/" => 8,
        _ => return true,
    };
    let size: usize = std::str::from_utf8(&header[48..58]).ok().and_then(|s| s.trim().parse().ok()).unwrap_or(0);
    let body = &archive[MAGIC.len() + 60..(MAGIC.len() + 60 + size).min(archive.len())];
    let count = body.get(..width).map_or(0, |b| b.iter().fold(0usize, |n, &x| n << 8 | usize::from(x)));
    let names = body.get(width * (count + 1)..).unwrap_or(&[]);
    names.split(|&b| b == 0).any(|symbol| symbol.starts_with(b"_ZN7glslang"))
}
