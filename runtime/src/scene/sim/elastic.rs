//! Elastic systems (S4, thesis §3.11): mass-spring networks.
//!
//! Nodes have a mass, a position and a velocity; springs join two nodes with a rest length `l0`
//! and a stiffness `k`. The force on node `i` is eq. 3.16,
//!
//! `F_i = Σ_j −k_ij·(l0_ij / |p_i p_j| − 1)·(p_j − p_i)`,
//!
//! (Hooke's law along the spring: it pulls the ends together when stretched, apart when
//! compressed), plus gravity `m·g` along −y and a linear damping `−c·m·v` (the thesis's systems
//! lose energy somewhere; damping proportional to velocity is the simplest that does). So
//! `a_i = F_i / m − g·ŷ − c·v_i` (eq. 3.13). Anchored nodes do not move. Springs are summed in
//! their list order, each added to one end and subtracted from the other, so the same network
//! gives the same bits everywhere.
//!
//! Two integrators, chosen per system (§3.11.1–2) on the state `y = (p, v)`, `y' = (v, a(p, v))`:
//! the explicit Euler method `y_{n+1} = y_n + dt·f(y_n)` (positions and velocities both from the
//! old state, as the thesis writes it: cheap, and it gains energy every step on an undamped
//! spring), and the classical fourth-order Runge–Kutta method (four evaluations of `f` per step).
//! §3.11.3's stability remark holds: both diverge once `dt·√(k/m)` passes a limit (about 2.8 for
//! RK4; explicit Euler has none without damping), and `tests/sim_elastic.rs` measures the
//! thesis's comparison of Euler at `dt` against RK4 at `4·dt`.
//!
//! A step whose result is not finite is not taken: the network keeps its positions and its
//! velocities become 0 (see [`super`] on stability).

use alloc::vec::Vec;

use super::super::math::Vec3;
use super::super::parts::Shared;
use super::collide::{Collider, Hit, Probe};

/// One spring: the nodes it joins, its rest length and stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub a: u32,
    pub b: u32,
    pub rest: f32,
    pub k: f32,
}

/// How a network's motion is integrated (§3.11.1–2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Explicit Euler: one evaluation per step.
    Euler,
    /// Classical fourth-order Runge–Kutta: four evaluations per step.
    Rk4,
}

/// A mass-spring network: nodes at rest, which of them are anchored, the springs, and the
/// constants of its motion.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Network {
    /// Node positions at the start, object space.
    pub rest: Vec<Vec3>,
    /// One per node.
    pub anchored: Vec<bool>,
    pub springs: Vec<Spring>,
    /// Mass of every node.
    pub mass: f32,
    /// Acceleration along −y, units per second².
    pub gravity: f32,
    /// Velocity damping per second.
    pub damping: f32,
}

/// Positions and velocities of a network's nodes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NetState {
    pub p: Vec<Vec3>,
    pub v: Vec<Vec3>,
}

/// Buffers an integrator works in (not part of the state: a snapshot does not copy them).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    p: Vec<Vec3>,
    v: Vec<Vec3>,
    a: Vec<Vec3>,
    sum_p: Vec<Vec3>,
    sum_v: Vec<Vec3>,
    /// One per spring.
    forces: Vec<Vec3>,
}

impl Scratch {
    /// Buffers for `n` nodes and `springs` springs, or `None` if the allocator refuses.
    pub fn try_new(n: usize, springs: usize) -> Option<Scratch> {
        let buf = || -> Option<Vec<Vec3>> {
            let mut v = Vec::new();
            v.try_reserve_exact(n).ok()?;
            v.resize(n, [0.0; 3]);
            Some(v)
        };
        let mut forces = Vec::new();
        forces.try_reserve_exact(springs).ok()?;
        Some(Scratch {
            p: buf()?,
            v: buf()?,
            a: buf()?,
            sum_p: buf()?,
            sum_v: buf()?,
            forces,
        })
    }
}

#[inline]
fn axpy(y: Vec3, a: f32, x: Vec3) -> Vec3 {
    [y[0] + a * x[0], y[1] + a * x[1], y[2] + a * x[2]]
}

fn finite(v: Vec3) -> bool {
    v[0].is_finite() && v[1].is_finite() && v[2].is_finite()
}

impl Network {
    pub fn nodes(&self) -> usize {
        self.rest.len()
    }

    /// The state at the start: every node at rest.
    pub fn initial(&self) -> Option<NetState> {
        let mut p = Vec::new();
        p.try_reserve_exact(self.rest.len()).ok()?;
        p.extend_from_slice(&self.rest);
        let mut v = Vec::new();
        v.try_reserve_exact(self.rest.len()).ok()?;
        v.resize(self.rest.len(), [0.0; 3]);
        Some(NetState { p, v })
    }

    /// The force of every spring on its first node (eq. 3.16's term; the second node gets its
    /// negation), into `f`. Each spring on its own, so the square roots and divisions of
    /// neighbouring springs overlap instead of waiting for each other's sums.
    fn spring_forces(&self, p: &[Vec3], f: &mut [Vec3]) {
        for (s, out) in self.springs.iter().zip(f.iter_mut()) {
            let (Some(pi), Some(pj)) = (p.get(s.a as usize), p.get(s.b as usize)) else {
                *out = [0.0; 3];
                continue;
            };
            let d = [pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]];
            let len = libm::sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            // Coincident ends: no direction to push along.
            let c = if len > 1e-12 {
                -s.k * (s.rest / len - 1.0)
            } else {
                0.0
            };
            *out = [c * d[0], c * d[1], c * d[2]];
        }
    }

    /// `a(p, v)` for every node (eq. 3.16 + gravity + damping; 0 for anchored nodes).
    /// `forces` holds one entry per spring (scratch).
    pub fn accelerations(&self, p: &[Vec3], v: &[Vec3], a: &mut [Vec3], forces: &mut Vec<Vec3>) {
        forces.resize(self.springs.len(), [0.0; 3]);
        self.spring_forces(p, forces);
        a.fill([0.0; 3]);
        // Summed in spring order, each added to one end and subtracted from the other.
        for (s, f) in self.springs.iter().zip(forces.iter()) {
            if let Some(ai) = a.get_mut(s.a as usize) {
                *ai = [ai[0] + f[0], ai[1] + f[1], ai[2] + f[2]];
            }
            if let Some(aj) = a.get_mut(s.b as usize) {
                *aj = [aj[0] - f[0], aj[1] - f[1], aj[2] - f[2]];
            }
        }
        let inv_m = if self.mass > 0.0 {
            1.0 / self.mass
        } else {
            0.0
        };
        for (i, ai) in a.iter_mut().enumerate() {
            if self.anchored.get(i).copied().unwrap_or(false) {
                *ai = [0.0; 3];
                continue;
            }
            let vi = v.get(i).copied().unwrap_or([0.0; 3]);
            *ai = [
                ai[0] * inv_m - self.damping * vi[0],
                ai[1] * inv_m - self.gravity - self.damping * vi[1],
                ai[2] * inv_m - self.damping * vi[2],
            ];
        }
    }

    /// One step of `dt` with `integrator`. Returns `false` (and leaves the positions, zeroing
    /// the velocities) if the result would not be finite.
    pub fn step(
        &self,
        integrator: Integrator,
        state: &mut NetState,
        dt: f32,
        s: &mut Scratch,
    ) -> bool {
        let n = state.p.len();
        if s.p.len() != n || state.v.len() != n {
            return false;
        }
        match integrator {
            Integrator::Euler => {
                self.accelerations(&state.p, &state.v, &mut s.a, &mut s.forces);
                for i in 0..n {
                    s.p[i] = axpy(state.p[i], dt, state.v[i]);
                    s.v[i] = axpy(state.v[i], dt, s.a[i]);
                }
            }
            Integrator::Rk4 => {
                let half = 0.5 * dt;
                // Stage 1 at y_n.
                self.accelerations(&state.p, &state.v, &mut s.a, &mut s.forces);
                for i in 0..n {
                    s.sum_p[i] = state.v[i];
                    s.sum_v[i] = s.a[i];
                    s.p[i] = axpy(state.p[i], half, state.v[i]);
                    s.v[i] = axpy(state.v[i], half, s.a[i]);
                }
                // Stages 2 and 3 at the midpoints, stage 4 at the end.
                for (weight, reach) in [(2.0, half), (2.0, dt)] {
                    self.accelerations(&s.p, &s.v, &mut s.a, &mut s.forces);
                    for i in 0..n {
                        let vt = s.v[i];
                        s.sum_p[i] = axpy(s.sum_p[i], weight, vt);
                        s.sum_v[i] = axpy(s.sum_v[i], weight, s.a[i]);
                        s.p[i] = axpy(state.p[i], reach, vt);
                        s.v[i] = axpy(state.v[i], reach, s.a[i]);
                    }
                }
                self.accelerations(&s.p, &s.v, &mut s.a, &mut s.forces);
                let sixth = dt / 6.0;
                for i in 0..n {
                    let sp = axpy(s.sum_p[i], 1.0, s.v[i]);
                    let sv = axpy(s.sum_v[i], 1.0, s.a[i]);
                    s.p[i] = axpy(state.p[i], sixth, sp);
                    s.v[i] = axpy(state.v[i], sixth, sv);
                }
            }
        }
        for i in 0..n {
            if self.anchored.get(i).copied().unwrap_or(false) {
                s.p[i] = state.p[i];
                s.v[i] = [0.0; 3];
            }
        }
        if !s.p.iter().chain(&s.v).all(|x| finite(*x)) {
            state.v.fill([0.0; 3]);
            return false;
        }
        // The new state in, the old positions kept in the scratch for collisions.
        core::mem::swap(&mut state.p, &mut s.p);
        core::mem::swap(&mut state.v, &mut s.v);
        true
    }

    /// Moves every free node that ended the last step inside the collider's solid back out, and
    /// reflects the part of its velocity that goes into the surface, scaled by the loss factor:
    /// `v' = v − (1 + bounce)·(v·n)·n` when `v·n < 0`. `old` holds the positions before the step
    /// (what [`Network::step`] leaves in the scratch). A node stuck inside stays where it was
    /// with no velocity.
    pub fn collide(&self, state: &mut NetState, old: &[Vec3], probe: &Probe<'_>, bounce: f32) {
        for (i, (p, v)) in state.p.iter_mut().zip(state.v.iter_mut()).enumerate() {
            if self.anchored.get(i).copied().unwrap_or(false) {
                continue;
            }
            let before = old.get(i).copied().unwrap_or(*p);
            match probe.resolve(before, p) {
                Hit::Clear => {}
                Hit::Surface(n) => {
                    let vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
                    if vn < 0.0 {
                        *v = axpy(*v, -(1.0 + bounce) * vn, n);
                    }
                }
                Hit::Stuck => {
                    *p = before;
                    *v = [0.0; 3];
                }
            }
        }
    }

    /// Kinetic, spring and gravitational energy (in `f64`, for tests and tools).
    pub fn energy(&self, state: &NetState) -> f64 {
        let m = f64::from(self.mass);
        let mut e = 0.0f64;
        for (p, v) in state.p.iter().zip(&state.v) {
            let v2: f64 = v.iter().map(|x| f64::from(*x) * f64::from(*x)).sum();
            e += 0.5 * m * v2 + m * f64::from(self.gravity) * f64::from(p[1]);
        }
        for s in &self.springs {
            let (Some(a), Some(b)) = (state.p.get(s.a as usize), state.p.get(s.b as usize)) else {
                continue;
            };
            let d = libm::sqrt(
                (0..3)
                    .map(|k| {
                        let x = f64::from(b[k]) - f64::from(a[k]);
                        x * x
                    })
                    .sum::<f64>(),
            );
            let stretch = d - f64::from(s.rest);
            e += 0.5 * f64::from(s.k) * stretch * stretch;
        }
        e
    }
}

impl Scratch {
    /// Node positions before the last [`Network::step`] that succeeded.
    pub fn previous(&self) -> &[Vec3] {
        &self.p
    }
}

/// Leaves on a liana: camera-facing particles at some of its nodes (thesis §4.2.3, fig. 4.4).
#[derive(Clone, Debug, PartialEq)]
pub struct Leaves {
    /// The nodes that carry a leaf.
    pub nodes: Vec<u32>,
    /// A 2D field, or none for a soft dot.
    pub texture: Option<Shared>,
    /// Edge length, object units.
    pub size: f32,
    /// Linear RGB and opacity.
    pub colour: [f32; 4],
    /// Seeds each leaf's turn about the view direction.
    pub seed: u32,
}

/// An elastic system: its network, how it is integrated, what it is drawn as, and what it
/// collides with.
#[derive(Clone, Debug, PartialEq)]
pub struct Elastic {
    pub network: Network,
    pub integrator: Integrator,
    /// Steps of `1/(120·substeps)` s per simulation step (stiff networks need more).
    pub substeps: u32,
    /// A `Value::Mesh` whose positions are the nodes at rest (one vertex per node, in node
    /// order), with UVs and the triangles the moving mesh is drawn with.
    pub mesh: Shared,
    /// A `Value::Material`.
    pub material: Shared,
    pub collider: Option<Collider>,
    pub leaves: Option<Leaves>,
}

impl Elastic {
    /// Simulated points: nodes × substeps.
    pub fn points(&self) -> u64 {
        self.network.nodes() as u64 * u64::from(self.substeps.max(1))
    }
}
