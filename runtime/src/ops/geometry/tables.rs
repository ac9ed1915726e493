//! Case tables shared by marching cubes and marching tetrahedra, built at compile time.
//!
//! A *scheme* describes how one cube cell is polygonised: the cell's edges (each from a lower
//! corner `a` to `b = a | dir`, where `dir` is a set of axis bits, so an edge always runs from its
//! smaller to its larger corner) and, for each of the 256 inside/outside configurations of the
//! eight corners, the triangles as triples of those edges. Corner `c` sits at
//! `(c & 1, c >> 1 & 1, c >> 2 & 1)`; bit `c` of a case is set when corner `c` is inside.
//!
//! Both tables are computed by `const fn`s (in `mc.rs` and `mt.rs`) from a rule, not typed in, so
//! they carry their own proof obligations as unit tests: every triangle winds counter-clockwise
//! seen from outside, and the pieces two cells leave on a shared face match.

/// One edge of a cell: its lower corner and its direction (axis bits: 1 = x, 2 = y, 4 = z; a face
/// diagonal has two bits, the body diagonal all three).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    pub corner: u8,
    pub dir: u8,
}

impl Edge {
    pub const fn new(corner: u8, dir: u8) -> Self {
        Edge { corner, dir }
    }

    /// The upper corner.
    pub const fn end(self) -> u8 {
        self.corner | self.dir
    }
}

/// How many triangles a case may have while a table is being built.
pub const RAW_CAP: usize = 16;

/// A table under construction: per case, a triangle count and up to [`RAW_CAP`] triangles.
#[derive(Clone, Copy, Debug)]
pub struct Raw {
    pub count: [u8; 256],
    pub tris: [[u8; 3 * RAW_CAP]; 256],
}

impl Raw {
    pub const EMPTY: Raw = Raw {
        count: [0; 256],
        tris: [[0; 3 * RAW_CAP]; 256],
    };

    /// Appends triangle `(e0, e1, e2)` to case `case`.
    pub const fn push(&mut self, case: usize, e0: u8, e1: u8, e2: u8) {
        let n = self.count[case] as usize;
        assert!(n < RAW_CAP, "a case has more triangles than RAW_CAP");
        self.tris[case][3 * n] = e0;
        self.tris[case][3 * n + 1] = e1;
        self.tris[case][3 * n + 2] = e2;
        self.count[case] = n as u8 + 1;
    }
}

/// Edge indices of all triangles of all cases, concatenated (length for [`flatten`]).
pub const fn flat_len(raw: &Raw) -> usize {
    let mut n = 0;
    let mut c = 0;
    while c < 256 {
        n += 3 * raw.count[c] as usize;
        c += 1;
    }
    n
}

/// The concatenated edge lists.
pub const fn flatten<const N: usize>(raw: &Raw) -> [u8; N] {
    let mut out = [0u8; N];
    let mut n = 0;
    let mut c = 0;
    while c < 256 {
        let mut i = 0;
        while i < 3 * raw.count[c] as usize {
            out[n] = raw.tris[c][i];
            n += 1;
            i += 1;
        }
        c += 1;
    }
    assert!(n == N);
    out
}

/// Where each case's edges start in the flattened list (entry 256 is the end).
pub const fn starts(raw: &Raw) -> [u16; 257] {
    let mut out = [0u16; 257];
    let mut c = 0;
    while c < 256 {
        out[c + 1] = out[c] + 3 * raw.count[c] as u16;
        c += 1;
    }
    out
}

/// The largest triangle count of any case.
pub const fn max_count(raw: &Raw) -> u32 {
    let mut m = 0;
    let mut c = 0;
    while c < 256 {
        if raw.count[c] as u32 > m {
            m = raw.count[c] as u32;
        }
        c += 1;
    }
    m
}

/// A polygonisation scheme: the cell's edges and the case table.
#[derive(Debug)]
pub struct Scheme {
    /// Every edge a triangle may use, indexed by the table.
    pub edges: &'static [Edge],
    /// Directions whose edges lie in one z layer of samples, in the order vertices are emitted.
    pub in_layer: &'static [u8],
    /// Directions whose edges go from one z layer to the next.
    pub cross: &'static [u8],
    /// Case `c`'s triangles are `tri_edges[starts[c]..starts[c + 1]]`, three edges each.
    pub starts: &'static [u16; 257],
    pub tri_edges: &'static [u8],
    /// The most triangles one cell can produce.
    pub max_triangles: u32,
}

impl Scheme {
    /// The triangles of case `case`, as edge triples.
    #[inline]
    pub fn triangles(&self, case: usize) -> &[u8] {
        let (a, b) = (self.starts[case] as usize, self.starts[case + 1] as usize);
        &self.tri_edges[a..b]
    }
}

/// Corner `c` in doubled integer coordinates (so edge midpoints are integers too).
pub const fn corner2(c: u8) -> [i32; 3] {
    [
        2 * (c & 1) as i32,
        2 * (c >> 1 & 1) as i32,
        2 * (c >> 2 & 1) as i32,
    ]
}

/// The midpoint of edge `e`, doubled.
pub const fn mid2(e: Edge) -> [i32; 3] {
    let a = corner2(e.corner);
    let b = corner2(e.end());
    [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2]
}

pub const fn sub(a: [i32; 3], b: [i32; 3]) -> [i32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub const fn cross(a: [i32; 3], b: [i32; 3]) -> [i32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub const fn dot(a: [i32; 3], b: [i32; 3]) -> i32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Whether corner `c` is inside in case `case`.
pub const fn inside(case: usize, c: u8) -> bool {
    case >> c & 1 == 1
}

/// Whether edge `e` has one corner inside and one outside.
pub const fn crosses(case: usize, e: Edge) -> bool {
    inside(case, e.corner) != inside(case, e.end())
}
