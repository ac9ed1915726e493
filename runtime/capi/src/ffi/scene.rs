//! The exported functions of the scene half: intros (`grotto_intro_…`) and frames
//! (`grotto_frame_…`). The same rules as the content API's: every pointer checked for NULL,
//! every write unaligned, every outcome a status and an optional report, copies by the buffer
//! rules of [`super::room`]. The safe core is `intro.rs`.

use grotto_runtime::scene::Frame;

use super::{Source, copy_function, copy_items, finish, put};
use crate::frame_types::*;
use crate::intro;
use crate::scene_types::*;
use crate::state::{Array, Failure};
use crate::types::*;

/// Computes a value with `f` and stores it through `out`, which must not be NULL (`name` in
/// the message if it is), reporting as `function`.
///
/// # Safety
/// `out` is NULL or valid for writing a `T` (any alignment); `error` NULL or writable.
unsafe fn answer<T>(
    function: &str,
    out: *mut T,
    name: &'static str,
    f: impl FnOnce() -> Result<T, Failure>,
    error: *mut grotto_error,
) -> grotto_status {
    let result = if out.is_null() {
        Err(Failure::Null(name))
    } else {
        // SAFETY: not NULL; writable by the caller's contract.
        f().map(|value| unsafe { put(out, value) })
    };
    // SAFETY: the caller's contract for `error`.
    unsafe { finish(function, result, error) }
}

/// Like [`answer`] for a new handle: `*out` is 0 unless the call succeeds.
///
/// # Safety
/// As [`answer`].
unsafe fn new_handle(
    function: &str,
    out: *mut u64,
    name: &'static str,
    f: impl FnOnce() -> Result<u64, Failure>,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: `out` is NULL or writable (the caller's contract).
    unsafe { put(out, 0) };
    // SAFETY: the caller's contract, passed on.
    unsafe { answer(function, out, name, f, error) }
}

/// Makes an intro of a run's outputs: its first timeline, or else its first scene list played
/// on its own. It keeps what it needs, so the outputs may be freed afterwards.
///
/// # Safety
/// `intro` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_new(
    outputs: grotto_outputs,
    intro: *mut grotto_intro,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        new_handle(
            "grotto_intro_new",
            intro,
            "intro",
            || intro::new_intro(outputs),
            error,
        )
    }
}

/// Frees an intro. Its frames stay readable, but no intro can fill them any more.
///
/// # Safety
/// `error` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_free(
    intro: grotto_intro,
    error: *mut grotto_error,
) -> grotto_status {
    let result = intro::free_intro(intro);
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_intro_free", result, error) }
}

/// The intro's duration, tempo, and numbers of scenes, resources and materials; its font.
///
/// # Safety
/// `desc` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_describe(
    intro: grotto_intro,
    desc: *mut grotto_intro_desc,
    error: *mut grotto_error,
) -> grotto_status {
    let f = || intro::with_intro(intro, |i| Ok(intro::describe(i)));
    // SAFETY: the caller's contract, passed on.
    unsafe { answer("grotto_intro_describe", desc, "desc", f, error) }
}

/// Copies where each scene plays (start and duration) into `data`, which has room for
/// `capacity` spans, and stores their number in `*len`, by the buffer rules.
///
/// # Safety
/// `data` is NULL or writable for `capacity` spans; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_scenes(
    intro: grotto_intro,
    data: *mut grotto_scene_span,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    let result = intro::with_intro(intro, |i| {
        let spans: Vec<grotto_scene_span> = i
            .scene_spans()
            .map(|(start, duration)| grotto_scene_span { start, duration })
            .collect();
        // SAFETY: the caller's contract, passed on.
        unsafe { copy_items(spans.into_iter(), data, capacity, len) }
    });
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_intro_scenes", result, error) }
}

/// The kind and shape of resource `id` (a mesh, field or cube map that frames name), as
/// `grotto_outputs_info` gives an output's.
///
/// # Safety
/// `info` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_resource_info(
    intro: grotto_intro,
    id: u32,
    info: *mut grotto_output_info,
    error: *mut grotto_error,
) -> grotto_status {
    let f = || intro::with_resource(intro, id, |v| Ok(grotto_output_info::of_value(v)));
    // SAFETY: the caller's contract, passed on.
    unsafe { answer("grotto_intro_resource_info", info, "info", f, error) }
}

/// Copies a field or cube map resource's samples, as `grotto_outputs_field` does an output's.
///
/// # Safety
/// `data` is NULL or writable for `capacity` floats; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_resource_field(
    intro: grotto_intro,
    id: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_intro_resource_field",
            Source::Resource(intro),
            id,
            Array::Samples,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh resource's positions (x, y, z per vertex).
///
/// # Safety
/// As [`grotto_intro_resource_field`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_resource_positions(
    intro: grotto_intro,
    id: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_intro_resource_positions",
            Source::Resource(intro),
            id,
            Array::Positions,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh resource's unit normals (x, y, z per vertex).
///
/// # Safety
/// As [`grotto_intro_resource_field`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_resource_normals(
    intro: grotto_intro,
    id: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_intro_resource_normals",
            Source::Resource(intro),
            id,
            Array::Normals,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh resource's texture coordinates (u, v per vertex; none without UVs).
///
/// # Safety
/// As [`grotto_intro_resource_field`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_resource_uvs(
    intro: grotto_intro,
    id: u32,
    data: *mut f32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_intro_resource_uvs",
            Source::Resource(intro),
            id,
            Array::Uvs,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Copies a mesh resource's triangles (three vertex indices each).
///
/// # Safety
/// `data` is NULL or writable for `capacity` indices; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_resource_indices(
    intro: grotto_intro,
    id: u32,
    data: *mut u32,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        copy_function(
            "grotto_intro_resource_indices",
            Source::Resource(intro),
            id,
            Array::Indices,
            data.cast(),
            capacity,
            len,
            error,
        )
    }
}

/// Material `id` of the intro: its kind and the description of that kind.
///
/// # Safety
/// `material` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_material(
    intro: grotto_intro,
    id: u32,
    material: *mut grotto_material,
    error: *mut grotto_error,
) -> grotto_status {
    let f = || intro::with_intro(intro, |i| intro::material(i, id));
    // SAFETY: the caller's contract, passed on.
    unsafe { answer("grotto_intro_material", material, "material", f, error) }
}

/// Makes a frame for the intro, holding its frame at t = 0. Fill it with
/// [`grotto_intro_frame`]; it reuses its memory from one fill to the next.
///
/// # Safety
/// `frame` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_new(
    intro: grotto_intro,
    frame: *mut grotto_frame,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        new_handle(
            "grotto_frame_new",
            frame,
            "frame",
            || intro::new_frame(intro),
            error,
        )
    }
}

/// Frees a frame.
///
/// # Safety
/// `error` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_free(
    frame: grotto_frame,
    error: *mut grotto_error,
) -> grotto_status {
    let result = intro::free_frame(frame);
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_frame_free", result, error) }
}

/// Fills `frame` (made for this intro) with what is on screen `t` seconds from the start. The
/// answer depends on `t` alone, never on earlier calls. `t` is clamped to `[0, duration]`: −∞
/// is the start, +∞ the end (held, `ended` = 1); NaN is refused (`GROTTO_ERR_ARGUMENT`) and
/// leaves the frame as it was.
///
/// # Safety
/// `error` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_intro_frame(
    intro: grotto_intro,
    t: f32,
    frame: grotto_frame,
    error: *mut grotto_error,
) -> grotto_status {
    let result = intro::fill(intro, t, frame);
    // SAFETY: the caller's contract for `error`.
    unsafe { finish("grotto_intro_frame", result, error) }
}

/// The scalar part of the frame: time, scene, camera, sky, light, fog, capture, fade, and the
/// length of each list.
///
/// # Safety
/// `desc` is NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_describe(
    frame: grotto_frame,
    desc: *mut grotto_frame_desc,
    error: *mut grotto_error,
) -> grotto_status {
    let f = || intro::with_frame(frame, |f| Ok(grotto_frame_desc::from(f)));
    // SAFETY: the caller's contract, passed on.
    unsafe { answer("grotto_frame_describe", desc, "desc", f, error) }
}

/// The frame camera's projection for a target of `aspect` = width / height (finite and
/// positive, else `GROTTO_ERR_ARGUMENT`): 16 floats, column-major, right-handed, depth 0 at the
/// near plane to 1 at the far one.
///
/// # Safety
/// `matrix` is NULL or writable for 16 floats; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_projection(
    frame: grotto_frame,
    aspect: f32,
    matrix: *mut f32,
    error: *mut grotto_error,
) -> grotto_status {
    let f = || intro::projection(frame, aspect);
    // SAFETY: the caller's contract, passed on (16 floats are one `[f32; 16]`).
    unsafe {
        answer(
            "grotto_frame_projection",
            matrix.cast::<[f32; 16]>(),
            "matrix",
            f,
            error,
        )
    }
}

/// The shared body of the seven list copy functions: copies the list `list` of the frame,
/// converted to its C type, by the buffer rules.
///
/// # Safety
/// `data` is NULL or writable for `capacity` elements of `C`; `len` NULL or writable; `error`
/// likewise.
unsafe fn frame_list<R, C: for<'r> From<&'r R>>(
    function: &str,
    frame: grotto_frame,
    list: fn(&Frame) -> &[R],
    data: *mut C,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    let result = intro::with_frame(frame, |f| {
        // SAFETY: the caller's contract, passed on.
        unsafe { copy_items(list(f).iter().map(C::from), data, capacity, len) }
    });
    // SAFETY: the caller's contract for `error`.
    unsafe { finish(function, result, error) }
}

/// Copies the frame's objects (mesh, material, model matrix, animation phases).
///
/// # Safety
/// `data` is NULL or writable for `capacity` objects; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_objects(
    frame: grotto_frame,
    data: *mut grotto_object,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_objects",
            frame,
            |f| &f.objects,
            data,
            capacity,
            len,
            error,
        )
    }
}

/// Copies the frame's moving meshes (each a topology and a range of the frame's vertices).
///
/// # Safety
/// `data` is NULL or writable for `capacity` meshes; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_moving_meshes(
    frame: grotto_frame,
    data: *mut grotto_moving_mesh,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_moving_meshes",
            frame,
            |f| &f.moving,
            data,
            capacity,
            len,
            error,
        )
    }
}

/// Copies the vertices of the frame's moving meshes, world space.
///
/// # Safety
/// `data` is NULL or writable for `capacity` vertices; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_vertices(
    frame: grotto_frame,
    data: *mut grotto_vertex,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_vertices",
            frame,
            |f| &f.vertices,
            data,
            capacity,
            len,
            error,
        )
    }
}

/// Copies the frame's particle batches (each a texture, facing, blend and range of particles).
///
/// # Safety
/// `data` is NULL or writable for `capacity` batches; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_particle_batches(
    frame: grotto_frame,
    data: *mut grotto_particle_batch,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_particle_batches",
            frame,
            |f| &f.batches,
            data,
            capacity,
            len,
            error,
        )
    }
}

/// Copies the frame's particles.
///
/// # Safety
/// `data` is NULL or writable for `capacity` particles; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_particles(
    frame: grotto_frame,
    data: *mut grotto_particle,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_particles",
            frame,
            |f| &f.particles,
            data,
            capacity,
            len,
            error,
        )
    }
}

/// Copies the frame's texture updates (resources whose data changed, with their versions).
///
/// # Safety
/// `data` is NULL or writable for `capacity` updates; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_texture_updates(
    frame: grotto_frame,
    data: *mut grotto_texture_update,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_texture_updates",
            frame,
            |f| &f.updates,
            data,
            capacity,
            len,
            error,
        )
    }
}

/// Copies the frame's caption glyphs, in drawing order.
///
/// # Safety
/// `data` is NULL or writable for `capacity` glyphs; `len` NULL or writable; `error` likewise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn grotto_frame_glyphs(
    frame: grotto_frame,
    data: *mut grotto_glyph,
    capacity: usize,
    len: *mut usize,
    error: *mut grotto_error,
) -> grotto_status {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        frame_list(
            "grotto_frame_glyphs",
            frame,
            |f| &f.glyphs,
            data,
            capacity,
            len,
            error,
        )
    }
}
