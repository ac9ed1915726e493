//! The C types of the scene half of `grotto.h` — intros, materials and frames — with their C
//! names, and their conversions from the runtime's scene types (`grotto_runtime::scene`).
//! `tests/header.rs` checks them against the header like `types.rs`.
//!
//! Every struct is plain data with no padding (all fields 4 bytes wide, or an explicit
//! `reserved` word before an 8-byte one), so a copied-out buffer has defined bytes throughout.
//! An absent resource, scene or capture is [`GROTTO_NONE`]; no struct has a union: a material
//! is its kind plus one member per kind, of which only the one named by `kind` is filled.

#![allow(
    non_camel_case_types,
    reason = "the types keep the names C code uses for them"
)]

use grotto_runtime::scene::font::GlyphQuad;
use grotto_runtime::scene::{
    Blend, CaveDesc, DrawObject, Facing, Frame, MaterialDesc, MovingMesh, Particle, ParticleBatch,
    Reflection, ResourceId, SurfaceDesc, TerrainDesc, TextureUpdate, Vertex, WaterDesc,
};

/// An intro: a run's scene half, ready to play (0 is never a handle).
pub type grotto_intro = u64;

/// A frame description, reused from one call of `grotto_intro_frame` to the next (0 is never a
/// handle).
pub type grotto_frame = u64;

/// No resource, no scene, no capture: the value of an id field that names nothing.
pub const GROTTO_NONE: u32 = u32::MAX;

pub const GROTTO_MATERIAL_TRIPLANAR: u32 = 1;
pub const GROTTO_MATERIAL_CAVE: u32 = 2;
pub const GROTTO_MATERIAL_TERRAIN: u32 = 3;
pub const GROTTO_MATERIAL_WATER: u32 = 4;

/// Water reflects the scene's sky (or its fog colour when it has none).
pub const GROTTO_REFLECTION_SKY: u32 = 1;
/// Water reflects a cube map of the program (`grotto_water.reflection_cube`).
pub const GROTTO_REFLECTION_CUBE: u32 = 2;
/// Water reflects the scene captured around `grotto_frame_desc.capture_centre`.
pub const GROTTO_REFLECTION_CAPTURE: u32 = 3;

/// A particle quad always facing the camera.
pub const GROTTO_FACING_CAMERA: u32 = 1;
/// A particle quad facing along its own normal.
pub const GROTTO_FACING_FIXED: u32 = 2;

/// Particles blended over the scene by their alpha, far to near.
pub const GROTTO_BLEND_ALPHA: u32 = 1;
/// Particles added to the scene.
pub const GROTTO_BLEND_ADDITIVE: u32 = 2;

fn id(resource: Option<ResourceId>) -> u32 {
    resource.map_or(GROTTO_NONE, |r| r.0)
}

/// A count as C receives it in a description (the lists' own indices are `u32`).
fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// An intro as a whole.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_intro_desc {
    /// Seconds from the first scene's start to the last one's end.
    pub duration: f32,
    /// Beats per minute, or 0 for no tempo.
    pub bpm: f32,
    /// Where in the timeline music would start, seconds.
    pub music_start: f32,
    pub scenes: u32,
    /// Resource ids are `0 .. resources`.
    pub resources: u32,
    /// Material ids are `0 .. materials`.
    pub materials: u32,
    /// The font atlas, a grey 2D field resource the glyphs are cut from; [`GROTTO_NONE`] for an
    /// intro without captions.
    pub font: u32,
}

/// Where one scene plays on the timeline.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct grotto_scene_span {
    /// Seconds from the timeline's start.
    pub start: f32,
    pub duration: f32,
}

/// One textured surface, applied triplanar.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_surface {
    /// A 2D field resource, or [`GROTTO_NONE`] for the plain colour.
    pub albedo: u32,
    /// A 2D normal map resource (`n/2 + 1/2`, 3 channels), or [`GROTTO_NONE`].
    pub normal: u32,
    /// Multiplies the albedo; linear RGB and opacity.
    pub colour: [f32; 4],
    /// Texture repeats per world unit.
    pub scale: f32,
    pub bump: f32,
    pub specular: f32,
    /// The triplanar blend exponent.
    pub sharpness: f32,
}

/// The cave material: surfaces chosen by the normal, layers, caustics and moisture.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_cave {
    pub ceiling: grotto_surface,
    pub floor: grotto_surface,
    pub wall: grotto_surface,
    /// A 1D field read along world y, or [`GROTTO_NONE`].
    pub layers: u32,
    pub layers_strength: f32,
    pub layers_scale: f32,
    /// A 3D field whose third axis is time (`grotto_object.phase[0]`), or [`GROTTO_NONE`].
    pub caustics: u32,
    pub caustics_strength: f32,
    pub caustics_scale: f32,
    /// A 3D field over the cave's volume, or [`GROTTO_NONE`].
    pub moisture: u32,
    pub moisture_strength: f32,
    /// Normal y beyond which a face counts as floor or ceiling.
    pub flat: f32,
}

/// Terrain colouring by two 1D RGBA gradients read by altitude, blended by steepness.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_terrain {
    pub altitude: u32,
    pub steep: u32,
    pub low: f32,
    pub high: f32,
    pub steep_from: f32,
    pub steep_to: f32,
    /// 1 if `detail` is a rock detail surface, 0 if the terrain has none.
    pub has_detail: u32,
    pub detail: grotto_surface,
}

/// Water: a reflecting surface rippled by a 3D sequence.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_water {
    /// A 3D field whose third axis is time (`grotto_object.phase[1]`), or [`GROTTO_NONE`].
    pub ripples: u32,
    /// [`GROTTO_REFLECTION_SKY`], [`GROTTO_REFLECTION_CUBE`] or [`GROTTO_REFLECTION_CAPTURE`].
    pub reflection: u32,
    /// The cube map resource for [`GROTTO_REFLECTION_CUBE`], else [`GROTTO_NONE`].
    pub reflection_cube: u32,
    pub colour: [f32; 4],
    pub reflectivity: f32,
    pub ripple_scale: f32,
    pub ripple_strength: f32,
}

/// A material: its kind and the description of that kind (the other members are empty: ids
/// [`GROTTO_NONE`], numbers 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_material {
    /// [`GROTTO_MATERIAL_TRIPLANAR`], [`GROTTO_MATERIAL_CAVE`], [`GROTTO_MATERIAL_TERRAIN`] or
    /// [`GROTTO_MATERIAL_WATER`].
    pub kind: u32,
    pub triplanar: grotto_surface,
    pub cave: grotto_cave,
    pub terrain: grotto_terrain,
    pub water: grotto_water,
}

impl Default for grotto_surface {
    fn default() -> Self {
        grotto_surface {
            albedo: GROTTO_NONE,
            normal: GROTTO_NONE,
            colour: [0.0; 4],
            scale: 0.0,
            bump: 0.0,
            specular: 0.0,
            sharpness: 0.0,
        }
    }
}

impl Default for grotto_cave {
    fn default() -> Self {
        grotto_cave {
            ceiling: grotto_surface::default(),
            floor: grotto_surface::default(),
            wall: grotto_surface::default(),
            layers: GROTTO_NONE,
            layers_strength: 0.0,
            layers_scale: 0.0,
            caustics: GROTTO_NONE,
            caustics_strength: 0.0,
            caustics_scale: 0.0,
            moisture: GROTTO_NONE,
            moisture_strength: 0.0,
            flat: 0.0,
        }
    }
}

impl Default for grotto_terrain {
    fn default() -> Self {
        grotto_terrain {
            altitude: GROTTO_NONE,
            steep: GROTTO_NONE,
            low: 0.0,
            high: 0.0,
            steep_from: 0.0,
            steep_to: 0.0,
            has_detail: 0,
            detail: grotto_surface::default(),
        }
    }
}

impl Default for grotto_water {
    fn default() -> Self {
        grotto_water {
            ripples: GROTTO_NONE,
            reflection: 0,
            reflection_cube: GROTTO_NONE,
            colour: [0.0; 4],
            reflectivity: 0.0,
            ripple_scale: 0.0,
            ripple_strength: 0.0,
        }
    }
}

impl From<&SurfaceDesc> for grotto_surface {
    fn from(s: &SurfaceDesc) -> Self {
        grotto_surface {
            albedo: id(s.albedo),
            normal: id(s.normal),
            colour: s.colour,
            scale: s.scale,
            bump: s.bump,
            specular: s.specular,
            sharpness: s.sharpness,
        }
    }
}

impl From<&CaveDesc> for grotto_cave {
    fn from(c: &CaveDesc) -> Self {
        grotto_cave {
            ceiling: (&c.ceiling).into(),
            floor: (&c.floor).into(),
            wall: (&c.wall).into(),
            layers: id(c.layers),
            layers_strength: c.layers_strength,
            layers_scale: c.layers_scale,
            caustics: id(c.caustics),
            caustics_strength: c.caustics_strength,
            caustics_scale: c.caustics_scale,
            moisture: id(c.moisture),
            moisture_strength: c.moisture_strength,
            flat: c.flat,
        }
    }
}

impl From<&TerrainDesc> for grotto_terrain {
    fn from(t: &TerrainDesc) -> Self {
        grotto_terrain {
            altitude: t.altitude.0,
            steep: t.steep.0,
            low: t.low,
            high: t.high,
            steep_from: t.steep_from,
            steep_to: t.steep_to,
            has_detail: u32::from(t.detail.is_some()),
            detail: t.detail.as_ref().map(Into::into).unwrap_or_default(),
        }
    }
}

impl From<&WaterDesc> for grotto_water {
    fn from(w: &WaterDesc) -> Self {
        let (reflection, reflection_cube) = match w.reflection {
            Reflection::Sky => (GROTTO_REFLECTION_SKY, GROTTO_NONE),
            Reflection::Cube(cube) => (GROTTO_REFLECTION_CUBE, cube.0),
            Reflection::Capture => (GROTTO_REFLECTION_CAPTURE, GROTTO_NONE),
        };
        grotto_water {
            ripples: id(w.ripples),
            reflection,
            reflection_cube,
            colour: w.colour,
            reflectivity: w.reflectivity,
            ripple_scale: w.ripple_scale,
            ripple_strength: w.ripple_strength,
        }
    }
}

impl From<&MaterialDesc> for grotto_material {
    fn from(m: &MaterialDesc) -> Self {
        let mut out = grotto_material {
            kind: 0,
            triplanar: grotto_surface::default(),
            cave: grotto_cave::default(),
            terrain: grotto_terrain::default(),
            water: grotto_water::default(),
        };
        match m {
            MaterialDesc::Triplanar(s) => {
                out.kind = GROTTO_MATERIAL_TRIPLANAR;
                out.triplanar = s.into();
            }
            MaterialDesc::Cave(c) => {
                out.kind = GROTTO_MATERIAL_CAVE;
                out.cave = c.into();
            }
            MaterialDesc::Terrain(t) => {
                out.kind = GROTTO_MATERIAL_TERRAIN;
                out.terrain = t.into();
            }
            MaterialDesc::Water(w) => {
                out.kind = GROTTO_MATERIAL_WATER;
                out.water = w.into();
            }
        }
        out
    }
}

/// The scalar part of a frame: time, scene, camera, sky, light, fog, capture, fade, and how many
/// items each list holds.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_frame_desc {
    /// Seconds from the timeline's start, clamped to `[0, duration]`.
    pub time: f32,
    /// Beats since the music's start, or 0 without a tempo.
    pub beat: f32,
    /// The scene on screen, or [`GROTTO_NONE`] for an intro with no scenes.
    pub scene: u32,
    /// Seconds from that scene's start.
    pub scene_time: f32,
    /// Opacity of the black quad over the finished picture: 0 none, 1 black.
    pub fade: f32,
    /// 1 once the timeline has ended (its last moment is held), else 0.
    pub ended: u32,
    pub camera_position: [f32; 3],
    /// Unit vector the camera looks along.
    pub camera_forward: [f32; 3],
    /// Roughly up (not necessarily orthogonal to `camera_forward`).
    pub camera_up: [f32; 3],
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near and far clipping distances (not `near`/`far`: Windows headers define those).
    pub z_near: f32,
    pub z_far: f32,
    /// World to view, column-major, right-handed, looking down -z.
    pub view_matrix: [f32; 16],
    /// A cube map resource drawn behind everything, or [`GROTTO_NONE`] to clear to `background`.
    pub sky: u32,
    /// Linear RGB.
    pub background: [f32; 3],
    /// Unit vector toward the sun.
    pub light_direction: [f32; 3],
    pub light_colour: [f32; 3],
    pub ambient_colour: [f32; 3],
    pub fog_colour: [f32; 3],
    /// Fog density at height y is `fog_density * exp(-fog_falloff * (y - fog_base))`.
    pub fog_density: f32,
    pub fog_falloff: f32,
    pub fog_base: f32,
    /// The key of the scene capture water reflects (the same key: the same capture), or
    /// [`GROTTO_NONE`].
    pub capture: u32,
    pub capture_centre: [f32; 3],
    pub objects: u32,
    pub moving_meshes: u32,
    pub vertices: u32,
    pub particle_batches: u32,
    pub particles: u32,
    pub texture_updates: u32,
    pub glyphs: u32,
}

impl From<&Frame> for grotto_frame_desc {
    fn from(f: &Frame) -> Self {
        let c = &f.camera;
        grotto_frame_desc {
            time: f.time,
            beat: f.beat,
            scene: f.scene.unwrap_or(GROTTO_NONE),
            scene_time: f.scene_time,
            fade: f.fade,
            ended: u32::from(f.ended),
            camera_position: c.view.position,
            camera_forward: c.view.forward,
            camera_up: c.view.up,
            fov_y: c.view.fov_y,
            z_near: c.near,
            z_far: c.far,
            view_matrix: c.view_matrix,
            sky: id(f.sky),
            background: f.background,
            light_direction: f.light.direction,
            light_colour: f.light.colour,
            ambient_colour: f.light.ambient,
            fog_colour: f.fog.colour,
            fog_density: f.fog.density,
            fog_falloff: f.fog.falloff,
            fog_base: f.fog.base,
            capture: f.capture.map_or(GROTTO_NONE, |c| c.key),
            capture_centre: f.capture.map_or([0.0; 3], |c| c.centre),
            objects: count(f.objects.len()),
            moving_meshes: count(f.moving.len()),
            vertices: count(f.vertices.len()),
            particle_batches: count(f.batches.len()),
            particles: count(f.particles.len()),
            texture_updates: count(f.updates.len()),
            glyphs: count(f.glyphs.len()),
        }
    }
}

/// One mesh to draw.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_object {
    /// A mesh resource.
    pub mesh: u32,
    pub material: u32,
    /// Object to world, column-major.
    pub model: [f32; 16],
    /// Positions in `[0, 1)` through the material's animated 3D textures: the cave's caustics,
    /// the water's ripples.
    pub phase: [f32; 2],
}

impl From<&DrawObject> for grotto_object {
    fn from(o: &DrawObject) -> Self {
        grotto_object {
            mesh: o.mesh.0,
            material: o.material.0,
            model: o.model,
            phase: o.phase,
        }
    }
}

/// A mesh whose vertices move: the triangles of mesh resource `topology`, with the vertices
/// `first .. first + count` of `grotto_frame_vertices` (world space).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_moving_mesh {
    pub topology: u32,
    pub material: u32,
    pub first: u32,
    pub count: u32,
}

impl From<&MovingMesh> for grotto_moving_mesh {
    fn from(m: &MovingMesh) -> Self {
        grotto_moving_mesh {
            topology: m.topology.0,
            material: m.material.0,
            first: m.first,
            count: m.count,
        }
    }
}

/// One vertex of a moving mesh.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
}

impl From<&Vertex> for grotto_vertex {
    fn from(v: &Vertex) -> Self {
        grotto_vertex {
            position: v.position,
            normal: v.normal,
            uv: v.uv,
        }
    }
}

/// Particles drawn alike: `first .. first + count` of `grotto_frame_particles`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_particle_batch {
    /// A 2D field resource, or [`GROTTO_NONE`] for a soft round dot.
    pub texture: u32,
    /// [`GROTTO_FACING_CAMERA`] or [`GROTTO_FACING_FIXED`].
    pub facing: u32,
    /// [`GROTTO_BLEND_ALPHA`] or [`GROTTO_BLEND_ADDITIVE`].
    pub blend: u32,
    pub first: u32,
    pub count: u32,
}

impl From<&ParticleBatch> for grotto_particle_batch {
    fn from(b: &ParticleBatch) -> Self {
        grotto_particle_batch {
            texture: id(b.texture),
            facing: match b.facing {
                Facing::Camera => GROTTO_FACING_CAMERA,
                Facing::Fixed => GROTTO_FACING_FIXED,
            },
            blend: match b.blend {
                Blend::Alpha => GROTTO_BLEND_ALPHA,
                Blend::Additive => GROTTO_BLEND_ADDITIVE,
            },
            first: b.first,
            count: b.count,
        }
    }
}

/// One particle's quad.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_particle {
    /// Centre, world space.
    pub position: [f32; 3],
    /// Edge length, world units.
    pub size: f32,
    /// Linear RGB and opacity, multiplying the texture.
    pub colour: [f32; 4],
    /// The quad's normal for fixed-facing particles.
    pub normal: [f32; 3],
    /// Rotation about the normal (or the view direction), radians.
    pub angle: f32,
}

impl From<&Particle> for grotto_particle {
    fn from(p: &Particle) -> Self {
        grotto_particle {
            position: p.position,
            size: p.size,
            colour: p.colour,
            normal: p.normal,
            angle: p.angle,
        }
    }
}

/// A texture whose data changed while the intro played: re-read and re-upload resource
/// `resource` when `version` differs from the one last seen.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_texture_update {
    pub resource: u32,
    /// Always 0 (keeps `version` aligned with no hidden padding).
    pub reserved: u32,
    pub version: u64,
}

impl From<&TextureUpdate> for grotto_texture_update {
    fn from(u: &TextureUpdate) -> Self {
        grotto_texture_update {
            resource: u.resource.0,
            reserved: 0,
            version: u.version,
        }
    }
}

/// One caption glyph: a quad at `anchor * (width, height) + corner * height` pixels, textured
/// with the font atlas between `uv_min` and `uv_max` (v down).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct grotto_glyph {
    /// Normalised screen position, x right, y down.
    pub anchor: [f32; 2],
    /// Top-left and bottom-right corners, in screen heights from the anchor.
    pub min: [f32; 2],
    pub max: [f32; 2],
    pub uv_min: [f32; 2],
    pub uv_max: [f32; 2],
    /// Linear RGB and opacity.
    pub colour: [f32; 4],
}

impl From<&GlyphQuad> for grotto_glyph {
    fn from(g: &GlyphQuad) -> Self {
        grotto_glyph {
            anchor: g.anchor,
            min: g.min,
            max: g.max,
            uv_min: g.uv_min,
            uv_max: g.uv_max,
            colour: g.colour,
        }
    }
}

#[cfg(test)]
mod tests {
    use grotto_runtime::scene::{Capture, MaterialId};

    use super::*;

    fn surface(base: f32, albedo: Option<u32>, normal: Option<u32>) -> SurfaceDesc {
        SurfaceDesc {
            albedo: albedo.map(ResourceId),
            normal: normal.map(ResourceId),
            colour: [base, base + 0.1, base + 0.2, base + 0.3],
            scale: base + 1.0,
            bump: base + 2.0,
            specular: base + 3.0,
            sharpness: base + 4.0,
        }
    }

    #[test]
    fn a_surface_keeps_every_field_and_names_a_missing_texture_none() {
        let c = grotto_surface::from(&surface(0.5, Some(7), None));
        assert_eq!((c.albedo, c.normal), (7, GROTTO_NONE));
        assert_eq!(c.colour, [0.5, 0.6, 0.7, 0.8]);
        assert_eq!(
            [c.scale, c.bump, c.specular, c.sharpness],
            [1.5, 2.5, 3.5, 4.5]
        );
    }

    #[test]
    fn a_material_fills_the_member_of_its_kind_and_leaves_the_others_empty() {
        let empty = grotto_material {
            kind: 0,
            triplanar: grotto_surface::default(),
            cave: grotto_cave::default(),
            terrain: grotto_terrain::default(),
            water: grotto_water::default(),
        };
        let cave = CaveDesc {
            ceiling: surface(1.0, Some(1), Some(2)),
            floor: surface(2.0, Some(3), None),
            wall: surface(3.0, None, Some(4)),
            layers: Some(ResourceId(5)),
            layers_strength: 0.25,
            layers_scale: 4.0,
            caustics: None,
            caustics_strength: 0.5,
            caustics_scale: 2.0,
            moisture: Some(ResourceId(6)),
            moisture_strength: 0.75,
            flat: 0.6,
        };
        let m = grotto_material::from(&MaterialDesc::Cave(cave));
        assert_eq!(m.kind, GROTTO_MATERIAL_CAVE);
        assert_eq!((m.cave.ceiling.albedo, m.cave.ceiling.normal), (1, 2));
        assert_eq!((m.cave.floor.albedo, m.cave.wall.normal), (3, 4));
        assert_eq!(m.cave.floor.scale, 3.0);
        assert_eq!(
            (m.cave.layers, m.cave.caustics, m.cave.moisture),
            (5, GROTTO_NONE, 6)
        );
        assert_eq!(
            [
                m.cave.layers_strength,
                m.cave.layers_scale,
                m.cave.caustics_strength,
                m.cave.caustics_scale,
                m.cave.moisture_strength,
                m.cave.flat
            ],
            [0.25, 4.0, 0.5, 2.0, 0.75, 0.6]
        );
        assert_eq!(
            (m.triplanar, m.terrain, m.water),
            (empty.triplanar, empty.terrain, empty.water)
        );

        let terrain = TerrainDesc {
            altitude: ResourceId(8),
            steep: ResourceId(9),
            low: -1.0,
            high: 2.0,
            steep_from: 0.1,
            steep_to: 0.4,
            detail: None,
        };
        let m = grotto_material::from(&MaterialDesc::Terrain(terrain));
        assert_eq!(m.kind, GROTTO_MATERIAL_TERRAIN);
        assert_eq!((m.terrain.altitude, m.terrain.steep), (8, 9));
        assert_eq!(
            [
                m.terrain.low,
                m.terrain.high,
                m.terrain.steep_from,
                m.terrain.steep_to
            ],
            [-1.0, 2.0, 0.1, 0.4]
        );
        assert_eq!(m.terrain.has_detail, 0);
        assert_eq!(m.terrain.detail, grotto_surface::default());
        let detailed = TerrainDesc {
            detail: Some(surface(4.0, Some(10), Some(11))),
            ..terrain
        };
        let m = grotto_material::from(&MaterialDesc::Terrain(detailed));
        assert_eq!(m.terrain.has_detail, 1);
        assert_eq!((m.terrain.detail.albedo, m.terrain.detail.normal), (10, 11));
        assert_eq!(m.cave, empty.cave);

        for (reflection, code, cube) in [
            (Reflection::Sky, GROTTO_REFLECTION_SKY, GROTTO_NONE),
            (Reflection::Cube(ResourceId(12)), GROTTO_REFLECTION_CUBE, 12),
            (Reflection::Capture, GROTTO_REFLECTION_CAPTURE, GROTTO_NONE),
        ] {
            let water = WaterDesc {
                ripples: Some(ResourceId(13)),
                reflection,
                colour: [0.1, 0.2, 0.3, 0.4],
                reflectivity: 0.3,
                ripple_scale: 8.0,
                ripple_strength: 0.5,
            };
            let m = grotto_material::from(&MaterialDesc::Water(water));
            assert_eq!(m.kind, GROTTO_MATERIAL_WATER);
            assert_eq!(
                (m.water.ripples, m.water.reflection, m.water.reflection_cube),
                (13, code, cube)
            );
            assert_eq!(m.water.colour, [0.1, 0.2, 0.3, 0.4]);
            assert_eq!(
                [
                    m.water.reflectivity,
                    m.water.ripple_scale,
                    m.water.ripple_strength
                ],
                [0.3, 8.0, 0.5]
            );
        }
        let m = grotto_material::from(&MaterialDesc::Triplanar(surface(0.0, None, None)));
        assert_eq!(m.kind, GROTTO_MATERIAL_TRIPLANAR);
        assert_eq!(m.triplanar.scale, 1.0);
    }

    /// A frame with one of everything, as the simulation will fill them.
    fn full_frame() -> Frame {
        let mut f = Frame {
            time: 1.5,
            beat: 3.0,
            scene: Some(2),
            scene_time: 0.5,
            sky: None,
            background: [0.1, 0.2, 0.3],
            capture: Some(Capture {
                key: 2,
                centre: [1.0, 2.0, 3.0],
            }),
            fade: 0.25,
            ended: true,
            ..Frame::default()
        };
        f.objects.push(DrawObject {
            mesh: ResourceId(4),
            material: MaterialId(1),
            model: core::array::from_fn(|i| i as f32),
            phase: [0.25, 0.5],
        });
        f.moving.push(MovingMesh {
            topology: ResourceId(5),
            material: MaterialId(2),
            first: 0,
            count: 2,
        });
        for k in 0..2 {
            f.vertices.push(Vertex {
                position: [k as f32; 3],
                normal: [0.0, 1.0, 0.0],
                uv: [0.5, k as f32],
            });
        }
        f.batches.push(ParticleBatch {
            texture: None,
            facing: Facing::Fixed,
            blend: Blend::Additive,
            first: 0,
            count: 1,
        });
        f.batches.push(ParticleBatch {
            texture: Some(ResourceId(6)),
            facing: Facing::Camera,
            blend: Blend::Alpha,
            first: 1,
            count: 0,
        });
        f.particles.push(Particle {
            position: [1.0, 2.0, 3.0],
            size: 0.5,
            colour: [1.0, 0.5, 0.25, 0.125],
            normal: [0.0, 0.0, 1.0],
            angle: 0.75,
        });
        f.updates.push(TextureUpdate {
            resource: ResourceId(7),
            version: u64::MAX - 1,
        });
        f.glyphs.push(GlyphQuad {
            anchor: [0.5, 0.5],
            min: [-0.1, -0.2],
            max: [0.1, 0.2],
            uv_min: [0.0, 0.25],
            uv_max: [0.125, 0.5],
            colour: [1.0; 4],
        });
        f
    }

    #[test]
    fn a_frame_description_has_every_scalar_and_every_lists_length() {
        let f = full_frame();
        let d = grotto_frame_desc::from(&f);
        assert_eq!(
            [d.time, d.beat, d.scene_time, d.fade],
            [1.5, 3.0, 0.5, 0.25]
        );
        assert_eq!((d.scene, d.ended, d.sky), (2, 1, GROTTO_NONE));
        assert_eq!((d.capture, d.capture_centre), (2, [1.0, 2.0, 3.0]));
        assert_eq!(d.camera_position, f.camera.view.position);
        assert_eq!(d.camera_forward, f.camera.view.forward);
        assert_eq!(d.camera_up, f.camera.view.up);
        assert_eq!(
            [d.fov_y, d.z_near, d.z_far],
            [f.camera.view.fov_y, f.camera.near, f.camera.far]
        );
        assert_eq!(d.view_matrix, f.camera.view_matrix);
        assert_eq!(d.background, [0.1, 0.2, 0.3]);
        assert_eq!(d.light_direction, f.light.direction);
        assert_eq!(
            (d.light_colour, d.ambient_colour),
            (f.light.colour, f.light.ambient)
        );
        assert_eq!(
            (d.fog_colour, [d.fog_density, d.fog_falloff, d.fog_base]),
            (f.fog.colour, [f.fog.density, f.fog.falloff, f.fog.base])
        );
        assert_eq!(
            [
                d.objects,
                d.moving_meshes,
                d.vertices,
                d.particle_batches,
                d.particles,
                d.texture_updates,
                d.glyphs
            ],
            [1, 1, 2, 2, 1, 1, 1]
        );
        let empty = grotto_frame_desc::from(&Frame::default());
        assert_eq!(
            (empty.scene, empty.capture, empty.ended),
            (GROTTO_NONE, GROTTO_NONE, 0)
        );
    }

    #[test]
    fn list_items_keep_every_field() {
        let f = full_frame();
        let o = grotto_object::from(&f.objects[0]);
        assert_eq!((o.mesh, o.material, o.phase), (4, 1, [0.25, 0.5]));
        assert_eq!(o.model[13], 13.0);
        let m = grotto_moving_mesh::from(&f.moving[0]);
        assert_eq!((m.topology, m.material, m.first, m.count), (5, 2, 0, 2));
        let v = grotto_vertex::from(&f.vertices[1]);
        assert_eq!(
            (v.position, v.normal, v.uv),
            ([1.0; 3], [0.0, 1.0, 0.0], [0.5, 1.0])
        );
        let b: Vec<grotto_particle_batch> = f.batches.iter().map(Into::into).collect();
        assert_eq!(
            (
                b[0].texture,
                b[0].facing,
                b[0].blend,
                b[0].first,
                b[0].count
            ),
            (
                GROTTO_NONE,
                GROTTO_FACING_FIXED,
                GROTTO_BLEND_ADDITIVE,
                0,
                1
            )
        );
        assert_eq!(
            (b[1].texture, b[1].facing, b[1].blend, b[1].first),
            (6, GROTTO_FACING_CAMERA, GROTTO_BLEND_ALPHA, 1)
        );
        let p = grotto_particle::from(&f.particles[0]);
        assert_eq!(
            (p.position, p.size, p.colour, p.normal, p.angle),
            (
                [1.0, 2.0, 3.0],
                0.5,
                [1.0, 0.5, 0.25, 0.125],
                [0.0, 0.0, 1.0],
                0.75
            )
        );
        let u = grotto_texture_update::from(&f.updates[0]);
        assert_eq!((u.resource, u.reserved, u.version), (7, 0, u64::MAX - 1));
        let g = grotto_glyph::from(&f.glyphs[0]);
        assert_eq!(
            (g.anchor, g.min, g.max, g.uv_min, g.uv_max, g.colour),
            (
                [0.5, 0.5],
                [-0.1, -0.2],
                [0.1, 0.2],
                [0.0, 0.25],
                [0.125, 0.5],
                [1.0; 4]
            )
        );
    }
}
