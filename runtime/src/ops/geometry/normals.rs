//! Vertex normals (G6, thesis §3.6.6), each selectable by a mesh operator's `normals` parameter.
//!
//! Every mesh operator first builds its welded mesh with *gradient* normals (eq. 3.6, the thesis's
//! preferred kind, smooth even across marching tetrahedra's slivers); the other modes replace
//! them here, and fall back to the gradient normal wherever their own sum vanishes (a vertex
//! whose triangles are all degenerate), so no normal is ever zero or NaN:
//! - **Face**: flat shading. One normal per triangle cannot live on a shared vertex, so the mesh
//!   is unwelded: every triangle gets its own three vertices carrying its face normal.
//! - **Average** (eq. 3.5): `n = nor(Σ n̄ᵢ)` over the unit normals of the vertex's triangles.
//! - **Area** (eq. 3.4): `n = nor(Σ n̄ᵢ·sᵢ)`; the cross product of two edges is `2·s·n̄`, so the
//!   sum of raw cross products is the same direction.
//!
//! Sums run in triangle order, so the result does not depend on the thread count.

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::Mesh;

/// The `normals` parameter: per face, averaged, area-weighted, or from the density gradient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalMode {
    Face,
    Average,
    Area,
    Gradient,
}

impl NormalMode {
    /// From the parameter lane (an enum index; out-of-range values are the default).
    pub fn from_lane(v: f32) -> Self {
        match v as u32 {
            0 => NormalMode::Face,
            1 => NormalMode::Average,
            2 => NormalMode::Area,
            _ => NormalMode::Gradient,
        }
    }
}

#[inline]
fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `v / |v|`, or `None` when `v` is zero or not finite.
#[inline]
pub fn normalised(v: [f32; 3]) -> Option<[f32; 3]> {
    let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if l2 > 0.0 && l2.is_finite() {
        let l = libm::sqrtf(l2);
        Some([v[0] / l, v[1] / l, v[2] / l])
    } else {
        None
    }
}

/// Twice the area times the unit normal of triangle `t` (counter-clockwise seen from its front).
#[inline]
pub fn face_cross(mesh: &Mesh, t: &[u32]) -> [f32; 3] {
    let p = |k: usize| mesh.positions[t[k] as usize];
    cross(sub(p(1), p(0)), sub(p(2), p(0)))
}

/// Replaces the mesh's gradient normals according to `mode`.
pub fn apply(mesh: &mut Mesh, mode: NormalMode) -> Result<(), ExecError> {
    match mode {
        NormalMode::Gradient => Ok(()),
        NormalMode::Average | NormalMode::Area => {
            smooth(mesh, mode == NormalMode::Area)?;
            Ok(())
        }
        NormalMode::Face => unweld(mesh),
    }
}

fn smooth(mesh: &mut Mesh, by_area: bool) -> Result<(), ExecError> {
    let mut sum: Vec<[f32; 3]> = Vec::new();
    sum.try_reserve_exact(mesh.positions.len())
        .map_err(|_| super::super::def::oom())?;
    sum.resize(mesh.positions.len(), [0.0; 3]);
    for t in mesh.indices.chunks_exact(3) {
        let c = face_cross(mesh, t);
        let n = if by_area {
            c
        } else {
            match normalised(c) {
                Some(n) => n,
                None => continue,
            }
        };
        for &i in t {
            let s = &mut sum[i as usize];
            *s = [s[0] + n[0], s[1] + n[1], s[2] + n[2]];
        }
    }
    for (n, s) in mesh.normals.iter_mut().zip(&sum) {
        if let Some(v) = normalised(*s) {
            *n = v;
        }
    }
    Ok(())
}

/// Flat shading: three fresh vertices per triangle, each with the face normal (or, for a
/// degenerate triangle, its first vertex's gradient normal).
fn unweld(mesh: &mut Mesh) -> Result<(), ExecError> {
    let oom = super::super::def::oom;
    let n = mesh.indices.len();
    let mut flat = Mesh::default();
    flat.positions.try_reserve_exact(n).map_err(|_| oom())?;
    flat.normals.try_reserve_exact(n).map_err(|_| oom())?;
    flat.indices.try_reserve_exact(n).map_err(|_| oom())?;
    if !mesh.uvs.is_empty() {
        flat.uvs.try_reserve_exact(n).map_err(|_| oom())?;
    }
    for t in mesh.indices.chunks_exact(3) {
        let normal = normalised(face_cross(mesh, t)).unwrap_or(mesh.normals[t[0] as usize]);
        for &i in t {
            flat.indices.push(flat.positions.len() as u32);
            flat.positions.push(mesh.positions[i as usize]);
            flat.normals.push(normal);
            if let Some(uv) = mesh.uvs.get(i as usize) {
                flat.uvs.push(*uv);
            }
        }
    }
    *mesh = flat;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    /// A unit square in the xy plane as two triangles, facing +z, with a bent-up copy of one
    /// corner so the modes differ.
    fn two_triangles() -> Mesh {
        Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 1.0],
            ],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            uvs: vec![],
            // (0, 1, 2) faces +z; (1, 3, 2) is tilted and twice as... see the asserts.
            indices: vec![0, 1, 2, 1, 3, 2],
        }
    }

    #[test]
    fn face_mode_unwelds_and_uses_face_normals() {
        let mut m = two_triangles();
        apply(&mut m, NormalMode::Face).unwrap();
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.indices, vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
        // (1,0,0) → (1,1,1) → (0,1,0): normal ∝ (0,1,1)×(−1,1,0) = (−1,−1,1).
        let s = 1.0 / libm::sqrtf(3.0);
        let n = m.normals[3];
        assert!((n[0] + s).abs() < 1e-6 && (n[1] + s).abs() < 1e-6 && (n[2] - s).abs() < 1e-6);
    }

    #[test]
    fn average_and_area_weight_differently() {
        let (mut avg, mut area) = (two_triangles(), two_triangles());
        apply(&mut avg, NormalMode::Average).unwrap();
        apply(&mut area, NormalMode::Area).unwrap();
        // Vertex 1 is shared: average of (0,0,1) and (−1,−1,1)/√3 vs cross products (0,0,1)
        // and (−1,−1,1) (the tilted triangle has area √3/2, the flat one 1/2).
        let s = 1.0 / libm::sqrtf(3.0);
        let expect = |v: [f32; 3]| normalised(v).unwrap();
        let close = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6);
        assert!(close(avg.normals[1], expect([-s, -s, 1.0 + s])));
        assert!(close(area.normals[1], expect([-1.0, -1.0, 2.0])));
        // Vertex 0 only touches the flat triangle.
        assert!(close(avg.normals[0], [0.0, 0.0, 1.0]));
    }

    #[test]
    fn degenerate_triangles_keep_the_gradient_normal() {
        let mut m = Mesh {
            positions: vec![[0.0; 3]; 3],
            normals: vec![[0.0, 1.0, 0.0]; 3],
            uvs: vec![],
            indices: vec![0, 1, 2],
        };
        apply(&mut m, NormalMode::Average).unwrap();
        assert_eq!(m.normals, vec![[0.0, 1.0, 0.0]; 3]);
        apply(&mut m, NormalMode::Face).unwrap();
        assert_eq!(m.normals, vec![[0.0, 1.0, 0.0]; 3]);
    }
}
