//! Meshes as glTF 2.0, written with `gltf-json`: `.gltf` with a `.bin` beside it, or one `.glb`.
//!
//! One buffer holds, in order and 4-byte aligned: positions, normals, UVs (each `f32`, tightly
//! packed, one buffer view each), the `u32` indices, then the PNG of an optional base-colour
//! texture. Positions carry the accessor min/max the specification requires. Normals are
//! re-normalised (a zero normal becomes +Y) so readers that check unit length accept them. A mesh
//! without UVs gets a box projection: each vertex is projected along the major axis of its normal
//! onto the mesh's bounding box, in `[0, 1]`. A mesh with no triangles exports as a scene whose one
//! node has no mesh (glTF forbids empty accessors).
//!
//! The output is deterministic: the same mesh and material give the same bytes. The document
//! carries no name taken from its file, so `grotto run` (which numbers outputs) and `grotto
//! render` (which names them) write byte-identical meshes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use grotto_runtime::field::Mesh;

use crate::texture::{Image, encode_png};
use crate::{EncodeError, ExportError, write_atomic};

/// An optional material: PBR metallic-roughness with an optional base-colour texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Embedded as an 8-bit PNG (grey, RGB or RGBA as its channels say).
    pub base_color: Option<Image>,
    pub metallic: f32,
    pub roughness: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: "grotto".into(),
            base_color: None,
            metallic: 0.0,
            roughness: 1.0,
        }
    }
}

/// The two glTF containers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Container {
    /// JSON `.gltf` plus a `.bin` with the same stem.
    Separate,
    /// One binary `.glb`.
    Binary,
}

/// A glTF document and the one buffer it refers to.
#[derive(Debug)]
pub struct Document {
    pub root: json::Root,
    pub buffer: Vec<u8>,
}

fn pad4(buf: &mut Vec<u8>, with: u8) {
    while !buf.len().is_multiple_of(4) {
        buf.push(with);
    }
}

fn floats<const N: usize>(buf: &mut Vec<u8>, items: &[[f32; N]]) -> (usize, usize) {
    pad4(buf, 0);
    let start = buf.len();
    for v in items {
        for c in v {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    (start, buf.len() - start)
}

fn unit(n: [f32; 3]) -> [f32; 3] {
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len.is_finite() && len > 1e-12 {
        n.map(|c| c / len)
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// Per-vertex UVs by box projection onto the mesh's bounds.
pub fn box_uvs(mesh: &Mesh) -> Vec<[f32; 2]> {
    let (lo, hi) = bounds(&mesh.positions);
    let span = [0, 1, 2].map(|a| (hi[a] - lo[a]).max(1e-12));
    let t = |p: &[f32; 3], a: usize| (p[a] - lo[a]) / span[a];
    mesh.positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| {
            let (ax, ay, az) = (n[0].abs(), n[1].abs(), n[2].abs());
            if ax >= ay && ax >= az {
                [t(p, 2), 1.0 - t(p, 1)]
            } else if ay >= az {
                [t(p, 0), t(p, 2)]
            } else {
                [t(p, 0), 1.0 - t(p, 1)]
            }
        })
        .collect()
}

fn bounds(points: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

fn view(
    root: &mut json::Root,
    buffer: json::Index<json::Buffer>,
    (offset, len): (usize, usize),
    target: Option<json::buffer::Target>,
) -> json::Index<json::buffer::View> {
    root.push(json::buffer::View {
        buffer,
        byte_length: USize64::from(len),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        extensions: None,
        extras: Default::default(),
        name: None,
        target: target.map(Valid),
    })
}

fn accessor(
    root: &mut json::Root,
    view: json::Index<json::buffer::View>,
    count: usize,
    component: json::accessor::ComponentType,
    type_: json::accessor::Type,
    min_max: Option<(Vec<f32>, Vec<f32>)>,
) -> json::Index<json::Accessor> {
    let (min, max) = match min_max {
        Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
        None => (None, None),
    };
    root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    })
}

/// Builds the glTF document of `mesh`; `bin_uri` is the buffer's file name for the separate
/// container (`None` for `.glb`).
pub fn document(
    mesh: &Mesh,
    material: Option<&Material>,
    bin_uri: Option<String>,
) -> Result<Document, EncodeError> {
    use json::accessor::{ComponentType, Type};
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("Grotto {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut buf = Vec::new();
    let vertices = mesh.positions.len();
    let usable = !mesh.indices.is_empty()
        && vertices > 0
        && mesh.normals.len() == vertices
        && mesh.indices.iter().all(|&i| (i as usize) < vertices);
    if !mesh.indices.is_empty() && !usable {
        return Err(EncodeError::MalformedMesh);
    }
    let mut node = json::Node::default();
    if usable {
        let normals: Vec<[f32; 3]> = mesh.normals.iter().map(|n| unit(*n)).collect();
        let uvs = if mesh.uvs.len() == vertices {
            mesh.uvs.clone()
        } else {
            box_uvs(mesh)
        };
        let pos_range = floats(&mut buf, &mesh.positions);
        let nrm_range = floats(&mut buf, &normals);
        let uv_range = floats(&mut buf, &uvs);
        pad4(&mut buf, 0);
        let idx_start = buf.len();
        for i in &mesh.indices {
            buf.extend_from_slice(&i.to_le_bytes());
        }
        let idx_range = (idx_start, buf.len() - idx_start);
        let image_range = match material.and_then(|m| m.base_color.as_ref()) {
            Some(img) => {
                let png = encode_png(img, false)?;
                pad4(&mut buf, 0);
                let start = buf.len();
                buf.extend_from_slice(&png);
                Some((start, png.len()))
            }
            None => None,
        };
        pad4(&mut buf, 0);
        let buffer = root.push(json::Buffer {
            byte_length: USize64::from(buf.len()),
            extensions: None,
            extras: Default::default(),
            name: None,
            uri: bin_uri,
        });
        let array = Some(json::buffer::Target::ArrayBuffer);
        let (lo, hi) = bounds(&mesh.positions);
        let v = view(&mut root, buffer, pos_range, array);
        let positions = accessor(
            &mut root,
            v,
            vertices,
            ComponentType::F32,
            Type::Vec3,
            Some((lo.to_vec(), hi.to_vec())),
        );
        let v = view(&mut root, buffer, nrm_range, array);
        let normals = accessor(&mut root, v, vertices, ComponentType::F32, Type::Vec3, None);
        let v = view(&mut root, buffer, uv_range, array);
        let texcoords = accessor(&mut root, v, vertices, ComponentType::F32, Type::Vec2, None);
        let v = view(
            &mut root,
            buffer,
            idx_range,
            Some(json::buffer::Target::ElementArrayBuffer),
        );
        let indices = accessor(
            &mut root,
            v,
            mesh.indices.len(),
            ComponentType::U32,
            Type::Scalar,
            None,
        );
        let material = material.map(|m| {
            let texture = image_range.map(|range| {
                let v = view(&mut root, buffer, range, None);
                let image = root.push(json::Image {
                    buffer_view: Some(v),
                    mime_type: Some(json::image::MimeType("image/png".into())),
                    name: None,
                    uri: None,
                    extensions: None,
                    extras: Default::default(),
                });
                let sampler = root.push(json::texture::Sampler {
                    wrap_s: Valid(json::texture::WrappingMode::Repeat),
                    wrap_t: Valid(json::texture::WrappingMode::Repeat),
                    ..Default::default()
                });
                let texture = root.push(json::Texture {
                    sampler: Some(sampler),
                    source: image,
                    name: None,
                    extensions: None,
                    extras: Default::default(),
                });
                json::texture::Info {
                    index: texture,
                    tex_coord: 0,
                    extensions: None,
                    extras: Default::default(),
                }
            });
            root.push(json::Material {
                name: Some(m.name.clone()),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_texture: texture,
                    metallic_factor: json::material::StrengthFactor(m.metallic.clamp(0.0, 1.0)),
                    roughness_factor: json::material::StrengthFactor(m.roughness.clamp(0.0, 1.0)),
                    ..Default::default()
                },
                ..Default::default()
            })
        });
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), positions);
        attributes.insert(Valid(json::mesh::Semantic::Normals), normals);
        attributes.insert(Valid(json::mesh::Semantic::TexCoords(0)), texcoords);
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: None,
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material,
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        node.mesh = Some(mesh);
    }
    let node = root.push(node);
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: vec![node],
    });
    root.scene = Some(scene);
    Ok(Document { root, buffer: buf })
}

/// The `.glb` bytes of a document built without a buffer URI.
pub fn glb_bytes(doc: &Document) -> Result<Vec<u8>, EncodeError> {
    let mut json = json::serialize::to_vec(&doc.root).map_err(EncodeError::Json)?;
    pad4(&mut json, b' ');
    let bin_chunk = if doc.buffer.is_empty() {
        0
    } else {
        8 + doc.buffer.len()
    };
    let total = 12 + 8 + json.len() + bin_chunk;
    let total = u32::try_from(total).map_err(|_| EncodeError::TooLargeForGlb {
        bytes: total as u64,
    })?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !doc.buffer.is_empty() {
        out.extend_from_slice(&(doc.buffer.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&doc.buffer);
    }
    Ok(out)
}

fn encode(path: &Path) -> impl Fn(EncodeError) -> ExportError + '_ {
    move |source| ExportError::Encode {
        path: path.to_path_buf(),
        source,
    }
}

/// A file name as a relative URI reference: bytes outside RFC 3986's unreserved set are
/// percent-encoded.
fn uri_escape(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Writes `mesh` as `stem.glb`, or as `stem.gltf` + `stem.bin`; returns the paths written.
pub fn export_mesh(
    mesh: &Mesh,
    stem: &Path,
    material: Option<&Material>,
    container: Container,
) -> Result<Vec<PathBuf>, ExportError> {
    let with_ext = |ext: &str| {
        let mut s = stem.as_os_str().to_os_string();
        s.push(ext);
        PathBuf::from(s)
    };
    match container {
        Container::Binary => {
            let path = with_ext(".glb");
            let doc = document(mesh, material, None).map_err(encode(&path))?;
            write_atomic(&path, &glb_bytes(&doc).map_err(encode(&path))?)?;
            Ok(vec![path])
        }
        Container::Separate => {
            let path = with_ext(".gltf");
            let bin = with_ext(".bin");
            let bin_name = bin
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let doc =
                document(mesh, material, Some(uri_escape(&bin_name))).map_err(encode(&path))?;
            let text = json::serialize::to_string_pretty(&doc.root)
                .map_err(|e| encode(&path)(EncodeError::Json(e)))?;
            let mut written = Vec::new();
            if !doc.buffer.is_empty() {
                write_atomic(&bin, &doc.buffer)?;
                written.push(bin);
            }
            write_atomic(&path, text.as_bytes())?;
            written.insert(0, path);
            Ok(written)
        }
    }
}
