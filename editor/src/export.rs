//! The Export menu: the same code as the `grotto` command line (the `grotto-exporters` crate).
//!
//! Node exports evaluate the node at the graph's full size (previews use at most 512 samples per
//! axis) with a fresh evaluator, then call `grotto_exporters::export_value`, as the command line
//! does for each output; the bytecode and the C header come from graph-core's compiler and
//! `grotto_exporters::intro::c_header`, written with `grotto_exporters::write_atomic`. Exports run
//! on their own thread, so a large one does not freeze the UI.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};

use grotto_exporters::gltf::Container;
use grotto_exporters::texture::{ImageFormat, TextureOptions};
use grotto_exporters::{ExportOptions, export_value, intro, write_atomic};
use grotto_graph::{Evaluator, Graph, NodeId, compile};

/// One export the menu offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportKind {
    /// 16-bit PNG of the selected node (the command line's default format).
    Png,
    /// 32-bit float EXR of the selected node.
    Exr,
    /// glTF (`.gltf` + `.bin`, or `.glb` if the name says so) of the selected mesh node.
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
            ExportKind::Bytecode => "gbc",
            ExportKind::CHeader => "h",
        }
    }

    /// Whether it exports one node (else the whole graph).
    pub fn needs_node(self) -> bool {
        matches!(self, ExportKind::Png | ExportKind::Exr | ExportKind::Gltf)
    }
}

/// `path` without its extension: the exporters add suffixes and extensions to a stem.
fn stem_of(path: &Path) -> PathBuf {
    path.with_extension("")
}

/// Exports synchronously; the message lists what was written.
pub fn export(
    kind: ExportKind,
    graph: &Graph,
    node: Option<NodeId>,
    path: &Path,
) -> Result<String, String> {
    let written: Vec<PathBuf> = match kind {
        ExportKind::Bytecode | ExportKind::CHeader => {
            let compiled = compile(graph).map_err(|e| e.to_string())?;
            let bytes = if kind == ExportKind::CHeader {
                let name = path.file_stem().map_or_else(
                    || "program".to_string(),
                    |s| s.to_string_lossy().into_owned(),
                );
                intro::c_header(&compiled.bytes, &name).into_bytes()
            } else {
                compiled.bytes
            };
            write_atomic(path, &bytes).map_err(|e| e.to_string())?;
            vec![path.to_path_buf()]
        }
        ExportKind::Png | ExportKind::Exr | ExportKind::Gltf => {
            let node = node.ok_or("select a node to export")?;
            let mut evaluator = Evaluator::new(
                1 << 30,
                std::thread::available_parallelism().map_or(1, |n| n.get()),
            );
            let value = evaluator
                .evaluate(graph, node, None, None, &mut |_, _| {})
                .map_err(|e| e.to_string())?
                .value;
            let is_mesh = value.mesh().is_some();
            if kind == ExportKind::Gltf && !is_mesh {
                return Err(format!(
                    "node {node} is a texture, not a mesh: export it as PNG or EXR"
                ));
            }
            if kind != ExportKind::Gltf && is_mesh {
                return Err(format!("node {node} is a mesh: export it as glTF"));
            }
            let options = ExportOptions {
                texture: TextureOptions {
                    format: if kind == ExportKind::Exr {
                        ImageFormat::Exr
                    } else {
                        ImageFormat::Png16
                    },
                    ..TextureOptions::default()
                },
                mesh: if path.extension().is_some_and(|e| e == "glb") {
                    Container::Binary
                } else {
                    Container::Separate
                },
                material: None,
            };
            export_value(&value, &stem_of(path), &options).map_err(|e| e.to_string())?
        }
    };
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    Ok(format!("exported {}", names.join(", ")))
}

/// An export running on its own thread.
#[derive(Debug)]
pub struct Running {
    pub kind: ExportKind,
    result: Receiver<Result<String, String>>,
}

impl Running {
    /// Starts an export of a snapshot of the graph.
    pub fn start(
        kind: ExportKind,
        graph: Graph,
        node: Option<NodeId>,
        path: PathBuf,
    ) -> Result<Self, String> {
        let (tx, rx) = channel();
        std::thread::Builder::new()
            .name("grotto-export".into())
            .spawn(move || {
                let _ = tx.send(export(kind, &graph, node, &path));
            })
            .map_err(|e| format!("could not start the export: {e}"))?;
        Ok(Running { kind, result: rx })
    }

    /// The result, once it is there.
    pub fn poll(&self) -> Option<Result<String, String>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(std::sync::mpsc::TryRecvError::Empty) => None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                Some(Err("the export stopped".into()))
            }
        }
    }

    /// Waits for the result (tests).
    pub fn wait(self) -> Result<String, String> {
        self.result
            .recv()
            .unwrap_or_else(|_| Err("the export stopped".into()))
    }
}
