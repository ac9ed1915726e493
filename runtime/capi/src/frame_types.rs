//! The C types of a frame in `grotto.h` — its scalar part and the items of its lists — with
//! their C names, and their conversions from the runtime's frame types
//! (`grotto_runtime::scene::frame`). Plain data with no padding, like `scene_types.rs`.

#![allow(
    non_camel_case_types,
    reason = "the types keep the names C code uses for them"
)]

use grotto_runtime::scene::font::GlyphQuad;
use grotto_runtime::scene::{
    Blend, CameraDesc, Capture, DrawObject, Facing, Fog, Frame, Light, MovingMesh, Particle,
    ParticleBatch, TextureUpdate, Vertex, View,
};

use crate::scene_types::{GROTTO_NONE, id};

/// A particle quad always facing the camera.
pub const GROTTO_FACING_CAMERA: u32 = 1;
/// A particle quad facing along its own normal.
pub const GROTTO_FACING_FIXED: u32 = 2;

/// Particles blended over the scene by their alpha, far to near.
pub const GROTTO_BLEND_ALPHA: u32 = 1;
/// Particles added to the scene.
pub const GROTTO_BLEND_ADDITIVE: u32 = 2;

/// A count as C receives it in a description (the lists' own indices are `u32`).
fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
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

// Every conversion below takes its runtime struct apart field by field, with no `..`: a field
// added to the runtime's frame types stops this crate from compiling until it has a C home
// (README: "Adding a frame field").

impl From<&Frame> for grotto_frame_desc {
    fn from(f: &Frame) -> Self {
        let Frame {
            time,
            beat,
            scene,
            scene_time,
            camera:
                CameraDesc {
                    view:
                        View {
                            position,
                            forward,
                            up,
                            fov_y,
                        },
                    view_matrix,
                    near,
                    far,
                },
            sky,
            background,
            light:
                Light {
                    direction,
                    colour,
                    ambient,
                },
            fog:
                Fog {
                    colour: fog_colour,
                    density,
                    falloff,
                    base,
                },
            capture,
            objects,
            moving,
            vertices,
            batches,
            particles,
            updates,
            glyphs,
            fade,
            ended,
        } = f;
        let (capture, capture_centre) = match capture {
            Some(Capture { key, centre }) => (*key, *centre),
            None => (GROTTO_NONE, [0.0; 3]),
        };
        grotto_frame_desc {
            time: *time,
            beat: *beat,
            scene: scene.unwrap_or(GROTTO_NONE),
            scene_time: *scene_time,
            fade: *fade,
            ended: u32::from(*ended),
            camera_position: *position,
            camera_forward: *forward,
            camera_up: *up,
            fov_y: *fov_y,
            z_near: *near,
            z_far: *far,
            view_matrix: *view_matrix,
            sky: id(*sky),
            background: *background,
            light_direction: *direction,
            light_colour: *colour,
            ambient_colour: *ambient,
            fog_colour: *fog_colour,
            fog_density: *density,
            fog_falloff: *falloff,
            fog_base: *base,
            capture,
            capture_centre,
            objects: count(objects.len()),
            moving_meshes: count(moving.len()),
            vertices: count(vertices.len()),
            particle_batches: count(batches.len()),
            particles: count(particles.len()),
            texture_updates: count(updates.len()),
            glyphs: count(glyphs.len()),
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
        let DrawObject {
            mesh,
            material,
            model,
            phase,
        } = *o;
        grotto_object {
            mesh: mesh.0,
            material: material.0,
            model,
            phase,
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
        let MovingMesh {
            topology,
            material,
            first,
            count,
        } = *m;
        grotto_moving_mesh {
            topology: topology.0,
            material: material.0,
            first,
            count,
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
        let Vertex {
            position,
            normal,
            uv,
        } = *v;
        grotto_vertex {
            position,
            normal,
            uv,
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
        let ParticleBatch {
            texture,
            facing,
            blend,
            first,
            count,
        } = *b;
        grotto_particle_batch {
            texture: id(texture),
            facing: match facing {
                Facing::Camera => GROTTO_FACING_CAMERA,
                Facing::Fixed => GROTTO_FACING_FIXED,
            },
            blend: match blend {
                Blend::Alpha => GROTTO_BLEND_ALPHA,
                Blend::Additive => GROTTO_BLEND_ADDITIVE,
            },
            first,
            count,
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
        let Particle {
            position,
            size,
            colour,
            normal,
            angle,
        } = *p;
        grotto_particle {
            position,
            size,
            colour,
            normal,
            angle,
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
        let TextureUpdate { resource, version } = *u;
        grotto_texture_update {
            resource: resource.0,
            reserved: 0,
            version,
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
        let GlyphQuad {
            anchor,
            min,
            max,
            uv_min,
            uv_max,
            colour,
        } = *g;
        grotto_glyph {
            anchor,
            min,
            max,
            uv_min,
            uv_max,
            colour,
        }
    }
}

#[cfg(test)]
mod tests {
    use grotto_runtime::scene::{Capture, MaterialId, ResourceId};

    use super::*;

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
