//! The document: the graph (the single source of truth), its undo history, and where it lives on
//! disk. Every change goes through [`Document::apply`] / [`Document::apply_gesture`], which use
//! graph-core's edit commands, so undo restores exactly what was there.

use std::path::{Path, PathBuf};

use grotto_graph::project;
use grotto_graph::{Edit, EditError, Graph, History, ProjectError};

/// The sample a new editor opens with, so a newcomer sees a texture at once.
pub const STARTER_SAMPLE: &str = include_str!("../../samples/rock.json");

/// One open project.
#[derive(Debug)]
pub struct Document {
    pub graph: Graph,
    pub history: History,
    /// Where it was loaded from or last saved to (`None` = never saved).
    pub path: Option<PathBuf>,
    /// The history revision at the last save or load.
    saved_revision: u64,
    /// Warnings from loading (unknown operators kept, ...), shown once.
    pub warnings: Vec<String>,
}

impl Document {
    pub fn new(graph: Graph) -> Self {
        Document {
            graph,
            history: History::new(),
            path: None,
            saved_revision: 0,
            warnings: Vec::new(),
        }
    }

    /// The embedded starter sample (the rock texture). Falls back to an empty graph if the sample
    /// ever failed to parse, which a test rules out.
    pub fn starter() -> Self {
        match project::from_str(STARTER_SAMPLE, "samples/rock.json") {
            Ok(loaded) => Document::new(loaded.graph),
            Err(_) => Document::new(Graph::new()),
        }
    }

    /// Reads a project file.
    pub fn open(path: &Path) -> Result<Self, ProjectError> {
        let loaded = project::load(path)?;
        let mut doc = Document::new(loaded.graph);
        doc.path = Some(path.to_path_buf());
        doc.warnings = loaded.warnings.iter().map(ToString::to_string).collect();
        Ok(doc)
    }

    /// Saves atomically to `path` and remembers it as the document's file.
    pub fn save_as(&mut self, path: &Path) -> Result<(), ProjectError> {
        project::save(&self.graph, path)?;
        self.path = Some(path.to_path_buf());
        self.saved_revision = self.history.revision();
        Ok(())
    }

    /// Marks the document as having unsaved changes (a recovered autosave).
    pub fn mark_dirty(&mut self) {
        self.saved_revision = u64::MAX;
    }

    /// Whether there are changes since the last save or load.
    pub fn is_dirty(&self) -> bool {
        self.history.revision() != self.saved_revision
    }

    /// A revision number that changes with every edit, undo and redo.
    pub fn revision(&self) -> u64 {
        self.history.revision()
    }

    pub fn apply(&mut self, edit: Edit) -> Result<(), EditError> {
        self.history.apply(&mut self.graph, edit)
    }

    /// An edit that is part of a drag: consecutive ones with the same gesture coalesce.
    pub fn apply_gesture(&mut self, edit: Edit, gesture: u64) -> Result<(), EditError> {
        self.history
            .apply_gesture(&mut self.graph, edit, Some(gesture))
    }

    pub fn undo(&mut self) -> bool {
        self.history.undo(&mut self.graph)
    }

    pub fn redo(&mut self) -> bool {
        self.history.redo(&mut self.graph)
    }

    /// The title bar text: file name and a star for unsaved changes.
    pub fn title(&self) -> String {
        let name = self.path.as_ref().and_then(|p| p.file_name()).map_or_else(
            || "untitled".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let star = if self.is_dirty() { " *" } else { "" };
        format!("{name}{star} — Grotto")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starter_sample_parses_and_has_outputs() {
        let loaded = project::from_str(STARTER_SAMPLE, "rock").unwrap();
        assert!(!loaded.graph.outputs.is_empty());
        assert!(loaded.warnings.is_empty());
    }
}
