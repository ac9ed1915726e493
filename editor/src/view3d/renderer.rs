//! The GPU side: pipelines (shared per device through egui-wgpu's callback resources), the
//! offscreen colour + depth target, mesh buffers, and the paint callback that draws the scene
//! into the target from `prepare()`. The texture and uniforms are in `material.rs`.

use std::sync::Arc;

use egui_wgpu::wgpu;
use wgpu::util::DeviceExt;

use super::geometry::{MeshError, PreparedMesh, Vertex};
use super::material::Material;

/// The offscreen colour format: egui samples textures as gamma-encoded values, so the shader
/// writes sRGB-encoded bytes into a plain `Rgba8Unorm` target.
pub(crate) const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Multisampling of the offscreen target where the adapter supports it for both formats (WebGPU
/// guarantees 4; a downlevel adapter without it draws unsampled).
const MSAA_SAMPLES: u32 = 4;
/// Background of the viewport, sRGB-encoded (egui's dark panel grey, a little darker).
pub(crate) const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.09,
    g: 0.09,
    b: 0.10,
    a: 1.0,
};

/// The shader's uniform block (`Uniforms` in shader.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Uniforms {
    pub view_proj: [[f32; 4]; 4],
    /// xyz toward the light, w the ambient fraction.
    pub light: [f32; 4],
    pub base_colour: [f32; 4],
    pub line_colour: [f32; 4],
    /// x texture repeats per unit, y blend sharpness, z 1 with a texture.
    pub params: [f32; 4],
}

/// Render pipelines and the bind group layout, one set per device.
#[derive(Debug)]
pub(crate) struct Pipelines {
    /// Samples per pixel of the target these pipelines draw into: 4, or 1.
    samples: u32,
    fill: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) sampler: wgpu::Sampler,
}

impl Pipelines {
    /// The pipelines of `render_state`'s device, created on first use and kept in egui-wgpu's
    /// callback resources so that every viewer on that device shares them.
    pub(crate) fn shared(render_state: &egui_wgpu::RenderState) -> Arc<Self> {
        let mut renderer = render_state.renderer.write();
        let resources = &mut renderer.callback_resources;
        if let Some(p) = resources.get::<Arc<Pipelines>>() {
            return Arc::clone(p);
        }
        let supports = |format| {
            render_state
                .adapter
                .get_texture_format_features(format)
                .flags
                .sample_count_supported(MSAA_SAMPLES)
        };
        let samples = if supports(COLOUR_FORMAT) && supports(DEPTH_FORMAT) {
            MSAA_SAMPLES
        } else {
            1
        };
        let p = Arc::new(Pipelines::new(&render_state.device, samples));
        resources.insert(Arc::clone(&p));
        p
    }

    fn new(device: &wgpu::Device, samples: u32) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("view3d"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view3d"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        multisampled: false,
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("view3d"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let vertex_layout = [Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
        })];
        let pipeline = |label, vs, fs, topology, bias| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    buffers: &vertex_layout,
                    compilation_options: Default::default(),
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    // Open meshes (terrain, clipped volumes) are seen from both sides.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: wgpu::StencilState::default(),
                    bias,
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOUR_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                    compilation_options: Default::default(),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // The filled surface is pushed back a little (slope-scaled, so grazing triangles too) so
        // that the wireframe's lines, drawn at their true depth, win the depth test on it.
        let fill_bias = wgpu::DepthBiasState {
            constant: 2,
            slope_scale: 1.5,
            clamp: 0.0,
        };
        let fill = pipeline(
            "view3d fill",
            "vs_mesh",
            "fs_mesh",
            wgpu::PrimitiveTopology::TriangleList,
            fill_bias,
        );
        let lines = pipeline(
            "view3d lines",
            "vs_line",
            "fs_line",
            wgpu::PrimitiveTopology::LineList,
            wgpu::DepthBiasState::default(),
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("view3d texture"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Pipelines {
            samples,
            fill,
            lines,
            layout,
            sampler,
        }
    }
}

/// The offscreen target: a multisampled colour and depth buffer, resolved into a texture that
/// egui draws like any image (without multisampling the colour is drawn into that texture).
#[derive(Debug)]
pub(crate) struct Target {
    pub size: [u32; 2],
    /// The multisampled colour buffer; `None` without multisampling.
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    resolved: wgpu::TextureView,
    pub texture_id: egui::TextureId,
}

impl Target {
    /// A target of `size` pixels, registered with egui under `reuse` (when given) or a new id.
    pub(crate) fn new(
        render_state: &egui_wgpu::RenderState,
        pipelines: &Pipelines,
        size: [u32; 2],
        reuse: Option<egui::TextureId>,
    ) -> Self {
        let device = &render_state.device;
        let texture = |label, format, samples, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size[0],
                        height: size[1],
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let samples = pipelines.samples;
        let msaa =
            (samples > 1).then(|| texture("view3d colour", COLOUR_FORMAT, samples, attachment));
        let depth = texture("view3d depth", DEPTH_FORMAT, samples, attachment);
        let resolved = texture(
            "view3d resolved",
            COLOUR_FORMAT,
            1,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let mut renderer = render_state.renderer.write();
        // One target pixel per screen pixel: nearest sampling keeps it sharp.
        let filter = wgpu::FilterMode::Nearest;
        let texture_id = match reuse {
            Some(id) => {
                renderer.update_egui_texture_from_wgpu_texture(device, &resolved, filter, id);
                id
            }
            None => renderer.register_native_texture(device, &resolved, filter),
        };
        Target {
            size,
            msaa,
            depth,
            resolved,
            texture_id,
        }
    }
}

/// A mesh on the GPU, and its wireframe once asked for.
#[derive(Debug)]
pub(crate) struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    edges: Option<(wgpu::Buffer, u32)>,
}

/// Refuses buffers the device cannot hold (a 500k-triangle mesh needs about 6 MB each).
fn check_size(device: &wgpu::Device, bytes: usize) -> Result<(), MeshError> {
    let max = device.limits().max_buffer_size;
    match u64::try_from(bytes) {
        Ok(b) if b <= max => Ok(()),
        _ => Err(MeshError::TooBig {
            bytes: bytes as u64,
            max,
        }),
    }
}

fn count_u32(len: usize, device: &wgpu::Device) -> Result<u32, MeshError> {
    u32::try_from(len).map_err(|_| MeshError::TooBig {
        bytes: len as u64 * 4,
        max: device.limits().max_buffer_size,
    })
}

impl GpuMesh {
    pub(crate) fn upload(device: &wgpu::Device, mesh: &PreparedMesh) -> Result<Self, MeshError> {
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&mesh.vertices);
        let index_bytes: &[u8] = bytemuck::cast_slice(&mesh.indices);
        check_size(device, vertex_bytes.len())?;
        check_size(device, index_bytes.len())?;
        let index_count = count_u32(mesh.indices.len(), device)?;
        let buffer = |label, contents, usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        // Zero-sized buffers are invalid: an empty mesh gets one unused vertex and index.
        let (vertex_bytes, index_bytes) = if index_count == 0 {
            (&[0u8; 24][..], &[0u8; 4][..])
        } else {
            (vertex_bytes, index_bytes)
        };
        Ok(GpuMesh {
            vertices: buffer("view3d vertices", vertex_bytes, wgpu::BufferUsages::VERTEX),
            indices: buffer("view3d indices", index_bytes, wgpu::BufferUsages::INDEX),
            index_count,
            edges: None,
        })
    }

    pub(crate) fn has_edges(&self) -> bool {
        self.edges.is_some()
    }

    /// Uploads the wireframe's line list (see [`super::geometry::edge_indices`]).
    pub(crate) fn set_edges(
        &mut self,
        device: &wgpu::Device,
        edges: &[u32],
    ) -> Result<(), MeshError> {
        let bytes: &[u8] = bytemuck::cast_slice(edges);
        check_size(device, bytes.len())?;
        let count = count_u32(edges.len(), device)?;
        let bytes = if count == 0 { &[0u8; 4][..] } else { bytes };
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view3d edges"),
            contents: bytes,
            usage: wgpu::BufferUsages::INDEX,
        });
        self.edges = Some((buffer, count));
        Ok(())
    }
}

/// One frame of the viewer, handed to egui-wgpu: `prepare()` writes the uniforms and renders
/// the scene into the offscreen target on egui's encoder, before egui's own render pass samples
/// that target as an image. `paint()` has nothing left to do.
pub(crate) struct DrawCallback {
    pipelines: Arc<Pipelines>,
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    resolved: wgpu::TextureView,
    uniform_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// Vertices, triangle indices and their count; `None` draws only the background.
    mesh: Option<(wgpu::Buffer, wgpu::Buffer, u32)>,
    /// The wireframe's line indices and their count, when it is on.
    lines: Option<(wgpu::Buffer, u32)>,
    uniforms: Uniforms,
}

impl DrawCallback {
    pub(crate) fn new(
        pipelines: &Arc<Pipelines>,
        target: &Target,
        material: &Material,
        mesh: Option<&GpuMesh>,
        wireframe: bool,
        uniforms: Uniforms,
    ) -> Self {
        DrawCallback {
            pipelines: Arc::clone(pipelines),
            msaa: target.msaa.clone(),
            depth: target.depth.clone(),
            resolved: target.resolved.clone(),
            uniform_buffer: material.uniforms.clone(),
            bind_group: material.bind_group.clone(),
            mesh: mesh.map(|m| (m.vertices.clone(), m.indices.clone(), m.index_count)),
            lines: mesh
                .filter(|_| wireframe)
                .and_then(|m| m.edges.as_ref())
                .map(|(b, n)| (b.clone(), *n)),
            uniforms,
        }
    }
}

impl egui_wgpu::CallbackTrait for DrawCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        egui_encoder: &mut wgpu::CommandEncoder,
        _callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        queue.write_buffer(&self.uniform_buffer, 0, bytemuck::bytes_of(&self.uniforms));
        let mut pass = egui_encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("view3d"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: self.msaa.as_ref().unwrap_or(&self.resolved),
                resolve_target: self.msaa.as_ref().map(|_| &self.resolved),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(BACKGROUND),
                    // The multisampled buffer is only needed until it is resolved.
                    store: if self.msaa.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
                depth_slice: None,
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        if let Some((vertices, indices, count)) = &self.mesh {
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_pipeline(&self.pipelines.fill);
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*count, 0, 0..1);
            if let Some((edges, count)) = &self.lines {
                pass.set_pipeline(&self.pipelines.lines);
                pass.set_index_buffer(edges.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..*count, 0, 0..1);
            }
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        _render_pass: &mut wgpu::RenderPass<'static>,
        _callback_resources: &egui_wgpu::CallbackResources,
    ) {
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_block_matches_the_shader() {
        // mat4x4 + four vec4: std140-compatible without padding.
        assert_eq!(size_of::<Uniforms>(), 64 + 4 * 16);
        assert_eq!(size_of::<Vertex>(), 24);
    }

    /// The shader parses and validates without a GPU (wgpu would only report it at run time).
    #[test]
    fn shader_validates() {
        use wgpu::naga;
        let module = naga::front::wgsl::parse_str(include_str!("shader.wgsl")).unwrap();
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap();
        let entry_points: Vec<_> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(entry_points, ["vs_mesh", "fs_mesh", "vs_line", "fs_line"]);
        // The uniform block is as large as the Rust struct.
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("Uniforms"))
            .unwrap();
        assert_eq!(
            ty.inner.size(module.to_ctx()) as usize,
            size_of::<Uniforms>()
        );
    }
}
