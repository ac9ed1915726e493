//! The editor application: layout, shortcuts, menus, and the loop that turns UI actions into
//! graph edits and graph revisions into evaluation jobs.
//!
//! Layout: menu bar on top, status bar (messages, byte budget) at the bottom, the node canvas in
//! the middle, and on the right the viewer (2D and 3D tabs) above the inspector. [`EditorApp::ui`]
//! is the whole UI for one frame; the eframe glue in `main.rs` and the UI tests both call it.

use std::path::PathBuf;
use std::sync::Arc;

use egui::{Key, Pos2, Ui};
use grotto_graph::{Edit, Graph, NodeId};

use crate::add_menu::AddMenu;
use crate::canvas::Canvas;
use crate::clipboard;
use crate::document::Document;
use crate::export::{self, ExportKind};
use crate::feedback::Feedback;
use crate::files::{self, Autosave, PathDialog, Purpose};
use crate::inspector;
use crate::mesh_tab::MeshTab;
use crate::scene_tab::SceneTab;
use crate::thumbs::Thumbnailer;
use crate::viewer2d::Viewer2d;
use crate::worker::Worker;

mod chrome;

/// The viewer panel's tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewTab {
    TwoD,
    /// Meshes, and 2D fields as height maps (see `mesh_tab.rs`).
    ThreeD,
    /// Scenes and timelines, played (see `scene_tab.rs`).
    Scene,
}

/// Something that would discard unsaved changes, waiting for the user's answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    New,
    Open(PathBuf),
    Quit,
}

/// A message in the status bar.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    pub text: String,
    pub error: bool,
}

/// The whole editor.
pub struct EditorApp {
    pub doc: Document,
    pub canvas: Canvas,
    pub feedback: Feedback,
    pub worker: Worker,
    /// The last job sent: (document epoch, revision, focus).
    submitted: Option<(u64, u64, Option<NodeId>)>,
    /// Bumped when the document is replaced.
    epoch: u64,
    /// The job counter (reports carry it).
    job: u64,
    /// The node in the viewer and the inspector.
    pub viewed: Option<NodeId>,
    pub viewer2d: Viewer2d,
    pub mesh_tab: MeshTab,
    pub scene_tab: SceneTab,
    /// Rendered thumbnails of meshes, cube maps and scene parts, once there is a device.
    pub thumbs: Option<Thumbnailer>,
    /// The player started by "Play in the player", if any.
    pub player: Option<std::process::Child>,
    pub tab: ViewTab,
    /// The node [`EditorApp::pick_tab`] last chose a tab for.
    tab_picked_for: Option<NodeId>,
    /// The Space/Tab add-node popup and where it opened (screen).
    pub add_popup: Option<(AddMenu, Pos2)>,
    /// Drags and typing between two presses are one gesture (one undo step).
    gesture: u64,
    dice: u64,
    pub status: Option<Status>,
    pub dialog: Option<PathDialog>,
    pub recent: Vec<PathBuf>,
    pub autosave: Autosave,
    pub recovery_offer: Option<PathBuf>,
    pub pending: Option<Pending>,
    /// The user agreed to quit with unsaved changes.
    allow_close: bool,
    last_title: String,
    /// The last selection seen on the canvas.
    pub selection: Vec<NodeId>,
    /// The export in flight.
    pub exporting: Option<export::Running>,
    /// Whether the canvas was framed again once the first results (which widen nodes) arrived.
    framed_after_eval: bool,
}

impl std::fmt::Debug for EditorApp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EditorApp")
            .field("doc", &self.doc)
            .field("viewed", &self.viewed)
            .finish()
    }
}

impl EditorApp {
    /// An editor on `doc`, autosaving to `autosave` (`None` = off).
    pub fn new(doc: Document, autosave: Option<PathBuf>) -> Self {
        let dice = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0x9e37_79b9, |d| d.as_nanos() as u64);
        let autosave = Autosave::new(autosave);
        let recovery_offer = autosave.pending_recovery();
        let mut app = EditorApp {
            doc,
            canvas: Canvas::default(),
            feedback: Feedback::default(),
            worker: Worker::start(),
            submitted: None,
            epoch: 0,
            job: 0,
            viewed: None,
            viewer2d: Viewer2d::default(),
            mesh_tab: MeshTab::default(),
            scene_tab: SceneTab::default(),
            thumbs: None,
            tab_picked_for: None,
            player: None,
            tab: ViewTab::TwoD,
            add_popup: None,
            gesture: 0,
            dice,
            status: None,
            dialog: None,
            recent: Vec::new(),
            autosave,
            recovery_offer,
            pending: None,
            allow_close: false,
            last_title: String::new(),
            selection: Vec::new(),
            framed_after_eval: false,
            exporting: None,
        };
        app.view_first_output();
        app
    }

    /// The starter sample with autosave off (tests, benchmarks).
    pub fn starter() -> Self {
        Self::new(Document::starter(), None)
    }

    fn view_first_output(&mut self) {
        self.viewed = self
            .doc
            .graph
            .outputs
            .first()
            .map(|o| o.node)
            .or_else(|| self.doc.graph.nodes.keys().last().copied());
    }

    /// Replaces the document (New, Open, Recover).
    pub fn replace_document(&mut self, doc: Document) {
        self.doc = doc;
        self.epoch += 1;
        self.canvas.reset();
        self.feedback.clear(self.job + 1);
        self.submitted = None;
        self.view_first_output();
        self.selection.clear();
        self.framed_after_eval = false;
        if !self.doc.warnings.is_empty() {
            let text = self.doc.warnings.join("; ");
            self.set_status(text, true);
        }
    }

    pub fn set_status(&mut self, text: impl Into<String>, error: bool) {
        self.status = Some(Status {
            text: text.into(),
            error,
        });
    }

    /// Applies an edit through the history; a refused edit is reported, never a crash.
    pub fn apply(&mut self, edit: Edit, gesture: bool) {
        let result = if gesture {
            self.doc.apply_gesture(edit, self.gesture)
        } else {
            self.doc.apply(edit)
        };
        if let Err(e) = result {
            self.set_status(format!("edit refused: {e}"), true);
        }
    }

    pub fn undo(&mut self) {
        if !self.doc.undo() {
            self.set_status("nothing to undo", false);
        }
    }

    pub fn redo(&mut self) {
        if !self.doc.redo() {
            self.set_status("nothing to redo", false);
        }
    }

    /// Opens a project; errors go to the status bar.
    pub fn open(&mut self, path: PathBuf) {
        match Document::open(&path) {
            Ok(doc) => {
                files::remember(&mut self.recent, &path);
                self.replace_document(doc);
                if self.status.as_ref().is_none_or(|s| !s.error) {
                    self.set_status(format!("opened {}", path.display()), false);
                }
            }
            Err(e) => self.set_status(format!("could not open: {e}"), true),
        }
    }

    /// Saves to `path`; errors go to the status bar.
    pub fn save_as(&mut self, path: PathBuf) -> bool {
        match self.doc.save_as(&path) {
            Ok(()) => {
                files::remember(&mut self.recent, &path);
                self.autosave.clear();
                self.set_status(format!("saved {}", path.display()), false);
                true
            }
            Err(e) => {
                self.set_status(format!("could not save: {e}"), true);
                false
            }
        }
    }

    /// Saves the project (asking for a path if it has none), then starts the player on it.
    pub fn play_in_player(&mut self) {
        // Saved when it has changes, or when its file is not there (yet, or any more).
        let saved = self.doc.path.as_ref().is_some_and(|p| p.is_file()) && !self.doc.is_dirty();
        if !saved && (!self.save() || self.doc.path.is_none()) {
            self.set_status(
                "Save the project first: the player plays the saved file",
                true,
            );
            return;
        }
        let Some(path) = self.doc.path.clone() else {
            return;
        };
        match crate::player::launch(&path) {
            Ok(child) => {
                self.player = Some(child);
                self.set_status(
                    format!("Playing {} (saves reload it)", path.display()),
                    false,
                );
            }
            Err(e) => self.set_status(e, true),
        }
    }

    /// Save, or Save As when the document has no file yet.
    pub fn save(&mut self) -> bool {
        match self.doc.path.clone() {
            Some(p) => self.save_as(p),
            None => {
                self.dialog = Some(PathDialog::new(
                    Purpose::SaveAs,
                    default_path("untitled.json"),
                ));
                false
            }
        }
    }

    /// New, Open or Quit, asking first if there are unsaved changes.
    pub fn request(&mut self, what: Pending, ctx: &egui::Context) {
        if self.doc.is_dirty() {
            self.pending = Some(what);
        } else {
            self.perform(what, ctx);
        }
    }

    fn perform(&mut self, what: Pending, ctx: &egui::Context) {
        match what {
            Pending::New => {
                self.replace_document(Document::new(Graph::new()));
                self.autosave.clear();
            }
            Pending::Open(p) => self.open(p),
            Pending::Quit => {
                self.allow_close = true;
                self.autosave.clear();
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    /// Deletes nodes (one undo step).
    pub fn delete(&mut self, nodes: &[NodeId]) {
        let edits: Vec<Edit> = nodes
            .iter()
            .filter(|n| self.doc.graph.nodes.contains_key(n))
            .map(|id| Edit::RemoveNode { id: *id })
            .collect();
        if !edits.is_empty() {
            self.apply(Edit::Batch(edits), false);
        }
    }

    /// Duplicates nodes with the links between them (one undo step).
    pub fn duplicate(&mut self, nodes: &[NodeId]) {
        let text = clipboard::copy_text(&self.doc.graph, nodes);
        self.paste(&text);
    }

    /// Pastes project text (one undo step); errors go to the status bar.
    pub fn paste(&mut self, text: &str) {
        match clipboard::paste_edit(&self.doc.graph, text, [40.0, 40.0]) {
            Ok((edit, ids)) => {
                self.apply(edit, false);
                if let Some(first) = ids.first() {
                    self.viewed = Some(*first);
                }
            }
            Err(e) => self.set_status(format!("paste: {e}"), true),
        }
    }

    /// Adds a node of operator `op` at a graph position (one undo step).
    pub fn add_node(&mut self, op: &str, at: Pos2) -> NodeId {
        let id = self.doc.graph.next_id();
        self.apply(
            Edit::AddNode {
                id: Some(id),
                node: grotto_graph::Node::new(op).at(at.x.round(), at.y.round()),
            },
            false,
        );
        self.viewed = Some(id);
        id
    }

    /// Sends the graph to the worker if it changed. Never waits.
    fn submit(&mut self) {
        let key = (self.epoch, self.doc.revision(), self.viewed);
        if self.submitted == Some(key) {
            return;
        }
        // Only the focus changed: the cache answers everything else, but the focus goes first.
        self.submitted = Some(key);
        self.job += 1;
        self.worker
            .submit(self.job, Arc::new(self.doc.graph.clone()), self.viewed);
    }

    /// Blocks until the worker has evaluated the current graph and takes in its results (tests and
    /// benchmarks; the UI itself never waits).
    pub fn settle(&mut self, ctx: &egui::Context) {
        self.submit();
        self.worker.wait_idle(std::time::Duration::from_secs(120));
        let reports = self.worker.drain();
        self.feedback.absorb(ctx, reports);
        self.scene_tab
            .wait_prepared(std::time::Duration::from_secs(120));
        self.update_thumbnails(ctx);
        if let Some(t) = &self.thumbs {
            t.wait_idle(std::time::Duration::from_secs(120));
        }
        self.update_thumbnails(ctx);
    }

    /// The first time a node's value is seen in the 2D tab and the 2D tab cannot show it, the
    /// tab that can is chosen (a mesh: 3D; a scene or timeline: Scene). Choosing 2D again
    /// afterwards stays 2D for that node.
    fn pick_tab(&mut self, value: Option<&grotto_runtime::Value>) {
        let (Some(node), Some(value)) = (self.viewed, value) else {
            return;
        };
        if self.tab_picked_for == Some(node) {
            return;
        }
        self.tab_picked_for = Some(node);
        if self.tab != ViewTab::TwoD {
            return;
        }
        match value.kind() {
            grotto_runtime::Kind::Mesh => self.tab = ViewTab::ThreeD,
            grotto_runtime::Kind::Scene | grotto_runtime::Kind::Timeline => {
                self.tab = ViewTab::Scene;
            }
            _ => {}
        }
    }

    /// Gives the viewers and the thumbnails eframe's wgpu device (once; later calls do nothing).
    pub fn attach(&mut self, render_state: &egui_wgpu::RenderState) {
        self.mesh_tab.attach(render_state);
        self.scene_tab.attach(render_state);
        if self.thumbs.is_none() {
            self.thumbs = Thumbnailer::start(render_state);
        }
    }

    /// Asks for the rendered thumbnails of new values, and shows the ones that are done while
    /// their node still has the value they show.
    fn update_thumbnails(&mut self, ctx: &egui::Context) {
        let Some(thumbs) = &mut self.thumbs else {
            return;
        };
        for (node, f) in &self.feedback.nodes {
            if let Some(v) = f.value.as_ref().filter(|v| crate::thumbs::is_rendered(v)) {
                thumbs.ask(*node, v);
            }
        }
        for done in thumbs.drain() {
            let Some(entry) = self.feedback.nodes.get_mut(&done.node) else {
                continue;
            };
            let current = entry
                .value
                .as_ref()
                .is_some_and(|v| Arc::ptr_eq(v, &done.value));
            if let (true, Ok(picture)) = (current, &done.picture) {
                entry.thumb = Some(crate::feedback::texture(ctx, done.node, picture));
            }
        }
        if thumbs.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
    }

    /// The whole UI for one frame.
    pub fn ui(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        let reports = self.worker.drain();
        if !reports.is_empty() {
            self.feedback.absorb(&ctx, reports);
        }
        self.update_thumbnails(&ctx);
        if !self.framed_after_eval && self.feedback.finished_revision.is_some() {
            self.framed_after_eval = true;
            self.canvas.frame_all();
        }
        if ctx.input(|i| i.pointer.any_pressed() || i.key_pressed(Key::Enter)) {
            self.gesture += 1;
        }
        self.poll_export();
        self.close_request(&ctx);
        self.shortcuts(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::right("side")
            .resizable(true)
            .default_size(380.0)
            .min_size(260.0)
            .show(ui, |ui| self.side_panel(ui));
        egui::CentralPanel::default_margins().show(ui, |ui| self.canvas_ui(ui));

        self.add_popup_ui(&ctx);
        self.dialogs(&ctx);

        // Feedback for nodes that are gone.
        let graph = &self.doc.graph;
        self.feedback.retain(|id| graph.nodes.contains_key(id));
        if let Some(t) = &mut self.thumbs {
            t.retain(|id| graph.nodes.contains_key(id));
        }
        if self
            .viewed
            .is_some_and(|v| !self.doc.graph.nodes.contains_key(&v))
        {
            self.viewed = None;
        }
        self.submit();
        if let Some(msg) = self.autosave.tick(ctx.input(|i| i.time), &self.doc) {
            self.set_status(msg, true);
        }
        let title = self.doc.title();
        if title != self.last_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.last_title = title;
        }
        if self.worker.busy() || self.exporting.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        } else if self.doc.is_dirty() && self.autosave.path.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_secs(5));
        }
    }

    fn side_panel(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tab, ViewTab::TwoD, "2D");
            ui.selectable_value(&mut self.tab, ViewTab::ThreeD, "3D");
            ui.selectable_value(&mut self.tab, ViewTab::Scene, "Scene");
            if let Some(v) = self.viewed {
                ui.weak(format!("viewing {v}"));
            }
        });
        let value = self
            .viewed
            .and_then(|v| self.feedback.node(v))
            .and_then(|f| f.value.clone());
        self.pick_tab(value.as_deref());
        let viewer_height = (ui.available_height() * 0.5).max(200.0);
        ui.allocate_ui(egui::vec2(ui.available_width(), viewer_height), |ui| {
            ui.set_min_height(viewer_height);
            match self.tab {
                ViewTab::TwoD => {
                    let error = self
                        .viewed
                        .and_then(|v| self.feedback.node(v))
                        .and_then(|f| f.error.clone());
                    self.viewer2d.ui(ui, value.as_ref(), error.as_deref());
                }
                ViewTab::ThreeD => {
                    self.mesh_tab
                        .ui(ui, &self.doc.graph, &self.feedback, value.as_ref())
                }
                ViewTab::Scene => {
                    let error = self
                        .viewed
                        .and_then(|v| self.feedback.node(v))
                        .and_then(|f| f.error.clone());
                    let edits = self.scene_tab.ui(
                        ui,
                        &self.doc.graph,
                        self.viewed,
                        value.as_ref(),
                        error.as_deref(),
                    );
                    for e in edits {
                        self.apply(e, false);
                    }
                }
            }
        });
        ui.separator();
        egui::ScrollArea::vertical()
            .id_salt("inspector")
            .show(ui, |ui| {
                let edits = match self.viewed {
                    Some(id) => inspector::node_ui(ui, &self.doc.graph, id, &mut self.dice),
                    None => inspector::graph_ui(ui, &self.doc.graph),
                };
                for (edit, gesture) in edits {
                    self.apply(edit, gesture);
                }
            });
    }

    fn canvas_ui(&mut self, ui: &mut Ui) {
        self.canvas.sync(&self.doc.graph, self.doc.revision());
        let out = self.canvas.show(ui, &self.doc.graph, &self.feedback);
        let selection = self.canvas.selection(ui.ctx());
        if selection != self.selection {
            if let [one] = selection.as_slice() {
                self.viewed = Some(*one);
            }
            self.selection = selection;
        }
        if let Some(v) = out.view {
            self.viewed = Some(v);
        }
        for e in out.edits {
            // Adding a node through a menu views it.
            if let Edit::Batch(list) = &e
                && let Some(Edit::AddNode { id: Some(id), .. }) = list.first()
            {
                self.viewed = Some(*id);
            }
            self.apply(e, false);
        }
        if !out.delete.is_empty() {
            self.delete(&out.delete);
        }
        if !out.duplicate.is_empty() {
            self.duplicate(&out.duplicate);
        }
        if self.doc.graph.nodes.is_empty() {
            ui.centered_and_justified(|ui| {
                ui.weak("Press Space or Tab to add a node");
            });
        }
    }

    fn add_popup_ui(&mut self, ctx: &egui::Context) {
        let Some((menu, pos)) = &mut self.add_popup else {
            return;
        };
        let pos = *pos;
        let mut picked = None;
        let mut close = ctx.input(|i| i.key_pressed(Key::Escape));
        let area = egui::Area::new(egui::Id::new("add-popup"))
            .fixed_pos(pos)
            .order(egui::Order::Foreground)
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.label("Add node");
                    picked = menu.ui(ui);
                });
            });
        if ctx.input(|i| i.pointer.any_pressed())
            && let Some(p) = ctx.input(|i| i.pointer.interact_pos())
            && !area.response.rect.contains(p)
        {
            close = true;
        }
        if let Some(op) = picked {
            let at = self.canvas.to_graph(pos);
            self.add_node(op, at);
            close = true;
        }
        if close {
            self.add_popup = None;
        }
    }

    /// Starts an export on its own thread; the result goes to the status bar.
    pub fn export(&mut self, kind: ExportKind, path: &std::path::Path) {
        match export::Running::start(
            kind,
            self.doc.graph.clone(),
            self.viewed,
            path.to_path_buf(),
        ) {
            Ok(r) => {
                self.exporting = Some(r);
                self.set_status("exporting…", false);
            }
            Err(e) => self.set_status(e, true),
        }
    }

    /// Takes in a finished export's result.
    fn poll_export(&mut self) {
        let Some(r) = &self.exporting else {
            return;
        };
        if let Some(result) = r.poll() {
            self.exporting = None;
            match result {
                Ok(msg) => self.set_status(msg, false),
                Err(e) => self.set_status(format!("export failed: {e}"), true),
            }
        }
    }

    /// Waits for the export in flight and shows its result (tests).
    pub fn finish_export(&mut self) {
        if let Some(r) = self.exporting.take() {
            match r.wait() {
                Ok(msg) => self.set_status(msg, false),
                Err(e) => self.set_status(format!("export failed: {e}"), true),
            }
        }
    }

    /// Recent files as stored by eframe.
    pub fn load_recent(&mut self, storage: Option<&dyn eframe::Storage>) {
        if let Some(r) =
            storage.and_then(|s| eframe::get_value::<Vec<PathBuf>>(s, files::RECENT_KEY))
        {
            self.recent = r;
        }
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        if self.thumbs.is_none()
            && let Some(render_state) = frame.wgpu_render_state()
        {
            self.attach(render_state);
        }
        EditorApp::ui(self, ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, files::RECENT_KEY, &self.recent);
    }
}

/// A path in the current folder.
fn default_path(name: &str) -> String {
    std::env::current_dir()
        .map(|d| d.join(name))
        .unwrap_or_else(|_| PathBuf::from(name))
        .display()
        .to_string()
}
