//! CPU-side meshes for the viewer: height maps as grid meshes (the runtime's own terrain
//! operator), and two demo meshes for tests and the example. Pure functions, no GPU; checking,
//! interleaving and the wireframe's edges are `grotto-render`'s.

use grotto_runtime::Field;
use grotto_runtime::field::Mesh;
use grotto_runtime::ops::{NormalMode, terrain};
use grotto_runtime::par::Par;

/// Height of a height map's 1.0 in the units of its grid (the grid spans [0, 1) along its
/// longer side): a map in [0, 1] becomes a relief a quarter as high as it is wide.
pub const HEIGHT_MAP_SCALE: f32 = 0.25;

/// Why a field cannot be shown as a height map.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MeshError {
    /// Height maps are 2D fields; this one has `dims` axes.
    NotTwoDimensional { dims: u8 },
    /// Height maps need at least 2 × 2 samples.
    TooSmall { width: u32, height: u32 },
    /// The runtime could not build the grid (out of memory).
    Build,
}

impl core::fmt::Display for MeshError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MeshError::NotTwoDimensional { dims } => {
                write!(f, "a height map must be a 2D field, not {dims}D")
            }
            MeshError::TooSmall { width, height } => {
                write!(
                    f,
                    "a height map needs at least 2 × 2 samples, not {width} × {height}"
                )
            }
            MeshError::Build => f.write_str("out of memory building the height map mesh"),
        }
    }
}

impl std::error::Error for MeshError {}

/// A lumpy ball extracted by the runtime's marching cubes from an `n³` density field: a test and
/// demo mesh with the runtime's own winding and normals. `None` if extraction refuses it.
pub fn lumpy_ball(n: usize) -> Option<Mesh> {
    use grotto_runtime::ops::{Extract, MC, extract};
    let density: Vec<f32> = (0..n * n * n)
        .map(|i| {
            let p = [i % n, (i / n) % n, i / (n * n)].map(|c| c as f32 / n as f32 - 0.5);
            let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            let lumps = 0.04 * (p[0] * 17.0).sin() * (p[1] * 13.0).sin() * (p[2] * 11.0).sin();
            (0.5 - (r - 0.35 + lumps) * 8.0).clamp(0.0, 1.0)
        })
        .collect();
    let job = Extract {
        density: &density,
        size: [n, n, n],
        threshold: 0.5,
        smooth: true,
        scheme: &MC,
        max_triangles: 1 << 22,
        max_vertices: 1 << 22,
    };
    extract(&job, &Par::SERIAL).ok()
}

/// A UV sphere of radius ½ around (½, ½, ½) with `2·stacks·slices` triangles, counter-clockwise
/// seen from outside, normals pointing out: a test and demo mesh.
pub fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
    let (stacks, slices) = (stacks.max(2), slices.max(3));
    let mut mesh = Mesh::default();
    for i in 0..=stacks {
        let theta = core::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = core::f32::consts::TAU * j as f32 / slices as f32;
            let n = [
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ];
            mesh.positions.push(n.map(|c| 0.5 + 0.5 * c));
            mesh.normals.push(n);
        }
    }
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * (slices + 1) + j;
            let b = a + slices + 1;
            mesh.indices
                .extend_from_slice(&[a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    mesh
}

/// The grid mesh of a 2D height field (read as grey, see [`Field::grey_at`]): the runtime's own
/// terrain operator (G7), so the viewer shows what the intro will build. Sample `(i, j)` of a
/// `w × h` map becomes `(i / n, height_scale · H(i, j), j / n)` with `n = max(w, h)`, y up; its
/// normal is the height's gradient by central differences with wrap,
/// `nor(−s·n/2·(H(i+1, j) − H(i−1, j)), 1, −s·n/2·(H(i, j+1) − H(i, j−1)))`;
/// `2·(w − 1)·(h − 1)` triangles.
pub fn height_map_mesh(field: &Field, height_scale: f32) -> Result<Mesh, MeshError> {
    let s = field.shape();
    if s.dims != 2 {
        return Err(MeshError::NotTwoDimensional { dims: s.dims });
    }
    if s.width() < 2 || s.height() < 2 {
        return Err(MeshError::TooSmall {
            width: s.width(),
            height: s.height(),
        });
    }
    terrain(field, height_scale, NormalMode::Gradient, &Par::SERIAL).map_err(|_| MeshError::Build)
}

#[cfg(test)]
mod tests {
    use super::*;
    use grotto_runtime::Shape;

    fn field(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Field {
        let data = (0..h)
            .flat_map(|j| (0..w).map(move |i| (i, j)))
            .map(|(i, j)| f(i, j));
        Field::from_vec(Shape::d2(w, h, 1), data.collect()).unwrap()
    }

    #[test]
    fn flat_map_is_a_flat_grid_facing_up() {
        use super::super::camera::Aabb;
        let mesh = height_map_mesh(&field(5, 3, |_, _| 0.5), 0.25).unwrap();
        assert_eq!(mesh.vertex_count(), 15);
        assert_eq!(mesh.triangle_count(), 2 * 4 * 2);
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert_eq!(p[1], 0.125);
            assert_eq!(*n, [0.0, 1.0, 0.0]);
        }
        // x and z span [0, (w − 1)/n] with n the larger side.
        let b = Aabb::from_points(&mesh.positions).unwrap();
        assert_eq!((b.min.x, b.max.x, b.min.z, b.max.z), (0.0, 0.8, 0.0, 0.4));
        // Counter-clockwise seen from above (+y): each face normal points up.
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] =
                [t[0], t[1], t[2]].map(|i| glam::Vec3::from(mesh.positions[i as usize]));
            assert!((b - a).cross(c - a).y > 0.0);
        }
    }

    #[test]
    fn a_slope_tilts_the_normals_downhill() {
        // Height rises along x (away from the wrap seam): normals lean toward −x.
        let mesh = height_map_mesh(&field(8, 8, |i, _| i as f32 / 8.0), 1.0).unwrap();
        let n = mesh.normals[8 * 3 + 4];
        assert!(n[0] < -0.1 && n[1] > 0.1 && n[2].abs() < 1e-6, "{n:?}");
        // Central differences: slope 1/8 per sample = 1 per unit, so n ∝ (−1, 1, 0).
        assert!((n[0] + n[1]).abs() < 1e-5, "{n:?}");
        let p = mesh.positions[8 * 3 + 4];
        assert_eq!(p, [0.5, 0.5, 0.375]);
    }

    #[test]
    fn height_maps_must_be_2d_and_big_enough() {
        let line = Field::try_new(Shape::new(1, [16, 1, 1], 1)).unwrap();
        assert_eq!(
            height_map_mesh(&line, 1.0),
            Err(MeshError::NotTwoDimensional { dims: 1 })
        );
        let vol = Field::try_new(Shape::new(3, [4, 4, 4], 1)).unwrap();
        assert_eq!(
            height_map_mesh(&vol, 1.0),
            Err(MeshError::NotTwoDimensional { dims: 3 })
        );
        assert_eq!(
            height_map_mesh(&field(1, 9, |_, _| 0.0), 1.0),
            Err(MeshError::TooSmall {
                width: 1,
                height: 9
            })
        );
    }

    #[test]
    fn colour_maps_are_read_as_grey() {
        let rgb = Field::from_vec(Shape::d2(2, 2, 3), vec![1.0; 12]).unwrap();
        let mesh = height_map_mesh(&rgb, 1.0).unwrap();
        assert!(mesh.positions.iter().all(|p| (p[1] - 1.0).abs() < 1e-6));
    }
}
