//! Files: the path dialog (Open, Save As, Export), recent files, and autosave with recovery.
//!
//! The file dialog is a small egui window (a path field and the folder's project files), not a
//! native dialog: it needs no system libraries, works the same under Xvfb, and the UI tests can
//! drive it. Recent files live in eframe's storage (layout-like state, never the document).
//! Autosave writes the document every [`AUTOSAVE_SECONDS`] while it has unsaved changes, through
//! graph-core's atomic `project::save`, to a recovery file; on start-up the editor offers to
//! recover it. A clean save, a discard, or a clean quit removes it.

use std::path::{Path, PathBuf};

use egui::Ui;

pub const AUTOSAVE_SECONDS: f64 = 60.0;
pub const RECENT_MAX: usize = 8;
/// The eframe storage key of the recent files list.
pub const RECENT_KEY: &str = "grotto-recent-files";

/// What the path dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    Open,
    SaveAs,
    Export(crate::export::ExportKind),
}

/// The path dialog's state.
#[derive(Clone, Debug)]
pub struct PathDialog {
    pub purpose: Purpose,
    pub path: String,
    focus_requested: bool,
}

impl PathDialog {
    pub fn new(purpose: Purpose, path: String) -> Self {
        PathDialog {
            purpose,
            path,
            focus_requested: false,
        }
    }

    fn title(&self) -> String {
        match self.purpose {
            Purpose::Open => "Open project".into(),
            Purpose::SaveAs => "Save project as".into(),
            Purpose::Export(k) => format!("Export {}", k.extension().to_uppercase()),
        }
    }

    /// Shows the dialog; `Some(Some(path))` = confirmed, `Some(None)` = cancelled.
    pub fn ui(&mut self, ctx: &egui::Context) -> Option<Option<PathBuf>> {
        let mut result = None;
        let mut open = true;
        egui::Window::new(self.title())
            .id(egui::Id::new("path-dialog"))
            .collapsible(false)
            .resizable(false)
            .open(&mut open)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                let r = ui.add(
                    egui::TextEdit::singleline(&mut self.path)
                        .desired_width(420.0)
                        .id_salt("path-field"),
                );
                if !self.focus_requested {
                    r.request_focus();
                    self.focus_requested = true;
                }
                let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                self.listing_ui(ui);
                ui.horizontal(|ui| {
                    let ok = match self.purpose {
                        Purpose::Open => "Open",
                        Purpose::SaveAs => "Save",
                        Purpose::Export(_) => "Export",
                    };
                    if (ui.button(ok).clicked() || enter) && !self.path.trim().is_empty() {
                        result = Some(Some(PathBuf::from(self.path.trim())));
                    }
                    if ui.button("Cancel").clicked() {
                        result = Some(None);
                    }
                });
            });
        if !open {
            result = Some(None);
        }
        result
    }

    /// The project files next to the typed path, to click on.
    fn listing_ui(&mut self, ui: &mut Ui) {
        let typed = PathBuf::from(&self.path);
        let dir = if typed.is_dir() {
            typed
        } else {
            typed.parent().map(Path::to_path_buf).unwrap_or_default()
        };
        let dir_for_read = if dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            dir.clone()
        };
        let Ok(entries) = std::fs::read_dir(&dir_for_read) else {
            return;
        };
        let mut names: Vec<(bool, String)> = entries
            .filter_map(Result::ok)
            .filter_map(|e| {
                let is_dir = e.file_type().ok()?.is_dir();
                let name = e.file_name().to_string_lossy().into_owned();
                (is_dir || name.ends_with(".json")).then_some((is_dir, name))
            })
            .filter(|(_, n)| !n.starts_with('.'))
            .collect();
        names.sort();
        egui::ScrollArea::vertical()
            .max_height(200.0)
            .id_salt("path-listing")
            .show(ui, |ui| {
                for (is_dir, name) in names.into_iter().take(200) {
                    let label = if is_dir {
                        format!("📁 {name}")
                    } else {
                        name.clone()
                    };
                    if ui.selectable_label(false, label).clicked() {
                        let mut p = dir.join(&name);
                        if is_dir {
                            p.push("");
                        }
                        self.path = p.display().to_string();
                    }
                }
            });
    }
}

/// Puts `path` first in the recent list.
pub fn remember(recent: &mut Vec<PathBuf>, path: &Path) {
    recent.retain(|p| p != path);
    recent.insert(0, path.to_path_buf());
    recent.truncate(RECENT_MAX);
}

/// Autosave's clock and target.
#[derive(Debug)]
pub struct Autosave {
    /// The recovery file (`None`: autosave is off, as in tests).
    pub path: Option<PathBuf>,
    /// The app time of the last autosave (or of the first unsaved change).
    last: Option<f64>,
    /// The document revision last written.
    written: Option<u64>,
}

impl Autosave {
    pub fn new(path: Option<PathBuf>) -> Self {
        Autosave {
            path,
            last: None,
            written: None,
        }
    }

    /// The recovery file in eframe's storage folder for this app.
    pub fn default_path() -> Option<PathBuf> {
        eframe::storage_dir("grotto").map(|d| d.join("recovery.grotto.json"))
    }

    /// A recovery file left by a session that did not end cleanly.
    pub fn pending_recovery(&self) -> Option<PathBuf> {
        self.path.clone().filter(|p| p.is_file())
    }

    /// Called every frame: writes the document if it has had unsaved changes for a while.
    /// Returns an error message if writing failed.
    pub fn tick(&mut self, now: f64, doc: &crate::document::Document) -> Option<String> {
        let path = self.path.clone()?;
        if !doc.is_dirty() || self.written == Some(doc.revision()) {
            self.last = None;
            return None;
        }
        let since = *self.last.get_or_insert(now);
        if now - since < AUTOSAVE_SECONDS {
            return None;
        }
        self.last = Some(now);
        self.written = Some(doc.revision());
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        grotto_graph::project::save(&doc.graph, &path)
            .err()
            .map(|e| format!("autosave failed: {e}"))
    }

    /// Removes the recovery file (after a save, a discard or a clean quit).
    pub fn clear(&mut self) {
        self.written = None;
        self.last = None;
        if let Some(p) = &self.path
            && p.is_file()
        {
            let _ = std::fs::remove_file(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::Document;
    use grotto_graph::{Edit, Node};

    #[test]
    fn autosave_writes_after_a_minute_of_unsaved_changes() {
        let dir = std::env::temp_dir().join(format!("grotto-autosave-{}", std::process::id()));
        let path = dir.join("recovery.json");
        let _ = std::fs::remove_file(&path);
        let mut a = Autosave::new(Some(path.clone()));
        let mut doc = Document::starter();
        assert!(a.tick(0.0, &doc).is_none());
        doc.apply(Edit::AddNode {
            id: None,
            node: Node::new("perlin"),
        })
        .unwrap();
        assert!(a.tick(1.0, &doc).is_none());
        assert!(!path.exists());
        assert!(a.tick(62.0, &doc).is_none());
        assert!(path.exists());
        let back = grotto_graph::project::load(&path).unwrap();
        assert_eq!(back.graph, doc.graph);
        assert_eq!(a.pending_recovery(), Some(path.clone()));
        a.clear();
        assert!(!path.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn recent_files_are_unique_newest_first() {
        let mut r = Vec::new();
        for i in 0..12 {
            remember(&mut r, Path::new(&format!("{}.json", i % 10)));
        }
        remember(&mut r, Path::new("3.json"));
        assert_eq!(r.len(), RECENT_MAX);
        assert_eq!(r[0], PathBuf::from("3.json"));
        assert_eq!(
            r.iter()
                .filter(|p| p.as_path() == Path::new("3.json"))
                .count(),
            1
        );
    }
}
