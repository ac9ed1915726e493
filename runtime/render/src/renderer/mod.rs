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
//! Files: this one (the renderer and its public calls), `plan.rs` (planning), `record.rs`
//! (uploading and recording).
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

mod plan;
mod record;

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
    /// The material is a cutout: drawn after the opaque meshes, outside the depth pre-pass.
    cutout: bool,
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
