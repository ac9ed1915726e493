//! The viewer panel's "Scene" tab: the viewed scene or timeline node played live through
//! `grotto-render`, the player's renderer — play/pause, a time scrubber with the scene boundaries
//! marked, the current time and the cost of a frame, and a loop range.
//!
//! The runtime says what is on screen at `t` (`Intro::frame_into`), so the tab only keeps a
//! time. When the viewed value changes (an edit anywhere upstream, re-evaluated by the worker
//! through graph-core's cache), the intro is rebuilt from the new value and the time is kept;
//! a value that cannot be played keeps the last good intro on screen with the error above it.
//! Simulated systems are stepped from the scene's start, with snapshots, so scrubbing back is
//! cheap.
//!
//! **Off the UI thread.** Building the intro for a new value and replaying its simulations up to
//! the current time can take seconds (the cave's particles and carpets), so it runs on a thread
//! of its own ([`Preparation`]) while the last good intro keeps playing. One preparation runs at
//! a time; a value that arrives meanwhile waits as the newest, and values between are skipped
//! (a slider drag shows each intro that finished, never a backlog). The prepared intro has
//! stepped to the time the request was made at, so installing it costs the UI one frame's step.
//! A scrub of more than half a second into a scene that simulates hands the intro itself to
//! that thread to step (a seek); the offscreen target keeps the last picture meanwhile, and the
//! controls stay live.

use std::sync::mpsc::{Receiver, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use egui::Ui;
use egui_wgpu::wgpu;
use grotto_graph::value::ParamValue;
use grotto_graph::{Edit, Graph, NodeId, registry};
use grotto_render::{Overlay, Renderer};
use grotto_runtime::scene::{Key, View};
use grotto_runtime::{Frame, Intro, Kind, Value};

use crate::view3d::{PathLines, ViewTarget};

/// What the paint callback draws: written by [`SceneTab::ui`], drawn in `prepare()`.
struct Shared {
    renderer: Renderer,
    intro: Option<Intro>,
    frame: Frame,
    /// The camera path, drawn over the scene while the free camera looks at it.
    overlay: Overlay,
    target: Option<ViewTarget>,
}

/// An intro being built, or stepped to a new time, on a thread of its own.
struct Preparation {
    /// The intro and the time it is stepped to.
    result: Receiver<Result<(Intro, f32), String>>,
    /// When it was asked for, for the edit-to-frame time.
    since: Instant,
    /// A seek: the tab's own intro stepped to a time far from its last frame (no new value).
    seek: bool,
    /// The time the intro is asked to be stepped to.
    time: f32,
    /// The tab's first intro: it may start later than asked, where the first fade-in has
    /// cleared, so the tab does not open on black.
    first: bool,
}

/// Scrubs by more than this many seconds step the simulations off the UI thread.
const SEEK_OFF_THREAD: f32 = 0.5;

impl Preparation {
    /// Starts building the intro of `value`, stepped to `time`. Without a thread (none could be
    /// started) the work is done now and the result is ready at once.
    fn start(value: Arc<Value>, time: f32, first: bool) -> Preparation {
        let mut p = Preparation::spawn(false, time, move || prepare(&value, time, first));
        p.first = first;
        p
    }

    /// Starts stepping `intro` to `time` (a scrub far ahead replays its simulations).
    fn seek(mut intro: Intro, time: f32) -> Preparation {
        Preparation::spawn(true, time, move || {
            let mut frame = Frame::default();
            intro.frame_into(time.clamp(0.0, intro.duration()), &mut frame);
            Ok((intro, time))
        })
    }

    fn spawn(
        seek: bool,
        time: f32,
        work: impl FnOnce() -> Result<(Intro, f32), String> + Send + 'static,
    ) -> Preparation {
        let (tx, rx) = channel();
        // The work stays reachable if no thread can be started, and is then done here.
        let work = Arc::new(Mutex::new(Some(work)));
        let job = {
            let (tx, work) = (tx.clone(), Arc::clone(&work));
            move || {
                if let Some(w) = work.lock().ok().and_then(|mut w| w.take()) {
                    let _ = tx.send(w());
                }
            }
        };
        if std::thread::Builder::new()
            .name("grotto-scene".into())
            .spawn(job)
            .is_err()
            && let Some(w) = work.lock().ok().and_then(|mut w| w.take())
        {
            let _ = tx.send(w());
        }
        Preparation {
            result: rx,
            since: Instant::now(),
            seek,
            time,
            first: false,
        }
    }
}

/// The intro of `value`, with snapshots on, its simulations stepped to `time`, and that time.
/// With `first` and `time` 0, the time is moved on to where the first fade-in has cleared
/// (looked for in steps of 0.05 s over at most 3 s).
fn prepare(value: &Value, time: f32, first: bool) -> Result<(Intro, f32), String> {
    let mut intro = Intro::new(std::slice::from_ref(value)).map_err(|e| e.to_string())?;
    intro.set_snapshots(true);
    let mut frame = Frame::default();
    let mut t = time.clamp(0.0, intro.duration());
    intro.frame_into(t, &mut frame);
    if first && t == 0.0 {
        let limit = intro.duration().min(3.0);
        while frame.fade > 0.02 && t + 0.05 <= limit {
            t += 0.05;
            intro.frame_into(t, &mut frame);
        }
        if frame.fade > 0.02 {
            // No clear moment early on: start at the start after all.
            t = 0.0;
            intro.frame_into(t, &mut frame);
        }
    }
    Ok((intro, t))
}

/// The GPU side, once eframe has a wgpu device.
struct Gpu {
    render_state: egui_wgpu::RenderState,
    shared: Arc<Mutex<Shared>>,
    samples: u32,
}

/// The Scene tab's state.
#[derive(Default)]
pub struct SceneTab {
    gpu: Option<Gpu>,
    /// Without a GPU (a test harness with no renderer) the intro lives here.
    intro: Option<Intro>,
    /// The value the intro was built from, to notice a new one (`Arc` identity).
    shown: Option<Arc<Value>>,
    /// The playback time, in seconds.
    pub time: f32,
    pub playing: bool,
    /// Play `loop_from..loop_to` over and over instead of stopping at the end.
    pub looping: bool,
    pub loop_from: f32,
    pub loop_to: f32,
    duration: f32,
    spans: Vec<(f32, f32)>,
    /// Whether each scene simulates anything (its seeks run off the UI thread).
    simulated: Vec<bool>,
    /// The time the intro's simulations were last stepped to.
    stepped_to: f32,
    error: Option<String>,
    /// The last frame description, and how long it took to compute.
    frame: Frame,
    frame_ms: f64,
    /// The preview camera, when it replaces the path's (the path itself is not changed).
    pub free: Option<View>,
    /// Each scene's camera path, for the free camera to show.
    paths: Vec<PathLines>,
    /// Where the path's camera is at the current time (before the free camera replaces it).
    path_camera: [f32; 3],
    /// The intro being prepared off the UI thread, and the newest value waiting for it.
    preparing: Option<Preparation>,
    queued: Option<Arc<Value>>,
    /// Seconds from the last new value to its intro on screen (building and replaying the
    /// simulation to the current time), for the status line.
    last_prepare: Option<f64>,
}

impl std::fmt::Debug for SceneTab {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneTab")
            .field("attached", &self.gpu.is_some())
            .field("time", &self.time)
            .field("playing", &self.playing)
            .finish()
    }
}

/// Whether a value plays in the Scene tab.
pub fn is_playable(v: &Value) -> bool {
    matches!(v.kind(), Kind::Scene | Kind::Timeline)
}

impl SceneTab {
    /// Gives the tab the renderer's device.
    pub fn attach(&mut self, render_state: &egui_wgpu::RenderState) {
        if self.gpu.is_none() {
            let renderer = Renderer::new(&render_state.device, &render_state.queue);
            let samples = grotto_render::msaa_samples(&render_state.adapter, ViewTarget::FORMAT);
            self.gpu = Some(Gpu {
                render_state: render_state.clone(),
                shared: Arc::new(Mutex::new(Shared {
                    renderer,
                    intro: self.intro.take(),
                    frame: Frame::default(),
                    overlay: Overlay::default(),
                    target: None,
                })),
                samples,
            });
        }
    }

    pub fn is_attached(&self) -> bool {
        self.gpu.is_some()
    }

    /// The scene length being played (0 without one).
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// The frame description last shown (for tests: the camera, objects, fade at `time`).
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Line segments drawn over the scene by the last paint (the camera path, with the free
    /// camera on).
    pub fn overlay_segments(&self) -> usize {
        self.gpu.as_ref().map_or(0, |g| {
            g.shared.lock().map_or(0, |s| s.overlay.lines.len() / 2)
        })
    }

    /// The picture the last paint drew, as RGBA8 rows (sRGB-encoded, top first): what the tab
    /// shows. Reads the offscreen target back (tests; the UI never does).
    pub fn read_picture(&self) -> Result<([u32; 2], Vec<u8>), String> {
        let gpu = self.gpu.as_ref().ok_or("the Scene tab has no renderer")?;
        let shared = gpu
            .shared
            .lock()
            .map_err(|_| "the Scene tab's state is poisoned")?;
        let target = shared
            .target
            .as_ref()
            .ok_or("the Scene tab has not painted yet")?;
        let rs = &gpu.render_state;
        let pixels = target.target.read_rgba8(&rs.device, &rs.queue)?;
        Ok((target.target.size(), pixels))
    }

    /// The error of the last value that could not be played, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Runs `f` on the intro, wherever it lives.
    fn with_intro<R>(&mut self, f: impl FnOnce(&mut Option<Intro>) -> R) -> R {
        match &self.gpu {
            Some(gpu) => match gpu.shared.lock() {
                Ok(mut s) => f(&mut s.intro),
                Err(poisoned) => f(&mut poisoned.into_inner().intro),
            },
            None => f(&mut self.intro),
        }
    }

    /// Asks for a new intro when the viewed value is a new one, and installs a prepared one.
    fn update(&mut self, value: Option<&Arc<Value>>) {
        if !crate::mesh_tab::same(value, self.shown.as_ref()) {
            self.shown = value.cloned();
            if let Some(v) = value.filter(|v| is_playable(v)) {
                if self.preparing.is_some() {
                    self.queued = Some(Arc::clone(v));
                } else {
                    let first = self.duration == 0.0;
                    self.preparing = Some(Preparation::start(Arc::clone(v), self.time, first));
                }
            }
        }
        self.poll(None);
    }

    /// Whether an intro is being prepared off the UI thread.
    pub fn is_preparing(&self) -> bool {
        self.preparing.is_some()
    }

    /// Seconds the last prepared intro took from its value's arrival to being ready.
    pub fn last_prepare_seconds(&self) -> Option<f64> {
        self.last_prepare
    }

    /// Installs the prepared intro if it is ready (waiting up to `wait` for it, and for the
    /// queued one after it), then starts the queued value's preparation.
    fn poll(&mut self, wait: Option<Duration>) {
        let deadline = wait.map(|w| Instant::now() + w);
        while let Some(p) = &self.preparing {
            let received = match deadline {
                None => p.result.try_recv().map_err(|e| e == TryRecvError::Empty),
                Some(d) => p
                    .result
                    .recv_timeout(d.saturating_duration_since(Instant::now()))
                    .map_err(|e| e == std::sync::mpsc::RecvTimeoutError::Timeout),
            };
            let result = match received {
                Ok(r) => r,
                Err(true) => return, // not ready yet
                Err(false) => Err("the scene thread stopped without an intro".into()),
            };
            let (since, seek, asked, first) = (p.since, p.seek, p.time, p.first);
            self.preparing = None;
            let result = result.map(|(intro, t)| {
                self.stepped_to = t;
                // The first intro opens where its fade-in has cleared, unless the time moved.
                if first && self.time == asked {
                    self.time = t;
                }
                intro
            });
            match (seek, result) {
                (true, Ok(intro)) => self.with_intro(|slot| *slot = Some(intro)),
                (true, Err(e)) => {
                    // The intro went with the thread: build it again from the value.
                    self.error = Some(e);
                    self.queued = self.queued.take().or_else(|| self.shown.clone());
                }
                (false, result) => {
                    self.install(result);
                    if !first {
                        self.last_prepare = Some(since.elapsed().as_secs_f64());
                    }
                }
            }
            if let Some(v) = self.queued.take() {
                let first = self.duration == 0.0;
                self.preparing = Some(Preparation::start(v, self.time, first));
            }
        }
    }

    /// Waits until no intro is being prepared, at most `timeout` (tests and benchmarks; the UI
    /// never waits). Returns whether the tab is idle.
    pub fn wait_prepared(&mut self, timeout: Duration) -> bool {
        self.poll(Some(timeout));
        self.preparing.is_none()
    }

    /// Puts a prepared intro on screen; keeps the time. A value that cannot be played keeps
    /// the last good intro playing.
    fn install(&mut self, result: Result<Intro, String>) {
        match result {
            Ok(intro) => {
                let first = self.duration == 0.0;
                self.duration = intro.duration();
                self.spans = intro.scene_spans().collect();
                self.simulated = (0..self.spans.len())
                    .map(|i| intro.sim_counts(i).is_some_and(|c| c.systems > 0))
                    .collect();
                self.paths = self
                    .spans
                    .iter()
                    .enumerate()
                    .map(|(i, (start, end))| {
                        intro
                            .camera(i)
                            .map_or_else(PathLines::default, |c| PathLines::of(c, end - start))
                    })
                    .collect();
                if first || self.loop_to > self.duration || self.loop_to <= self.loop_from {
                    self.loop_from = 0.0;
                    self.loop_to = self.duration;
                }
                self.time = self.time.clamp(0.0, self.duration);
                self.error = None;
                self.with_intro(|slot| *slot = Some(intro));
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Moves the time on by `dt` seconds of play.
    pub fn advance(&mut self, dt: f32) {
        if !self.playing || self.duration <= 0.0 {
            return;
        }
        self.time += dt.max(0.0);
        if self.looping && self.loop_to > self.loop_from {
            if self.time >= self.loop_to || self.time < self.loop_from {
                self.time = self.loop_from
                    + (self.time - self.loop_from).rem_euclid(self.loop_to - self.loop_from);
            }
        } else if self.time >= self.duration {
            self.time = self.duration;
            self.playing = false;
        }
    }

    /// Whether showing `t` means a long replay of a simulation: a jump of more than
    /// [`SEEK_OFF_THREAD`] from the last frame, into a scene that simulates.
    fn is_far_seek(&self, t: f32) -> bool {
        let scene = self
            .spans
            .iter()
            .position(|(start, end)| t >= *start && t < *end)
            .or(self.spans.len().checked_sub(1));
        (t - self.stepped_to).abs() > SEEK_OFF_THREAD
            && scene.is_some_and(|i| self.simulated.get(i).copied().unwrap_or(false))
    }

    /// The frame description at the current time. A far seek in a simulated scene hands the
    /// intro to a thread instead, and the last frame stays on screen until it is back.
    fn compute_frame(&mut self) {
        let t = self.time;
        if self.is_far_seek(t) {
            // Behind a preparation in flight, the seek waits for it (the last frame stays).
            if self.preparing.is_none()
                && let Some(intro) = self.with_intro(Option::take)
            {
                self.preparing = Some(Preparation::seek(intro, t));
            }
            return;
        }
        let start = Instant::now();
        let mut frame = std::mem::take(&mut self.frame);
        let had = self.with_intro(|slot| match slot {
            Some(intro) => {
                intro.frame_into(t, &mut frame);
                true
            }
            None => false,
        });
        if had {
            self.stepped_to = t;
            self.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        }
        self.path_camera = frame.camera.view.position;
        if let Some(view) = self.free {
            frame.camera.view = view;
            frame.camera.view_matrix = view.view_matrix();
        }
        self.frame = frame;
    }

    /// The tab: transport controls, the scrubber, the camera tools and the picture. Returns the
    /// edits the camera tools made (keys added or moved), for the app to apply as undoable edits.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        graph: &Graph,
        viewed: Option<NodeId>,
        value: Option<&Arc<Value>>,
        node_error: Option<&str>,
    ) -> Vec<Edit> {
        let mut edits = Vec::new();
        self.update(value);
        let playable = value.is_some_and(|v| is_playable(v));
        let seeking = self.preparing.as_ref().is_some_and(|p| p.seek);
        let has_intro = seeking || self.with_intro(|slot| slot.is_some());
        if self.preparing.is_some() {
            // Look again soon: the prepared intro arrives on another thread.
            ui.ctx().request_repaint_after(Duration::from_millis(30));
        }
        if !has_intro {
            if self.preparing.is_some() {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.weak("Preparing the scene…");
                });
                return edits;
            }
            ui.weak(if playable {
                "This scene cannot be played yet."
            } else {
                "Select a scene or timeline node to play it."
            });
            if let Some(e) = self.error.as_deref().or(node_error) {
                ui.colored_label(egui::Color32::from_rgb(235, 110, 90), e);
            }
            return edits;
        }
        self.advance(ui.input(|i| i.stable_dt).min(0.25));
        ui.horizontal(|ui| {
            let label = if self.playing {
                "⏸ Pause"
            } else {
                "▶ Play"
            };
            if ui
                .button(label)
                .on_hover_text("Space in the player")
                .clicked()
            {
                if !self.playing && self.time >= self.duration && !self.looping {
                    self.time = 0.0;
                }
                self.playing = !self.playing;
            }
            if ui.button("⏮").on_hover_text("Back to the start").clicked() {
                self.time = if self.looping { self.loop_from } else { 0.0 };
            }
            ui.checkbox(&mut self.looping, "Loop");
            if self.looping {
                let d = self.duration;
                ui.add(
                    egui::DragValue::new(&mut self.loop_from)
                        .range(0.0..=d)
                        .speed(0.05)
                        .suffix(" s"),
                );
                ui.label("–");
                ui.add(
                    egui::DragValue::new(&mut self.loop_to)
                        .range(0.0..=d)
                        .speed(0.05)
                        .suffix(" s"),
                );
            }
        });
        self.scrubber(ui);
        self.compute_frame();
        ui.horizontal(|ui| {
            ui.monospace(format!("{:6.2} s / {:.2} s", self.time, self.duration));
            let scene = self
                .frame
                .scene
                .map_or("no scene".to_string(), |s| format!("scene {}", s + 1));
            ui.weak(format!("{scene} · frame {:.2} ms", self.frame_ms));
            if self.preparing.is_some() {
                ui.spinner().on_hover_text(
                    "Preparing the edited scene (its simulation up to now); the last good one plays meanwhile",
                );
            } else if let Some(s) = self.last_prepare {
                ui.weak(format!("· edit shown after {:.0} ms", s * 1e3))
                    .on_hover_text("From the new value to its intro on screen: building it and replaying its simulation up to the current time");
            }
        });
        if let Some(e) = self.error.as_deref().or(node_error) {
            ui.colored_label(egui::Color32::from_rgb(235, 110, 90), e);
        }
        self.camera_tools(ui, graph, viewed, &mut edits);
        let response = self.paint(ui);
        if let Some(r) = response {
            self.steer(ui, &r);
        }
        if self.playing {
            ui.ctx().request_repaint();
        }
        edits
    }

    /// Free camera, the path's keys (click one to scrub to it), "add key from this view" and
    /// "move key to this view".
    fn camera_tools(
        &mut self,
        ui: &mut Ui,
        graph: &Graph,
        viewed: Option<NodeId>,
        edits: &mut Vec<Edit>,
    ) {
        let path = viewed.and_then(|v| camera_path_of(graph, v));
        ui.horizontal_wrapped(|ui| {
            let mut free = self.free.is_some();
            if ui
                .checkbox(&mut free, "Free camera")
                .on_hover_text(
                    "Drag to look around, scroll to move, right-drag to pan; the path is kept",
                )
                .changed()
            {
                self.free = free.then_some(self.frame.camera.view);
            }
            let Some((node, keys)) = &path else {
                ui.weak("(view a scene fed by a camera path to edit its keys)");
                return;
            };
            let start = self.scene_start();
            for (i, k) in keys.iter().enumerate() {
                if ui
                    .small_button(format!("{:.2}", k.time))
                    .on_hover_text(format!("Key {}: scrub to it", i + 1))
                    .clicked()
                {
                    self.time = (start + k.time).clamp(0.0, self.duration);
                }
            }
            let view = self.free;
            let t = self.frame.scene_time;
            if ui
                .add_enabled(view.is_some(), egui::Button::new("Add key from this view"))
                .clicked()
                && let Some(view) = view
            {
                edits.push(set_keys(*node, with_key(keys, key_of(&view, t), false)));
            }
            if ui
                .add_enabled(
                    view.is_some() && !keys.is_empty(),
                    egui::Button::new("Move key to this view"),
                )
                .on_hover_text("The key nearest to the current time")
                .clicked()
                && let Some(view) = view
            {
                edits.push(set_keys(*node, with_key(keys, key_of(&view, t), true)));
            }
        });
    }

    /// When the scene on screen starts on the timeline.
    fn scene_start(&self) -> f32 {
        self.frame
            .scene
            .and_then(|s| self.spans.get(s as usize))
            .map_or(0.0, |(start, _)| *start)
    }

    /// The free camera follows the mouse over the picture.
    fn steer(&mut self, ui: &Ui, response: &egui::Response) {
        let Some(view) = &mut self.free else {
            return;
        };
        let f = glam::Vec3::from(view.forward).normalize_or(glam::Vec3::NEG_Z);
        let right = f.cross(glam::Vec3::Y).normalize_or(glam::Vec3::X);
        let up = right.cross(f);
        let mut position = glam::Vec3::from(view.position);
        let mut forward = f;
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta() * 0.005;
            let yaw = glam::Quat::from_axis_angle(glam::Vec3::Y, -d.x);
            let pitch = glam::Quat::from_axis_angle(right, -d.y);
            let turned = (yaw * pitch * f).normalize_or(f);
            // Never straight up or down (the up vector would be lost).
            if turned.y.abs() < 0.99 {
                forward = turned;
            }
        }
        let speed = 0.002 * (1.0 + position.length());
        if response.dragged_by(egui::PointerButton::Secondary) {
            let d = response.drag_delta();
            position += (-d.x * right + d.y * up) * speed;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            position += forward * scroll * speed * 4.0;
        }
        view.forward = forward.to_array();
        view.position = position.to_array();
        view.up = [0.0, 1.0, 0.0];
    }

    /// The time slider, with a tick at each scene's start.
    fn scrubber(&mut self, ui: &mut Ui) {
        let width = ui.available_width();
        ui.spacing_mut().slider_width = (width - 70.0).max(60.0);
        let response = ui.add(
            egui::Slider::new(&mut self.time, 0.0..=self.duration.max(0.01))
                .show_value(false)
                .text(""),
        );
        let rect = response.rect;
        let painter = ui.painter();
        let d = self.duration.max(0.01);
        let rail = ui.spacing().slider_width;
        let x0 = rect.left() + ui.spacing().interact_size.y * 0.5;
        let span = rail - ui.spacing().interact_size.y;
        for (start, _) in self.spans.iter().skip(1) {
            let x = x0 + span * (start / d);
            painter.line_segment(
                [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                egui::Stroke::new(1.5, egui::Color32::from_rgb(230, 170, 60)),
            );
        }
    }

    fn paint(&mut self, ui: &mut Ui) -> Option<egui::Response> {
        let Some(gpu) = &self.gpu else {
            ui.weak("No wgpu renderer: the Scene view needs eframe's wgpu backend.");
            return None;
        };
        let width = ui.available_width();
        let size = egui::vec2(
            width,
            (width * 9.0 / 16.0).min(ui.available_height().max(90.0)),
        );
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::drag());
        let ppp = ui.ctx().pixels_per_point();
        let px = [rect.width(), rect.height()].map(|s| ((s * ppp).round() as u32).clamp(1, 4096));
        let Ok(mut guard) = gpu.shared.lock() else {
            return None;
        };
        let shared = &mut *guard;
        if shared.target.as_ref().is_none_or(|t| t.target.size() != px) {
            let reuse = shared.target.as_ref().map(|t| t.texture_id);
            shared.target = Some(ViewTarget::new(&gpu.render_state, px, gpu.samples, reuse));
        }
        shared.frame.clone_from(&self.frame);
        shared.overlay.clear();
        if let Some(view) = &self.free
            && let Some(path) = self.frame.scene.and_then(|s| self.paths.get(s as usize))
        {
            // Crosses sized for the view from the free camera.
            let eye = glam::Vec3::from(view.position);
            path.draw(&mut shared.overlay, Some(self.path_camera), |p| {
                glam::Vec3::from(p).distance(eye) * 0.015
            });
        }
        let texture_id = shared.target.as_ref().map(|t| t.texture_id)?;
        drop(guard);
        let painter = ui.painter_at(rect);
        painter.add(egui_wgpu::Callback::new_paint_callback(
            rect,
            SceneCallback {
                shared: Arc::clone(&gpu.shared),
            },
        ));
        let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        painter.image(texture_id, rect, uv, egui::Color32::WHITE);
        Some(response)
    }
}

/// The camera path node feeding scene node `scene` through its `camera` input, and its keys.
pub fn camera_path_of(graph: &Graph, scene: NodeId) -> Option<(NodeId, Vec<Key>)> {
    let node = graph.nodes.get(&scene)?;
    let input = registry().get(&node.op)?.input("camera")?;
    let link = graph
        .links
        .iter()
        .find(|l| l.to == scene && usize::from(l.input) == input)?;
    let path = graph.nodes.get(&link.from)?;
    if path.op != "camera_path" {
        return None;
    }
    let def = registry().get("camera_path")?.param("keys")?;
    let keys = match path.params.get("keys").unwrap_or(&def.default) {
        ParamValue::Keys(k) => k.clone(),
        _ => return None,
    };
    Some((link.from, keys))
}

/// A key at scene time `t` looking as `view` does.
pub fn key_of(view: &View, t: f32) -> Key {
    Key {
        time: t,
        position: view.position,
        view: view.forward,
        up: view.up,
        fov: view.fov_y.to_degrees(),
    }
}

/// `keys` with `key` added in time order (a key within 5 ms of it is replaced), or, with
/// `move_nearest`, with the key nearest in time to it replaced by it (keeping that key's time).
pub fn with_key(keys: &[Key], key: Key, move_nearest: bool) -> Vec<Key> {
    let mut out = keys.to_vec();
    let nearest = out
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1.time - key.time)
                .abs()
                .total_cmp(&(b.1.time - key.time).abs())
        })
        .map(|(i, k)| (i, k.time));
    match nearest {
        Some((i, time)) if move_nearest => out[i] = Key { time, ..key },
        Some((i, time)) if (time - key.time).abs() < 0.005 => out[i] = key,
        _ => {
            let at = out.partition_point(|k| k.time <= key.time);
            out.insert(at, key);
        }
    }
    out
}

/// The undoable edit that gives camera path `node` these keys (as the bytecode will hold them).
fn set_keys(node: NodeId, keys: Vec<Key>) -> Edit {
    let value = ParamValue::Keys(keys);
    let value = registry()
        .get("camera_path")
        .and_then(|o| o.param("keys"))
        .and_then(|p| grotto_graph::quantised(p.def, &value))
        .unwrap_or(value);
    Edit::SetParam {
        node,
        param: "keys".into(),
        value: Some(value),
    }
}

/// One frame of the Scene tab, handed to egui-wgpu (drawn in `prepare()`, as the 3D view's).
struct SceneCallback {
    shared: Arc<Mutex<Shared>>,
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        egui_encoder: &mut wgpu::CommandEncoder,
        _callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Ok(mut guard) = self.shared.lock() else {
            return Vec::new();
        };
        let s = &mut *guard;
        if let (Some(t), Some(intro)) = (&s.target, &mut s.intro) {
            s.renderer.draw(
                egui_encoder,
                &t.target.views(),
                intro,
                &s.frame,
                Some(&s.overlay),
            );
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        _render_pass: &mut wgpu::RenderPass<'static>,
        _callback_resources: &egui_wgpu::CallbackResources,
    ) {
    }
}
