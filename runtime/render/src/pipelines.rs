//! Bind group layouts (made once per renderer) and render pipelines, made on first use and kept
//! in a cache by [`PipelineKey`]: what is drawn, the target's colour format and its sample count.
//! A frame therefore creates a pipeline only the first time it draws something new into a new
//! kind of target.
//!
//! Bind groups: 0 the view (dynamic offset) and the samplers, 1 the draw (dynamic offset), 2 the
//! material (or the sky's cube, a sprite, the font atlas), 3 the environment a water surface
//! reflects.

use std::collections::HashMap;

use crate::shaders::Shader;
use crate::uniforms::{
    CaveUniform, DrawUniform, LineVertex, MeshVertex, ParticleInstance, QuadInstance,
    SurfaceUniform, TerrainUniform, ViewUniform, WaterUniform,
};

/// The depth buffer of every target.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Opaque meshes are pushed back a little (slope-scaled, so grazing triangles too) in the depth
/// pre-pass and in the shading pass alike, so that overlay lines drawn at their true depth (the
/// editor's wireframe) win the depth test on them.
const FILL_BIAS: wgpu::DepthBiasState = wgpu::DepthBiasState {
    constant: 2,
    slope_scale: 1.5,
    clamp: 0.0,
};

/// How a material is shaded: one shader and one bind group layout each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MaterialKind {
    Triplanar,
    Cave,
    Terrain,
    Water,
}

/// What a pipeline draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    /// The depth pre-pass of opaque meshes.
    Depth,
    /// Opaque meshes (and water, blended) shaded by their material.
    Material(MaterialKind),
    /// Cutout meshes (a material whose albedo has holes): shaded with depth writes on, their
    /// holes left out by the fragment's sample mask (`fs_cutout`), after the opaque meshes.
    Cutout(MaterialKind),
    Sky,
    /// Particles; `true` for additive blending.
    Particles {
        additive: bool,
    },
    /// Glyphs and rectangles over the picture.
    Quads,
    Fade,
    /// Overlay segments with a colour per vertex.
    Lines,
    /// A mesh's wireframe from its own vertex buffer.
    Edges,
}

/// A pipeline's identity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    pub pass: Pass,
    pub format: wgpu::TextureFormat,
    pub samples: u32,
}

/// The bind group layouts.
#[derive(Debug)]
pub struct Layouts {
    pub view: wgpu::BindGroupLayout,
    pub draw: wgpu::BindGroupLayout,
    pub triplanar: wgpu::BindGroupLayout,
    pub cave: wgpu::BindGroupLayout,
    pub terrain: wgpu::BindGroupLayout,
    pub water: wgpu::BindGroupLayout,
    pub cube: wgpu::BindGroupLayout,
    pub texture: wgpu::BindGroupLayout,
}

fn uniform(binding: u32, size: usize, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

fn texture(binding: u32, dimension: wgpu::TextureViewDimension) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            multisampled: false,
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: dimension,
        },
        count: None,
    }
}

fn sampler(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        use wgpu::TextureViewDimension::{Cube, D2, D3};
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let surface = size_of::<SurfaceUniform>();
        let mut cave = vec![uniform(0, size_of::<CaveUniform>(), false)];
        cave.extend((1..=7).map(|b| texture(b, D2)));
        cave.push(texture(8, D3));
        cave.push(texture(9, D3));
        Layouts {
            view: layout(
                "grotto view",
                &[
                    uniform(0, size_of::<ViewUniform>(), true),
                    sampler(1),
                    sampler(2),
                ],
            ),
            draw: layout("grotto draw", &[uniform(0, size_of::<DrawUniform>(), true)]),
            triplanar: layout(
                "grotto triplanar",
                &[uniform(0, surface, false), texture(1, D2), texture(2, D2)],
            ),
            cave: layout("grotto cave", &cave),
            terrain: layout(
                "grotto terrain",
                &[
                    uniform(0, size_of::<TerrainUniform>(), false),
                    texture(1, D2),
                    texture(2, D2),
                    texture(3, D2),
                    texture(4, D2),
                ],
            ),
            water: layout(
                "grotto water",
                &[uniform(0, size_of::<WaterUniform>(), false), texture(1, D3)],
            ),
            cube: layout("grotto cube", &[texture(0, Cube)]),
            texture: layout("grotto texture", &[texture(0, D2)]),
        }
    }

    fn material(&self, kind: MaterialKind) -> &wgpu::BindGroupLayout {
        match kind {
            MaterialKind::Triplanar => &self.triplanar,
            MaterialKind::Cave => &self.cave,
            MaterialKind::Terrain => &self.terrain,
            MaterialKind::Water => &self.water,
        }
    }
}

/// Shader modules, layouts and the pipeline cache.
#[derive(Debug)]
pub struct Pipelines {
    pub layouts: Layouts,
    modules: HashMap<Shader, wgpu::ShaderModule>,
    cache: HashMap<PipelineKey, wgpu::RenderPipeline>,
    /// Pipelines created so far.
    pub created: u64,
}

const MESH_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
const PARTICLE_ATTRIBUTES: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32, 2 => Float32x4, 3 => Float32x3, 4 => Float32
];
const QUAD_ATTRIBUTES: [wgpu::VertexAttribute; 7] = wgpu::vertex_attr_array![
    0 => Float32x2, 1 => Float32x2, 2 => Float32x2, 3 => Float32x2, 4 => Float32x2,
    5 => Float32x4, 6 => Float32x4
];
const LINE_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];

fn mesh_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: size_of::<MeshVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &MESH_ATTRIBUTES,
    }
}

const ALPHA: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::SrcAlpha,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
};

const ADDITIVE: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::SrcAlpha,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

/// The shader of an opaque material kind (cutouts: triplanar and cave).
fn shader_of(kind: MaterialKind) -> Shader {
    match kind {
        MaterialKind::Cave => Shader::Cave,
        MaterialKind::Terrain => Shader::Terrain,
        MaterialKind::Water => Shader::Water,
        MaterialKind::Triplanar => Shader::Triplanar,
    }
}

/// Everything that tells pipelines apart, spelled out per [`Pass`].
struct Spec<'a> {
    shader: Shader,
    vs: &'static str,
    fs: &'static str,
    buffers: Vec<wgpu::VertexBufferLayout<'a>>,
    groups: Vec<&'a wgpu::BindGroupLayout>,
    topology: wgpu::PrimitiveTopology,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    bias: wgpu::DepthBiasState,
    blend: Option<wgpu::BlendState>,
    writes: wgpu::ColorWrites,
}

impl Pipelines {
    pub fn new(device: &wgpu::Device) -> Self {
        let modules = Shader::ALL.iter().map(|s| (*s, s.module(device))).collect();
        Pipelines {
            layouts: Layouts::new(device),
            modules,
            cache: HashMap::new(),
            created: 0,
        }
    }

    fn spec(&self, pass: Pass) -> Spec<'_> {
        let l = &self.layouts;
        let base = Spec {
            shader: Shader::Depth,
            vs: "vs_mesh",
            fs: "fs_depth",
            buffers: vec![mesh_layout()],
            groups: vec![&l.view, &l.draw],
            topology: wgpu::PrimitiveTopology::TriangleList,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::LessEqual,
            bias: wgpu::DepthBiasState::default(),
            blend: None,
            writes: wgpu::ColorWrites::ALL,
        };
        match pass {
            Pass::Depth => Spec {
                depth_write: true,
                bias: FILL_BIAS,
                writes: wgpu::ColorWrites::empty(),
                ..base
            },
            Pass::Material(MaterialKind::Water) => Spec {
                shader: Shader::Water,
                vs: "vs_mesh",
                fs: "fs_main",
                groups: vec![&l.view, &l.draw, &l.water, &l.cube],
                depth_write: true,
                blend: Some(ALPHA),
                ..base
            },
            Pass::Material(kind) => Spec {
                shader: shader_of(kind),
                vs: "vs_mesh",
                fs: "fs_main",
                groups: vec![&l.view, &l.draw, l.material(kind)],
                bias: FILL_BIAS,
                ..base
            },
            Pass::Cutout(kind) => Spec {
                shader: shader_of(kind),
                vs: "vs_mesh",
                fs: "fs_cutout",
                groups: vec![&l.view, &l.draw, l.material(kind)],
                depth_write: true,
                bias: FILL_BIAS,
                ..base
            },
            Pass::Sky => Spec {
                shader: Shader::Sky,
                vs: "vs_sky",
                fs: "fs_sky",
                buffers: vec![],
                groups: vec![&l.view, &l.cube],
                ..base
            },
            Pass::Particles { additive } => Spec {
                shader: Shader::Particles,
                vs: "vs_particle",
                fs: if additive { "fs_additive" } else { "fs_alpha" },
                buffers: vec![wgpu::VertexBufferLayout {
                    array_stride: size_of::<ParticleInstance>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &PARTICLE_ATTRIBUTES,
                }],
                groups: vec![&l.view, &l.draw, &l.texture],
                blend: Some(if additive { ADDITIVE } else { ALPHA }),
                ..base
            },
            Pass::Quads => Spec {
                shader: Shader::Screen,
                vs: "vs_quad",
                fs: "fs_quad",
                buffers: vec![wgpu::VertexBufferLayout {
                    array_stride: size_of::<QuadInstance>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &QUAD_ATTRIBUTES,
                }],
                groups: vec![&l.view, &l.texture],
                depth_compare: wgpu::CompareFunction::Always,
                blend: Some(ALPHA),
                ..base
            },
            Pass::Fade => Spec {
                shader: Shader::Screen,
                vs: "vs_fade",
                fs: "fs_fade",
                buffers: vec![],
                groups: vec![&l.view],
                depth_compare: wgpu::CompareFunction::Always,
                blend: Some(ALPHA),
                ..base
            },
            Pass::Lines => Spec {
                shader: Shader::Lines,
                vs: "vs_line",
                fs: "fs_line",
                buffers: vec![wgpu::VertexBufferLayout {
                    array_stride: size_of::<LineVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &LINE_ATTRIBUTES,
                }],
                topology: wgpu::PrimitiveTopology::LineList,
                blend: Some(ALPHA),
                ..base
            },
            Pass::Edges => Spec {
                shader: Shader::Lines,
                vs: "vs_edge",
                fs: "fs_line",
                topology: wgpu::PrimitiveTopology::LineList,
                ..base
            },
        }
    }

    /// The pipeline for `key`, made on first use.
    pub fn get(&mut self, device: &wgpu::Device, key: PipelineKey) -> &wgpu::RenderPipeline {
        if !self.cache.contains_key(&key) {
            let pipeline = self.create(device, key);
            self.created += 1;
            self.cache.insert(key, pipeline);
        }
        &self.cache[&key]
    }

    fn create(&self, device: &wgpu::Device, key: PipelineKey) -> wgpu::RenderPipeline {
        let spec = self.spec(key.pass);
        let module = &self.modules[&spec.shader];
        let groups: Vec<Option<&wgpu::BindGroupLayout>> =
            spec.groups.iter().map(|g| Some(*g)).collect();
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(spec.shader.file()),
            bind_group_layouts: &groups,
            immediate_size: 0,
        });
        let buffers: Vec<Option<wgpu::VertexBufferLayout<'_>>> =
            spec.buffers.into_iter().map(Some).collect();
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(spec.shader.file()),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(spec.vs),
                buffers: &buffers,
                compilation_options: Default::default(),
            },
            primitive: wgpu::PrimitiveState {
                topology: spec.topology,
                front_face: wgpu::FrontFace::Ccw,
                // Two-sided: open terrain from below, caves from inside.
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(spec.depth_write),
                depth_compare: Some(spec.depth_compare),
                stencil: wgpu::StencilState::default(),
                bias: spec.bias,
            }),
            multisample: wgpu::MultisampleState {
                count: key.samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(spec.fs),
                targets: &[Some(wgpu::ColorTargetState {
                    format: key.format,
                    blend: spec.blend,
                    write_mask: spec.writes,
                })],
                compilation_options: Default::default(),
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}
