//! `include/grotto.h` was written by hand, once; this test keeps it true to the library: the
//! same functions with the same parameter types, the same constants with the same values, the
//! same structs with the same fields at the same offsets, and every function exported by the
//! static library. A C compiler checks the header itself (C99 and C++, warnings as errors).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: tests

mod common;

// The library is a staticlib and a cdylib only (an rlib beside them would turn LTO off for the
// static library), so the test compiles the very same type definitions itself.
#[path = "../src/types.rs"]
#[allow(dead_code, reason = "only the layouts and constants are checked")]
mod types;

#[path = "../src/scene_types.rs"]
#[allow(dead_code, reason = "only the layouts and constants are checked")]
mod scene_types;

#[path = "../src/frame_types.rs"]
#[allow(dead_code, reason = "only the layouts and constants are checked")]
mod frame_types;

use std::collections::BTreeMap;
use std::process::Command;

use common::*;
use frame_types::*;
use scene_types::*;
use types::*;

/// The files that define the C types: the content API's, then the scene half's.
const TYPE_FILES: [&str; 3] = ["src/types.rs", "src/scene_types.rs", "src/frame_types.rs"];

/// The files that define the exported functions.
const FUNCTION_FILES: [&str; 2] = ["src/ffi/mod.rs", "src/ffi/scene.rs"];

/// The text of `files`, one after another.
fn sources(files: &[&str]) -> String {
    files
        .iter()
        .map(|f| std::fs::read_to_string(crate_dir().join(f)).unwrap())
        .collect()
}

/// `/* … */` comments and newlines out, runs of whitespace as one space.
fn c_code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        let end = rest[start..].find("*/").unwrap() + start + 2;
        rest = &rest[end..];
        out.push(' ');
    }
    out.push_str(rest);
    out.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A C type written one way: `const T *` with single spaces.
fn normal(ty: &str) -> String {
    ty.replace('*', " * ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// The C spelling of a Rust type of the interface.
fn c_type(rust: &str) -> String {
    let rust = rust.trim();
    if let Some(t) = rust.strip_prefix("*const ") {
        return normal(&format!("const {} *", c_type(t)));
    }
    if let Some(t) = rust.strip_prefix("*mut ") {
        return normal(&format!("{} *", c_type(t)));
    }
    match rust {
        "u8" => "uint8_t",
        "u32" => "uint32_t",
        "u64" => "uint64_t",
        "i32" => "int32_t",
        "usize" => "size_t",
        "f32" => "float",
        "c_char" => "char",
        other => other,
    }
    .to_string()
}

/// Splits `type name` (or `type name[N]`) into its normalised type and name.
fn c_decl(decl: &str) -> (String, String) {
    let decl = decl.trim();
    let (decl, array) = match decl.find('[') {
        Some(i) => (&decl[..i], &decl[i..]),
        None => (decl, ""),
    };
    let split = decl
        .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap();
    (
        normal(&format!("{}{array}", &decl[..=split])),
        decl[split + 1..].to_string(),
    )
}

/// Functions of the header: name → (parameter types, parameter names), return type.
fn header_functions(code: &str) -> BTreeMap<String, (Vec<(String, String)>, String)> {
    let mut out = BTreeMap::new();
    for stmt in code.split(';') {
        let stmt = stmt.trim();
        let Some(open) = stmt.find('(') else { continue };
        if stmt.starts_with('#') || stmt.contains('{') || stmt.contains('}') {
            continue;
        }
        let (ret, name) = c_decl(&stmt[..open]);
        let params = stmt[open + 1..stmt.len() - 1]
            .split(',')
            .map(c_decl)
            .collect();
        out.insert(name, (params, ret));
    }
    out
}

/// Exported functions of `src/ffi/`, in C spelling.
fn rust_functions() -> BTreeMap<String, (Vec<(String, String)>, String)> {
    let src = sources(&FUNCTION_FILES);
    let mut out = BTreeMap::new();
    for chunk in src.split("pub unsafe extern \"C\" fn ").skip(1) {
        let open = chunk.find('(').unwrap();
        let close = chunk.find(')').unwrap();
        let name = chunk[..open].trim().to_string();
        let params = chunk[open + 1..close]
            .split(',')
            .filter(|p| !p.trim().is_empty())
            .map(|p| {
                let (n, t) = p.split_once(':').unwrap();
                (c_type(t), n.trim().to_string())
            })
            .collect();
        let ret = chunk[close..].split("->").nth(1).unwrap();
        let ret = ret.split('{').next().unwrap();
        out.insert(name, (params, c_type(ret)));
    }
    out
}

/// `pub struct NAME { pub field: Type, … }` of the type files, in C spelling.
fn rust_structs() -> BTreeMap<String, Vec<(String, String)>> {
    let src = sources(&TYPE_FILES);
    let mut out = BTreeMap::new();
    for chunk in src.split("pub struct ").skip(1) {
        let name = chunk[..chunk.find(' ').unwrap()].to_string();
        let body = &chunk[chunk.find('{').unwrap() + 1..chunk.find('}').unwrap()];
        let fields = body
            .lines()
            .filter_map(|l| l.trim().strip_prefix("pub "))
            .map(|l| {
                let (n, t) = l.trim_end_matches(',').split_once(':').unwrap();
                let t = t.trim();
                let ty = match t.strip_prefix('[') {
                    Some(array) => {
                        let (elem, len) = array.trim_end_matches(']').split_once(';').unwrap();
                        format!("{} [{}]", c_type(elem), len.trim())
                    }
                    None => c_type(t),
                };
                (normal(&ty), n.trim().to_string())
            })
            .collect();
        out.insert(name, fields);
    }
    out
}

/// `typedef struct NAME { … } NAME;` of the header.
fn header_structs(code: &str) -> BTreeMap<String, Vec<(String, String)>> {
    let mut out = BTreeMap::new();
    for chunk in code.split("typedef struct ").skip(1) {
        let name = chunk[..chunk.find(' ').unwrap()].to_string();
        let body = &chunk[chunk.find('{').unwrap() + 1..chunk.find('}').unwrap()];
        let fields = body
            .split(';')
            .filter(|f| !f.trim().is_empty())
            .map(c_decl)
            .collect();
        out.insert(name, fields);
    }
    out
}

/// `pub const NAME` and `pub type NAME = T` of the type files.
fn rust_names(prefix: &str) -> Vec<String> {
    let src = sources(&TYPE_FILES);
    src.lines()
        .filter_map(|l| l.strip_prefix(prefix))
        .map(|l| l[..l.find([':', ' ']).unwrap()].to_string())
        .collect()
}

macro_rules! values {
    ($($name:ident),* $(,)?) => {
        [$((stringify!($name), i128::from($name))),*]
    };
}

/// The size of the field an accessor reaches (no value of `T` needed).
fn field_size<T, F>(_: fn(&T) -> &F) -> usize {
    size_of::<F>()
}

/// (struct, field, offset, struct size, field size) of every field listed.
macro_rules! offsets {
    ($($ty:ident { $($field:ident),* $(,)? })*) => {
        [$($((
            stringify!($ty),
            stringify!($field),
            core::mem::offset_of!($ty, $field),
            size_of::<$ty>(),
            field_size(|s: &$ty| &s.$field),
        )),*),*]
    };
}

#[test]
fn the_header_declares_what_the_library_exports() {
    let header = std::fs::read_to_string(crate_dir().join("include/grotto.h")).unwrap();
    let code = c_code(&header);

    assert_eq!(
        header_functions(&code),
        rust_functions(),
        "functions of grotto.h (left) and src/ffi/ (right)"
    );
    assert_eq!(
        header_structs(&code),
        rust_structs(),
        "structs of grotto.h (left) and the type files (right)"
    );
    let typedefs = [
        ("grotto_status", "int32_t"),
        ("grotto_program", "uint64_t"),
        ("grotto_outputs", "uint64_t"),
        ("grotto_intro", "uint64_t"),
        ("grotto_frame", "uint64_t"),
    ];
    for (name, ty) in typedefs {
        assert!(code.contains(&format!("typedef {ty} {name};")), "{name}");
    }
    assert_eq!(
        rust_names("pub type "),
        typedefs.map(|(name, _)| name),
        "every type alias is checked"
    );
    // The aliases' widths, through the compiler too (below).
    let widths = [
        ("grotto_status", size_of::<grotto_status>()),
        ("grotto_program", size_of::<grotto_program>()),
        ("grotto_outputs", size_of::<grotto_outputs>()),
        ("grotto_intro", size_of::<grotto_intro>()),
        ("grotto_frame", size_of::<grotto_frame>()),
    ];

    // Constants: every one in both, with the same value (checked by the C compiler).
    let values = values!(
        GROTTO_OK,
        GROTTO_ERR_NULL,
        GROTTO_ERR_HANDLE,
        GROTTO_ERR_INDEX,
        GROTTO_ERR_KIND,
        GROTTO_ERR_BUFFER,
        GROTTO_ERR_ARGUMENT,
        GROTTO_ERR_DECODE,
        GROTTO_ERR_INVALID,
        GROTTO_ERR_NOT_COMPILED,
        GROTTO_ERR_MEMORY,
        GROTTO_ERR_RUN,
        GROTTO_ERR_NO_SCENE,
        GROTTO_ERR_MISMATCH,
        GROTTO_NO_OFFSET,
        GROTTO_MAX_THREADS,
        GROTTO_KIND_FIELD,
        GROTTO_KIND_CUBE,
        GROTTO_KIND_MESH,
        GROTTO_KIND_SCENE,
        GROTTO_NONE,
        GROTTO_MATERIAL_TRIPLANAR,
        GROTTO_MATERIAL_CAVE,
        GROTTO_MATERIAL_TERRAIN,
        GROTTO_MATERIAL_WATER,
        GROTTO_REFLECTION_SKY,
        GROTTO_REFLECTION_CUBE,
        GROTTO_REFLECTION_CAPTURE,
        GROTTO_FACING_CAMERA,
        GROTTO_FACING_FIXED,
        GROTTO_BLEND_ALPHA,
        GROTTO_BLEND_ADDITIVE,
    );
    let mut listed: Vec<String> = values.iter().map(|(n, _)| n.to_string()).collect();
    listed.push("GROTTO_MESSAGE_BYTES".into());
    let mut declared = rust_names("pub const ");
    declared.sort();
    listed.sort();
    assert_eq!(
        declared, listed,
        "every constant of src/types.rs is checked"
    );
    let defines: Vec<&str> = header
        .lines()
        .filter_map(|l| l.strip_prefix("#define GROTTO_"))
        .filter(|l| !l.starts_with("H"))
        .collect();
    assert_eq!(defines.len(), listed.len(), "{defines:?}");

    let offsets = offsets!(
        grotto_error { code, offset, message }
        grotto_limits {
            max_bytes, max_fuel, max_width, max_height, max_depth, max_stack, max_slots,
            max_outputs, max_triangles, max_program_bytes
        }
        grotto_output_info { kind, dims, size, channels, values, vertices, triangles, uvs }
        grotto_intro_desc { duration, bpm, music_start, scenes, resources, materials, font }
        grotto_scene_span { start, duration }
        grotto_surface { albedo, normal, colour, scale, bump, specular, sharpness }
        grotto_cave {
            ceiling, floor, wall, layers, layers_strength, layers_scale, caustics,
            caustics_strength, caustics_scale, moisture, moisture_strength, flat
        }
        grotto_terrain { altitude, steep, low, high, steep_from, steep_to, has_detail, detail }
        grotto_water {
            ripples, reflection, reflection_cube, colour, reflectivity, ripple_scale,
            ripple_strength
        }
        grotto_material { kind, triplanar, cave, terrain, water }
        grotto_frame_desc {
            time, beat, scene, scene_time, fade, ended, camera_position, camera_forward,
            camera_up, fov_y, z_near, z_far, view_matrix, sky, background, light_direction,
            light_colour, ambient_colour, fog_colour, fog_density, fog_falloff, fog_base, capture,
            capture_centre, objects, moving_meshes, vertices, particle_batches, particles,
            texture_updates, glyphs
        }
        grotto_object { mesh, material, model, phase }
        grotto_moving_mesh { topology, material, first, count }
        grotto_vertex { position, normal, uv }
        grotto_particle_batch { texture, facing, blend, first, count }
        grotto_particle { position, size, colour, normal, angle }
        grotto_texture_update { resource, reserved, version }
        grotto_glyph { anchor, min, max, uv_min, uv_max, colour }
    );
    let fields: usize = rust_structs().values().map(Vec::len).sum();
    assert_eq!(offsets.len(), fields, "every field's offset is checked");
    // No struct has padding, so every byte a copy function writes is defined.
    let mut filled: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    for (ty, _, _, size, field) in offsets {
        filled.entry(ty).or_insert((size, 0)).1 += field;
    }
    for (ty, (size, fields)) in filled {
        assert_eq!(size, fields, "{ty} has {} bytes of padding", size - fields);
    }

    let mut check_c = String::from("#include <stddef.h>\n#include \"grotto.h\"\n");
    for (name, value) in values {
        check_c += &format!("_Static_assert({name} == {value}, \"{name}\");\n");
    }
    check_c +=
        &format!("_Static_assert(GROTTO_MESSAGE_BYTES == {GROTTO_MESSAGE_BYTES}, \"message\");\n");
    for (name, width) in widths {
        check_c += &format!("_Static_assert(sizeof({name}) == {width}, \"sizeof {name}\");\n");
    }
    for (ty, field, offset, size, _) in offsets {
        check_c += &format!(
            "_Static_assert(offsetof({ty}, {field}) == {offset}, \"{ty}.{field}\");\n\
             _Static_assert(sizeof({ty}) == {size}, \"sizeof {ty}\");\n"
        );
    }
    check_c += "int main(void) { return 0; }\n";
    let dir = scratch("header");
    let src = dir.join("check.c");
    std::fs::write(&src, check_c).unwrap();
    check(
        Command::new("cc")
            .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"])
            .arg("-I")
            .arg(crate_dir().join("include"))
            .arg(&src)
            .arg("-o")
            .arg(dir.join("check")),
    );
    // The header is valid C++ too.
    let cpp = dir.join("check.cpp");
    std::fs::write(
        &cpp,
        "#include \"grotto.h\"\nint main() { return GROTTO_OK; }\n",
    )
    .unwrap();
    if Command::new("c++").arg("--version").output().is_ok() {
        check(
            Command::new("c++")
                .args(["-Wall", "-Werror", "-fsyntax-only"])
                .arg("-I")
                .arg(crate_dir().join("include"))
                .arg(&cpp),
        );
    }
}

#[test]
fn the_static_library_exports_every_declared_function() {
    let header = std::fs::read_to_string(crate_dir().join("include/grotto.h")).unwrap();
    let declared: Vec<String> = header_functions(&c_code(&header)).into_keys().collect();
    let nm = check(
        Command::new("nm")
            .args(["-g", "--defined-only"])
            .arg(staticlib()),
    );
    let mut exported: Vec<String> = String::from_utf8_lossy(&nm.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .filter(|s| s.starts_with("grotto_"))
        .map(str::to_string)
        .collect();
    exported.sort();
    exported.dedup();
    assert_eq!(exported, declared);
}
