//! The C types of `grotto.h`, with their C names (the header is checked against these by
//! `tests/header.rs`: the same functions, constants, fields and layouts).

#![allow(
    non_camel_case_types,
    reason = "the types keep the names C code uses for them"
)]

use core::ffi::c_char;

use grotto_runtime::{Kind, Limits, Value, ValueType};

/// What every function returns: [`GROTTO_OK`] or one of the `GROTTO_ERR_` codes.
pub type grotto_status = i32;

/// A loaded, validated program (0 is never a handle).
pub type grotto_program = u64;

/// The outputs of one run of a program (0 is never a handle).
pub type grotto_outputs = u64;

pub const GROTTO_OK: grotto_status = 0;
/// A pointer argument that must not be NULL is NULL.
pub const GROTTO_ERR_NULL: grotto_status = 1;
/// A handle that is not live: never made, already freed, or of the other handle type.
pub const GROTTO_ERR_HANDLE: grotto_status = 2;
/// An index past the last output (resource, material).
pub const GROTTO_ERR_INDEX: grotto_status = 3;
/// The output is not of the kind asked for (a mesh's data asked of a field, or the reverse).
pub const GROTTO_ERR_KIND: grotto_status = 4;
/// The buffer is smaller than the data; nothing was written, `*len` holds the size needed.
pub const GROTTO_ERR_BUFFER: grotto_status = 5;
/// An argument out of its range (a thread count of 0 or above [`GROTTO_MAX_THREADS`], a NaN
/// time, an aspect ratio that is not finite and positive).
pub const GROTTO_ERR_ARGUMENT: grotto_status = 6;
/// The bytes are not valid bytecode (the offset names the first bad byte).
pub const GROTTO_ERR_DECODE: grotto_status = 7;
/// The program decodes but fails validation: types, stack, slots or limits.
pub const GROTTO_ERR_INVALID: grotto_status = 8;
/// The program uses an operator that this build of the runtime does not compile in.
pub const GROTTO_ERR_NOT_COMPILED: grotto_status = 9;
/// Out of memory (a buffer of the run, or a handle).
pub const GROTTO_ERR_MEMORY: grotto_status = 10;
/// The run stopped: a mesh exceeded its triangle limit.
pub const GROTTO_ERR_RUN: grotto_status = 11;
/// The outputs have no timeline or scene to make an intro of.
pub const GROTTO_ERR_NO_SCENE: grotto_status = 12;
/// A frame filled by an intro it was not made for.
pub const GROTTO_ERR_MISMATCH: grotto_status = 13;

/// `grotto_error.offset` of an error that concerns no byte of a program.
pub const GROTTO_NO_OFFSET: u32 = u32::MAX;
/// The most threads a run may use.
pub const GROTTO_MAX_THREADS: u32 = 256;
/// Bytes of `grotto_error.message`, its NUL included.
pub const GROTTO_MESSAGE_BYTES: usize = 256;

pub const GROTTO_KIND_FIELD: u32 = 1;
pub const GROTTO_KIND_CUBE: u32 = 2;
pub const GROTTO_KIND_MESH: u32 = 3;
/// A scene part (material, objects, camera, captions, scenes, a timeline): played, not read as data.
pub const GROTTO_KIND_SCENE: u32 = 4;

/// What went wrong: filled by every function given a non-NULL pointer to one.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct grotto_error {
    /// The status the function returned.
    pub code: grotto_status,
    /// Byte offset in the program, or [`GROTTO_NO_OFFSET`].
    pub offset: u32,
    /// One line of UTF-8, NUL-terminated: the function, then the cause ("byte 12: …" when
    /// there is an offset). Empty on success.
    pub message: [c_char; GROTTO_MESSAGE_BYTES],
}

/// Resource limits a program must fit before it runs (`grotto_runtime::Limits`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct grotto_limits {
    /// Peak bytes of all live values plus the running operator's scratch.
    pub max_bytes: u64,
    /// Total work: the sum over operators of output samples × work per sample.
    pub max_fuel: u64,
    pub max_width: u32,
    pub max_height: u32,
    pub max_depth: u32,
    pub max_stack: u32,
    /// At most 256.
    pub max_slots: u32,
    pub max_outputs: u32,
    pub max_triangles: u32,
    pub max_program_bytes: u32,
}

impl From<Limits> for grotto_limits {
    fn from(l: Limits) -> Self {
        grotto_limits {
            max_bytes: l.max_bytes,
            max_fuel: l.max_fuel,
            max_width: l.max_width,
            max_height: l.max_height,
            max_depth: l.max_depth,
            max_stack: l.max_stack,
            max_slots: l.max_slots,
            max_outputs: l.max_outputs,
            max_triangles: l.max_triangles,
            max_program_bytes: l.max_program_bytes,
        }
    }
}

impl From<grotto_limits> for Limits {
    fn from(l: grotto_limits) -> Self {
        Limits {
            max_width: l.max_width,
            max_height: l.max_height,
            max_depth: l.max_depth,
            max_bytes: l.max_bytes,
            max_fuel: l.max_fuel,
            max_stack: l.max_stack,
            max_slots: l.max_slots,
            max_outputs: l.max_outputs,
            max_triangles: l.max_triangles,
            max_program_bytes: l.max_program_bytes,
            // Scene limits are not in the C struct yet: the runtime's defaults.
            ..Limits::default()
        }
    }
}

/// An output's kind and shape.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct grotto_output_info {
    /// [`GROTTO_KIND_FIELD`], [`GROTTO_KIND_CUBE`], [`GROTTO_KIND_MESH`] or
    /// [`GROTTO_KIND_SCENE`].
    pub kind: u32,
    /// Fields: 1, 2 or 3. Cube maps: 3 (x, y, face). Meshes: 0.
    pub dims: u32,
    /// Samples along x, y and z (1 past `dims`); cube maps: face, face, 6. Meshes: 0.
    pub size: [u32; 3],
    /// Fields and cube maps: 1 to 4, interleaved. Meshes: 0.
    pub channels: u32,
    /// Floats of the field's data: size[0]·size[1]·size[2]·channels. Meshes: 0.
    pub values: u64,
    /// Meshes: vertices (of a program, before it runs: the most it may make). Fields: 0.
    pub vertices: u64,
    /// Meshes: triangles (of a program: the most it may make). Fields: 0.
    pub triangles: u64,
    /// Meshes: vertices with a UV (0 or all of them; of a program: the most). Fields: 0.
    pub uvs: u64,
}

fn kind_code(kind: Kind) -> u32 {
    match kind {
        Kind::Field => GROTTO_KIND_FIELD,
        Kind::Cube => GROTTO_KIND_CUBE,
        Kind::Mesh => GROTTO_KIND_MESH,
        _ => GROTTO_KIND_SCENE,
    }
}

impl grotto_output_info {
    /// The type validation inferred (a mesh's counts are its bounds).
    pub fn of_type(ty: &ValueType) -> Self {
        if ty.kind == Kind::Mesh {
            return grotto_output_info {
                kind: GROTTO_KIND_MESH,
                vertices: u64::from(ty.max_vertices()),
                triangles: u64::from(ty.max_triangles()),
                uvs: u64::from(ty.max_vertices()),
                ..Default::default()
            };
        }
        if ty.kind.is_scene_part() {
            return grotto_output_info {
                kind: GROTTO_KIND_SCENE,
                ..Default::default()
            };
        }
        let s = ty.shape;
        grotto_output_info {
            kind: kind_code(ty.kind),
            dims: u32::from(s.dims),
            size: s.size,
            channels: u32::from(s.channels),
            values: s.values().unwrap_or(0),
            ..Default::default()
        }
    }

    /// A computed value.
    pub fn of_value(value: &Value) -> Self {
        match value.mesh() {
            Some(m) => grotto_output_info {
                kind: GROTTO_KIND_MESH,
                vertices: m.positions.len() as u64,
                triangles: m.triangle_count() as u64,
                uvs: m.uvs.len() as u64,
                ..Default::default()
            },
            None => Self::of_type(&value.value_type()),
        }
    }
}
