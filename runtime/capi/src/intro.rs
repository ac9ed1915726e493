//! The safe core of the scene half: intros (a run's scene half, ready to play) and frames (the
//! description of one moment, reused from call to call). `ffi/scene.rs` checks the pointers and
//! calls these.
//!
//! An intro and a frame each live behind their own lock, found through the table lock
//! (`state.rs`), which is held only to look them up: playing one intro on one C thread and
//! another on a second proceeds side by side. Filling a frame holds the frame's lock, then the
//! intro's; everything else holds one of the two, so no two calls can wait on each other.
//!
//! A frame belongs to the intro it was made for (it names that intro's resources and materials),
//! and remembers it: filling it from another intro is `GROTTO_ERR_MISMATCH`, not a frame whose ids
//! point into the wrong tables. It owns its data, so it can still be read after its intro is
//! freed.

use std::sync::{Arc, Mutex};

use grotto_runtime::Value;
use grotto_runtime::scene::math::Mat4;
use grotto_runtime::scene::{Frame, Intro, ResourceId};

use crate::scene_types::*;
use crate::state::{self, Failure, Item, Shared, lock, state};
use crate::types::*;

/// A frame and the intro it was made for.
#[derive(Debug)]
pub struct Bound {
    intro: grotto_intro,
    frame: Frame,
}

fn intro(handle: grotto_intro) -> Result<Shared<Intro>, Failure> {
    state()
        .intros
        .get(handle)
        .cloned()
        .ok_or(Failure::Handle("intro"))
}

fn frame(handle: grotto_frame) -> Result<Shared<Bound>, Failure> {
    state()
        .frames
        .get(handle)
        .cloned()
        .ok_or(Failure::Handle("frame"))
}

/// The intro of a run's outputs: its first timeline, or else its first scene list.
pub fn new_intro(outputs: grotto_outputs) -> Result<grotto_intro, Failure> {
    let intro = state::with_outputs(outputs, |values| Intro::new(values).map_err(Failure::Scene))?;
    state()
        .intros
        .insert(Arc::new(Mutex::new(intro)))
        .map_err(|_| Failure::Handles)
}

pub fn free_intro(handle: grotto_intro) -> Result<(), Failure> {
    let intro = state().intros.remove(handle);
    // Dropped outside the table lock (a run's resources can be large).
    intro.map(drop).ok_or(Failure::Handle("intro"))
}

/// Calls `f` with the intro of `handle`, under its lock.
pub fn with_intro<R>(
    handle: grotto_intro,
    f: impl FnOnce(&mut Intro) -> Result<R, Failure>,
) -> Result<R, Failure> {
    let intro = intro(handle)?;
    let mut intro = lock(&intro);
    f(&mut intro)
}

pub fn describe(intro: &Intro) -> grotto_intro_desc {
    let n = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    grotto_intro_desc {
        duration: intro.duration(),
        bpm: intro.bpm(),
        music_start: intro.music_start(),
        scenes: n(intro.scene_count()),
        resources: n(intro.resources().len()),
        materials: n(intro.materials().len()),
        font: intro.font().map_or(GROTTO_NONE, |f| f.0),
    }
}

/// Calls `f` with resource `id` of the intro, under its lock.
pub fn with_resource<R>(
    handle: grotto_intro,
    id: u32,
    f: impl FnOnce(&Value) -> Result<R, Failure>,
) -> Result<R, Failure> {
    with_intro(handle, |intro| {
        let value = intro.resource(ResourceId(id)).ok_or(Failure::Index {
            what: Item::Resource,
            index: id,
            count: intro.resources().len(),
        })?;
        f(value)
    })
}

pub fn material(intro: &Intro, id: u32) -> Result<grotto_material, Failure> {
    let materials = intro.materials();
    let m = materials.get(id as usize).ok_or(Failure::Index {
        what: Item::Material,
        index: id,
        count: materials.len(),
    })?;
    Ok(grotto_material::from(m))
}

/// A frame for the intro `handle`, holding its picture at t = 0.
pub fn new_frame(handle: grotto_intro) -> Result<grotto_frame, Failure> {
    let frame = with_intro(handle, |intro| Ok(intro.frame(0.0)))?;
    state()
        .frames
        .insert(Arc::new(Mutex::new(Bound {
            intro: handle,
            frame,
        })))
        .map_err(|_| Failure::Handles)
}

pub fn free_frame(handle: grotto_frame) -> Result<(), Failure> {
    let frame = state().frames.remove(handle);
    frame.map(drop).ok_or(Failure::Handle("frame"))
}

/// Fills `frame` with what `intro` shows `t` seconds from its start. `t` is clamped to
/// `[0, duration]` (so −∞ is the start and +∞ the held end); a NaN time is refused and leaves
/// the frame as it was.
pub fn fill(intro_handle: grotto_intro, t: f32, frame_handle: grotto_frame) -> Result<(), Failure> {
    let (intro, frame) = (intro(intro_handle)?, frame(frame_handle)?);
    if t.is_nan() {
        return Err(Failure::Time);
    }
    let mut bound = lock(&frame);
    if bound.intro != intro_handle {
        return Err(Failure::Mismatch);
    }
    lock(&intro).frame_into(t, &mut bound.frame);
    Ok(())
}

/// Calls `f` with the frame of `handle`, under its lock.
pub fn with_frame<R>(
    handle: grotto_frame,
    f: impl FnOnce(&Frame) -> Result<R, Failure>,
) -> Result<R, Failure> {
    let frame = frame(handle)?;
    let bound = lock(&frame);
    f(&bound.frame)
}

/// The frame's projection for a target of `aspect` = width / height (wgpu's depth range, 0 to
/// 1), column-major.
pub fn projection(handle: grotto_frame, aspect: f32) -> Result<Mat4, Failure> {
    if !(aspect.is_finite() && aspect > 0.0) {
        return Err(Failure::Aspect(aspect));
    }
    with_frame(handle, |f| Ok(f.camera.projection(aspect)))
}
