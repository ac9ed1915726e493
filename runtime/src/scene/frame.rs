//! The frame description: what is on screen at one moment, as plain data a renderer draws without
//! knowing anything about bytecode, time or physics (DESIGN.md: "a frame is a pure function of
//! (program, t)").
//!
//! A frame refers to the program's content — meshes, textures, cube maps — by [`ResourceId`], an
//! index into [`super::Intro::resources`], and to materials by [`MaterialId`], an index into
//! [`super::Intro::materials`]. Both tables are fixed once the program has run, so a renderer
//! uploads every resource once and builds every material's bindings once, then per frame only
//! reads this small description. Everything that moves — the camera, spinning objects, the
//! animation phase of caustics and ripples, captions, fades — is already evaluated here.
//!
//! The lists in a frame are reused from one frame to the next ([`super::Intro::frame_into`] clears
//! and refills them), so playing an intro allocates nothing per frame once they have grown to the
//! largest scene.

use alloc::vec::Vec;

use super::camera::View;
use super::font::GlyphQuad;
use super::math::{Mat4, Vec3};
use super::parts::{Fog, Light};

/// A mesh, texture or cube map of the program: an index into [`super::Intro::resources`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ResourceId(pub u32);

/// A material of the program: an index into [`super::Intro::materials`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MaterialId(pub u32);

/// One textured surface, with its textures as resources (see [`super::parts::Surface`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceDesc {
    pub albedo: Option<ResourceId>,
    pub normal: Option<ResourceId>,
    pub colour: [f32; 4],
    pub scale: f32,
    pub bump: f32,
    pub specular: f32,
    pub sharpness: f32,
}

/// The cave material (see [`super::parts::Cave`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaveDesc {
    pub ceiling: SurfaceDesc,
    pub floor: SurfaceDesc,
    pub wall: SurfaceDesc,
    pub layers: Option<ResourceId>,
    pub layers_strength: f32,
    pub layers_scale: f32,
    pub caustics: Option<ResourceId>,
    pub caustics_strength: f32,
    pub caustics_scale: f32,
    pub moisture: Option<ResourceId>,
    pub moisture_strength: f32,
    pub flat: f32,
}

/// Terrain colouring (see [`super::parts::Terrain`]); the gradients are 1D RGBA resources.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainDesc {
    pub altitude: ResourceId,
    pub steep: ResourceId,
    pub low: f32,
    pub high: f32,
    pub steep_from: f32,
    pub steep_to: f32,
    pub detail: Option<SurfaceDesc>,
}

/// What water reflects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reflection {
    /// The scene's sky (or its fog colour when it has none).
    Sky,
    /// A cube map of the program.
    Cube(ResourceId),
    /// The scene captured around [`Frame::capture`] (S2 method 1).
    Capture,
}

/// Water (see [`super::parts::Water`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterDesc {
    pub ripples: Option<ResourceId>,
    pub reflection: Reflection,
    pub colour: [f32; 4],
    pub reflectivity: f32,
    pub ripple_scale: f32,
    pub ripple_strength: f32,
}

/// A material, with its textures as resources.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaterialDesc {
    Triplanar(SurfaceDesc),
    Cave(CaveDesc),
    Terrain(TerrainDesc),
    Water(WaterDesc),
}

/// One mesh to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawObject {
    pub mesh: ResourceId,
    pub material: MaterialId,
    /// Object → world, column-major.
    pub model: Mat4,
    /// Positions through the material's animated 3D textures, in `[0, 1)`: the caustics' third
    /// axis (cave) and the ripple sequence's (water). 0 where the material has none.
    pub phase: [f32; 2],
}

/// One vertex of a moving mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    pub position: Vec3,
    pub normal: Vec3,
    pub uv: [f32; 2],
}

/// A mesh whose vertices move (elastic systems, S4: carpets, the cobweb, lianas). Its triangles
/// never change: they are the index list of the mesh resource `topology` (uploaded once, like
/// any mesh). Its vertices this frame, in world space and in the order of that mesh's positions,
/// are `Frame::vertices[first..first + count]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingMesh {
    pub topology: ResourceId,
    pub material: MaterialId,
    pub first: u32,
    pub count: u32,
}

/// Which way a particle's quad faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Facing {
    /// Always toward the camera (waterfalls, bubbles, leaves).
    Camera,
    /// Its own orientation, given by the particle's normal (moss tufts).
    Fixed,
}

/// How a particle batch blends over the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    /// Over the scene by the texture's (and colour's) alpha, drawn far to near.
    Alpha,
    /// Added to the scene (light: spray, glints).
    Additive,
}

/// Particles drawn alike: `Frame::particles[first..first + count]` (S3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleBatch {
    /// A 2D field; grey is used as opacity, two channels as grey and opacity, RGBA as it is. None
    /// for a soft round dot.
    pub texture: Option<ResourceId>,
    pub facing: Facing,
    pub blend: Blend,
    pub first: u32,
    pub count: u32,
}

/// One particle's quad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    /// Centre, world space.
    pub position: Vec3,
    /// Edge length, world units.
    pub size: f32,
    /// Linear RGB and opacity, multiplying the texture.
    pub colour: [f32; 4],
    /// For [`Facing::Fixed`] particles, the quad's normal (its up is the world's up, projected);
    /// ignored for camera-facing ones.
    pub normal: Vec3,
    /// Rotation of the quad about its normal (or about the view direction), radians.
    pub angle: f32,
}

/// A texture whose contents change while the intro plays (the cave's moisture, which waterfalls
/// write into): its data now is [`super::Intro::resource`]'s, and `version` changes whenever it
/// does, so a renderer re-uploads only then.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextureUpdate {
    pub resource: ResourceId,
    pub version: u64,
}

/// Where to capture the scene into a cube map (S2 method 1) for water that reflects it. The
/// capture shows the scene's sky and its objects except water, and does not change while the
/// scene plays, so a renderer captures once per `key` (the thesis's static reflection skybox).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capture {
    /// Identifies the capture over the whole program (the scene's index).
    pub key: u32,
    /// The point captured around: the water's `capture_height` above its top, over the water
    /// nearest the camera where the camera comes nearest the water.
    pub centre: Vec3,
}

/// The camera as a renderer needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraDesc {
    pub view: View,
    /// World → view, column-major, right-handed (see [`super::math`]).
    pub view_matrix: Mat4,
    pub near: f32,
    pub far: f32,
}

impl CameraDesc {
    /// The projection for a target of `aspect` = width / height (wgpu's depth range).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        super::math::perspective(self.view.fov_y, aspect, self.near, self.far)
    }
}

/// What is on screen at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Seconds from the start of the timeline (clamped to `[0, duration]`).
    pub time: f32,
    /// Beats since the timeline's music start, or 0 without a tempo.
    pub beat: f32,
    /// Index of the scene on screen; `None` for a program with no scenes.
    pub scene: Option<u32>,
    /// Seconds from that scene's start.
    pub scene_time: f32,
    pub camera: CameraDesc,
    /// The cube map drawn behind everything; `None` clears to `background`.
    pub sky: Option<ResourceId>,
    /// Linear RGB behind everything when there is no sky (the fog's colour).
    pub background: [f32; 3],
    pub light: Light,
    pub fog: Fog,
    /// Set when a material of this scene reflects the captured scene.
    pub capture: Option<Capture>,
    pub objects: Vec<DrawObject>,
    /// Meshes whose vertices move, with their vertices.
    pub moving: Vec<MovingMesh>,
    pub vertices: Vec<Vertex>,
    /// Particle batches, with their particles.
    pub batches: Vec<ParticleBatch>,
    pub particles: Vec<Particle>,
    /// Textures that changed since the program started, with their versions.
    pub updates: Vec<TextureUpdate>,
    /// Caption glyphs, drawn over everything in order, in the font atlas [`super::Intro::font`].
    pub glyphs: Vec<GlyphQuad>,
    /// Opacity of the black quad drawn over the finished picture (S9 fades): 0 = none, 1 = black.
    pub fade: f32,
    /// Whether the timeline has ended (the last scene's last moment is held).
    pub ended: bool,
}

impl Default for Frame {
    fn default() -> Self {
        let view = View {
            position: [0.0; 3],
            forward: [0.0, 0.0, -1.0],
            up: [0.0, 1.0, 0.0],
            fov_y: core::f32::consts::FRAC_PI_3,
        };
        Frame {
            time: 0.0,
            beat: 0.0,
            scene: None,
            scene_time: 0.0,
            camera: CameraDesc {
                view,
                view_matrix: view.view_matrix(),
                near: 0.01,
                far: 100.0,
            },
            sky: None,
            background: [0.0; 3],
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
            capture: None,
            objects: Vec::new(),
            moving: Vec::new(),
            vertices: Vec::new(),
            batches: Vec::new(),
            particles: Vec::new(),
            updates: Vec::new(),
            glyphs: Vec::new(),
            fade: 0.0,
            ended: false,
        }
    }
}
