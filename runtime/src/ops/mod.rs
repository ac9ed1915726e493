//! The operator list: the one place an operator is declared (DESIGN.md, principle 1).
//!
//! Each entry of [`OPS`] gives an operator's stable opcode, its inputs and output, its parameters
//! (codec, range, default, labels) and the two functions behind it: `infer` (output type and cost,
//! run by the validator before anything is allocated) and `run`. The decoder, validator, executor,
//! encoder, disassembler, graph-core's registry, the editor's menus and widgets, and the per-operator
//! tests are all derived from this table; adding an operator touches this list and one function.
//!
//! A const table was chosen over a `for_each_operator!`-style macro: the entries stay plain Rust
//! that rustfmt and rust-analyzer understand, and `tests/opcodes.txt` pins the append-only numbering
//! (a test fails if an opcode is renumbered or reused). All text goes through `meta!`, so an intro
//! built without the `meta` feature links no names.

mod combine;
mod def;
mod filter;
mod gate;
mod geometry;
mod midpoint;
mod noise;
mod perlin;
mod perlin_rows;
mod scene;
mod sim;
mod sky;
mod voronoi;
mod warp;

pub use def::{
    Category, Counted, InferCtx, Inferred, InputDef, OpCtx, OpDef, ParamDef, ParamDefault, Params,
    TypeError,
};
pub use filter::{SLOPE_UNIT, blur_radii, box_blur, box_blur_axis, box_blur_reference, run_length};
#[cfg(feature = "meta")]
pub use gate::feature;
pub use gate::{FEATURE_PREFIX, compiled, used_by};
pub(crate) use gate::{outputs, outputs_scene_parts};
pub use geometry::{Extract, MC, MT, NormalMode, Scheme, extract, noise_1d, terrain, tunnel_curve};
pub use midpoint::{midpoint_field, midpoint_raw};
pub use perlin::{PerlinParams, perlin_point, perlin_reference};
pub use perlin_rows::perlin_field;
pub use scene::srgb_to_linear;
pub use sky::{
    CLOUD_PERIOD, CloudLayer, GLOW_PEAK, GROUND_NADIR, SkyElement, SkyGradient, Sun, angle_between,
    blend, cube, paint, pow01,
};
pub use voronoi::{VoronoiMode, voronoi_brute_force, voronoi_field, voronoi_points};

use crate::codec::Codec;
use crate::field::Kind;

/// First opcode of the operator list; opcodes below it are control instructions.
pub const FIRST_OPCODE: u8 = 0x10;

/// The operator with this opcode.
pub fn by_opcode(opcode: u8) -> Option<&'static OpDef> {
    OPS.get(usize::from(opcode.checked_sub(FIRST_OPCODE)?))
}

/// The operator with this name (with the `meta` feature; names are empty without it).
#[cfg(feature = "meta")]
pub fn by_name(name: &str) -> Option<&'static OpDef> {
    OPS.iter().find(|op| op.name == name)
}

const fn input(name: &'static str) -> InputDef {
    InputDef {
        name,
        kind: Kind::Field,
        optional: false,
    }
}

const fn optional(name: &'static str) -> InputDef {
    InputDef {
        name,
        kind: Kind::Field,
        optional: true,
    }
}

const fn cube_input(name: &'static str) -> InputDef {
    InputDef {
        name,
        kind: Kind::Cube,
        optional: false,
    }
}

/// A required input of `kind`.
const fn pin(name: &'static str, kind: Kind) -> InputDef {
    InputDef {
        name,
        kind,
        optional: false,
    }
}

/// An optional input of `kind`.
const fn optional_pin(name: &'static str, kind: Kind) -> InputDef {
    InputDef {
        name,
        kind,
        optional: true,
    }
}

/// Seconds, as whole centiseconds.
const fn time(name: &'static str, label: &'static str, max: f32, default: f32) -> ParamDef {
    ParamDef {
        name,
        label,
        codec: Codec::Time,
        min: 0.0,
        max,
        default: ParamDefault::Num(default),
        labels: &[],
    }
}

/// A small float in `[min, max]`.
const fn small(
    name: &'static str,
    label: &'static str,
    min: f32,
    max: f32,
    default: f32,
) -> ParamDef {
    num(name, label, Codec::Small, min, max, default)
}

/// How far a scene may reach from its origin, in world units.
const WORLD: f32 = 4096.0;

/// Position, rotation and scale of objects and transforms.
const PLACEMENT: [ParamDef; 7] = [
    small(meta!("x"), meta!("Position x"), -WORLD, WORLD, 0.0),
    small(meta!("y"), meta!("Position y"), -WORLD, WORLD, 0.0),
    small(meta!("z"), meta!("Position z"), -WORLD, WORLD, 0.0),
    small(meta!("yaw"), meta!("Yaw (degrees)"), -360.0, 360.0, 0.0),
    small(meta!("pitch"), meta!("Pitch (degrees)"), -360.0, 360.0, 0.0),
    small(meta!("roll"), meta!("Roll (degrees)"), -360.0, 360.0, 0.0),
    small(meta!("scale"), meta!("Scale"), 0.0, WORLD, 1.0),
];

/// The parameters of an object: its placement and a spin.
const OBJECT_PARAMS: [ParamDef; 8] = [
    PLACEMENT[0],
    PLACEMENT[1],
    PLACEMENT[2],
    PLACEMENT[3],
    PLACEMENT[4],
    PLACEMENT[5],
    PLACEMENT[6],
    small(
        meta!("spin"),
        meta!("Spin (turns per second)"),
        -16.0,
        16.0,
        0.0,
    ),
];

/// The parameters of a surface (also the first of nothing else: one list, one order).
const SURFACE: [ParamDef; 5] = [
    colour(
        meta!("colour"),
        meta!("Colour (tint)"),
        [255, 255, 255, 255],
    ),
    small(
        meta!("scale"),
        meta!("Texture repeats per unit"),
        0.0,
        1024.0,
        4.0,
    ),
    small(meta!("bump"), meta!("Bump strength"), 0.0, 16.0, 1.0),
    num(
        meta!("specular"),
        meta!("Specular"),
        Codec::Q8,
        0.0,
        1.0,
        51.0 / 255.0,
    ),
    small(meta!("sharpness"), meta!("Blend sharpness"), 1.0, 64.0, 4.0),
];

const OBJECTS: Kind = Kind::Object;
const SCENES: Kind = Kind::Scene;

/// Eight optional inputs of one kind, for operators that join lists.
const fn eight(kind: Kind) -> [InputDef; 8] {
    [
        optional_pin(meta!("1"), kind),
        optional_pin(meta!("2"), kind),
        optional_pin(meta!("3"), kind),
        optional_pin(meta!("4"), kind),
        optional_pin(meta!("5"), kind),
        optional_pin(meta!("6"), kind),
        optional_pin(meta!("7"), kind),
        optional_pin(meta!("8"), kind),
    ]
}

/// The default camera path: a slow push-in over ten seconds.
const DEFAULT_KEYS: &[[f32; 11]] = &[
    [0.0, 0.0, 0.5, 2.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 60.0],
    [10.0, 0.0, 0.5, 1.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 60.0],
];

const fn num(
    name: &'static str,
    label: &'static str,
    codec: Codec,
    min: f32,
    max: f32,
    default: f32,
) -> ParamDef {
    ParamDef {
        name,
        label,
        codec,
        min,
        max,
        default: ParamDefault::Num(default),
        labels: &[],
    }
}

const fn seed() -> ParamDef {
    num(meta!("seed"), meta!("Seed"), Codec::Seed, 0.0, 255.0, 0.0)
}

const fn colour(name: &'static str, label: &'static str, rgba: [u8; 4]) -> ParamDef {
    ParamDef {
        name,
        label,
        codec: Codec::Rgba8,
        min: 0.0,
        max: 1.0,
        default: ParamDefault::Rgba(rgba),
        labels: &[],
    }
}

const fn choice(
    name: &'static str,
    label: &'static str,
    labels: &'static [&'static str],
    count: u8,
    default: u8,
) -> ParamDef {
    ParamDef {
        name,
        label,
        codec: Codec::Enum(count),
        min: 0.0,
        max: (count - 1) as f32,
        default: ParamDefault::Num(default as f32),
        labels,
    }
}

/// Enum labels, or none without `meta`.
macro_rules! labels {
    ($($l:literal),* $(,)?) => {{
        const L: &[&str] = &[$($l),*];
        if cfg!(feature = "meta") { L } else { &[] }
    }};
}

const A: InputDef = input(meta!("a"));
const B: InputDef = input(meta!("b"));
const IN: InputDef = input(meta!("in"));

/// Sun direction, shared by the sky gradient and the sun.
const AZIMUTH: ParamDef = num(
    meta!("azimuth"),
    meta!("Sun azimuth (turns)"),
    Codec::Q8,
    0.0,
    1.0,
    0.0,
);
const ELEVATION: ParamDef = num(
    meta!("elevation"),
    meta!("Sun elevation (turns)"),
    Codec::Q8,
    -0.25,
    0.25,
    0.050_000_012,
);

/// How a mesh operator computes its normals (G6).
const NORMALS: ParamDef = choice(
    meta!("normals"),
    meta!("Normals"),
    labels!["Face", "Average", "Area-weighted", "Gradient"],
    4,
    3,
);

/// Threshold, smoothing and normals: the parameters of marching cubes and tetrahedra.
const SURFACE_PARAMS: &[ParamDef] = &[
    num(
        meta!("threshold"),
        meta!("Threshold"),
        Codec::Small,
        0.0,
        1.0,
        0.5,
    ),
    choice(
        meta!("smoothing"),
        meta!("Smoothing"),
        labels!["Off (edge midpoints)", "On (interpolated)"],
        2,
        1,
    ),
    NORMALS,
];

/// Where a simulated system sits in its object space (a cave mesh's `[0, 1)³`), and how it turns.
const SIM_PLACEMENT: [ParamDef; 6] = [
    small(meta!("x"), meta!("Position x"), -WORLD, WORLD, 0.5),
    small(meta!("y"), meta!("Position y"), -WORLD, WORLD, 0.75),
    small(meta!("z"), meta!("Position z"), -WORLD, WORLD, 0.5),
    small(meta!("yaw"), meta!("Yaw (degrees)"), -360.0, 360.0, 0.0),
    small(meta!("pitch"), meta!("Pitch (degrees)"), -360.0, 360.0, 0.0),
    small(meta!("roll"), meta!("Roll (degrees)"), -360.0, 360.0, 0.0),
];

/// Collision parameters: the volume's threshold and the loss factor of a bounce.
const fn threshold_param() -> ParamDef {
    small(
        meta!("threshold"),
        meta!("Collision threshold (as meshed)"),
        0.0,
        1.0,
        0.5,
    )
}

const fn bounce_param(default: f32) -> ParamDef {
    num(
        meta!("bounce"),
        meta!("Velocity kept at a bounce (loss factor)"),
        Codec::Q8,
        0.0,
        1.0,
        default,
    )
}

/// The parameters of every elastic system, after its shape's and before its placement (the
/// order `ops/sim.rs` reads them in).
const ELASTIC: [ParamDef; 8] = [
    small(
        meta!("mass"),
        meta!("Mass per node"),
        1.0 / 4096.0,
        64.0,
        1.0 / 1024.0,
    ),
    small(
        meta!("stiffness"),
        meta!("Spring stiffness k"),
        0.0,
        32768.0,
        8.0,
    ),
    small(
        meta!("damping"),
        meta!("Damping (per second)"),
        0.0,
        64.0,
        1.0,
    ),
    small(
        meta!("gravity"),
        meta!("Gravity (units per s², along -y)"),
        -64.0,
        64.0,
        0.5,
    ),
    choice(
        meta!("integrator"),
        meta!("Integrator"),
        labels!["Euler", "Runge-Kutta 4"],
        2,
        1,
    ),
    num(
        meta!("substeps"),
        meta!("Substeps per 1/120 s"),
        Codec::U8,
        1.0,
        16.0,
        1.0,
    ),
    threshold_param(),
    bounce_param(77.0 / 255.0),
];

/// Elastic systems: the shape's parameters, then [`ELASTIC`], then [`SIM_PLACEMENT`].
const fn elastic_params<const S: usize, const N: usize>(shape: [ParamDef; S]) -> [ParamDef; N] {
    let mut out = [ELASTIC[0]; N];
    let mut i = 0;
    while i < S {
        out[i] = shape[i];
        i += 1;
    }
    let mut j = 0;
    while j < ELASTIC.len() {
        out[S + j] = ELASTIC[j];
        j += 1;
    }
    let mut k = 0;
    while k < SIM_PLACEMENT.len() {
        out[S + ELASTIC.len() + k] = SIM_PLACEMENT[k];
        k += 1;
    }
    out
}

const CARPET_PARAMS: [ParamDef; 20] = elastic_params([
    num(
        meta!("columns"),
        meta!("Columns (nodes)"),
        Codec::U8,
        2.0,
        64.0,
        16.0,
    ),
    num(
        meta!("rows"),
        meta!("Rows (nodes)"),
        Codec::U8,
        2.0,
        64.0,
        16.0,
    ),
    small(meta!("width"), meta!("Width"), 0.0, WORLD, 0.25),
    small(meta!("height"), meta!("Height"), 0.0, WORLD, 0.25),
    choice(
        meta!("anchors"),
        meta!("Hung by"),
        labels!["Top edge", "Top corners"],
        2,
        0,
    ),
    num(
        meta!("bend"),
        meta!("Bend stiffness (share of k)"),
        Codec::Q8,
        0.0,
        1.0,
        128.0 / 255.0,
    ),
]);

const LIANA_SHAPE: [ParamDef; 18] = elastic_params([
    num(
        meta!("segments"),
        meta!("Segments"),
        Codec::U8,
        1.0,
        128.0,
        12.0,
    ),
    small(
        meta!("length"),
        meta!("Segment length"),
        0.0,
        WORLD,
        1.0 / 64.0,
    ),
    small(
        meta!("radius"),
        meta!("Stem radius"),
        0.0,
        WORLD,
        1.0 / 256.0,
    ),
    num(
        meta!("leaves"),
        meta!("Leaves per segment"),
        Codec::U8,
        0.0,
        3.0,
        1.0,
    ),
]);

/// The liana: its shape, the common parameters, then its leaves' looks.
const LIANA_PARAMS: [ParamDef; 21] = {
    let mut out = [LIANA_SHAPE[0]; 21];
    let mut i = 0;
    while i < LIANA_SHAPE.len() {
        out[i] = LIANA_SHAPE[i];
        i += 1;
    }
    out[18] = small(
        meta!("leaf_size"),
        meta!("Leaf size"),
        0.0,
        WORLD,
        1.0 / 64.0,
    );
    out[19] = colour(
        meta!("leaf_colour"),
        meta!("Leaf colour"),
        [110, 160, 70, 255],
    );
    out[20] = seed();
    out
};

const COBWEB_PARAMS: [ParamDef; 18] = elastic_params([
    num(meta!("spokes"), meta!("Spokes"), Codec::U8, 3.0, 32.0, 12.0),
    num(meta!("rings"), meta!("Rings"), Codec::U8, 1.0, 32.0, 6.0),
    small(meta!("radius"), meta!("Radius"), 0.0, WORLD, 0.0625),
    num(
        meta!("tension"),
        meta!("Tension (rest lengths shortened by)"),
        Codec::Q8,
        0.0,
        0.5,
        0.1,
    ),
]);

/// Every operator, in opcode order: `DECLARED` with the operators whose cargo feature is off
/// cut off from their code (they keep their entry, see `gate`).
pub static OPS: [OpDef; DECLARED.len()] = gate::compiled_only(DECLARED, gate::MASK);

/// Every operator as declared, in opcode order. Append only: an opcode is never renumbered or
/// reused.
const DECLARED: [OpDef; 52] = [
    // --- Generators (R1–R3, V1–V3, T4) ---------------------------------------------------------
    OpDef {
        opcode: 0x10,
        name: meta!("white_noise"),
        label: meta!("White noise"),
        category: Category::Generator,
        doc: meta!("Every sample an independent value in [0, 1) from the R1 hash"),
        inputs: &[],
        output: Kind::Field,
        params: &[seed()],
        sized: true,
        infer: noise::infer_white,
        run: noise::run_white,
    },
    OpDef {
        opcode: 0x11,
        name: meta!("perlin"),
        label: meta!("Perlin fBm"),
        category: Category::Generator,
        doc: meta!("Tileable Perlin gradient noise summed over octaves (R2)"),
        inputs: &[],
        output: Kind::Field,
        params: &[
            seed(),
            num(
                meta!("frequency"),
                meta!("Frequency (cells per tile)"),
                Codec::U8,
                1.0,
                64.0,
                4.0,
            ),
            num(
                meta!("octaves"),
                meta!("Octaves"),
                Codec::U8,
                1.0,
                12.0,
                6.0,
            ),
            num(
                meta!("persistence"),
                meta!("Persistence"),
                Codec::Small,
                0.0,
                1.0,
                0.5,
            ),
            num(
                meta!("amplitude"),
                meta!("Amplitude"),
                Codec::Small,
                0.0,
                16.0,
                2.0,
            ),
        ],
        sized: true,
        infer: noise::infer_perlin,
        run: noise::run_perlin,
    },
    OpDef {
        opcode: 0x12,
        name: meta!("midpoint"),
        label: meta!("Midpoint noise"),
        category: Category::Generator,
        doc: meta!(
            "Tileable midpoint-displacement noise in 1D, 2D or 3D (R3, the thesis's main noise)"
        ),
        inputs: &[],
        output: Kind::Field,
        params: &[
            seed(),
            num(
                meta!("smoothing"),
                meta!("Smoothing factor"),
                Codec::Small,
                1.0,
                8.0,
                2.0,
            ),
            num(meta!("range"), meta!("Range"), Codec::Small, 0.0, 1.0, 1.0),
        ],
        sized: true,
        infer: noise::infer_midpoint,
        run: noise::run_midpoint,
    },
    OpDef {
        opcode: 0x13,
        name: meta!("voronoi"),
        label: meta!("Voronoi distance"),
        category: Category::Generator,
        doc: meta!("Normalised toroidal distance to the nearest cell centres (V1–V3)"),
        inputs: &[],
        output: Kind::Field,
        params: &[
            seed(),
            num(
                meta!("count"),
                meta!("Cells"),
                Codec::UVar,
                1.0,
                4096.0,
                16.0,
            ),
            choice(
                meta!("mode"),
                meta!("Distance"),
                labels!["F1", "F2", "F2 - F1"],
                3,
                0,
            ),
        ],
        sized: true,
        infer: voronoi::infer,
        run: voronoi::run,
    },
    OpDef {
        opcode: 0x14,
        name: meta!("constant"),
        label: meta!("Constant colour"),
        category: Category::Generator,
        doc: meta!("One RGBA colour everywhere"),
        inputs: &[],
        output: Kind::Field,
        params: &[colour(
            meta!("colour"),
            meta!("Colour"),
            [128, 128, 128, 255],
        )],
        sized: true,
        infer: combine::infer_constant,
        run: combine::run_constant,
    },
    // --- Colour and value (T1, T4 utilities) ---------------------------------------------------
    OpDef {
        opcode: 0x15,
        name: meta!("gradient"),
        label: meta!("Colour gradient"),
        category: Category::Color,
        doc: meta!("Maps grey through RGBA control points (T1)"),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            ParamDef {
                name: meta!("stops"),
                label: meta!("Gradient"),
                codec: Codec::Gradient,
                min: 0.0,
                max: 1.0,
                default: ParamDefault::Stops(&[[0, 0, 0, 0, 255], [255, 255, 255, 255, 255]]),
                labels: &[],
            },
            choice(
                meta!("interpolation"),
                meta!("Interpolation"),
                labels!["Linear", "Smooth"],
                2,
                0,
            ),
        ],
        sized: false,
        infer: combine::infer_gradient,
        run: combine::run_gradient,
    },
    OpDef {
        opcode: 0x16,
        name: meta!("invert"),
        label: meta!("Invert"),
        category: Category::Color,
        doc: meta!("1 - v on the colour channels; alpha is kept"),
        inputs: &[IN],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_same,
        run: combine::run_invert,
    },
    OpDef {
        opcode: 0x17,
        name: meta!("remap"),
        label: meta!("Range remap"),
        category: Category::Color,
        doc: meta!("Maps [in min, in max] linearly onto [out min, out max]; alpha is kept"),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            num(
                meta!("in_min"),
                meta!("In min"),
                Codec::Small,
                -16.0,
                16.0,
                0.0,
            ),
            num(
                meta!("in_max"),
                meta!("In max"),
                Codec::Small,
                -16.0,
                16.0,
                1.0,
            ),
            num(
                meta!("out_min"),
                meta!("Out min"),
                Codec::Small,
                -16.0,
                16.0,
                0.0,
            ),
            num(
                meta!("out_max"),
                meta!("Out max"),
                Codec::Small,
                -16.0,
                16.0,
                1.0,
            ),
        ],
        sized: false,
        infer: combine::infer_same,
        run: combine::run_remap,
    },
    OpDef {
        opcode: 0x18,
        name: meta!("clamp"),
        label: meta!("Clamp"),
        category: Category::Color,
        doc: meta!("Clamps every channel into [min, max]"),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            num(meta!("min"), meta!("Min"), Codec::Small, -16.0, 16.0, 0.0),
            num(meta!("max"), meta!("Max"), Codec::Small, -16.0, 16.0, 1.0),
        ],
        sized: false,
        infer: combine::infer_same,
        run: combine::run_clamp,
    },
    OpDef {
        opcode: 0x19,
        name: meta!("extract"),
        label: meta!("Extract channel"),
        category: Category::Color,
        doc: meta!("One channel (or the luma) as grey (T4)"),
        inputs: &[IN],
        output: Kind::Field,
        params: &[choice(
            meta!("channel"),
            meta!("Channel"),
            labels!["R", "G", "B", "A", "Luma"],
            5,
            0,
        )],
        sized: false,
        infer: combine::infer_extract,
        run: combine::run_extract,
    },
    OpDef {
        opcode: 0x1A,
        name: meta!("compose"),
        label: meta!("Compose channels"),
        category: Category::Color,
        doc: meta!("Up to four greys into one multi-channel field; absent channels are 0 (T4)"),
        inputs: &[
            optional(meta!("r")),
            optional(meta!("g")),
            optional(meta!("b")),
            optional(meta!("a")),
        ],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_compose,
        run: combine::run_compose,
    },
    // --- Combine (T4) -------------------------------------------------------------------------
    OpDef {
        opcode: 0x1B,
        name: meta!("add"),
        label: meta!("Add"),
        category: Category::Combine,
        doc: meta!("a + b per channel; a grey input applies to every colour channel"),
        inputs: &[A, B],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_binary,
        run: combine::run_add,
    },
    OpDef {
        opcode: 0x1C,
        name: meta!("subtract"),
        label: meta!("Subtract"),
        category: Category::Combine,
        doc: meta!("a - b per channel"),
        inputs: &[A, B],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_binary,
        run: combine::run_subtract,
    },
    OpDef {
        opcode: 0x1D,
        name: meta!("multiply"),
        label: meta!("Multiply"),
        category: Category::Combine,
        doc: meta!("a · b per channel"),
        inputs: &[A, B],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_binary,
        run: combine::run_multiply,
    },
    OpDef {
        opcode: 0x1E,
        name: meta!("min"),
        label: meta!("Minimum"),
        category: Category::Combine,
        doc: meta!("min(a, b) per channel"),
        inputs: &[A, B],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_binary,
        run: combine::run_min,
    },
    OpDef {
        opcode: 0x1F,
        name: meta!("max"),
        label: meta!("Maximum"),
        category: Category::Combine,
        doc: meta!("max(a, b) per channel"),
        inputs: &[A, B],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_binary,
        run: combine::run_max,
    },
    OpDef {
        opcode: 0x20,
        name: meta!("blend"),
        label: meta!("Alpha blend"),
        category: Category::Combine,
        doc: meta!("top over base by top's alpha times opacity: a·c + (1 - a)·cp (eq. 3.8)"),
        inputs: &[input(meta!("base")), input(meta!("top"))],
        output: Kind::Field,
        params: &[num(
            meta!("opacity"),
            meta!("Opacity"),
            Codec::Q8,
            0.0,
            1.0,
            1.0,
        )],
        sized: false,
        infer: combine::infer_binary,
        run: combine::run_blend,
    },
    OpDef {
        opcode: 0x21,
        name: meta!("mix"),
        label: meta!("Mix by mask"),
        category: Category::Combine,
        doc: meta!("a + (b - a)·mask, the mask read as grey"),
        inputs: &[A, B, input(meta!("mask"))],
        output: Kind::Field,
        params: &[],
        sized: false,
        infer: combine::infer_mix,
        run: combine::run_mix,
    },
    // --- Filters (T2) ---------------------------------------------------------------------------
    OpDef {
        opcode: 0x22,
        name: meta!("blur"),
        label: meta!("Box blur"),
        category: Category::Filter,
        doc: meta!(
            "Box blur with wrap; radius as a fraction of each axis; 3 passes approximate a Gaussian (T2)"
        ),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            num(
                meta!("radius"),
                meta!("Radius (fraction of size)"),
                Codec::Q8,
                0.0,
                0.25,
                0.015_686_275,
            ),
            num(meta!("passes"), meta!("Passes"), Codec::U8, 1.0, 4.0, 1.0),
        ],
        sized: false,
        infer: filter::infer_blur,
        run: filter::run_blur,
    },
    OpDef {
        opcode: 0x23,
        name: meta!("edges"),
        label: meta!("Edge detect"),
        category: Category::Filter,
        doc: meta!(
            "Gradient magnitude per channel (Sobel in 2D, central differences in 1D/3D), with wrap (T2)"
        ),
        inputs: &[IN],
        output: Kind::Field,
        params: &[num(
            meta!("strength"),
            meta!("Strength"),
            Codec::Small,
            0.0,
            64.0,
            1.0,
        )],
        sized: false,
        infer: filter::infer_edges,
        run: filter::run_edges,
    },
    OpDef {
        opcode: 0x24,
        name: meta!("convolve"),
        label: meta!("Convolve"),
        category: Category::Filter,
        doc: meta!(
            "A general 1D/2D/3D kernel with wrap; the kernel's dimensions must match the input's (T2)"
        ),
        inputs: &[IN],
        output: Kind::Field,
        params: &[ParamDef {
            name: meta!("kernel"),
            label: meta!("Kernel"),
            codec: Codec::Kernel,
            min: -64.0,
            max: 64.0,
            default: ParamDefault::Kernel {
                dims: 2,
                taps: 3,
                weights: &[0.0, -1.0, 0.0, -1.0, 4.0, -1.0, 0.0, -1.0, 0.0],
            },
            labels: &[],
        }],
        sized: false,
        infer: filter::infer_convolve,
        run: filter::run_convolve,
    },
    // --- Warps (T3, T5) -------------------------------------------------------------------------
    OpDef {
        opcode: 0x25,
        name: meta!("warp"),
        label: meta!("Local transform"),
        category: Category::Warp,
        doc: meta!(
            "Reads the input at I + r·(cos 2πa, sin 2πa), a = input(I), repeated k times (T3)"
        ),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            num(
                meta!("radius"),
                meta!("Radius (fraction of width)"),
                Codec::Q8,
                0.0,
                0.25,
                0.031_372_55,
            ),
            num(meta!("repeat"), meta!("Repeat"), Codec::U8, 1.0, 16.0, 1.0),
        ],
        sized: false,
        infer: warp::infer_warp,
        run: warp::run_warp,
    },
    OpDef {
        opcode: 0x26,
        name: meta!("displace"),
        label: meta!("Displace"),
        category: Category::Warp,
        doc: meta!(
            "Reads the source at an offset from the map: an angle if grey, a vector (r, g) if colour (T3)"
        ),
        inputs: &[input(meta!("source")), input(meta!("map"))],
        output: Kind::Field,
        params: &[num(
            meta!("strength"),
            meta!("Strength (fraction of width)"),
            Codec::Q8,
            0.0,
            0.25,
            0.031_372_55,
        )],
        sized: false,
        infer: warp::infer_displace,
        run: warp::run_displace,
    },
    OpDef {
        opcode: 0x27,
        name: meta!("normal_map"),
        label: meta!("Normal map"),
        category: Category::Warp,
        doc: meta!("Height (grey) to a tangent-space normal map (u, v, w)·½ + ½ (T5)"),
        inputs: &[input(meta!("height"))],
        output: Kind::Field,
        params: &[num(
            meta!("strength"),
            meta!("Strength"),
            Codec::Small,
            0.0,
            64.0,
            1.0,
        )],
        sized: false,
        infer: warp::infer_normal_map,
        run: warp::run_normal_map,
    },
    // --- Sky (S2) -------------------------------------------------------------------------------
    OpDef {
        opcode: 0x28,
        name: meta!("sky"),
        label: meta!("Sky gradient"),
        category: Category::Sky,
        doc: meta!(
            "Cube map of the sky's colour: start near the sun, base between, end opposite, horizon below (S2)"
        ),
        inputs: &[],
        output: Kind::Cube,
        params: &[
            colour(
                meta!("horizon"),
                meta!("Horizon colour"),
                [235, 215, 190, 255],
            ),
            colour(
                meta!("start"),
                meta!("Colour near the sun"),
                [255, 225, 170, 255],
            ),
            colour(meta!("base"), meta!("Base colour"), [110, 165, 230, 255]),
            colour(
                meta!("end"),
                meta!("Colour opposite the sun"),
                [60, 105, 195, 255],
            ),
            AZIMUTH,
            ELEVATION,
            num(
                meta!("exponent"),
                meta!("Horizon exponent"),
                Codec::Small,
                0.0,
                256.0,
                4.0,
            ),
        ],
        sized: true,
        infer: sky::infer_sky,
        run: sky::run_sky,
    },
    OpDef {
        opcode: 0x29,
        name: meta!("sun"),
        label: meta!("Sun"),
        category: Category::Sky,
        doc: meta!(
            "A sun disc of a given solid angle with a glow, blended over the sky (S2, eq. 3.8)"
        ),
        inputs: &[cube_input(meta!("sky"))],
        output: Kind::Cube,
        params: &[
            AZIMUTH,
            ELEVATION,
            num(
                meta!("size"),
                meta!("Size (steradians)"),
                Codec::Small,
                0.0,
                1.0,
                0.006_801_605,
            ),
            colour(meta!("colour"), meta!("Colour"), [255, 252, 240, 255]),
            num(
                meta!("edge"),
                meta!("Edge exponent"),
                Codec::Small,
                0.0,
                256.0,
                16.0,
            ),
            num(
                meta!("glow"),
                meta!("Glow size (radians)"),
                Codec::Small,
                0.0,
                4.0,
                0.5,
            ),
        ],
        sized: false,
        infer: sky::infer_same_cube,
        run: sky::run_sun,
    },
    OpDef {
        opcode: 0x2A,
        name: meta!("clouds"),
        label: meta!("Cloud layer"),
        category: Category::Sky,
        doc: meta!(
            "Perlin fBm on a plane above the viewer, fading toward the horizon, blended over the sky (S2)"
        ),
        inputs: &[cube_input(meta!("sky"))],
        output: Kind::Cube,
        params: &[
            seed(),
            num(
                meta!("frequency"),
                meta!("Frequency"),
                Codec::U8,
                1.0,
                64.0,
                2.0,
            ),
            num(
                meta!("octaves"),
                meta!("Octaves"),
                Codec::U8,
                1.0,
                12.0,
                5.0,
            ),
            num(
                meta!("persistence"),
                meta!("Persistence"),
                Codec::Small,
                0.0,
                1.0,
                0.5,
            ),
            num(
                meta!("amplitude"),
                meta!("Amplitude"),
                Codec::Small,
                0.0,
                16.0,
                1.0,
            ),
            num(
                meta!("density"),
                meta!("Density"),
                Codec::Small,
                0.0,
                64.0,
                4.0,
            ),
            num(
                meta!("coverage"),
                meta!("Coverage"),
                Codec::Q8,
                0.0,
                1.0,
                0.4,
            ),
            colour(meta!("colour"), meta!("Colour"), [250, 250, 255, 255]),
            num(
                meta!("fade"),
                meta!("Horizon fade"),
                Codec::Small,
                0.0,
                1.0,
                0.25,
            ),
        ],
        sized: false,
        infer: sky::infer_clouds,
        run: sky::run_clouds,
    },
    // --- Geometry (G1–G8) -----------------------------------------------------------------------
    OpDef {
        opcode: 0x2B,
        name: meta!("threshold"),
        label: meta!("Threshold"),
        category: Category::Color,
        doc: meta!("1 where the value is at least the level, else 0 (G1: inside is density >= T)"),
        inputs: &[IN],
        output: Kind::Field,
        params: &[num(
            meta!("level"),
            meta!("Level"),
            Codec::Small,
            0.0,
            1.0,
            0.5,
        )],
        sized: false,
        infer: geometry::infer_volume,
        run: geometry::run_threshold,
    },
    OpDef {
        opcode: 0x2C,
        name: meta!("falloff"),
        label: meta!("Radial falloff"),
        category: Category::Geometry,
        doc: meta!(
            "Multiplies by a factor falling from 1 at the inner radius to 0 at the outer one, so a cave volume closes (G8)"
        ),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            num(
                meta!("inner"),
                meta!("Inner radius (fraction of size)"),
                Codec::Small,
                0.0,
                1.0,
                0.25,
            ),
            num(
                meta!("outer"),
                meta!("Outer radius (fraction of size)"),
                Codec::Small,
                0.0,
                1.0,
                0.5,
            ),
            num(
                meta!("exponent"),
                meta!("Exponent"),
                Codec::Small,
                0.0,
                16.0,
                1.0,
            ),
        ],
        sized: false,
        infer: geometry::infer_volume,
        run: geometry::run_falloff,
    },
    OpDef {
        opcode: 0x2D,
        name: meta!("tunnel"),
        label: meta!("Tunnel"),
        category: Category::Geometry,
        doc: meta!(
            "Paints or carves tubes along lightning-like curves between opposite corners of a volume (G8)"
        ),
        inputs: &[IN],
        output: Kind::Field,
        params: &[
            seed(),
            num(meta!("count"), meta!("Curves"), Codec::U8, 1.0, 8.0, 2.0),
            num(
                meta!("radius"),
                meta!("Radius (fraction of size)"),
                Codec::Q8,
                0.0,
                0.25,
                0.25 * (82.0 / 255.0),
            ),
            num(
                meta!("wiggle"),
                meta!("Wiggle (fraction of size)"),
                Codec::Q8,
                0.0,
                0.5,
                0.5 * (102.0 / 255.0),
            ),
            num(
                meta!("frequency"),
                meta!("Wiggle frequency"),
                Codec::U8,
                1.0,
                32.0,
                4.0,
            ),
            choice(
                meta!("mode"),
                meta!("Mode"),
                labels!["Carve", "Paint"],
                2,
                0,
            ),
        ],
        sized: false,
        infer: geometry::infer_tunnel,
        run: geometry::run_tunnel,
    },
    OpDef {
        opcode: 0x2E,
        name: meta!("marching_tetrahedra"),
        label: meta!("Marching tetrahedra"),
        category: Category::Geometry,
        doc: meta!(
            "The surface density = T of a 3D volume, six tetrahedra per cube; welded, with normals (G3-G6)"
        ),
        inputs: &[input(meta!("volume"))],
        output: Kind::Mesh,
        params: SURFACE_PARAMS,
        sized: false,
        infer: geometry::infer_mt,
        run: geometry::run_mt,
    },
    OpDef {
        opcode: 0x2F,
        name: meta!("marching_cubes"),
        label: meta!("Marching cubes"),
        category: Category::Geometry,
        doc: meta!(
            "The surface density = T of a 3D volume by a crack-free cube table; welded, with normals (G2, G4-G6)"
        ),
        inputs: &[input(meta!("volume"))],
        output: Kind::Mesh,
        params: SURFACE_PARAMS,
        sized: false,
        infer: geometry::infer_mc,
        run: geometry::run_mc,
    },
    OpDef {
        opcode: 0x30,
        name: meta!("terrain"),
        label: meta!("Terrain"),
        category: Category::Geometry,
        doc: meta!("A height map as a grid mesh of 2(w-1)(h-1) triangles with UVs, y up (G7)"),
        inputs: &[input(meta!("height"))],
        output: Kind::Mesh,
        params: &[
            num(
                meta!("scale"),
                meta!("Height scale (fraction of size)"),
                Codec::Small,
                0.0,
                16.0,
                0.25,
            ),
            NORMALS,
        ],
        sized: false,
        infer: geometry::infer_terrain,
        run: geometry::run_terrain,
    },
    // --- Materials (S1, S6, G7 colouring) --------------------------------------------------------
    OpDef {
        opcode: 0x31,
        name: meta!("surface"),
        label: meta!("Surface"),
        category: Category::Material,
        doc: meta!(
            "A texture and its normal map applied triplanar: C = Σ|n_i|^k·T_i / Σ|n_i|^k (S1, eq. 3.7)"
        ),
        inputs: &[optional(meta!("albedo")), optional(meta!("normal"))],
        output: Kind::Material,
        params: &SURFACE,
        sized: false,
        infer: scene::infer_surface,
        run: scene::run_surface,
    },
    OpDef {
        opcode: 0x32,
        name: meta!("cave_material"),
        label: meta!("Cave material"),
        category: Category::Material,
        doc: meta!(
            "Ceiling, floor and wall surfaces by the normal, 1D layers along y, animated 3D caustics and moisture (S1, §4.2.3)"
        ),
        inputs: &[
            pin(meta!("ceiling"), Kind::Material),
            pin(meta!("floor"), Kind::Material),
            pin(meta!("wall"), Kind::Material),
            optional(meta!("layers")),
            optional(meta!("caustics")),
            optional(meta!("moisture")),
        ],
        output: Kind::Material,
        params: &[
            num(
                meta!("layers_strength"),
                meta!("Layers strength"),
                Codec::Q8,
                0.0,
                1.0,
                128.0 / 255.0,
            ),
            small(
                meta!("layers_scale"),
                meta!("Layers per unit"),
                0.0,
                256.0,
                2.0,
            ),
            num(
                meta!("caustics_strength"),
                meta!("Caustics strength"),
                Codec::Q8,
                0.0,
                1.0,
                128.0 / 255.0,
            ),
            small(
                meta!("caustics_scale"),
                meta!("Caustics per unit"),
                0.0,
                256.0,
                4.0,
            ),
            small(
                meta!("caustics_speed"),
                meta!("Caustics cycles per second"),
                0.0,
                16.0,
                0.25,
            ),
            num(
                meta!("moisture_strength"),
                meta!("Moisture strength"),
                Codec::Q8,
                0.0,
                1.0,
                128.0 / 255.0,
            ),
            num(
                meta!("flat"),
                meta!("Floor/ceiling from normal y"),
                Codec::Q8,
                0.0,
                1.0,
                153.0 / 255.0,
            ),
        ],
        sized: false,
        infer: scene::infer_cave,
        run: scene::run_cave,
    },
    OpDef {
        opcode: 0x33,
        name: meta!("terrain_material"),
        label: meta!("Terrain material"),
        category: Category::Material,
        doc: meta!(
            "Colour by altitude from one gradient, blended with a second by the steepness 1 - |n_y| (G7, §4.2.1)"
        ),
        inputs: &[optional_pin(meta!("detail"), Kind::Material)],
        output: Kind::Material,
        params: &[
            ParamDef {
                name: meta!("altitude"),
                label: meta!("Colour by altitude"),
                codec: Codec::Gradient,
                min: 0.0,
                max: 1.0,
                default: ParamDefault::Stops(&[
                    [0, 70, 90, 50, 255],
                    [110, 110, 100, 70, 255],
                    [190, 140, 135, 125, 255],
                    [220, 245, 245, 250, 255],
                ]),
                labels: &[],
            },
            ParamDef {
                name: meta!("steep"),
                label: meta!("Colour of slopes"),
                codec: Codec::Gradient,
                min: 0.0,
                max: 1.0,
                default: ParamDefault::Stops(&[[0, 85, 75, 60, 255], [255, 120, 115, 110, 255]]),
                labels: &[],
            },
            small(
                meta!("low"),
                meta!("Altitude of the gradient's start"),
                -WORLD,
                WORLD,
                0.0,
            ),
            small(
                meta!("high"),
                meta!("Altitude of the gradient's end"),
                -WORLD,
                WORLD,
                0.25,
            ),
            num(
                meta!("steep_from"),
                meta!("Slope where rock starts"),
                Codec::Q8,
                0.0,
                1.0,
                38.0 / 255.0,
            ),
            num(
                meta!("steep_to"),
                meta!("Slope where rock is full"),
                Codec::Q8,
                0.0,
                1.0,
                115.0 / 255.0,
            ),
        ],
        sized: false,
        infer: scene::infer_terrain_material,
        run: scene::run_terrain_material,
    },
    OpDef {
        opcode: 0x34,
        name: meta!("water_material"),
        label: meta!("Water"),
        category: Category::Material,
        doc: meta!(
            "Reflects a cube map (or the scene captured around it, S2 method 1), rippled by a 3D normal-map sequence animated through z (S6)"
        ),
        inputs: &[
            optional(meta!("ripples")),
            optional_pin(meta!("reflection"), Kind::Cube),
        ],
        output: Kind::Material,
        params: &[
            colour(meta!("colour"), meta!("Colour"), [20, 60, 75, 255]),
            num(
                meta!("reflectivity"),
                meta!("Reflectivity"),
                Codec::Q8,
                0.0,
                1.0,
                77.0 / 255.0,
            ),
            small(
                meta!("ripple_scale"),
                meta!("Ripples per unit"),
                0.0,
                1024.0,
                8.0,
            ),
            small(
                meta!("ripple_speed"),
                meta!("Ripple cycles per second"),
                0.0,
                16.0,
                0.25,
            ),
            small(
                meta!("ripple_strength"),
                meta!("Ripple strength"),
                0.0,
                16.0,
                0.5,
            ),
            small(
                meta!("capture_height"),
                meta!("Capture height above the water"),
                0.0,
                WORLD,
                0.5,
            ),
        ],
        sized: false,
        infer: scene::infer_water,
        run: scene::run_water,
    },
    // --- Objects ----------------------------------------------------------------------------
    OpDef {
        opcode: 0x35,
        name: meta!("object"),
        label: meta!("Object"),
        category: Category::Scene,
        doc: meta!("A mesh drawn with a material, placed, scaled and optionally spinning"),
        inputs: &[
            pin(meta!("mesh"), Kind::Mesh),
            pin(meta!("material"), Kind::Material),
        ],
        output: OBJECTS,
        params: &OBJECT_PARAMS,
        sized: false,
        infer: scene::infer_object,
        run: scene::run_object,
    },
    OpDef {
        opcode: 0x36,
        name: meta!("group"),
        label: meta!("Group"),
        category: Category::Scene,
        doc: meta!("Joins up to eight objects or groups into one (nest groups for more)"),
        inputs: &eight(OBJECTS),
        output: OBJECTS,
        params: &[],
        sized: false,
        infer: scene::infer_group,
        run: scene::run_group,
    },
    OpDef {
        opcode: 0x37,
        name: meta!("transform"),
        label: meta!("Transform"),
        category: Category::Scene,
        doc: meta!("Moves, turns and scales objects or a group as one"),
        inputs: &[pin(meta!("objects"), OBJECTS)],
        output: OBJECTS,
        params: &PLACEMENT,
        sized: false,
        infer: scene::infer_transform,
        run: scene::run_transform,
    },
    // --- Cameras (S7) -----------------------------------------------------------------------
    OpDef {
        opcode: 0x38,
        name: meta!("camera_path"),
        label: meta!("Camera path"),
        category: Category::Scene,
        doc: meta!(
            "Key points (position, view, up, field of view) at times, interpolated by Catmull-Rom (S7, eqs. 3.17-3.19)"
        ),
        inputs: &[],
        output: Kind::Camera,
        params: &[ParamDef {
            name: meta!("keys"),
            label: meta!("Keys"),
            codec: Codec::Keys,
            min: -WORLD,
            max: WORLD,
            default: ParamDefault::Keys(DEFAULT_KEYS),
            labels: &[],
        }],
        sized: false,
        infer: scene::infer_camera_path,
        run: scene::run_camera_path,
    },
    OpDef {
        opcode: 0x39,
        name: meta!("orbit"),
        label: meta!("Orbit camera"),
        category: Category::Scene,
        doc: meta!("Circles a point with a narrow field of view, looking at it (S7, fig. 3.30)"),
        inputs: &[],
        output: Kind::Camera,
        params: &[
            small(meta!("x"), meta!("Centre x"), -WORLD, WORLD, 0.0),
            small(meta!("y"), meta!("Centre y"), -WORLD, WORLD, 0.0),
            small(meta!("z"), meta!("Centre z"), -WORLD, WORLD, 0.0),
            small(meta!("radius"), meta!("Radius"), 0.0, WORLD, 4.0),
            small(
                meta!("height"),
                meta!("Height above the centre"),
                -WORLD,
                WORLD,
                1.0,
            ),
            small(
                meta!("speed"),
                meta!("Turns per second"),
                -16.0,
                16.0,
                0.0625,
            ),
            num(
                meta!("phase"),
                meta!("Start angle (turns)"),
                Codec::Q8,
                0.0,
                1.0,
                0.0,
            ),
            small(
                meta!("fov"),
                meta!("Field of view (degrees)"),
                1.0,
                170.0,
                20.0,
            ),
        ],
        sized: false,
        infer: scene::infer_single_camera,
        run: scene::run_orbit,
    },
    OpDef {
        opcode: 0x3A,
        name: meta!("dolly_zoom"),
        label: meta!("Dolly zoom"),
        category: Category::Scene,
        doc: meta!(
            "Moves toward a subject while widening the field of view so it keeps its size on screen (S7, fig. 3.29)"
        ),
        inputs: &[],
        output: Kind::Camera,
        params: &[
            small(meta!("x"), meta!("Subject x"), -WORLD, WORLD, 0.0),
            small(meta!("y"), meta!("Subject y"), -WORLD, WORLD, 0.0),
            small(meta!("z"), meta!("Subject z"), -WORLD, WORLD, 0.0),
            small(meta!("yaw"), meta!("Yaw (degrees)"), -360.0, 360.0, 0.0),
            small(meta!("pitch"), meta!("Pitch (degrees)"), -90.0, 90.0, 0.0),
            small(
                meta!("from"),
                meta!("Distance at the start"),
                0.0,
                WORLD,
                4.0,
            ),
            small(meta!("to"), meta!("Distance at the end"), 0.0, WORLD, 1.0),
            time(meta!("duration"), meta!("Duration (s)"), 3600.0, 5.0),
            small(
                meta!("width"),
                meta!("Width framed at the subject"),
                0.0,
                WORLD,
                1.0,
            ),
            choice(
                meta!("ease"),
                meta!("Ease"),
                labels!["Linear", "Smooth"],
                2,
                1,
            ),
        ],
        sized: false,
        infer: scene::infer_single_camera,
        run: scene::run_dolly,
    },
    // --- Captions (S8) ----------------------------------------------------------------------
    OpDef {
        opcode: 0x3B,
        name: meta!("text"),
        label: meta!("Caption"),
        category: Category::Scene,
        doc: meta!(
            "A line of the bitmap font on screen over a time span, fading in and out; chain captions through the input (S8)"
        ),
        inputs: &[optional_pin(meta!("before"), Kind::Text)],
        output: Kind::Text,
        params: &[
            ParamDef {
                name: meta!("text"),
                label: meta!("Text"),
                codec: Codec::Text,
                min: 0.0,
                max: 0.0,
                default: ParamDefault::Text("GROTTO"),
                labels: &[],
            },
            small(
                meta!("x"),
                meta!("Position x (fraction of width)"),
                0.0,
                1.0,
                0.5,
            ),
            small(
                meta!("y"),
                meta!("Position y (fraction of height)"),
                0.0,
                1.0,
                0.5,
            ),
            small(
                meta!("size"),
                meta!("Letter height (fraction of height)"),
                0.0,
                0.5,
                0.0625,
            ),
            choice(
                meta!("align"),
                meta!("Align"),
                labels!["Left", "Centre", "Right"],
                3,
                1,
            ),
            time(meta!("start"), meta!("Start (s)"), 3600.0, 0.0),
            time(meta!("duration"), meta!("Duration (s)"), 3600.0, 4.0),
            time(meta!("fade"), meta!("Fade (s)"), 60.0, 0.5),
            colour(meta!("colour"), meta!("Colour"), [255, 255, 255, 255]),
        ],
        sized: false,
        infer: scene::infer_text,
        run: scene::run_text,
    },
    // --- Scenes and the timeline (S9, S11) --------------------------------------------------
    OpDef {
        opcode: 0x3C,
        name: meta!("scene"),
        label: meta!("Scene"),
        category: Category::Scene,
        doc: meta!(
            "Objects, sky, sun, fog denser at low altitude and a camera for a duration, fading in and out (S9)"
        ),
        inputs: &[
            optional_pin(meta!("objects"), OBJECTS),
            pin(meta!("camera"), Kind::Camera),
            optional_pin(meta!("sky"), Kind::Cube),
        ],
        output: SCENES,
        params: &[
            time(meta!("duration"), meta!("Duration (s)"), 3600.0, 10.0),
            time(meta!("fade_in"), meta!("Fade in (s)"), 60.0, 1.0),
            time(meta!("fade_out"), meta!("Fade out (s)"), 60.0, 1.0),
            AZIMUTH,
            ELEVATION,
            colour(meta!("sun"), meta!("Sun colour"), [255, 245, 230, 255]),
            colour(
                meta!("ambient"),
                meta!("Ambient colour"),
                [70, 80, 100, 255],
            ),
            colour(meta!("fog"), meta!("Fog colour"), [170, 190, 210, 255]),
            small(
                meta!("fog_density"),
                meta!("Fog density (per unit)"),
                0.0,
                64.0,
                0.0,
            ),
            small(
                meta!("fog_falloff"),
                meta!("Fog falloff with height (per unit)"),
                0.0,
                256.0,
                0.0,
            ),
            small(
                meta!("fog_base"),
                meta!("Fog base altitude"),
                -WORLD,
                WORLD,
                0.0,
            ),
            small(meta!("far"), meta!("View distance"), 0.0625, 65504.0, 64.0),
        ],
        sized: false,
        infer: scene::infer_scene,
        run: scene::run_scene,
    },
    OpDef {
        opcode: 0x3D,
        name: meta!("sequence"),
        label: meta!("Sequence"),
        category: Category::Scene,
        doc: meta!("Plays up to eight scenes (or sequences) one after another"),
        inputs: &eight(SCENES),
        output: SCENES,
        params: &[],
        sized: false,
        infer: scene::infer_sequence,
        run: scene::run_sequence,
    },
    OpDef {
        opcode: 0x3E,
        name: meta!("timeline"),
        label: meta!("Timeline"),
        category: Category::Scene,
        doc: meta!(
            "The whole intro: its scenes in order, captions over them, and a tempo music could follow (S9, S11)"
        ),
        inputs: &[
            pin(meta!("scenes"), SCENES),
            optional_pin(meta!("captions"), Kind::Text),
        ],
        output: Kind::Timeline,
        params: &[
            small(
                meta!("bpm"),
                meta!("Tempo (beats per minute, 0 = none)"),
                0.0,
                960.0,
                0.0,
            ),
            time(
                meta!("music_start"),
                meta!("Music starts at (s)"),
                3600.0,
                0.0,
            ),
        ],
        sized: false,
        infer: scene::infer_timeline,
        run: scene::run_timeline,
    },
    // --- Simulation (S3-S5) -----------------------------------------------------------------
    OpDef {
        opcode: 0x3F,
        name: meta!("particles"),
        label: meta!("Particles"),
        category: Category::Scene,
        doc: meta!(
            "Particles born at a rate from a point, a line or a mesh surface, with lifetime, velocity and spread, gravity, drag, size and colour over life; ballistic, or bouncing off a volume and wetting a moisture texture (S3, S5)"
        ),
        inputs: &[
            optional(meta!("volume")),
            optional(meta!("texture")),
            optional_pin(meta!("surface"), Kind::Mesh),
            optional(meta!("moisture")),
        ],
        output: OBJECTS,
        params: &[
            seed(),
            num(
                meta!("count"),
                meta!("Most alive at once"),
                Codec::UVar,
                1.0,
                1_048_576.0,
                256.0,
            ),
            small(
                meta!("rate"),
                meta!("Births per second (0 = all at once)"),
                0.0,
                16384.0,
                64.0,
            ),
            small(
                meta!("lifetime"),
                meta!("Lifetime (s, 0 = forever)"),
                0.0,
                3600.0,
                2.0,
            ),
            num(
                meta!("lifetime_spread"),
                meta!("Lifetime spread"),
                Codec::Q8,
                0.0,
                1.0,
                64.0 / 255.0,
            ),
            time(meta!("start"), meta!("First birth (s)"), 3600.0, 0.0),
            choice(
                meta!("respawn"),
                meta!("Expired particles"),
                labels!["Stay gone", "Respawn"],
                2,
                1,
            ),
            SIM_PLACEMENT[0],
            SIM_PLACEMENT[1],
            SIM_PLACEMENT[2],
            small(meta!("dx"), meta!("Line to x (offset)"), -WORLD, WORLD, 0.0),
            small(meta!("dy"), meta!("Line to y (offset)"), -WORLD, WORLD, 0.0),
            small(meta!("dz"), meta!("Line to z (offset)"), -WORLD, WORLD, 0.0),
            small(meta!("vx"), meta!("Velocity x"), -64.0, 64.0, 0.0),
            small(meta!("vy"), meta!("Velocity y"), -64.0, 64.0, 0.0),
            small(meta!("vz"), meta!("Velocity z"), -64.0, 64.0, 0.0),
            small(meta!("spread"), meta!("Velocity spread"), 0.0, 64.0, 0.125),
            small(
                meta!("gravity"),
                meta!("Gravity (units per s², along -y)"),
                -64.0,
                64.0,
                0.5,
            ),
            small(meta!("drag"), meta!("Drag (per second)"), 0.0, 64.0, 0.0),
            small(
                meta!("size"),
                meta!("Size at birth"),
                0.0,
                WORLD,
                1.0 / 64.0,
            ),
            small(
                meta!("size_end"),
                meta!("Size at the end"),
                0.0,
                WORLD,
                1.0 / 32.0,
            ),
            colour(
                meta!("colour"),
                meta!("Colour at birth"),
                [255, 255, 255, 255],
            ),
            colour(
                meta!("colour_end"),
                meta!("Colour at the end"),
                [255, 255, 255, 0],
            ),
            small(
                meta!("spin"),
                meta!("Spin (turns per second)"),
                -16.0,
                16.0,
                0.0,
            ),
            choice(
                meta!("facing"),
                meta!("Facing"),
                labels!["Camera", "Fixed (surface normal)"],
                2,
                0,
            ),
            choice(
                meta!("blend"),
                meta!("Blend"),
                labels!["Alpha", "Additive"],
                2,
                0,
            ),
            threshold_param(),
            bounce_param(128.0 / 255.0),
            num(
                meta!("wetting"),
                meta!("Moisture added per hit"),
                Codec::Q8,
                0.0,
                1.0,
                13.0 / 255.0,
            ),
        ],
        sized: false,
        infer: sim::infer_particles,
        run: sim::run_particles,
    },
    OpDef {
        opcode: 0x40,
        name: meta!("carpet"),
        label: meta!("Hanging carpet"),
        category: Category::Scene,
        doc: meta!(
            "A grid of spring nodes hung by its top edge or corners (eq. 3.16, Euler or RK4), colliding with a volume, drawn as a moving mesh (S4, S5)"
        ),
        inputs: &[
            optional(meta!("volume")),
            pin(meta!("material"), Kind::Material),
        ],
        output: OBJECTS,
        params: &CARPET_PARAMS,
        sized: false,
        infer: sim::infer_carpet,
        run: sim::run_carpet,
    },
    OpDef {
        opcode: 0x41,
        name: meta!("liana"),
        label: meta!("Liana"),
        category: Category::Scene,
        doc: meta!(
            "A hanging stem of two joined tetrahedra per segment with leaves at its nodes (fig. 4.4), an elastic system colliding with a volume (S4, S5)"
        ),
        inputs: &[
            optional(meta!("volume")),
            optional(meta!("leaves")),
            pin(meta!("material"), Kind::Material),
        ],
        output: OBJECTS,
        params: &LIANA_PARAMS,
        sized: false,
        infer: sim::infer_liana,
        run: sim::run_liana,
    },
    OpDef {
        opcode: 0x42,
        name: meta!("cobweb"),
        label: meta!("Cobweb"),
        category: Category::Scene,
        doc: meta!(
            "Spokes and rings of taut springs anchored at the rim, an elastic system drawn as a moving mesh (S4)"
        ),
        inputs: &[
            optional(meta!("volume")),
            pin(meta!("material"), Kind::Material),
        ],
        output: OBJECTS,
        params: &COBWEB_PARAMS,
        sized: false,
        infer: sim::infer_cobweb,
        run: sim::run_cobweb,
    },
    OpDef {
        opcode: 0x43,
        name: meta!("boxes"),
        label: meta!("Heap of boxes"),
        category: Category::Scene,
        doc: meta!(
            "Boxes stacked in a heap until an explosion throws them, spinning, to bounce off a volume (point masses with an orientation)"
        ),
        inputs: &[
            optional(meta!("volume")),
            pin(meta!("material"), Kind::Material),
        ],
        output: OBJECTS,
        params: &[
            seed(),
            num(
                meta!("count"),
                meta!("Boxes"),
                Codec::UVar,
                1.0,
                4096.0,
                20.0,
            ),
            small(meta!("size"), meta!("Box size"), 0.0, WORLD, 1.0 / 32.0),
            small(meta!("x"), meta!("Heap x"), -WORLD, WORLD, 0.5),
            small(meta!("y"), meta!("Heap floor y"), -WORLD, WORLD, 0.25),
            small(meta!("z"), meta!("Heap z"), -WORLD, WORLD, 0.5),
            time(meta!("explode_at"), meta!("Explosion at (s)"), 3600.0, 5.0),
            small(meta!("strength"), meta!("Blast speed"), 0.0, 64.0, 0.5),
            small(meta!("up"), meta!("Upward speed"), -64.0, 64.0, 0.5),
            small(
                meta!("spin"),
                meta!("Spin (turns per second)"),
                0.0,
                16.0,
                1.0,
            ),
            small(
                meta!("gravity"),
                meta!("Gravity (units per s², along -y)"),
                -64.0,
                64.0,
                0.5,
            ),
            threshold_param(),
            bounce_param(102.0 / 255.0),
        ],
        sized: false,
        infer: sim::infer_boxes,
        run: sim::run_boxes,
    },
];
