//! grotto-capi: the C interface to `grotto-runtime`, for intros written in C or C++.
//!
//! `include/grotto.h` declares it; link `libgrotto_capi.a` (or the shared library). A program
//! is loaded from bytes (decoded and validated against limits, before anything is allocated),
//! run on a number of threads, and its outputs are read by kind and shape and copied out:
//! fields as `f32` samples, meshes as positions, normals, UVs and indices.
//!
//! The scene half plays a scene program: an intro is made of a run's outputs (the runtime's
//! `Intro`: its resources and materials by id, its scenes and tempo), and a frame handle is
//! filled with what is on screen at any time (`Intro::frame_into`, reusing the frame's
//! memory), then read as one plain struct for its scalars and counted copies of its lists.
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
//! - **One handle type per kind of object**, with its own table tag and function prefix
//!   (`grotto_program_`, `grotto_outputs_`, `grotto_intro_`, `grotto_frame_`), so a handle of
//!   one kind passed for another is refused like a freed one.
//! - **Plain C structs**: no unions, no padding, ids as `uint32_t` with `GROTTO_NONE` for none,
//!   so every byte copied out is defined and the layouts are checked through a C compiler.
//!
//! The operators compiled in are the runtime's cargo features (`all-ops` by default); a program
//! using one left out is refused with `GROTTO_ERR_NOT_COMPILED`, naming it by opcode (and by
//! name with the `meta` feature).

// `types.rs`, `scene_types.rs` and `frame_types.rs` hold the C types, `ffi/` the exported
// functions (the only `unsafe` code), `state.rs` and `intro.rs` the safe core behind them.
mod ffi;
mod frame_types;
mod handles;
mod intro;
mod scene_types;
mod state;
mod types;

pub use ffi::*;
pub use frame_types::*;
pub use scene_types::*;
pub use types::*;
