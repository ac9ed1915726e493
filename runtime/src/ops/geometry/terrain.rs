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
    let s = map.shape();
    let (w, h) = (s.width() as usize, s.height() as usize);
    let ch = usize::from(s.channels);
    let height = |i: usize, j: usize| map.grey_at((j * w + i) * ch);
    let n = w.max(h) as f32;
    let mut mesh = Mesh::default();
    let count = w * h;
    mesh.positions.try_reserve_exact(count).map_err(|_| oom())?;
    mesh.normals.try_reserve_exact(count).map_err(|_| oom())?;
    mesh.uvs.try_reserve_exact(count).map_err(|_| oom())?;
    let half = scale * n * 0.5;
    for j in 0..h {
        let (jm, jp) = (
            if j == 0 { h - 1 } else { j - 1 },
            if j + 1 == h { 0 } else { j + 1 },
        );
        for i in 0..w {
            let (im, ip) = (
                if i == 0 { w - 1 } else { i - 1 },
                if i + 1 == w { 0 } else { i + 1 },
            );
            mesh.positions
                .push([i as f32 / n, scale * height(i, j), j as f32 / n]);
            mesh.uvs.push([i as f32 / w as f32, j as f32 / h as f32]);
            let g = [
                -half * (height(ip, j) - height(im, j)),
                1.0,
                -half * (height(i, jp) - height(i, jm)),
            ];
            mesh.normals.push(normalised(g).unwrap_or([0.0, 1.0, 0.0]));
        }
    }
    let tris = triangle_count(w as u64, h as u64) as usize;
    mesh.indices
        .try_reserve_exact(3 * tris)
        .map_err(|_| oom())?;
    for j in 0..h.saturating_sub(1) {
        for i in 0..w - 1 {
            let a = (j * w + i) as u32;
            let b = a + w as u32;
            let (c, d) = (a + 1, b + 1);
            mesh.indices.extend_from_slice(&[a, b, c, c, b, d]);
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
    let ch = usize::from(s.channels);
    let height = |i: usize, j: usize| map.grey_at((j * w + i) * ch);
    let n = w.max(h) as f32;
    let half = scale * n * 0.5;
    // About 4096 vertices per block.
    let rows = (4096 / w).max(1);
    let count = w * h;
    let mut mesh = Mesh {
        positions: new_vec(par, count, rows * w, [0.0; 3], |b, block| {
            grid(w, b * rows, block, |i, j, v: &mut [f32; 3]| {
                *v = [i as f32 / n, scale * height(i, j), j as f32 / n];
            });
        })?,
        uvs: new_vec(par, count, rows * w, [0.0; 2], |b, block| {
            grid(w, b * rows, block, |i, j, v: &mut [f32; 2]| {
                *v = [i as f32 / w as f32, j as f32 / h as f32];
            });
        })?,
        normals: new_vec(par, count, rows * w, [0.0; 3], |b, block| {
            grid(w, b * rows, block, |i, j, v: &mut [f32; 3]| {
                let (im, ip) = (
                    if i == 0 { w - 1 } else { i - 1 },
                    if i + 1 == w { 0 } else { i + 1 },
                );
                let (jm, jp) = (
                    if j == 0 { h - 1 } else { j - 1 },
                    if j + 1 == h { 0 } else { j + 1 },
                );
                let g = [
                    -half * (height(ip, j) - height(im, j)),
                    1.0,
                    -half * (height(i, jp) - height(i, jm)),
                ];
                *v = normalised(g).unwrap_or([0.0, 1.0, 0.0]);
            });
        })?,
        ..Mesh::default()
    };
    // Two triangles per grid square, six indices per square, `w − 1` squares per row.
    let quads = w - 1;
    let tris = triangle_count(w as u64, h as u64) as usize;
    mesh.indices = new_vec(par, 3 * tris, rows * 6 * quads, 0u32, |b, block| {
        for (r, row) in block.chunks_mut((6 * quads).max(1)).enumerate() {
            let j = b * rows + r;
            for (i, q) in row.chunks_exact_mut(6).enumerate() {
                let a = (j * w + i) as u32;
                let b = a + w as u32;
                let (c, d) = (a + 1, b + 1);
                q.copy_from_slice(&[a, b, c, c, b, d]);
            }
        }
    })?;
    apply(&mut mesh, mode)?;
    Ok(mesh)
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
