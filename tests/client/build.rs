//! Compiles the client's four shaders to SPIR-V in OUT_DIR, as an engine's build would.

fn main() {
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let compiler = shaderc::Compiler::new().expect("shaderc compiler");
    for (file, kind) in [
        ("gbuffer.vert", shaderc::ShaderKind::Vertex),
        ("gbuffer.frag", shaderc::ShaderKind::Fragment),
        ("fullscreen.vert", shaderc::ShaderKind::Vertex),
        ("show_ao.frag", shaderc::ShaderKind::Fragment),
    ] {
        let path = format!("shaders/{file}");
        println!("cargo:rerun-if-changed={path}");
        let source = std::fs::read_to_string(&path).unwrap();
        let spirv = compiler.compile_into_spirv(&source, kind, &path, "main", None).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(out.join(format!("{file}.spv")), spirv.as_binary_u8()).unwrap();
    }
}
