//! Rendered thumbnails: meshes, cube maps, materials, objects, scenes and timelines drawn by
//! `grotto-render` — the player's renderer — on a thread of their own, for the canvas's nodes.
//!
//! Fields have pictures of their own (the worker makes them, `worker::thumbnail`); everything
//! else is something to look at in 3D. Each is turned into a small intro the runtime can play
//! and drawn offscreen at thumbnail size:
//! - a **mesh** in a plain grey material, a **material** on a sphere, **objects** as they are
//!   placed, all framed by the 3D view's orbit camera from its default angle, lit as the 3D view
//!   lights them;
//! - a **cube map** as the sky around a camera looking at the horizon;
//! - a **scene** or **timeline** at a quarter of its first scene (at most 3 s in, past the fade),
//!   exactly as the player shows that moment (its simulations stepped there).
//!
//! The UI asks for a node's thumbnail whenever the node has a new value ([`Thumbnailer::ask`];
//! asking again for the same `Arc` is free) and takes finished pictures each frame
//! ([`Thumbnailer::drain`]). The thread draws the newest value of each node and skips the ones
//! an edit replaced while they waited, so a slider drag never builds a backlog. The thread draws
//! on a wgpu device of its own (from the adapter eframe chose), never on eframe's: wgpu refuses
//! to reconfigure a window's surface while another thread submits to its queue. The UI thread is
//! never blocked by a thumbnail, and a failed one (a scene that cannot be played) leaves the
//! node's text in place.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use egui_wgpu::wgpu;
use glam::{Mat4, Vec3};
use grotto_graph::NodeId;
use grotto_render::{Renderer, Target, msaa_samples};
use grotto_runtime::scene::{
    Camera, CameraDesc, Intro, Item, Light, Material, Objects, Placed, Placement, SceneDef, Scenes,
    Surface, Timeline, View,
};
use grotto_runtime::{Frame, Kind, Value};

use crate::view3d::{Aabb, OrbitCamera, orbit_frame, uv_sphere};
use crate::worker::{Rgba, THUMB_PX};

/// Whether a value's thumbnail is rendered here (fields have pictures of their own).
pub fn is_rendered(value: &Value) -> bool {
    matches!(
        value.kind(),
        Kind::Mesh | Kind::Cube | Kind::Material | Kind::Object | Kind::Scene | Kind::Timeline
    )
}

/// A finished thumbnail.
#[derive(Debug)]
pub struct Done {
    pub node: NodeId,
    /// The value it shows: the UI uses it only while the node still has this value.
    pub value: Arc<Value>,
    pub picture: Result<Rgba, String>,
}

struct Job {
    node: NodeId,
    value: Arc<Value>,
}

/// The thumbnail thread and its channels.
pub struct Thumbnailer {
    jobs: Option<Sender<Job>>,
    done: Receiver<Done>,
    /// What was last asked for each node (`Arc` address), so asking again is free.
    asked: HashMap<NodeId, usize>,
    /// Jobs sent but not finished or skipped.
    pending: Arc<AtomicUsize>,
    thread: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for Thumbnailer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Thumbnailer")
            .field("pending", &self.pending.load(Ordering::SeqCst))
            .finish_non_exhaustive()
    }
}

impl Thumbnailer {
    /// Starts the thread, drawing on a device of its own from `render_state`'s adapter (the
    /// GPU eframe chose). Not eframe's device: wgpu refuses to reconfigure a window's surface
    /// (on every resize) while another thread submits to the same queue. `None` if no thread
    /// could be started; without a device the nodes keep their text.
    pub fn start(render_state: &egui_wgpu::RenderState) -> Option<Thumbnailer> {
        let (job_tx, job_rx) = channel::<Job>();
        let (done_tx, done_rx) = channel::<Done>();
        let pending = Arc::new(AtomicUsize::new(0));
        let adapter = render_state.adapter.clone();
        let counter = Arc::clone(&pending);
        let thread = std::thread::Builder::new()
            .name("grotto-thumbs".into())
            .spawn(move || {
                let descriptor = grotto_render::setup::device_descriptor(&adapter);
                match pollster::block_on(adapter.request_device(&descriptor)) {
                    Ok((device, queue)) => {
                        let samples = msaa_samples(&adapter, FORMAT);
                        let mut painter = Painter::new(device, queue, samples);
                        run(&job_rx, &done_tx, &counter, &mut |v| painter.draw(v));
                    }
                    Err(e) => {
                        let why = format!("no device for thumbnails: {e}");
                        run(&job_rx, &done_tx, &counter, &mut |_| Err(why.clone()));
                    }
                }
            })
            .ok()?;
        Some(Thumbnailer {
            jobs: Some(job_tx),
            done: done_rx,
            asked: HashMap::new(),
            pending,
            thread: Some(thread),
        })
    }

    /// Asks for `node`'s thumbnail of `value` unless it was asked for already.
    pub fn ask(&mut self, node: NodeId, value: &Arc<Value>) {
        let key = Arc::as_ptr(value) as usize;
        if self.asked.get(&node) == Some(&key) {
            return;
        }
        self.asked.insert(node, key);
        if let Some(tx) = &self.jobs {
            self.pending.fetch_add(1, Ordering::SeqCst);
            let job = Job {
                node,
                value: Arc::clone(value),
            };
            if tx.send(job).is_err() {
                self.pending.fetch_sub(1, Ordering::SeqCst);
            }
        }
    }

    /// Forgets nodes that no longer exist.
    pub fn retain(&mut self, keep: impl Fn(&NodeId) -> bool) {
        self.asked.retain(|k, _| keep(k));
    }

    /// Thumbnails finished since the last call.
    pub fn drain(&self) -> Vec<Done> {
        self.done.try_iter().collect()
    }

    /// Whether thumbnails are being drawn.
    pub fn busy(&self) -> bool {
        self.pending.load(Ordering::SeqCst) > 0
    }

    /// Waits until every thumbnail asked for is done, at most `timeout` (tests only; the UI
    /// never waits). Returns whether it is idle.
    pub fn wait_idle(&self, timeout: Duration) -> bool {
        let start = Instant::now();
        while self.busy() {
            if start.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        true
    }
}

impl Drop for Thumbnailer {
    fn drop(&mut self) {
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn run(
    jobs: &Receiver<Job>,
    done: &Sender<Done>,
    pending: &AtomicUsize,
    draw: &mut dyn FnMut(&Arc<Value>) -> Result<Rgba, String>,
) {
    // Waiting jobs, the newest per node.
    let mut waiting: BTreeMap<NodeId, Arc<Value>> = BTreeMap::new();
    let take = |waiting: &mut BTreeMap<NodeId, Arc<Value>>, job: Job| {
        if waiting.insert(job.node, job.value).is_some() {
            pending.fetch_sub(1, Ordering::SeqCst);
        }
    };
    while let Ok(job) = jobs.recv() {
        take(&mut waiting, job);
        loop {
            for job in jobs.try_iter() {
                take(&mut waiting, job);
            }
            let Some((node, value)) = waiting.pop_first() else {
                break;
            };
            let picture = draw(&value);
            let _ = done.send(Done {
                node,
                value,
                picture,
            });
            pending.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The renderer and targets of the thumbnail thread.
struct Painter {
    renderer: Renderer,
    device: wgpu::Device,
    queue: wgpu::Queue,
    samples: u32,
    targets: HashMap<[u32; 2], Target>,
}

impl Painter {
    fn new(device: wgpu::Device, queue: wgpu::Queue, samples: u32) -> Painter {
        Painter {
            renderer: Renderer::new(&device, &queue),
            device,
            queue,
            samples,
            targets: HashMap::new(),
        }
    }

    /// The thumbnail of `value` (see the module doc).
    fn draw(&mut self, value: &Arc<Value>) -> Result<Rgba, String> {
        let wide = [THUMB_PX, THUMB_PX * 9 / 16];
        let square = [THUMB_PX, THUMB_PX];
        let (mut intro, size, t, look) = match value.kind() {
            Kind::Scene | Kind::Timeline => {
                let intro =
                    Intro::new(std::slice::from_ref(&**value)).map_err(|e| e.to_string())?;
                let (start, end) = intro.scene_spans().next().unwrap_or((0.0, 0.0));
                let t = start + ((end - start) * 0.25).min(3.0);
                (intro, wide, t, Look::AsPlayed)
            }
            Kind::Cube => (staged(None, Some(Arc::clone(value)))?, wide, 0.0, Look::Sky),
            Kind::Object => (
                staged(Some(Arc::clone(value)), None)?,
                square,
                0.0,
                Look::Framed,
            ),
            Kind::Mesh => {
                let grey = Material::Triplanar(Surface {
                    albedo: None,
                    normal: None,
                    colour: [0.55, 0.55, 0.58, 1.0],
                    scale: 1.0,
                    bump: 0.0,
                    specular: 0.15,
                    sharpness: 4.0,
                });
                let objects = placed(Arc::clone(value), Arc::new(Value::Material(grey)));
                (staged(Some(objects), None)?, square, 0.0, Look::Framed)
            }
            Kind::Material => {
                let sphere = Arc::new(Value::Mesh(uv_sphere(24, 48)));
                let objects = placed(sphere, Arc::clone(value));
                (staged(Some(objects), None)?, square, 0.0, Look::Framed)
            }
            _ => return Err("no rendered thumbnail for this kind".into()),
        };
        let mut frame = Frame::default();
        intro.frame_into(t, &mut frame);
        self.renderer.sync(&intro);
        match look {
            Look::AsPlayed => {}
            Look::Sky => frame.camera = horizon(),
            Look::Framed => {
                let mut camera = OrbitCamera::default();
                camera.frame(&self.bounds(&frame), size[0] as f32 / size[1] as f32);
                // The 3D view leaves room to orbit; a thumbnail is filled.
                camera.zoom(1.3);
                let lit = orbit_frame(&camera);
                frame.camera = lit.camera;
                frame.light = lit.light;
                frame.background = lit.background;
                frame.fog = lit.fog;
                frame.fade = 0.0;
            }
        }
        let target = self
            .targets
            .entry(size)
            .or_insert_with(|| Target::new(&self.device, size, FORMAT, self.samples, None));
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.renderer
            .draw(&mut encoder, &target.views(), &mut intro, &frame, None);
        self.queue.submit([encoder.finish()]);
        let pixels = target.read_rgba8(&self.device, &self.queue)?;
        Ok(Rgba {
            width: size[0],
            height: size[1],
            pixels,
        })
    }

    /// The world box of the frame's meshes (the unit cube without one).
    fn bounds(&self, frame: &Frame) -> Aabb {
        let mut points = Vec::new();
        for o in &frame.objects {
            if let Some(b) = self.renderer.mesh_bounds(o.mesh) {
                let model = Mat4::from_cols_array(&o.model);
                let local = Aabb {
                    min: b.min,
                    max: b.max,
                };
                points.extend(
                    local
                        .corners()
                        .map(|c| model.transform_point3(c).to_array()),
                );
            }
        }
        points.extend(frame.vertices.iter().map(|v| v.position));
        Aabb::from_points(&points).unwrap_or(Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        })
    }
}

/// How a thumbnail's camera is chosen.
enum Look {
    /// The scene's own camera, light and fades.
    AsPlayed,
    /// Looking at the horizon of the sky.
    Sky,
    /// The 3D view's orbit camera, framing what is there.
    Framed,
}

/// A mesh with a material at the origin, as objects.
fn placed(mesh: Arc<Value>, material: Arc<Value>) -> Arc<Value> {
    Arc::new(Value::Object(Objects {
        items: vec![Item::Placed(Placed {
            mesh,
            material,
            placement: Placement {
                position: [0.0; 3],
                rotation: [0.0; 3],
                scale: 1.0,
                spin: 0.0,
            },
            parent: grotto_runtime::scene::math::IDENTITY,
        })],
    }))
}

/// An intro of one still scene holding `objects` and `sky` (its camera is replaced when drawn).
fn staged(objects: Option<Arc<Value>>, sky: Option<Arc<Value>>) -> Result<Intro, String> {
    let key = crate::scene_tab::key_of(&horizon().view, 0.0);
    let scene = SceneDef {
        objects,
        camera: Arc::new(Value::Camera(Camera::Path(vec![key]))),
        sky,
        duration: 1.0,
        fade_in: 0.0,
        fade_out: 0.0,
        light: Light {
            direction: Vec3::new(-0.4, 0.7, 0.6).normalize().to_array(),
            colour: [0.82; 3],
            ambient: [0.18; 3],
        },
        // None: the default frame's.
        fog: Frame::default().fog,
        far: 1000.0,
    };
    let timeline = Value::Timeline(Timeline {
        scenes: Scenes {
            scenes: vec![scene],
        },
        texts: Default::default(),
        bpm: 0.0,
        music_start: 0.0,
    });
    Intro::new(std::slice::from_ref(&timeline)).map_err(|e| e.to_string())
}

/// A camera at the origin looking a little above the horizon, 75° high.
fn horizon() -> CameraDesc {
    let view = View {
        position: [0.0; 3],
        forward: Vec3::new(0.35, 0.18, -1.0).normalize().to_array(),
        up: [0.0, 1.0, 0.0],
        fov_y: 75f32.to_radians(),
    };
    CameraDesc {
        view_matrix: view.view_matrix(),
        view,
        near: 0.05,
        far: 100.0,
    }
}
