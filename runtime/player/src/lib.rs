//! grotto-player: plays a Grotto program — the intro a 64 KB executable would replay — in a
//! window, or renders its frames to PNG files without one. A program is `.gbc` bytecode, or a
//! project file compiled through graph-core; it runs on a thread of its own behind a loading
//! screen, then its timeline plays in real time through `grotto-render`.
//!
//! Modules: [`args`] (the command line), [`load`] (file → validated program → intro, on a thread
//! with progress), [`session`] (the program played and its reloads), [`clock`] (playback time),
//! [`window`] (winit), [`headless`] (`--frames`), [`watch`] (`--watch`), [`stats`] (`--stats`).

pub mod args;
pub mod clock;
pub mod headless;
pub mod load;
pub mod session;
pub mod stats;
pub mod watch;
pub mod window;
