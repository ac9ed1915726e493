//! The Export menu's boundary: what the editor can export and where. The encoders themselves
//! belong to the exporters crate (the same code as the command line); until it is merged, this
//! module exports what needs no encoder (the bytecode) and reports the rest as unavailable.

use std::path::Path;

use grotto_graph::{Graph, NodeId, compile};

/// One export the menu offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportKind {
    /// PNG of the selected node.
    Png,
    /// EXR of the selected node.
    Exr,
    /// glTF of the selected mesh node.
    Gltf,
    /// The graph's bytecode.
    Bytecode,
    /// The graph's bytecode as a C header.
    CHeader,
}

impl ExportKind {
    pub const ALL: [ExportKind; 5] = [
        ExportKind::Png,
        ExportKind::Exr,
        ExportKind::Gltf,
        ExportKind::Bytecode,
        ExportKind::CHeader,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ExportKind::Png => "PNG of the selected node…",
            ExportKind::Exr => "EXR of the selected node…",
            ExportKind::Gltf => "glTF of the selected mesh…",
            ExportKind::Bytecode => "Bytecode of the graph…",
            ExportKind::CHeader => "C header of the graph…",
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            ExportKind::Png => "png",
            ExportKind::Exr => "exr",
            ExportKind::Gltf => "gltf",
            ExportKind::Bytecode => "bin",
            ExportKind::CHeader => "h",
        }
    }

    /// Whether it exports one node (else the whole graph).
    pub fn needs_node(self) -> bool {
        matches!(self, ExportKind::Png | ExportKind::Exr | ExportKind::Gltf)
    }
}

/// Exports; the message says what was written.
pub fn export(
    kind: ExportKind,
    graph: &Graph,
    node: Option<NodeId>,
    path: &Path,
) -> Result<String, String> {
    match kind {
        ExportKind::Bytecode => {
            let compiled = compile(graph).map_err(|e| e.to_string())?;
            std::fs::write(path, &compiled.bytes)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            Ok(format!(
                "wrote {} bytes to {}",
                compiled.bytes.len(),
                path.display()
            ))
        }
        _ => {
            let _ = node;
            Err(format!(
                "{} export needs the exporters crate (grotto-exporters), which is not merged into this build yet",
                kind.extension().to_uppercase()
            ))
        }
    }
}
