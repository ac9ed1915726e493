//! The simulation operators (S3–S5, thesis §3.10–3.12, §4.2.3): particle emitters, the carpet,
//! liana and cobweb elastic systems, and a heap of boxes. Each makes an objects value holding one
//! [`Item`] — a description of the system (for elastic systems: the generated network and the
//! mesh it is drawn as) — that groups, transforms and scenes take like any object; the motion is
//! simulated by [`crate::Intro`] (see [`crate::scene::sim`]). `infer` counts the system's
//! simulated points in the value's type and bounds them by [`crate::Limits::max_points`].
//!
//! Every system lives in the object space of the volume it collides with (a cave mesh's space:
//! `[0, 1)³` over the volume's largest axis), so a cave object and its systems under one
//! `transform` line up; gravity is −y there.

use alloc::sync::Arc;
use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::{Kind, Mesh, Value};
use crate::scene::frame::{Blend, Facing};
use crate::scene::math::{self, Mat4};
use crate::scene::parts::{Item, Objects, Shared};
use crate::scene::sim::shapes::{self, Anchors, Built};
use crate::scene::sim::{Boxes, Collider, Elastic, Emitter, Integrator, Leaves, Simulated, boxes};

use super::def::{Counted, InferCtx, Inferred, OpCtx, Params, TypeError, oom};
use super::scene::{D2, D3, bounded, linear_rgba, optional_field, part, shared};

/// Lane `i` of the parameters as an integer count.
fn lane(ctx: &InferCtx<'_>, i: usize) -> u64 {
    ctx.params.get(i).map_or(0, |v| *v as u64)
}

/// An objects value of one item with `points` simulated points.
fn system(ctx: &InferCtx<'_>, points: u64, work: u64) -> Result<Inferred, TypeError> {
    bounded(Counted::Points, points, ctx.limits.max_points)?;
    part(Kind::Object, 1, points, work.max(1))
}

fn one(item: Item) -> Result<Value, ExecError> {
    let mut items = Vec::new();
    items.try_reserve_exact(1).map_err(|_| oom())?;
    items.push(item);
    Ok(Value::Object(Objects { items }))
}

fn collider(volume: Option<Shared>, threshold: f32, bounce: f32) -> Option<Collider> {
    volume.map(|volume| Collider {
        volume,
        threshold,
        bounce,
    })
}

// --- Particles ------------------------------------------------------------------------------

/// Inputs: volume (3D, collisions), texture (2D), surface (a mesh to emit from), moisture (3D).
pub fn infer_particles(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    optional_field(ctx, 0, D3, 1)?;
    optional_field(ctx, 1, D2, 1)?;
    optional_field(ctx, 3, D3, 1)?;
    system(ctx, lane(ctx, 1), 1)
}

pub fn run_particles(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (volume, texture) = (shared(ctx, 0), shared(ctx, 1));
    let (surface, moisture) = (shared(ctx, 2), shared(ctx, 3));
    let seed = p.u32();
    let count = p.u32().max(1);
    let (rate, lifetime, lifetime_spread, start) = (p.f32(), p.f32(), p.f32(), p.seconds());
    let respawn = p.u32() == 1;
    let origin = [p.f32(), p.f32(), p.f32()];
    let extent = [p.f32(), p.f32(), p.f32()];
    let velocity = [p.f32(), p.f32(), p.f32()];
    let (spread, gravity, drag) = (p.f32(), p.f32(), p.f32());
    let size = [p.f32(), p.f32()];
    let colour = [linear_rgba(p.rgba()), linear_rgba(p.rgba())];
    let spin = p.f32();
    let facing = if p.u32() == 1 {
        Facing::Fixed
    } else {
        Facing::Camera
    };
    let blend = if p.u32() == 1 {
        Blend::Additive
    } else {
        Blend::Alpha
    };
    let (threshold, bounce, wetting) = (p.f32(), p.f32(), p.f32());
    let emitter = Emitter {
        seed,
        count,
        rate,
        lifetime,
        lifetime_spread,
        start,
        respawn,
        origin,
        extent,
        surface,
        velocity,
        spread,
        gravity,
        drag,
        size,
        colour,
        spin,
        texture,
        facing,
        blend,
        collider: collider(volume, threshold, bounce),
        moisture,
        wetting,
    };
    one(Item::Particles(Simulated {
        system: Arc::new(emitter),
        parent: math::IDENTITY,
    }))
}

// --- Elastic systems ------------------------------------------------------------------------

/// Lanes of the parameters every elastic system has, after its shape's (see `ELASTIC` in
/// `mod.rs`): mass, stiffness, damping, gravity, integrator, substeps, threshold, bounce.
const SUBSTEPS_AFTER_SHAPE: usize = 5;

/// The common parameters, the placement, and the collider.
struct Common {
    mass: f32,
    stiffness: f32,
    damping: f32,
    gravity: f32,
    integrator: Integrator,
    substeps: u32,
    threshold: f32,
    bounce: f32,
    placement: Mat4,
}

fn common(p: &mut Params<'_>) -> Common {
    let (mass, stiffness, damping, gravity) = (p.f32(), p.f32(), p.f32(), p.f32());
    let integrator = if p.u32() == 0 {
        Integrator::Euler
    } else {
        Integrator::Rk4
    };
    let substeps = p.u32().max(1);
    let (threshold, bounce) = (p.f32(), p.f32());
    let (x, y, z) = (p.f32(), p.f32(), p.f32());
    let [yaw, pitch, roll] = [p.f32(), p.f32(), p.f32()].map(f32::to_radians);
    Common {
        mass,
        stiffness,
        damping,
        gravity,
        integrator,
        substeps,
        threshold,
        bounce,
        placement: math::trs([x, y, z], yaw, pitch, roll, 1.0),
    }
}

fn elastic(
    built: Built,
    c: &Common,
    material: Shared,
    volume: Option<Shared>,
    leaves: Option<Leaves>,
) -> Result<Value, ExecError> {
    let mut network = built.network;
    network.mass = c.mass;
    network.gravity = c.gravity;
    network.damping = c.damping;
    let system = Elastic {
        network,
        integrator: c.integrator,
        substeps: c.substeps,
        mesh: Arc::new(Value::Mesh(built.mesh)),
        material,
        collider: collider(volume, c.threshold, c.bounce),
        leaves,
    };
    one(Item::Elastic(Simulated {
        system: Arc::new(system),
        parent: math::IDENTITY,
    }))
}

fn infer_elastic(
    ctx: &InferCtx<'_>,
    nodes: u64,
    shape_lanes: usize,
) -> Result<Inferred, TypeError> {
    optional_field(ctx, 0, D3, 1)?;
    let substeps = lane(ctx, shape_lanes + SUBSTEPS_AFTER_SHAPE).max(1);
    system(ctx, nodes.saturating_mul(substeps), nodes)
}

/// Inputs: volume, material. Shape: columns, rows, width, height, anchors, bend.
pub fn infer_carpet(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let (nodes, _) = shapes::carpet_counts(lane(ctx, 0) as u32, lane(ctx, 1) as u32, true);
    infer_elastic(ctx, nodes, 6)
}

pub fn run_carpet(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (volume, material) = (shared(ctx, 0), super::scene::required(ctx, 1));
    let (cols, rows, width, height) = (p.u32(), p.u32(), p.f32(), p.f32());
    let anchors = if p.u32() == 1 {
        Anchors::TopCorners
    } else {
        Anchors::TopEdge
    };
    let bend = p.f32();
    let c = common(&mut p);
    let built = shapes::carpet(
        c.placement,
        cols,
        rows,
        width,
        height,
        anchors,
        c.stiffness,
        bend,
    )
    .ok_or_else(oom)?;
    elastic(built, &c, material, volume, None)
}

/// Inputs: volume, leaf texture, material. Shape: segments, length, radius, leaves per segment;
/// then after the common ones: leaf size, leaf colour, seed.
pub fn infer_liana(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    optional_field(ctx, 1, D2, 1)?;
    let (nodes, _) = shapes::liana_counts(lane(ctx, 0) as u32);
    infer_elastic(ctx, nodes, 4)
}

pub fn run_liana(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (volume, texture) = (shared(ctx, 0), shared(ctx, 1));
    let material = super::scene::required(ctx, 2);
    let (segments, length, radius, per_segment) = (p.u32(), p.f32(), p.f32(), p.u32());
    let c = common(&mut p);
    let (size, colour, seed) = (p.f32(), linear_rgba(p.rgba()), p.u32());
    let mut built = shapes::liana(
        c.placement,
        segments,
        length,
        radius,
        c.stiffness,
        per_segment,
    )
    .ok_or_else(oom)?;
    let leaves = (!built.leaves.is_empty()).then(|| Leaves {
        nodes: core::mem::take(&mut built.leaves),
        texture,
        size,
        colour,
        seed,
    });
    elastic(built, &c, material, volume, leaves)
}

/// Inputs: volume, material. Shape: spokes, rings, radius, tension.
pub fn infer_cobweb(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let (nodes, _) = shapes::cobweb_counts(lane(ctx, 0) as u32, lane(ctx, 1) as u32);
    infer_elastic(ctx, nodes, 4)
}

pub fn run_cobweb(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (volume, material) = (shared(ctx, 0), super::scene::required(ctx, 1));
    let (spokes, rings, radius, tension) = (p.u32(), p.u32(), p.f32(), p.f32());
    let c = common(&mut p);
    let built =
        shapes::cobweb(c.placement, spokes, rings, radius, tension, c.stiffness).ok_or_else(oom)?;
    elastic(built, &c, material, volume, None)
}

// --- Boxes ----------------------------------------------------------------------------------

/// Inputs: volume, material. Parameters: seed, count, …
pub fn infer_boxes(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    optional_field(ctx, 0, D3, 1)?;
    let count = lane(ctx, 1);
    system(ctx, count, count)
}

pub fn run_boxes(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (volume, material) = (shared(ctx, 0), super::scene::required(ctx, 1));
    let (seed, count, size) = (p.u32(), p.u32().max(1), p.f32());
    let base = [p.f32(), p.f32(), p.f32()];
    let explode_at = p.seconds();
    let (strength, up, spin, gravity) = (p.f32(), p.f32(), p.f32(), p.f32());
    let (threshold, bounce) = (p.f32(), p.f32());
    let rest = boxes::heap(count, size, base, seed).ok_or_else(oom)?;
    let mesh: Mesh = boxes::unit_box();
    let system = Boxes {
        rest,
        size,
        explode_at,
        centre: base,
        strength,
        up,
        spin,
        gravity,
        seed,
        mesh: Arc::new(Value::Mesh(mesh)),
        material,
        collider: collider(volume, threshold, bounce),
    };
    one(Item::Boxes(Simulated {
        system: Arc::new(system),
        parent: math::IDENTITY,
    }))
}
