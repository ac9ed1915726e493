//! The editor's chrome around the canvas and the viewers: the menu bar, the status bar with the
//! byte budget, keyboard shortcuts, the quit request, and the path and question dialogs.

use egui::{Color32, Key, Modifiers, Ui};

use super::{EditorApp, Pending, default_path};
use crate::add_menu::{AddMenu, Filter};
use crate::clipboard;
use crate::document::Document;
use crate::export::ExportKind;
use crate::feedback::BUDGET_BYTES;
use crate::files::{PathDialog, Purpose};

impl EditorApp {
    pub(super) fn close_request(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && !self.allow_close {
            if self.doc.is_dirty() {
                ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
                self.pending = Some(Pending::Quit);
            } else {
                self.autosave.clear();
            }
        }
    }

    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
        let typing = ctx.egui_wants_keyboard_input();
        let cmd = Modifiers::COMMAND;
        let cmd_shift = Modifiers::COMMAND | Modifiers::SHIFT;
        let (redo, undo, save, save_as, open, new, dup) = ctx.input_mut(|i| {
            (
                i.consume_key(cmd_shift, Key::Z) || i.consume_key(cmd, Key::Y),
                i.consume_key(cmd, Key::Z),
                i.consume_key(cmd, Key::S),
                i.consume_key(cmd_shift, Key::S),
                i.consume_key(cmd, Key::O),
                i.consume_key(cmd, Key::N),
                i.consume_key(cmd, Key::D),
            )
        });
        // Text fields keep their own undo and clipboard.
        if !typing {
            if redo {
                self.redo();
            } else if undo {
                self.undo();
            }
        }
        if save_as {
            self.dialog = Some(PathDialog::new(Purpose::SaveAs, self.suggested_path()));
        } else if save {
            self.save();
        }
        if open {
            self.dialog = Some(PathDialog::new(Purpose::Open, self.suggested_path()));
        }
        if new {
            self.request(Pending::New, ctx);
        }
        if typing || self.dialog.is_some() || self.add_popup.is_some() {
            return;
        }
        if dup {
            let sel = self.selection.clone();
            self.duplicate(&sel);
        }
        let (delete, frame, add) = ctx.input_mut(|i| {
            (
                i.consume_key(Modifiers::NONE, Key::Delete)
                    || i.consume_key(Modifiers::NONE, Key::Backspace),
                i.consume_key(Modifiers::NONE, Key::F),
                i.consume_key(Modifiers::NONE, Key::Space)
                    || i.consume_key(Modifiers::NONE, Key::Tab),
            )
        });
        if delete {
            let sel = self.selection.clone();
            self.delete(&sel);
        }
        if frame {
            self.canvas.frame_all();
        }
        if add {
            let pos = ctx
                .input(|i| i.pointer.latest_pos())
                .filter(|p| self.canvas.rect.contains(*p))
                .unwrap_or_else(|| self.canvas.rect.center());
            self.add_popup = Some((AddMenu::new(Filter::All), pos));
        }
        // Copy, cut and paste arrive as events (the platform's clipboard).
        let events = ctx.input(|i| i.events.clone());
        for e in events {
            match e {
                egui::Event::Copy | egui::Event::Cut => {
                    if self.selection.is_empty() {
                        continue;
                    }
                    let text = clipboard::copy_text(&self.doc.graph, &self.selection);
                    ctx.copy_text(text);
                    if e == egui::Event::Cut {
                        let sel = self.selection.clone();
                        self.delete(&sel);
                    }
                }
                egui::Event::Paste(text) => self.paste(&text),
                _ => {}
            }
        }
    }

    pub(super) fn suggested_path(&self) -> String {
        self.doc.path.as_ref().map_or_else(
            || default_path("untitled.json"),
            |p| p.display().to_string(),
        )
    }

    pub(super) fn menu_bar(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("New").clicked() {
                    self.request(Pending::New, &ctx);
                }
                if ui.button("Open…").clicked() {
                    self.dialog = Some(PathDialog::new(Purpose::Open, self.suggested_path()));
                }
                ui.menu_button("Open recent", |ui| {
                    if self.recent.is_empty() {
                        ui.weak("No recent files");
                    }
                    for p in self.recent.clone() {
                        if ui.button(p.display().to_string()).clicked() {
                            self.request(Pending::Open(p), &ctx);
                        }
                    }
                });
                if ui.button("Save").clicked() {
                    self.save();
                }
                if ui.button("Save As…").clicked() {
                    self.dialog = Some(PathDialog::new(Purpose::SaveAs, self.suggested_path()));
                }
                ui.separator();
                if ui
                    .button("Play in the player")
                    .on_hover_text(
                        "Saves, then starts grotto-player --watch on the project: each save reloads it",
                    )
                    .clicked()
                {
                    self.play_in_player();
                    ui.close();
                }
                ui.separator();
                if ui.button("Quit").clicked() {
                    self.request(Pending::Quit, &ctx);
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add_enabled(self.doc.history.can_undo(), egui::Button::new("Undo"))
                    .clicked()
                {
                    self.undo();
                }
                if ui
                    .add_enabled(self.doc.history.can_redo(), egui::Button::new("Redo"))
                    .clicked()
                {
                    self.redo();
                }
                ui.separator();
                let has_sel = !self.selection.is_empty();
                if ui
                    .add_enabled(has_sel, egui::Button::new("Duplicate"))
                    .clicked()
                {
                    let sel = self.selection.clone();
                    self.duplicate(&sel);
                }
                if ui
                    .add_enabled(has_sel, egui::Button::new("Delete"))
                    .clicked()
                {
                    let sel = self.selection.clone();
                    self.delete(&sel);
                }
                if ui
                    .add_enabled(has_sel, egui::Button::new("Copy as text"))
                    .clicked()
                {
                    ctx.copy_text(clipboard::copy_text(&self.doc.graph, &self.selection));
                }
                if ui.button("Add node…").clicked() {
                    self.add_popup = Some((AddMenu::new(Filter::All), self.canvas.rect.center()));
                }
                if ui.button("Frame all").clicked() {
                    self.canvas.frame_all();
                }
            });
            ui.menu_button("Export", |ui| {
                for kind in ExportKind::ALL {
                    let enabled = !kind.needs_node() || self.viewed.is_some();
                    if ui
                        .add_enabled(enabled, egui::Button::new(kind.label()))
                        .clicked()
                    {
                        let stem = self
                            .doc
                            .path
                            .as_ref()
                            .and_then(|p| p.file_stem())
                            .map_or_else(
                                || "untitled".to_string(),
                                |s| s.to_string_lossy().into_owned(),
                            );
                        let name = format!("{stem}.{}", kind.extension());
                        self.dialog =
                            Some(PathDialog::new(Purpose::Export(kind), default_path(&name)));
                    }
                }
            });
            ui.menu_button("Help", |ui| {
                ui.label("Space / Tab: add node · Delete: delete · F: frame all");
                ui.label("Ctrl+C / Ctrl+V: copy / paste as text · Ctrl+D: duplicate");
                ui.label("Ctrl+Z / Ctrl+Shift+Z: undo / redo · Ctrl+S: save");
                ui.label("Shift+drag: box select · drag from a pin into space: compatible nodes");
            });
        });
    }

    pub(super) fn status_bar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if let Some(s) = &self.status {
                let colour = if s.error {
                    Color32::from_rgb(235, 110, 90)
                } else {
                    ui.visuals().text_color()
                };
                ui.colored_label(colour, &s.text);
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if self.worker.busy() || self.exporting.is_some() {
                    ui.spinner();
                }
                match (&self.feedback.sizes, &self.feedback.sizes_error) {
                    (Some(s), _) => {
                        let share = f64::from(s.total_packed) / f64::from(BUDGET_BYTES);
                        let colour = if share < 0.5 {
                            Color32::from_rgb(110, 200, 110)
                        } else if share < 0.9 {
                            Color32::from_rgb(220, 200, 90)
                        } else {
                            Color32::from_rgb(235, 110, 90)
                        };
                        ui.colored_label(
                            colour,
                            format!(
                                "Outputs: {} B raw · {} B packed of {} KB ({:.2} %)",
                                s.total_raw,
                                s.total_packed,
                                BUDGET_BYTES / 1024,
                                share * 100.0
                            ),
                        )
                        .on_hover_text("Bytecode of the graph's outputs, raw and LZMA-packed, against a 64 KB intro");
                    }
                    (None, Some(e)) => {
                        ui.colored_label(Color32::from_rgb(235, 110, 90), format!("Graph: {e}"));
                    }
                    (None, None) => {}
                }
                ui.weak(format!("{} nodes", self.doc.graph.nodes.len()));
            });
        });
    }

    pub(super) fn dialogs(&mut self, ctx: &egui::Context) {
        if let Some(dialog) = &mut self.dialog
            && let Some(result) = dialog.ui(ctx)
        {
            let purpose = dialog.purpose;
            self.dialog = None;
            if let Some(path) = result {
                match purpose {
                    Purpose::Open => self.request(Pending::Open(path), ctx),
                    Purpose::SaveAs => {
                        // Saved on the way to New, Open or Quit: go on with it.
                        if self.save_as(path)
                            && let Some(what) = self.pending.take()
                        {
                            self.perform(what, ctx);
                        }
                    }
                    Purpose::Export(kind) => self.export(kind, &path),
                }
            }
        }
        if let Some(path) = self.recovery_offer.clone() {
            let modal = egui::Modal::new(egui::Id::new("recover")).show(ctx, |ui| {
                ui.heading("Recover unsaved work?");
                ui.label(format!(
                    "The last session ended with unsaved changes, autosaved to {}.",
                    path.display()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Recover").clicked() {
                        match Document::open(&path) {
                            Ok(mut doc) => {
                                doc.path = None;
                                doc.mark_dirty();
                                self.replace_document(doc);
                                self.set_status(
                                    "recovered the autosave; save it to keep it",
                                    false,
                                );
                            }
                            Err(e) => self.set_status(format!("could not recover: {e}"), true),
                        }
                        self.recovery_offer = None;
                    }
                    if ui.button("Discard").clicked() {
                        self.autosave.clear();
                        self.recovery_offer = None;
                    }
                });
            });
            let _ = modal;
        }
        if let Some(what) = self.pending.clone()
            && self.dialog.is_none()
        {
            let mut answer = None;
            egui::Modal::new(egui::Id::new("unsaved")).show(ctx, |ui| {
                ui.heading("Unsaved changes");
                ui.label(format!("{} has unsaved changes.", self.doc.title()));
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        answer = Some(0);
                    }
                    if ui.button("Discard").clicked() {
                        answer = Some(1);
                    }
                    if ui.button("Cancel").clicked() {
                        answer = Some(2);
                    }
                });
            });
            match answer {
                // Without a file yet, save() opens Save As, which performs `what` after saving.
                Some(0) if self.save() => {
                    self.pending = None;
                    self.perform(what, ctx);
                }
                // Save As is open (or saving failed, said in the status bar): keep asking.
                Some(0) => {}
                Some(1) => {
                    self.pending = None;
                    self.autosave.clear();
                    self.perform(what, ctx);
                }
                Some(_) => self.pending = None,
                None => {}
            }
        }
    }
}
