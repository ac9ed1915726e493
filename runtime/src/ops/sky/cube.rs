//! Cube-map geometry, stated once: face order, face orientation, texel centres and the cross
//! layout.
//!
//! A cube map is an `n × n × 6` field; face `f` is the slice `z = f`, so row `r` of the field is
//! row `r mod n` of face `r / n`. Faces come in the order +X, −X, +Y, −Y, +Z, −Z and are oriented
//! as in OpenGL's cube-map face selection (OpenGL 4.6 §8.13, table 8.19): a direction
//! `(rx, ry, rz)` whose major axis is `ma` lands at
//!
//! | face | `ma` | `sc`  | `tc`  |
//! |------|------|-------|-------|
//! | +X   | rx   | −rz   | −ry   |
//! | −X   | rx   | +rz   | −ry   |
//! | +Y   | ry   | +rx   | +rz   |
//! | −Y   | ry   | +rx   | −rz   |
//! | +Z   | rz   | +rx   | −ry   |
//! | −Z   | rz   | −rx   | −ry   |
//!
//! with `s = ½(sc/|ma| + 1)` along a face row (x) and `t = ½(tc/|ma| + 1)` down the rows (y). Row 0
//! of a face is `t ≈ 0`, which is the first row OpenGL's `glTexImage2D` reads, so the six faces can
//! be uploaded as they are stored (`GL_TEXTURE_CUBE_MAP_POSITIVE_X + f`, or layer `f` of a
//! wgpu/Vulkan cube texture, which use the same table; so do D3D and the KTX and DDS file formats).
//! +Y is up: on the four side faces row 0 is the top.
//!
//! **Texel centres.** Texel `(x, y)` of a face of `n` sits at `s = (x + ½)/n`, `t = (y + ½)/n`.
//! This is the one exception to the field convention (`i / n`, lib.rs): cube faces do not tile,
//! they meet their neighbours at the cube's edges, and half-texel centres are what makes the edge
//! texels of two neighbouring faces mirror each other across the seam (and what a GPU samples).
//!
//! **Cross layout.** Drawn in a 4 × 3 grid of `n × n` cells as [`CROSS_CELLS`] says, every face as
//! stored (no flips or rotations), the image is seamless along every shared cell edge:
//!
//! ```text
//!        +Y
//!   −X   +Z   +X   −Z
//!        −Y
//! ```
//!
//! Seen from inside the cube this is the view mirrored left to right (OpenGL's cube maps are
//! left-handed: looking along +Z with +Y up, +X is on the right). A horizontal strip is the six
//! faces side by side in storage order.
//!
//! Alternative rejected: a right-handed orientation of our own (or equirectangular storage). Every
//! consumer — exporters, the GL/wgpu player, DDS/KTX files — would need a remapping step, and each
//! such step is a chance to flip a face.

/// Faces of a cube map, in storage order (the `z` index of the `n × n × 6` field).
pub const FACES: usize = 6;
/// Face index of +X.
pub const POS_X: usize = 0;
/// Face index of −X.
pub const NEG_X: usize = 1;
/// Face index of +Y (up).
pub const POS_Y: usize = 2;
/// Face index of −Y (down).
pub const NEG_Y: usize = 3;
/// Face index of +Z.
pub const POS_Z: usize = 4;
/// Face index of −Z.
pub const NEG_Z: usize = 5;

/// Column and row (in units of one face) of each face in a 4 × 3 horizontal cross, indexed by face.
pub const CROSS_CELLS: [[u32; 2]; FACES] = [[2, 1], [0, 1], [1, 0], [1, 2], [1, 1], [3, 1]];

/// The point on the cube `[−1, 1]³` seen at face coordinates `(s, t)` of `face`, not normalised:
/// the major axis is ±1, the other two are `a = 2s − 1` and `b = 2t − 1` placed as table 8.19 says.
/// Coordinates outside `[0, 1]` continue on the face's plane; a face index past 5 reads as −Z.
#[inline]
pub fn cube_point(face: usize, s: f32, t: f32) -> [f32; 3] {
    let a = 2.0 * s - 1.0;
    let b = 2.0 * t - 1.0;
    match face {
        POS_X => [1.0, -b, -a],
        NEG_X => [-1.0, -b, a],
        POS_Y => [a, 1.0, b],
        NEG_Y => [a, -1.0, -b],
        POS_Z => [a, -b, 1.0],
        _ => [-a, -b, -1.0],
    }
}

/// The unit direction from the cube's centre through face coordinates `(s, t)` of `face`
/// (`s` along a face row, `t` down the rows, both in `[0, 1]`): [`cube_point`] normalised.
#[inline]
pub fn cube_direction(face: usize, s: f32, t: f32) -> [f32; 3] {
    normalise(cube_point(face, s, t))
}

/// The unit direction through the centre of texel `(x, y)` of `face` of a cube map with faces of
/// `n × n` texels: [`cube_direction`] at `s = (x + ½)/n`, `t = (y + ½)/n`.
#[inline]
pub fn texel_direction(face: usize, x: u32, y: u32, n: u32) -> [f32; 3] {
    let n = n as f32;
    cube_direction(face, (x as f32 + 0.5) / n, (y as f32 + 0.5) / n)
}

/// The face and face coordinates `(s, t)` a direction lands on (table 8.19): the inverse of
/// [`cube_direction`]. Ties between axes of equal magnitude go to X before Y before Z; the zero
/// vector reads as the centre of −Z.
pub fn cube_face_coords(d: [f32; 3]) -> (usize, f32, f32) {
    let [x, y, z] = d;
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let (face, ma, sc, tc) = if ax >= ay && ax >= az {
        if x >= 0.0 {
            (POS_X, ax, -z, -y)
        } else {
            (NEG_X, ax, z, -y)
        }
    } else if ay >= az {
        if y >= 0.0 {
            (POS_Y, ay, x, z)
        } else {
            (NEG_Y, ay, x, -z)
        }
    } else if z >= 0.0 {
        (POS_Z, az, x, -y)
    } else {
        (NEG_Z, az, -x, -y)
    };
    if ma == 0.0 {
        return (NEG_Z, 0.5, 0.5);
    }
    (face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))
}

/// The texel `(face, x, y)` of a cube map with faces of `n × n` that a direction lands in (nearest
/// texel, clamped into the face).
pub fn texel_of(d: [f32; 3], n: u32) -> (usize, u32, u32) {
    let (face, s, t) = cube_face_coords(d);
    let texel = |c: f32| ((c * n as f32) as u32).min(n.saturating_sub(1));
    (face, texel(s), texel(t))
}

/// The unit direction of azimuth and elevation given in turns: azimuth 0 is +Z and ¼ is +X (so it
/// increases to the right across the cross), elevation ¼ is straight up (+Y).
/// `(cos e · sin a, sin e, cos e · cos a)` with `a = 2π·azimuth`, `e = 2π·elevation`.
pub fn azimuth_elevation(azimuth_turns: f32, elevation_turns: f32) -> [f32; 3] {
    let a = core::f32::consts::TAU * azimuth_turns;
    let e = core::f32::consts::TAU * elevation_turns;
    let ce = libm::cosf(e);
    [ce * libm::sinf(a), libm::sinf(e), ce * libm::cosf(a)]
}

/// `v / |v|`; the zero vector stays zero.
#[inline]
pub fn normalise(v: [f32; 3]) -> [f32; 3] {
    let len = libm::sqrtf(dot(v, v));
    if len == 0.0 {
        return v;
    }
    [v[0] / len, v[1] / len, v[2] / len]
}

#[inline]
pub fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
