//! Simulation (SPEC S3–S5; thesis §3.10–3.12, §4.2.3): particle systems, elastic mass-spring
//! networks, rigid boxes and their collisions against a density field, evaluated inside
//! [`super::Intro`] so that a frame stays a pure function of the program and `t`.
//!
//! **Fixed step from the scene's start.** Every scene simulates at [`STEPS_PER_SECOND`] (120 Hz)
//! from its own start. The frame at `τ` seconds into a scene shows the state after the nearest
//! step, `n = round(120·τ)`, so it never depends on the frame rate, on which frames were asked for
//! before, or on the thread count (the simulation runs on the calling thread, in a fixed order:
//! systems in the order their scene lists them, points in index order). Asking for an earlier
//! time restarts from the latest snapshot before it (or from the scene's start); a snapshot is an
//! exact copy of the state at a step, so it makes seeking faster and never changes an answer.
//! Only the scene on screen keeps its state: moving to another scene drops it.
//!
//! **Closed form where no state is needed.** A particle system without collisions is ballistic
//! (gravity and linear drag integrated exactly): its frame at `τ` is computed directly at `τ`
//! from each particle's birth time, as werkkzeug4's are, so seeking costs nothing and the motion is
//! smooth at any frame rate. Static tufts (no velocity, no gravity, infinite lifetime) are the
//! special case of a ballistic spray that never moves.
//!
//! **Collisions ([`collide`]).** A point collides with a density field (the cave's volume, in the
//! object space its mesh is in: positions are samples divided by the largest axis): it is inside
//! where the trilinear value ([`crate::sample::Sampler`]) is at least the threshold `T`, the one
//! marching tetrahedra used. The response moves the point back to the surface along the path it
//! took (bisection between its position before the step, which is outside, and after), so no point
//! ever ends a step inside; the velocity is reflected about the normal from the gradient and
//! scaled by the loss factor.
//!
//! **The thesis's warning about elastic bodies** (§3.12: changing node velocities from outside the
//! elastic model can destabilise it). What is done here: (1) collisions are applied once per
//! (sub)step *after* the integrator, never between Runge–Kutta's stages, so the derivative the
//! integrator sees stays smooth; (2) a node's position is only moved back along its own path, which
//! never stretches a spring by more than the node moved this step; (3) only the velocity's
//! component into the surface is changed (reflected and scaled by the loss), the tangential part
//! is left to the network's own damping — a particle's whole velocity is scaled, as the thesis
//! says, but scaling a node's tangential velocity would act as friction the springs then fight.
//! `tests/sim_elastic.rs` checks that a carpet pressed against a wall settles, stays finite and
//! loses energy. A network whose state becomes non-finite anyway (stiffness far past the
//! integrator's limit, §3.11.3) is held at its last finite positions with zero velocity, so
//! nothing non-finite ever reaches a frame.
//!
//! **Bounds.** An objects value's static type counts its simulated points (particles, spring
//! nodes × substeps, boxes) in its `extra` figure; `group` and `transform` sum it and bound it by
//! [`crate::Limits::max_points`], and `scene` bounds points × steps (its duration × 120) by
//! [`crate::Limits::max_sim_steps`] — the most work one cold seek can cost — before anything runs.
//!
//! - [`collide`]: points against a density field (S5).
//! - [`particles`]: emitters, closed-form and stepped particles (S3).
//! - [`elastic`]: mass-spring networks, eq. 3.16, Euler and RK4 (S4).
//! - [`shapes`]: the carpet, liana and cobweb generators.
//! - [`boxes`]: a heap of rigid boxes thrown by an impulse.
//! - [`world`]: one scene's systems, their state, snapshots and frame output.

pub mod boxes;
pub mod collide;
pub mod elastic;
pub mod particles;
pub mod shapes;
pub mod world;

pub use boxes::{Box as RigidBox, Boxes};
pub use collide::{Collider, Hit};
pub use elastic::{Elastic, Integrator, Leaves, NetState, Network, Scratch, Spring};
pub use particles::Emitter;
pub use world::SimCounts;

use alloc::sync::Arc;

use super::math::Mat4;

/// Simulation steps per second of scene time.
pub const STEPS_PER_SECOND: u32 = 120;

/// One step, seconds.
pub const DT: f32 = 1.0 / STEPS_PER_SECOND as f32;

/// Bytes an objects value's static type counts per simulated point (the validator's memory
/// figure): the description a generator builds (rest position, springs, the topology mesh's
/// vertex and triangles) with room to spare.
pub const BYTES_PER_POINT: u64 = 256;

/// A simulated system placed in the world: its description, shared (groups copy items), and the
/// transforms of enclosing `transform` operators (object → world), outermost first.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulated<T> {
    pub system: Arc<T>,
    pub parent: Mat4,
}

/// The step a frame `seconds` into a scene shows: the nearest, `round(120·seconds)` (0 for
/// negative or NaN times). Rounding rather than flooring keeps `n / 120.0` (an `f32` a hair
/// below the step's exact time) on step `n`, and frames at 60 fps on every second step.
pub fn step_at(seconds: f32) -> u64 {
    let s = libm::round(f64::from(seconds) * f64::from(STEPS_PER_SECOND));
    if s > 0.0 { s as u64 } else { 0 }
}

/// A float in `[0, 1)` for particle (or node) `index` and purpose `lane` of a system seeded
/// `seed` (R1's hash, so every platform draws the same numbers).
pub fn random(seed: u32, index: u64, lane: u32) -> f32 {
    crate::rng::unit_f32(crate::rng::hash3(
        seed,
        index as u32,
        (index >> 32) as u32,
        lane,
    ))
}

/// A point in the unit ball from three uniform numbers (direction from two, radius ∛ of the third).
pub fn in_ball(u: [f32; 3]) -> [f32; 3] {
    let z = 2.0 * u[0] - 1.0;
    let r_xy = libm::sqrtf((1.0 - z * z).max(0.0));
    let phi = core::f32::consts::TAU * u[1];
    let r = libm::cbrtf(u[2]);
    [
        r * r_xy * libm::cosf(phi),
        r * r_xy * libm::sinf(phi),
        r * z,
    ]
}

/// The uniform scale of an object → world matrix (the length of its first column).
pub fn uniform_scale(m: &Mat4) -> f32 {
    libm::sqrtf(m[0] * m[0] + m[1] * m[1] + m[2] * m[2])
}

/// A direction through the 3 × 3 part of `m`, normalised.
pub fn transform_direction(m: &Mat4, d: [f32; 3], fallback: [f32; 3]) -> [f32; 3] {
    super::math::normalise_or(
        [
            m[0] * d[0] + m[4] * d[1] + m[8] * d[2],
            m[1] * d[0] + m[5] * d[1] + m[9] * d[2],
            m[2] * d[0] + m[6] * d[1] + m[10] * d[2],
        ],
        fallback,
    )
}
