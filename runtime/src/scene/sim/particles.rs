//! Particle systems (S3, thesis §3.10): emitters and their particles.
//!
//! **Schedule.** Particle `k = 0, 1, 2, …` of an emitter is born at `t_k = start + k / rate`
//! (with `rate = 0`: the emitter's `count` particles all at once, and with respawn a new
//! generation every lifetime, `t_k = start + ⌊k / count⌋·lifetime`). It lives `L_k = L·(1 −
//! spread·u_k)` seconds (`L = 0`: forever) and occupies slot `k mod count`, so particle
//! `k + count` takes its slot over when it is born: the live count never exceeds `count`, and a
//! particle that expires frees its slot for the next one (the thesis's respawn: "when a particle
//! dies, a new one appears in the emitter with the emitter's initial settings"). Without respawn
//! only the first `count` particles are ever born. Everything a particle starts with — where on
//! the emitter, its velocity within the spread, its lifetime, its turn — comes from R1's hash of
//! the seed and `k`, so particle `k` is the same particle whenever it is evaluated.
//!
//! **Motion.** Gravity `g` along −y and linear drag `c` (`a = g − c·v`). Without collisions this
//! has a closed form, evaluated at any time directly (see [`super`]):
//! `v(τ) = v₀·e^{−cτ} + (1 − e^{−cτ})/c · g`, `p(τ) = p₀ + v₀·(1 − e^{−cτ})/c + g·(τ − (1 −
//! e^{−cτ})/c)/c` (with a series for small `cτ`, and `p₀ + v₀τ + ½gτ²` at `c = 0`). With
//! collisions each particle is stepped at 120 Hz: the velocity decays by `e^{−c·dt}` and gains
//! `g·dt`, then the position moves by `v·dt` (semi-implicit Euler, stable at any drag), then the
//! collision check moves it out of the rock and reflects its whole velocity scaled by the loss
//! factor (S5). A particle born inside the rock is removed.
//!
//! **Looks.** Size and colour are linear in the particle's age over its lifetime (from the
//! first value to the second); the quad turns at `spin` turns per second from a random start.
//! Particles emit from a point, a line (`origin` to `origin + extent`), or the surface of a mesh
//! (uniform by area; a fixed-orientation particle then takes the surface's normal, as moss tufts
//! do; elsewhere the normal is the initial velocity's direction, or +z).

use alloc::vec::Vec;

use super::super::frame::{Blend, Facing};
use super::super::math::{self, Vec3};
use super::super::parts::Shared;
use super::collide::{self, Collider, Hit, Probe};
use super::{DT, in_ball, random};
use crate::field::Field;

/// Random lanes of a particle.
const LANE_WHERE: u32 = 0;
const LANE_U: u32 = 1;
const LANE_V: u32 = 2;
const LANE_SPREAD: u32 = 3;
const LANE_LIFE: u32 = 6;
const LANE_ANGLE: u32 = 7;

/// An emitter: where, when and how many particles are born, how they move and look.
#[derive(Clone, Debug, PartialEq)]
pub struct Emitter {
    pub seed: u32,
    /// Most particles alive at once (the slots), ≥ 1.
    pub count: u32,
    /// Births per second; 0 = all `count` at once (a burst, or a static tuft).
    pub rate: f32,
    /// Seconds a particle lives; 0 = forever.
    pub lifetime: f32,
    /// Share of the lifetime a particle may fall short of it, `[0, 1]`.
    pub lifetime_spread: f32,
    /// Seconds from the scene's start to the first birth.
    pub start: f32,
    /// Whether expired particles are replaced (else only `count` are ever born).
    pub respawn: bool,
    /// A point, or the start of a line, object space.
    pub origin: Vec3,
    /// From the origin to the line's other end (0 for a point).
    pub extent: Vec3,
    /// A `Value::Mesh` to emit from its surface instead (origin and extent are then unused).
    pub surface: Option<Shared>,
    pub velocity: Vec3,
    /// Radius of the ball of random velocity added to `velocity`.
    pub spread: f32,
    /// Acceleration along −y, units per second².
    pub gravity: f32,
    /// Linear drag per second.
    pub drag: f32,
    /// Edge length at birth and at the end of life, object units.
    pub size: [f32; 2],
    /// Linear RGB and opacity at birth and at the end of life.
    pub colour: [[f32; 4]; 2],
    /// Turns per second of the quad about its normal.
    pub spin: f32,
    /// A 2D field, or none for a soft dot.
    pub texture: Option<Shared>,
    pub facing: Facing,
    pub blend: Blend,
    /// Collisions make the system stepped; without, it is closed-form.
    pub collider: Option<Collider>,
    /// A 3D field the particles wet where they hit the rock (the cave's moisture), with
    /// `wetting` added per hit (spread over the eight nearest samples, saturating at 1).
    pub moisture: Option<Shared>,
    pub wetting: f32,
}

/// A particle as it is born: where, how fast, which way its quad faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Birth {
    pub position: Vec3,
    pub velocity: Vec3,
    pub normal: Vec3,
}

/// One slot of a stepped system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    /// The particle in it, or [`Slot::EMPTY`].
    pub k: u64,
    pub p: Vec3,
    pub v: Vec3,
    pub normal: Vec3,
    /// Its birth and death times ([`Emitter::birth`], [`Emitter::death`]), lifetime and
    /// random turn, kept so a step and a frame need not recompute them.
    pub born: f64,
    pub death: f64,
    pub life: f64,
    pub turn: f32,
}

impl Slot {
    pub const EMPTY: u64 = u64::MAX;
}

/// The state of a stepped system: its slots and the next particle to be born.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Swarm {
    pub next: u64,
    pub slots: Vec<Slot>,
}

/// Cumulative triangle areas of a mesh, for emission uniform by area.
pub fn area_cdf(mesh: &crate::field::Mesh) -> Option<Vec<f32>> {
    let mut cdf = Vec::new();
    cdf.try_reserve_exact(mesh.triangle_count()).ok()?;
    let mut sum = 0.0f64;
    for t in mesh.indices.chunks_exact(3) {
        let corner = |i: u32| mesh.positions.get(i as usize).copied().unwrap_or([0.0; 3]);
        let (a, b, c) = (corner(t[0]), corner(t[1]), corner(t[2]));
        let area = 0.5 * math::length(math::cross(math::sub(b, a), math::sub(c, a)));
        if area.is_finite() {
            sum += f64::from(area);
        }
        cdf.push(sum as f32);
    }
    Some(cdf)
}

impl Emitter {
    fn slots(&self) -> u64 {
        u64::from(self.count.max(1))
    }

    /// Whether particles are stepped (they collide) rather than closed-form.
    pub fn stepped(&self) -> bool {
        self.collider.is_some()
    }

    /// Seconds particle `k` lives (∞ for a lifetime of 0).
    pub fn life(&self, k: u64) -> f64 {
        if self.lifetime <= 0.0 {
            return f64::INFINITY;
        }
        let u = random(self.seed, k, LANE_LIFE);
        f64::from(self.lifetime) * f64::from(1.0 - self.lifetime_spread * u)
    }

    /// When particle `k` is born, seconds from the scene's start; `None` if it never is.
    pub fn birth(&self, k: u64) -> Option<f64> {
        let n = self.slots();
        if !self.respawn && k >= n {
            return None;
        }
        let start = f64::from(self.start);
        if self.rate > 0.0 {
            return Some(start + k as f64 / f64::from(self.rate));
        }
        let generation = k / n;
        if generation > 0 && self.lifetime <= 0.0 {
            return None;
        }
        Some(start + generation as f64 * f64::from(self.lifetime))
    }

    /// When particle `k` leaves (expires or is replaced by `k + count`); ∞ if never.
    pub fn death(&self, k: u64) -> f64 {
        let Some(born) = self.birth(k) else {
            return f64::NEG_INFINITY;
        };
        let replaced = k
            .checked_add(self.slots())
            .and_then(|next| self.birth(next))
            .unwrap_or(f64::INFINITY);
        (born + self.life(k)).min(replaced)
    }

    /// The last particle born at or before `t`.
    pub fn latest(&self, t: f64) -> Option<u64> {
        let start = f64::from(self.start);
        if t.is_nan() || t < start {
            return None;
        }
        let n = self.slots();
        let mut k = if self.rate > 0.0 {
            libm::floor((t - start) * f64::from(self.rate)) as u64
        } else if self.lifetime > 0.0 && self.respawn {
            let generation = libm::floor((t - start) / f64::from(self.lifetime)) as u64;
            generation.saturating_mul(n).saturating_add(n - 1)
        } else {
            n - 1
        };
        if self.rate > 0.0 {
            // The division above and `birth`'s may round differently: settle on `birth`'s.
            for _ in 0..4 {
                match self.birth(k.saturating_add(1)) {
                    Some(b) if b <= t => k += 1,
                    _ => break,
                }
            }
            for _ in 0..4 {
                match self.birth(k) {
                    Some(b) if b > t && k > 0 => k -= 1,
                    _ => break,
                }
            }
        }
        if !self.respawn {
            k = k.min(n - 1);
        }
        self.birth(k).is_some_and(|b| b <= t).then_some(k)
    }

    /// The particles alive at `t`, oldest first: at most `count` of them.
    pub fn alive_at(&self, t: f64) -> impl Iterator<Item = u64> + '_ {
        let last = self.latest(t);
        let first = last.map_or(1, |l| l.saturating_sub(self.slots() - 1));
        let end = last.map_or(0, |l| l.saturating_add(1));
        (first..end).filter(move |k| self.death(*k) > t)
    }

    /// Particle `k` as it is born (`cdf`: [`area_cdf`] of the surface, if there is one).
    pub fn spawn(&self, k: u64, cdf: &[f32]) -> Birth {
        let r = |lane| random(self.seed, k, lane);
        let spread = in_ball([r(LANE_SPREAD), r(LANE_SPREAD + 1), r(LANE_SPREAD + 2)]);
        let velocity = math::add(self.velocity, math::scale(spread, self.spread));
        let fallback = math::normalise_or(self.velocity, [0.0, 0.0, 1.0]);
        let on_surface = self
            .surface
            .as_deref()
            .and_then(crate::field::Value::mesh)
            .and_then(|mesh| surface_point(mesh, cdf, [r(LANE_WHERE), r(LANE_U), r(LANE_V)]));
        let (position, normal) = match on_surface {
            Some((p, n)) => (p, n),
            None => (
                math::add(self.origin, math::scale(self.extent, r(LANE_WHERE))),
                fallback,
            ),
        };
        Birth {
            position,
            velocity,
            normal,
        }
    }

    /// Where a ballistic particle born at `p0` with `v0` is `age` seconds later.
    pub fn ballistic(&self, p0: Vec3, v0: Vec3, age: f32) -> Vec3 {
        let (c, g) = (self.drag, self.gravity);
        let x = c * age;
        // `f = (1 − e^{−cτ})/c` and `h = (τ − f)/c`, each with a series where `cτ` is small.
        let (f, h) = if x < 1e-3 {
            (
                age * (1.0 - 0.5 * x + x * x / 6.0),
                age * age * (0.5 - x / 6.0),
            )
        } else {
            let f = -libm::expm1f(-x) / c;
            (f, (age - f) / c)
        };
        [
            p0[0] + v0[0] * f,
            p0[1] + v0[1] * f - g * h,
            p0[2] + v0[2] * f,
        ]
    }

    /// Size, colour and turn of particle `k` at `age` seconds.
    pub fn looks(&self, k: u64, age: f32) -> (f32, [f32; 4], f32) {
        self.looks_with(self.life(k), random(self.seed, k, LANE_ANGLE), age)
    }

    /// [`Emitter::looks`] from the particle's lifetime and random turn.
    pub fn looks_with(&self, life: f64, turn: f32, age: f32) -> (f32, [f32; 4], f32) {
        let f = if life.is_finite() && life > 0.0 {
            ((f64::from(age) / life) as f32).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let size = math::lerp(self.size[0], self.size[1], f);
        let [c0, c1] = self.colour;
        let colour = [
            math::lerp(c0[0], c1[0], f),
            math::lerp(c0[1], c1[1], f),
            math::lerp(c0[2], c1[2], f),
            math::lerp(c0[3], c1[3], f),
        ];
        let turns = math::fract(turn + math::fract(self.spin * age));
        (size, colour, core::f32::consts::TAU * turns)
    }

    /// The slots of a stepped system at the scene's start: the particles born by then.
    pub fn swarm(&self, cdf: &[f32]) -> Option<Swarm> {
        let mut slots = Vec::new();
        slots.try_reserve_exact(self.count.max(1) as usize).ok()?;
        slots.resize(
            self.count.max(1) as usize,
            Slot {
                k: Slot::EMPTY,
                p: [0.0; 3],
                v: [0.0; 3],
                normal: [0.0; 3],
                born: 0.0,
                death: 0.0,
                life: 0.0,
                turn: 0.0,
            },
        );
        let mut swarm = Swarm { next: 0, slots };
        self.settle(&mut swarm, 0.0, cdf);
        Some(swarm)
    }

    /// Births up to `t` (each into its slot, replacing the particle there) and expiries at `t`.
    fn settle(&self, swarm: &mut Swarm, t: f64, cdf: &[f32]) {
        let count = self.slots();
        if let Some(last) = self.latest(t)
            && last >= swarm.next
        {
            // Of more births than slots, only the last `count` can still be alive.
            let first = swarm.next.max(last.saturating_sub(count - 1));
            for k in first..=last {
                let b = self.spawn(k, cdf);
                if let Some(slot) = swarm.slots.get_mut((k % count) as usize) {
                    *slot = Slot {
                        k,
                        p: b.position,
                        v: b.velocity,
                        normal: b.normal,
                        born: self.birth(k).unwrap_or(t),
                        death: self.death(k),
                        life: self.life(k),
                        turn: random(self.seed, k, LANE_ANGLE),
                    };
                }
            }
            swarm.next = last + 1;
        }
        for slot in &mut swarm.slots {
            if slot.k != Slot::EMPTY && slot.death <= t {
                slot.k = Slot::EMPTY;
            }
        }
    }

    /// Step `n` → `n + 1` of a stepped system (see the module docs): the particles alive at
    /// `n/120` s move and collide (wetting `moisture` where they hit), then those born by
    /// `(n + 1)/120` s appear at the emitter and those expired by then go. Returns whether the
    /// moisture was written.
    pub fn step(
        &self,
        swarm: &mut Swarm,
        n: u64,
        cdf: &[f32],
        probe: Option<&Probe<'_>>,
        mut moisture: Option<&mut Field>,
    ) -> bool {
        let decay = libm::expf(-self.drag * DT);
        let fall = self.gravity * DT;
        let bounce = self.collider.as_ref().map_or(1.0, |c| c.bounce);
        let mut wet = false;
        for slot in &mut swarm.slots {
            if slot.k == Slot::EMPTY {
                continue;
            }
            let v = slot.v;
            slot.v = [v[0] * decay, v[1] * decay - fall, v[2] * decay];
            let old = slot.p;
            slot.p = [
                old[0] + slot.v[0] * DT,
                old[1] + slot.v[1] * DT,
                old[2] + slot.v[2] * DT,
            ];
            let Some(probe) = probe else { continue };
            match probe.resolve(old, &mut slot.p) {
                Hit::Clear => {}
                Hit::Surface(normal) => {
                    if math::dot(slot.v, normal) < 0.0 {
                        slot.v = math::scale(collide::reflect(slot.v, normal), bounce);
                    }
                    if let Some(field) = moisture.as_deref_mut()
                        && self.wetting > 0.0
                    {
                        splat(field, slot.p, self.wetting);
                        wet = true;
                    }
                }
                Hit::Stuck => slot.k = Slot::EMPTY,
            }
        }
        let t = (n + 1) as f64 / f64::from(super::STEPS_PER_SECOND);
        self.settle(swarm, t, cdf);
        wet
    }
}

/// A point on the mesh's surface, uniform by area, and the normal there (the vertex normals
/// interpolated, or the face's).
fn surface_point(mesh: &crate::field::Mesh, cdf: &[f32], u: [f32; 3]) -> Option<(Vec3, Vec3)> {
    let total = *cdf.last()?;
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let target = u[0] * total;
    let tri = cdf.partition_point(|c| *c <= target).min(cdf.len() - 1);
    let idx = mesh.indices.get(3 * tri..3 * tri + 3)?;
    let corner = |i: u32| mesh.positions.get(i as usize).copied();
    let (a, b, c) = (corner(idx[0])?, corner(idx[1])?, corner(idx[2])?);
    let (mut s, mut t) = (u[1], u[2]);
    if s + t > 1.0 {
        (s, t) = (1.0 - s, 1.0 - t);
    }
    let p = math::add(
        a,
        math::add(
            math::scale(math::sub(b, a), s),
            math::scale(math::sub(c, a), t),
        ),
    );
    let face = math::normalise_or(
        math::cross(math::sub(b, a), math::sub(c, a)),
        [0.0, 1.0, 0.0],
    );
    let normal = match (
        mesh.normals.get(idx[0] as usize),
        mesh.normals.get(idx[1] as usize),
        mesh.normals.get(idx[2] as usize),
    ) {
        (Some(na), Some(nb), Some(nc)) => {
            let w = 1.0 - s - t;
            math::normalise_or(
                math::add(
                    math::scale(*na, w),
                    math::add(math::scale(*nb, s), math::scale(*nc, t)),
                ),
                face,
            )
        }
        _ => face,
    };
    Some((p, normal))
}

/// Adds `amount` at `p` (object space, `[0, 1)³` over the field) to the field, spread over the
/// eight nearest samples by trilinear weights (with wrap), saturating at 1.
pub fn splat(field: &mut Field, p: Vec3, amount: f32) {
    let shape = field.shape();
    let ch = usize::from(shape.channels);
    let colour = if ch == 4 { 3 } else { ch };
    let mut base = [0i64; 3];
    let mut frac = [0f32; 3];
    for a in 0..3 {
        let x = p[a] * shape.size[a] as f32;
        if !x.is_finite() {
            return;
        }
        let f = libm::floorf(x);
        base[a] = f as i64;
        frac[a] = x - f;
    }
    for corner in 0..8 {
        let d = [corner & 1, corner >> 1 & 1, corner >> 2 & 1];
        let mut w = 1.0;
        for a in 0..3 {
            w *= if d[a] == 1 { frac[a] } else { 1.0 - frac[a] };
        }
        let i = field.index_wrapped(
            base[0] + d[0] as i64,
            base[1] + d[1] as i64,
            base[2] + d[2] as i64,
        );
        if let Some(sample) = field.data_mut().get_mut(i..i + colour) {
            for v in sample {
                *v = (*v + amount * w).min(1.0);
            }
        }
    }
}
