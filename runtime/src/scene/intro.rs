//! [`Intro`]: a program's scene half, ready to play — the resource and material tables a renderer
//! uploads once, and [`Intro::frame_into`], which says what is on screen at any time.

use alloc::collections::BTreeMap;
use alloc::sync::Arc;
use alloc::vec::Vec;

use super::camera::Camera;
use super::font;
use super::frame::{
    CameraDesc, Capture, CaveDesc, DrawObject, Frame, MaterialDesc, MaterialId, Reflection,
    ResourceId, SurfaceDesc, TerrainDesc, TextureUpdate, WaterDesc,
};
use super::math::{self, Mat4, Vec3};
use super::parts::{
    Caption, Fog, Item, Light, Material, Placement, SceneDef, Shared, Surface, Timeline,
};
use super::sim::SimCounts;
use super::sim::world::World;
use crate::field::{Kind, Value};

/// Why a program's outputs cannot be played.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneError {
    /// No output is a timeline or a scene.
    NoTimeline,
    /// The font atlas could not be allocated.
    OutOfMemory,
}

impl core::fmt::Display for SceneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SceneError::NoTimeline => write!(f, "the program has no timeline or scene output"),
            SceneError::OutOfMemory => write!(f, "out of memory building the font"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for SceneError {}

#[derive(Clone, Debug)]
struct ObjectRt {
    mesh: ResourceId,
    material: MaterialId,
    placement: Placement,
    parent: Mat4,
    /// Cycles per second through the material's caustics and ripples.
    speed: [f32; 2],
}

#[derive(Clone, Debug)]
struct SceneRt {
    start: f32,
    duration: f32,
    fade_in: f32,
    fade_out: f32,
    camera: Camera,
    sky: Option<ResourceId>,
    light: Light,
    fog: Fog,
    far: f32,
    objects: Vec<ObjectRt>,
    capture: Option<Capture>,
    /// Particles, elastic systems and boxes, with their state while the scene is on screen.
    world: World,
}

/// A program's scene half, ready to play.
#[derive(Clone, Debug)]
pub struct Intro {
    resources: Vec<Shared>,
    materials: Vec<MaterialDesc>,
    scenes: Vec<SceneRt>,
    captions: Vec<Caption>,
    bpm: f32,
    music_start: f32,
    duration: f32,
    font: Option<ResourceId>,
    /// Textures some scene's simulation writes into (the cave's moisture).
    wet: Vec<ResourceId>,
    /// The scene whose simulation state is kept.
    active: Option<usize>,
    snapshots: bool,
}

/// Tables under construction: resources and materials deduplicated by identity.
#[derive(Default)]
struct Tables {
    resources: Vec<Shared>,
    by_pointer: BTreeMap<usize, ResourceId>,
    materials: Vec<MaterialDesc>,
    material_by_pointer: BTreeMap<usize, MaterialId>,
}

impl Tables {
    fn resource(&mut self, value: &Shared) -> ResourceId {
        let key = Arc::as_ptr(value) as usize;
        if let Some(id) = self.by_pointer.get(&key) {
            return *id;
        }
        let id = ResourceId(self.resources.len() as u32);
        self.resources.push(Arc::clone(value));
        self.by_pointer.insert(key, id);
        id
    }

    fn surface(&mut self, s: &Surface) -> SurfaceDesc {
        SurfaceDesc {
            albedo: s.albedo.as_ref().map(|v| self.resource(v)),
            normal: s.normal.as_ref().map(|v| self.resource(v)),
            colour: s.colour,
            scale: s.scale,
            bump: s.bump,
            specular: s.specular,
            sharpness: s.sharpness,
        }
    }

    fn material(&mut self, value: &Shared) -> Option<(MaterialId, [f32; 2], Option<f32>)> {
        let m = value.material()?;
        let speed = match m {
            Material::Cave(c) => [c.caustics_speed, 0.0],
            Material::Water(w) => [0.0, w.ripple_speed],
            _ => [0.0; 2],
        };
        let captures = match m {
            Material::Water(w) if w.reflection.is_none() => Some(w.capture_height),
            _ => None,
        };
        let key = Arc::as_ptr(value) as usize;
        if let Some(id) = self.material_by_pointer.get(&key) {
            return Some((*id, speed, captures));
        }
        let desc = match m {
            Material::Triplanar(s) => MaterialDesc::Triplanar(self.surface(s)),
            Material::Cave(c) => MaterialDesc::Cave(CaveDesc {
                ceiling: self.surface(&c.ceiling),
                floor: self.surface(&c.floor),
                wall: self.surface(&c.wall),
                layers: c.layers.as_ref().map(|v| self.resource(v)),
                layers_strength: c.layers_strength,
                layers_scale: c.layers_scale,
                caustics: c.caustics.as_ref().map(|v| self.resource(v)),
                caustics_strength: c.caustics_strength,
                caustics_scale: c.caustics_scale,
                moisture: c.moisture.as_ref().map(|v| self.resource(v)),
                moisture_strength: c.moisture_strength,
                flat: c.flat,
            }),
            Material::Terrain(t) => MaterialDesc::Terrain(TerrainDesc {
                altitude: self.resource(&t.altitude),
                steep: self.resource(&t.steep),
                low: t.low,
                high: t.high,
                steep_from: t.steep_from,
                steep_to: t.steep_to,
                detail: t.detail.as_ref().map(|s| self.surface(s)),
            }),
            Material::Water(w) => MaterialDesc::Water(WaterDesc {
                ripples: w.ripples.as_ref().map(|v| self.resource(v)),
                reflection: match &w.reflection {
                    Some(cube) => Reflection::Cube(self.resource(cube)),
                    None => Reflection::Capture,
                },
                colour: w.colour,
                reflectivity: w.reflectivity,
                ripple_scale: w.ripple_scale,
                ripple_strength: w.ripple_strength,
            }),
        };
        let id = MaterialId(self.materials.len() as u32);
        self.materials.push(desc);
        self.material_by_pointer.insert(key, id);
        Some((id, speed, captures))
    }
}

impl Intro {
    /// The scene half of a program's outputs: the first timeline, or else the first scene list
    /// played on its own (how the editor previews a scene node).
    pub fn new(outputs: &[Value]) -> Result<Intro, SceneError> {
        let owned;
        let timeline = match outputs.iter().find_map(Value::timeline) {
            Some(t) => t,
            None => {
                let scenes = outputs
                    .iter()
                    .find_map(Value::scenes)
                    .ok_or(SceneError::NoTimeline)?;
                owned = Timeline {
                    scenes: scenes.clone(),
                    texts: Default::default(),
                    bpm: 0.0,
                    music_start: 0.0,
                };
                &owned
            }
        };
        Self::from_timeline(timeline)
    }

    /// The intro of one timeline.
    pub fn from_timeline(timeline: &Timeline) -> Result<Intro, SceneError> {
        let mut tables = Tables::default();
        let mut scenes = Vec::with_capacity(timeline.scenes.scenes.len());
        let mut start = 0.0f32;
        for (index, def) in timeline.scenes.scenes.iter().enumerate() {
            scenes.push(scene_rt(&mut tables, def, index as u32, start));
            start += def.duration;
        }
        let font = if timeline.texts.captions.is_empty() {
            None
        } else {
            let atlas = font::atlas().ok_or(SceneError::OutOfMemory)?;
            Some(tables.resource(&Arc::new(Value::Field(atlas))))
        };
        let mut wet: Vec<ResourceId> = scenes
            .iter()
            .flat_map(|s| s.world.wet_resources())
            .collect();
        wet.sort_unstable();
        wet.dedup();
        Ok(Intro {
            resources: tables.resources,
            materials: tables.materials,
            scenes,
            captions: timeline.texts.captions.clone(),
            bpm: timeline.bpm,
            music_start: timeline.music_start,
            duration: start,
            font,
            wet,
            active: None,
            snapshots: true,
        })
    }

    /// Every mesh, texture and cube map a frame may name, by [`ResourceId`].
    pub fn resources(&self) -> &[Shared] {
        &self.resources
    }

    /// The data of resource `id` now: for a texture a simulation writes into (listed in
    /// [`Frame::updates`]), as the last frame left it; otherwise as the program made it.
    pub fn resource(&self, id: ResourceId) -> Option<&Value> {
        if let Some(v) = self
            .active
            .and_then(|a| self.scenes.get(a))
            .and_then(|s| s.world.resource(id))
        {
            return Some(v);
        }
        self.resources.get(id.0 as usize).map(|v| &**v)
    }

    /// What scene `index` simulates: systems, particle slots, spring nodes and springs, boxes.
    pub fn sim_counts(&self, index: usize) -> Option<SimCounts> {
        self.scenes.get(index).map(|s| s.world.counts())
    }

    /// Whether simulation snapshots are kept for seeking (on by default). They make seeking
    /// backwards faster and never change a frame; turning them off drops those kept.
    pub fn set_snapshots(&mut self, keep: bool) {
        self.snapshots = keep;
        if !keep && let Some(a) = self.active {
            if let Some(s) = self.scenes.get_mut(a) {
                s.world.release();
            }
            self.active = None;
        }
    }

    /// Threads the simulation may step independent systems on (1 by default; with the `std`
    /// feature). Frames are the same bits at any count.
    pub fn set_threads(&mut self, threads: usize) {
        for s in &mut self.scenes {
            s.world.set_threads(threads);
        }
    }

    /// For scene `index`: the step its simulation state is at (if kept) and how many snapshots
    /// it holds.
    pub fn sim_status(&self, index: usize) -> Option<(Option<u64>, usize)> {
        self.scenes.get(index).map(|s| s.world.status())
    }

    /// Every material a frame may name, by [`MaterialId`].
    pub fn materials(&self) -> &[MaterialDesc] {
        &self.materials
    }

    /// The font atlas (a grey 2D field, [`font::atlas`]), if the program has captions.
    pub fn font(&self) -> Option<ResourceId> {
        self.font
    }

    /// Total length in seconds.
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Beats per minute, or 0.
    pub fn bpm(&self) -> f32 {
        self.bpm
    }

    /// Where music would start, seconds.
    pub fn music_start(&self) -> f32 {
        self.music_start
    }

    /// `(start, duration)` of each scene, in seconds from the start.
    pub fn scene_spans(&self) -> impl Iterator<Item = (f32, f32)> + '_ {
        self.scenes.iter().map(|s| (s.start, s.duration))
    }

    /// The number of scenes.
    pub fn scene_count(&self) -> usize {
        self.scenes.len()
    }

    /// The camera of scene `index`.
    pub fn camera(&self, index: usize) -> Option<&Camera> {
        self.scenes.get(index).map(|s| &s.camera)
    }

    /// What is on screen `t` seconds from the start.
    pub fn frame(&mut self, t: f32) -> Frame {
        let mut frame = Frame::default();
        self.frame_into(t, &mut frame);
        frame
    }

    /// What is on screen `t` seconds from the start, written into `frame` (its lists are cleared
    /// and refilled, so their memory is reused). The answer depends on `t` alone: never on which
    /// frames were asked for before.
    pub fn frame_into(&mut self, t: f32, frame: &mut Frame) {
        let t = if t > 0.0 { t } else { 0.0 };
        let (t, ended) = if t >= self.duration {
            (self.duration, true)
        } else {
            (t, false)
        };
        frame.time = t;
        frame.ended = ended;
        frame.beat = if self.bpm > 0.0 {
            (t - self.music_start).max(0.0) * self.bpm / 60.0
        } else {
            0.0
        };
        frame.objects.clear();
        frame.moving.clear();
        frame.vertices.clear();
        frame.batches.clear();
        frame.particles.clear();
        frame.updates.clear();
        frame.glyphs.clear();
        frame.capture = None;
        // The last scene with a length that has started (at the very end: the last one).
        let index = self
            .scenes
            .iter()
            .rposition(|s| s.duration > 0.0 && s.start <= t)
            .or(if self.scenes.is_empty() {
                None
            } else {
                Some(0)
            });
        let Some(index) = index else {
            frame.scene = None;
            frame.scene_time = 0.0;
            frame.fade = 1.0;
            self.captions_into(t, frame);
            self.unwritten_into(frame);
            return;
        };
        let s = &self.scenes[index];
        let local = (t - s.start).clamp(0.0, s.duration);
        frame.scene = Some(index as u32);
        frame.scene_time = local;
        let view = s.camera.at(local);
        let near = s.far / 4096.0;
        frame.camera = CameraDesc {
            view,
            view_matrix: view.view_matrix(),
            near,
            far: s.far,
        };
        frame.sky = s.sky;
        frame.background = s.fog.colour;
        frame.light = s.light;
        frame.fog = s.fog;
        frame.capture = s.capture;
        for o in &s.objects {
            frame.objects.push(DrawObject {
                mesh: o.mesh,
                material: o.material,
                model: math::mul(&o.parent, &o.placement.matrix(local)),
                phase: [
                    math::fract(o.speed[0] * local),
                    math::fract(o.speed[1] * local),
                ],
            });
        }
        frame.fade = fade(local, s.duration, s.fade_in, s.fade_out);
        // Only the scene on screen keeps its simulation state.
        if self.active != Some(index) {
            if let Some(previous) = self.active.and_then(|a| self.scenes.get_mut(a)) {
                previous.world.release();
            }
            self.active = Some(index);
        }
        let snapshots = self.snapshots;
        self.scenes[index].world.frame_into(local, snapshots, frame);
        self.captions_into(t, frame);
        self.unwritten_into(frame);
    }

    /// Lists the written textures the frame's scene has not listed, as the program made them.
    fn unwritten_into(&self, frame: &mut Frame) {
        for id in &self.wet {
            if !frame.updates.iter().any(|u| u.resource == *id) {
                frame.updates.push(TextureUpdate {
                    resource: *id,
                    version: 0,
                });
            }
        }
    }

    fn captions_into(&self, t: f32, frame: &mut Frame) {
        for c in &self.captions {
            if t < c.start || t >= c.start + c.duration {
                continue;
            }
            let alpha = 1.0 - fade(t - c.start, c.duration, c.fade, c.fade);
            let colour = [c.colour[0], c.colour[1], c.colour[2], c.colour[3] * alpha];
            font::layout(
                &c.glyphs,
                c.anchor,
                c.size,
                c.align,
                colour,
                &mut frame.glyphs,
            );
        }
    }
}

/// The opacity of a fade to black at `local` seconds into a span of `duration`: 1 at the start of
/// a fade-in and at the end of a fade-out, 0 between them.
fn fade(local: f32, duration: f32, fade_in: f32, fade_out: f32) -> f32 {
    let mut a = 0.0f32;
    if fade_in > 0.0 && local < fade_in {
        a = a.max(1.0 - local / fade_in);
    }
    if fade_out > 0.0 && local > duration - fade_out {
        a = a.max((local - (duration - fade_out)) / fade_out);
    }
    a.clamp(0.0, 1.0)
}

fn scene_rt(tables: &mut Tables, def: &SceneDef, index: u32, start: f32) -> SceneRt {
    let mut objects = Vec::new();
    let mut capture = None;
    let mut world = World::new(index, def.duration);
    let camera = def.camera().cloned().unwrap_or(Camera::Path(Vec::new()));
    if let Some(items) = def.objects.as_deref().and_then(Value::objects) {
        for item in &items.items {
            let p = match item {
                Item::Placed(p) => p,
                Item::Particles(s) => {
                    let e = &s.system;
                    let texture = e.texture.as_ref().map(|v| tables.resource(v));
                    let moisture = e
                        .moisture
                        .as_ref()
                        .map(|v| (tables.resource(v), Arc::clone(v)));
                    world.add_particles(Arc::clone(e), s.parent, texture, moisture);
                    continue;
                }
                Item::Elastic(s) => {
                    let e = &s.system;
                    let Some((material, _, _)) = tables.material(&e.material) else {
                        continue;
                    };
                    let topology = tables.resource(&e.mesh);
                    let leaves = e
                        .leaves
                        .as_ref()
                        .and_then(|l| l.texture.as_ref())
                        .map(|v| tables.resource(v));
                    world.add_elastic(Arc::clone(e), s.parent, topology, material, leaves);
                    continue;
                }
                Item::Boxes(s) => {
                    let b = &s.system;
                    let Some((material, speed, _)) = tables.material(&b.material) else {
                        continue;
                    };
                    let mesh = tables.resource(&b.mesh);
                    world.add_boxes(Arc::clone(b), s.parent, mesh, material, speed);
                    continue;
                }
            };
            if p.mesh.kind() != Kind::Mesh {
                continue;
            }
            let mesh = tables.resource(&p.mesh);
            let Some((material, speed, captures)) = tables.material(&p.material) else {
                continue;
            };
            if let (Some(height), None) = (captures, capture) {
                let model = math::mul(&p.parent, &p.placement.matrix(0.0));
                // Where the camera goes: the capture is made near it (see `capture_centre`).
                let eyes: Vec<Vec3> = match def.camera() {
                    Some(c) => (0..=CAPTURE_SAMPLES)
                        .map(|i| {
                            c.at(def.duration * i as f32 / CAPTURE_SAMPLES as f32)
                                .position
                        })
                        .collect(),
                    None => Vec::new(),
                };
                capture = Some(Capture {
                    key: index,
                    centre: capture_centre(p.mesh.mesh(), &model, height, &eyes),
                });
            }
            objects.push(ObjectRt {
                mesh,
                material,
                placement: p.placement,
                parent: p.parent,
                speed,
            });
        }
    }
    SceneRt {
        start,
        duration: def.duration,
        fade_in: def.fade_in,
        fade_out: def.fade_out,
        camera,
        sky: def.sky.as_ref().map(|v| tables.resource(v)),
        light: def.light,
        fog: def.fog,
        far: def.far,
        objects,
        capture,
        world,
    }
}

/// Camera positions sampled over a scene to place its capture: every 1/64 of its duration.
const CAPTURE_SAMPLES: u32 = 64;

/// Where water reflecting the scene captures it (S2 method 1): `height` above the top of the
/// water mesh's world bounding box, over the point of the water nearest the camera where the
/// camera comes closest to the water. `eyes` are the camera's positions over the scene; the one
/// nearest the box's top face (the first of equals) is taken, its x and z clamped into the box;
/// without a camera, the box's centre. Near the camera, because that is where the viewer sees
/// the reflection, largest where the camera is low over the water: the box's centre can be far
/// out at sea, or inside an island that the sea surrounds, and then every reflection is the
/// island's hills (or its inside). One point for the whole scene, because the capture is made
/// once per scene (the thesis's static reflection cube) and a frame must not depend on which
/// frames were drawn before it.
fn capture_centre(
    mesh: Option<&crate::field::Mesh>,
    model: &Mat4,
    height: f32,
    eyes: &[Vec3],
) -> [f32; 3] {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in mesh.map(|m| &m.positions[..]).unwrap_or(&[]) {
        let w = math::transform_point(model, *p);
        for a in 0..3 {
            lo[a] = lo[a].min(w[a]);
            hi[a] = hi[a].max(w[a]);
        }
    }
    if lo[0].is_nan() || lo[0] > hi[0] {
        let o = math::transform_point(model, [0.0; 3]);
        return [o[0], o[1] + height, o[2]];
    }
    // Squared distance from `e` to the box's top face.
    let apart = |e: &Vec3| {
        let dx = (lo[0] - e[0]).max(e[0] - hi[0]).max(0.0);
        let dz = (lo[2] - e[2]).max(e[2] - hi[2]).max(0.0);
        let dy = e[1] - hi[1];
        dx * dx + dy * dy + dz * dz
    };
    let mut nearest: Option<(f32, Vec3)> = None;
    for e in eyes.iter().filter(|e| e.iter().all(|v| v.is_finite())) {
        let d = apart(e);
        if nearest.is_none_or(|(best, _)| d < best) {
            nearest = Some((d, *e));
        }
    }
    let (x, z) = match nearest {
        Some((_, e)) => (e[0].clamp(lo[0], hi[0]), e[2].clamp(lo[2], hi[2])),
        None => (0.5 * (lo[0] + hi[0]), 0.5 * (lo[2] + hi[2])),
    };
    [x, hi[1] + height, z]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The capture is `height` above the water, over the water nearest the camera where the
    /// camera is nearest the water: right under it when that is over the water, at the water's
    /// edge when it is beyond it, at the box's centre without a camera.
    #[test]
    fn the_capture_is_over_the_water_nearest_the_camera() {
        let sea = crate::field::Mesh {
            positions: alloc::vec![
                [-10.0, 0.0, -10.0],
                [10.0, 0.0, -10.0],
                [10.0, 0.0, 10.0],
                [-10.0, 0.0, 10.0]
            ],
            normals: alloc::vec![[0.0, 1.0, 0.0]; 4],
            uvs: Vec::new(),
            indices: alloc::vec![0, 1, 2, 0, 2, 3],
        };
        // Raised by 1 and moved by +5 in x.
        let mut model = math::IDENTITY;
        model[13] = 1.0;
        model[12] = 5.0;
        let at = |eyes: &[Vec3]| capture_centre(Some(&sea), &model, 2.0, eyes);
        assert_eq!(at(&[[3.0, 7.0, 4.0]]), [3.0, 3.0, 4.0]);
        assert_eq!(at(&[[30.0, 7.0, -40.0]]), [15.0, 3.0, -10.0]);
        assert_eq!(at(&[]), [5.0, 3.0, 0.0]);
        assert_eq!(at(&[[f32::NAN, 0.0, 1.0]]), [5.0, 3.0, 0.0]);
        // A camera path: high over the water, then low beyond its edge, then low over it.
        let path = [
            [0.0, 30.0, 0.0],
            [40.0, 1.5, 0.0],
            [-2.0, 2.0, 6.0],
            [8.0, 2.0, 6.0],
        ];
        assert_eq!(at(&path), [-2.0, 3.0, 6.0]);
    }
}
