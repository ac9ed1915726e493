//! The content on the GPU: every resource uploaded once (per use, for fields), every material's
//! uniform buffer and bind group built once, and the counters that let a test check it.
//!
//! [`Store::sync`] runs at the start of every draw. It compares the content's tables with what it
//! holds — resources by `Arc` identity, materials by value — and does nothing when they are the
//! same, which is every frame of a program that plays. After a change it keeps what is still
//! there (an edit in the editor re-uploads only the edited texture) and frees what is gone.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use grotto_runtime::Value;
use grotto_runtime::scene::{
    MaterialDesc, Reflection, ResourceId, Shared, SurfaceDesc, TextureUpdate,
};

use crate::content::Content;
use crate::mesh::{GpuMesh, MeshError};
use crate::pipelines::{Layouts, MaterialKind};
use crate::texture::{self, GpuTexture, Usage};
use crate::uniforms::{CaveUniform, SurfaceUniform, TerrainUniform, WaterUniform};

/// Counters of GPU work, for tests and status lines.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Meshes uploaded.
    pub mesh_uploads: u64,
    /// Textures created from fields (one per resource and use).
    pub texture_uploads: u64,
    /// Textures rewritten because a [`TextureUpdate`] changed version.
    pub texture_updates: u64,
    /// Material bind groups built.
    pub material_builds: u64,
    /// Render pipelines created.
    pub pipelines: u64,
    /// Per-frame buffers (re)created.
    pub buffer_creations: u64,
    /// Scene captures rendered (S2 method 1).
    pub captures: u64,
    /// Frames drawn.
    pub frames: u64,
    /// Wall time of the last upload of new content.
    pub last_upload: Duration,
    /// Wall time of the last wireframe edge list.
    pub last_edges: Duration,
}

/// One resource of the content.
#[derive(Debug)]
struct Slot {
    value: Shared,
    mesh: Option<Result<GpuMesh, MeshError>>,
    textures: BTreeMap<Usage, GpuTexture>,
    /// The bind group of the texture as a cube map, a sprite, or coverage (font atlas).
    groups: BTreeMap<Usage, wgpu::BindGroup>,
    /// The last [`TextureUpdate::version`] applied.
    version: u64,
}

impl Slot {
    fn new(value: Shared) -> Self {
        Slot {
            value,
            mesh: None,
            textures: BTreeMap::new(),
            groups: BTreeMap::new(),
            version: 0,
        }
    }
}

/// A material ready to bind.
#[derive(Debug)]
pub struct GpuMaterial {
    pub kind: MaterialKind,
    pub group: wgpu::BindGroup,
    /// What a water material reflects.
    pub reflection: Option<Reflection>,
    /// A cutout: an albedo texture of the material has alpha below 1 somewhere (see
    /// [`crate::texture::has_alpha`]), so its mesh has holes where that alpha is low. Drawn
    /// after the opaque meshes, outside the depth pre-pass.
    pub cutout: bool,
}

/// Textures bound where a material has none of its own.
#[derive(Debug)]
pub struct Dummies {
    pub white: GpuTexture,
    pub flat_normal: GpuTexture,
    pub zero_3d: GpuTexture,
    pub black_cube: GpuTexture,
    pub cube_group: wgpu::BindGroup,
    pub white_group: wgpu::BindGroup,
}

impl Dummies {
    fn new(device: &wgpu::Device, queue: &wgpu::Queue, layouts: &Layouts) -> Self {
        let white = texture::solid(device, queue, "grotto white", [1.0; 4], Usage::Colour);
        let flat_normal = texture::solid(
            device,
            queue,
            "grotto flat normal",
            [0.5, 0.5, 1.0, 1.0],
            Usage::Normal,
        );
        let zero_3d = texture::solid(device, queue, "grotto zero", [0.0; 4], Usage::Data);
        let black_cube = texture::solid(
            device,
            queue,
            "grotto black cube",
            [0.0, 0.0, 0.0, 1.0],
            Usage::Cube,
        );
        let cube_group = single(device, &layouts.cube, &black_cube.view, "grotto black cube");
        let white_group = single(device, &layouts.texture, &white.view, "grotto white");
        Dummies {
            white,
            flat_normal,
            zero_3d,
            black_cube,
            cube_group,
            white_group,
        }
    }
}

/// A bind group of one texture.
pub fn single(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    view: &wgpu::TextureView,
    label: &str,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::TextureView(view),
        }],
    })
}

/// The content's GPU objects.
#[derive(Debug)]
pub struct Store {
    slots: Vec<Slot>,
    materials: Vec<Option<GpuMaterial>>,
    descs: Vec<MaterialDesc>,
    font: Option<ResourceId>,
    pub dummies: Dummies,
    pub stats: Stats,
    /// Messages about content drawn in a degraded way (shrunk textures, broken meshes), each
    /// once, until taken.
    warnings: Vec<String>,
}

fn same(a: &[Shared], b: &[Slot]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, s)| Arc::ptr_eq(x, &s.value))
}

impl Store {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layouts: &Layouts) -> Self {
        Store {
            slots: Vec::new(),
            materials: Vec::new(),
            descs: Vec::new(),
            font: None,
            dummies: Dummies::new(device, queue, layouts),
            stats: Stats::default(),
            warnings: Vec::new(),
        }
    }

    /// Brings the GPU objects up to date with `content`; `true` if anything changed (captures
    /// of the old content are then stale).
    pub fn sync(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &Layouts,
        content: &dyn Content,
    ) -> bool {
        let resources = content.resources();
        let same_resources = same(resources, &self.slots);
        if same_resources
            && self.descs.as_slice() == content.materials()
            && self.font == content.font()
        {
            return false;
        }
        let start = Instant::now();
        if !same_resources {
            // Keep what is still there, by identity; drop the rest.
            let mut old: BTreeMap<usize, Slot> = self
                .slots
                .drain(..)
                .map(|s| (Arc::as_ptr(&s.value) as usize, s))
                .collect();
            self.slots = resources
                .iter()
                .map(|v| {
                    old.remove(&(Arc::as_ptr(v) as usize))
                        .unwrap_or_else(|| Slot::new(Arc::clone(v)))
                })
                .collect();
        }
        for i in 0..self.slots.len() {
            self.upload_slot(device, queue, layouts, i);
        }
        self.descs = content.materials().to_vec();
        self.font = content.font();
        if let Some(font) = self.font {
            self.group(device, queue, layouts, font, Usage::Coverage);
        }
        self.build_materials(device, queue, layouts);
        self.stats.last_upload = start.elapsed();
        true
    }

    /// Uploads slot `i`'s mesh or cube map if it has not been.
    fn upload_slot(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &Layouts,
        i: usize,
    ) {
        let slot = &mut self.slots[i];
        match &*slot.value {
            Value::Mesh(mesh) if slot.mesh.is_none() => {
                let uploaded = GpuMesh::upload(device, mesh, "grotto mesh");
                if let Err(e) = &uploaded {
                    self.warnings.push(format!("mesh {i}: {e}; not drawn"));
                }
                slot.mesh = Some(uploaded);
                self.stats.mesh_uploads += 1;
            }
            Value::Cube(_) => {
                self.group(device, queue, layouts, ResourceId(i as u32), Usage::Cube);
            }
            _ => {}
        }
    }

    /// The texture of resource `id` for `usage`, uploaded on first use; `None` if the resource
    /// is not a field or cube map.
    pub fn texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: ResourceId,
        usage: Usage,
    ) -> Option<&GpuTexture> {
        let slot = self.slots.get_mut(id.0 as usize)?;
        let field = slot.value.field()?;
        // A cube map must be one (six square faces); anything else would be invalid GPU use.
        let shape = field.shape();
        let is_cube = matches!(&*slot.value, Value::Cube(_))
            && shape.depth() == 6
            && shape.width() == shape.height();
        if (usage == Usage::Cube) != is_cube {
            return None;
        }
        match slot.textures.entry(usage) {
            std::collections::btree_map::Entry::Occupied(e) => Some(e.into_mut()),
            std::collections::btree_map::Entry::Vacant(e) => {
                let label = format!("grotto resource {} ({usage:?})", id.0);
                let (gpu, shrunk) = texture::upload(device, queue, field, usage, &label);
                if let Some(s) = shrunk {
                    self.warnings.push(format!(
                        "texture {} is {}×{}×{}, more than this GPU allows: drawn at {}×{}×{}",
                        id.0, s.from[0], s.from[1], s.from[2], s.to[0], s.to[1], s.to[2]
                    ));
                }
                self.stats.texture_uploads += 1;
                Some(e.insert(gpu))
            }
        }
    }

    /// The one-texture bind group of resource `id` for `usage` (cube maps, sprites, the font).
    pub fn group(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &Layouts,
        id: ResourceId,
        usage: Usage,
    ) -> Option<&wgpu::BindGroup> {
        let index = id.0 as usize;
        if !self.slots.get(index)?.groups.contains_key(&usage) {
            let layout = if usage == Usage::Cube {
                &layouts.cube
            } else {
                &layouts.texture
            };
            let group = {
                let view = &self.texture(device, queue, id, usage)?.view;
                single(device, layout, view, "grotto resource")
            };
            self.slots[index].groups.insert(usage, group);
        }
        self.slots[index].groups.get(&usage)
    }

    /// A group built earlier (no upload).
    pub fn cached_group(&self, id: ResourceId, usage: Usage) -> Option<&wgpu::BindGroup> {
        self.slots.get(id.0 as usize)?.groups.get(&usage)
    }

    pub fn mesh(&self, id: ResourceId) -> Option<&GpuMesh> {
        match &self.slots.get(id.0 as usize)?.mesh {
            Some(Ok(m)) => Some(m),
            _ => None,
        }
    }

    /// Why resource `id` (a mesh) is not drawn, if it is not.
    pub fn mesh_error(&self, id: ResourceId) -> Option<&MeshError> {
        match &self.slots.get(id.0 as usize)?.mesh {
            Some(Err(e)) => Some(e),
            _ => None,
        }
    }

    /// The content's font atlas, as last synced.
    pub fn font(&self) -> Option<ResourceId> {
        self.font
    }

    pub fn material(&self, index: u32) -> Option<&GpuMaterial> {
        self.materials.get(index as usize)?.as_ref()
    }

    /// Builds resource `id`'s wireframe edge list if it has none.
    pub fn ensure_edges(&mut self, device: &wgpu::Device, id: ResourceId) {
        let Some(slot) = self.slots.get_mut(id.0 as usize) else {
            return;
        };
        let (Value::Mesh(mesh), Some(Ok(gpu))) = (&*slot.value, &mut slot.mesh) else {
            return;
        };
        if gpu.edges.is_some() {
            return;
        }
        let start = Instant::now();
        if let Err(e) = gpu.build_edges(device, mesh) {
            self.warnings.push(format!("mesh {}: wireframe: {e}", id.0));
            gpu.edges = Some((gpu.indices.clone(), 0));
        }
        self.stats.last_edges = start.elapsed();
    }

    /// Rewrites the textures whose [`TextureUpdate::version`] changed, from `content`'s current
    /// values; `true` if a texture had to be made anew (materials were rebuilt).
    pub fn apply_updates(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &Layouts,
        content: &dyn Content,
        updates: &[TextureUpdate],
    ) -> bool {
        let mut rebuilt = false;
        for u in updates {
            let index = u.resource.0 as usize;
            let (Some(slot), Some(value)) =
                (self.slots.get_mut(index), content.resources().get(index))
            else {
                continue;
            };
            if slot.version == u.version || slot.value.field().is_none() {
                continue;
            }
            let Some(field) = value.field() else {
                continue;
            };
            slot.version = u.version;
            let mut stale = Vec::new();
            for (usage, gpu) in &slot.textures {
                if !texture::rewrite(queue, gpu, field, *usage) {
                    stale.push(*usage);
                }
            }
            self.stats.texture_updates += slot.textures.len() as u64;
            slot.value = Arc::clone(value);
            if !stale.is_empty() {
                for usage in stale {
                    slot.textures.remove(&usage);
                    slot.groups.remove(&usage);
                }
                rebuilt = true;
            }
        }
        if rebuilt {
            self.build_materials(device, queue, layouts);
        }
        rebuilt
    }

    /// Takes the messages about degraded content gathered so far.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    fn build_materials(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, layouts: &Layouts) {
        // First every texture the materials use (uploads need `&mut self`), then the groups.
        let descs = std::mem::take(&mut self.descs);
        for desc in &descs {
            for (id, usage) in textures_of(desc) {
                if self.texture(device, queue, id, usage).is_none() {
                    self.warnings
                        .push(format!("resource {} is not a texture; not used", id.0));
                }
            }
        }
        let materials = descs
            .iter()
            .map(|d| Some(self.build_material(device, layouts, d)))
            .collect();
        self.stats.material_builds += descs.len() as u64;
        self.materials = materials;
        self.descs = descs;
    }

    fn view(&self, id: Option<ResourceId>, usage: Usage) -> Option<&wgpu::TextureView> {
        let slot = self.slots.get(id?.0 as usize)?;
        slot.textures.get(&usage).map(|t| &t.view)
    }

    /// Whether `s`'s albedo texture has transparent texels.
    fn has_holes(&self, s: &SurfaceDesc) -> bool {
        s.albedo
            .and_then(|id| self.slots.get(id.0 as usize))
            .and_then(|slot| slot.textures.get(&Usage::Colour))
            .is_some_and(|t| t.has_alpha)
    }

    fn build_material(
        &self,
        device: &wgpu::Device,
        layouts: &Layouts,
        desc: &MaterialDesc,
    ) -> GpuMaterial {
        use wgpu::util::DeviceExt;
        let d = &self.dummies;
        let albedo = |id| self.view(id, Usage::Colour).unwrap_or(&d.white.view);
        let normal = |id| self.view(id, Usage::Normal).unwrap_or(&d.flat_normal.view);
        let data = |id| self.view(id, Usage::Data).unwrap_or(&d.zero_3d.view);
        let surface = |s: &SurfaceDesc| SurfaceUniform {
            colour: s.colour,
            params: [s.scale, s.bump, s.specular, s.sharpness],
            flags: [
                flag(self.view(s.albedo, Usage::Colour).is_some()),
                flag(self.view(s.normal, Usage::Normal).is_some()),
                0.0,
                0.0,
            ],
        };
        let cutout = match desc {
            MaterialDesc::Triplanar(s) => self.has_holes(s),
            MaterialDesc::Cave(c) => [&c.ceiling, &c.floor, &c.wall]
                .iter()
                .any(|s| self.has_holes(s)),
            MaterialDesc::Terrain(_) | MaterialDesc::Water(_) => false,
        };
        let (kind, bytes, views, layout, reflection): (_, Vec<u8>, Vec<&wgpu::TextureView>, _, _) =
            match desc {
                MaterialDesc::Triplanar(s) => (
                    MaterialKind::Triplanar,
                    bytemuck::bytes_of(&surface(s)).to_vec(),
                    vec![albedo(s.albedo), normal(s.normal)],
                    &layouts.triplanar,
                    None,
                ),
                MaterialDesc::Cave(c) => {
                    let u = CaveUniform {
                        ceiling: surface(&c.ceiling),
                        floor: surface(&c.floor),
                        wall: surface(&c.wall),
                        layers: [
                            c.layers_strength,
                            c.layers_scale,
                            flag(self.view(c.layers, Usage::Colour).is_some()),
                            c.flat,
                        ],
                        caustics: [
                            c.caustics_strength,
                            c.caustics_scale,
                            flag(self.view(c.caustics, Usage::Data).is_some()),
                            0.0,
                        ],
                        moisture: [
                            c.moisture_strength,
                            0.0,
                            flag(self.view(c.moisture, Usage::Data).is_some()),
                            0.0,
                        ],
                    };
                    // The moisture strength's flag sits in z (cave.wgsl reads `moisture.z`).
                    (
                        MaterialKind::Cave,
                        bytemuck::bytes_of(&u).to_vec(),
                        vec![
                            albedo(c.ceiling.albedo),
                            normal(c.ceiling.normal),
                            albedo(c.floor.albedo),
                            normal(c.floor.normal),
                            albedo(c.wall.albedo),
                            normal(c.wall.normal),
                            albedo(c.layers),
                            data(c.caustics),
                            data(c.moisture),
                        ],
                        &layouts.cave,
                        None,
                    )
                }
                MaterialDesc::Terrain(t) => {
                    let plain = SurfaceDesc {
                        albedo: None,
                        normal: None,
                        colour: [1.0; 4],
                        scale: 1.0,
                        bump: 0.0,
                        specular: 0.0,
                        sharpness: 4.0,
                    };
                    let detail = t.detail.unwrap_or(plain);
                    let u = TerrainUniform {
                        range: [t.low, t.high, t.steep_from, t.steep_to],
                        flags: [flag(t.detail.is_some()), 0.0, 0.0, 0.0],
                        detail: surface(&detail),
                    };
                    (
                        MaterialKind::Terrain,
                        bytemuck::bytes_of(&u).to_vec(),
                        vec![
                            albedo(Some(t.altitude)),
                            albedo(Some(t.steep)),
                            albedo(detail.albedo),
                            normal(detail.normal),
                        ],
                        &layouts.terrain,
                        None,
                    )
                }
                MaterialDesc::Water(w) => {
                    let ripples = w.ripples.and_then(|id| self.slots.get(id.0 as usize));
                    let channels = ripples
                        .and_then(|s| s.value.field())
                        .map_or(0, |f| f.shape().channels);
                    let has = self.view(w.ripples, Usage::Data).is_some();
                    let mode = match (has, channels) {
                        (false, _) => 0.0,
                        (true, 1 | 2) => 1.0,
                        (true, _) => 2.0,
                    };
                    let u = WaterUniform {
                        colour: w.colour,
                        params: [w.reflectivity, w.ripple_scale, w.ripple_strength, mode],
                    };
                    (
                        MaterialKind::Water,
                        bytemuck::bytes_of(&u).to_vec(),
                        vec![data(w.ripples)],
                        &layouts.water,
                        Some(w.reflection),
                    )
                }
            };
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("grotto material"),
            contents: &bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }];
        for (i, view) in views.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry {
                binding: i as u32 + 1,
                resource: wgpu::BindingResource::TextureView(view),
            });
        }
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("grotto material"),
            layout,
            entries: &entries,
        });
        GpuMaterial {
            kind,
            group,
            reflection,
            cutout,
        }
    }
}

fn flag(b: bool) -> f32 {
    if b { 1.0 } else { 0.0 }
}

/// The textures a material reads, with how it reads each.
fn textures_of(desc: &MaterialDesc) -> Vec<(ResourceId, Usage)> {
    let mut out = Vec::new();
    let surface = |s: &SurfaceDesc, out: &mut Vec<(ResourceId, Usage)>| {
        out.extend(s.albedo.map(|id| (id, Usage::Colour)));
        out.extend(s.normal.map(|id| (id, Usage::Normal)));
    };
    match desc {
        MaterialDesc::Triplanar(s) => surface(s, &mut out),
        MaterialDesc::Cave(c) => {
            for s in [&c.ceiling, &c.floor, &c.wall] {
                surface(s, &mut out);
            }
            out.extend(c.layers.map(|id| (id, Usage::Colour)));
            out.extend(c.caustics.map(|id| (id, Usage::Data)));
            out.extend(c.moisture.map(|id| (id, Usage::Data)));
        }
        MaterialDesc::Terrain(t) => {
            out.push((t.altitude, Usage::Colour));
            out.push((t.steep, Usage::Colour));
            if let Some(s) = &t.detail {
                surface(s, &mut out);
            }
        }
        MaterialDesc::Water(w) => {
            out.extend(w.ripples.map(|id| (id, Usage::Data)));
            if let Reflection::Cube(id) = w.reflection {
                out.push((id, Usage::Cube));
            }
        }
    }
    out
}
