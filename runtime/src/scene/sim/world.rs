//! One scene's simulation: its systems (resolved against the intro's resource and material
//! tables), their state at the current step, the snapshots kept for seeking, and what they put
//! into a frame.
//!
//! **Seeking.** The state is at some step `s`; a frame at step `n` restarts from the latest
//! snapshot at or before `n` when that is later than `s` or when `n < s` (from the scene's start
//! without one), and steps forward from there. While stepping forward, a copy of the state is kept every `interval` steps (one second
//! of scene time, or more for long scenes: at most [`MAX_SNAPSHOTS`] copies and
//! [`SNAPSHOT_BUDGET`] bytes per scene). A snapshot is the whole state — slots, nodes, boxes, the
//! moisture the scene has written — so stepping on from it does exactly what stepping on from
//! the scene's start would have done at that step.
//!
//! **Failure.** The state's memory is bounded by validation (points per scene); if the allocator
//! still refuses it, the scene is drawn without its simulated systems rather than aborting, and a
//! snapshot that cannot be allocated is skipped.

use alloc::sync::Arc;
use alloc::vec::Vec;

use super::super::frame::{
    Blend, DrawObject, Facing, Frame, MaterialId, MovingMesh, Particle, ParticleBatch, ResourceId,
    TextureUpdate, Vertex,
};
use super::super::math::{self, Mat4, Vec3};
use super::super::parts::Shared;
use super::boxes::{self, BoxState, Boxes};
use super::elastic::{Elastic, NetState, Scratch};
use super::particles::{self, Emitter, Slot, Swarm};
use super::{STEPS_PER_SECOND, step_at, transform_direction, uniform_scale};
use crate::field::Value;

/// Most snapshots one scene keeps.
pub const MAX_SNAPSHOTS: u64 = 64;
/// Most bytes one scene's snapshots take together.
pub const SNAPSHOT_BUDGET: u64 = 64 << 20;

/// What a scene simulates, for reports (`grotto frame --json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SimCounts {
    /// Particle systems, elastic systems and box heaps.
    pub systems: u32,
    /// Particle slots (the most particles alive at once), leaves included.
    pub particles: u64,
    /// Spring nodes and springs of every elastic system.
    pub nodes: u64,
    pub springs: u64,
    pub boxes: u64,
}

#[derive(Clone, Debug)]
enum System {
    Particles {
        desc: Arc<Emitter>,
        /// Cumulative triangle areas of the emitting surface (empty without one).
        cdf: Vec<f32>,
        texture: Option<ResourceId>,
        /// Index into [`World::wet`].
        wet: Option<usize>,
    },
    Elastic {
        desc: Arc<Elastic>,
        topology: ResourceId,
        material: MaterialId,
        leaves: Option<ResourceId>,
    },
    Boxes {
        desc: Arc<Boxes>,
        mesh: ResourceId,
        material: MaterialId,
        /// Cycles per second through the material's animated textures.
        speed: [f32; 2],
    },
}

#[derive(Clone, Debug)]
enum SysState {
    /// Closed-form: nothing to keep.
    Closed,
    Swarm(Swarm),
    Net(NetState),
    Boxes(BoxState),
}

/// A texture the scene's particles write into, as it is now.
#[derive(Clone, Debug)]
struct Wet {
    field: Value,
    /// 0 while it is as the program made it; else changes with every write.
    version: u64,
}

#[derive(Clone, Debug)]
struct State {
    step: u64,
    systems: Vec<SysState>,
    wet: Vec<Wet>,
}

fn try_clone_vec<T: Clone>(v: &[T]) -> Option<Vec<T>> {
    let mut out = Vec::new();
    out.try_reserve_exact(v.len()).ok()?;
    out.extend_from_slice(v);
    Some(out)
}

impl State {
    fn bytes(&self) -> u64 {
        let sys: u64 = self
            .systems
            .iter()
            .map(|s| match s {
                SysState::Closed => 0,
                SysState::Swarm(w) => w.slots.len() as u64 * size_of::<Slot>() as u64,
                SysState::Net(n) => (n.p.len() + n.v.len()) as u64 * 12,
                SysState::Boxes(b) => b.boxes.len() as u64 * size_of::<boxes::Box>() as u64,
            })
            .sum();
        let wet: u64 = self.wet.iter().map(|w| w.field.bytes() as u64).sum();
        sys + wet + 64
    }

    /// A copy, or `None` if the allocator refuses.
    fn try_clone(&self) -> Option<State> {
        let mut systems = Vec::new();
        systems.try_reserve_exact(self.systems.len()).ok()?;
        for s in &self.systems {
            systems.push(match s {
                SysState::Closed => SysState::Closed,
                SysState::Swarm(w) => SysState::Swarm(Swarm {
                    next: w.next,
                    slots: try_clone_vec(&w.slots)?,
                }),
                SysState::Net(n) => SysState::Net(NetState {
                    p: try_clone_vec(&n.p)?,
                    v: try_clone_vec(&n.v)?,
                }),
                SysState::Boxes(b) => SysState::Boxes(BoxState {
                    exploded: b.exploded,
                    boxes: try_clone_vec(&b.boxes)?,
                }),
            });
        }
        let mut wet = Vec::new();
        wet.try_reserve_exact(self.wet.len()).ok()?;
        for w in &self.wet {
            let field = w.field.field()?;
            let data = try_clone_vec(field.data())?;
            wet.push(Wet {
                field: Value::Field(crate::field::Field::from_vec(field.shape(), data)?),
                version: w.version,
            });
        }
        Some(State {
            step: self.step,
            systems,
            wet,
        })
    }
}

/// One scene's simulated systems and their state.
#[derive(Clone, Debug)]
pub struct World {
    scene: u32,
    last_step: u64,
    systems: Vec<(System, Mat4)>,
    /// Textures written by particles: the resource and the data the program made.
    wet: Vec<(ResourceId, Shared)>,
    state: Option<State>,
    snapshots: Vec<State>,
    interval: u64,
    /// Set when the state could not be allocated: the systems are not drawn.
    failed: bool,
    scratch: Vec<Option<Scratch>>,
    /// The task each system is stepped in (see [`advance`]).
    tasks: Vec<usize>,
    threads: usize,
    normals: Vec<Vec3>,
    order: Vec<u64>,
    sorted: Vec<Particle>,
}

impl World {
    /// An empty world for scene `scene` of `duration` seconds.
    pub fn new(scene: u32, duration: f32) -> World {
        World {
            scene,
            last_step: step_at(duration),
            systems: Vec::new(),
            wet: Vec::new(),
            state: None,
            snapshots: Vec::new(),
            interval: 0,
            failed: false,
            scratch: Vec::new(),
            tasks: Vec::new(),
            threads: 1,
            normals: Vec::new(),
            order: Vec::new(),
            sorted: Vec::new(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.systems.is_empty()
    }

    /// A particle system; `moisture`: the texture it wets and its data as the program made it.
    pub fn add_particles(
        &mut self,
        desc: Arc<Emitter>,
        parent: Mat4,
        texture: Option<ResourceId>,
        moisture: Option<(ResourceId, Shared)>,
    ) {
        let cdf = desc
            .surface
            .as_deref()
            .and_then(Value::mesh)
            .and_then(particles::area_cdf)
            .unwrap_or_default();
        let wet = moisture.map(|(id, data)| match self.wet.iter().position(|w| w.0 == id) {
            Some(i) => i,
            None => {
                self.wet.push((id, data));
                self.wet.len() - 1
            }
        });
        self.systems.push((
            System::Particles {
                desc,
                cdf,
                texture,
                wet,
            },
            parent,
        ));
    }

    pub fn add_elastic(
        &mut self,
        desc: Arc<Elastic>,
        parent: Mat4,
        topology: ResourceId,
        material: MaterialId,
        leaves: Option<ResourceId>,
    ) {
        self.systems.push((
            System::Elastic {
                desc,
                topology,
                material,
                leaves,
            },
            parent,
        ));
    }

    pub fn add_boxes(
        &mut self,
        desc: Arc<Boxes>,
        parent: Mat4,
        mesh: ResourceId,
        material: MaterialId,
        speed: [f32; 2],
    ) {
        self.systems.push((
            System::Boxes {
                desc,
                mesh,
                material,
                speed,
            },
            parent,
        ));
    }

    /// The textures this scene's particles write into.
    pub fn wet_resources(&self) -> impl Iterator<Item = ResourceId> + '_ {
        self.wet.iter().map(|w| w.0)
    }

    /// The current data of a texture this scene writes into (while its state is kept).
    pub fn resource(&self, id: ResourceId) -> Option<&Value> {
        let i = self.wet.iter().position(|w| w.0 == id)?;
        self.state.as_ref()?.wet.get(i).map(|w| &w.field)
    }

    /// Drops the state and the snapshots (the scene is no longer on screen).
    pub fn release(&mut self) {
        self.state = None;
        self.snapshots = Vec::new();
        self.scratch = Vec::new();
        self.failed = false;
    }

    /// Whether snapshots are kept (for seeking), the step the state is at, and how many.
    pub fn status(&self) -> (Option<u64>, usize) {
        (self.state.as_ref().map(|s| s.step), self.snapshots.len())
    }

    pub fn counts(&self) -> SimCounts {
        let mut c = SimCounts {
            systems: self.systems.len() as u32,
            ..SimCounts::default()
        };
        for (s, _) in &self.systems {
            match s {
                System::Particles { desc, .. } => c.particles += u64::from(desc.count),
                System::Elastic { desc, .. } => {
                    c.nodes += desc.network.nodes() as u64;
                    c.springs += desc.network.springs.len() as u64;
                    c.particles += desc.leaves.as_ref().map_or(0, |l| l.nodes.len() as u64);
                }
                System::Boxes { desc, .. } => c.boxes += desc.rest.len() as u64,
            }
        }
        c
    }

    fn initial(&self) -> Option<State> {
        let mut systems = Vec::new();
        systems.try_reserve_exact(self.systems.len()).ok()?;
        for (s, _) in &self.systems {
            systems.push(match s {
                System::Particles { desc, cdf, .. } if desc.stepped() => {
                    SysState::Swarm(desc.swarm(cdf)?)
                }
                System::Particles { .. } => SysState::Closed,
                System::Elastic { desc, .. } => SysState::Net(desc.network.initial()?),
                System::Boxes { desc, .. } => SysState::Boxes(desc.initial()?),
            });
        }
        let mut wet = Vec::new();
        wet.try_reserve_exact(self.wet.len()).ok()?;
        for (_, data) in &self.wet {
            let field = data.field()?;
            wet.push(Wet {
                field: Value::Field(crate::field::Field::from_vec(
                    field.shape(),
                    try_clone_vec(field.data())?,
                )?),
                version: 0,
            });
        }
        Some(State {
            step: 0,
            systems,
            wet,
        })
    }

    /// Allocates the state at the scene's start (and the integrators' buffers).
    fn start(&mut self) -> Option<()> {
        let state = self.initial()?;
        let mut scratch = Vec::new();
        scratch.try_reserve_exact(self.systems.len()).ok()?;
        for (s, _) in &self.systems {
            scratch.push(match s {
                System::Elastic { desc, .. } => Some(Scratch::try_new(
                    desc.network.nodes(),
                    desc.network.springs.len(),
                )?),
                _ => None,
            });
        }
        let per = state.bytes().max(1);
        let count = MAX_SNAPSHOTS.min(SNAPSHOT_BUDGET / per);
        let dynamic = state.systems.iter().any(|s| !matches!(s, SysState::Closed));
        self.interval = if count == 0 || !dynamic {
            0
        } else {
            u64::from(STEPS_PER_SECOND).max(self.last_step.div_ceil(count))
        };
        // One task per system, except that particle systems wetting the same texture share one.
        let mut tasks = Vec::new();
        tasks.try_reserve_exact(self.systems.len()).ok()?;
        let mut wet_task: Vec<Option<usize>> = Vec::new();
        wet_task.try_reserve_exact(self.wet.len()).ok()?;
        wet_task.resize(self.wet.len(), None);
        let mut next = 0;
        for (s, _) in &self.systems {
            let shared = match s {
                System::Particles { wet: Some(w), .. } => wet_task.get_mut(*w),
                _ => None,
            };
            let task = match shared {
                Some(Some(t)) => *t,
                Some(slot) => {
                    *slot = Some(next);
                    next += 1;
                    next - 1
                }
                None => {
                    next += 1;
                    next - 1
                }
            };
            tasks.push(task);
        }
        self.state = Some(state);
        self.scratch = scratch;
        self.tasks = tasks;
        Some(())
    }

    /// Threads the systems are stepped on (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
    }

    /// Brings the state to step `n` (see the module docs). `false` if it could not be allocated.
    fn seek(&mut self, n: u64, keep_snapshots: bool) -> bool {
        if self.failed {
            return false;
        }
        if self.state.is_none() && self.start().is_none() {
            self.failed = true;
            self.state = None;
            return false;
        }
        // The latest snapshot at or before `n`: where to restart going back, or a short cut
        // going forward past the current step.
        let best = self
            .snapshots
            .partition_point(|s| s.step <= n)
            .checked_sub(1)
            .and_then(|i| self.snapshots.get(i));
        let current = self.state.as_ref().map_or(0, |s| s.step);
        if current > n || best.is_some_and(|b| b.step > current) {
            let restored = match best {
                Some(snapshot) => snapshot.try_clone(),
                None => self.initial(),
            };
            if restored.is_none() {
                self.failed = true;
            }
            self.state = restored;
        }
        let Some(state) = self.state.as_mut() else {
            return false;
        };
        while state.step < n {
            let snapshots = keep_snapshots && self.interval > 0;
            if snapshots && state.step % self.interval == 0 {
                let at = self.snapshots.partition_point(|s| s.step < state.step);
                let present = self.snapshots.get(at).is_some_and(|s| s.step == state.step);
                if !present && let Some(copy) = state.try_clone() {
                    self.snapshots.insert(at, copy);
                }
            }
            // On to `n`, or to the next snapshot's step.
            let to = if snapshots {
                n.min((state.step / self.interval + 1) * self.interval)
            } else {
                n
            };
            advance(
                &self.systems,
                &self.tasks,
                state,
                &mut self.scratch,
                self.scene,
                to,
                self.threads,
            );
        }
        true
    }

    /// Puts the scene's simulated systems at `local` seconds into `frame` (whose camera is set).
    pub fn frame_into(&mut self, local: f32, keep_snapshots: bool, frame: &mut Frame) {
        if self.systems.is_empty() {
            return;
        }
        let n = step_at(local).min(self.last_step);
        if !self.seek(n, keep_snapshots) {
            return;
        }
        let Some(state) = self.state.as_ref() else {
            return;
        };
        let t_state = state.step as f64 / f64::from(STEPS_PER_SECOND);
        for ((system, parent), st) in self.systems.iter().zip(&state.systems) {
            match (system, st) {
                (
                    System::Particles {
                        desc, cdf, texture, ..
                    },
                    st,
                ) => {
                    let first = frame.particles.len();
                    let scale = uniform_scale(parent);
                    let fixed = desc.facing == Facing::Fixed;
                    let mut push = |looks: (f32, [f32; 4], f32), p: Vec3, normal: Vec3| {
                        let (size, colour, angle) = looks;
                        frame.particles.push(Particle {
                            position: math::transform_point(parent, p),
                            size: size * scale,
                            colour,
                            // Only fixed quads use theirs.
                            normal: if fixed {
                                transform_direction(parent, normal, [0.0, 0.0, 1.0])
                            } else {
                                [0.0, 0.0, 1.0]
                            },
                            angle,
                        });
                    };
                    match st {
                        SysState::Swarm(swarm) => {
                            for slot in &swarm.slots {
                                if slot.k == Slot::EMPTY || slot.death <= t_state {
                                    continue;
                                }
                                let age = (t_state - slot.born) as f32;
                                push(
                                    desc.looks_with(slot.life, slot.turn, age),
                                    slot.p,
                                    slot.normal,
                                );
                            }
                        }
                        _ => {
                            let t = f64::from(local);
                            for k in desc.alive_at(t) {
                                let b = desc.spawn(k, cdf);
                                let age = (t - desc.birth(k).unwrap_or(t)) as f32;
                                let p = desc.ballistic(b.position, b.velocity, age);
                                push(desc.looks(k, age), p, b.normal);
                            }
                        }
                    }
                    let count = frame.particles.len() - first;
                    if desc.blend == Blend::Alpha {
                        self.order.clear();
                        self.sorted.clear();
                        far_to_near(
                            &frame.camera.view_matrix,
                            &mut frame.particles[first..],
                            &mut self.order,
                            &mut self.sorted,
                        );
                    }
                    frame.batches.push(ParticleBatch {
                        texture: *texture,
                        facing: desc.facing,
                        blend: desc.blend,
                        first: first as u32,
                        count: count as u32,
                    });
                }
                (
                    System::Elastic {
                        desc,
                        topology,
                        material,
                        leaves,
                    },
                    SysState::Net(net),
                ) => {
                    let mesh = desc.mesh.mesh();
                    let indices = mesh.map_or(&[][..], |m| &m.indices[..]);
                    self.normals.clear();
                    self.normals.resize(net.p.len(), [0.0; 3]);
                    super::shapes::vertex_normals(&net.p, indices, &mut self.normals);
                    let first = frame.vertices.len();
                    for (k, (p, n)) in net.p.iter().zip(&self.normals).enumerate() {
                        frame.vertices.push(Vertex {
                            position: math::transform_point(parent, *p),
                            normal: transform_direction(parent, *n, [0.0, 1.0, 0.0]),
                            uv: mesh.and_then(|m| m.uvs.get(k)).copied().unwrap_or([0.0; 2]),
                        });
                    }
                    frame.moving.push(MovingMesh {
                        topology: *topology,
                        material: *material,
                        first: first as u32,
                        count: (frame.vertices.len() - first) as u32,
                    });
                    if let Some(l) = &desc.leaves {
                        let first = frame.particles.len();
                        let scale = uniform_scale(parent);
                        for (j, node) in l.nodes.iter().enumerate() {
                            let Some(p) = net.p.get(*node as usize) else {
                                continue;
                            };
                            let turn = super::random(l.seed, j as u64, 0);
                            frame.particles.push(Particle {
                                position: math::transform_point(parent, *p),
                                size: l.size * scale,
                                colour: l.colour,
                                normal: [0.0, 0.0, 1.0],
                                angle: core::f32::consts::TAU * turn,
                            });
                        }
                        self.order.clear();
                        self.sorted.clear();
                        far_to_near(
                            &frame.camera.view_matrix,
                            &mut frame.particles[first..],
                            &mut self.order,
                            &mut self.sorted,
                        );
                        frame.batches.push(ParticleBatch {
                            texture: *leaves,
                            facing: Facing::Camera,
                            blend: Blend::Alpha,
                            first: first as u32,
                            count: (frame.particles.len() - first) as u32,
                        });
                    }
                }
                (
                    System::Boxes {
                        desc,
                        mesh,
                        material,
                        speed,
                    },
                    SysState::Boxes(b),
                ) => {
                    for bx in &b.boxes {
                        frame.objects.push(DrawObject {
                            mesh: *mesh,
                            material: *material,
                            model: math::mul(parent, &boxes::model(bx.p, bx.q, desc.size)),
                            phase: [math::fract(speed[0] * local), math::fract(speed[1] * local)],
                        });
                    }
                }
                _ => {}
            }
        }
        for ((id, _), w) in self.wet.iter().zip(&state.wet) {
            frame.updates.push(TextureUpdate {
                resource: *id,
                version: w.version,
            });
        }
    }
}

/// What one task steps: its systems (index, state, integrator buffers) and the texture they
/// write, if any.
struct Task<'a> {
    systems: Vec<(usize, &'a mut SysState, Option<&'a mut Scratch>)>,
    wet: Option<&'a mut Wet>,
}

/// Steps every system from `state.step` to `to`. Systems do not interact — except particle
/// systems that wet the same texture, whose writes must keep their order — so each task (a
/// system, or the systems sharing a texture, in list order) runs all its steps on its own, on
/// any thread: every task does the same operations in the same order whatever the thread count.
fn advance(
    systems: &[(System, Mat4)],
    task_of: &[usize],
    state: &mut State,
    scratch: &mut [Option<Scratch>],
    scene: u32,
    to: u64,
    threads: usize,
) {
    let from = state.step;
    if to <= from {
        return;
    }
    let count = task_of.iter().copied().max().map_or(0, |m| m + 1);
    let mut tasks: Vec<Task<'_>> = Vec::new();
    if tasks.try_reserve_exact(count).is_err() {
        return;
    }
    tasks.resize_with(count, || Task {
        systems: Vec::new(),
        wet: None,
    });
    let mut scratch = scratch.iter_mut();
    for (i, st) in state.systems.iter_mut().enumerate() {
        let s = scratch.next().and_then(Option::as_mut);
        if let Some(task) = task_of.get(i).and_then(|t| tasks.get_mut(*t)) {
            task.systems.push((i, st, s));
        }
    }
    for (w, wet) in state.wet.iter_mut().enumerate() {
        let owner = systems.iter().zip(task_of).find_map(|((s, _), t)| match s {
            System::Particles { wet: Some(x), .. } if *x == w => Some(*t),
            _ => None,
        });
        if let Some(task) = owner.and_then(|t| tasks.get_mut(t)) {
            task.wet = Some(wet);
        }
    }
    let run = |task: &mut Task<'_>| {
        for n in from..to {
            for (i, st, s) in task.systems.iter_mut() {
                if let Some((system, _)) = systems.get(*i) {
                    step_one(
                        system,
                        st,
                        s.as_deref_mut(),
                        task.wet.as_deref_mut(),
                        n,
                        scene,
                    );
                }
            }
        }
    };
    run_tasks(&mut tasks, threads, &run);
    state.step = to;
}

#[cfg(feature = "std")]
fn run_tasks<F>(tasks: &mut [Task<'_>], threads: usize, run: &F)
where
    F: Fn(&mut Task<'_>) + Sync,
{
    let threads = threads.clamp(1, tasks.len().max(1));
    if threads == 1 {
        tasks.iter_mut().for_each(run);
        return;
    }
    // Contiguous runs of tasks, one per thread, the calling thread taking the first.
    let per = tasks.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let mut chunks = tasks.chunks_mut(per);
        let first = chunks.next();
        for chunk in chunks {
            scope.spawn(move || chunk.iter_mut().for_each(run));
        }
        if let Some(chunk) = first {
            chunk.iter_mut().for_each(run);
        }
    });
}

#[cfg(not(feature = "std"))]
fn run_tasks<F>(tasks: &mut [Task<'_>], _threads: usize, run: &F)
where
    F: Fn(&mut Task<'_>) + Sync,
{
    tasks.iter_mut().for_each(run);
}

/// Step `n` → `n + 1` of one system.
fn step_one(
    system: &System,
    st: &mut SysState,
    scratch: Option<&mut Scratch>,
    wet: Option<&mut Wet>,
    n: u64,
    scene: u32,
) {
    match (system, st) {
        (System::Particles { desc, cdf, .. }, SysState::Swarm(swarm)) => {
            let probe = desc.collider.as_ref().and_then(|c| c.probe());
            let (version, moisture) = match wet {
                Some(Wet {
                    field: Value::Field(f),
                    version,
                }) => (Some(version), Some(f)),
                _ => (None, None),
            };
            if desc.step(swarm, n, cdf, probe.as_ref(), moisture)
                && let Some(v) = version
            {
                *v = ((u64::from(scene) + 1) << 32) | (n + 1);
            }
        }
        (System::Elastic { desc, .. }, SysState::Net(net)) => {
            let Some(s) = scratch else {
                return;
            };
            let probe = desc.collider.as_ref().and_then(|c| c.probe());
            let bounce = desc.collider.as_ref().map_or(1.0, |c| c.bounce);
            let substeps = desc.substeps.max(1);
            let dt = super::DT / substeps as f32;
            for _ in 0..substeps {
                let moved = desc.network.step(desc.integrator, net, dt, s);
                if moved && let Some(probe) = &probe {
                    desc.network.collide(net, s.previous(), probe, bounce);
                }
            }
        }
        (System::Boxes { desc, .. }, SysState::Boxes(b)) => {
            let probe = desc.collider.as_ref().and_then(|c| c.probe());
            desc.step(b, n, probe.as_ref());
        }
        _ => {}
    }
}

/// Sorts particles by view depth, farthest first (ties by their order), through two scratch
/// lists that keep their memory between frames.
fn far_to_near(
    view: &Mat4,
    particles: &mut [Particle],
    order: &mut Vec<u64>,
    sorted: &mut Vec<Particle>,
) {
    // View space looks down −z: the farthest has the most negative z. Keys: the depth's bits
    // made to sort as integers in `f32::total_cmp`'s order, then the index (a total order, so
    // an unstable sort gives one answer).
    order.extend(particles.iter().enumerate().map(|(i, p)| {
        let q = p.position;
        let z = view[2] * q[0] + view[6] * q[1] + view[10] * q[2] + view[14];
        let bits = z.to_bits();
        let key = if bits >> 31 == 1 {
            !bits
        } else {
            bits | 1 << 31
        };
        (u64::from(key) << 32) | i as u64
    }));
    order.sort_unstable();
    sorted.extend(order.iter().map(|k| particles[(*k & 0xFFFF_FFFF) as usize]));
    particles.copy_from_slice(sorted);
}
