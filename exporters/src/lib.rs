//! grotto-exporters: runtime results as files other tools read — PNG (8/16-bit), OpenEXR
//! (32/16-bit float), cube maps (six faces or one cross), 3D fields (a slice stack or one file per
//! slice), glTF 2.0 meshes (`.gltf` + `.bin` or `.glb`, optionally with an embedded PNG texture) —
//! and the program itself for intros: the `.gbc` bytecode, a C header and a Rust snippet.
//!
//! Every writer goes through [`write_atomic`]: a file is either the old one or the complete new
//! one, never torn. Encoders are pure functions from values to bytes (deterministic: the same
//! value gives the same bytes on any machine and thread count), so the editor, the command line
//! and the tests share them. The `grotto` command line lives in this crate too (`src/bin/grotto`).

pub mod gltf;
pub mod intro;
pub mod render;
pub mod texture;

use std::io::Write;
use std::path::{Path, PathBuf};

pub use gltf::{Container, Material};
pub use render::{ExportOptions, export_value};
pub use texture::{CubeLayout, ImageFormat, TextureOptions, VolumeLayout};

/// Why an export failed. Every variant names the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Encode { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Unsupported { path: PathBuf, message: String },
}

impl ExportError {
    pub fn path(&self) -> &Path {
        match self {
            ExportError::Io { path, .. }
            | ExportError::Encode { path, .. }
            | ExportError::Unsupported { path, .. } => path,
        }
    }
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, synced, then renamed over
/// `path`. A crash leaves either the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = atomic_write_file::AtomicWriteFile::options()
        .open(path)
        .map_err(io)?;
    file.write_all(bytes).map_err(io)?;
    file.commit().map_err(io)
}
