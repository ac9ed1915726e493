//! Generators of elastic systems (thesis §4.2.3, fig. 4.4): the hanging carpet (a grid), the
//! liana (two joined tetrahedra per segment) and the cobweb (spokes and rings). Each builds the
//! nodes at rest, the springs (rest lengths from the rest positions), which nodes are anchored,
//! and the mesh the network is drawn as: one vertex per node in node order, UVs, and triangles
//! wound counter-clockwise seen from the side their normal points to.
//!
//! Shapes are made in their own frame and placed into object space by `placement` (the cave's
//! space, where gravity is −y and collisions happen), so a carpet can hang along any wall.

use alloc::vec::Vec;

use super::super::math::{self, Mat4, Vec3};
use super::elastic::{Network, Spring};
use crate::field::Mesh;

/// What a generator makes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Built {
    /// Rest positions, anchors and springs (mass, gravity and damping are the caller's).
    pub network: Network,
    pub mesh: Mesh,
    /// Nodes that carry a leaf (lianas).
    pub leaves: Vec<u32>,
}

/// Which nodes of a carpet hold it up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchors {
    /// Every node of the top row.
    TopEdge,
    /// The two top corners.
    TopCorners,
}

fn try_vec<T: Clone>(n: usize) -> Option<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).ok()?;
    Some(v)
}

/// A shape under construction.
struct Builder {
    placement: Mat4,
    built: Built,
}

impl Builder {
    fn new(placement: Mat4, nodes: usize, springs: usize, triangles: usize) -> Option<Builder> {
        Some(Builder {
            placement,
            built: Built {
                network: Network {
                    rest: try_vec(nodes)?,
                    anchored: try_vec(nodes)?,
                    springs: try_vec(springs)?,
                    ..Network::default()
                },
                mesh: Mesh {
                    positions: Vec::new(),
                    normals: try_vec(nodes)?,
                    uvs: try_vec(nodes)?,
                    indices: try_vec(3 * triangles)?,
                },
                leaves: Vec::new(),
            },
        })
    }

    fn node(&mut self, local: Vec3, uv: [f32; 2], anchored: bool) {
        let p = math::transform_point(&self.placement, local);
        self.built.network.rest.push(p);
        self.built.network.anchored.push(anchored);
        self.built.mesh.uvs.push(uv);
    }

    /// A spring between nodes `a` and `b` at `shorten` × their rest distance.
    fn spring(&mut self, a: usize, b: usize, k: f32, shorten: f32) {
        let rest = &self.built.network.rest;
        let (Some(pa), Some(pb)) = (rest.get(a), rest.get(b)) else {
            return;
        };
        let len = math::length(math::sub(*pb, *pa));
        self.built.network.springs.push(Spring {
            a: a as u32,
            b: b as u32,
            rest: len * shorten,
            k,
        });
    }

    fn triangle(&mut self, a: usize, b: usize, c: usize) {
        self.built
            .mesh
            .indices
            .extend_from_slice(&[a as u32, b as u32, c as u32]);
    }

    /// A triangle wound so its normal points away from `from`.
    fn triangle_facing_away(&mut self, a: usize, b: usize, c: usize, from: Vec3) {
        let r = &self.built.network.rest;
        let (pa, pb, pc) = (r[a], r[b], r[c]);
        let n = math::cross(math::sub(pb, pa), math::sub(pc, pa));
        let centre = math::scale(math::add(math::add(pa, pb), pc), 1.0 / 3.0);
        if math::dot(n, math::sub(centre, from)) >= 0.0 {
            self.triangle(a, b, c);
        } else {
            self.triangle(a, c, b);
        }
    }

    fn finish(mut self) -> Built {
        let mesh = &mut self.built.mesh;
        mesh.positions = self.built.network.rest.clone();
        mesh.normals.resize(mesh.positions.len(), [0.0; 3]);
        vertex_normals(&mesh.positions, &mesh.indices, &mut mesh.normals);
        self.built
    }
}

/// Area-weighted vertex normals (G6, eq. 3.4) of the triangles over `positions`, into `normals`
/// (one per position; a vertex on no triangle gets +y).
pub fn vertex_normals(positions: &[Vec3], indices: &[u32], normals: &mut [Vec3]) {
    normals.fill([0.0; 3]);
    for t in indices.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let (Some(pa), Some(pb), Some(pc)) = (positions.get(a), positions.get(b), positions.get(c))
        else {
            continue;
        };
        // |cross| is twice the area: the sum weights each face by its area.
        let n = math::cross(math::sub(*pb, *pa), math::sub(*pc, *pa));
        for i in [a, b, c] {
            if let Some(out) = normals.get_mut(i) {
                *out = math::add(*out, n);
            }
        }
    }
    for n in normals.iter_mut() {
        *n = math::normalise_or(*n, [0.0, 1.0, 0.0]);
    }
}

/// Node and spring counts of a carpet of `cols × rows` nodes (with bend springs or not).
pub fn carpet_counts(cols: u32, rows: u32, bend: bool) -> (u64, u64) {
    let (c, r) = (u64::from(cols), u64::from(rows));
    let structural = c.saturating_sub(1) * r + c * r.saturating_sub(1);
    let shear = 2 * c.saturating_sub(1) * r.saturating_sub(1);
    let bending = if bend {
        c.saturating_sub(2) * r + c * r.saturating_sub(2)
    } else {
        0
    };
    (c * r, structural + shear + bending)
}

/// A hanging carpet: `cols × rows` nodes (each ≥ 2) over `width × height` in its own x-y plane,
/// the top row at y = 0 hanging down to y = −height, centred on x = 0, facing +z. Structural
/// springs join grid neighbours, shear springs the diagonals of every cell, and (with `bend` > 0)
/// bend springs every second node along rows and columns at `bend × k`, so the carpet resists
/// folding.
pub fn carpet(
    placement: Mat4,
    cols: u32,
    rows: u32,
    width: f32,
    height: f32,
    anchors: Anchors,
    k: f32,
    bend: f32,
) -> Option<Built> {
    let (cols_n, rows_n) = (cols.max(2) as usize, rows.max(2) as usize);
    let (nodes, springs) = carpet_counts(cols_n as u32, rows_n as u32, bend > 0.0);
    let triangles = 2 * (cols_n - 1) * (rows_n - 1);
    let mut b = Builder::new(placement, nodes as usize, springs as usize, triangles)?;
    let at = |i: usize, j: usize| j * cols_n + i;
    for j in 0..rows_n {
        for i in 0..cols_n {
            let u = i as f32 / (cols_n - 1) as f32;
            let v = j as f32 / (rows_n - 1) as f32;
            let anchored = j == 0
                && match anchors {
                    Anchors::TopEdge => true,
                    Anchors::TopCorners => i == 0 || i == cols_n - 1,
                };
            b.node([(u - 0.5) * width, -v * height, 0.0], [u, v], anchored);
        }
    }
    for j in 0..rows_n {
        for i in 0..cols_n {
            if i + 1 < cols_n {
                b.spring(at(i, j), at(i + 1, j), k, 1.0);
            }
            if j + 1 < rows_n {
                b.spring(at(i, j), at(i, j + 1), k, 1.0);
            }
            if i + 1 < cols_n && j + 1 < rows_n {
                b.spring(at(i, j), at(i + 1, j + 1), k, 1.0);
                b.spring(at(i + 1, j), at(i, j + 1), k, 1.0);
            }
        }
    }
    if bend > 0.0 {
        for j in 0..rows_n {
            for i in 0..cols_n {
                if i + 2 < cols_n {
                    b.spring(at(i, j), at(i + 2, j), k * bend, 1.0);
                }
                if j + 2 < rows_n {
                    b.spring(at(i, j), at(i, j + 2), k * bend, 1.0);
                }
            }
        }
    }
    for j in 0..rows_n - 1 {
        for i in 0..cols_n - 1 {
            let (tl, tr, bl, br) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            b.triangle(tl, bl, tr);
            b.triangle(tr, bl, br);
        }
    }
    Some(b.finish())
}

/// Node and spring counts of a liana of `segments` segments.
pub fn liana_counts(segments: u32) -> (u64, u64) {
    let s = u64::from(segments);
    (4 * s + 1, 10 * s + 3 * s.saturating_sub(1))
}

/// A liana (fig. 4.4 right): `segments` segments hanging down from an anchored node at the
/// origin, each two tetrahedra joined at a face — a triangular bipyramid whose apexes lie on the
/// axis `length` apart and whose three middle nodes sit on a ring of `radius` half-way, turned by
/// 60° from the ring above so the stem twists. Springs: the ring's three edges, both apexes to
/// each ring node, the axis between the apexes, and ring node to ring node down to the next
/// segment (these resist bending). The bottom apex of one segment is the top apex of the next.
/// Node `4s` is segment `s`'s top apex, `4s + 1 + i` its ring nodes; `leaves_per_segment` (0–3)
/// ring nodes of every segment carry a leaf.
pub fn liana(
    placement: Mat4,
    segments: u32,
    length: f32,
    radius: f32,
    k: f32,
    leaves_per_segment: u32,
) -> Option<Built> {
    let s_n = segments.max(1) as usize;
    let (nodes, springs) = liana_counts(s_n as u32);
    let mut b = Builder::new(placement, nodes as usize, springs as usize, 6 * s_n)?;
    let levels = (2 * s_n) as f32;
    b.node([0.0; 3], [0.5, 0.0], true);
    for s in 0..s_n {
        for i in 0..3 {
            let theta = core::f32::consts::TAU * i as f32 / 3.0
                + core::f32::consts::FRAC_PI_3 * (s % 2) as f32;
            b.node(
                [
                    radius * libm::cosf(theta),
                    -(s as f32 + 0.5) * length,
                    radius * libm::sinf(theta),
                ],
                [i as f32 / 3.0, (2 * s + 1) as f32 / levels],
                false,
            );
        }
        b.node(
            [0.0, -(s as f32 + 1.0) * length, 0.0],
            [0.5, (2 * s + 2) as f32 / levels],
            false,
        );
    }
    let ring = |s: usize, i: usize| 4 * s + 1 + i % 3;
    for s in 0..s_n {
        let (top, bottom) = (4 * s, 4 * s + 4);
        for i in 0..3 {
            b.spring(ring(s, i), ring(s, i + 1), k, 1.0);
            b.spring(top, ring(s, i), k, 1.0);
            b.spring(ring(s, i), bottom, k, 1.0);
        }
        b.spring(top, bottom, k, 1.0);
        if s + 1 < s_n {
            for i in 0..3 {
                b.spring(ring(s, i), ring(s + 1, i), k, 1.0);
            }
        }
    }
    for s in 0..s_n {
        let (top, bottom) = (4 * s, 4 * s + 4);
        // The faces point away from the segment's axis point between the apexes.
        let centre = {
            let r = &b.built.network.rest;
            math::scale(math::add(r[top], r[bottom]), 0.5)
        };
        for i in 0..3 {
            b.triangle_facing_away(top, ring(s, i), ring(s, i + 1), centre);
            b.triangle_facing_away(bottom, ring(s, i + 1), ring(s, i), centre);
        }
        for i in 0..leaves_per_segment.min(3) as usize {
            b.built.leaves.push(ring(s, i) as u32);
        }
    }
    Some(b.finish())
}

/// Node and spring counts of a cobweb.
pub fn cobweb_counts(spokes: u32, rings: u32) -> (u64, u64) {
    let (s, r) = (u64::from(spokes), u64::from(rings));
    (1 + s * r, 2 * s * r)
}

/// A cobweb: a centre node and `rings` rings of `spokes` nodes out to `radius` in its own x-y
/// plane, facing +z, the outer ring anchored (to the walls). Radial springs run along the
/// spokes, ring springs between neighbouring spokes; every rest length is `1 − tension` of the
/// distance at rest, so the web is taut. Its triangles are the cells between threads (a web
/// texture with alpha draws the threads).
pub fn cobweb(
    placement: Mat4,
    spokes: u32,
    rings: u32,
    radius: f32,
    tension: f32,
    k: f32,
) -> Option<Built> {
    let (s_n, r_n) = (spokes.max(3) as usize, rings.max(1) as usize);
    let (nodes, springs) = cobweb_counts(s_n as u32, r_n as u32);
    let mut b = Builder::new(
        placement,
        nodes as usize,
        springs as usize,
        s_n + 2 * s_n * (r_n - 1),
    )?;
    let shorten = 1.0 - tension;
    b.node([0.0; 3], [0.5, 0.5], false);
    for r in 1..=r_n {
        let rho = radius * r as f32 / r_n as f32;
        for s in 0..s_n {
            let phi = core::f32::consts::TAU * s as f32 / s_n as f32;
            let (x, y) = (rho * libm::cosf(phi), rho * libm::sinf(phi));
            let uv = if radius > 0.0 {
                [0.5 + 0.5 * x / radius, 0.5 - 0.5 * y / radius]
            } else {
                [0.5, 0.5]
            };
            b.node([x, y, 0.0], uv, r == r_n);
        }
    }
    let at = |r: usize, s: usize| 1 + (r - 1) * s_n + s % s_n;
    for s in 0..s_n {
        b.spring(0, at(1, s), k, shorten);
        for r in 1..r_n {
            b.spring(at(r, s), at(r + 1, s), k, shorten);
        }
    }
    for r in 1..=r_n {
        for s in 0..s_n {
            b.spring(at(r, s), at(r, s + 1), k, shorten);
        }
    }
    for s in 0..s_n {
        b.triangle(0, at(1, s), at(1, s + 1));
        for r in 1..r_n {
            let (a, c) = (at(r, s), at(r, s + 1));
            let (bb, d) = (at(r + 1, s), at(r + 1, s + 1));
            b.triangle(a, bb, c);
            b.triangle(c, bb, d);
        }
    }
    Some(b.finish())
}
