//! The inspector: one widget per parameter *kind* (the registry's [`Widget`]), never one per
//! operator. Every change is quantised by the parameter's codec before it is stored
//! ([`quantised`]), so the value shown is the value the bytecode holds; drags carry the current
//! gesture id so a whole drag is one undo step.

use egui::{Color32, Ui};
use grotto_graph::{
    Edit, Graph, Node, NodeId, Output, ParamInfo, ParamValue, Size, Stop, Widget, quantised,
    registry,
};

/// An edit and whether it belongs to the current gesture (coalesced) or is a step of its own.
pub type InspectorEdit = (Edit, bool);

/// The inspector for one node.
pub fn node_ui(ui: &mut Ui, graph: &Graph, id: NodeId, dice: &mut u64) -> Vec<InspectorEdit> {
    let mut edits = Vec::new();
    let Some(node) = graph.nodes.get(&id) else {
        return edits;
    };
    let Some(info) = registry().get(&node.op) else {
        ui.label(format!("Unknown operator \"{}\" (kept as it is)", node.op));
        return edits;
    };
    ui.heading(info.label);
    ui.weak(info.doc);
    ui.horizontal(|ui| {
        ui.label("Name");
        let mut name = node.name.clone().unwrap_or_default();
        let r = ui.add(
            egui::TextEdit::singleline(&mut name)
                .desired_width(140.0)
                .id_salt(("name", id.0)),
        );
        if r.changed() {
            let name = (!name.is_empty()).then_some(name);
            edits.push((Edit::Rename { node: id, name }, true));
        }
    });
    output_ui(ui, graph, id, node, &mut edits);
    if info.sized {
        size_ui(ui, graph, id, node, &mut edits);
    }
    ui.separator();
    egui::Grid::new(("params", id.0))
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            for p in &info.params {
                ui.label(p.label).on_hover_text(p.name);
                let current = node
                    .params
                    .get(p.name)
                    .cloned()
                    .unwrap_or_else(|| p.default.clone());
                ui.push_id(p.name, |ui| {
                    if let Some(v) = param_ui(ui, p, &current, dice) {
                        let v = quantised(p.def, &v).unwrap_or(v);
                        if v != current {
                            edits.push((
                                Edit::SetParam {
                                    node: id,
                                    param: p.name.to_string(),
                                    value: Some(v),
                                },
                                true,
                            ));
                        }
                    }
                });
                let is_set = node.params.contains_key(p.name);
                if ui
                    .add_enabled(is_set, egui::Button::new("⟲").small())
                    .on_hover_text("Reset to default")
                    .clicked()
                {
                    edits.push((
                        Edit::SetParam {
                            node: id,
                            param: p.name.to_string(),
                            value: None,
                        },
                        false,
                    ));
                }
                ui.end_row();
            }
        });
    edits
}

fn output_ui(ui: &mut Ui, graph: &Graph, id: NodeId, node: &Node, edits: &mut Vec<InspectorEdit>) {
    ui.horizontal(|ui| {
        let index = graph.outputs.iter().position(|o| o.node == id);
        match index {
            Some(i) => {
                ui.label(format!("Output \"{}\"", graph.outputs[i].name));
                if ui.button("Remove output").clicked() {
                    edits.push((Edit::RemoveOutput { index: i }, false));
                }
            }
            None => {
                if ui
                    .button("Make output")
                    .on_hover_text("Export this node and count its bytes")
                    .clicked()
                {
                    let base = node.name.clone().unwrap_or_else(|| node.op.clone());
                    let mut name = base.clone();
                    let mut n = 2;
                    while graph.outputs.iter().any(|o| o.name == name) {
                        name = format!("{base}{n}");
                        n += 1;
                    }
                    edits.push((
                        Edit::AddOutput {
                            index: graph.outputs.len(),
                            output: Output { name, node: id },
                        },
                        false,
                    ));
                }
            }
        }
    });
}

fn size_ui(ui: &mut Ui, graph: &Graph, id: NodeId, node: &Node, edits: &mut Vec<InspectorEdit>) {
    ui.horizontal(|ui| {
        let mut own = node.size.is_some();
        if ui.checkbox(&mut own, "Own size").changed() {
            let size = own.then_some(graph.size);
            edits.push((Edit::SetNodeSize { node: id, size }, false));
        }
        let mut size = node.size.unwrap_or(graph.size);
        let mut changed = false;
        ui.add_enabled_ui(own, |ui| {
            changed = axes_ui(ui, &mut size);
        });
        if changed {
            edits.push((
                Edit::SetNodeSize {
                    node: id,
                    size: Some(size),
                },
                true,
            ));
        }
    });
}

/// Powers of two per axis; returns whether anything changed.
pub fn axes_ui(ui: &mut Ui, size: &mut Size) -> bool {
    let mut changed = false;
    for a in 0..usize::from(size.dims.clamp(1, 3)) {
        let mut log2 = size.size[a].max(1).ilog2();
        let r = ui.add(
            egui::DragValue::new(&mut log2)
                .range(0..=12)
                .custom_formatter(|v, _| format!("{}", 1u32 << (v as u32).min(12))),
        );
        if r.changed() {
            size.size[a] = 1 << log2.min(12);
            changed = true;
        }
    }
    changed
}

/// The graph-wide settings shown when no node is selected.
pub fn graph_ui(ui: &mut Ui, graph: &Graph) -> Vec<InspectorEdit> {
    let mut edits = Vec::new();
    ui.heading("Graph");
    if !graph.description.is_empty() {
        ui.weak(&graph.description);
    }
    ui.horizontal(|ui| {
        ui.label("Size");
        let mut size = graph.size;
        if axes_ui(ui, &mut size) {
            edits.push((Edit::SetGraphSize { size }, true));
        }
    });
    ui.label(format!(
        "{} nodes, {} links",
        graph.nodes.len(),
        graph.links.len()
    ));
    ui.separator();
    ui.label("Outputs");
    for (i, o) in graph.outputs.iter().enumerate() {
        ui.horizontal(|ui| {
            ui.label(format!("{} ← {}", o.name, o.node));
            if ui
                .small_button("✖")
                .on_hover_text("Remove output")
                .clicked()
            {
                edits.push((Edit::RemoveOutput { index: i }, false));
            }
        });
    }
    if graph.outputs.is_empty() {
        ui.weak("None: select a node and press \"Make output\".");
    }
    edits
}

/// One parameter's widget; returns the new value when it changed.
fn param_ui(
    ui: &mut Ui,
    p: &ParamInfo,
    current: &ParamValue,
    dice: &mut u64,
) -> Option<ParamValue> {
    match (p.widget, current) {
        (Widget::Slider, ParamValue::Num(v)) => {
            let mut x = *v;
            let mut slider = egui::Slider::new(&mut x, p.min..=p.max).max_decimals(5);
            if let Some(step) = p.step {
                slider = slider.step_by(f64::from(step));
            }
            ui.add(slider).changed().then_some(ParamValue::Num(x))
        }
        (Widget::Int, ParamValue::Num(v)) => {
            let mut x = v.round() as i64;
            let (lo, hi) = (p.min as i64, p.max as i64);
            let r = if hi - lo <= 256 {
                ui.add(egui::Slider::new(&mut x, lo..=hi))
            } else {
                ui.add(egui::DragValue::new(&mut x).range(lo..=hi))
            };
            r.changed().then_some(ParamValue::Num(x as f32))
        }
        (Widget::Seed, ParamValue::Num(v)) => {
            let mut x = v.round() as i64;
            let (lo, hi) = (p.min as i64, p.max as i64);
            let mut changed = false;
            ui.horizontal(|ui| {
                changed |= ui
                    .add(egui::DragValue::new(&mut x).range(lo..=hi))
                    .changed();
                if ui
                    .button("🎲")
                    .on_hover_text("A fresh random seed")
                    .clicked()
                {
                    let span = (hi - lo + 1).max(1) as u64;
                    x = lo + (next_random(dice) % span) as i64;
                    changed = true;
                }
            });
            changed.then_some(ParamValue::Num(x as f32))
        }
        (Widget::Choice(labels), ParamValue::Num(v)) => {
            let mut i = v.round().max(0.0) as usize;
            let text = labels.get(i).copied().unwrap_or("?");
            let mut changed = false;
            egui::ComboBox::from_id_salt("choice")
                .selected_text(text)
                .show_ui(ui, |ui| {
                    for (k, l) in labels.iter().enumerate() {
                        changed |= ui.selectable_value(&mut i, k, *l).changed();
                    }
                });
            changed.then_some(ParamValue::Num(i as f32))
        }
        (Widget::Colour, ParamValue::Rgba(c)) => {
            let mut c = *c;
            ui.color_edit_button_rgba_unmultiplied(&mut c)
                .changed()
                .then_some(ParamValue::Rgba(c))
        }
        (Widget::Gradient, ParamValue::Stops(stops)) => {
            gradient_ui(ui, stops).map(ParamValue::Stops)
        }
        (
            Widget::Kernel,
            ParamValue::Kernel {
                dims,
                taps,
                weights,
            },
        ) => {
            let mut w = weights.clone();
            let mut changed = false;
            let row = usize::from(*taps).max(1);
            egui::Grid::new("kernel").show(ui, |ui| {
                for (i, x) in w.iter_mut().enumerate() {
                    changed |= ui.add(egui::DragValue::new(x).speed(0.01)).changed();
                    if (i + 1) % row == 0 {
                        ui.end_row();
                    }
                }
            });
            changed.then_some(ParamValue::Kernel {
                dims: *dims,
                taps: *taps,
                weights: w,
            })
        }
        (Widget::Time, ParamValue::Num(v)) => {
            let mut x = *v;
            ui.add(
                egui::DragValue::new(&mut x)
                    .range(p.min..=p.max)
                    .speed(0.05)
                    .fixed_decimals(2)
                    .suffix(" s"),
            )
            .changed()
            .then_some(ParamValue::Num((x * 100.0).round() / 100.0))
        }
        (Widget::Text, ParamValue::Text(t)) => text_ui(ui, t).map(ParamValue::Text),
        (Widget::Keys, ParamValue::Keys(keys)) => keys_ui(ui, keys).map(ParamValue::Keys),
        (_, other) => {
            ui.weak(format!("{}", other.to_json()))
                .on_hover_text("A value this build cannot edit, kept as it is");
            None
        }
    }
}

/// A caption's text: one line, upper-cased as the font draws it; characters the font lacks are
/// kept out, with a note saying which.
fn text_ui(ui: &mut Ui, text: &str) -> Option<String> {
    let mut t = text.to_string();
    let changed = ui
        .add(egui::TextEdit::singleline(&mut t).desired_width(180.0))
        .changed();
    if !changed {
        return None;
    }
    let (kept, dropped): (String, String) = t
        .chars()
        .map(|c| c.to_uppercase().next().unwrap_or(c))
        .partition(|c| grotto_runtime::scene::font::index_of(*c).is_some());
    if !dropped.is_empty() {
        ui.weak(format!("The font has no {dropped:?}"));
    }
    (!kept.is_empty() && kept != text).then_some(kept)
}

/// Camera keys: one collapsible row per key (time, position, view, up, field of view), add and
/// remove buttons. Keys stay in time order (the encoder sorts them as well).
fn keys_ui(
    ui: &mut Ui,
    keys: &[grotto_graph::value::Key],
) -> Option<Vec<grotto_graph::value::Key>> {
    let mut k = keys.to_vec();
    let mut changed = false;
    let mut remove = None;
    let vec3 = |ui: &mut Ui, v: &mut [f32; 3], changed: &mut bool| {
        ui.horizontal(|ui| {
            for x in v.iter_mut() {
                *changed |= ui.add(egui::DragValue::new(x).speed(0.01)).changed();
            }
        });
    };
    for (i, key) in k.iter_mut().enumerate() {
        egui::CollapsingHeader::new(format!("Key {} at {:.2} s", i + 1, key.time))
            .id_salt(("key", i))
            .show(ui, |ui| {
                egui::Grid::new(("key grid", i)).show(ui, |ui| {
                    ui.label("Time");
                    changed |= ui
                        .add(
                            egui::DragValue::new(&mut key.time)
                                .range(0.0..=3600.0)
                                .speed(0.05)
                                .fixed_decimals(2)
                                .suffix(" s"),
                        )
                        .changed();
                    ui.end_row();
                    ui.label("Position");
                    vec3(ui, &mut key.position, &mut changed);
                    ui.end_row();
                    ui.label("View");
                    vec3(ui, &mut key.view, &mut changed);
                    ui.end_row();
                    ui.label("Up");
                    vec3(ui, &mut key.up, &mut changed);
                    ui.end_row();
                    ui.label("Field of view");
                    changed |= ui
                        .add(egui::Slider::new(&mut key.fov, 1.0..=170.0).suffix("°"))
                        .changed();
                    ui.end_row();
                });
                if k_len_ok(keys.len()) && ui.small_button("Remove key").clicked() {
                    remove = Some(i);
                }
            });
    }
    if let Some(i) = remove {
        k.remove(i);
        changed = true;
    }
    if ui
        .small_button("Add key")
        .on_hover_text("A key one second after the last")
        .clicked()
        && let Some(last) = k.last().copied()
    {
        k.push(grotto_graph::value::Key {
            time: last.time + 1.0,
            ..last
        });
        changed = true;
    }
    k.sort_by(|a, b| a.time.total_cmp(&b.time));
    changed.then_some(k)
}

/// A path keeps at least one key.
fn k_len_ok(len: usize) -> bool {
    len > 1
}

/// The gradient editor: a preview bar with a handle per stop (drag a handle to move its stop,
/// double-click the bar to add one there), then one row per stop (position, colour, delete) and
/// an add button that splits the widest gap. Positions move in the codec's steps of 1/255.
fn gradient_ui(ui: &mut Ui, stops: &[Stop]) -> Option<Vec<Stop>> {
    let mut s = stops.to_vec();
    let mut changed = false;
    ui.vertical(|ui| {
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(180.0, 24.0), egui::Sense::click_and_drag());
        response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::WidgetType::Other, true, "Gradient stops")
        });
        let bar = egui::Rect::from_min_size(rect.min, egui::vec2(rect.width(), 14.0));
        let at_x =
            |x: f32| (((x - bar.left()) / bar.width()).clamp(0.0, 1.0) * 255.0).round() / 255.0;
        let drag_id = response.id.with("stop");
        // The stop nearest to where the button went down (the drag starts a few points later).
        if response.drag_started()
            && let Some(p) = ui.input(|i| i.pointer.press_origin())
        {
            let nearest = s
                .iter()
                .enumerate()
                .map(|(i, st)| (i, (bar.left() + st.at * bar.width() - p.x).abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, d)| *d <= 8.0)
                .map(|(i, _)| i);
            ui.data_mut(|d| d.insert_temp(drag_id, nearest));
        }
        if response.dragged()
            && let Some(Some(i)) = ui.data(|d| d.get_temp::<Option<usize>>(drag_id))
            && let Some(p) = response.interact_pointer_pos()
            && let Some(stop) = s.get_mut(i)
        {
            let at = at_x(p.x);
            if stop.at != at {
                stop.at = at;
                changed = true;
            }
        }
        if response.double_clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            let at = at_x(p.x);
            s.push(Stop {
                at,
                color: sample_gradient(&s, at),
            });
            changed = true;
        }
        let n = 48;
        for i in 0..n {
            let t0 = i as f32 / n as f32;
            let c = sample_gradient(&s, t0 + 0.5 / n as f32);
            let x0 = bar.left() + bar.width() * t0;
            let x1 = bar.left() + bar.width() * (i + 1) as f32 / n as f32;
            ui.painter().rect_filled(
                egui::Rect::from_x_y_ranges(x0..=x1, bar.y_range()),
                0.0,
                Color32::from_rgba_unmultiplied(
                    (c[0] * 255.0) as u8,
                    (c[1] * 255.0) as u8,
                    (c[2] * 255.0) as u8,
                    255,
                ),
            );
        }
        let outline = ui.visuals().widgets.active.fg_stroke;
        for st in &s {
            let x = bar.left() + st.at * bar.width();
            let top = bar.bottom();
            let fill = Color32::from_rgba_unmultiplied(
                (st.color[0] * 255.0) as u8,
                (st.color[1] * 255.0) as u8,
                (st.color[2] * 255.0) as u8,
                255,
            );
            ui.painter().add(egui::Shape::convex_polygon(
                vec![
                    egui::pos2(x, top),
                    egui::pos2(x + 5.0, top + 9.0),
                    egui::pos2(x - 5.0, top + 9.0),
                ],
                fill,
                outline,
            ));
        }
        response.on_hover_text("Drag a handle to move its stop; double-click to add one");
        let mut remove = None;
        for (i, stop) in s.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                ui.push_id(i, |ui| {
                    changed |= ui
                        .add(egui::Slider::new(&mut stop.at, 0.0..=1.0).step_by(1.0 / 255.0))
                        .changed();
                    changed |= ui
                        .color_edit_button_rgba_unmultiplied(&mut stop.color)
                        .changed();
                    if ui.small_button("✖").on_hover_text("Delete stop").clicked() {
                        remove = Some(i);
                    }
                });
            });
        }
        if let Some(i) = remove
            && s.len() > 1
        {
            s.remove(i);
            changed = true;
        }
        if ui.small_button("+ stop").clicked() {
            let mut sorted = s.clone();
            sorted.sort_by(|a, b| a.at.total_cmp(&b.at));
            let mut best = (0.0f32, 0.0f32, 1.0f32);
            let mut edges = vec![0.0];
            edges.extend(sorted.iter().map(|s| s.at));
            edges.push(1.0);
            for w in edges.windows(2) {
                if w[1] - w[0] > best.0 {
                    best = (w[1] - w[0], w[0], w[1]);
                }
            }
            let at = (best.1 + best.2) / 2.0;
            s.push(Stop {
                at,
                color: sample_gradient(&s, at),
            });
            changed = true;
        }
    });
    changed.then_some(s)
}

/// Piecewise-linear colour at `t` (stops sorted on the fly; the runtime sorts the same way).
pub fn sample_gradient(stops: &[Stop], t: f32) -> [f32; 4] {
    let mut s = stops.to_vec();
    s.sort_by(|a, b| a.at.total_cmp(&b.at));
    let (Some(first), Some(last)) = (s.first(), s.last()) else {
        return [0.0, 0.0, 0.0, 1.0];
    };
    if t <= first.at {
        return first.color;
    }
    if t >= last.at {
        return last.color;
    }
    for w in s.windows(2) {
        if t >= w[0].at && t <= w[1].at {
            let f = if w[1].at > w[0].at {
                (t - w[0].at) / (w[1].at - w[0].at)
            } else {
                0.0
            };
            let mut c = [0.0; 4];
            for (k, v) in c.iter_mut().enumerate() {
                *v = w[0].color[k] + (w[1].color[k] - w[0].color[k]) * f;
            }
            return c;
        }
    }
    last.color
}

/// xorshift64*: the die button's randomness (seeded from the clock at start-up).
pub fn next_random(state: &mut u64) -> u64 {
    let mut x = (*state).max(1);
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *state = x;
    x.wrapping_mul(0x2545_f491_4f6c_dd1d)
}
