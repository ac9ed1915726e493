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
pub mod guard;
pub mod intro;
pub mod render;
pub mod texture;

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
    #[error("{}: {source}", path.display())]
    Encode {
        path: PathBuf,
        #[source]
        source: EncodeError,
    },
    #[error("{}: {reason}", path.display())]
    Unsupported { path: PathBuf, reason: &'static str },
    /// Writing the file would destroy something ([`guard::Guard`]).
    #[error("{}: {reason}", path.display())]
    Refused { path: PathBuf, reason: Refusal },
}

impl ExportError {
    pub fn path(&self) -> &Path {
        match self {
            ExportError::Io { path, .. }
            | ExportError::Encode { path, .. }
            | ExportError::Unsupported { path, .. }
            | ExportError::Refused { path, .. } => path,
        }
    }
}

/// Why a value could not become the bytes of a file.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error("PNG encoding failed: {0}")]
    Png(#[source] image::ImageError),
    #[error("OpenEXR encoding failed: {0}")]
    Exr(#[source] exr::error::Error),
    #[error("glTF JSON could not be written: {0}")]
    Json(#[source] serde_json::Error),
    #[error("the mesh is malformed (normals or indices do not match its vertices)")]
    MalformedMesh,
    #[error("the mesh needs {bytes} bytes, more than the 4 GiB a .glb can hold")]
    TooLargeForGlb { bytes: u64 },
}

/// Why [`guard::Guard`] refused to write a file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    #[error("is the input file ({}); write the output somewhere else", input.display())]
    IsInput { input: PathBuf },
    #[error("is a Grotto project; it is not replaced unless --force is given")]
    IsProject,
}

/// Writes `bytes` to `path` atomically (graph-core's [`grotto_graph::write_atomic`]): a crash
/// leaves either the old file or the new one, links are followed, modes kept, temporary files
/// never left behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    grotto_graph::write_atomic(path, bytes).map_err(|source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    })
}
