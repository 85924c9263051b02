//! The shader interface is declared twice, in Rust (`FrameConstants` in src/frame.rs, the
//! `Constant` and `NormalEncoding` enums in src/passes/mod.rs) and in GLSL (`uniform Frame`
//! and the `constant_id`s in glsl/). A mismatch shows only as wrong GPU output, so these tests
//! read both sources and fail when they disagree in order, offset, type or id. No GPU needed.

use std::collections::BTreeMap;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/{path}")).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The text between the line containing `start` and the next line starting with `end`.
fn block<'a>(text: &'a str, start: &str, end: &str) -> Vec<&'a str> {
    let mut lines = text.lines().skip_while(|l| !l.contains(start)).skip(1);
    let body: Vec<&str> = lines.by_ref().take_while(|l| !l.trim_start().starts_with(end)).collect();
    assert!(!body.is_empty(), "no block `{start}` ... `{end}`");
    body
}

/// (name, GLSL type, byte offset) of every member, in order.
type Layout = Vec<(String, &'static str, u32)>;

/// `uniform Frame` under std140: scalars align to 4, vec2 to 8, vec4 and mat4 to 16.
fn glsl_layout() -> (Layout, u32) {
    let source = read("glsl/common.glsl");
    let mut offset = 0u32;
    let mut layout = Layout::new();
    for line in block(&source, "uniform Frame {", "} frame;") {
        let code = line.split("//").next().unwrap().trim();
        if code.is_empty() {
            continue;
        }
        let (ty, name) = code.trim_end_matches(';').split_once(char::is_whitespace).expect("`type name;`");
        let (ty, size, align): (&'static str, u32, u32) = match ty {
            "float" => ("float", 4, 4),
            "uint" => ("uint", 4, 4),
            "int" => ("int", 4, 4),
            "vec2" => ("vec2", 8, 8),
            "vec4" => ("vec4", 16, 16),
            "mat4" => ("mat4", 64, 16),
            other => panic!("uniform Frame: type {other} not handled by this test"),
        };
        offset = offset.next_multiple_of(align);
        layout.push((name.trim().to_string(), ty, offset));
        offset += size;
    }
    (layout, offset.next_multiple_of(16))
}

/// `FrameConstants` as `#[repr(C)]` lays it out, arrays of scalars expanded to the GLSL
/// members they stand for (`padding: [u32; 2]` is `padding0` and `padding1`).
fn rust_layout() -> (Layout, u32) {
    let source = read("src/frame.rs");
    let mut offset = 0u32;
    let mut layout = Layout::new();
    for line in block(&source, "pub struct FrameConstants {", "}") {
        let code = line.trim();
        let Some(field) = code.strip_prefix("pub ") else { continue };
        let (name, ty) = field.trim_end_matches(',').split_once(':').expect("`pub name: type,`");
        let (name, ty) = (name.trim(), ty.trim());
        match ty {
            "f32" => layout.push((name.into(), "float", offset)),
            "u32" => layout.push((name.into(), "uint", offset)),
            "i32" => layout.push((name.into(), "int", offset)),
            "[f32; 2]" => layout.push((name.into(), "vec2", offset)),
            "[f32; 4]" => layout.push((name.into(), "vec4", offset)),
            "[[f32; 4]; 4]" => layout.push((name.into(), "mat4", offset)),
            "[u32; 2]" | "[u32; 3]" => {
                for i in 0..u32::from(ty.as_bytes()[6] - b'0') {
                    layout.push((format!("{name}{i}"), "uint", offset + 4 * i));
                }
            }
            other => panic!("FrameConstants: type {other} not handled by this test"),
        }
        offset += match ty {
            "f32" | "u32" | "i32" => 4,
            "[f32; 2]" => 8,
            "[f32; 4]" => 16,
            "[[f32; 4]; 4]" => 64,
            "[u32; 2]" => 8,
            _ => 12,
        };
    }
    (layout, offset)
}

#[test]
fn the_uniform_block_matches_frame_constants_in_order_offset_and_type() {
    let (glsl, glsl_size) = glsl_layout();
    let (rust, rust_size) = rust_layout();
    // The parse of src/frame.rs is checked against the compiler's own layout.
    assert_eq!(rust_size as usize, std::mem::size_of::<mssao::frame::FrameConstants>(), "src/frame.rs parse");
    for (i, (g, r)) in glsl.iter().zip(&rust).enumerate() {
        assert_eq!(g, r, "member {i}: glsl/common.glsl has {g:?}, src/frame.rs {r:?}");
    }
    assert_eq!(glsl.len(), rust.len(), "member counts differ: {glsl:?} vs {rust:?}");
    assert_eq!(glsl_size, rust_size, "std140 size of uniform Frame");
}

/// `NAME -> value` of every `layout(constant_id = N) const TYPE NAME` in glsl/ (not harness/).
fn glsl_constant_ids() -> BTreeMap<String, u32> {
    let mut ids = BTreeMap::new();
    for entry in std::fs::read_dir(format!("{ROOT}/glsl")).unwrap() {
        let path = entry.unwrap().path();
        if !path.is_file() {
            continue;
        }
        for line in std::fs::read_to_string(&path).unwrap().lines() {
            let Some(rest) = line.trim().strip_prefix("layout(constant_id = ") else { continue };
            let (id, decl) = rest.split_once(')').unwrap();
            let name = decl.split('=').next().unwrap().split_whitespace().last().unwrap();
            let previous = ids.insert(name.to_string(), id.trim().parse().unwrap());
            assert!(previous.is_none() || previous == ids.get(name).copied(), "{name} declared with two ids");
        }
    }
    ids
}

/// `GLSL_NAME -> discriminant` of a Rust enum whose variants' docs start with `` `GLSL_NAME` ``
/// (or, with `prefix`, whose GLSL names are `prefix` + the variant in SCREAMING_SNAKE_CASE).
fn rust_enum(path: &str, header: &str, prefix: Option<&str>) -> BTreeMap<String, u32> {
    let source = read(path);
    let mut values = BTreeMap::new();
    let mut doc_name = None;
    for line in block(&source, header, "}") {
        let code = line.trim();
        if let Some(doc) = code.strip_prefix("/// `") {
            doc_name.get_or_insert_with(|| doc.split('`').next().unwrap().to_string());
        } else if let Some((variant, value)) = code.trim_end_matches(',').split_once(" = ") {
            let name = match prefix {
                Some(prefix) => format!("{prefix}{}", screaming_snake(variant)),
                None => doc_name.clone().expect("a doc line naming the GLSL constant"),
            };
            values.insert(name, value.parse().unwrap());
            doc_name = None;
        }
    }
    values
}

fn screaming_snake(camel: &str) -> String {
    let mut out = String::new();
    for (i, c) in camel.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_uppercase());
    }
    out
}

#[test]
fn specialisation_constant_ids_match_the_rust_constants() {
    let glsl = glsl_constant_ids();
    let mut rust = rust_enum("src/passes/mod.rs", "pub enum Constant {", None);
    let set_by_passes = rust_enum("src/passes/mod.rs", "pub enum PassConstant {", None);
    assert!(rust.keys().all(|name| !set_by_passes.contains_key(name)), "a constant in both enums");
    rust.extend(set_by_passes);
    assert_eq!(glsl, rust, "constant_id in glsl/ against Constant and PassConstant in src/passes/mod.rs");
}

#[test]
fn named_glsl_values_match_the_rust_enums() {
    let source = read("glsl/common.glsl");
    let named = |prefix: &str| -> BTreeMap<String, u32> {
        source
            .lines()
            .filter_map(|l| l.trim().strip_prefix("const int ")?.strip_prefix(prefix).map(|rest| (prefix, rest)))
            .map(|(prefix, rest)| {
                let code = rest.split("//").next().unwrap().trim().trim_end_matches(';');
                let (name, value) = code.split_once(" = ").unwrap();
                (format!("{prefix}{name}"), value.parse().unwrap())
            })
            .collect()
    };
    let encodings = rust_enum("src/passes/mod.rs", "pub enum NormalEncoding {", Some("NORMAL_ENCODING_"));
    assert_eq!(named("NORMAL_ENCODING_"), encodings, "NORMAL_ENCODING_* against NormalEncoding");
    assert!(!encodings.is_empty());
}

/// The whole-grid walk's unrolled bound is the largest offset the largest `r_max` allows,
/// and the inner disc's walk's the largest within half of it (the largest inner radius), so
/// that raising the validated range cannot silently drop offsets.
#[test]
fn the_whole_grid_walk_covers_the_largest_cap() {
    let source = read("glsl/level_ao.glsl");
    let constant = |name: &str| -> i32 {
        let prefix = format!("const int {name} = ");
        let line = source.lines().find_map(|l| l.trim().strip_prefix(prefix.as_str()).map(str::to_owned));
        line.unwrap_or_else(|| panic!("{name} in glsl/level_ao.glsl")).trim_end_matches(';').parse().unwrap()
    };
    // The checkerboard's offsets take every integer coordinate.
    let largest = mssao::settings::MAX_R_MAX;
    assert_eq!(constant("GRID_MAX_OFFSET"), largest as i32, "GRID_MAX_OFFSET against settings::MAX_R_MAX");
    assert_eq!(constant("INNER_MAX_OFFSET"), (largest / 2.0) as i32, "INNER_MAX_OFFSET against MAX_R_MAX / 2");
    let mut s = mssao::Settings::default();
    s.r_max = mssao::settings::MAX_R_MAX + 0.5;
    assert!(s.validate().is_err(), "r_max beyond MAX_R_MAX must be refused");
}

/// The samples pass runs on the tiles that the downsample lists, one per workgroup of each: both
/// shaders' workgroups must be the tile of `passes::TILE`.
#[test]
fn the_tile_is_the_workgroup_of_the_downsample_and_of_the_samples_pass() {
    let tile = mssao::reference::TILE;
    let downsample = read("glsl/downsample.comp");
    let local_size = format!("layout(local_size_x = {tile}, local_size_y = {tile}) in;");
    assert!(downsample.lines().any(|l| l.trim() == local_size), "glsl/downsample.comp: {local_size}");
    let samples = read("glsl/coarse_ao.comp");
    let group = format!("const int GROUP_SIZE = {tile};");
    assert!(samples.lines().any(|l| l.trim() == group), "glsl/coarse_ao.comp: {group}");
    assert!(samples.contains("layout(local_size_x = GROUP_SIZE, local_size_y = GROUP_SIZE) in;"));
}

/// A pass's dispatch is sized by its `Block` (src/passes/), the texels each invocation writes by
/// its shader: the finest pass writes 2x2 blocks exactly when the temporal filter is off.
#[test]
fn the_finest_pass_dispatches_the_blocks_its_shader_writes() {
    use mssao::passes::{finest_level, Block};
    assert_eq!(finest_level::PASS.block, Block::QuadWithoutTemporal);
    let shader = read("glsl/finest_level.comp");
    let rule = "const bool QUAD_BLOCKS = !TEMPORAL;";
    assert!(shader.lines().any(|l| l.trim() == rule), "glsl/finest_level.comp: {rule}");
    assert!(shader.contains("if (QUAD_BLOCKS) {"), "glsl/finest_level.comp: main() branches on QUAD_BLOCKS");
}
