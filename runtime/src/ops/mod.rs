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
mod sky;
mod voronoi;
mod warp;

pub use def::{
    Category, InferCtx, Inferred, InputDef, OpCtx, OpDef, ParamDef, ParamDefault, Params, TypeError,
};
pub use filter::{SLOPE_UNIT, blur_radii, box_blur, box_blur_axis, box_blur_reference, run_length};
#[cfg(feature = "meta")]
pub use gate::feature;
pub use gate::{FEATURE_PREFIX, compiled, used_by};
pub use geometry::{Extract, MC, MT, NormalMode, Scheme, extract, noise_1d, terrain, tunnel_curve};
pub use midpoint::{midpoint_field, midpoint_raw};
pub use perlin::{PerlinParams, perlin_point, perlin_reference};
pub use perlin_rows::perlin_field;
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

/// Every operator, in opcode order: `DECLARED` with the operators whose cargo feature is off
/// cut off from their code (they keep their entry, see [`gate`]).
pub static OPS: [OpDef; DECLARED.len()] = gate::compiled_only(DECLARED, gate::MASK);

/// Every operator as declared, in opcode order. Append only: an opcode is never renumbered or
/// reused.
const DECLARED: [OpDef; 33] = [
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
];
