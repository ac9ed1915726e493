//! The marching-cubes case table (G2, thesis §3.6.2), generated at compile time from one rule.
//!
//! The thesis rejected marching cubes because the classic table (Lorensen and Cline's 15 cases
//! extended to 256 by symmetry, complements included) leaves holes where two cells resolve a
//! shared *ambiguous* face — two inside corners on one diagonal, two outside on the other —
//! differently. We do not ship that table. Instead the table is *derived* by a `const fn` from
//! the following method, so every entry obeys it by construction:
//!
//! 1. On each of the cube's six faces, join the edge crossings (edges whose corners differ) by
//!    segments: a face with two crossings gets one segment; an ambiguous face (four crossings)
//!    gets two, each cutting off one **inside** corner — "inside corners on a face diagonal are
//!    separated". The rule reads only that face's four corners, so the two cells sharing a face
//!    draw the very same segments on it, and the surface is crack-free (watertight).
//! 2. Direct each segment so that, seen from outside the cube with the inside corners on its
//!    right... precisely: for the face's outward normal `f` and segment direction `d`, the
//!    vector `f × d` points from the inside corners toward the outside ones. Every crossing edge
//!    lies on two faces and so ends one segment and starts another: the segments chain into
//!    closed loops, and each loop runs counter-clockwise around the outward (toward-outside)
//!    normal.
//! 3. Fan-triangulate each loop from its first edge (the lowest edge index): `(l0, li, li+1)`.
//!
//! Interior ambiguities (Chernyaev's MC33 tunnels) are not modelled: a cell's topology is what its
//! faces imply, one disc per loop. That is enough for a closed 2-manifold; MC33's extra cases buy
//! topological fidelity to the trilinear interpolant, which an intro's cave does not need.
//!
//! The alternative of copying a published 256-entry table was rejected: it is 4 KB of numbers
//! nobody can review, and the best-known one (Bourke's) is exactly the inconsistent kind.
//! The tests below check the rule's consequences case by case (shared faces agree, loops close,
//! windings point outward), and `tests/geometry.rs` checks the meshes (every edge shared by
//! exactly two triangles, Euler characteristics, area and volume).

use super::tables::{
    Edge, Raw, Scheme, corner2, cross, crosses, dot, flat_len, flatten, inside, max_count, mid2,
    starts, sub,
};

/// The twelve cube edges: four along x (at y, z = 00, 10, 01, 11), four along y, four along z.
pub const EDGES: [Edge; 12] = [
    Edge::new(0, 1),
    Edge::new(2, 1),
    Edge::new(4, 1),
    Edge::new(6, 1),
    Edge::new(0, 2),
    Edge::new(1, 2),
    Edge::new(4, 2),
    Edge::new(5, 2),
    Edge::new(0, 4),
    Edge::new(1, 4),
    Edge::new(2, 4),
    Edge::new(3, 4),
];

/// The edges of face `face` (axis `face / 2`, side `face % 2`): those that keep that axis at the
/// side's value.
const fn face_edges(face: usize) -> [u8; 4] {
    let (axis, side) = (face / 2, (face % 2) as u8);
    let mut out = [0u8; 4];
    let mut n = 0;
    let mut e = 0;
    while e < 12 {
        let edge = EDGES[e];
        if edge.dir & (1 << axis) == 0 && (edge.corner >> axis & 1) == side {
            out[n] = e as u8;
            n += 1;
        }
        e += 1;
    }
    assert!(n == 4);
    out
}

/// The corners of face `face`.
const fn face_corners(face: usize) -> [u8; 4] {
    let (axis, side) = (face / 2, (face % 2) as u8);
    let mut out = [0u8; 4];
    let mut n = 0;
    let mut c = 0u8;
    while c < 8 {
        if (c >> axis & 1) == side {
            out[n] = c;
            n += 1;
        }
        c += 1;
    }
    out
}

/// The face's outward normal.
const fn face_normal(face: usize) -> [i32; 3] {
    let mut f = [0i32; 3];
    f[face / 2] = if face % 2 == 1 { 1 } else { -1 };
    f
}

/// Whether `edge` has corner `c` as an end.
const fn touches(e: u8, c: u8) -> bool {
    let edge = EDGES[e as usize];
    edge.corner == c || edge.end() == c
}

/// One face's segments for a case: up to two `(from, to)` edge pairs, directed (step 2).
pub const fn face_segments(case: usize, face: usize) -> ([[u8; 2]; 2], usize) {
    let edges = face_edges(face);
    let corners = face_corners(face);
    let mut crossing = [0u8; 4];
    let mut n = 0;
    let mut i = 0;
    while i < 4 {
        if crosses(case, EDGES[edges[i] as usize]) {
            crossing[n] = edges[i];
            n += 1;
        }
        i += 1;
    }
    let mut segs = [[0u8; 2]; 2];
    let mut count = 0;
    if n == 2 {
        // Any inside corner of the face lies on the inside side of the one segment.
        let mut k = 0;
        while !inside(case, corners[k]) {
            k += 1;
        }
        segs[0] = direct(face, crossing[0], crossing[1], corners[k]);
        count = 1;
    } else if n == 4 {
        // Ambiguous: cut off each inside corner by the segment between its two face edges.
        let mut k = 0;
        while k < 4 {
            let c = corners[k];
            if inside(case, c) {
                let mut pair = [0u8; 2];
                let mut m = 0;
                let mut j = 0;
                while j < 4 {
                    if touches(edges[j], c) {
                        pair[m] = edges[j];
                        m += 1;
                    }
                    j += 1;
                }
                assert!(m == 2);
                segs[count] = direct(face, pair[0], pair[1], c);
                count += 1;
            }
            k += 1;
        }
        assert!(count == 2);
    } else {
        assert!(n == 0, "a face has 0, 2 or 4 crossings");
    }
    (segs, count)
}

/// Orders the segment between edges `a` and `b` on `face` so that `f × d` points away from the
/// inside corner `c` (toward the outside).
const fn direct(face: usize, a: u8, b: u8, c: u8) -> [u8; 2] {
    let pa = mid2(EDGES[a as usize]);
    let pb = mid2(EDGES[b as usize]);
    let u = cross(face_normal(face), sub(pb, pa));
    let side = dot(u, sub(corner2(c), pa));
    assert!(side != 0);
    if side < 0 { [a, b] } else { [b, a] }
}

/// Whether two edges lie on one face of the cube.
const fn share_face(a: u8, b: u8) -> bool {
    let mut face = 0;
    while face < 6 {
        let edges = face_edges(face);
        let (mut has_a, mut has_b) = (false, false);
        let mut i = 0;
        while i < 4 {
            has_a |= edges[i] == a;
            has_b |= edges[i] == b;
            i += 1;
        }
        if has_a && has_b {
            return true;
        }
        face += 1;
    }
    false
}

/// Step 3: triangulates a loop by clipping ears `(a, b, c)` whose new edge `a–c` does not lie on
/// a face of the cube, trying the ear at the second vertex first (a fan from the first vertex
/// when nothing forbids it).
const fn triangulate(raw: &mut Raw, case: usize, mut poly: [u8; 12], mut n: usize) {
    while n > 3 {
        let mut k = 0;
        let mut clipped = false;
        while k < n && !clipped {
            let i = (k + 1) % n;
            let (a, b, c) = (poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]);
            if !share_face(a, c) {
                raw.push(case, a, b, c);
                let mut j = i;
                while j + 1 < n {
                    poly[j] = poly[j + 1];
                    j += 1;
                }
                n -= 1;
                clipped = true;
            }
            k += 1;
        }
        assert!(clipped, "a loop has no ear off the cube's faces");
    }
    raw.push(case, poly[0], poly[1], poly[2]);
}

/// The whole table (steps 1–3).
const fn build() -> Raw {
    let mut raw = Raw::EMPTY;
    let mut case = 0;
    while case < 256 {
        // next[e] = the edge that follows crossing edge e on its loop.
        let mut next = [255u8; 12];
        let mut face = 0;
        while face < 6 {
            let (segs, count) = face_segments(case, face);
            let mut s = 0;
            while s < count {
                let [from, to] = segs[s];
                assert!(next[from as usize] == 255, "two segments leave one edge");
                next[from as usize] = to;
                s += 1;
            }
            face += 1;
        }
        let mut seen = [false; 12];
        let mut e = 0;
        while e < 12 {
            if crosses(case, EDGES[e]) {
                assert!(next[e] != 255, "a crossing edge starts no segment");
            }
            if next[e] != 255 && !seen[e] {
                // Collect the loop from its lowest edge, then triangulate it.
                let mut poly = [0u8; 12];
                let mut len = 0;
                let mut cur = e as u8;
                while !seen[cur as usize] {
                    assert!(len < 12, "a loop does not close");
                    seen[cur as usize] = true;
                    poly[len] = cur;
                    len += 1;
                    cur = next[cur as usize];
                }
                assert!(cur == e as u8 && len >= 3);
                triangulate(&mut raw, case, poly, len);
            }
            e += 1;
        }
        case += 1;
    }
    raw
}

const RAW: Raw = build();
static TRI_EDGES: [u8; flat_len(&RAW)] = flatten(&RAW);
static STARTS: [u16; 257] = starts(&RAW);

/// Marching cubes: the 12 cube edges and the generated table.
pub static MC: Scheme = Scheme {
    edges: &EDGES,
    in_layer: &[1, 2],
    cross: &[4],
    starts: &STARTS,
    tri_edges: &TRI_EDGES,
    max_triangles: max_count(&RAW),
};

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

    /// Case `case` with its corners mirrored across `axis` (corner bit `axis` flipped).
    fn mirror(case: usize, axis: usize) -> usize {
        (0..8).fold(0, |m, c| m | (case >> c & 1) << (c ^ (1 << axis)))
    }

    #[test]
    fn the_table_has_the_expected_shape() {
        assert_eq!(MC.triangles(0).len(), 0);
        assert_eq!(MC.triangles(255).len(), 0);
        // One inside corner: one triangle cutting its three edges.
        assert_eq!(MC.triangles(1).len(), 3);
        // Every case with a crossing has a triangle; the bound is what marching cubes is known for.
        for case in 1..255 {
            assert!(!MC.triangles(case).is_empty(), "case {case:#010b}");
        }
        // As for the classic table: at most five triangles per cell (820 over all 256 cases).
        assert_eq!(MC.max_triangles, 5);
        assert_eq!(
            (0..256).map(|c| MC.triangles(c).len() / 3).sum::<usize>(),
            820
        );
    }

    /// Crack-freeness, case by case: for two cells sharing a face (the one's side 1 is the other's
    /// side 0), the segments on that face join the same pairs of crossings. A segment is a pair of
    /// edges, compared as the positions of their midpoints within the face.
    #[test]
    fn cells_sharing_a_face_draw_the_same_segments_on_it() {
        for axis in 0..3 {
            for a in 0..256 {
                for b in 0..256 {
                    // Cell a's upper face and cell b's lower face hold the same four corners.
                    let on_face = |case: usize, side: usize| -> Vec<usize> {
                        (0..8)
                            .filter(|c| c >> axis & 1 == side)
                            .map(|c| case >> c & 1)
                            .collect()
                    };
                    if on_face(a, 1) != on_face(b, 0) {
                        continue;
                    }
                    let key = |case: usize, face: usize| {
                        let (segs, n) = face_segments(case, face);
                        let mut pairs: Vec<[[i32; 2]; 2]> = segs[..n]
                            .iter()
                            .map(|s| {
                                let mut p = s.map(|e| {
                                    let m = mid2(EDGES[e as usize]);
                                    let mut q = [0; 2];
                                    let mut k = 0;
                                    for (i, v) in m.iter().enumerate() {
                                        if i != axis {
                                            q[k] = *v;
                                            k += 1;
                                        }
                                    }
                                    q
                                });
                                p.sort();
                                p
                            })
                            .collect();
                        pairs.sort();
                        pairs
                    };
                    assert_eq!(
                        key(a, 2 * axis + 1),
                        key(b, 2 * axis),
                        "axis {axis} {a} {b}"
                    );
                }
            }
        }
    }

    /// The table commutes with mirroring: mirroring a case mirrors its loops (the rule has no
    /// preferred direction). Compared through the multiset of triangle-edge sets per loop is
    /// hard, so compare triangle counts and the set of edges used.
    #[test]
    fn mirrored_cases_use_mirrored_edges() {
        let mirror_edge = |e: u8, axis: usize| -> u8 {
            let edge = EDGES[e as usize];
            let (a, b) = (edge.corner ^ (1 << axis), edge.end() ^ (1 << axis));
            let (lo, hi) = (a.min(b), a.max(b));
            EDGES
                .iter()
                .position(|x| x.corner == lo && x.end() == hi)
                .unwrap() as u8
        };
        for axis in 0..3 {
            for case in 0..256 {
                let mut used: Vec<u8> = MC
                    .triangles(case)
                    .iter()
                    .map(|&e| mirror_edge(e, axis))
                    .collect();
                let mut there: Vec<u8> = MC.triangles(mirror(case, axis)).to_vec();
                assert_eq!(used.len(), there.len(), "case {case} axis {axis}");
                used.sort();
                used.dedup();
                there.sort();
                there.dedup();
                assert_eq!(used, there, "case {case} axis {axis}");
            }
        }
    }

    /// Each triangle's normal (on edge midpoints) points from the inside corners toward the
    /// outside ones for the cases with one inside or one outside corner, where that is unambiguous.
    #[test]
    fn single_corner_cases_wind_outward() {
        for c in 0..8u8 {
            for (case, lone_inside) in [(1usize << c, true), (255 ^ (1usize << c), false)] {
                let t = MC.triangles(case);
                assert_eq!(t.len(), 3);
                let p = t
                    .iter()
                    .map(|&e| mid2(EDGES[e as usize]))
                    .collect::<Vec<_>>();
                let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                let away = sub(p[0], corner2(c));
                let d = dot(n, away);
                assert!(if lone_inside { d > 0 } else { d < 0 }, "corner {c}");
            }
        }
    }
}
