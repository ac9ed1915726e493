//! The C types of the scene half of `grotto.h` — the handles, intros and materials (frames are
//! in `frame_types.rs`) — with their C names, and their conversions from the runtime's scene
//! types (`grotto_runtime::scene`). `tests/header.rs` checks them against the header like
//! `types.rs`.
//!
//! Every struct of the scene half is plain data with no padding (all fields 4 bytes wide, or an
//! explicit `reserved` word before an 8-byte one), so a copied-out buffer has defined bytes
//! throughout. An absent resource, scene or capture is [`GROTTO_NONE`]; no struct has a union:
//! a material is its kind plus one member per kind, of which only the one named by `kind` is
//! filled.

#![allow(
    non_camel_case_types,
    reason = "the types keep the names C code uses for them"
)]

use grotto_runtime::scene::{
    CaveDesc, MaterialDesc, Reflection, ResourceId, SurfaceDesc, TerrainDesc, WaterDesc,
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

/// A resource id as C receives it.
pub(crate) fn id(resource: Option<ResourceId>) -> u32 {
    resource.map_or(GROTTO_NONE, |r| r.0)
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

// The conversions take the runtime's structs apart with no `..`, so a field added to one of them
// is a compile error here until the C struct has it (as in `frame_types.rs`).

impl From<&SurfaceDesc> for grotto_surface {
    fn from(s: &SurfaceDesc) -> Self {
        let SurfaceDesc {
            albedo,
            normal,
            colour,
            scale,
            bump,
            specular,
            sharpness,
        } = *s;
        grotto_surface {
            albedo: id(albedo),
            normal: id(normal),
            colour,
            scale,
            bump,
            specular,
            sharpness,
        }
    }
}

impl From<&CaveDesc> for grotto_cave {
    fn from(c: &CaveDesc) -> Self {
        let CaveDesc {
            ceiling,
            floor,
            wall,
            layers,
            layers_strength,
            layers_scale,
            caustics,
            caustics_strength,
            caustics_scale,
            moisture,
            moisture_strength,
            flat,
        } = c;
        grotto_cave {
            ceiling: ceiling.into(),
            floor: floor.into(),
            wall: wall.into(),
            layers: id(*layers),
            layers_strength: *layers_strength,
            layers_scale: *layers_scale,
            caustics: id(*caustics),
            caustics_strength: *caustics_strength,
            caustics_scale: *caustics_scale,
            moisture: id(*moisture),
            moisture_strength: *moisture_strength,
            flat: *flat,
        }
    }
}

impl From<&TerrainDesc> for grotto_terrain {
    fn from(t: &TerrainDesc) -> Self {
        let TerrainDesc {
            altitude,
            steep,
            low,
            high,
            steep_from,
            steep_to,
            detail,
        } = t;
        grotto_terrain {
            altitude: altitude.0,
            steep: steep.0,
            low: *low,
            high: *high,
            steep_from: *steep_from,
            steep_to: *steep_to,
            has_detail: u32::from(detail.is_some()),
            detail: detail.as_ref().map(Into::into).unwrap_or_default(),
        }
    }
}

impl From<&WaterDesc> for grotto_water {
    fn from(w: &WaterDesc) -> Self {
        let WaterDesc {
            ripples,
            reflection,
            colour,
            reflectivity,
            ripple_scale,
            ripple_strength,
        } = *w;
        let (reflection, reflection_cube) = match reflection {
            Reflection::Sky => (GROTTO_REFLECTION_SKY, GROTTO_NONE),
            Reflection::Cube(cube) => (GROTTO_REFLECTION_CUBE, cube.0),
            Reflection::Capture => (GROTTO_REFLECTION_CAPTURE, GROTTO_NONE),
        };
        grotto_water {
            ripples: id(ripples),
            reflection,
            reflection_cube,
            colour,
            reflectivity,
            ripple_scale,
            ripple_strength,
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

#[cfg(test)]
mod tests {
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
}
