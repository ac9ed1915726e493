//! The scene operators (S1, S6–S9, S11): materials, objects, cameras, captions, scenes and the
//! timeline. Each makes a small description ([`crate::scene::parts`]) that keeps its inputs —
//! meshes, textures, other parts — by reference, so nothing is copied; `infer` bounds every count
//! (objects, camera keys, characters, seconds) by [`crate::Limits`] before anything runs.
//!
//! Colours in parameters are sRGB-encoded, as an artist picks them; the descriptions hold linear
//! values (light, fog, tints), so a renderer can light in linear space and encode once at the end.
//! Textures (fields) stay as they are: a renderer reads a colour texture as sRGB-encoded.

use alloc::sync::Arc;
use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::{Field, Kind, Shape, Value, ValueType};
use crate::scene::camera::{Camera, Dolly, Key, Orbit};
use crate::scene::font::Align;
use crate::scene::parts::{
    Caption, Cave, Fog, Item, Light, Material, Objects, Placed, Placement, SceneDef, Scenes,
    Shared, Surface, Terrain, Texts, Timeline, Water,
};
use crate::scene::{centiseconds, math};

use super::def::{Counted, InferCtx, Inferred, OpCtx, Params, TypeError, oom};

/// sRGB-encoded → linear (the sRGB transfer function).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        libm::powf((c + 0.055) / 1.055, 2.4)
    }
}

fn linear_rgb(c: [f32; 4]) -> [f32; 3] {
    [
        srgb_to_linear(c[0]),
        srgb_to_linear(c[1]),
        srgb_to_linear(c[2]),
    ]
}

pub(super) fn linear_rgba(c: [f32; 4]) -> [f32; 4] {
    let [r, g, b] = linear_rgb(c);
    [r, g, b, c[3]]
}

pub(super) fn part(kind: Kind, count: u64, extra: u64, work: u64) -> Result<Inferred, TypeError> {
    let count = u32::try_from(count).map_err(|_| TypeError::Overflow)?;
    let extra = u32::try_from(extra).map_err(|_| TypeError::Overflow)?;
    Ok(Inferred::new(ValueType::part(kind, count, extra), work))
}

pub(super) fn bounded(what: Counted, found: u64, limit: u32) -> Result<(), TypeError> {
    if found > u64::from(limit) {
        return Err(TypeError::TooMany {
            what,
            found,
            limit: u64::from(limit),
        });
    }
    Ok(())
}

/// Input `i`, if present, must be a field of one of the `allowed` dimension counts (bit `d − 1`)
/// with at least `channels` channels.
pub(super) fn optional_field(
    ctx: &InferCtx<'_>,
    i: usize,
    allowed: u8,
    channels: u8,
) -> Result<(), TypeError> {
    let Some(Some(t)) = ctx.inputs.get(i) else {
        return Ok(());
    };
    let dims = t.shape.dims;
    if allowed >> dims.saturating_sub(1) & 1 == 0 {
        return Err(TypeError::Dims {
            input: i as u8,
            allowed,
            found: dims,
        });
    }
    if t.shape.channels < channels {
        return Err(TypeError::ChannelMismatch { input: i as u8 });
    }
    Ok(())
}

pub(super) const D1: u8 = 0b001;
pub(super) const D2: u8 = 0b010;
pub(super) const D3: u8 = 0b100;

pub(super) fn shared(ctx: &mut OpCtx<'_>, i: usize) -> Option<Shared> {
    ctx.inputs.get_mut(i).and_then(Option::take)
}

pub(super) fn required(ctx: &mut OpCtx<'_>, i: usize) -> Shared {
    match shared(ctx, i) {
        Some(v) => v,
        None => unreachable!("validation guarantees input {i} is present"),
    }
}

// --- Materials ------------------------------------------------------------------------------

pub fn infer_surface(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    optional_field(ctx, 0, D2, 1)?;
    optional_field(ctx, 1, D2, 3)?;
    part(Kind::Material, 1, 0, 1)
}

/// `colour, scale, bump, specular, sharpness`, with the two optional textures.
fn surface_from(p: &mut Params<'_>, albedo: Option<Shared>, normal: Option<Shared>) -> Surface {
    Surface {
        albedo,
        normal,
        colour: linear_rgba(p.rgba()),
        scale: p.f32(),
        bump: p.f32(),
        specular: p.f32(),
        sharpness: p.f32(),
    }
}

pub fn run_surface(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (albedo, normal) = (shared(ctx, 0), shared(ctx, 1));
    Ok(Value::Material(Material::Triplanar(surface_from(
        &mut p, albedo, normal,
    ))))
}

pub fn infer_cave(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    optional_field(ctx, 3, D1, 1)?;
    optional_field(ctx, 4, D3, 1)?;
    optional_field(ctx, 5, D3, 1)?;
    part(Kind::Material, 1, 0, 1)
}

/// A material input's surface (a plain grey one for a material without, e.g. water).
fn surface_of(value: &Shared) -> Surface {
    value
        .material()
        .and_then(Material::surface)
        .cloned()
        .unwrap_or(Surface {
            albedo: None,
            normal: None,
            colour: [0.5, 0.5, 0.5, 1.0],
            scale: 1.0,
            bump: 0.0,
            specular: 0.0,
            sharpness: 4.0,
        })
}

pub fn run_cave(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (ceiling, floor, wall) = (required(ctx, 0), required(ctx, 1), required(ctx, 2));
    let (layers, caustics, moisture) = (shared(ctx, 3), shared(ctx, 4), shared(ctx, 5));
    Ok(Value::Material(Material::Cave(alloc::boxed::Box::new(
        Cave {
            ceiling: surface_of(&ceiling),
            floor: surface_of(&floor),
            wall: surface_of(&wall),
            layers,
            layers_strength: p.f32(),
            layers_scale: p.f32(),
            caustics,
            caustics_strength: p.f32(),
            caustics_scale: p.f32(),
            caustics_speed: p.f32(),
            moisture,
            moisture_strength: p.f32(),
            flat: p.f32(),
        },
    ))))
}

pub fn infer_terrain_material(_ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    // Two gradients baked at 256 samples.
    part(
        Kind::Material,
        1 + 2 * u64::from(Terrain::GRADIENT_SAMPLES) * 16 / 256,
        0,
        2048,
    )
}

/// A gradient's stops baked into a 1D RGBA field of [`Terrain::GRADIENT_SAMPLES`] samples, sample
/// `i` at position `i / 255` (the colour gradient's own table, so it equals `gradient` of a ramp).
fn bake(stops: &[f32]) -> Result<Shared, ExecError> {
    let n = Terrain::GRADIENT_SAMPLES;
    let lut = super::combine::gradient_lut(stops, false).ok_or_else(oom)?;
    let mut f = Field::try_new(Shape::new(1, [n, 1, 1], 4)).map_err(|_| oom())?;
    let step = super::combine::LUT_SIZE / (n as usize - 1);
    for (i, px) in f.data_mut().chunks_exact_mut(4).enumerate() {
        px.copy_from_slice(&lut[(i * step).min(lut.len() - 1)]);
    }
    Ok(Arc::new(Value::Field(f)))
}

pub fn run_terrain_material(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let detail = shared(ctx, 0).map(|m| surface_of(&m));
    let altitude = bake(p.stops())?;
    let steep = bake(p.stops())?;
    Ok(Value::Material(Material::Terrain(alloc::boxed::Box::new(
        Terrain {
            altitude,
            steep,
            low: p.f32(),
            high: p.f32(),
            steep_from: p.f32(),
            steep_to: p.f32(),
            detail,
        },
    ))))
}

pub fn infer_water(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    // Ripples are a sequence of heights (grey) or of normal maps (3 channels).
    optional_field(ctx, 0, D3, 1)?;
    part(Kind::Material, 1, 0, 1)
}

pub fn run_water(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (ripples, reflection) = (shared(ctx, 0), shared(ctx, 1));
    Ok(Value::Material(Material::Water(alloc::boxed::Box::new(
        Water {
            ripples,
            reflection,
            colour: linear_rgba(p.rgba()),
            reflectivity: p.f32(),
            ripple_scale: p.f32(),
            ripple_speed: p.f32(),
            ripple_strength: p.f32(),
            capture_height: p.f32(),
        },
    ))))
}

// --- Objects --------------------------------------------------------------------------------

pub fn infer_object(_ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    part(Kind::Object, 1, 0, 1)
}

/// `x, y, z, yaw, pitch, roll, scale`.
pub(super) fn placement(p: &mut Params<'_>) -> Placement {
    Placement {
        position: [p.f32(), p.f32(), p.f32()],
        rotation: [p.f32(), p.f32(), p.f32()],
        scale: p.f32(),
        spin: 0.0,
    }
}

pub fn run_object(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (mesh, material) = (required(ctx, 0), required(ctx, 1));
    let mut placement = placement(&mut p);
    placement.spin = p.f32();
    let mut items = Vec::new();
    items.try_reserve_exact(1).map_err(|_| oom())?;
    items.push(Item::Placed(Placed {
        mesh,
        material,
        placement,
        parent: math::IDENTITY,
    }));
    Ok(Value::Object(Objects { items }))
}

fn total_count(ctx: &InferCtx<'_>) -> u64 {
    ctx.inputs
        .iter()
        .flatten()
        .map(|t| u64::from(t.count()))
        .sum()
}

fn total_extra(ctx: &InferCtx<'_>) -> u64 {
    ctx.inputs
        .iter()
        .flatten()
        .map(|t| u64::from(t.extra()))
        .sum()
}

pub fn infer_group(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    if ctx.inputs.iter().all(Option::is_none) {
        return Err(TypeError::MissingInput { input: 0 });
    }
    let count = total_count(ctx);
    bounded(Counted::Objects, count, ctx.limits.max_objects)?;
    let points = total_extra(ctx);
    bounded(Counted::Points, points, ctx.limits.max_points)?;
    part(Kind::Object, count, points, count.max(1))
}

/// The items of `objects` values, in input order.
fn joined_items(ctx: &mut OpCtx<'_>) -> Result<Vec<Item>, ExecError> {
    let mut items = Vec::new();
    for i in 0..ctx.inputs.len() {
        if let Some(v) = shared(ctx, i) {
            let Some(o) = v.objects() else { continue };
            items.try_reserve(o.items.len()).map_err(|_| oom())?;
            items.extend(o.items.iter().cloned());
        }
    }
    Ok(items)
}

pub fn run_group(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    Ok(Value::Object(Objects {
        items: joined_items(ctx)?,
    }))
}

pub fn infer_transform(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let objects = ctx.input(0)?;
    let count = u64::from(objects.count());
    part(
        Kind::Object,
        count,
        u64::from(objects.extra()),
        count.max(1),
    )
}

pub fn run_transform(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let m = placement(&mut p).matrix(0.0);
    let mut items = joined_items(ctx)?;
    for item in &mut items {
        let parent = item.parent_mut();
        *parent = math::mul(&m, parent);
    }
    Ok(Value::Object(Objects { items }))
}

// --- Cameras --------------------------------------------------------------------------------

pub fn infer_camera_path(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let keys = ctx.params.first().map_or(0, |n| *n as u64);
    bounded(Counted::CameraKeys, keys, ctx.limits.max_camera_keys)?;
    part(Kind::Camera, keys, 0, keys.max(1))
}

pub fn run_camera_path(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let lanes = Params::new(ctx.params).keys();
    let mut keys = Vec::new();
    keys.try_reserve_exact(lanes.len() / Key::LANES)
        .map_err(|_| oom())?;
    keys.extend(lanes.chunks_exact(Key::LANES).map(Key::from_lanes));
    Ok(Value::Camera(Camera::Path(keys)))
}

pub fn infer_single_camera(_ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    part(Kind::Camera, 1, 0, 1)
}

pub fn run_orbit(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    Ok(Value::Camera(Camera::Orbit(Orbit {
        centre: [p.f32(), p.f32(), p.f32()],
        radius: p.f32(),
        height: p.f32(),
        speed: p.f32(),
        phase: p.f32(),
        fov: p.f32(),
    })))
}

pub fn run_dolly(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    Ok(Value::Camera(Camera::Dolly(Dolly {
        subject: [p.f32(), p.f32(), p.f32()],
        yaw: p.f32(),
        pitch: p.f32(),
        from: p.f32(),
        to: p.f32(),
        duration: p.seconds(),
        width: p.f32(),
        smooth: p.u32() == 1,
    })))
}

// --- Captions -------------------------------------------------------------------------------

pub fn infer_text(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let own = ctx.params.first().map_or(0, |n| *n as u64);
    let (before, captions) = match ctx.inputs.first().copied().flatten() {
        Some(t) => (u64::from(t.count()), u64::from(t.extra())),
        None => (0, 0),
    };
    let chars = own + before;
    bounded(Counted::TextChars, chars, ctx.limits.max_text_chars)?;
    part(Kind::Text, chars, captions + 1, own.max(1))
}

pub fn run_text(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let glyph_lanes = p.text();
    let mut glyphs = Vec::new();
    glyphs
        .try_reserve_exact(glyph_lanes.len())
        .map_err(|_| oom())?;
    glyphs.extend(glyph_lanes.iter().map(|g| *g as u8));
    let anchor = [p.f32(), p.f32()];
    let size = p.f32();
    let align = match p.u32() {
        0 => Align::Left,
        2 => Align::Right,
        _ => Align::Centre,
    };
    let (start, duration, fade) = (p.seconds(), p.seconds(), p.seconds());
    let colour = linear_rgba(p.rgba());
    let mut captions = Vec::new();
    if let Some(before) = shared(ctx, 0)
        && let Some(t) = before.texts()
    {
        captions
            .try_reserve(t.captions.len() + 1)
            .map_err(|_| oom())?;
        captions.extend(t.captions.iter().cloned());
    }
    captions.try_reserve(1).map_err(|_| oom())?;
    captions.push(Caption {
        glyphs,
        anchor,
        size,
        align,
        start,
        duration,
        fade,
        colour,
    });
    Ok(Value::Text(Texts { captions }))
}

// --- Scenes and the timeline ----------------------------------------------------------------

fn seconds_bound(cs: u64, limits: &crate::Limits) -> Result<(), TypeError> {
    bounded(Counted::Seconds, cs.div_ceil(100), limits.max_seconds)
}

pub fn infer_scene(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let cs = u64::from(centiseconds(ctx.params.first().copied().unwrap_or(0.0)));
    seconds_bound(cs, ctx.limits)?;
    // The simulation's cost: its points stepped 120 times a second over the whole scene.
    if let Some(Some(objects)) = ctx.inputs.first() {
        let steps = (cs * u64::from(crate::scene::sim::STEPS_PER_SECOND)).div_ceil(100) + 1;
        let work = u64::from(objects.extra()).saturating_mul(steps);
        if work > ctx.limits.max_sim_steps {
            return Err(TypeError::TooMany {
                what: Counted::SimSteps,
                found: work,
                limit: ctx.limits.max_sim_steps,
            });
        }
    }
    part(Kind::Scene, 1, cs, 1)
}

pub fn run_scene(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (objects, camera, sky) = (shared(ctx, 0), required(ctx, 1), shared(ctx, 2));
    let (duration, fade_in, fade_out) = (p.seconds(), p.seconds(), p.seconds());
    let (azimuth, elevation) = (p.f32(), p.f32());
    let light = Light {
        direction: super::sky::cube::azimuth_elevation(azimuth, elevation),
        colour: linear_rgb(p.rgba()),
        ambient: linear_rgb(p.rgba()),
    };
    let fog = Fog {
        colour: linear_rgb(p.rgba()),
        density: p.f32(),
        falloff: p.f32(),
        base: p.f32(),
    };
    let far = p.f32();
    let mut scenes = Vec::new();
    scenes.try_reserve_exact(1).map_err(|_| oom())?;
    scenes.push(SceneDef {
        objects,
        camera,
        sky,
        duration,
        fade_in,
        fade_out,
        light,
        fog,
        far,
    });
    Ok(Value::Scene(Scenes { scenes }))
}

pub fn infer_sequence(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    if ctx.inputs.iter().all(Option::is_none) {
        return Err(TypeError::MissingInput { input: 0 });
    }
    let cs = total_extra(ctx);
    seconds_bound(cs, ctx.limits)?;
    let count = total_count(ctx);
    part(Kind::Scene, count, cs, count.max(1))
}

fn joined_scenes(ctx: &mut OpCtx<'_>, upto: usize) -> Result<Vec<SceneDef>, ExecError> {
    let mut scenes = Vec::new();
    for i in 0..upto.min(ctx.inputs.len()) {
        if let Some(v) = shared(ctx, i) {
            let Some(s) = v.scenes() else { continue };
            scenes.try_reserve(s.scenes.len()).map_err(|_| oom())?;
            scenes.extend(s.scenes.iter().cloned());
        }
    }
    Ok(scenes)
}

pub fn run_sequence(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let n = ctx.inputs.len();
    Ok(Value::Scene(Scenes {
        scenes: joined_scenes(ctx, n)?,
    }))
}

pub fn infer_timeline(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let scenes = ctx.input(0)?;
    seconds_bound(u64::from(scenes.extra()), ctx.limits)?;
    part(
        Kind::Timeline,
        u64::from(scenes.count()),
        u64::from(scenes.extra()),
        1,
    )
}

pub fn run_timeline(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let scenes = joined_scenes(ctx, 1)?;
    let texts = shared(ctx, 1)
        .and_then(|t| t.texts().cloned())
        .unwrap_or_default();
    Ok(Value::Timeline(Timeline {
        scenes: Scenes { scenes },
        texts,
        bpm: p.f32(),
        music_start: p.seconds(),
    }))
}
