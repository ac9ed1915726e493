//! Grotto's editor: an eframe app over graph-core. The graph is the single source of truth; the
//! canvas (egui-snarl), the inspector and the viewers are views of it, and every change is a
//! graph-core edit command so undo restores it exactly. Evaluation runs on a worker thread through
//! graph-core's cached evaluator; the UI never waits on it. See `README.md`, `app/mod.rs` (layout, edits, evaluation jobs) and `app/chrome.rs` (menus, shortcuts, dialogs).

pub mod add_menu;
pub mod app;
pub mod canvas;
pub mod clipboard;
pub mod document;
pub mod export;
pub mod feedback;
pub mod files;
pub mod inspector;
pub mod mesh_tab;
pub mod player;
pub mod scene_tab;
pub mod thumbs;
pub mod view3d;
pub mod viewer2d;
pub mod worker;

pub use app::{EditorApp, Pending, ViewTab};
pub use document::Document;
pub use worker::Worker;
