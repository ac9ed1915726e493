//! The marching-tetrahedra table (G3, thesis §3.6.3, fig. 3.14), generated at compile time.
//!
//! The cube is cut into six tetrahedra that share its main diagonal, corner 0 → corner 7 (the
//! Kuhn/Freudenthal split): for each ordering `(a, b, c)` of the axes, the tetrahedron
//! `0, eₐ, eₐ + e_b, 7`. Every face diagonal it uses runs from the face's lowest corner to its
//! highest, in every cell, so neighbouring cubes cut their shared face the same way and the mesh
//! is watertight without any ambiguity handling (the reason the thesis chose this algorithm).
//!
//! A tetrahedron has 16 cases: none or all inside gives nothing; one corner apart gives a
//! triangle across its three edges; two and two gives a quad across four edges, as two
//! triangles. Rather than storing the 16-case table and looping over six tetrahedra per cell at
//! run time, the six are folded into one 256-case table over the cube's 19 edges (12 cube edges,
//! 6 face diagonals, the main diagonal) by a `const fn`, so marching tetrahedra runs through the
//! same cell loop as marching cubes. Windings are fixed by a sign test on edge midpoints: the
//! triangle's normal must point from the tetrahedron's inside corners toward its outside ones.

use super::tables::{
    Edge, Raw, Scheme, corner2, cross, dot, flat_len, flatten, inside, max_count, mid2, starts, sub,
};

/// The 12 cube edges (as in marching cubes), then the face diagonals from each face's lowest
/// corner (xy at z = 0, 1; xz at y = 0, 1; yz at x = 0, 1), then the main diagonal.
pub const EDGES: [Edge; 19] = [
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
    Edge::new(0, 3),
    Edge::new(4, 3),
    Edge::new(0, 5),
    Edge::new(2, 5),
    Edge::new(0, 6),
    Edge::new(1, 6),
    Edge::new(0, 7),
];

/// The six tetrahedra: corners `0, eₐ, eₐ + e_b, 7` for each axis order.
pub const TETS: [[u8; 4]; 6] = {
    const ORDERS: [[u8; 2]; 6] = [[0, 1], [0, 2], [1, 0], [1, 2], [2, 0], [2, 1]];
    let mut out = [[0u8; 4]; 6];
    let mut i = 0;
    while i < 6 {
        let [a, b] = ORDERS[i];
        out[i] = [0, 1 << a, (1 << a) | (1 << b), 7];
        i += 1;
    }
    out
};

/// The edge between corners `p` and `q`.
const fn edge_between(p: u8, q: u8) -> u8 {
    let (lo, hi) = if p < q { (p, q) } else { (q, p) };
    let mut e = 0;
    while e < EDGES.len() {
        if EDGES[e].corner == lo && EDGES[e].end() == hi {
            return e as u8;
        }
        e += 1;
    }
    panic!("no such edge")
}

/// Pushes the triangle over edges `e` with the winding whose normal has a positive dot product
/// with `toward_outside`.
const fn push_oriented(raw: &mut Raw, case: usize, e: [u8; 3], toward_outside: [i32; 3]) {
    let p0 = mid2(EDGES[e[0] as usize]);
    let p1 = mid2(EDGES[e[1] as usize]);
    let p2 = mid2(EDGES[e[2] as usize]);
    let d = dot(cross(sub(p1, p0), sub(p2, p0)), toward_outside);
    assert!(d != 0);
    if d > 0 {
        raw.push(case, e[0], e[1], e[2]);
    } else {
        raw.push(case, e[0], e[2], e[1]);
    }
}

const fn build() -> Raw {
    let mut raw = Raw::EMPTY;
    let mut case = 0;
    while case < 256 {
        let mut t = 0;
        while t < 6 {
            let v = TETS[t];
            let mut ins = [0u8; 4];
            let mut outs = [0u8; 4];
            let (mut ni, mut no) = (0, 0);
            let mut k = 0;
            while k < 4 {
                if inside(case, v[k]) {
                    ins[ni] = v[k];
                    ni += 1;
                } else {
                    outs[no] = v[k];
                    no += 1;
                }
                k += 1;
            }
            // From the centroid of the inside corners toward that of the outside ones (scaled).
            let (mut si, mut so) = ([0i32; 3], [0i32; 3]);
            let mut k = 0;
            while k < 3 {
                let mut j = 0;
                while j < ni {
                    si[k] += corner2(ins[j])[k];
                    j += 1;
                }
                let mut j = 0;
                while j < no {
                    so[k] += corner2(outs[j])[k];
                    j += 1;
                }
                k += 1;
            }
            let toward = [
                so[0] * ni as i32 - si[0] * no as i32,
                so[1] * ni as i32 - si[1] * no as i32,
                so[2] * ni as i32 - si[2] * no as i32,
            ];
            if ni == 1 || no == 1 {
                let (lone, rest) = if ni == 1 {
                    (ins[0], outs)
                } else {
                    (outs[0], ins)
                };
                let e = [
                    edge_between(lone, rest[0]),
                    edge_between(lone, rest[1]),
                    edge_between(lone, rest[2]),
                ];
                push_oriented(&mut raw, case, e, toward);
            } else if ni == 2 {
                // The quad i0o0, i0o1, i1o1, i1o0 (consecutive edges share a corner).
                let q = [
                    edge_between(ins[0], outs[0]),
                    edge_between(ins[0], outs[1]),
                    edge_between(ins[1], outs[1]),
                    edge_between(ins[1], outs[0]),
                ];
                let p0 = mid2(EDGES[q[0] as usize]);
                let p1 = mid2(EDGES[q[1] as usize]);
                let p2 = mid2(EDGES[q[2] as usize]);
                if dot(cross(sub(p1, p0), sub(p2, p0)), toward) > 0 {
                    raw.push(case, q[0], q[1], q[2]);
                    raw.push(case, q[0], q[2], q[3]);
                } else {
                    raw.push(case, q[0], q[3], q[2]);
                    raw.push(case, q[0], q[2], q[1]);
                }
            }
            t += 1;
        }
        case += 1;
    }
    raw
}

const RAW: Raw = build();
static TRI_EDGES: [u8; flat_len(&RAW)] = flatten(&RAW);
static STARTS: [u16; 257] = starts(&RAW);

/// Marching tetrahedra: the 19 edges and the folded six-tetrahedra table.
pub static MT: Scheme = Scheme {
    edges: &EDGES,
    in_layer: &[1, 2, 3],
    cross: &[4, 5, 6, 7],
    starts: &STARTS,
    tri_edges: &TRI_EDGES,
    max_triangles: max_count(&RAW),
};

#[cfg(test)]
mod tests {
    use super::super::tables::crosses;
    use super::*;

    #[test]
    fn six_tetrahedra_fill_the_cube() {
        // Each has volume 1/6 of the unit cube: |det| = 1 in unit coordinates (8 doubled).
        for t in TETS {
            let p = t.map(corner2);
            let det = dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0])));
            assert_eq!(det.abs(), 8);
        }
    }

    #[test]
    fn the_table_has_the_expected_shape() {
        assert!(MT.triangles(0).is_empty() && MT.triangles(255).is_empty());
        // At most two triangles per tetrahedron.
        assert_eq!(MT.max_triangles, 12);
        for case in 0..256 {
            for &e in MT.triangles(case) {
                assert!(
                    crosses(case, EDGES[e as usize]),
                    "case {case} uses edge {e}"
                );
            }
        }
        // Corner 0 alone is in all six tetrahedra: six triangles around the corner.
        assert_eq!(MT.triangles(1).len(), 18);
        // Corner 1 alone is in two of them.
        assert_eq!(MT.triangles(2).len(), 6);
    }
}
