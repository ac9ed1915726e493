//! Terrain (G7, thesis §3.14): a height map displaces a regular grid of triangles.
//!
//! Sample `(i, j)` of a `w × h` map becomes the vertex `(i / n, s·H(i, j), j / n)`, with `n` the
//! map's larger side (the units of the volume meshes) and `s` the height scale; y is up, as in
//! the thesis. Its UV is `(i / w, j / h)`, the runtime's sample coordinate, so a texture made at
//! any resolution lands on the same spot. Each grid square gives two triangles, counter-clockwise
//! seen from above: `2·(w − 1)·(h − 1)` triangles, `w·h` vertices.
//!
//! The gradient normals are those of the height field by central differences with wrap (eq. 3.6
//! in 2D; generated maps tile, so the border samples see the other side):
//! `n = nor(−s·n/2·(H(i+1, j) − H(i−1, j)), 1, −s·n/2·(H(i, j+1) − H(i, j−1)))`.

use crate::exec::ExecError;
use crate::field::{Field, Mesh};
#[cfg(feature = "fast")]
use crate::ops::def::new_vec;
use crate::par::Par;

use super::around;
use super::normals::{NormalMode, apply, normalised};

/// Triangles of the terrain of a `w × h` map.
pub fn triangle_count(w: u64, h: u64) -> u64 {
    2 * w.saturating_sub(1) * h.saturating_sub(1)
}

/// The terrain mesh of `map` (read as grey). With `fast`, computed in blocks of rows on `par`'s
/// threads (the same values whatever the thread count: each vertex and quad depends only on its
/// position); without it, on one thread.
pub fn terrain(
    map: &Field,
    scale: f32,
    mode: NormalMode,
    par: &Par<'_>,
) -> Result<Mesh, ExecError> {
    #[cfg(feature = "fast")]
    return terrain_parallel(map, scale, mode, par);
    #[cfg(not(feature = "fast"))]
    {
        let _ = par;
        terrain_serial(map, scale, mode)
    }
}

/// [`terrain`] on one thread, a vertex at a time (the build without `fast`: far less code).
#[cfg(not(feature = "fast"))]
fn terrain_serial(map: &Field, scale: f32, mode: NormalMode) -> Result<Mesh, ExecError> {
    let oom = super::super::def::oom;
    let v = Vertices::new(map, scale);
    let (w, h) = (v.w, v.h);
    let mut mesh = Mesh::default();
    let count = w * h;
    mesh.positions.try_reserve_exact(count).map_err(|_| oom())?;
    mesh.normals.try_reserve_exact(count).map_err(|_| oom())?;
    mesh.uvs.try_reserve_exact(count).map_err(|_| oom())?;
    for j in 0..h {
        for i in 0..w {
            mesh.positions.push(v.position(i, j));
            mesh.uvs.push(v.uv(i, j));
            mesh.normals.push(v.normal(i, j));
        }
    }
    let tris = triangle_count(w as u64, h as u64) as usize;
    mesh.indices
        .try_reserve_exact(3 * tris)
        .map_err(|_| oom())?;
    for j in 0..h.saturating_sub(1) {
        for i in 0..w - 1 {
            mesh.indices.extend_from_slice(&quad(w, i, j));
        }
    }
    apply(&mut mesh, mode)?;
    Ok(mesh)
}

/// [`terrain`] in blocks of rows.
#[cfg(feature = "fast")]
fn terrain_parallel(
    map: &Field,
    scale: f32,
    mode: NormalMode,
    par: &Par<'_>,
) -> Result<Mesh, ExecError> {
    let s = map.shape();
    let (w, h) = (s.width().max(1) as usize, s.height().max(1) as usize);
    let v = Vertices::new(map, scale);
    // About 4096 vertices per block.
    let rows = (4096 / w).max(1);
    let count = w * h;
    let mut mesh = Mesh {
        positions: new_vec(par, count, rows * w, [0.0; 3], |b, block| {
            grid(w, b * rows, block, |i, j, p: &mut [f32; 3]| {
                *p = v.position(i, j)
            });
        })?,
        uvs: new_vec(par, count, rows * w, [0.0; 2], |b, block| {
            grid(w, b * rows, block, |i, j, uv: &mut [f32; 2]| {
                *uv = v.uv(i, j)
            });
        })?,
        normals: new_vec(par, count, rows * w, [0.0; 3], |b, block| {
            grid(w, b * rows, block, |i, j, n: &mut [f32; 3]| {
                *n = v.normal(i, j)
            });
        })?,
        ..Mesh::default()
    };
    // Two triangles per grid square, six indices per square, `w − 1` squares per row.
    let quads = w - 1;
    let tris = triangle_count(w as u64, h as u64) as usize;
    mesh.indices = new_vec(par, 3 * tris, rows * 6 * quads, 0u32, |b, block| {
        for (r, row) in block.chunks_mut((6 * quads).max(1)).enumerate() {
            for (i, q) in row.chunks_exact_mut(6).enumerate() {
                q.copy_from_slice(&quad(w, i, b * rows + r));
            }
        }
    })?;
    apply(&mut mesh, mode)?;
    Ok(mesh)
}

/// The values of the vertex of each sample (see the module docs), one definition for both loops.
struct Vertices<'a> {
    map: &'a Field,
    w: usize,
    h: usize,
    ch: usize,
    /// The map's larger side.
    n: f32,
    scale: f32,
}

impl<'a> Vertices<'a> {
    fn new(map: &'a Field, scale: f32) -> Self {
        let s = map.shape();
        let (w, h) = (s.width().max(1) as usize, s.height().max(1) as usize);
        Vertices {
            map,
            w,
            h,
            ch: usize::from(s.channels),
            n: w.max(h) as f32,
            scale,
        }
    }

    #[inline]
    fn height(&self, i: usize, j: usize) -> f32 {
        self.map.grey_at((j * self.w + i) * self.ch)
    }

    #[inline]
    fn position(&self, i: usize, j: usize) -> [f32; 3] {
        let n = self.n;
        [i as f32 / n, self.scale * self.height(i, j), j as f32 / n]
    }

    #[inline]
    fn uv(&self, i: usize, j: usize) -> [f32; 2] {
        [i as f32 / self.w as f32, j as f32 / self.h as f32]
    }

    #[inline]
    fn normal(&self, i: usize, j: usize) -> [f32; 3] {
        let half = self.scale * self.n * 0.5;
        let ((im, ip), (jm, jp)) = (around(i, self.w), around(j, self.h));
        let g = [
            -half * (self.height(ip, j) - self.height(im, j)),
            1.0,
            -half * (self.height(i, jp) - self.height(i, jm)),
        ];
        normalised(g).unwrap_or([0.0, 1.0, 0.0])
    }
}

/// The six indices of grid square `(i, j)` of a grid `w` vertices wide: two triangles,
/// counter-clockwise seen from above.
#[inline]
fn quad(w: usize, i: usize, j: usize) -> [u32; 6] {
    let a = (j * w + i) as u32;
    let b = a + w as u32;
    let (c, d) = (a + 1, b + 1);
    [a, b, c, c, b, d]
}

/// Calls `f(i, j, value)` for each value of a block of whole rows of `w` values, the first of
/// them row `first`.
#[cfg(feature = "fast")]
fn grid<T>(w: usize, first: usize, block: &mut [T], f: impl Fn(usize, usize, &mut T)) {
    for (r, row) in block.chunks_mut(w).enumerate() {
        for (i, v) in row.iter_mut().enumerate() {
            f(i, first + r, v);
        }
    }
}
