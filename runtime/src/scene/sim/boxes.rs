//! A heap of rigid boxes that an explosion throws about (thesis §4.2.3: "the scene explodes at
//! the end"), done simply: each box is a point mass with an orientation (the thesis names rigid
//! bodies as future work, §5). The boxes rest in a stepped pyramid until `explode_at`; then each
//! gets a velocity away from the heap's base centre (`strength`, plus `up` upward, a little
//! random) and a random spin, falls under gravity, and bounces off the volume like a particle
//! (its centre collides; the velocity and the spin are scaled by the loss factor at every
//! bounce). Boxes do not collide with each other. Each is drawn as one `DrawObject`: the unit box
//! mesh scaled by `size`, turned by its orientation, at its centre.

use alloc::vec::Vec;

use super::super::math::{self, Mat4, Vec3};
use super::super::parts::Shared;
use super::collide::{self, Collider, Hit, Probe};
use super::{DT, in_ball, random};
use crate::field::Mesh;

/// One box's state: centre, velocity, orientation (unit quaternion x, y, z, w), angular
/// velocity (radians per second, object space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Box {
    pub p: Vec3,
    pub v: Vec3,
    pub q: [f32; 4],
    pub w: Vec3,
}

/// The state of a heap: whether it has exploded, and its boxes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoxState {
    pub exploded: bool,
    pub boxes: Vec<Box>,
}

/// A heap of boxes and its explosion.
#[derive(Clone, Debug, PartialEq)]
pub struct Boxes {
    /// Each box's centre and yaw (radians) at rest, object space.
    pub rest: Vec<(Vec3, f32)>,
    /// Edge length.
    pub size: f32,
    /// Seconds from the scene's start.
    pub explode_at: f32,
    /// Where the blast comes from (the heap's base centre).
    pub centre: Vec3,
    /// Speed away from the centre, and speed added upward, units per second.
    pub strength: f32,
    pub up: f32,
    /// Turns per second of the random spin.
    pub spin: f32,
    pub gravity: f32,
    pub seed: u32,
    /// A `Value::Mesh`: the unit box `[−½, ½]³`.
    pub mesh: Shared,
    /// A `Value::Material`.
    pub material: Shared,
    pub collider: Option<Collider>,
}

/// Centres and yaws of `count` boxes of edge `size` stacked as a stepped pyramid on `base`
/// (layer `L` of side `n − L`, each on the gaps of the one below), each turned a little.
pub fn heap(count: u32, size: f32, base: Vec3, seed: u32) -> Option<Vec<(Vec3, f32)>> {
    let mut out = Vec::new();
    out.try_reserve_exact(count as usize).ok()?;
    let mut n = 1u32;
    while (0..n)
        .map(|l| u64::from(n - l) * u64::from(n - l))
        .sum::<u64>()
        < u64::from(count)
    {
        n += 1;
    }
    let spacing = size * 1.05;
    'layers: for layer in 0..n {
        let side = n - layer;
        for j in 0..side {
            for i in 0..side {
                if out.len() as u32 >= count {
                    break 'layers;
                }
                let half = (side - 1) as f32 * 0.5;
                let k = out.len() as u64;
                let yaw = 0.4 * (random(seed, k, 0) - 0.5);
                out.push((
                    [
                        base[0] + (i as f32 - half) * spacing,
                        base[1] + size * (0.5 + layer as f32),
                        base[2] + (j as f32 - half) * spacing,
                    ],
                    yaw,
                ));
            }
        }
    }
    Some(out)
}

/// The unit box `[−½, ½]³`: four vertices per face with the face's normal and UVs, two
/// triangles per face wound counter-clockwise seen from outside.
pub fn unit_box() -> Mesh {
    let mut m = Mesh::default();
    // Each face: normal, and two axes spanning it with `u × v = normal`.
    let faces: [(Vec3, Vec3, Vec3); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (n, u, v) in faces {
        let first = m.positions.len() as u32;
        for (su, sv) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)] {
            m.positions.push(math::add(
                math::scale(n, 0.5),
                math::add(math::scale(u, su), math::scale(v, sv)),
            ));
            m.normals.push(n);
            m.uvs.push([su + 0.5, 0.5 - sv]);
        }
        m.indices
            .extend_from_slice(&[first, first + 1, first + 2, first, first + 2, first + 3]);
    }
    m
}

/// The rotation of a unit quaternion as a column-major matrix, scaled by `s`, at `p`.
pub fn model(p: Vec3, q: [f32; 4], s: f32) -> Mat4 {
    let [x, y, z, w] = q;
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    [
        (1.0 - 2.0 * (yy + zz)) * s,
        2.0 * (xy + wz) * s,
        2.0 * (xz - wy) * s,
        0.0,
        2.0 * (xy - wz) * s,
        (1.0 - 2.0 * (xx + zz)) * s,
        2.0 * (yz + wx) * s,
        0.0,
        2.0 * (xz + wy) * s,
        2.0 * (yz - wx) * s,
        (1.0 - 2.0 * (xx + yy)) * s,
        0.0,
        p[0],
        p[1],
        p[2],
        1.0,
    ]
}

fn normalise_quat(q: [f32; 4]) -> [f32; 4] {
    let l = libm::sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if l > 1e-12 && l.is_finite() {
        [q[0] / l, q[1] / l, q[2] / l, q[3] / l]
    } else {
        [0.0, 0.0, 0.0, 1.0]
    }
}

impl Boxes {
    /// The heap at rest.
    pub fn initial(&self) -> Option<BoxState> {
        let mut boxes = Vec::new();
        boxes.try_reserve_exact(self.rest.len()).ok()?;
        boxes.extend(self.rest.iter().map(|(p, yaw)| Box {
            p: *p,
            v: [0.0; 3],
            q: [0.0, libm::sinf(0.5 * yaw), 0.0, libm::cosf(0.5 * yaw)],
            w: [0.0; 3],
        }));
        Some(BoxState {
            exploded: false,
            boxes,
        })
    }

    /// Step `n` → `n + 1`: nothing before the explosion; at it, the blast; after, flight.
    pub fn step(&self, state: &mut BoxState, n: u64, probe: Option<&Probe<'_>>) {
        let t = n as f64 / f64::from(super::STEPS_PER_SECOND);
        if !state.exploded {
            if t < f64::from(self.explode_at) {
                return;
            }
            state.exploded = true;
            for (k, b) in state.boxes.iter_mut().enumerate() {
                let r = |lane| random(self.seed, k as u64, lane);
                let jitter = math::scale(in_ball([r(1), r(2), r(3)]), 0.5 * self.size);
                let away = math::normalise_or(
                    math::add(math::sub(b.p, self.centre), jitter),
                    [0.0, 1.0, 0.0],
                );
                b.v = math::add(
                    math::scale(away, self.strength * (0.75 + 0.5 * r(4))),
                    [0.0, self.up * (0.5 + r(5)), 0.0],
                );
                b.w = math::scale(
                    in_ball([r(6), r(7), r(8)]),
                    core::f32::consts::TAU * self.spin,
                );
            }
        }
        let bounce = self.collider.as_ref().map_or(1.0, |c| c.bounce);
        for b in &mut state.boxes {
            b.v[1] -= self.gravity * DT;
            let old = b.p;
            b.p = math::add(old, math::scale(b.v, DT));
            if let Some(probe) = probe {
                match probe.resolve(old, &mut b.p) {
                    Hit::Clear => {}
                    Hit::Surface(normal) => {
                        if math::dot(b.v, normal) < 0.0 {
                            b.v = math::scale(collide::reflect(b.v, normal), bounce);
                            b.w = math::scale(b.w, bounce);
                        }
                    }
                    Hit::Stuck => {
                        b.p = old;
                        b.v = [0.0; 3];
                        b.w = [0.0; 3];
                    }
                }
            }
            // q' = q + ½·dt·(ω, 0) ⊗ q, renormalised.
            let [x, y, z, w] = b.q;
            let [ox, oy, oz] = b.w;
            let h = 0.5 * DT;
            b.q = normalise_quat([
                x + h * (ox * w + oy * z - oz * y),
                y + h * (oy * w + oz * x - ox * z),
                z + h * (oz * w + ox * y - oy * x),
                w - h * (ox * x + oy * y + oz * z),
            ]);
        }
    }
}
