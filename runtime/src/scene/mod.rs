//! The scene half of the runtime (SPEC S1–S11): what is on screen at each moment.
//!
//! A program makes its content (textures, volumes, meshes, cube maps) once, at start-up; its scene
//! operators describe what is drawn with that content and how it moves. Their values — materials,
//! objects, cameras, captions, scenes and the timeline ([`parts`]) — are small descriptions that
//! keep the content they use. [`Intro`] gathers a program's outputs into the tables a renderer
//! uploads once, and [`Intro::frame_into`] answers "what is on screen at t" as a plain
//! [`Frame`]: camera, objects with materials and transforms, sky, light, fog, captions, fade.
//!
//! Everything here is a pure function of the program and `t`, computed in `f32` with `libm`, so
//! the editor, the command line and every player show the same frame for the same `t`, bit for
//! bit, at any thread count, and a frame does not depend on which frames were asked for before.
//!
//! - [`math`]: vectors and column-major matrices, the coordinate conventions.
//! - [`camera`]: Catmull–Rom key paths, orbits and dolly zooms (S7).
//! - [`font`]: the bitmap font, its atlas and caption layout (S8).
//! - [`parts`]: the values the scene operators make.
//! - [`frame`]: the frame description and the resource/material tables it points into.
//! - [`intro`]: [`Intro`], from outputs to frames.
//! - [`sim`]: particles, elastic systems, boxes and collisions, stepped inside [`Intro`].

pub mod camera;
pub mod font;
pub mod frame;
pub mod intro;
pub mod math;
pub mod parts;
pub mod sim;

pub use camera::{Camera, Dolly, Key, Orbit, View};
pub use frame::{
    Blend, CameraDesc, Capture, CaveDesc, DrawObject, Facing, Frame, MaterialDesc, MaterialId,
    MovingMesh, Particle, ParticleBatch, Reflection, ResourceId, SurfaceDesc, TerrainDesc,
    TextureUpdate, Vertex, WaterDesc,
};
pub use intro::{Intro, SceneError};
pub use parts::{
    Caption, Cave, Fog, Item, Light, Material, Objects, Placed, Placement, SceneDef, Scenes,
    Shared, Surface, Terrain, Texts, Timeline, Water,
};

/// Seconds as whole centiseconds, rounded to the nearest, saturating (how scene lengths are
/// counted in types; `Time` parameters are whole centiseconds, so this is exact for them).
pub fn centiseconds(seconds: f32) -> u32 {
    let cs = libm::roundf(seconds * 100.0);
    if cs >= u32::MAX as f32 {
        u32::MAX
    } else if cs > 0.0 {
        cs as u32
    } else {
        0
    }
}
