//! Cameras (S7; thesis §3.15, eqs. 3.17–3.19, figs 3.29–3.30): where the camera is at each moment.
//!
//! A **key path** holds key points of ten numbers — position, view vector, up vector, field of
//! view — each at a time, and interpolates all ten piecewise by Catmull–Rom. The thesis spreads its
//! keys evenly over the path's length (eq. 3.18); here every key carries its own time, so an artist
//! can hold a shot or hurry through one. The curve is the cubic Hermite form of Catmull–Rom with
//! finite-difference tangents in *seconds*,
//!
//! `m_i = (v_{i+1} − v_{i−1}) / (t_{i+1} − t_{i−1})`, and on segment `i` with `Δ = t_{i+1} − t_i`,
//! `u = (t − t_i)/Δ`: `v = h00(u)·v_i + h10(u)·Δ·m_i + h01(u)·v_{i+1} + h11(u)·Δ·m_{i+1}`.
//!
//! With evenly spaced keys this is exactly eq. 3.17's matrix (`Δ·m_i = (v_{i+1} − v_{i−1})/2`);
//! with uneven ones it stays C¹ *in time* (both segments meeting at a key use the same tangent per
//! second), which the thesis's per-segment parameter would not be. Neighbours outside the path
//! repeat the first or last key (the thesis's clamp), placed as far before the first key as the
//! second key is after it, so the curve starts and ends with half the chord's slope; before the
//! first key the camera rests on it, after the last on the last. Two keys at the same time make a
//! cut. The view vector is normalised after interpolation and the up vector only has to point
//! roughly up (the view matrix orthogonalises it).
//!
//! The two effects of §3.15.1 are cameras of their own, closed-form in time: an **orbit** around a
//! point with a narrow field of view (fig 3.30), and a **dolly zoom** (fig 3.29) that moves toward
//! (or away from) a subject while widening (narrowing) the field of view so that the subject keeps
//! its size on screen: at distance `d` the view is `2·atan(w / 2d)` wide for a framed width `w`.

use alloc::vec::Vec;

use super::math::{self, Vec3};

/// One key point: ten numbers at a time (seconds from the scene's start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub time: f32,
    pub position: Vec3,
    /// Where the camera looks (any length).
    pub view: Vec3,
    /// Roughly up; sets the roll.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov: f32,
}

impl Key {
    /// Lanes per key in a decoded `Keys` parameter: time and the ten numbers.
    pub const LANES: usize = 11;

    /// From `Key::LANES` lanes.
    pub fn from_lanes(l: &[f32]) -> Key {
        let at = |i: usize| l.get(i).copied().unwrap_or(0.0);
        Key {
            time: at(0),
            position: [at(1), at(2), at(3)],
            view: [at(4), at(5), at(6)],
            up: [at(7), at(8), at(9)],
            fov: at(10),
        }
    }

    fn numbers(&self) -> [f32; 10] {
        let (p, v, u) = (self.position, self.view, self.up);
        [
            p[0], p[1], p[2], v[0], v[1], v[2], u[0], u[1], u[2], self.fov,
        ]
    }
}

/// An orbit around `centre` (fig 3.30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub centre: Vec3,
    /// Horizontal distance from the centre.
    pub radius: f32,
    /// Height of the camera above the centre.
    pub height: f32,
    /// Turns per second (counter-clockwise seen from above when positive).
    pub speed: f32,
    /// Angle at t = 0, turns (0 = on the +Z side of the centre).
    pub phase: f32,
    /// Vertical field of view, degrees.
    pub fov: f32,
}

/// A dolly zoom toward a subject (fig 3.29).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dolly {
    pub subject: Vec3,
    /// The direction the camera looks along: yaw about +Y and pitch, degrees (yaw 0, pitch 0
    /// looks along −Z).
    pub yaw: f32,
    pub pitch: f32,
    /// Distance from the subject at the start and at the end of the move.
    pub from: f32,
    pub to: f32,
    /// Seconds the move takes (it holds the end afterwards).
    pub duration: f32,
    /// Width framed at the subject's distance: the subject keeps its size on screen.
    pub width: f32,
    /// Ease in and out (smoothstep) instead of a constant speed.
    pub smooth: bool,
}

/// A camera: what the `camera_path`, `orbit` and `dolly_zoom` operators make.
#[derive(Clone, Debug, PartialEq)]
pub enum Camera {
    /// Key points interpolated by Catmull–Rom; at least one key, times non-decreasing.
    Path(Vec<Key>),
    Orbit(Orbit),
    Dolly(Dolly),
}

/// Where the camera is and what it sees, at one moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub position: Vec3,
    /// Unit vector the camera looks along.
    pub forward: Vec3,
    /// Roughly up (not necessarily orthogonal to `forward`).
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

impl View {
    /// The right-handed view matrix (world → view, looking down −Z), column-major.
    pub fn view_matrix(&self) -> math::Mat4 {
        math::look_to(self.position, self.forward, self.up)
    }
}

const UP: Vec3 = [0.0, 1.0, 0.0];
const MIN_FOV: f32 = 1.0;
const MAX_FOV: f32 = 170.0;

fn fov_radians(degrees: f32) -> f32 {
    degrees.clamp(MIN_FOV, MAX_FOV).to_radians()
}

impl Camera {
    /// The camera at `t` seconds from its scene's start.
    pub fn at(&self, t: f32) -> View {
        match self {
            Camera::Path(keys) => path_at(keys, t),
            Camera::Orbit(o) => {
                let angle = core::f32::consts::TAU * (o.phase + o.speed * t);
                let position = [
                    o.centre[0] + o.radius * libm::sinf(angle),
                    o.centre[1] + o.height,
                    o.centre[2] + o.radius * libm::cosf(angle),
                ];
                View {
                    position,
                    forward: math::normalise_or(math::sub(o.centre, position), [0.0, 0.0, -1.0]),
                    up: UP,
                    fov_y: fov_radians(o.fov),
                }
            }
            Camera::Dolly(d) => {
                let mut s = if d.duration > 0.0 {
                    (t / d.duration).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                if d.smooth {
                    s = math::smoothstep(0.0, 1.0, s);
                }
                let distance = math::lerp(d.from, d.to, s).max(1e-4);
                let forward = direction(d.yaw, d.pitch);
                View {
                    position: math::sub(d.subject, math::scale(forward, distance)),
                    forward,
                    up: UP,
                    fov_y: (2.0 * libm::atanf(d.width / (2.0 * distance)))
                        .clamp(fov_radians(MIN_FOV), fov_radians(MAX_FOV)),
                }
            }
        }
    }

    /// Number of key points (1 for the closed-form cameras).
    pub fn key_count(&self) -> usize {
        match self {
            Camera::Path(keys) => keys.len(),
            _ => 1,
        }
    }
}

/// The unit vector looking along yaw (about +Y) and pitch, degrees; (0, 0) is −Z.
pub fn direction(yaw: f32, pitch: f32) -> Vec3 {
    let (y, p) = (yaw.to_radians(), pitch.to_radians());
    let cp = libm::cosf(p);
    [-libm::sinf(y) * cp, libm::sinf(p), -libm::cosf(y) * cp]
}

/// Catmull–Rom through `keys` (module docs).
fn path_at(keys: &[Key], t: f32) -> View {
    let Some(first) = keys.first() else {
        return View {
            position: [0.0; 3],
            forward: [0.0, 0.0, -1.0],
            up: UP,
            fov_y: fov_radians(60.0),
        };
    };
    let n = keys.len();
    let numbers = if n == 1 || t.is_nan() || t <= first.time {
        first.numbers()
    } else if t >= keys[n - 1].time {
        keys[n - 1].numbers()
    } else {
        // The segment i with keys[i].time <= t < keys[i + 1].time (times do not decrease).
        let i = keys
            .partition_point(|k| k.time <= t)
            .saturating_sub(1)
            .min(n - 2);
        segment(keys, i, t)
    };
    let [px, py, pz, vx, vy, vz, ux, uy, uz, fov] = numbers;
    View {
        position: [px, py, pz],
        forward: math::normalise_or([vx, vy, vz], [0.0, 0.0, -1.0]),
        up: math::normalise_or([ux, uy, uz], UP),
        fov_y: fov_radians(fov),
    }
}

/// The tangent per second at key `i`: the chord between its neighbours over their time span.
/// Past an end of the path — or across a cut, where a neighbour shares key `i`'s time — the
/// missing neighbour repeats key `i`, mirrored in time, which halves the one-sided slope (the
/// thesis's clamp; with even spacing, eq. 3.17's tangent).
fn tangent(keys: &[Key], i: usize) -> [f32; 10] {
    let k = &keys[i];
    let left = i
        .checked_sub(1)
        .map(|j| &keys[j])
        .filter(|l| l.time < k.time);
    let right = keys.get(i + 1).filter(|r| r.time > k.time);
    let v = k.numbers();
    let mut m = [0.0; 10];
    let (a, b, span) = match (left, right) {
        (Some(l), Some(r)) => (l.numbers(), r.numbers(), r.time - l.time),
        (None, Some(r)) => (v, r.numbers(), 2.0 * (r.time - k.time)),
        (Some(l), None) => (l.numbers(), v, 2.0 * (k.time - l.time)),
        (None, None) => return m,
    };
    if span > 0.0 {
        for c in 0..10 {
            m[c] = (b[c] - a[c]) / span;
        }
    }
    m
}

fn segment(keys: &[Key], i: usize, t: f32) -> [f32; 10] {
    let (a, b) = (&keys[i], &keys[i + 1]);
    let delta = b.time - a.time;
    if delta <= 0.0 {
        return b.numbers();
    }
    let u = ((t - a.time) / delta).clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = -2.0 * u3 + 3.0 * u2;
    let h11 = u3 - u2;
    let (va, vb) = (a.numbers(), b.numbers());
    let (ma, mb) = (tangent(keys, i), tangent(keys, i + 1));
    let mut out = [0.0; 10];
    for c in 0..10 {
        out[c] = h00 * va[c] + h10 * delta * ma[c] + h01 * vb[c] + h11 * delta * mb[c];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    fn key(time: f32, x: f32, fov: f32) -> Key {
        Key {
            time,
            position: [x, 2.0 * x, -x],
            view: [0.0, 0.0, -1.0],
            up: UP,
            fov,
        }
    }

    #[test]
    fn uniform_keys_give_the_thesis_matrix() {
        // Eq. 3.17 with v0..v3 = 0, 1, 4, 9 at u = 0.5.
        let keys: Vec<Key> = [0.0, 1.0, 4.0, 9.0]
            .iter()
            .enumerate()
            .map(|(i, x)| key(i as f32, *x, 60.0))
            .collect();
        let u: f32 = 0.5;
        let c = [
            0.5 * (-u + 2.0 * u * u - u * u * u),
            0.5 * (2.0 - 5.0 * u * u + 3.0 * u * u * u),
            0.5 * (u + 4.0 * u * u - 3.0 * u * u * u),
            0.5 * (-u * u + u * u * u),
        ];
        let expected = c[0] * 0.0 + c[1] * 1.0 + c[2] * 4.0 + c[3] * 9.0;
        let got = Camera::Path(keys).at(1.5).position[0];
        assert!((got - expected).abs() < 1e-5, "{got} vs {expected}");
    }

    #[test]
    fn a_single_key_holds_and_a_cut_jumps() {
        let one = Camera::Path(vec![key(3.0, 1.0, 40.0)]);
        assert_eq!(one.at(-5.0), one.at(100.0));
        let cut = Camera::Path(vec![
            key(0.0, 0.0, 60.0),
            key(1.0, 0.0, 60.0),
            key(1.0, 5.0, 60.0),
        ]);
        assert_eq!(cut.at(1.0).position[0], 5.0);
        assert!(cut.at(0.999).position[0].abs() < 1e-3);
    }

    #[test]
    fn orbit_keeps_its_distance_and_looks_at_the_centre() {
        let o = Camera::Orbit(Orbit {
            centre: [1.0, 2.0, 3.0],
            radius: 4.0,
            height: 3.0,
            speed: 0.1,
            phase: 0.25,
            fov: 15.0,
        });
        for i in 0..20 {
            let v = o.at(i as f32 * 0.7);
            let d = math::sub(v.position, [1.0, 2.0, 3.0]);
            assert!((math::length(d) - 5.0).abs() < 1e-4);
            let back = math::normalise_or(math::scale(d, -1.0), [0.0; 3]);
            assert!(math::dot(back, v.forward) > 0.9999);
        }
    }
}
