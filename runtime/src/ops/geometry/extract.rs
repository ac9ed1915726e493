//! Surface extraction: a density volume to a welded triangle mesh with gradient normals (G2–G6).
//!
//! **Cells.** Cell `(x, y, z)` spans samples `x..=x+1`, `y..=y+1`, `z..=z+1`, for
//! `x < w − 1` and so on: cells do not wrap, so a volume whose solid touches its boundary gives a
//! mesh that is open there. Inside is density ≥ T (G1).
//!
//! **Units.** A vertex at sample coordinates `(x, y, z)` is placed at `(x, y, z) / n`, where `n`
//! is the volume's largest axis — the runtime's "sample `i` sits at `i / n`" convention with one
//! scale for all axes, so shapes keep their proportions and a volume at twice the resolution gives
//! the same surface in the same place.
//!
//! **Vertices (G4, G5).** Every edge a triangle may use belongs to the sample at its lower end
//! (marching cubes uses the x, y and z edges of each sample, marching tetrahedra also the three
//! face diagonals and the main diagonal). A vertex is made once per crossing edge, at
//! `(1 − t)·Sa + t·Sb` with `t = (T − Ha)/(Hb − Ha)` kept within `[2⁻¹⁰, 1 − 2⁻¹⁰]` (so a sample
//! exactly at T cannot collapse triangles to a point; the edge midpoint with smoothing off), and
//! its index is kept in a per-layer array indexed by the owning sample. The triangles of a cell
//! read their vertices from those arrays: welding is an array lookup, O(n), no hash map and no
//! comparison of coordinates. Vertex normals come from the density gradient by central
//! differences with wrap (eq. 3.6) at both ends of the edge, interpolated with the same `t`, and
//! point out of the solid: `n = −g / |g|`.
//!
//! **Empty cells.** Only about 2 % of a typical volume's cells hold surface. Each row of samples is
//! first turned into bit words (`density ≥ T`, see `bits.rs`); a cell row's corner words are
//! combined with AND/OR and shifts into a word of "mixed" cells, and only their set bits are
//! visited. Edge crossings are found the same way (XOR of shifted sign words). A row without
//! surface costs a few word operations per 64 cells.
//!
//! **Passes.** (1) Per slab (see `weld.rs`), the sign words of its layers and its vertex and
//! triangle counts — popcounts and table lookups — so the output is allocated once at its exact
//! size and a mesh over its bound stops before anything is built. (2) Per slab, vertices and
//! triangles written straight into their places. Each pass runs its slabs on any number of
//! threads; the result does not depend on how many.
//!
//! Rejected: a hash map from edge key to vertex index (the thesis's search tree made O(1)):
//! simpler to write, but hashing every crossing costs more than the whole sign classification,
//! and iteration order would need sorting to be deterministic. Also rejected: per-slab growing
//! buffers joined at the end (the first version): reallocation and the join copied the mesh
//! twice and were a fifth of the time on surface-rich volumes.

use alloc::vec::Vec;
#[cfg(feature = "fast")]
use core::mem::MaybeUninit;

use crate::exec::{ExecError, ExecErrorKind};
use crate::field::Mesh;
use crate::par::Par;

use super::around;
use super::batch::{Batch, Consts};
#[cfg(feature = "fast")]
use super::bits::{case, crossings, mixed, signs_of_row};
use super::tables::Scheme;
#[cfg(feature = "fast")]
use super::weld::{Slabs, par_each, split_by};

/// The smallest edge fraction a vertex may have (2⁻¹⁰; `1 − T_MIN` the largest).
pub const T_MIN: f32 = 1.0 / 1024.0;

/// What to extract.
#[derive(Clone, Copy, Debug)]
pub struct Extract<'a> {
    /// One density per sample, `w·h·d` of them, x fastest.
    pub density: &'a [f32],
    pub size: [usize; 3],
    pub threshold: f32,
    /// Interpolate along edges (G4); off: edge midpoints.
    pub smooth: bool,
    pub scheme: &'static Scheme,
    pub max_triangles: u32,
    pub max_vertices: u32,
}

fn oom() -> ExecError {
    super::super::def::oom()
}

fn zeroed<T: Copy + Default>(len: usize) -> Result<Vec<T>, ExecError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| oom())?;
    v.resize(len, T::default());
    Ok(v)
}

/// Extracts the surface as a welded mesh with gradient normals, on `par.threads` threads.
pub fn extract(job: &Extract<'_>, par: &Par<'_>) -> Result<Mesh, ExecError> {
    #[cfg(feature = "fast")]
    return extract_fast(job, par);
    #[cfg(not(feature = "fast"))]
    extract_reference(job, par)
}

/// The reference extractor of a build without `fast`: one thread, one sample and one cell at a
/// time, no sign words and no slabs. It walks the global vertex order of `weld.rs` (sample layer
/// by layer; in a layer the in-layer edges, then those going up; each group row by row,
/// direction by direction, x ascending) and the cells layer by layer, row by row, x ascending —
/// the order in which the slabs write their runs — so it gives the very same mesh: the same
/// vertices (computed by the same [`Batch`] code) with the same indices. A first pass counts, so
/// the mesh is allocated once at its exact size, as the fast path allocates it.
#[cfg(not(feature = "fast"))]
fn extract_reference(job: &Extract<'_>, par: &Par<'_>) -> Result<Mesh, ExecError> {
    let [w, h, d] = job.size;
    if w < 2 || h < 2 || d < 2 || job.density.len() != w * h * d {
        return Ok(Mesh::default());
    }
    let s = job.scheme;
    let inside = |x: usize, y: usize, z: usize| job.density[(z * h + y) * w + x] >= job.threshold;
    // Calls `visit(x, y, dir)` for each crossing edge from sample layer `z` in `dirs`.
    let edges = |z: usize, dirs: &[u8], visit: &mut dyn FnMut(usize, usize, u8)| {
        for y in 0..h {
            for &dir in dirs {
                let (dx, dy, dz) = (
                    usize::from(dir & 1),
                    usize::from(dir >> 1 & 1),
                    usize::from(dir >> 2 & 1),
                );
                if y + dy >= h || z + dz >= d {
                    continue;
                }
                for x in 0..w - dx {
                    if inside(x, y, z) != inside(x + dx, y + dy, z + dz) {
                        visit(x, y, dir);
                    }
                }
            }
        }
    };
    // Calls `visit(x, y, case)` for each cell of cell layer `z` (bit `c` of the case: corner `c`,
    // `x + (c & 1)`, `y + (c >> 1 & 1)`, `z + (c >> 2)`, inside).
    let cells = |z: usize, visit: &mut dyn FnMut(usize, usize, usize)| {
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let mut case = 0;
                for c in 0..8 {
                    let corner = inside(x + (c & 1), y + (c >> 1 & 1), z + (c >> 2));
                    case |= usize::from(corner) << c;
                }
                visit(x, y, case);
            }
        }
    };

    // Pass 1: the counts.
    let (mut vertices, mut triangles) = (0usize, 0usize);
    for z in 0..d {
        if par.is_cancelled() {
            return Err(crate::par::Cancelled.into());
        }
        edges(z, s.in_layer, &mut |_, _, _| vertices += 1);
        edges(z, s.cross, &mut |_, _, _| vertices += 1);
        if z + 1 < d {
            cells(z, &mut |_, _, c| triangles += s.triangles(c).len() / 3);
        }
    }
    if triangles > job.max_triangles as usize || vertices > job.max_vertices as usize {
        return Err(ExecError {
            offset: 0,
            kind: ExecErrorKind::TooManyTriangles,
        });
    }
    let mut mesh = Mesh {
        positions: reserved(vertices)?,
        normals: reserved(vertices)?,
        uvs: Vec::new(),
        indices: reserved(3 * triangles)?,
    };

    // Pass 2: vertices numbered and computed in order, then each cell layer's triangles.
    let Ids {
        mut ids,
        mut batch,
        offsets,
    } = Ids::new(job)?;
    let consts = job.consts();
    let layer = |z: usize, dirs: &[u8], mesh: &mut Mesh, ids: &mut [u32], batch: &mut Batch| {
        edges(z, dirs, &mut |x, y, dir| {
            let number = mesh.positions.len() as u32;
            ids[job.id_base(dir, z) + y * w + x] = number;
            job.gather(batch, x, y, z, dir, 0);
            batch.finish(&consts, |_, p, n| {
                mesh.positions.push(p);
                mesh.normals.push(n);
            });
        });
    };
    layer(0, s.in_layer, &mut mesh, &mut ids, &mut batch);
    for z in 0..d - 1 {
        if par.is_cancelled() {
            return Err(crate::par::Cancelled.into());
        }
        layer(z, s.cross, &mut mesh, &mut ids, &mut batch);
        layer(z + 1, s.in_layer, &mut mesh, &mut ids, &mut batch);
        let offsets = &offsets[(z & 1) * s.tri_edges.len()..][..s.tri_edges.len()];
        cells(z, &mut |x, y, c| {
            let (a, b) = (usize::from(s.starts[c]), usize::from(s.starts[c + 1]));
            for &o in &offsets[a..b] {
                mesh.indices.push(ids[o as usize + y * w + x]);
            }
        });
    }
    Ok(mesh)
}

/// [`extract`] with sign words, slabs and batches, on `par.threads` threads.
#[cfg(feature = "fast")]
fn extract_fast(job: &Extract<'_>, par: &Par<'_>) -> Result<Mesh, ExecError> {
    let [w, h, d] = job.size;
    if w < 2 || h < 2 || d < 2 || job.density.len() != w * h * d {
        return Ok(Mesh::default());
    }
    let slabs = Slabs::new(d);
    let layer = h * w.div_ceil(64);

    // Pass 1: each slab's sign words and its counts. A slab's top cells also need the first
    // layer of the slab above, which that slab writes; this one computes it again on the side
    // (one layer in SLAB) rather than waiting for it.
    let mut signs: Vec<u64> = zeroed(d * layer)?;
    let lens: Vec<usize> = (0..slabs.count)
        .map(|k| slabs.layers(k).len() * layer)
        .collect();
    let mut items: Vec<(&mut [u64], (usize, usize))> = Vec::new();
    items.try_reserve_exact(slabs.count).map_err(|_| oom())?;
    items.extend(
        split_by(&mut signs, &lens)?
            .into_iter()
            .map(|p| (p, (0, 0))),
    );
    par_each(
        par,
        &mut items,
        || zeroed::<u64>(layer),
        |extra, k, (part, count)| {
            let own = slabs.layers(k);
            for (j, z) in own.clone().enumerate() {
                job.signs_of_layer(z, &mut part[j * layer..][..layer]);
            }
            let mut top = slabs.cells(k).end;
            if own.contains(&top) {
                top = usize::MAX;
            } else {
                job.signs_of_layer(top, extra);
            }
            let signs = Signs {
                own: part,
                first: own.start,
                extra,
                extra_z: top,
                layer,
                words: w.div_ceil(64),
            };
            *count = Pass { job, signs, slabs }.count(k);
            Ok(())
        },
    )?;
    let counts: Vec<(usize, usize)> = items.iter().map(|i| i.1).collect();
    drop(items);
    let pass = Pass {
        job,
        signs: Signs {
            own: &signs,
            first: 0,
            extra: &[],
            extra_z: usize::MAX,
            layer,
            words: w.div_ceil(64),
        },
        slabs,
    };

    // The output at its exact size.
    let vertices: usize = counts.iter().map(|c| c.0).sum();
    let triangles: usize = counts.iter().map(|c| c.1).sum();
    if triangles > job.max_triangles as usize || vertices > job.max_vertices as usize {
        return Err(ExecError {
            offset: 0,
            kind: ExecErrorKind::TooManyTriangles,
        });
    }
    // Allocated, not filled: pass 2 writes every element once (checked below), so zeroing them
    // first (a whole extra pass over the mesh) would be wasted.
    let mut mesh = Mesh {
        positions: reserved(vertices)?,
        normals: reserved(vertices)?,
        uvs: Vec::new(),
        indices: reserved(3 * triangles)?,
    };

    // Pass 2: every slab writes its run.
    let vlens: Vec<usize> = counts.iter().map(|c| c.0).collect();
    let ilens: Vec<usize> = counts.iter().map(|c| 3 * c.1).collect();
    let positions = split_by(&mut mesh.positions.spare_capacity_mut()[..vertices], &vlens)?;
    let normals = split_by(&mut mesh.normals.spare_capacity_mut()[..vertices], &vlens)?;
    let indices = split_by(
        &mut mesh.indices.spare_capacity_mut()[..3 * triangles],
        &ilens,
    )?;
    let mut first = 0u32;
    let mut outs = Vec::new();
    outs.try_reserve_exact(slabs.count).map_err(|_| oom())?;
    for ((positions, normals), indices) in positions.into_iter().zip(normals).zip(indices) {
        let n = positions.len() as u32;
        outs.push(Out {
            first,
            positions,
            normals,
            indices,
            vertices_written: 0,
            indices_written: 0,
            in_order: true,
        });
        first += n;
    }
    par_each(
        par,
        &mut outs,
        || Ids::new(job),
        |ids, k, out| {
            pass.emit(k, ids, out);
            Ok(())
        },
    )?;
    // Each slab wrote its vertices and indices in order from the start of its run (a write out
    // of order is refused and recorded), so a run whose count matches is wholly written.
    let complete = outs.iter().all(|o| {
        o.in_order
            && o.vertices_written == o.positions.len()
            && o.indices_written == o.indices.len()
    });
    drop(outs);
    if !complete {
        // The two passes disagree: a bug, reported rather than trusted (the mesh is dropped).
        return Err(ExecError {
            offset: 0,
            kind: ExecErrorKind::TooManyTriangles,
        });
    }
    #[allow(
        unsafe_code,
        reason = "the mesh's buffers were filled in place; see SAFETY"
    )]
    // SAFETY: the capacities are `vertices` and `3·triangles` (`reserved`), and every element
    // below those lengths was written: the runs tile the buffers (`split_by` of the counts) and
    // each run was written completely (`complete`).
    unsafe {
        mesh.positions.set_len(vertices);
        mesh.normals.set_len(vertices);
        mesh.indices.set_len(3 * triangles);
    }
    Ok(mesh)
}

/// An empty vector with room for exactly `len` elements.
fn reserved<T>(len: usize) -> Result<Vec<T>, ExecError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| oom())?;
    Ok(v)
}

/// One slab's part of the output: its vertices (numbered from `first`) and its triangles, not
/// yet written; each is written once, in order, counted by `*_written`.
#[cfg(feature = "fast")]
struct Out<'a> {
    first: u32,
    positions: &'a mut [MaybeUninit<[f32; 3]>],
    normals: &'a mut [MaybeUninit<[f32; 3]>],
    indices: &'a mut [MaybeUninit<u32>],
    vertices_written: usize,
    indices_written: usize,
    /// No vertex was offered out of order.
    in_order: bool,
}

/// A worker's vertex-index arrays: per in-layer direction two sample layers (by parity), per
/// upward direction one, each `w·h` entries indexed by the edge's lower sample. Entries are only
/// read for edges that cross, which were written in the same cell layer, so they need no clearing.
struct Ids {
    ids: Vec<u32>,
    /// Vertices gathered but not yet computed.
    batch: Batch,
    /// For each entry of the scheme's triangle table, where its edge's index sits in `ids`
    /// relative to the cell's sample: one table for even cell layers, one for odd (the in-layer
    /// arrays alternate by parity).
    offsets: Vec<u32>,
}

impl Ids {
    fn new(job: &Extract<'_>) -> Result<Self, ExecError> {
        let [w, h, _] = job.size;
        let arrays = 2 * job.scheme.in_layer.len() + job.scheme.cross.len();
        let s = job.scheme;
        let mut offsets = Vec::new();
        offsets
            .try_reserve_exact(2 * s.tri_edges.len())
            .map_err(|_| oom())?;
        for z in 0..2 {
            offsets.extend(s.tri_edges.iter().map(|&e| {
                let e = s.edges[usize::from(e)];
                let c = usize::from(e.corner);
                (job.id_base(e.dir, z + (c >> 2 & 1)) + (c >> 1 & 1) * w + (c & 1)) as u32
            }));
        }
        Ok(Ids {
            ids: zeroed(arrays * w * h)?,
            batch: Batch::default(),
            offsets,
        })
    }
}

impl Extract<'_> {
    /// The central-difference gradient at a sample, with wrap (eq. 3.6).
    #[inline(always)]
    fn gradient(&self, x: usize, y: usize, z: usize) -> [f32; 3] {
        let [w, h, d] = self.size;
        let dens = self.density;
        let i = (z * h + y) * w + x;
        let wh = w * h;
        if x > 0 && x + 1 < w && y > 0 && y + 1 < h && z > 0 && z + 1 < d {
            // Away from the borders no neighbour wraps (the same values as below).
            return [
                dens[i + 1] - dens[i - 1],
                dens[i + w] - dens[i - w],
                dens[i + wh] - dens[i - wh],
            ];
        }
        let row = (z * h + y) * w;
        let ((xm, xp), (ym, yp), (zm, zp)) = (around(x, w), around(y, h), around(z, d));
        [
            dens[row + xp] - dens[row + xm],
            dens[(z * h + yp) * w + x] - dens[(z * h + ym) * w + x],
            dens[(zp * h + y) * w + x] - dens[(zm * h + y) * w + x],
        ]
    }

    /// The sign words of sample layer `z`.
    #[cfg(feature = "fast")]
    fn signs_of_layer(&self, z: usize, out: &mut [u64]) {
        let [w, h, _] = self.size;
        let words = w.div_ceil(64);
        for y in 0..h {
            let row = &self.density[(z * h + y) * w..][..w];
            signs_of_row(row, self.threshold, &mut out[y * words..][..words]);
        }
    }

    /// Adds the edge from sample `(x, y, z)` in direction `dir` to the batch, as vertex `slot`
    /// of its slab: the densities and gradients at both ends (its position and normal are
    /// computed from them by [`Batch::vertex`], the definition, or its batched form).
    #[inline(always)]
    fn gather(&self, batch: &mut Batch, x: usize, y: usize, z: usize, dir: u8, slot: usize) {
        let (dx, dy, dz) = (
            usize::from(dir & 1),
            usize::from(dir >> 1 & 1),
            usize::from(dir >> 2 & 1),
        );
        let (xb, yb, zb) = (x + dx, y + dy, z + dz);
        let k = batch.len;
        let [w, h, d] = self.size;
        let dens = self.density;
        let (ia, ib) = ((z * h + y) * w + x, (zb * h + yb) * w + xb);
        batch.ha[k] = dens[ia];
        batch.hb[k] = dens[ib];
        let (ga, gb) = if x > 0 && xb + 1 < w && y > 0 && yb + 1 < h && z > 0 && zb + 1 < d {
            // Both ends away from the borders (most edges): no neighbour wraps, one test.
            let wh = w * h;
            let g = |i: usize| {
                [
                    dens[i + 1] - dens[i - 1],
                    dens[i + w] - dens[i - w],
                    dens[i + wh] - dens[i - wh],
                ]
            };
            (g(ia), g(ib))
        } else {
            (self.gradient(x, y, z), self.gradient(xb, yb, zb))
        };
        let (at, d) = ([x, y, z], [dx, dy, dz]);
        for i in 0..3 {
            batch.at[i][k] = at[i] as f32;
            batch.dir[i][k] = d[i] as f32;
            batch.ga[i][k] = ga[i];
            batch.gb[i][k] = gb[i];
        }
        batch.slot[k] = slot as u32;
        batch.len = k + 1;
    }

    /// What every vertex shares.
    fn consts(&self) -> Consts {
        Consts {
            threshold: self.threshold,
            smooth: self.smooth,
            n: self.size[0].max(self.size[1]).max(self.size[2]) as f32,
            t_min: T_MIN,
        }
    }

    /// Where the index array of direction `dir` for sample layer `z` starts in `Ids::ids`.
    fn id_base(&self, dir: u8, z: usize) -> usize {
        let s = self.scheme;
        let wh = self.size[0] * self.size[1];
        if dir & 4 == 0 {
            let slot = s.in_layer.iter().position(|&d| d == dir).unwrap_or(0);
            (2 * slot + (z & 1)) * wh
        } else {
            let slot = s.cross.iter().position(|&d| d == dir).unwrap_or(0);
            (2 * s.in_layer.len() + slot) * wh
        }
    }
}

/// Sign words of a run of layers from `first` on, and of one more layer `extra_z` kept apart.
#[cfg(feature = "fast")]
#[derive(Clone, Copy)]
struct Signs<'a> {
    own: &'a [u64],
    first: usize,
    extra: &'a [u64],
    extra_z: usize,
    layer: usize,
    words: usize,
}

/// What passes 1 and 2 share: the job, sign words, the slabs.
#[cfg(feature = "fast")]
#[derive(Clone, Copy)]
struct Pass<'a> {
    job: &'a Extract<'a>,
    signs: Signs<'a>,
    slabs: Slabs,
}

#[cfg(feature = "fast")]
impl Pass<'_> {
    #[inline]
    fn row(&self, z: usize, y: usize) -> &[u64] {
        let s = &self.signs;
        if z == s.extra_z {
            &s.extra[y * s.words..][..s.words]
        } else {
            &s.own[(z - s.first) * s.layer + y * s.words..][..s.words]
        }
    }

    /// Calls `visit(x, y, dir)` for each crossing edge starting in sample layer `z` with a
    /// direction in `dirs`, in the global vertex order (row, direction, x).
    #[inline]
    fn edges(&self, z: usize, dirs: &[u8], mut visit: impl FnMut(usize, usize, u8)) {
        let [w, h, _] = self.job.size;
        let words = w.div_ceil(64);
        for y in 0..h {
            let near = self.row(z, y);
            for &dir in dirs {
                let (dy, dz) = (usize::from(dir >> 1 & 1), usize::from(dir >> 2 & 1));
                if y + dy >= h {
                    continue;
                }
                let far = self.row(z + dz, y + dy);
                for i in 0..words {
                    let mut m = crossings(dir, near, far, i, w);
                    while m != 0 {
                        visit(i * 64 + m.trailing_zeros() as usize, y, dir);
                        m &= m - 1;
                    }
                }
            }
        }
    }

    /// The number of crossing edges starting in layer `z` with a direction in `dirs`.
    fn edge_count(&self, z: usize, dirs: &[u8]) -> usize {
        let [w, h, _] = self.job.size;
        let words = w.div_ceil(64);
        let mut n = 0;
        for y in 0..h {
            let near = self.row(z, y);
            for &dir in dirs {
                let (dy, dz) = (usize::from(dir >> 1 & 1), usize::from(dir >> 2 & 1));
                if y + dy < h {
                    let far = self.row(z + dz, y + dy);
                    n += (0..words)
                        .map(|i| crossings(dir, near, far, i, w).count_ones() as usize)
                        .sum::<usize>();
                }
            }
        }
        n
    }

    /// Calls `visit(x, y, case)` for each cell of cell layer `z` that holds surface.
    #[inline]
    fn cells(&self, z: usize, mut visit: impl FnMut(usize, usize, usize)) {
        let [w, h, _] = self.job.size;
        let words = w.div_ceil(64);
        for y in 0..h - 1 {
            let r = [
                self.row(z, y),
                self.row(z, y + 1),
                self.row(z + 1, y),
                self.row(z + 1, y + 1),
            ];
            for i in 0..words {
                let mut m = mixed(r, i, w);
                while m != 0 {
                    let x = i * 64 + m.trailing_zeros() as usize;
                    m &= m - 1;
                    visit(x, y, case(r, x));
                }
            }
        }
    }

    /// Slab `k`'s vertices (those it owns) and triangles.
    fn count(&self, k: usize) -> (usize, usize) {
        let s = self.job.scheme;
        let mut vertices = 0;
        for z in self.slabs.layers(k) {
            vertices += self.edge_count(z, s.in_layer);
            if z + 1 < self.job.size[2] {
                vertices += self.edge_count(z, s.cross);
            }
        }
        let mut triangles = 0;
        for z in self.slabs.cells(k) {
            self.cells(z, |_, _, c| triangles += s.triangles(c).len() / 3);
        }
        (vertices, triangles)
    }

    /// Vertices on the edges from layer `z` in `dirs`, numbered on from `*next`: computed and
    /// written if the slab owns the layer, only numbered (the owner writes them) otherwise.
    fn layer_edges(
        &self,
        z: usize,
        dirs: &[u8],
        write: bool,
        ids: &mut Ids,
        out: &mut Out<'_>,
        next: &mut usize,
    ) {
        let job = self.job;
        let w = job.size[0];
        let consts = job.consts();
        // Where each direction's index array starts (directions are 1..=7).
        let mut base = [0usize; 8];
        for &dir in dirs {
            base[usize::from(dir & 7)] = job.id_base(dir, z);
        }
        let Ids { ids, batch, .. } = ids;
        let ids = &mut ids[..];
        let (first, mut number) = (out.first, *next);
        let mut put = |slot: usize, p: [f32; 3], n: [f32; 3]| {
            // Batches hand vertices over in the order they were numbered.
            if slot == out.vertices_written {
                out.positions[slot].write(p);
                out.normals[slot].write(n);
                out.vertices_written += 1;
            } else {
                out.in_order = false;
            }
        };
        self.edges(z, dirs, |x, y, dir| {
            if write {
                job.gather(batch, x, y, z, dir, number);
                if batch.is_full() {
                    batch.finish(&consts, &mut put);
                }
            }
            ids[base[usize::from(dir & 7)] + y * w + x] = first.wrapping_add(number as u32);
            number += 1;
        });
        batch.finish(&consts, &mut put);
        *next = number;
    }

    /// Pass 2 for slab `k`.
    fn emit(&self, k: usize, ids: &mut Ids, out: &mut Out<'_>) {
        let job = self.job;
        let s = job.scheme;
        let w = job.size[0];
        let owned = self.slabs.layers(k);
        let mut next = 0usize;
        let mut tri = 0usize;
        let cells = self.slabs.cells(k);
        self.layer_edges(cells.start, s.in_layer, true, ids, out, &mut next);
        for z in cells {
            self.layer_edges(z, s.cross, true, ids, out, &mut next);
            self.layer_edges(
                z + 1,
                s.in_layer,
                owned.contains(&(z + 1)),
                ids,
                out,
                &mut next,
            );
            let offsets = &ids.offsets[(z & 1) * s.tri_edges.len()..][..s.tri_edges.len()];
            let (table, indices) = (&ids.ids[..], &mut out.indices[..]);
            self.cells(z, |x, y, c| {
                let cell = y * w + x;
                let (a, b) = (usize::from(s.starts[c]), usize::from(s.starts[c + 1]));
                let (Some(dst), Some(offsets)) =
                    (indices.get_mut(tri..tri + b - a), offsets.get(a..b))
                else {
                    return;
                };
                for (d, &o) in dst.iter_mut().zip(offsets) {
                    d.write(table[o as usize + cell]);
                }
                tri += b - a;
            });
        }
        out.indices_written = tri;
    }
}
