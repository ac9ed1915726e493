//! Stable 64-bit digests (FNV-1a) of values and frames: the same bits give the same digest on
//! every platform and run. Goldens, `grotto frame --json` and the determinism tests compare these
//! instead of whole values. Every `f32` is hashed by its bits, so `-0.0` and `0.0` differ, as they
//! would in a rendered frame.

use crate::field::{Mesh, Value};
use crate::scene::camera::{Camera, Key};
use crate::scene::font::GlyphQuad;
use crate::scene::frame::Frame;
use crate::scene::parts::{Item, Material, Surface};
use crate::scene::sim::{Boxes, Collider, Elastic, Emitter};

/// An FNV-1a hasher over bytes.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    pub fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }

    pub fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    pub fn f32(&mut self, v: f32) {
        self.u32(v.to_bits());
    }

    pub fn floats(&mut self, v: &[f32]) {
        self.u64(v.len() as u64);
        for x in v {
            self.f32(*x);
        }
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// The digest of a value: its kind and every bit of its content, following the values a scene
/// part keeps.
pub fn value(v: &Value) -> u64 {
    let mut h = Fnv::default();
    value_into(v, &mut h);
    h.finish()
}

fn mesh_into(m: &Mesh, h: &mut Fnv) {
    for list in [&m.positions, &m.normals] {
        h.u64(list.len() as u64);
        for p in list.iter() {
            p.iter().for_each(|x| h.f32(*x));
        }
    }
    h.u64(m.uvs.len() as u64);
    for uv in &m.uvs {
        uv.iter().for_each(|x| h.f32(*x));
    }
    h.u64(m.indices.len() as u64);
    for i in &m.indices {
        h.u32(*i);
    }
}

fn optional_into(v: &Option<crate::scene::Shared>, h: &mut Fnv) {
    match v {
        Some(v) => {
            h.bytes(&[1]);
            value_into(v, h);
        }
        None => h.bytes(&[0]),
    }
}

fn surface_into(s: &Surface, h: &mut Fnv) {
    optional_into(&s.albedo, h);
    optional_into(&s.normal, h);
    h.floats(&s.colour);
    h.floats(&[s.scale, s.bump, s.specular, s.sharpness]);
}

fn key_into(k: &Key, h: &mut Fnv) {
    h.f32(k.time);
    h.floats(&k.position);
    h.floats(&k.view);
    h.floats(&k.up);
    h.f32(k.fov);
}

fn value_into(v: &Value, h: &mut Fnv) {
    h.bytes(&[v.kind() as u8]);
    match v {
        Value::Field(f) | Value::Cube(f) => {
            let s = f.shape();
            h.bytes(&[s.dims, s.channels]);
            s.size.iter().for_each(|d| h.u32(*d));
            h.floats(f.data());
        }
        Value::Mesh(m) => mesh_into(m, h),
        Value::Material(m) => match m {
            Material::Triplanar(s) => {
                h.bytes(&[0]);
                surface_into(s, h);
            }
            Material::Cave(c) => {
                h.bytes(&[1]);
                for s in [&c.ceiling, &c.floor, &c.wall] {
                    surface_into(s, h);
                }
                optional_into(&c.layers, h);
                optional_into(&c.caustics, h);
                optional_into(&c.moisture, h);
                h.floats(&[
                    c.layers_strength,
                    c.layers_scale,
                    c.caustics_strength,
                    c.caustics_scale,
                    c.caustics_speed,
                    c.moisture_strength,
                    c.flat,
                ]);
            }
            Material::Terrain(t) => {
                h.bytes(&[2]);
                value_into(&t.altitude, h);
                value_into(&t.steep, h);
                h.floats(&[t.low, t.high, t.steep_from, t.steep_to]);
                match &t.detail {
                    Some(s) => {
                        h.bytes(&[1]);
                        surface_into(s, h);
                    }
                    None => h.bytes(&[0]),
                }
            }
            Material::Water(w) => {
                h.bytes(&[3]);
                optional_into(&w.ripples, h);
                optional_into(&w.reflection, h);
                h.floats(&w.colour);
                h.floats(&[
                    w.reflectivity,
                    w.ripple_scale,
                    w.ripple_speed,
                    w.ripple_strength,
                    w.capture_height,
                ]);
            }
        },
        Value::Object(o) => {
            h.u64(o.items.len() as u64);
            for item in &o.items {
                match item {
                    Item::Placed(p) => {
                        value_into(&p.mesh, h);
                        value_into(&p.material, h);
                        let pl = &p.placement;
                        h.floats(&pl.position);
                        h.floats(&pl.rotation);
                        h.floats(&[pl.scale, pl.spin]);
                    }
                    Item::Particles(s) => emitter_into(&s.system, h),
                    Item::Elastic(s) => elastic_into(&s.system, h),
                    Item::Boxes(s) => boxes_into(&s.system, h),
                }
                h.floats(item.parent());
            }
        }
        Value::Camera(c) => match c {
            Camera::Path(keys) => {
                h.bytes(&[0]);
                h.u64(keys.len() as u64);
                keys.iter().for_each(|k| key_into(k, h));
            }
            Camera::Orbit(o) => {
                h.bytes(&[1]);
                h.floats(&o.centre);
                h.floats(&[o.radius, o.height, o.speed, o.phase, o.fov]);
            }
            Camera::Dolly(d) => {
                h.bytes(&[2]);
                h.floats(&d.subject);
                h.floats(&[d.yaw, d.pitch, d.from, d.to, d.duration, d.width]);
                h.bytes(&[u8::from(d.smooth)]);
            }
        },
        Value::Text(t) => {
            h.u64(t.captions.len() as u64);
            for c in &t.captions {
                h.u64(c.glyphs.len() as u64);
                h.bytes(&c.glyphs);
                h.floats(&c.anchor);
                h.floats(&[c.size, c.start, c.duration, c.fade]);
                h.bytes(&[c.align as u8]);
                h.floats(&c.colour);
            }
        }
        Value::Scene(s) => {
            h.u64(s.scenes.len() as u64);
            for d in &s.scenes {
                optional_into(&d.objects, h);
                value_into(&d.camera, h);
                optional_into(&d.sky, h);
                h.floats(&[d.duration, d.fade_in, d.fade_out, d.far]);
                h.floats(&d.light.direction);
                h.floats(&d.light.colour);
                h.floats(&d.light.ambient);
                h.floats(&d.fog.colour);
                h.floats(&[d.fog.density, d.fog.falloff, d.fog.base]);
            }
        }
        Value::Timeline(t) => {
            value_into(&Value::Scene(t.scenes.clone()), h);
            value_into(&Value::Text(t.texts.clone()), h);
            h.floats(&[t.bpm, t.music_start]);
        }
    }
}

fn collider_into(c: &Option<Collider>, h: &mut Fnv) {
    match c {
        Some(c) => {
            h.bytes(&[1]);
            value_into(&c.volume, h);
            h.floats(&[c.threshold, c.bounce]);
        }
        None => h.bytes(&[0]),
    }
}

fn emitter_into(e: &Emitter, h: &mut Fnv) {
    h.bytes(&[16, e.respawn as u8, e.facing as u8, e.blend as u8]);
    h.u32(e.seed);
    h.u32(e.count);
    h.floats(&[e.rate, e.lifetime, e.lifetime_spread, e.start]);
    h.floats(&e.origin);
    h.floats(&e.extent);
    optional_into(&e.surface, h);
    h.floats(&e.velocity);
    h.floats(&[e.spread, e.gravity, e.drag, e.size[0], e.size[1], e.spin]);
    h.floats(&e.colour[0]);
    h.floats(&e.colour[1]);
    optional_into(&e.texture, h);
    collider_into(&e.collider, h);
    optional_into(&e.moisture, h);
    h.f32(e.wetting);
}

fn elastic_into(e: &Elastic, h: &mut Fnv) {
    h.bytes(&[17, e.integrator as u8]);
    h.u32(e.substeps);
    let n = &e.network;
    h.u64(n.rest.len() as u64);
    for (p, a) in n.rest.iter().zip(&n.anchored) {
        h.floats(p);
        h.bytes(&[u8::from(*a)]);
    }
    h.u64(n.springs.len() as u64);
    for s in &n.springs {
        h.u32(s.a);
        h.u32(s.b);
        h.floats(&[s.rest, s.k]);
    }
    h.floats(&[n.mass, n.gravity, n.damping]);
    value_into(&e.mesh, h);
    value_into(&e.material, h);
    collider_into(&e.collider, h);
    match &e.leaves {
        Some(l) => {
            h.bytes(&[1]);
            h.u64(l.nodes.len() as u64);
            l.nodes.iter().for_each(|n| h.u32(*n));
            optional_into(&l.texture, h);
            h.f32(l.size);
            h.floats(&l.colour);
            h.u32(l.seed);
        }
        None => h.bytes(&[0]),
    }
}

fn boxes_into(b: &Boxes, h: &mut Fnv) {
    h.bytes(&[18]);
    h.u64(b.rest.len() as u64);
    for (p, yaw) in &b.rest {
        h.floats(p);
        h.f32(*yaw);
    }
    h.floats(&[b.size, b.explode_at, b.strength, b.up, b.spin, b.gravity]);
    h.floats(&b.centre);
    h.u32(b.seed);
    value_into(&b.mesh, h);
    value_into(&b.material, h);
    collider_into(&b.collider, h);
}

fn glyph_into(g: &GlyphQuad, h: &mut Fnv) {
    h.floats(&g.anchor);
    h.floats(&g.min);
    h.floats(&g.max);
    h.floats(&g.uv_min);
    h.floats(&g.uv_max);
    h.floats(&g.colour);
}

/// The digest of a frame description: every field, every object, every glyph.
pub fn frame(f: &Frame) -> u64 {
    let mut h = Fnv::default();
    h.floats(&[f.time, f.beat, f.scene_time, f.fade]);
    h.u32(f.scene.map_or(u32::MAX, |s| s));
    h.bytes(&[u8::from(f.ended)]);
    let c = &f.camera;
    h.floats(&c.view.position);
    h.floats(&c.view.forward);
    h.floats(&c.view.up);
    h.floats(&[c.view.fov_y, c.near, c.far]);
    h.floats(&c.view_matrix);
    h.u32(f.sky.map_or(u32::MAX, |s| s.0));
    h.floats(&f.background);
    h.floats(&f.light.direction);
    h.floats(&f.light.colour);
    h.floats(&f.light.ambient);
    h.floats(&f.fog.colour);
    h.floats(&[f.fog.density, f.fog.falloff, f.fog.base]);
    match f.capture {
        Some(c) => {
            h.u32(c.key);
            h.floats(&c.centre);
        }
        None => h.u32(u32::MAX),
    }
    h.u64(f.objects.len() as u64);
    for o in &f.objects {
        h.u32(o.mesh.0);
        h.u32(o.material.0);
        h.floats(&o.model);
        h.floats(&o.phase);
    }
    h.u64(f.moving.len() as u64);
    for m in &f.moving {
        h.u32(m.topology.0);
        h.u32(m.material.0);
        h.u32(m.first);
        h.u32(m.count);
    }
    h.u64(f.vertices.len() as u64);
    for v in &f.vertices {
        h.floats(&v.position);
        h.floats(&v.normal);
        h.floats(&v.uv);
    }
    h.u64(f.batches.len() as u64);
    for b in &f.batches {
        h.u32(b.texture.map_or(u32::MAX, |t| t.0));
        h.bytes(&[b.facing as u8, b.blend as u8]);
        h.u32(b.first);
        h.u32(b.count);
    }
    h.u64(f.particles.len() as u64);
    for p in &f.particles {
        h.floats(&p.position);
        h.floats(&[p.size, p.angle]);
        h.floats(&p.colour);
        h.floats(&p.normal);
    }
    h.u64(f.updates.len() as u64);
    for u in &f.updates {
        h.u32(u.resource.0);
        h.u64(u.version);
    }
    h.u64(f.glyphs.len() as u64);
    f.glyphs.iter().for_each(|g| glyph_into(g, &mut h));
    h.finish()
}
