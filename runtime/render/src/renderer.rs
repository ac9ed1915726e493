//! [`Renderer`]: draws a [`Frame`] into a target.
//!
//! A draw has two phases. **Planning** walks the frame and writes everything that changes per
//! frame into CPU staging vectors — one view uniform per view (the six faces of a capture and the
//! main view each have their own slot), one draw uniform per mesh, particle batch and wireframe,
//! particle and glyph instances, moving vertices — and a list of draw commands that name offsets
//! into them. Then each staging vector goes to its grow-only buffer in one `write_buffer`.
//! **Recording** replays the commands into render passes. Nothing in either phase allocates once
//! the vectors have grown to the largest frame: the lists are cleared, not dropped.
//!
//! The main pass, in order: the depth pre-pass of every opaque mesh (S10), their shading with
//! depth writes off (each pixel shaded once), the sky where nothing was drawn (S2), water blended
//! over it (S6), alpha particle batches far to near then additive ones (S3), overlay lines,
//! caption glyphs (S8), the fade (S9), overlay quads. Before it, when the frame's scene reflects
//! a capture that has not been made yet, six passes render the scene's static objects and sky into
//! a cube map around [`Frame::capture`] (S2 method 1); it is kept per capture key.
//!
//! One renderer draws one view per queue submission: the per-frame buffers are written with
//! `write_buffer`, which lands at submit, so a second draw before the submit would overwrite the
//! first one's uniforms. The editor gives every viewport its own renderer.

use std::collections::BTreeMap;

use glam::{Mat3, Mat4, Vec3};
use grotto_runtime::scene::font::GlyphQuad;
use grotto_runtime::scene::math;
use grotto_runtime::scene::{Blend, Facing, Frame, Reflection, ResourceId};

use crate::content::Content;
use crate::mesh::MeshError;
use crate::overlay::{Overlay, ScreenQuad};
use crate::pipelines::{DEPTH_FORMAT, MaterialKind, Pass, PipelineKey, Pipelines};
use crate::store::{Stats, Store, single};
use crate::target::TargetViews;
use crate::texture::{self, Usage};
use crate::uniforms::{
    DrawUniform, GrowBuffer, MeshVertex, ParticleInstance, QuadInstance, UNIFORM_ALIGN,
    ViewUniform, slot_size,
};

/// Side of a capture's cube faces, in pixels.
pub const CAPTURE_SIZE: u32 = 256;
/// The capture's colour format: linear and with headroom for a bright sky.
const CAPTURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// Which mesh a draw uses.
#[derive(Clone, Copy, Debug)]
enum MeshRef {
    Static(ResourceId),
    /// A moving mesh: `topology`'s indices over vertices at this byte offset of the moving
    /// vertex buffer.
    Moving {
        topology: ResourceId,
        offset: u64,
    },
}

/// What a water surface reflects this frame.
#[derive(Clone, Copy, Debug)]
enum Env {
    Sky(Option<ResourceId>),
    Cube(ResourceId),
    Capture(u32),
}

#[derive(Clone, Copy, Debug)]
struct Item {
    mesh: MeshRef,
    material: u32,
    kind: MaterialKind,
    draw: u32,
    env: Env,
}

#[derive(Clone, Copy, Debug)]
struct ParticleCmd {
    additive: bool,
    sprite: Option<ResourceId>,
    draw: u32,
    first: u32,
    count: u32,
}

#[derive(Clone, Copy, Debug)]
struct EdgeCmd {
    mesh: ResourceId,
    draw: u32,
}

/// One frame's commands, with offsets into the staging buffers.
#[derive(Debug, Default)]
struct Plan {
    /// The capture to render first: its key and the view offsets of its six faces.
    capture: Option<(u32, [u32; 6], Option<ResourceId>)>,
    capture_items: Vec<Item>,
    view: u32,
    sky: Option<ResourceId>,
    items: Vec<Item>,
    particles: Vec<ParticleCmd>,
    edges: Vec<EdgeCmd>,
    lines: (u32, u32),
    /// Caption glyphs (the program's font) and overlay quads (the built-in one): instance ranges.
    captions: (u32, u32),
    overlay_quads: (u32, u32),
    fade: bool,
}

impl Plan {
    fn clear(&mut self) {
        self.capture = None;
        self.capture_items.clear();
        self.items.clear();
        self.particles.clear();
        self.edges.clear();
        self.lines = (0, 0);
        self.captions = (0, 0);
        self.overlay_quads = (0, 0);
        self.fade = false;
    }
}

/// A captured cube map.
#[derive(Debug)]
struct CaptureCube {
    faces: Vec<wgpu::TextureView>,
    group: wgpu::BindGroup,
}

/// The scene renderer (see the module doc).
#[derive(Debug)]
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipelines: Pipelines,
    store: Store,
    repeat: wgpu::Sampler,
    clamp: wgpu::Sampler,
    views: GrowBuffer,
    draws: GrowBuffer,
    particles: GrowBuffer,
    quads: GrowBuffer,
    lines: GrowBuffer,
    moving: GrowBuffer,
    view_group: wgpu::BindGroup,
    draw_group: wgpu::BindGroup,
    /// The built-in font atlas (overlay text; captions without a font of the program's).
    font_group: wgpu::BindGroup,
    captures: BTreeMap<u32, CaptureCube>,
    capture_depth: Option<wgpu::TextureView>,
    capture_frame: Frame,
    plan: Plan,
    /// Scratch: (depth, index) of an alpha batch's particles.
    order: Vec<(f32, u32)>,
    vertices: Vec<MeshVertex>,
}

fn sampler(device: &wgpu::Device, mode: wgpu::AddressMode) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("grotto sampler"),
        address_mode_u: mode,
        address_mode_v: mode,
        address_mode_w: mode,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

fn view_group(
    device: &wgpu::Device,
    pipelines: &Pipelines,
    views: &GrowBuffer,
    repeat: &wgpu::Sampler,
    clamp: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("grotto view"),
        layout: &pipelines.layouts.view,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: views.buffer(),
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<ViewUniform>() as u64),
                }),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(repeat),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(clamp),
            },
        ],
    })
}

fn draw_group(device: &wgpu::Device, pipelines: &Pipelines, draws: &GrowBuffer) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("grotto draw"),
        layout: &pipelines.layouts.draw,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: draws.buffer(),
                offset: 0,
                size: wgpu::BufferSize::new(size_of::<DrawUniform>() as u64),
            }),
        }],
    })
}

/// Object → world and its normal matrix.
fn draw_uniform(model: &math::Mat4) -> DrawUniform {
    let m = Mat4::from_cols_array(model);
    let n = Mat3::from_mat4(m).inverse().transpose();
    let n = if n.is_finite() { n } else { Mat3::from_mat4(m) };
    DrawUniform {
        model: *model,
        normal: Mat4::from_mat3(n).to_cols_array(),
        phase: [0.0; 4],
        params: [0.0; 4],
    }
}

/// The view and projection of each capture face: 90° looking along the face's axis with the up
/// vector the cube-map table gives, mirrored left to right, so that pixel `(x, y)` of face `f`
/// shows the direction the runtime's `cube_direction(f, (x + ½)/n, (y + ½)/n)` names.
pub fn capture_face(face: usize, centre: [f32; 3], near: f32, far: f32) -> (Mat4, Mat4) {
    const AXES: [([f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
    ];
    let (forward, up) = AXES[face.min(5)];
    let view = Mat4::from_cols_array(&math::look_to(centre, forward, up));
    let proj = Mat4::from_cols_array(&math::perspective(
        std::f32::consts::FRAC_PI_2,
        1.0,
        near,
        far,
    ));
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    (view, mirror * proj)
}

impl Renderer {
    /// A renderer drawing with `device` (it never creates one: see [`crate::setup`]).
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let pipelines = Pipelines::new(device);
        let store = Store::new(device, queue, &pipelines.layouts);
        let repeat = sampler(device, wgpu::AddressMode::Repeat);
        let clamp = sampler(device, wgpu::AddressMode::ClampToEdge);
        let uniform = wgpu::BufferUsages::UNIFORM;
        let vertex = wgpu::BufferUsages::VERTEX;
        let views = GrowBuffer::new(device, "grotto views", uniform);
        let draws = GrowBuffer::new(device, "grotto draws", uniform);
        let view_group = view_group(device, &pipelines, &views, &repeat, &clamp);
        let draw_group = draw_group(device, &pipelines, &draws);
        let font_group = match grotto_runtime::scene::font::atlas() {
            Some(atlas) => {
                let (gpu, _) =
                    texture::upload(device, queue, &atlas, Usage::Coverage, "grotto font");
                single(device, &pipelines.layouts.texture, &gpu.view, "grotto font")
            }
            None => single(
                device,
                &pipelines.layouts.texture,
                &store.dummies.white.view,
                "grotto font",
            ),
        };
        Renderer {
            device: device.clone(),
            queue: queue.clone(),
            pipelines,
            store,
            repeat,
            clamp,
            views,
            draws,
            particles: GrowBuffer::new(device, "grotto particles", vertex),
            quads: GrowBuffer::new(device, "grotto quads", vertex),
            lines: GrowBuffer::new(device, "grotto lines", vertex),
            moving: GrowBuffer::new(device, "grotto moving", vertex),
            view_group,
            draw_group,
            font_group,
            captures: BTreeMap::new(),
            capture_depth: None,
            capture_frame: Frame::default(),
            plan: Plan::default(),
            order: Vec::new(),
            vertices: Vec::new(),
        }
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Counters of the work done so far.
    pub fn stats(&self) -> Stats {
        let mut s = self.store.stats;
        s.pipelines = self.pipelines.created;
        s.buffer_creations = [
            &self.views,
            &self.draws,
            &self.particles,
            &self.quads,
            &self.lines,
            &self.moving,
        ]
        .iter()
        .map(|b| b.creations)
        .sum();
        s
    }

    /// Messages about content drawn in a degraded way (a texture shrunk to the GPU's limits, a
    /// broken mesh left out), each once.
    pub fn take_warnings(&mut self) -> Vec<String> {
        self.store.take_warnings()
    }

    /// Uploads what `content` has that the GPU does not (done by every draw as well; call it
    /// ahead to upload at a moment of your choosing, e.g. before the first frame).
    pub fn sync(&mut self, content: &dyn Content) {
        if self
            .store
            .sync(&self.device, &self.queue, &self.pipelines.layouts, content)
        {
            self.captures.clear();
        }
    }

    /// Why mesh resource `id` is not drawn, if it is not.
    pub fn mesh_error(&self, id: ResourceId) -> Option<&MeshError> {
        self.store.mesh_error(id)
    }

    /// The bounds of mesh resource `id` as uploaded.
    pub fn mesh_bounds(&self, id: ResourceId) -> Option<crate::mesh::Bounds> {
        self.store.mesh(id)?.bounds
    }

    /// Builds mesh `id`'s wireframe edges now rather than on its first wireframe draw.
    pub fn prepare_wireframe(&mut self, id: ResourceId) {
        self.store.ensure_edges(&self.device, id);
    }

    /// Draws `frame` of `content` (and `overlay` over it) into `target`, recording on `encoder`.
    pub fn draw(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &TargetViews<'_>,
        content: &mut dyn Content,
        frame: &Frame,
        overlay: Option<&Overlay>,
    ) {
        let (device, queue) = (self.device.clone(), self.queue.clone());
        if self.store.apply_updates(
            &device,
            &queue,
            &self.pipelines.layouts,
            &*content,
            &frame.updates,
        ) {
            self.captures.clear();
        }
        self.sync(&*content);
        self.plan(target, content, frame, overlay);
        self.upload();
        self.record(encoder, target);
        self.store.stats.frames += 1;
    }

    /// A view uniform for `view`/`proj` seen from `eye`, with the frame's light and fog.
    fn push_view(
        &mut self,
        frame: &Frame,
        view: Mat4,
        proj: Mat4,
        eye: [f32; 3],
        mirrored: bool,
        size: [u32; 2],
    ) -> u32 {
        let view_proj = proj * view;
        let l = &frame.light;
        let f = &frame.fog;
        let u = ViewUniform {
            view_proj: view_proj.to_cols_array(),
            inv_view_proj: view_proj.inverse().to_cols_array(),
            view: view.to_cols_array(),
            camera: [eye[0], eye[1], eye[2], if mirrored { -1.0 } else { 1.0 }],
            sun_dir: [l.direction[0], l.direction[1], l.direction[2], 0.0],
            sun_colour: [l.colour[0], l.colour[1], l.colour[2], 1.0],
            ambient: [l.ambient[0], l.ambient[1], l.ambient[2], 1.0],
            fog_colour: [f.colour[0], f.colour[1], f.colour[2], f.density.max(0.0)],
            fog: [f.falloff, f.base, frame.camera.far, 0.0],
            background: [
                frame.background[0],
                frame.background[1],
                frame.background[2],
                if frame.sky.is_some() { 1.0 } else { 0.0 },
            ],
            screen: [
                size[0] as f32,
                size[1] as f32,
                frame.fade.clamp(0.0, 1.0),
                0.0,
            ],
        };
        self.views.push(&u, slot_size::<ViewUniform>())
    }

    fn push_draw(&mut self, u: &DrawUniform) -> u32 {
        self.draws.push(u, slot_size::<DrawUniform>())
    }

    /// The items of `frame`'s objects (without water when `capture`) and moving meshes.
    fn plan_items(&mut self, frame: &Frame, capture: bool) {
        for o in &frame.objects {
            let Some(material) = self.store.material(o.material.0) else {
                continue;
            };
            let kind = material.kind;
            if (capture && kind == MaterialKind::Water) || self.store.mesh(o.mesh).is_none() {
                continue;
            }
            let env = match material.reflection {
                Some(Reflection::Cube(id)) => Env::Cube(id),
                Some(Reflection::Capture) => match frame.capture {
                    Some(c) => Env::Capture(c.key),
                    None => Env::Sky(frame.sky),
                },
                _ => Env::Sky(frame.sky),
            };
            let has_env = match env {
                Env::Cube(id) | Env::Sky(Some(id)) => {
                    self.store.cached_group(id, Usage::Cube).is_some()
                }
                Env::Capture(key) => self.captures.contains_key(&key),
                Env::Sky(None) => false,
            };
            let mut u = draw_uniform(&o.model);
            u.phase = [o.phase[0], o.phase[1], 0.0, 0.0];
            // Water without a cube map to reflect reflects the background colour.
            u.params = [if has_env { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0];
            let draw = self.push_draw(&u);
            let item = Item {
                mesh: MeshRef::Static(o.mesh),
                material: o.material.0,
                kind,
                draw,
                env,
            };
            if capture {
                self.plan.capture_items.push(item);
            } else {
                self.plan.items.push(item);
            }
        }
        if capture {
            return;
        }
        // Moving meshes: their vertices this frame, in world space, over the topology's indices.
        for m in &frame.moving {
            let Some(material) = self.store.material(m.material.0) else {
                continue;
            };
            let kind = material.kind;
            let Some(gpu) = self.store.mesh(m.topology) else {
                continue;
            };
            let (first, count) = (m.first as usize, m.count as usize);
            let Some(vertices) = frame.vertices.get(first..first.saturating_add(count)) else {
                continue;
            };
            if count != gpu.vertex_count as usize || count == 0 {
                continue;
            }
            self.vertices.clear();
            self.vertices.extend(vertices.iter().map(|v| {
                let (p, n) = (v.position, v.normal);
                [p[0], p[1], p[2], n[0], n[1], n[2]]
            }));
            let offset = u64::from(self.moving.extend(&self.vertices));
            let draw = self.push_draw(&draw_uniform(&math::IDENTITY));
            self.plan.items.push(Item {
                mesh: MeshRef::Moving {
                    topology: m.topology,
                    offset,
                },
                material: m.material.0,
                kind,
                draw,
                env: Env::Sky(frame.sky),
            });
        }
    }

    fn plan_particles(&mut self, frame: &Frame) {
        let eye = Vec3::from(frame.camera.view.position);
        let forward = Vec3::from(frame.camera.view.forward);
        // Alpha batches first (each far to near), then additive ones.
        for additive in [false, true] {
            for b in &frame.batches {
                if (b.blend == Blend::Additive) != additive {
                    continue;
                }
                let (first, count) = (b.first as usize, b.count as usize);
                let Some(particles) = frame.particles.get(first..first.saturating_add(count))
                else {
                    continue;
                };
                if particles.is_empty() {
                    continue;
                }
                let sprite = b.texture.filter(|id| {
                    self.store
                        .group(
                            &self.device,
                            &self.queue,
                            &self.pipelines.layouts,
                            *id,
                            Usage::Sprite,
                        )
                        .is_some()
                });
                self.order.clear();
                self.order.extend(
                    particles
                        .iter()
                        .enumerate()
                        .map(|(i, p)| (forward.dot(Vec3::from(p.position) - eye), i as u32)),
                );
                if !additive {
                    // Far to near; equal depths by index, so the order is total and stable.
                    self.order
                        .sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
                }
                let start = (self.particles.staging.len() / size_of::<ParticleInstance>()) as u32;
                for &(_, i) in &self.order {
                    let p = &particles[i as usize];
                    self.particles.extend(&[ParticleInstance {
                        position: p.position,
                        size: p.size,
                        colour: p.colour,
                        normal: p.normal,
                        angle: p.angle,
                    }]);
                }
                let mut u = draw_uniform(&math::IDENTITY);
                u.params = [
                    if b.facing == Facing::Fixed { 1.0 } else { 0.0 },
                    if sprite.is_some() { 1.0 } else { 0.0 },
                    0.0,
                    0.0,
                ];
                let draw = self.push_draw(&u);
                self.plan.particles.push(ParticleCmd {
                    additive,
                    sprite,
                    draw,
                    first: start,
                    count: particles.len() as u32,
                });
            }
        }
    }

    fn push_quad(&mut self, g: &GlyphQuad, solid: bool) {
        self.quads.extend(&[QuadInstance {
            anchor: g.anchor,
            min: g.min,
            max: g.max,
            uv_min: g.uv_min,
            uv_max: g.uv_max,
            colour: g.colour,
            solid: [if solid { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        }]);
    }

    fn quad_count(&self) -> u32 {
        (self.quads.staging.len() / size_of::<QuadInstance>()) as u32
    }

    fn plan(
        &mut self,
        target: &TargetViews<'_>,
        content: &mut dyn Content,
        frame: &Frame,
        overlay: Option<&Overlay>,
    ) {
        self.plan.clear();
        for b in [
            &mut self.views,
            &mut self.draws,
            &mut self.particles,
            &mut self.quads,
            &mut self.lines,
            &mut self.moving,
        ] {
            b.staging.clear();
        }
        let size = [target.size[0].max(1), target.size[1].max(1)];
        let near = frame.camera.near;
        let far = frame.camera.far;

        // The capture, once per key, from the frame the content says it shows.
        if let Some(c) = frame.capture
            && !self.captures.contains_key(&c.key)
        {
            let mut source = std::mem::take(&mut self.capture_frame);
            let from_content = content.capture_frame(c.key, &mut source);
            let src = if from_content { &source } else { frame };
            let mut faces = [0u32; 6];
            for (face, slot) in faces.iter_mut().enumerate() {
                let (view, proj) = capture_face(face, c.centre, near, far);
                *slot = self.push_view(src, view, proj, c.centre, true, [CAPTURE_SIZE; 2]);
            }
            self.plan_items(src, true);
            self.plan.capture = Some((c.key, faces, src.sky));
            self.capture_frame = source;
            self.make_capture(c.key);
        }

        // The main view.
        let aspect = size[0] as f32 / size[1] as f32;
        let view = Mat4::from_cols_array(&frame.camera.view_matrix);
        let proj = Mat4::from_cols_array(&frame.camera.projection(aspect));
        self.plan.view = self.push_view(frame, view, proj, frame.camera.view.position, false, size);
        self.plan.sky = frame.sky;
        self.plan_items(frame, false);
        self.plan_particles(frame);

        if let Some(o) = overlay {
            let first =
                (self.lines.staging.len() / size_of::<crate::uniforms::LineVertex>()) as u32;
            self.lines.extend(&o.lines);
            self.plan.lines = (first, o.lines.len() as u32);
            for w in &o.wireframes {
                if self.store.mesh(w.mesh).is_none() {
                    continue;
                }
                self.store.ensure_edges(&self.device, w.mesh);
                let mut u = draw_uniform(&w.model);
                u.params = [w.colour[0], w.colour[1], w.colour[2], 1.0];
                let draw = self.push_draw(&u);
                self.plan.edges.push(EdgeCmd { mesh: w.mesh, draw });
            }
        }
        let first = self.quad_count();
        for g in &frame.glyphs {
            self.push_quad(g, false);
        }
        self.plan.captions = (first, self.quad_count() - first);
        if let Some(font) = content.font() {
            let layouts = &self.pipelines.layouts;
            let _ = self
                .store
                .group(&self.device, &self.queue, layouts, font, Usage::Coverage);
        }
        self.plan.fade = frame.fade > 0.0;
        if let Some(o) = overlay {
            let first = self.quad_count();
            for q in &o.quads {
                match q {
                    ScreenQuad::Glyph(g) => self.push_quad(g, false),
                    ScreenQuad::Rect { min, max, colour } => {
                        // Corners are `anchor·(w, h) + offset·h`: the far corner as an offset.
                        let g = GlyphQuad {
                            anchor: *min,
                            min: [0.0; 2],
                            max: [(max[0] - min[0]) * aspect, max[1] - min[1]],
                            uv_min: [0.0; 2],
                            uv_max: [0.0; 2],
                            colour: *colour,
                        };
                        self.push_quad(&g, true);
                    }
                }
            }
            self.plan.overlay_quads = (first, self.quad_count() - first);
        }
    }

    /// The cube map (and its face views) for capture `key`.
    fn make_capture(&mut self, key: u32) {
        let device = &self.device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("grotto capture"),
            size: wgpu::Extent3d {
                width: CAPTURE_SIZE,
                height: CAPTURE_SIZE,
                depth_or_array_layers: 6,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: CAPTURE_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let faces = (0..6)
            .map(|f| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: f,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let cube = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let group = single(
            device,
            &self.pipelines.layouts.cube,
            &cube,
            "grotto capture",
        );
        if self.capture_depth.is_none() {
            let depth = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("grotto capture depth"),
                size: wgpu::Extent3d {
                    width: CAPTURE_SIZE,
                    height: CAPTURE_SIZE,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            self.capture_depth = Some(depth.create_view(&Default::default()));
        }
        self.captures.insert(key, CaptureCube { faces, group });
        self.store.stats.captures += 1;
    }

    /// Writes every staging vector to its buffer, rebuilding the bind groups of a buffer that
    /// had to grow. A frame larger than a buffer may be is drawn without what does not fit.
    fn upload(&mut self) {
        let (device, queue) = (&self.device, &self.queue);
        let grew_views = self.views.upload(device, queue).unwrap_or(false);
        let grew_draws = self.draws.upload(device, queue).unwrap_or(false);
        for b in [
            &mut self.particles,
            &mut self.quads,
            &mut self.lines,
            &mut self.moving,
        ] {
            if b.upload(device, queue).is_err() {
                b.staging.clear();
            }
        }
        if grew_views {
            self.view_group = view_group(
                device,
                &self.pipelines,
                &self.views,
                &self.repeat,
                &self.clamp,
            );
        }
        if grew_draws {
            self.draw_group = draw_group(device, &self.pipelines, &self.draws);
        }
    }

    fn record(&mut self, encoder: &mut wgpu::CommandEncoder, target: &TargetViews<'_>) {
        if let Some((key, faces, sky)) = self.plan.capture {
            for (face, view_offset) in faces.iter().enumerate() {
                let (Some(cube), Some(depth)) = (self.captures.get(&key), &self.capture_depth)
                else {
                    break;
                };
                let mut pass = begin(encoder, &cube.faces[face], None, depth, "grotto capture");
                let scene = SceneDraw {
                    format: CAPTURE_FORMAT,
                    samples: 1,
                    view: *view_offset,
                    sky,
                    capture: true,
                };
                self.record_scene(&mut pass, &scene);
            }
        }
        let mut pass = begin(
            encoder,
            target.colour,
            target.resolve,
            target.depth,
            "grotto frame",
        );
        let scene = SceneDraw {
            format: target.format,
            samples: target.samples.max(1),
            view: self.plan.view,
            sky: self.plan.sky,
            capture: false,
        };
        self.record_scene(&mut pass, &scene);
        self.record_over(&mut pass, &scene);
    }

    fn key(scene: &SceneDraw, pass: Pass) -> PipelineKey {
        PipelineKey {
            pass,
            format: scene.format,
            samples: scene.samples,
        }
    }

    /// Opaque meshes (depth pre-pass, then shading), the sky, and (not in a capture) water.
    fn record_scene(&mut self, pass: &mut wgpu::RenderPass<'_>, scene: &SceneDraw) {
        let items = if scene.capture {
            &self.plan.capture_items
        } else {
            &self.plan.items
        };
        pass.set_bind_group(0, &self.view_group, &[scene.view]);
        // Depth pre-pass.
        pass.set_pipeline(
            self.pipelines
                .get(&self.device, Self::key(scene, Pass::Depth)),
        );
        for item in items.iter().filter(|i| i.kind != MaterialKind::Water) {
            self.bind_mesh(pass, item);
        }
        // Shading, each material's pipeline once per run of equal kinds.
        for item in items.iter().filter(|i| i.kind != MaterialKind::Water) {
            let Some(material) = self.store.material(item.material) else {
                continue;
            };
            let key = Self::key(scene, Pass::Material(item.kind));
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(2, &material.group, &[]);
            self.bind_mesh(pass, item);
        }
        // The sky where nothing was drawn.
        pass.set_pipeline(
            self.pipelines
                .get(&self.device, Self::key(scene, Pass::Sky)),
        );
        let sky = scene
            .sky
            .and_then(|id| self.store.cached_group(id, Usage::Cube))
            .unwrap_or(&self.store.dummies.cube_group);
        pass.set_bind_group(1, sky, &[]);
        pass.draw(0..3, 0..1);
        if scene.capture {
            return;
        }
        // Water over it.
        for item in items.iter().filter(|i| i.kind == MaterialKind::Water) {
            let Some(material) = self.store.material(item.material) else {
                continue;
            };
            let env = match item.env {
                Env::Cube(id) => self.store.cached_group(id, Usage::Cube),
                Env::Capture(key) => self.captures.get(&key).map(|c| &c.group),
                Env::Sky(sky) => sky.and_then(|id| self.store.cached_group(id, Usage::Cube)),
            };
            let key = Self::key(scene, Pass::Material(MaterialKind::Water));
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(2, &material.group, &[]);
            pass.set_bind_group(3, env.unwrap_or(&self.store.dummies.cube_group), &[]);
            self.bind_mesh(pass, item);
        }
    }

    /// Binds `item`'s draw slot and mesh buffers and draws it.
    fn bind_mesh(&self, pass: &mut wgpu::RenderPass<'_>, item: &Item) {
        let (topology, vertices) = match item.mesh {
            MeshRef::Static(id) => match self.store.mesh(id) {
                Some(m) => (m, m.vertices.slice(..)),
                None => return,
            },
            MeshRef::Moving { topology, offset } => match self.store.mesh(topology) {
                Some(m) => (m, self.moving.buffer().slice(offset..)),
                None => return,
            },
        };
        if topology.index_count == 0 {
            return;
        }
        pass.set_bind_group(1, &self.draw_group, &[item.draw]);
        pass.set_vertex_buffer(0, vertices);
        pass.set_index_buffer(topology.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..topology.index_count, 0, 0..1);
    }

    /// Particles, overlay lines, captions, the fade and overlay quads.
    fn record_over(&mut self, pass: &mut wgpu::RenderPass<'_>, scene: &SceneDraw) {
        let stride = size_of::<ParticleInstance>() as u64;
        for cmd in &self.plan.particles {
            let key = Self::key(
                scene,
                Pass::Particles {
                    additive: cmd.additive,
                },
            );
            pass.set_pipeline(self.pipelines.get(&self.device, key));
            pass.set_bind_group(1, &self.draw_group, &[cmd.draw]);
            let sprite = cmd
                .sprite
                .and_then(|id| self.store.cached_group(id, Usage::Sprite))
                .unwrap_or(&self.store.dummies.white_group);
            pass.set_bind_group(2, sprite, &[]);
            pass.set_vertex_buffer(
                0,
                self.particles
                    .buffer()
                    .slice(u64::from(cmd.first) * stride..),
            );
            pass.draw(0..6, 0..cmd.count);
        }
        if !self.plan.edges.is_empty() {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Edges)),
            );
            for e in &self.plan.edges {
                let Some(mesh) = self.store.mesh(e.mesh) else {
                    continue;
                };
                let Some((edges, count)) = &mesh.edges else {
                    continue;
                };
                if *count == 0 {
                    continue;
                }
                pass.set_bind_group(1, &self.draw_group, &[e.draw]);
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_index_buffer(edges.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..*count, 0, 0..1);
            }
        }
        let (first, count) = self.plan.lines;
        if count >= 2 {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Lines)),
            );
            pass.set_bind_group(1, &self.draw_group, &[0]);
            pass.set_vertex_buffer(0, self.lines.buffer().slice(..));
            pass.draw(first..first + count / 2 * 2, 0..1);
        }
        let caption_font = self
            .store
            .font()
            .and_then(|id| self.store.cached_group(id, Usage::Coverage))
            .unwrap_or(&self.font_group);
        let quad_size = size_of::<QuadInstance>() as u64;
        let (first, count) = self.plan.captions;
        if count > 0 {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Quads)),
            );
            pass.set_bind_group(1, caption_font, &[]);
            pass.set_vertex_buffer(0, self.quads.buffer().slice(u64::from(first) * quad_size..));
            pass.draw(0..6, 0..count);
        }
        if self.plan.fade {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Fade)),
            );
            pass.draw(0..3, 0..1);
        }
        let (first, count) = self.plan.overlay_quads;
        if count > 0 {
            pass.set_pipeline(
                self.pipelines
                    .get(&self.device, Self::key(scene, Pass::Quads)),
            );
            pass.set_bind_group(1, &self.font_group, &[]);
            pass.set_vertex_buffer(0, self.quads.buffer().slice(u64::from(first) * quad_size..));
            pass.draw(0..6, 0..count);
        }
    }
}

/// What a scene pass draws into.
struct SceneDraw {
    format: wgpu::TextureFormat,
    samples: u32,
    view: u32,
    sky: Option<ResourceId>,
    capture: bool,
}

fn begin<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    colour: &wgpu::TextureView,
    resolve: Option<&wgpu::TextureView>,
    depth: &wgpu::TextureView,
    label: &str,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: colour,
            resolve_target: resolve,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                // A multisampled buffer is only needed until it is resolved.
                store: if resolve.is_some() {
                    wgpu::StoreOp::Discard
                } else {
                    wgpu::StoreOp::Store
                },
            },
            depth_slice: None,
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        ..Default::default()
    })
}

const _: () = assert!(UNIFORM_ALIGN.is_power_of_two());

#[cfg(test)]
mod tests {
    use super::*;
    use grotto_runtime::ops::cube::cube_direction;

    /// Capture faces show what the runtime's cube-map table says each texel sees.
    #[test]
    fn capture_faces_follow_the_cube_map_table() {
        for face in 0..6 {
            let (view, proj) = capture_face(face, [1.0, 2.0, 3.0], 0.1, 100.0);
            let vp = proj * view;
            for (s, t) in [(0.5, 0.5), (0.1, 0.2), (0.9, 0.3), (0.25, 0.8)] {
                let d = Vec3::from(cube_direction(face, s, t));
                let clip = vp * (Vec3::new(1.0, 2.0, 3.0) + d * 10.0).extend(1.0);
                let ndc = clip.truncate() / clip.w;
                let expected = (2.0 * s - 1.0, 1.0 - 2.0 * t);
                assert!(
                    (ndc.x - expected.0).abs() < 1e-4 && (ndc.y - expected.1).abs() < 1e-4,
                    "face {face} at ({s}, {t}): ndc {ndc:?}, expected {expected:?}"
                );
                assert!(clip.w > 0.0, "face {face} looks away from its texels");
            }
        }
    }

    #[test]
    fn uniform_slots_are_aligned() {
        assert_eq!(slot_size::<ViewUniform>(), 512);
        assert_eq!(slot_size::<DrawUniform>(), 256);
        assert_eq!(size_of::<ParticleInstance>(), 48);
        // Five vec2 and two vec4 attributes.
        assert_eq!(size_of::<QuadInstance>(), 5 * 8 + 2 * 16);
    }
}
