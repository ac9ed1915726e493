//! Scene parts: the values that the scene operators make (materials, objects, cameras, captions,
//! scenes, the timeline). Each is a small description that *keeps* its inputs — the meshes and
//! textures it draws with — through shared references (`Arc<Value>`) instead of consuming them,
//! so one texture can serve several materials without a copy. The validator accounts for this:
//! a value retained by a scene part stays live as long as the part does.

use alloc::sync::Arc;
use alloc::vec::Vec;

use super::camera::Camera;
use super::font::Align;
use super::math::{self, Mat4, Vec3};
use super::sim::{Boxes, Elastic, Emitter, Simulated};
use crate::field::Value;

/// A value kept by a scene part.
pub type Shared = Arc<Value>;

/// One textured surface (S1): an albedo texture and a normal map, applied triplanar.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// A 2D field (grey, grey + alpha, RGB or RGBA), or none for a plain colour.
    pub albedo: Option<Shared>,
    /// A 2D tangent-space normal map as `normal_map` makes it (`n·½ + ½`, 3 channels), or none.
    pub normal: Option<Shared>,
    /// Multiplies the albedo (the colour itself without one); linear RGB and opacity.
    pub colour: [f32; 4],
    /// Texture repeats per world unit.
    pub scale: f32,
    /// How strongly the normal map bends the normal (0 = flat).
    pub bump: f32,
    /// Strength of the sun's highlight.
    pub specular: f32,
    /// Triplanar blend exponent: higher gives sharper seams between the three projections.
    pub sharpness: f32,
}

/// The cave's material (S1 cave variant, thesis §4.2.3): ceiling, floor and wall surfaces chosen by
/// the normal, the 1D geological layers along y, caustics from a 3D texture animated through z, and
/// a moisture volume that darkens the rock and makes it shine.
#[derive(Clone, Debug, PartialEq)]
pub struct Cave {
    /// Faces whose normal points down (toward −y): the ceiling seen from below.
    pub ceiling: Surface,
    /// Faces whose normal points up.
    pub floor: Surface,
    pub wall: Surface,
    /// A 1D field read along world y.
    pub layers: Option<Shared>,
    pub layers_strength: f32,
    /// Layer repeats per world unit.
    pub layers_scale: f32,
    /// A 3D field; x and z are world x and z, its third axis is time.
    pub caustics: Option<Shared>,
    pub caustics_strength: f32,
    pub caustics_scale: f32,
    /// Cycles through the caustics' third axis per second.
    pub caustics_speed: f32,
    /// A 3D field over the cave's volume (world `[0, 1)³` after the object's transform is undone).
    pub moisture: Option<Shared>,
    pub moisture_strength: f32,
    /// Normal-y beyond which a face counts as floor or ceiling (blend width 0.2 around it).
    pub flat: f32,
}

/// Terrain colouring (G7; thesis §4.2.1): one gradient by altitude, and a second one, also read
/// by altitude, blended in by the steepness of the slope.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    /// 1D RGBA fields of [`Terrain::GRADIENT_SAMPLES`] samples, baked from the gradient stops.
    pub altitude: Shared,
    pub steep: Shared,
    /// Object-space heights at which the gradients start and end.
    pub low: f32,
    pub high: f32,
    /// Steepness `1 − |n_y|` at which the steep colour starts blending in and is fully in.
    pub steep_from: f32,
    pub steep_to: f32,
    /// Rock detail: its normal map bumps the terrain and its albedo modulates the colours.
    pub detail: Option<Surface>,
}

impl Terrain {
    pub const GRADIENT_SAMPLES: u32 = 256;
}

/// Water (S6; thesis §3.13.1): a surface reflecting a cube map, rippled by a sequence of normal
/// maps stored as a 3D texture and animated through its third axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Water {
    /// A 3D field, a sequence of ripple heights (grey: a renderer takes the normal from its
    /// slope) or of normal maps (3 channels, `n·½ + ½`); none for a still surface.
    pub ripples: Option<Shared>,
    /// A cube map to reflect, or none to capture the scene around the water (S2 method 1).
    pub reflection: Option<Shared>,
    /// The water's own colour (linear RGB) and opacity.
    pub colour: [f32; 4],
    /// Share of the reflection looking straight down (it rises toward grazing angles, Fresnel).
    pub reflectivity: f32,
    /// Ripple repeats per world unit.
    pub ripple_scale: f32,
    /// Cycles through the ripple sequence per second.
    pub ripple_speed: f32,
    pub ripple_strength: f32,
    /// Height above the surface of the point the scene is captured around.
    pub capture_height: f32,
}

/// How a surface is shaded.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    Triplanar(Surface),
    Cave(alloc::boxed::Box<Cave>),
    Terrain(alloc::boxed::Box<Terrain>),
    Water(alloc::boxed::Box<Water>),
}

impl Material {
    /// Its size in units of 256 bytes, as its type counts it ([`crate::ValueType::part`]): one for
    /// the description, plus the terrain's two baked gradients.
    pub fn units(&self) -> u32 {
        match self {
            Material::Terrain(_) => 1 + 2 * Terrain::GRADIENT_SAMPLES * 16 / 256,
            _ => 1,
        }
    }

    /// The surface this material is mostly made of (a cave's walls, a terrain's detail), for
    /// operators that take a surface from any material.
    pub fn surface(&self) -> Option<&Surface> {
        match self {
            Material::Triplanar(s) => Some(s),
            Material::Cave(c) => Some(&c.wall),
            Material::Terrain(t) => t.detail.as_ref(),
            Material::Water(_) => None,
        }
    }

    /// The values this material keeps, in a fixed order.
    pub fn resources(&self, out: &mut Vec<Shared>) {
        let surface = |s: &Surface, out: &mut Vec<Shared>| {
            out.extend(s.albedo.iter().cloned());
            out.extend(s.normal.iter().cloned());
        };
        match self {
            Material::Triplanar(s) => surface(s, out),
            Material::Cave(c) => {
                for s in [&c.ceiling, &c.floor, &c.wall] {
                    surface(s, out);
                }
                out.extend(
                    c.layers
                        .iter()
                        .chain(&c.caustics)
                        .chain(&c.moisture)
                        .cloned(),
                );
            }
            Material::Terrain(t) => {
                out.push(t.altitude.clone());
                out.push(t.steep.clone());
                if let Some(s) = &t.detail {
                    surface(s, out);
                }
            }
            Material::Water(w) => out.extend(w.ripples.iter().chain(&w.reflection).cloned()),
        }
    }
}

/// Where an object sits: position, rotation (yaw, pitch, roll in degrees, applied as
/// [`math::trs`] says), uniform scale, and a spin about its own vertical axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub position: Vec3,
    pub rotation: Vec3,
    pub scale: f32,
    /// Turns per second about the object's own +Y.
    pub spin: f32,
}

impl Placement {
    /// The model matrix at `t` seconds from the scene's start.
    pub fn matrix(&self, t: f32) -> Mat4 {
        let [yaw, pitch, roll] = self.rotation.map(f32::to_radians);
        let spin = core::f32::consts::TAU * math::fract(self.spin * t);
        math::trs(self.position, yaw + spin, pitch, roll, self.scale)
    }
}

/// A mesh drawn with a material.
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// A `Value::Mesh`.
    pub mesh: Shared,
    /// A `Value::Material`.
    pub material: Shared,
    pub placement: Placement,
    /// Transforms of enclosing `transform` operators, outermost first, applied after the
    /// placement.
    pub parent: Mat4,
}

/// One thing in the world.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Placed(Placed),
    /// A particle system (S3).
    Particles(Simulated<Emitter>),
    /// An elastic system drawn as a moving mesh (S4).
    Elastic(Simulated<Elastic>),
    /// A heap of rigid boxes, each drawn as an object.
    Boxes(Simulated<Boxes>),
}

impl Item {
    /// The transforms of enclosing `transform` operators (object → world).
    pub fn parent(&self) -> &Mat4 {
        match self {
            Item::Placed(p) => &p.parent,
            Item::Particles(s) => &s.parent,
            Item::Elastic(s) => &s.parent,
            Item::Boxes(s) => &s.parent,
        }
    }

    pub fn parent_mut(&mut self) -> &mut Mat4 {
        match self {
            Item::Placed(p) => &mut p.parent,
            Item::Particles(s) => &mut s.parent,
            Item::Elastic(s) => &mut s.parent,
            Item::Boxes(s) => &mut s.parent,
        }
    }

    /// Simulated points, as an objects value's type counts them (see [`super::sim`]):
    /// particle slots, spring nodes × substeps, boxes.
    pub fn points(&self) -> u64 {
        match self {
            Item::Placed(_) => 0,
            Item::Particles(s) => u64::from(s.system.count),
            Item::Elastic(s) => s.system.points(),
            Item::Boxes(s) => s.system.rest.len() as u64,
        }
    }
}

/// Things placed in the world (an `object`, a `group` of them, a `transform` of a group).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Objects {
    pub items: Vec<Item>,
}

impl Objects {
    /// Simulated points over every item (saturating at `u32::MAX`, the type's figure).
    pub fn points(&self) -> u32 {
        let sum: u64 = self.items.iter().map(Item::points).sum();
        u32::try_from(sum).unwrap_or(u32::MAX)
    }
}

/// One caption (S8).
#[derive(Clone, Debug, PartialEq)]
pub struct Caption {
    /// Glyph indices ([`super::font::GLYPHS`]).
    pub glyphs: Vec<u8>,
    /// Normalised screen position (x right, y down).
    pub anchor: [f32; 2],
    /// Height of a capital letter, in screen heights.
    pub size: f32,
    pub align: Align,
    /// Seconds from the start of the timeline.
    pub start: f32,
    pub duration: f32,
    /// Seconds of fading in at the start and out at the end.
    pub fade: f32,
    pub colour: [f32; 4],
}

/// Captions, in the order they were joined.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Texts {
    pub captions: Vec<Caption>,
}

impl Texts {
    /// Characters over every caption.
    pub fn chars(&self) -> usize {
        self.captions.iter().map(|c| c.glyphs.len()).sum()
    }
}

/// Exponential height fog, denser at low altitude (thesis §4.2.1): the density at height `y` is
/// `density · exp(−falloff · (y − base))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// Linear RGB.
    pub colour: [f32; 3],
    /// Extinction per world unit at the base height.
    pub density: f32,
    /// How fast the fog thins with height, per world unit (0 = the same everywhere).
    pub falloff: f32,
    pub base: f32,
}

/// One directional light, the sky's sun, plus ambient light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Unit vector toward the sun.
    pub direction: Vec3,
    /// Linear RGB.
    pub colour: [f32; 3],
    pub ambient: [f32; 3],
}

/// One scene (S9): what is in it, how it is lit and seen, and how long it lasts.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDef {
    /// A `Value::Object`, or none for an empty world (sky only).
    pub objects: Option<Shared>,
    /// A `Value::Camera`.
    pub camera: Shared,
    /// A cube map behind everything, or none for the fog colour.
    pub sky: Option<Shared>,
    pub duration: f32,
    pub fade_in: f32,
    pub fade_out: f32,
    pub light: Light,
    pub fog: Fog,
    /// Far clipping distance in world units (the near one is `far / 4096`).
    pub far: f32,
}

impl SceneDef {
    pub fn camera(&self) -> Option<&Camera> {
        self.camera.camera()
    }
}

/// Scenes played one after another.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scenes {
    pub scenes: Vec<SceneDef>,
}

impl Scenes {
    /// Total length in seconds.
    pub fn duration(&self) -> f32 {
        self.scenes.iter().map(|s| s.duration).sum()
    }

    /// Total length in whole centiseconds, scene by scene (as validation counts it).
    pub fn centiseconds(&self) -> u32 {
        self.scenes.iter().fold(0u32, |a, s| {
            a.saturating_add(super::centiseconds(s.duration))
        })
    }
}

/// The whole show (S9, S11): scenes in order, captions over them, and a tempo music could follow.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    pub scenes: Scenes,
    pub texts: Texts,
    /// Beats per minute, or 0 for none.
    pub bpm: f32,
    /// Where in the timeline a piece of music would start, seconds.
    pub music_start: f32,
}
