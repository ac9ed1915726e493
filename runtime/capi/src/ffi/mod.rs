//! The exported functions: each checks its pointers, calls the safe core (`state.rs`,
//! `intro.rs`) and reports the outcome as a status and, when the caller passed a
//! `grotto_error`, a code, an offset and a message. This file has the content API and the
//! helpers every function shares; `scene.rs` the intro and frame functions.
//!
//! This is the only module with `unsafe` code: turning C's pointers into Rust values. Every
//! pointer is checked for NULL before use; writes through out-pointers are unaligned writes, so
//! a misaligned (but valid) pointer is no undefined behaviour either. What the API cannot check
//! is that a non-NULL pointer points at as much memory as the caller claims: that is C's part
//! of the contract, stated in the header.

#![allow(
    unsafe_code,
    reason = "the C boundary: raw pointers in, raw pointers out"
)]

use core::ffi::c_char;
use core::fmt::Write as _;
use core::ptr::{self, NonNull};

use grotto_runtime::{Limits, Value};

use crate::intro;
use crate::scene_types::*;
use crate::state::{self, Array, Elements, Failure, Item};
use crate::types::*;

mod scene;

pub use scene::*;

/// Writes `value` through `out` when it is not NULL.
///
/// # Safety
/// `out` is NULL or valid for writing a `T` (any alignment).
unsafe fn put<T>(out: *mut T, value: T) {
    if let Some(out) = NonNull::new(out) {
        // SAFETY: the caller's contract; `write_unaligned` needs no alignment.
        unsafe { out.write_unaligned(value) };
    }
}

/// The `len` bytes at `bytes` (NULL is allowed for `len == 0`).
///
/// # Safety
/// `bytes` is NULL or valid for reading `len` bytes that nothing writes during the call.
unsafe fn byte_slice<'a>(bytes: *const u8, len: usize) -> Result<&'a [u8], Failure> {
    if len == 0 {
        return Ok(&[]);
    }
    if bytes.is_null() {
        return Err(Failure::Null("bytes"));
    }
    if len > isize::MAX as usize {
        return Err(Failure::Length(len));
    }
    // SAFETY: non-NULL, `len` within `isize::MAX`, and the caller's contract for the rest; u8
    // has no alignment.
    Ok(unsafe { core::slice::from_raw_parts(bytes, len) })
}

/// Bytes of a message written into a fixed buffer, cut at a character boundary.
struct Message {
    bytes: [u8; GROTTO_MESSAGE_BYTES],
    len: usize,
}

impl core::fmt::Write for Message {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        // One byte stays for the NUL.
        let room = GROTTO_MESSAGE_BYTES - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

/// The status of `result`, written with its message into `error` (when not NULL).
///
/// # Safety
/// `error` is NULL or valid for writing a `grotto_error`.
unsafe fn finish(function: &str, result: Result<(), Failure>, error: *mut grotto_error) -> i32 {
    let (code, offset) = match &result {
        Ok(()) => (GROTTO_OK, GROTTO_NO_OFFSET),
        Err(f) => (f.code(), f.offset()),
    };
    if !error.is_null() {
        let mut message = Message {
            bytes: [0; GROTTO_MESSAGE_BYTES],
            len: 0,
        };
        if let Err(f) = &result {
            // Writing into `Message` never fails; a long message is cut.
            let _ = write!(message, "{function}: {f}");
        }
        let mut report = grotto_error {
            code,
            offset,
            message: [0; GROTTO_MESSAGE_BYTES],
        };
        for (c, b) in report.message.iter_mut().zip(message.bytes) {
            *c = b as c_char;
        }
        // SAFETY: `error` is not NULL; the caller's contract for the rest.
        unsafe { put(error, report) };
    }
    code
}

/// The buffer rules every copy function shares: stores `needed` in `*len` (when `len` is not
/// NULL); with `data` NULL and `capacity` 0 it is a size query (then `len` must not be NULL);
/// otherwise `data` must not be NULL and must have room for `needed` elements. Returns whether
/// to copy.
///
/// # Safety
/// `len` is NULL or valid for writing a `size_t`.
unsafe fn room(
    needed: usize,
    data_is_null: bool,
    capacity: usize,
    len: *mut usize,
) -> Result<bool, Failure> {
    // SAFETY: `len` is NULL or writable (the caller's contract).
    unsafe { put(len, needed) };
    if data_is_null {
        return match (capacity, len.is_null()) {
            (0, false) => Ok(false),
            (0, true) => Err(Failure::Null("len")),
            _ => Err(Failure::Null("data")),
        };
    }
    if capacity < needed {
        return Err(Failure::Buffer { needed, capacity });
    }
    Ok(true)
}

/// Copies `items` into `data` (room for `capacity` of them) by the buffer rules of [`room`].
///
/// # Safety
/// `data` is NULL or valid for writing `capacity` elements of `T` (any alignment); `len` is
/// NULL or valid for writing a `size_t`.
unsafe fn copy_items<T>(
    items: impl ExactSizeIterator<Item = T>,
    data: *mut T,
    capacity: usize,
    len: *mut usize,
) -> Result<(), Failure> {
    // SAFETY: the caller's contract for `len`.
    if unsafe { room(items.len(), data.is_null(), capacity, len) }? {
        for (i, item) in items.enumerate() {
            // SAFETY: `data` is not NULL and has room for `capacity` elements, and
            // `i < items.len() <= capacity`; an unaligned write needs no alignment.
            unsafe { data.add(i).write_unaligned(item) };
        }
    }
    Ok(())
}

/// What a copy function reads an array of: a run's output, or an intro's resource.
#[derive(Clone, Copy, Debug)]
enum Source {
    Output(grotto_outputs),
    Resource(grotto_intro),
}

/// Copies element array `which` of output (or resource) `index` into `data` (room for
/// `capacity` elements), and its length in elements into `len`.
///
/// # Safety
/// `data` is NULL or valid for writing `capacity` 4-byte elements; `len` is NULL or valid for
/// writing a `size_t`.
unsafe fn copy_out(
    source: Source,
    index: u32,
    which: Array,
    data: *mut u8,
    capacity: usize,
    len: *mut usize,
) -> Result<(), Failure> {
    let copy = |value: &Value, what: Item| {
        let elements: Elements<'_> = state::array(value, what, index, which)?;
        // SAFETY: `len` is NULL or writable (the caller's contract).
        if unsafe { room(elements.len(), data.is_null(), capacity, len) }? {
            // SAFETY: `elements` is a live array of `elements.bytes()` bytes (its lock is
            // held); `data` is not NULL and has room for `capacity ≥ elements.len()` elements
            // of 4 bytes by the caller's contract; a byte copy needs no alignment; a Rust array
            // and a C buffer do not overlap.
            unsafe { ptr::copy_nonoverlapping(elements.as_ptr(), data, elements.bytes()) };
        }
        Ok(())
    };
    match source {
        Source::Output(outputs) => state::with_output(outputs, index, |v| copy(v, Item::Output)),
        Source::Resource(intro) => intro::with_resource(intro, index, |v| copy(v, Item::Resource)),
    }
}

/// Fills `*limits` with the runtime's default limits (generous: for a desktop machine).
///
/// # Safety
/// `limits` is NULL or valid for writing a `grotto_limits`; `error` likewise for a
/// `grotto_error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_limits_default(
    limits: *mut grotto_limits,
    error: *mut grotto_error,
) -> grotto_status {
    let result = if limits.is_null() {
        Err(Failure::Null("limits"))
    } else {
        // SAFETY: not NULL; the caller's contract.
        unsafe { put(limits, grotto_limits::from(Limits::default())) };
        Ok(())
    };
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_limits_default", result, error) }
}

/// Decodes and validates `len` bytes of bytecode against `limits` (NULL: the defaults) and
/// stores the program's handle in `*program` (0 on failure).
///
/// # Safety
/// `bytes` is NULL or readable for `len` bytes; `limits` NULL or readable; `program` NULL or
/// writable; `error` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_program_load(
    bytes: *const u8,
    len: usize,
    limits: *const grotto_limits,
    program: *mut grotto_program,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: `program` is NULL or writable (the caller's contract).
    unsafe { put(program, 0) };
    let result = (|| {
        if program.is_null() {
            return Err(Failure::Null("program"));
        }
        // SAFETY: the caller's contract for `bytes` and `len`.
        let bytes = unsafe { byte_slice(bytes, len) }?;
        let limits = match NonNull::new(limits.cast_mut()) {
            None => Limits::default(),
            // SAFETY: not NULL, readable by the caller's contract, any alignment.
            Some(l) => Limits::from(unsafe { l.read_unaligned() }),
        };
        let handle = state::load(bytes, &limits)?;
        // SAFETY: `program` is not NULL and writable.
        unsafe { put(program, handle) };
        Ok(())
    })();
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_program_load", result, error) }
}

/// Frees a program. Its handle (and every copy) is dead afterwards; freeing it again returns
/// `GROTTO_ERR_HANDLE`. Outputs of earlier runs stay valid.
///
/// # Safety
/// `error` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_program_free(
    program: grotto_program,
    error: *mut grotto_error,
) -> grotto_status {
    let result = state::free_program(program);
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_program_free", result, error) }
}

/// The number of outputs the program makes.
///
/// # Safety
/// `count` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_program_output_count(
    program: grotto_program,
    count: *mut u32,
    error: *mut grotto_error,
) -> grotto_status {
    let result = (|| {
        if count.is_null() {
            return Err(Failure::Null("count"));
        }
        let n = state::program_output_count(program)?;
        // SAFETY: not NULL, writable by the caller's contract.
        unsafe { put(count, n) };
        Ok(())
    })();
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_program_output_count", result, error) }
}

/// The kind and shape output `index` will have, known before running (a mesh's vertex and
/// triangle counts are the most it may have).
///
/// # Safety
/// `info` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_program_output_info(
    program: grotto_program,
    index: u32,
    info: *mut grotto_output_info,
    error: *mut grotto_error,
) -> grotto_status {
    let result = (|| {
        if info.is_null() {
            return Err(Failure::Null("info"));
        }
        let i = state::program_output_info(program, index)?;
        // SAFETY: not NULL, writable by the caller's contract.
        unsafe { put(info, i) };
        Ok(())
    })();
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_program_output_info", result, error) }
}

/// Runs the program on `threads` threads (1 to `GROTTO_MAX_THREADS`; the results are the same
/// bits for any count) and stores the handle of its outputs in `*outputs` (0 on failure).
///
/// # Safety
/// `outputs` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_program_run(
    program: grotto_program,
    threads: u32,
    outputs: *mut grotto_outputs,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: `outputs` is NULL or writable (the caller's contract).
    unsafe { put(outputs, 0) };
    let result = (|| {
        if outputs.is_null() {
            return Err(Failure::Null("outputs"));
        }
        let handle = state::run(program, threads)?;
        // SAFETY: not NULL, writable by the caller's contract.
        unsafe { put(outputs, handle) };
        Ok(())
    })();
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_program_run", result, error) }
}

/// Frees the outputs of a run; the handle is dead afterwards.
///
/// # Safety
/// `error` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_free(
    outputs: grotto_outputs,
    error: *mut grotto_error,
) -> grotto_status {
    let result = state::free_outputs(outputs);
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_outputs_free", result, error) }
}

/// The number of outputs of a run.
///
/// # Safety
/// `count` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_count(
    outputs: grotto_outputs,
    count: *mut u32,
    error: *mut grotto_error,
) -> grotto_status {
    let result = (|| {
        if count.is_null() {
            return Err(Failure::Null("count"));
        }
        let n = state::output_count(outputs)?;
        // SAFETY: not NULL, writable by the caller's contract.
        unsafe { put(count, n) };
        Ok(())
    })();
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_outputs_count", result, error) }
}

/// The kind and shape of output `index` of a run (a mesh's actual counts).
///
/// # Safety
/// `info` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_info(
    outputs: grotto_outputs,
    index: u32,
    info: *mut grotto_output_info,
    error: *mut grotto_error,
) -> grotto_status {
    let result = (|| {
        if info.is_null() {
            return Err(Failure::Null("info"));
        }
        let i = state::with_output(outputs, index, |v| Ok(grotto_output_info::of_value(v)))?;
        // SAFETY: not NULL, writable by the caller's contract.
        unsafe { put(info, i) };
        Ok(())
    })();
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_outputs_info", result, error) }
}

/// The shared body of the ten array copy functions (five of outputs, five of resources).
///
/// # Safety
/// As [`copy_out`], and `error` NULL or writable.
unsafe fn copy_function(
    function: &str,
    source: Source,
    index: u32,
    which: Array,
    data: *mut u8,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    let result = unsafe { copy_out(source, index, which, data, capacity, len) };
    // SAFETY: the caller's contract for `error`.
    unsafe { finish(function, result, error) }
}

/// Copies a field's or cube map's samples (`values` floats, channels interleaved, x fastest;
/// a cube map's faces in the order +X −X +Y −Y +Z −Z) into `data`, which has room for
/// `capacity` floats, and stores their number in `*len`. With `data` NULL and `capacity` 0 it
/// only stores the number. A buffer too small: `GROTTO_ERR_BUFFER`, nothing copied.
///
/// # Safety
/// `data` is NULL or writable for `capacity` floats; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_field(
    outputs: grotto_outputs,
    index: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_outputs_field",
            Source::Output(outputs),
            index,
            Array::Samples,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh's vertex positions (x, y, z per vertex) like [`grotto_outputs_field`];
/// `capacity` and `*len` count floats.
///
/// # Safety
/// As [`grotto_outputs_field`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_positions(
    outputs: grotto_outputs,
    index: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_outputs_positions",
            Source::Output(outputs),
            index,
            Array::Positions,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh's unit normals (x, y, z per vertex); `capacity` and `*len` count floats.
///
/// # Safety
/// As [`grotto_outputs_field`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_normals(
    outputs: grotto_outputs,
    index: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_outputs_normals",
            Source::Output(outputs),
            index,
            Array::Normals,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh's texture coordinates (u, v per vertex, none for a mesh without UVs);
/// `capacity` and `*len` count floats.
///
/// # Safety
/// As [`grotto_outputs_field`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_uvs(
    outputs: grotto_outputs,
    index: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_outputs_uvs",
            Source::Output(outputs),
            index,
            Array::Uvs,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh's triangles (three vertex indices each, counter-clockwise seen from outside);
/// `capacity` and `*len` count indices.
///
/// # Safety
/// `data` is NULL or writable for `capacity` indices; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_outputs_indices(
    outputs: grotto_outputs,
    index: u32,
    data: *mut u32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_outputs_indices",
            Source::Output(outputs),
            index,
            Array::Indices,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}
