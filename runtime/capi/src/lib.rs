//! grotto-capi: the C interface to `grotto-runtime`, for intros written in C or C++.
//!
//! `include/grotto.h` declares it; link `libgrotto_capi.a` (or the shared library). A program
//! is loaded from bytes (decoded and validated against limits, before anything is allocated),
//! run on a number of threads, and its outputs are read by kind and shape and copied out:
//! fields as `f32` samples, meshes as positions, normals, UVs and indices.
//!
//! Design, stated once:
//! - **Handles, not pointers.** Programs and outputs are `uint64_t` handles into
//!   generation-checked tables (`handles.rs`): a freed, stale, made-up or wrong-type handle is
//!   refused with `GROTTO_ERR_HANDLE`, so double free and use after free through the API cannot
//!   reach memory.
//! - **Every function returns a status and fills an optional `grotto_error`**: the code, the
//!   byte offset in the program (or `GROTTO_NO_OFFSET`) and a one-line message naming the
//!   function and the cause. No function aborts, panics or writes through a NULL pointer.
//! - **Data is copied out** into the caller's buffers (with a size query), so no pointer into
//!   the library's memory can dangle after a free.
//! - **Room to grow.** Each kind of object has its own handle type and table tag, and its
//!   functions their own prefix (`grotto_program_`, `grotto_outputs_`), so the scene and frame
//!   API can be added beside them (`grotto_scene_…`, `grotto_frame_…`) without changing these.
//!
//! The operators compiled in are the runtime's cargo features (`all-ops` by default); a program
//! using one left out is refused with `GROTTO_ERR_NOT_COMPILED`, naming it by opcode (and by
//! name with the `meta` feature).

mod ffi;
mod handles;
mod state;
mod types;

pub use ffi::*;
pub use types::*;
