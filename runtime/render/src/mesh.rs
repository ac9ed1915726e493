//! Meshes on the GPU: checked (whole triangles, every index in range, buffers the device can
//! hold), interleaved as position + normal, uploaded once; and the wireframe's edge list, built
//! the first time a wireframe of the mesh is drawn.
//!
//! A mesh is user data (a program may make any mesh its limits allow), so a broken one is
//! reported as a [`MeshError`] and drawn as nothing, never a panic.

use glam::Vec3;
use grotto_runtime::field::Mesh;
use wgpu::util::DeviceExt;

use crate::uniforms::MeshVertex;

/// Why a mesh cannot be drawn.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MeshError {
    /// The index count is not a multiple of 3.
    IndexCount { indices: usize },
    /// Index `value` at position `at` is not below the vertex count.
    IndexOutOfRange {
        at: usize,
        value: u32,
        vertices: usize,
    },
    /// A buffer of `bytes` is larger than the device allows (`max` bytes).
    TooBig { bytes: u64, max: u64 },
}

impl core::fmt::Display for MeshError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MeshError::IndexCount { indices } => {
                write!(f, "{indices} indices is not a whole number of triangles")
            }
            MeshError::IndexOutOfRange {
                at,
                value,
                vertices,
            } => write!(
                f,
                "index {value} at {at} is out of range ({vertices} vertices)"
            ),
            MeshError::TooBig { bytes, max } => write!(
                f,
                "the mesh needs a {bytes}-byte buffer, the GPU allows {max}"
            ),
        }
    }
}

impl std::error::Error for MeshError {}

/// Bounds of a mesh: the smallest box around its finite positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    /// The bounds of the finite points among `points`; `None` when there are none.
    pub fn of(points: &[[f32; 3]]) -> Option<Self> {
        let mut finite = points
            .iter()
            .map(|&p| Vec3::from(p))
            .filter(|p| p.is_finite());
        let first = finite.next()?;
        let (min, max) = finite.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        Some(Bounds { min, max })
    }
}

/// What is uploaded for a mesh: interleaved vertices, the indices, the bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedMesh {
    pub vertices: Vec<MeshVertex>,
    pub indices: Vec<u32>,
    /// `None` for a mesh without a finite position.
    pub bounds: Option<Bounds>,
}

/// Checks `mesh` (whole triangles, every index in range) and interleaves it. A mesh whose normal
/// count does not match its positions gets area-weighted normals instead (the sum of the
/// adjacent triangles' cross products, normalised), so a mesh with no normals still shades.
pub fn prepare_mesh(mesh: &Mesh) -> Result<PreparedMesh, MeshError> {
    check_indices(&mesh.indices, mesh.positions.len())?;
    let computed;
    let normals = if mesh.normals.len() == mesh.positions.len() {
        &mesh.normals
    } else {
        computed = area_normals(&mesh.positions, &mesh.indices);
        &computed
    };
    let vertices = mesh
        .positions
        .iter()
        .zip(normals)
        .map(|(p, n)| [p[0], p[1], p[2], n[0], n[1], n[2]])
        .collect();
    Ok(PreparedMesh {
        vertices,
        indices: mesh.indices.clone(),
        bounds: Bounds::of(&mesh.positions),
    })
}

/// Whole triangles, every index below `vertices`.
pub fn check_indices(indices: &[u32], vertices: usize) -> Result<(), MeshError> {
    if !indices.len().is_multiple_of(3) {
        return Err(MeshError::IndexCount {
            indices: indices.len(),
        });
    }
    match indices
        .iter()
        .enumerate()
        .find(|&(_, &i)| i as usize >= vertices)
    {
        Some((at, &value)) => Err(MeshError::IndexOutOfRange {
            at,
            value,
            vertices,
        }),
        None => Ok(()),
    }
}

/// Area-weighted vertex normals; indices must be in range.
fn area_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut sum = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
        let [pa, pb, pc] = [a, b, c].map(|i| Vec3::from(positions[i]));
        let n = (pb - pa).cross(pc - pa);
        for i in [a, b, c] {
            sum[i] += n;
        }
    }
    sum.into_iter()
        .map(|n| n.normalize_or(Vec3::Y).to_array())
        .collect()
}

/// The wireframe's line list: every edge of every triangle once, as index pairs `(lo, hi)` in
/// ascending order. Shared edges are drawn once (half the lines of a closed mesh), and the
/// boundary edges of open meshes are kept. Sorting makes the output deterministic.
pub fn edge_indices(indices: &[u32]) -> Vec<u32> {
    let mut edges: Vec<u64> = indices
        .chunks_exact(3)
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (u64::from(a.min(b)) << 32) | u64::from(a.max(b)))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
        .into_iter()
        .flat_map(|e| [(e >> 32) as u32, e as u32])
        .collect()
}

/// A mesh on the GPU.
#[derive(Debug)]
pub struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    pub vertex_count: u32,
    pub bounds: Option<Bounds>,
    /// The wireframe's line indices and their count, once asked for.
    pub edges: Option<(wgpu::Buffer, u32)>,
}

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
    /// Checks, interleaves and uploads `mesh`.
    pub fn upload(device: &wgpu::Device, mesh: &Mesh, label: &str) -> Result<Self, MeshError> {
        let prepared = prepare_mesh(mesh)?;
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&prepared.vertices);
        let index_bytes: &[u8] = bytemuck::cast_slice(&prepared.indices);
        check_size(device, vertex_bytes.len())?;
        check_size(device, index_bytes.len())?;
        let index_count = count_u32(prepared.indices.len(), device)?;
        let vertex_count = count_u32(prepared.vertices.len(), device)?;
        // Zero-sized buffers are invalid: an empty mesh gets one unused vertex and index.
        let (vertex_bytes, index_bytes) = if index_count == 0 || vertex_count == 0 {
            (&[0u8; 24][..], &[0u8; 4][..])
        } else {
            (vertex_bytes, index_bytes)
        };
        let buffer = |contents, usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        Ok(GpuMesh {
            vertices: buffer(vertex_bytes, wgpu::BufferUsages::VERTEX),
            indices: buffer(index_bytes, wgpu::BufferUsages::INDEX),
            index_count: if vertex_count == 0 { 0 } else { index_count },
            vertex_count,
            bounds: prepared.bounds,
            edges: None,
        })
    }

    /// Builds and uploads the wireframe's edge list of `mesh` (the mesh this was uploaded from).
    pub fn build_edges(&mut self, device: &wgpu::Device, mesh: &Mesh) -> Result<(), MeshError> {
        let edges = edge_indices(&mesh.indices);
        let bytes: &[u8] = bytemuck::cast_slice(&edges);
        check_size(device, bytes.len())?;
        let count = count_u32(edges.len(), device)?;
        let bytes = if count == 0 { &[0u8; 4][..] } else { bytes };
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("grotto edges"),
            contents: bytes,
            usage: wgpu::BufferUsages::INDEX,
        });
        self.edges = Some((buffer, count));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Mesh {
        Mesh {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
            normals: vec![],
            uvs: vec![],
            indices: vec![0, 1, 2, 2, 1, 3],
        }
    }

    #[test]
    fn prepare_fills_in_missing_normals() {
        let p = prepare_mesh(&quad()).unwrap();
        assert_eq!(p.vertices.len(), 4);
        assert!(p.vertices.iter().all(|v| v[3..] == [0.0, 0.0, 1.0]));
        assert_eq!(p.bounds.unwrap().max, Vec3::new(1.0, 1.0, 0.0));
    }

    #[test]
    fn prepare_rejects_broken_meshes() {
        let mut m = quad();
        m.indices.push(0);
        assert_eq!(prepare_mesh(&m), Err(MeshError::IndexCount { indices: 7 }));
        let mut m = quad();
        m.indices[4] = 4;
        assert_eq!(
            prepare_mesh(&m),
            Err(MeshError::IndexOutOfRange {
                at: 4,
                value: 4,
                vertices: 4
            })
        );
        let empty = prepare_mesh(&Mesh::default()).unwrap();
        assert!(empty.vertices.is_empty() && empty.bounds.is_none());
    }

    #[test]
    fn edges_are_unique_and_keep_the_border() {
        // Two triangles sharing the edge 1–2: 5 edges, the shared one once.
        assert_eq!(
            edge_indices(&quad().indices),
            vec![0, 1, 0, 2, 1, 2, 1, 3, 2, 3]
        );
        assert_eq!(
            edge_indices(&[4, 4, 5]),
            vec![4, 5],
            "degenerate edges dropped"
        );
        // A closed surface has E = 3F/2 (tetrahedron: 4 faces, 6 edges).
        let tet = [0, 1, 2, 0, 3, 1, 1, 3, 2, 2, 3, 0];
        assert_eq!(edge_indices(&tet).len(), 2 * 6);
    }
}
