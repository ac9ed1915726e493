//! The little vector and matrix arithmetic the scene half needs, in `f32` with `libm`, so every
//! platform computes the same bits (no SIMD, no fused multiply-add: each operation is one IEEE
//! operation in a fixed order).
//!
//! Conventions, stated once: right-handed world, +Y up; a camera looks along its `forward` vector
//! (view space −Z), as OpenGL, glTF and glam's `look_to_rh` do. Matrices are column-major
//! `[f32; 16]` (element `(row r, column c)` at `c·4 + r`), the layout WGSL, glam and OpenGL take
//! without a transpose. Angles in parameters are degrees or turns, as each parameter says; the
//! functions here take radians.

pub type Vec3 = [f32; 3];
/// A column-major 4 × 4 matrix.
pub type Mat4 = [f32; 16];

pub const IDENTITY: Mat4 = [
    1.0, 0.0, 0.0, 0.0, //
    0.0, 1.0, 0.0, 0.0, //
    0.0, 0.0, 1.0, 0.0, //
    0.0, 0.0, 0.0, 1.0,
];

#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn scale(a: Vec3, s: f32) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub fn length(a: Vec3) -> f32 {
    libm::sqrtf(dot(a, a))
}

/// `v / |v|`, or `fallback` when `v` is (nearly) zero or not finite.
pub fn normalise_or(v: Vec3, fallback: Vec3) -> Vec3 {
    let len = length(v);
    if len > 1e-12 && len.is_finite() {
        scale(v, 1.0 / len)
    } else {
        fallback
    }
}

/// Linear interpolation `a + (b − a)·t`.
#[inline]
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// `x − ⌊x⌋`, in `[0, 1)`.
#[inline]
pub fn fract(x: f32) -> f32 {
    let f = x - libm::floorf(x);
    // `x` just below an integer can round `f` up to exactly 1.
    if f >= 1.0 { 0.0 } else { f }
}

/// Hermite smoothstep of `x` between `e0` and `e1`, clamped to `[0, 1]`.
pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    if e1 == e0 {
        return if x < e0 { 0.0 } else { 1.0 };
    }
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `a · b`.
pub fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut out = [0.0; 16];
    for c in 0..4 {
        for r in 0..4 {
            let mut s = 0.0;
            for k in 0..4 {
                s += a[k * 4 + r] * b[c * 4 + k];
            }
            out[c * 4 + r] = s;
        }
    }
    out
}

/// The point `p` transformed by `m` (w = 1).
pub fn transform_point(m: &Mat4, p: Vec3) -> Vec3 {
    [
        m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12],
        m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
        m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14],
    ]
}

/// Translation · rotation · uniform scale. The rotation is yaw about +Y, then pitch about the
/// yawed +X, then roll about the resulting +Z (`R = Ry(yaw)·Rx(pitch)·Rz(roll)`), in radians.
pub fn trs(position: Vec3, yaw: f32, pitch: f32, roll: f32, s: f32) -> Mat4 {
    let (sy, cy) = (libm::sinf(yaw), libm::cosf(yaw));
    let (sp, cp) = (libm::sinf(pitch), libm::cosf(pitch));
    let (sr, cr) = (libm::sinf(roll), libm::cosf(roll));
    // Columns of Ry·Rx·Rz.
    let x = [cy * cr + sy * sp * sr, cp * sr, -sy * cr + cy * sp * sr];
    let y = [-cy * sr + sy * sp * cr, cp * cr, sy * sr + cy * sp * cr];
    let z = [sy * cp, -sp, cy * cp];
    [
        x[0] * s,
        x[1] * s,
        x[2] * s,
        0.0,
        y[0] * s,
        y[1] * s,
        y[2] * s,
        0.0,
        z[0] * s,
        z[1] * s,
        z[2] * s,
        0.0,
        position[0],
        position[1],
        position[2],
        1.0,
    ]
}

/// The right-handed view matrix of a camera at `eye` looking along `forward` with `up` roughly
/// up (glam's `Mat4::look_to_rh`): world → view space, the camera looking down view −Z.
pub fn look_to(eye: Vec3, forward: Vec3, up: Vec3) -> Mat4 {
    let f = normalise_or(forward, [0.0, 0.0, -1.0]);
    let s = normalise_or(
        cross(f, up),
        normalise_or(cross(f, [0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]),
    );
    let u = cross(s, f);
    [
        s[0],
        u[0],
        -f[0],
        0.0,
        s[1],
        u[1],
        -f[1],
        0.0,
        s[2],
        u[2],
        -f[2],
        0.0,
        -dot(s, eye),
        -dot(u, eye),
        dot(f, eye),
        1.0,
    ]
}

/// A right-handed perspective projection onto wgpu's depth range `[0, 1]` (glam's
/// `Mat4::perspective_rh`), `fov_y` in radians, `aspect` = width / height.
pub fn perspective(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / libm::tanf(0.5 * fov_y);
    let range = far / (near - far);
    [
        f / aspect,
        0.0,
        0.0,
        0.0,
        0.0,
        f,
        0.0,
        0.0,
        0.0,
        0.0,
        range,
        -1.0,
        0.0,
        0.0,
        range * near,
        0.0,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f32], b: &[f32]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    #[test]
    fn look_to_maps_the_eye_to_the_origin_and_forward_to_minus_z() {
        let eye = [1.0, 2.0, 3.0];
        let v = look_to(eye, [0.0, 0.0, -2.0], [0.0, 1.0, 0.0]);
        assert!(close(&transform_point(&v, eye), &[0.0, 0.0, 0.0]));
        assert!(close(
            &transform_point(&v, [1.0, 2.0, 2.0]),
            &[0.0, 0.0, -1.0]
        ));
        assert!(close(
            &transform_point(&v, [1.0, 3.0, 3.0]),
            &[0.0, 1.0, 0.0]
        ));
        assert!(close(
            &transform_point(&v, [2.0, 2.0, 3.0]),
            &[1.0, 0.0, 0.0]
        ));
        // Looking straight up with up = +Y still gives a rotation (no NaN).
        let up = look_to(eye, [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]);
        assert!(up.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn trs_rotates_in_the_stated_order() {
        let quarter = core::f32::consts::FRAC_PI_2;
        // Yaw a quarter turn: +Z goes to +X.
        let m = trs([0.0; 3], quarter, 0.0, 0.0, 1.0);
        assert!(close(
            &transform_point(&m, [0.0, 0.0, 1.0]),
            &[1.0, 0.0, 0.0]
        ));
        // Pitch a quarter turn: +Z goes to −Y (nose down).
        let m = trs([0.0; 3], 0.0, quarter, 0.0, 1.0);
        assert!(close(
            &transform_point(&m, [0.0, 0.0, 1.0]),
            &[0.0, -1.0, 0.0]
        ));
        let m = trs([5.0, 0.0, 0.0], 0.0, 0.0, 0.0, 2.0);
        assert!(close(
            &transform_point(&m, [1.0, 1.0, 1.0]),
            &[7.0, 2.0, 2.0]
        ));
        let id = trs([0.0; 3], 0.0, 0.0, 0.0, 1.0);
        assert!(close(&mul(&id, &m), &m));
    }

    #[test]
    fn perspective_maps_near_and_far_to_the_depth_range() {
        let p = perspective(1.0, 1.5, 0.1, 100.0);
        let project = |z: f32| {
            let clip_z = p[10] * z + p[14];
            let clip_w = p[11] * z;
            clip_z / clip_w
        };
        assert!((project(-0.1) - 0.0).abs() < 1e-6);
        assert!((project(-100.0) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn fract_stays_below_one() {
        assert_eq!(fract(-1e-9), 0.0);
        assert_eq!(fract(2.25), 0.25);
        assert!(fract(-0.25) - 0.75 < 1e-7);
    }
}
