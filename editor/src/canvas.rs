//! The node canvas: an egui-snarl view of graph-core's [`Graph`], driven by ONE generic viewer
//! over the registry (no per-operator UI code).
//!
//! The graph is the single source of truth. The snarl holds only graph node ids; before each
//! frame [`Canvas::sync`] makes the snarl match the graph (nodes, positions, wires), keeping snarl
//! ids of surviving nodes so the selection survives undo. What the user does on the canvas comes
//! back as [`Edit`]s which the app applies through the history. Node drags are the one transient
//! state: snarl moves its nodes while the button is held, and the moves become one undo step when
//! it is released.

use std::collections::{BTreeSet, HashMap};

use egui::emath::TSTransform;
use egui::{Color32, Id, Pos2, Rect, Ui, Vec2, pos2, vec2};
use egui_snarl::ui::{AnyPins, PinInfo, SnarlPin, SnarlStyle, SnarlViewer, SnarlWidget};
use egui_snarl::{InPin, InPinId, NodeId as SnarlId, OutPin, OutPinId, Snarl};
use grotto_graph::{Edit, Graph, Node, NodeId, registry};
use grotto_runtime::Kind;

use crate::add_menu::{AddMenu, Filter};
use crate::feedback::{Feedback, bytes_colour, format_seconds, time_colour};

/// How far inside the node's rectangle snarl draws its pins, in points.
const PIN_INSET: f32 = 11.0;

/// Thumbnail size on a node, in points.
const THUMB_ON_NODE: f32 = 64.0;

/// The snarl widget's id, so the selection can be read back.
pub fn snarl_id() -> Id {
    Id::new("grotto-canvas")
}

/// One colour per pin type.
pub fn kind_colour(kind: Kind) -> Color32 {
    match kind {
        Kind::Field => Color32::from_rgb(90, 170, 240),
        Kind::Cube => Color32::from_rgb(240, 160, 60),
        Kind::Mesh => Color32::from_rgb(120, 210, 110),
        Kind::Material => Color32::from_rgb(200, 120, 220),
        Kind::Object => Color32::from_rgb(230, 220, 100),
        Kind::Camera => Color32::from_rgb(110, 220, 210),
        Kind::Text => Color32::from_rgb(235, 235, 235),
        Kind::Scene => Color32::from_rgb(240, 110, 110),
        Kind::Timeline => Color32::from_rgb(255, 150, 170),
    }
}

/// A node's output kind (`None` for operators this build does not know).
pub fn output_kind(graph: &Graph, id: NodeId) -> Option<Kind> {
    let node = graph.nodes.get(&id)?;
    registry().get(&node.op).map(|o| o.output)
}

/// The canvas: the snarl view and the mapping between its ids and the graph's.
pub struct Canvas {
    pub snarl: Snarl<NodeId>,
    ids: HashMap<NodeId, SnarlId>,
    synced: Option<u64>,
    /// Graph → screen transform of the last frame.
    pub to_global: TSTransform,
    /// The canvas's screen rectangle in the last frame.
    pub rect: Rect,
    /// Set by "frame all": applied in the next frame.
    frame_request: bool,
    /// Node rectangles in graph space, from the last frame.
    node_rects: HashMap<NodeId, Rect>,
    /// The dropped-wire / context menu's state.
    menu: AddMenu,
    /// Graph-space centres of pin labels, by (node, is output, pin): pins sit at the node's edge
    /// at this height (UI tests aim drags with it).
    pin_labels: HashMap<(NodeId, bool, usize), Pos2>,
    /// Frames left in which "frame all" is applied again, once real node sizes are known.
    frame_frames: u8,
    /// Snarl ids in the order snarl drew them last frame.
    drawn: Vec<SnarlId>,
    /// Nodes put into the snarl together whose draw order is still snarl's hash order.
    unordered: BTreeSet<NodeId>,
}

impl std::fmt::Debug for Canvas {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Canvas")
            .field("nodes", &self.ids.len())
            .field("synced", &self.synced)
            .finish()
    }
}

impl Default for Canvas {
    fn default() -> Self {
        Canvas {
            snarl: Snarl::new(),
            ids: HashMap::new(),
            synced: None,
            to_global: TSTransform::IDENTITY,
            rect: Rect::NOTHING,
            frame_request: true,
            node_rects: HashMap::new(),
            menu: AddMenu::new(Filter::All),
            pin_labels: HashMap::new(),
            frame_frames: 2,
            drawn: Vec::new(),
            unordered: BTreeSet::new(),
        }
    }
}

/// What happened on the canvas this frame.
#[derive(Debug, Default)]
pub struct CanvasOutput {
    pub edits: Vec<Edit>,
    /// Nodes the user asked to view (double click, node menu).
    pub view: Option<NodeId>,
    /// Node ids to delete / duplicate from the node menu.
    pub delete: Vec<NodeId>,
    pub duplicate: Vec<NodeId>,
}

impl Canvas {
    /// Makes the snarl match the graph. Cheap when nothing changed (`revision` is the same).
    pub fn sync(&mut self, graph: &Graph, revision: u64) {
        if self.synced == Some(revision) {
            return;
        }
        self.synced = Some(revision);
        // Nodes.
        let gone: Vec<NodeId> = self
            .ids
            .keys()
            .filter(|id| !graph.nodes.contains_key(id))
            .copied()
            .collect();
        for id in gone {
            if let Some(s) = self.ids.remove(&id) {
                self.snarl.remove_node(s);
            }
        }
        for (id, node) in &graph.nodes {
            let pos = pos2(node.pos[0], node.pos[1]);
            match self.ids.get(id) {
                Some(s) => {
                    if let Some(info) = self.snarl.get_node_info_mut(*s) {
                        info.pos = pos;
                    }
                }
                None => {
                    let s = self.snarl.insert_node(pos, *id);
                    self.ids.insert(*id, s);
                    self.unordered.insert(*id);
                }
            }
        }
        // Wires.
        let mut want: BTreeSet<(OutPinId, InPinId)> = BTreeSet::new();
        for l in &graph.links {
            let (Some(from), Some(to)) = (self.ids.get(&l.from), self.ids.get(&l.to)) else {
                continue;
            };
            want.insert((
                OutPinId {
                    node: *from,
                    output: 0,
                },
                InPinId {
                    node: *to,
                    input: usize::from(l.input),
                },
            ));
        }
        let have: BTreeSet<(OutPinId, InPinId)> = self.snarl.wires().collect();
        for (o, i) in have.difference(&want) {
            self.snarl.disconnect(*o, *i);
        }
        for (o, i) in want.difference(&have) {
            self.snarl.connect(*o, *i);
        }
        self.node_rects.retain(|id, _| graph.nodes.contains_key(id));
        self.pin_labels
            .retain(|k, _| graph.nodes.contains_key(&k.0));
    }

    /// Forces a full resync next frame (after the document was replaced).
    pub fn reset(&mut self) {
        *self = Canvas::default();
    }

    /// Frames every node in the next frame.
    pub fn frame_all(&mut self) {
        self.frame_request = true;
        self.frame_frames = 2;
    }

    /// The screen position of a pin (`output`: the output pin, else input `pin`).
    pub fn pin_screen_pos(&self, id: NodeId, output: bool, pin: usize) -> Option<Pos2> {
        let rect = self.node_rects.get(&id)?;
        let label = self
            .pin_labels
            .get(&(id, output, if output { 0 } else { pin }))?;
        // Pins sit inside the node frame, by its margin.
        let x = if output {
            rect.right() - PIN_INSET
        } else {
            rect.left() + PIN_INSET
        };
        Some(self.to_global * pos2(x, label.y))
    }

    /// The graph ids of the selected nodes, in id order.
    pub fn selection(&self, ctx: &egui::Context) -> Vec<NodeId> {
        let mut out: Vec<NodeId> = egui_snarl::ui::get_selected_nodes(snarl_id(), ctx)
            .into_iter()
            .filter_map(|s| self.snarl.get_node(s).copied())
            .collect();
        out.sort();
        out
    }

    /// The graph-space point under a screen position.
    pub fn to_graph(&self, screen: Pos2) -> Pos2 {
        self.to_global.inverse() * screen
    }

    /// The screen rectangle of a node in the last frame.
    pub fn node_screen_rect(&self, id: NodeId) -> Option<Rect> {
        self.node_rects.get(&id).map(|r| self.to_global * *r)
    }

    /// Shows the canvas; returns what the user asked for.
    pub fn show(&mut self, ui: &mut Ui, graph: &Graph, feedback: &Feedback) -> CanvasOutput {
        let mut out = CanvasOutput::default();
        let frame_to = if self.frame_request {
            // The first frame only guesses node sizes: frame again when they are known.
            self.frame_frames = self.frame_frames.saturating_sub(1);
            self.frame_request = self.frame_frames > 0;
            Some(self.bounds(graph))
        } else {
            None
        };
        let rect = ui.available_rect_before_wrap();
        self.rect = rect;
        let mut viewer = GraphViewer {
            graph,
            feedback,
            out: &mut out,
            frame_to,
            screen: rect,
            to_global: self.to_global,
            node_rects: &mut self.node_rects,
            menu: &mut self.menu,
            pin_labels: &mut self.pin_labels,
            drawn: &mut self.drawn,
        };
        viewer.drawn.clear();
        let style = SnarlStyle {
            collapsible: Some(false),
            ..SnarlStyle::new()
        };
        SnarlWidget::new()
            .id(snarl_id())
            .style(style)
            .show(&mut self.snarl, &mut viewer, ui);
        self.to_global = viewer.to_global;
        self.order_new_nodes(graph);
        self.follow_taken_wires(graph, &mut out);
        // Finished drags become one undo step.
        let dragging = ui.ctx().input(|i| i.pointer.any_down());
        if !dragging {
            let moves: Vec<Edit> = self
                .snarl
                .nodes_info()
                .filter_map(|info| {
                    let id = info.value;
                    let node = graph.nodes.get(&id)?;
                    let pos = [info.pos.x, info.pos.y];
                    (pos != node.pos).then_some(Edit::MoveNode { node: id, pos })
                })
                .collect();
            match moves.len() {
                0 => {}
                1 => out.edits.extend(moves),
                _ => out.edits.push(Edit::Batch(moves)),
            }
        }
        out
    }

    /// Makes the draw order of nodes that entered the snarl together deterministic.
    ///
    /// Snarl draws nodes in a list kept in egui's memory, appending new ones in the order of a
    /// randomly seeded hash set, so two stacked nodes of a file drew in either order from one run
    /// to the next (the main-window snapshot needed 1500 pixels of slack for it). The list itself
    /// is private to snarl, but the order it drew in is seen here (`final_node_rect` runs per node
    /// in draw order): after the first frame of a batch, its graph nodes are dealt back onto the
    /// same snarl slots in graph id order, so the lower id is drawn first, below. Slots keep their
    /// place in snarl's list; only which graph node each one shows changes, before anyone could
    /// have selected or dragged it. A node brought to the top by a click stays snarl's business,
    /// and is deterministic.
    fn order_new_nodes(&mut self, graph: &Graph) {
        if self.unordered.is_empty() {
            return;
        }
        // Slots of the batch in the order they were drawn, and the batch's ids in id order.
        let slots: Vec<SnarlId> = self
            .drawn
            .iter()
            .copied()
            .filter(|s| {
                self.snarl
                    .get_node(*s)
                    .is_some_and(|id| self.unordered.contains(id))
            })
            .collect();
        let ids: Vec<NodeId> = std::mem::take(&mut self.unordered)
            .into_iter()
            .filter(|id| self.ids.contains_key(id))
            .collect();
        if slots.len() != ids.len() {
            // Not every node of the batch was drawn (a discarded frame): try again next frame.
            self.unordered = ids.into_iter().collect();
            return;
        }
        let mut moved = false;
        for (slot, id) in slots.iter().zip(&ids) {
            if self.snarl.get_node(*slot) == Some(id) {
                continue;
            }
            moved = true;
            if let Some(info) = self.snarl.get_node_info_mut(*slot) {
                info.value = *id;
                if let Some(node) = graph.nodes.get(id) {
                    info.pos = pos2(node.pos[0], node.pos[1]);
                }
            }
            self.ids.insert(*id, *slot);
        }
        if moved {
            // Wires follow their nodes' new slots.
            self.synced = None;
            self.sync(graph, u64::MAX);
            self.synced = None;
        }
    }

    /// Ctrl+drag from a connected input takes its wires off inside snarl, without telling the
    /// viewer: the graph follows with a disconnect (dropped on another input, the wire then
    /// connects there through the viewer; dropped in empty space, it stays off).
    fn follow_taken_wires(&self, graph: &Graph, out: &mut CanvasOutput) {
        let have: BTreeSet<(OutPinId, InPinId)> = self.snarl.wires().collect();
        let reported = |to: NodeId, input: u8| {
            out.edits.iter().any(
                |e| matches!(e, Edit::Disconnect { to: t, input: i } if *t == to && *i == input),
            )
        };
        let taken: Vec<Edit> = graph
            .links
            .iter()
            .filter(|l| {
                let (Some(from), Some(to)) = (self.ids.get(&l.from), self.ids.get(&l.to)) else {
                    return false;
                };
                let wire = (
                    OutPinId {
                        node: *from,
                        output: 0,
                    },
                    InPinId {
                        node: *to,
                        input: usize::from(l.input),
                    },
                );
                !have.contains(&wire) && !reported(l.to, l.input)
            })
            .map(|l| Edit::Disconnect {
                to: l.to,
                input: l.input,
            })
            .collect();
        out.edits.extend(taken);
    }

    /// Graph-space bounds of every node (their last drawn size, or a guess).
    fn bounds(&self, graph: &Graph) -> Rect {
        let mut r = Rect::NOTHING;
        for (id, node) in &graph.nodes {
            let rect = self.node_rects.get(id).copied().unwrap_or_else(|| {
                Rect::from_min_size(pos2(node.pos[0], node.pos[1]), vec2(150.0, 170.0))
            });
            r = r.union(rect);
        }
        if r.is_positive() {
            r.expand(30.0)
        } else {
            Rect::from_center_size(Pos2::ZERO, vec2(400.0, 300.0))
        }
    }
}

/// The one viewer: titles, pins, bodies and menus all come from the registry.
struct GraphViewer<'a> {
    graph: &'a Graph,
    feedback: &'a Feedback,
    out: &'a mut CanvasOutput,
    frame_to: Option<Rect>,
    screen: Rect,
    to_global: TSTransform,
    node_rects: &'a mut HashMap<NodeId, Rect>,
    menu: &'a mut AddMenu,
    pin_labels: &'a mut HashMap<(NodeId, bool, usize), Pos2>,
    /// Snarl ids as they are drawn.
    drawn: &'a mut Vec<SnarlId>,
}

impl GraphViewer<'_> {
    fn input_kind(&self, node: NodeId, input: usize) -> Option<Kind> {
        let n = self.graph.nodes.get(&node)?;
        registry().get(&n.op)?.inputs.get(input).map(|p| p.kind)
    }

    /// Adds `op` at `pos`, connected to the pins a wire was dragged from.
    fn add_connected(
        &mut self,
        op: &str,
        pos: Pos2,
        pins: Option<&AnyPins<'_>>,
        snarl: &Snarl<NodeId>,
    ) {
        let Some(info) = registry().get(op) else {
            return;
        };
        let id = self.graph.next_id();
        let mut edits = vec![Edit::AddNode {
            id: Some(id),
            node: Node::new(op).at(pos.x, pos.y),
        }];
        match pins {
            Some(AnyPins::Out(outs)) => {
                for o in outs.iter() {
                    let Some(from) = snarl.get_node(o.node).copied() else {
                        continue;
                    };
                    let Some(kind) = output_kind(self.graph, from) else {
                        continue;
                    };
                    if let Some(input) = info.inputs.iter().position(|p| p.kind == kind) {
                        edits.push(Edit::Connect {
                            from,
                            to: id,
                            input: input as u8,
                        });
                    }
                }
            }
            Some(AnyPins::In(ins)) => {
                for i in ins.iter() {
                    let Some(to) = snarl.get_node(i.node).copied() else {
                        continue;
                    };
                    if self.input_kind(to, i.input) == Some(info.output) {
                        edits.push(Edit::Connect {
                            from: id,
                            to,
                            input: i.input as u8,
                        });
                    }
                }
            }
            None => {}
        }
        self.out.edits.push(Edit::Batch(edits));
    }
}

impl SnarlViewer<NodeId> for GraphViewer<'_> {
    fn title(&mut self, node: &NodeId) -> String {
        let Some(n) = self.graph.nodes.get(node) else {
            return format!("{node}");
        };
        let label = registry().get(&n.op).map_or(n.op.as_str(), |o| o.label);
        match &n.name {
            Some(name) => format!("{name} ({label})"),
            None => label.to_string(),
        }
    }

    fn inputs(&mut self, node: &NodeId) -> usize {
        let Some(n) = self.graph.nodes.get(node) else {
            return 0;
        };
        match registry().get(&n.op) {
            Some(o) => o.inputs.len(),
            // Unknown operators keep their links: one pin per linked input.
            None => self
                .graph
                .links
                .iter()
                .filter(|l| l.to == *node)
                .map(|l| usize::from(l.input) + 1)
                .max()
                .unwrap_or(0),
        }
    }

    fn outputs(&mut self, node: &NodeId) -> usize {
        usize::from(self.graph.nodes.contains_key(node))
    }

    fn show_input(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<NodeId>,
    ) -> impl SnarlPin + 'static {
        let node = snarl.get_node(pin.id.node).copied();
        let info = node
            .and_then(|n| self.graph.nodes.get(&n))
            .and_then(|n| registry().get(&n.op))
            .and_then(|o| o.inputs.get(pin.id.input));
        match info {
            Some(p) => {
                let text = if p.optional {
                    format!("{} (optional)", p.name)
                } else {
                    p.name.to_string()
                };
                let r = ui.label(text);
                if let Some(n) = node {
                    self.pin_labels
                        .insert((n, false, pin.id.input), r.rect.center());
                }
                let colour = kind_colour(p.kind);
                if p.optional && pin.remotes.is_empty() {
                    PinInfo::circle()
                        .with_fill(Color32::TRANSPARENT)
                        .with_stroke(egui::Stroke::new(1.5, colour))
                } else {
                    PinInfo::circle().with_fill(colour)
                }
            }
            None => {
                ui.label(format!("input {}", pin.id.input));
                PinInfo::circle().with_fill(Color32::GRAY)
            }
        }
    }

    fn show_output(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<NodeId>,
    ) -> impl SnarlPin + 'static {
        let kind = snarl
            .get_node(pin.id.node)
            .and_then(|n| output_kind(self.graph, *n));
        match kind {
            Some(k) => {
                let r = ui.label(format!("{k:?}").to_lowercase());
                if let Some(n) = snarl.get_node(pin.id.node).copied() {
                    self.pin_labels.insert((n, true, 0), r.rect.center());
                }
                PinInfo::square().with_fill(kind_colour(k))
            }
            None => {
                ui.label("?");
                PinInfo::square().with_fill(Color32::GRAY)
            }
        }
    }

    fn has_body(&mut self, _node: &NodeId) -> bool {
        true
    }

    /// The thumbnail, between the input and output pins.
    fn show_body(
        &mut self,
        node: SnarlId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeId>,
    ) {
        let Some(id) = snarl.get_node(node).copied() else {
            return;
        };
        let fb = self.feedback.node(id);
        match fb.and_then(|f| f.thumb.as_ref()) {
            Some(tex) => {
                let size = tex.size_vec2();
                let scale = THUMB_ON_NODE / size.x.max(size.y).max(1.0);
                let r =
                    ui.add(egui::Image::new((tex.id(), size * scale)).sense(egui::Sense::click()));
                if r.double_clicked() {
                    self.out.view = Some(id);
                }
            }
            None => {
                let (rect, _) =
                    ui.allocate_exact_size(Vec2::splat(THUMB_ON_NODE), egui::Sense::hover());
                ui.painter().rect_filled(rect, 2.0, Color32::from_gray(30));
                let mesh = fb.and_then(|f| f.value.as_ref()).and_then(|v| v.mesh());
                let text = match (mesh, fb.and_then(|f| f.error.as_ref())) {
                    (Some(m), _) => format!("mesh\n{} tris", m.triangle_count()),
                    (None, Some(_)) => "error".to_string(),
                    (None, None) => "…".to_string(),
                };
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    text,
                    egui::FontId::proportional(11.0),
                    Color32::GRAY,
                );
            }
        }
    }

    fn has_footer(&mut self, _node: &NodeId) -> bool {
        true
    }

    /// Time, bytes, progress and errors.
    fn show_footer(
        &mut self,
        node: SnarlId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeId>,
    ) {
        let Some(id) = snarl.get_node(node).copied() else {
            return;
        };
        let fb = self.feedback.node(id);
        ui.vertical(|ui| {
            if let Some((done, total)) = fb.and_then(|f| f.progress) {
                let frac = if total > 0 {
                    done as f32 / total as f32
                } else {
                    0.0
                };
                ui.add(
                    egui::ProgressBar::new(frac)
                        .desired_width(96.0)
                        .show_percentage(),
                );
            }
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = 4.0;
                if let Some(s) = fb.and_then(|f| f.seconds) {
                    ui.colored_label(time_colour(s), format_seconds(s));
                }
                match self.feedback.sizes.as_ref().map(|m| m.nodes.get(&id)) {
                    Some(Some(b)) => {
                        ui.colored_label(
                            bytes_colour(b.packed),
                            format!("{} B / {} B", b.raw, b.packed),
                        )
                        .on_hover_text("bytecode bytes: raw / LZMA-packed");
                    }
                    Some(None) => {
                        ui.weak("not in output")
                            .on_hover_text("no output depends on this node: no bytes");
                    }
                    None => {}
                }
            });
            if let Some(e) = fb.and_then(|f| f.error.as_ref()) {
                ui.colored_label(Color32::from_rgb(235, 110, 90), e);
            }
        });
    }

    fn final_node_rect(
        &mut self,
        node: SnarlId,
        rect: Rect,
        _ui: &mut Ui,
        snarl: &mut Snarl<NodeId>,
    ) {
        if let Some(id) = snarl.get_node(node) {
            self.node_rects.insert(*id, rect);
        }
        self.drawn.push(node);
    }

    fn connect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<NodeId>) {
        let (Some(f), Some(t)) = (
            snarl.get_node(from.id.node).copied(),
            snarl.get_node(to.id.node).copied(),
        ) else {
            return;
        };
        // Typed pins: only a matching kind connects.
        let want = self.input_kind(t, to.id.input);
        if want.is_none() || want != output_kind(self.graph, f) || f == t {
            return;
        }
        self.out.edits.push(Edit::Connect {
            from: f,
            to: t,
            input: to.id.input as u8,
        });
    }

    fn disconnect(&mut self, _from: &OutPin, to: &InPin, snarl: &mut Snarl<NodeId>) {
        if let Some(t) = snarl.get_node(to.id.node).copied() {
            self.out.edits.push(Edit::Disconnect {
                to: t,
                input: to.id.input as u8,
            });
        }
    }

    fn drop_inputs(&mut self, pin: &InPin, snarl: &mut Snarl<NodeId>) {
        if let Some(t) = snarl.get_node(pin.id.node).copied() {
            self.out.edits.push(Edit::Disconnect {
                to: t,
                input: pin.id.input as u8,
            });
        }
    }

    fn drop_outputs(&mut self, pin: &OutPin, snarl: &mut Snarl<NodeId>) {
        let Some(f) = snarl.get_node(pin.id.node).copied() else {
            return;
        };
        let edits: Vec<Edit> = self
            .graph
            .consumers(f)
            .map(|l| Edit::Disconnect {
                to: l.to,
                input: l.input,
            })
            .collect();
        if !edits.is_empty() {
            self.out.edits.push(Edit::Batch(edits));
        }
    }

    fn has_graph_menu(&mut self, _pos: Pos2, _snarl: &mut Snarl<NodeId>) -> bool {
        true
    }

    fn show_graph_menu(&mut self, pos: Pos2, ui: &mut Ui, snarl: &mut Snarl<NodeId>) {
        ui.label("Add node");
        if self.menu.filter != Filter::All {
            *self.menu = AddMenu::new(Filter::All);
        }
        if let Some(op) = self.menu.ui(ui) {
            self.add_connected(op, pos, None, snarl);
            *self.menu = AddMenu::new(Filter::All);
            ui.close();
        }
    }

    fn has_dropped_wire_menu(&mut self, _src: AnyPins<'_>, _snarl: &mut Snarl<NodeId>) -> bool {
        true
    }

    fn show_dropped_wire_menu(
        &mut self,
        pos: Pos2,
        ui: &mut Ui,
        src: AnyPins<'_>,
        snarl: &mut Snarl<NodeId>,
    ) {
        let filter = match &src {
            AnyPins::Out(outs) => outs
                .first()
                .and_then(|o| snarl.get_node(o.node))
                .and_then(|n| output_kind(self.graph, *n))
                .map_or(Filter::All, Filter::Consuming),
            AnyPins::In(ins) => ins
                .first()
                .and_then(|i| snarl.get_node(i.node).map(|n| (*n, i.input)))
                .and_then(|(n, i)| self.input_kind(n, i))
                .map_or(Filter::All, Filter::Producing),
        };
        if self.menu.filter != filter {
            *self.menu = AddMenu::new(filter);
        }
        ui.label("Add a compatible node");
        if let Some(op) = self.menu.ui(ui) {
            self.add_connected(op, pos, Some(&src), snarl);
            *self.menu = AddMenu::new(Filter::All);
            ui.close();
        }
    }

    fn has_node_menu(&mut self, _node: &NodeId) -> bool {
        true
    }

    fn show_node_menu(
        &mut self,
        node: SnarlId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeId>,
    ) {
        let Some(id) = snarl.get_node(node).copied() else {
            return;
        };
        if ui.button("View").clicked() {
            self.out.view = Some(id);
            ui.close();
        }
        if ui.button("Duplicate").clicked() {
            self.out.duplicate.push(id);
            ui.close();
        }
        if ui.button("Delete").clicked() {
            self.out.delete.push(id);
            ui.close();
        }
    }

    fn current_transform(&mut self, to_global: &mut TSTransform, _snarl: &mut Snarl<NodeId>) {
        if let Some(view) = self.frame_to.take()
            && self.screen.is_positive()
        {
            let scale = (self.screen.width() / view.width())
                .min(self.screen.height() / view.height())
                .clamp(0.2, 1.0);
            let translation = self.screen.center().to_vec2() - view.center().to_vec2() * scale;
            *to_global = TSTransform::new(translation, scale);
        }
        self.to_global = *to_global;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // reason: tests

    use super::*;

    /// Nodes of one batch (a file, a paste) draw in graph id order, whatever order snarl's
    /// randomly seeded hash set gave them: the lower id first, so below.
    #[test]
    fn nodes_that_arrive_together_draw_in_id_order() {
        let mut graph = Graph::new();
        // Twelve nodes stacked on top of each other, linked in a chain: 12! orders, one right.
        let mut previous = None;
        for i in 0..12 {
            let id = graph.add(
                Node::new(if i == 0 { "perlin" } else { "invert" })
                    .at((i % 3) as f32 * 20.0, (i % 4) as f32 * 15.0),
            );
            if let Some(p) = previous {
                graph.connect(p, id, 0);
            }
            previous = Some(id);
        }
        let feedback = Feedback::default();
        let mut canvas = Canvas::default();
        let mut harness = egui_kittest::Harness::builder()
            .with_size(vec2(800.0, 600.0))
            .build_ui(move |ui| {
                canvas.sync(&graph, 1);
                canvas.show(ui, &graph, &feedback);
                let order: Vec<NodeId> = canvas
                    .drawn
                    .iter()
                    .filter_map(|s| canvas.snarl.get_node(*s).copied())
                    .collect();
                let wires: BTreeSet<(NodeId, NodeId)> = canvas
                    .snarl
                    .wires()
                    .filter_map(|(o, i)| {
                        Some((
                            *canvas.snarl.get_node(o.node)?,
                            *canvas.snarl.get_node(i.node)?,
                        ))
                    })
                    .collect();
                ui.ctx()
                    .data_mut(|d| d.insert_temp(Id::new("order"), (order, wires)));
            });
        for _ in 0..4 {
            harness.step();
        }
        let (order, wires): (Vec<NodeId>, BTreeSet<(NodeId, NodeId)>) =
            harness.ctx.data(|d| d.get_temp(Id::new("order"))).unwrap();
        let ids: Vec<NodeId> = (1..=12).map(NodeId).collect();
        assert_eq!(order, ids, "drawn in id order");
        let chain: BTreeSet<(NodeId, NodeId)> =
            (1..12).map(|i| (NodeId(i), NodeId(i + 1))).collect();
        assert_eq!(wires, chain, "wires follow their nodes");
    }
}
