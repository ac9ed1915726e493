//! Helpers shared by the runtime's integration tests: golden programs built from the operator
//! list, hashing, and PNG output for review.

#![allow(dead_code)] // reason: each test binary uses a different subset
#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test helpers, a failure is a test failure

use std::path::{Path, PathBuf};

use grotto_runtime::ops::{InputDef, ParamDefault};
use grotto_runtime::{
    Encoder, Executor, Kind, Limits, OPS, OpDef, ParamValue, Program, ValidatedProgram, Value,
};

/// One golden case: a name, the program, and what it exercises.
pub struct Golden {
    pub name: String,
    pub bytes: Vec<u8>,
    /// Each value the operator consumes, as a program of its own (none for generators).
    pub inputs: Vec<Vec<u8>>,
}

/// Generators that feed the inputs of non-generator operators: input `k` gets `FIXTURES[k]`.
pub const FIXTURES: [&str; 3] = ["perlin", "voronoi", "midpoint"];

pub fn op(name: &str) -> &'static OpDef {
    grotto_runtime::ops::by_name(name).unwrap_or_else(|| panic!("no operator {name}"))
}

/// Golden parameters for operators whose defaults leave their input as it is (remap 0..1 onto
/// 0..1, clamp to 0..1, extract R of grey, blend at full opacity without alpha): a golden of an
/// identity would test nothing. `goldens::no_golden_equals_its_input` keeps this list complete.
pub const GOLDEN_PARAMS: &[(&str, &[(&str, f32)])] = &[
    (
        "remap",
        &[
            ("in_min", 0.25),
            ("in_max", 0.75),
            ("out_min", 1.0),
            ("out_max", -0.5),
        ],
    ),
    ("clamp", &[("min", 0.25), ("max", 0.5)]),
    // Luma (choice 4) of a colour input: every channel weighs in.
    ("extract", &[("channel", 4.0)]),
    ("blend", &[("opacity", 0.5)]),
    // At its defaults a transform is the identity.
    (
        "transform",
        &[
            ("x", 1.5),
            ("y", -0.5),
            ("z", 2.0),
            ("yaw", 30.0),
            ("scale", 0.75),
        ],
    ),
];

/// Operators whose golden input is a colour field (`compose` of the fixtures and white noise as
/// alpha), so they see four different channels.
pub const COLOUR_INPUTS: &[&str] = &["extract"];

/// The golden parameters of `def` (defaults, with [`GOLDEN_PARAMS`] applied), written.
fn golden_op(e: &mut Encoder, def: &OpDef, present: u8) {
    let Some((_, overrides)) = GOLDEN_PARAMS.iter().find(|(n, _)| *n == def.name) else {
        e.op_defaults(def, present).unwrap();
        return;
    };
    let values: Vec<ParamValue<'_>> = def
        .params
        .iter()
        .map(|p| {
            let ParamDefault::Num(default) = p.default else {
                panic!("{}: golden overrides are for numeric parameters", def.name)
            };
            let value = overrides
                .iter()
                .find(|(n, _)| *n == p.name)
                .map_or(default, |(_, v)| *v);
            ParamValue::Num(value)
        })
        .collect();
    for (name, _) in *overrides {
        assert!(
            def.params.iter().any(|p| p.name == *name),
            "{}: no parameter {name}",
            def.name
        );
    }
    e.op(def, present, &values).unwrap();
}

/// The golden programs: every operator at its default parameters, generators also in 1D and
/// 3D, fed by fixed fixture generators. Derived from the operator list, so a new operator gets
/// its golden for free.
pub fn goldens() -> Vec<Golden> {
    let mut out = Vec::new();
    for def in &OPS {
        if def.inputs.is_empty() && !def.sized {
            // Scene parts of no inputs (cameras, captions) read no size.
            let mut e = Encoder::new();
            e.op_defaults(def, 0).unwrap();
            e.output();
            out.push(Golden {
                name: def.name.to_string(),
                bytes: e.finish(),
                inputs: Vec::new(),
            });
            continue;
        }
        if def.inputs.is_empty() {
            let sizes: &[(&str, u8, [u32; 3])] = if def.output == Kind::Cube {
                &[("", 2, [64, 64, 1])]
            } else {
                &[
                    ("", 2, [128, 128, 1]),
                    ("_1d", 1, [256, 1, 1]),
                    ("_3d", 3, [32, 32, 32]),
                ]
            };
            for (suffix, dims, size) in sizes {
                let mut e = Encoder::new();
                e.size(*dims, *size);
                e.op_defaults(def, 0).unwrap();
                e.output();
                out.push(Golden {
                    name: format!("{}{suffix}", def.name),
                    bytes: e.finish(),
                    inputs: Vec::new(),
                });
            }
            continue;
        }
        // Inputs come from fixture generators; an operator that refuses 2D inputs (volumes) gets
        // 3D ones, and the first size it accepts is its golden.
        // A cube map needs a square 2D size register, so only operators of cube maps alone are
        // held to 2D (the water material takes a cube map *and* a 3D field, and gets the 3D
        // field because its optional cube input is left out).
        let cube = def
            .inputs
            .iter()
            .any(|i| i.kind == Kind::Cube && !i.optional);
        let sizes: &[(u8, [u32; 3])] = if cube {
            &[(2, [64, 64, 1])]
        } else {
            &[(2, [128, 128, 1]), (3, [32, 32, 32])]
        };
        let mut accepted = None;
        let mut errors = Vec::new();
        // Scene parts whose fixtures read no size go without one (`dims` 0).
        for (dims, size) in sizes.iter().chain(&[(0, [1, 1, 1])]) {
            let bytes = with_fixtures(def, *dims, *size);
            match Program::load(&bytes, &Limits::default()) {
                Ok(_) => {
                    accepted = Some((bytes, fixtures_alone(def, *dims, *size)));
                    break;
                }
                Err(e) => errors.push(format!("{dims}D: {e}")),
            }
        }
        let (bytes, inputs) = accepted.unwrap_or_else(|| {
            panic!(
                "{}: no fixture size validates ({})",
                def.name,
                errors.join("; ")
            )
        });
        out.push(Golden {
            name: def.name.to_string(),
            bytes,
            inputs,
        });
    }
    out
}

/// Whether the golden of an operator feeds its input `k`: every required input, and every other
/// optional one, so presence bits are exercised.
fn uses_input(k: usize, input: &InputDef) -> bool {
    !input.optional || k.is_multiple_of(2)
}

/// Writes the fixture that feeds input `k` of `def`.
fn write_fixture(
    e: &mut Encoder,
    def: &OpDef,
    k: usize,
    input: &InputDef,
    dims: u8,
    pending: &mut Option<(u8, [u32; 3])>,
) {
    if input.kind == Kind::Field && COLOUR_INPUTS.contains(&def.name) {
        if let Some((dims, size)) = pending.take() {
            e.size(dims, size);
        }
        colour_fixture(e);
        return;
    }
    fixture(e, input.kind, k, dims, pending);
}

/// `def` with its golden parameters, its inputs fed by fixtures at the given size.
fn with_fixtures(def: &OpDef, dims: u8, size: [u32; 3]) -> Vec<u8> {
    let mut e = Encoder::new();
    // The size goes right before the first generator, where the compiler puts it.
    let mut pending = (dims > 0).then_some((dims, size));
    let mut present = 0u8;
    let mut optional = 0;
    for (k, input) in def.inputs.iter().enumerate() {
        if input.optional {
            optional += 1;
        }
        if !uses_input(k, input) {
            continue;
        }
        if input.optional {
            present |= 1 << (optional - 1);
        }
        write_fixture(&mut e, def, k, input, dims, &mut pending);
    }
    golden_op(&mut e, def, present);
    e.output();
    e.finish()
}

/// Each fixture [`with_fixtures`] feeds `def`, as a program of its own.
fn fixtures_alone(def: &OpDef, dims: u8, size: [u32; 3]) -> Vec<Vec<u8>> {
    def.inputs
        .iter()
        .enumerate()
        .filter(|(k, input)| uses_input(*k, input))
        .map(|(k, input)| {
            let mut e = Encoder::new();
            let mut pending = (dims > 0).then_some((dims, size));
            write_fixture(&mut e, def, k, input, dims, &mut pending);
            e.output();
            e.finish()
        })
        .collect()
}

/// An RGBA field of four different greys: the fixtures as red, green and blue, white noise as
/// alpha.
fn colour_fixture(e: &mut Encoder) {
    for name in FIXTURES.iter().copied().chain(["white_noise"]) {
        e.op_defaults(op(name), 0).unwrap();
    }
    e.op_defaults(op("compose"), 0b1111).unwrap();
}

/// Emits a value of `kind` for input `k` of a golden: a fixture generator for fields, the sky
/// for cube maps, a terrain (2D) or marching-cubes mesh (3D) of a fixture for meshes, and for scene
/// parts the first operator of the list that makes that kind, its required inputs fed the same
/// way (so a new scene operator gets fixtures for free).
pub fn fixture(
    e: &mut Encoder,
    kind: Kind,
    k: usize,
    dims: u8,
    pending: &mut Option<(u8, [u32; 3])>,
) {
    let mut generator = |e: &mut Encoder, name: &str| {
        if let Some((dims, size)) = pending.take() {
            e.size(dims, size);
        }
        e.op_defaults(op(name), 0).unwrap();
    };
    match kind {
        Kind::Field => generator(e, FIXTURES[k % FIXTURES.len()]),
        Kind::Cube => generator(e, "sky"),
        Kind::Mesh => {
            generator(e, FIXTURES[k % FIXTURES.len()]);
            let mesher = if dims == 3 {
                "marching_cubes"
            } else {
                "terrain"
            };
            e.op_defaults(op(mesher), 0).unwrap();
        }
        _ => {
            let maker = OPS
                .iter()
                .find(|o| o.output == kind)
                .unwrap_or_else(|| panic!("no operator makes {kind:?}"));
            let mut present = 0u8;
            let mut optional = 0;
            for (i, input) in maker.inputs.iter().enumerate() {
                if input.optional {
                    optional += 1;
                    // Joining operators (every input optional and of the output's kind) get
                    // their first input.
                    let joins = maker.inputs.len() > 1
                        && maker.inputs.iter().all(|x| x.optional && x.kind == kind);
                    if joins && optional == 1 {
                        present |= 1;
                    } else {
                        continue;
                    }
                }
                fixture(e, input.kind, i, dims, pending);
            }
            e.op_defaults(maker, present).unwrap();
        }
    }
}

/// Writes operator `name` with the parameters in `set` (by name) and the rest at their defaults.
pub fn op_set(e: &mut Encoder, name: &str, present: u8, set: &[(&str, ParamValue<'_>)]) {
    use grotto_runtime::ops::ParamDefault as D;
    let def = op(name);
    let stops: Vec<Vec<[f32; 5]>> = def
        .params
        .iter()
        .filter_map(|p| match p.default {
            D::Stops(s) => Some(
                s.iter()
                    .map(|s| s.map(grotto_runtime::codec::unorm8))
                    .collect(),
            ),
            _ => None,
        })
        .collect();
    let mut next_stops = stops.iter();
    let values: Vec<ParamValue<'_>> = def
        .params
        .iter()
        .map(|p| {
            let given = set.iter().find(|(n, _)| *n == p.name).map(|(_, v)| *v);
            let default = match p.default {
                D::Num(v) => ParamValue::Num(v),
                D::Rgba(c) => ParamValue::Rgba(c.map(grotto_runtime::codec::unorm8)),
                D::Stops(_) => ParamValue::Stops(next_stops.next().map_or(&[][..], |s| &s[..])),
                D::Keys(k) => ParamValue::Keys(k),
                D::Text(t) => ParamValue::Text(t),
                D::Kernel {
                    dims,
                    taps,
                    weights,
                } => ParamValue::Kernel {
                    dims,
                    taps,
                    weights,
                },
            };
            given.unwrap_or(default)
        })
        .collect();
    e.op(def, present, &values)
        .unwrap_or_else(|err| panic!("{name}: {err}"));
}

pub fn load(bytes: &[u8]) -> ValidatedProgram {
    Program::load(bytes, &Limits::default()).unwrap_or_else(|e| panic!("{e}"))
}

pub fn run(bytes: &[u8], threads: usize) -> Vec<Value> {
    Executor::with_threads(threads).run(&load(bytes)).unwrap()
}

/// FNV-1a over the bits of every value (shape included), as 16 hex digits.
pub fn hash_values(values: &[Value]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for v in values {
        if v.kind().is_scene_part() {
            // Scene parts: their digest, and for what plays, the frames at a few times (objects
            // with simulated systems play in a scene of their own, so the systems are stepped
            // and their particles and moving vertices reach the hash; objects without any keep
            // the hash they had before simulation existed).
            eat(&grotto_runtime::digest::value(v).to_le_bytes());
            let intro = match v {
                Value::Object(o) if o.points() > 0 => Some(play_objects(v)),
                _ => grotto_runtime::Intro::new(std::slice::from_ref(v)).ok(),
            };
            if let Some(mut intro) = intro {
                for t in [0.0, 0.4, 2.5, 7.25, 1e9] {
                    eat(&grotto_runtime::digest::frame(&intro.frame(t)).to_le_bytes());
                }
            }
            continue;
        }
        eat(&[v.kind() as u8]);
        if let Some(f) = v.field() {
            let s = f.shape();
            eat(&[s.dims, s.channels]);
            for d in s.size {
                eat(&d.to_le_bytes());
            }
            for x in f.data() {
                eat(&x.to_bits().to_le_bytes());
            }
        }
        if let Some(m) = v.mesh() {
            for list in [&m.positions, &m.normals] {
                eat(&(list.len() as u64).to_le_bytes());
                for x in list.iter().flatten() {
                    eat(&x.to_bits().to_le_bytes());
                }
            }
            eat(&(m.uvs.len() as u64).to_le_bytes());
            for x in m.uvs.iter().flatten() {
                eat(&x.to_bits().to_le_bytes());
            }
            eat(&(m.indices.len() as u64).to_le_bytes());
            for i in &m.indices {
                eat(&i.to_le_bytes());
            }
        }
    }
    format!("{h:016x}")
}

/// An objects value played in a scene of its own: 8 s, an orbiting camera around the middle of
/// the unit cube (where a cave's mesh and its systems sit).
pub fn play_objects(objects: &Value) -> grotto_runtime::Intro {
    use grotto_runtime::scene::{Camera, Fog, Light, Orbit, SceneDef, Scenes, Timeline};
    use std::sync::Arc;
    let scene = SceneDef {
        objects: Some(Arc::new(objects.clone())),
        camera: Arc::new(Value::Camera(Camera::Orbit(Orbit {
            centre: [0.5, 0.5, 0.5],
            radius: 1.5,
            height: 0.25,
            speed: 0.05,
            phase: 0.0,
            fov: 40.0,
        }))),
        sky: None,
        duration: 8.0,
        fade_in: 0.0,
        fade_out: 0.0,
        light: Light {
            direction: [0.0, 1.0, 0.0],
            colour: [1.0; 3],
            ambient: [0.2; 3],
        },
        fog: Fog {
            colour: [0.0; 3],
            density: 0.0,
            falloff: 0.0,
            base: 0.0,
        },
        far: 64.0,
    };
    grotto_runtime::Intro::from_timeline(&Timeline {
        scenes: Scenes {
            scenes: vec![scene],
        },
        texts: Default::default(),
        bpm: 0.0,
        music_start: 0.0,
    })
    .unwrap()
}

pub fn goldens_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/goldens")
}

pub fn update_snapshots() -> bool {
    std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| v != "0")
}

/// An 8-bit picture of a value (the runtime's preview layout); `None` for meshes.
pub fn to_rgba8(value: &Value) -> Option<(u32, u32, Vec<u8>)> {
    grotto_runtime::preview::to_rgba8(value)
}

pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().unwrap();
    writer.write_image_data(rgba).unwrap();
}
