//! Project files: a diffable JSON text format with a format version and a migration path, read
//! without panics and saved atomically.
//!
//! ```json
//! {
//!   "format": "grotto-project",
//!   "version": 1,
//!   "description": "Cells from a Voronoi distance field",
//!   "size": [256, 256],
//!   "nodes": [
//!     { "id": 1, "op": "voronoi", "pos": [0, 0], "params": { "count": 40 } },
//!     { "id": 2, "op": "gradient", "pos": [220, 0], "name": "cells" }
//!   ],
//!   "links": [ { "from": 1, "to": 2, "input": "in" } ],
//!   "outputs": [ { "name": "albedo", "node": 2 } ]
//! }
//! ```
//!
//! Nodes are sorted by id, links by destination and pin, parameters by name, so a change to a
//! graph changes only the lines it touches. Inputs are named by pin name (stable across versions)
//! rather than index. An operator or parameter this build does not know is kept, with a warning,
//! and written back unchanged. A file of a newer format version is refused with a clear message;
//! older versions are migrated step by step ([`migrate`]).
//!
//! Saving writes a temporary file in the same folder, syncs it, and renames it over the old one
//! (`atomic-write-file`), so a crash or power cut leaves either the old file or the new one.

use std::path::Path;

use serde_json::{Map, Value as Json, json};

use crate::model::{Graph, Link, Node, NodeId, Output, Size};
use crate::registry::registry;
use crate::value::ParamValue;

/// The `format` field of every project file.
pub const FORMAT: &str = "grotto-project";
/// The format version this build writes.
pub const VERSION: u64 = 1;

/// Why a project could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    /// Not JSON, or truncated: the position is where parsing stopped.
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// JSON, but not a Grotto project of a version this build reads.
    #[error("{path}: {message}")]
    Format { path: String, message: String },
    #[error(
        "{path}: version {found} is newer than this Grotto reads (up to {VERSION}); update Grotto"
    )]
    Newer { path: String, found: u64 },
}

/// Something kept but not understood while loading.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Warning {
    UnknownOperator {
        node: NodeId,
        op: String,
    },
    UnknownParameter {
        node: NodeId,
        param: String,
    },
    /// A value that does not fit its parameter, kept as it is.
    BadValue {
        node: NodeId,
        param: String,
    },
    /// A link into a pin the operator does not have (kept by index if it was one).
    UnknownInput {
        node: NodeId,
        input: String,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::UnknownOperator { node, op } => {
                write!(f, "node {node}: unknown operator \"{op}\" kept")
            }
            Warning::UnknownParameter { node, param } => {
                write!(f, "node {node}: unknown parameter \"{param}\" kept")
            }
            Warning::BadValue { node, param } => write!(
                f,
                "node {node}: parameter \"{param}\" has a value of the wrong kind, kept"
            ),
            Warning::UnknownInput { node, input } => {
                write!(f, "node {node}: unknown input \"{input}\"")
            }
        }
    }
}

/// A loaded project: the graph and what was kept without being understood.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub graph: Graph,
    pub warnings: Vec<Warning>,
}

/// The text of a project file.
pub fn to_string(graph: &Graph) -> String {
    let nodes: Vec<Json> = graph
        .nodes
        .iter()
        .map(|(id, n)| {
            let mut o = Map::new();
            o.insert("id".into(), json!(id.0));
            o.insert("op".into(), json!(n.op));
            o.insert("pos".into(), json!(n.pos.map(crate::value::num)));
            if let Some(name) = &n.name {
                o.insert("name".into(), json!(name));
            }
            if let Some(s) = n.size {
                o.insert("size".into(), json!(s.axes()));
            }
            if !n.params.is_empty() {
                let params: Map<String, Json> = n
                    .params
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_json()))
                    .collect();
                o.insert("params".into(), Json::Object(params));
            }
            Json::Object(o)
        })
        .collect();
    let links: Vec<Json> = graph
        .links
        .iter()
        .map(|l| {
            let pin = graph
                .nodes
                .get(&l.to)
                .and_then(|n| registry().get(&n.op))
                .and_then(|o| o.inputs.get(usize::from(l.input)))
                .map(|p| p.name);
            let input = pin.map_or_else(|| json!(l.input), |p| json!(p));
            json!({"from": l.from.0, "to": l.to.0, "input": input})
        })
        .collect();
    let outputs: Vec<Json> = graph
        .outputs
        .iter()
        .map(|o| json!({"name": o.name, "node": o.node.0}))
        .collect();
    let doc = json!({
        "format": FORMAT,
        "version": VERSION,
        "description": graph.description,
        "size": graph.size.axes(),
        "nodes": nodes,
        "links": links,
        "outputs": outputs,
    });
    let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
    text.push('\n');
    text
}

/// serde_json's message without its trailing " at line L column C" (the error says it first).
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

/// Reads a project from text; `path` is only used in messages.
pub fn from_str(text: &str, path: &str) -> Result<Loaded, ProjectError> {
    let doc: Json = serde_json::from_str(text).map_err(|e| ProjectError::Syntax {
        path: path.into(),
        line: e.line(),
        column: e.column(),
        message: strip_position(&e.to_string()),
    })?;
    let bad = |message: &str| ProjectError::Format {
        path: path.into(),
        message: message.into(),
    };
    if doc.get("format").and_then(Json::as_str) != Some(FORMAT) {
        return Err(bad(
            "not a Grotto project (no \"format\": \"grotto-project\")",
        ));
    }
    let version = doc
        .get("version")
        .and_then(Json::as_u64)
        .ok_or_else(|| bad("no \"version\""))?;
    if version > VERSION {
        return Err(ProjectError::Newer {
            path: path.into(),
            found: version,
        });
    }
    let doc = migrate(doc, version).map_err(|m| bad(&m))?;
    let mut warnings = Vec::new();
    let mut graph = Graph::new();
    graph.description = doc
        .get("description")
        .and_then(Json::as_str)
        .unwrap_or_default()
        .to_string();
    if let Some(s) = doc.get("size") {
        graph.size = parse_size(s).ok_or_else(|| bad("\"size\" must be 1 to 3 sizes from 1 up"))?;
    }
    let nodes = doc
        .get("nodes")
        .and_then(Json::as_array)
        .ok_or_else(|| bad("no \"nodes\" list"))?;
    for (i, n) in nodes.iter().enumerate() {
        let at = |m: &str| bad(&format!("nodes[{i}]: {m}"));
        let id = n
            .get("id")
            .and_then(Json::as_u64)
            .and_then(|v| u32::try_from(v).ok())
            .filter(|v| *v > 0)
            .ok_or_else(|| at("\"id\" must be a number from 1"))?;
        let id = NodeId(id);
        if graph.nodes.contains_key(&id) {
            return Err(at(&format!("node id {id} appears twice")));
        }
        let op = n
            .get("op")
            .and_then(Json::as_str)
            .ok_or_else(|| at("no \"op\""))?;
        let mut node = Node::new(op);
        if let Some(p) = n.get("pos") {
            let xy = p
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| Some([a[0].as_f64()? as f32, a[1].as_f64()? as f32]));
            node.pos = xy
                .filter(|p| p.iter().all(|v| v.is_finite()))
                .ok_or_else(|| at("\"pos\" must be [x, y]"))?;
        }
        node.name = n.get("name").and_then(Json::as_str).map(str::to_string);
        if let Some(s) = n.get("size") {
            node.size =
                Some(parse_size(s).ok_or_else(|| at("\"size\" must be 1 to 3 sizes from 1 up"))?);
        }
        let info = registry().get(op);
        if info.is_none() {
            warnings.push(Warning::UnknownOperator {
                node: id,
                op: op.into(),
            });
        }
        if let Some(params) = n.get("params") {
            let params = params
                .as_object()
                .ok_or_else(|| at("\"params\" must be an object"))?;
            for (name, value) in params {
                let def = info.and_then(|o| o.param(name)).map(|p| p.def);
                if info.is_some() && def.is_none() {
                    warnings.push(Warning::UnknownParameter {
                        node: id,
                        param: name.clone(),
                    });
                }
                let v = ParamValue::from_json(def, value);
                if def.is_some() && matches!(v, ParamValue::Raw(_)) {
                    warnings.push(Warning::BadValue {
                        node: id,
                        param: name.clone(),
                    });
                }
                node.params.insert(name.clone(), v);
            }
        }
        graph.insert(id, node);
    }
    let links = doc
        .get("links")
        .and_then(Json::as_array)
        .map(Vec::as_slice)
        .unwrap_or(&[]);
    for (i, l) in links.iter().enumerate() {
        let at = |m: &str| bad(&format!("links[{i}]: {m}"));
        let node = |k: &str| {
            l.get(k)
                .and_then(Json::as_u64)
                .and_then(|v| u32::try_from(v).ok())
                .map(NodeId)
                .ok_or_else(|| at(&format!("\"{k}\" must be a node id")))
        };
        let (from, to) = (node("from")?, node("to")?);
        let input = match l.get("input") {
            Some(Json::String(pin)) => {
                let info = graph.nodes.get(&to).and_then(|n| registry().get(&n.op));
                match info.and_then(|o| o.input(pin)) {
                    Some(i) => i as u8,
                    None => {
                        warnings.push(Warning::UnknownInput {
                            node: to,
                            input: pin.clone(),
                        });
                        continue;
                    }
                }
            }
            Some(Json::Number(n)) => n
                .as_u64()
                .and_then(|v| u8::try_from(v).ok())
                .ok_or_else(|| at("\"input\" index out of range"))?,
            _ => return Err(at("\"input\" must be a pin name")),
        };
        graph.links.insert(Link { to, input, from });
    }
    let outputs = doc
        .get("outputs")
        .and_then(Json::as_array)
        .map(Vec::as_slice)
        .unwrap_or(&[]);
    for (i, o) in outputs.iter().enumerate() {
        let at = |m: &str| bad(&format!("outputs[{i}]: {m}"));
        let name = o
            .get("name")
            .and_then(Json::as_str)
            .ok_or_else(|| at("no \"name\""))?;
        let node = o
            .get("node")
            .and_then(Json::as_u64)
            .and_then(|v| u32::try_from(v).ok())
            .ok_or_else(|| at("\"node\" must be a node id"))?;
        graph.outputs.push(Output {
            name: name.into(),
            node: NodeId(node),
        });
    }
    Ok(Loaded { graph, warnings })
}

fn parse_size(j: &Json) -> Option<Size> {
    let a = j.as_array()?;
    if a.is_empty() || a.len() > 3 {
        return None;
    }
    let mut size = [1u32; 3];
    for (s, v) in size.iter_mut().zip(a) {
        *s = v
            .as_u64()
            .and_then(|v| u32::try_from(v).ok())
            .filter(|v| *v > 0)?;
    }
    Some(Size {
        dims: a.len() as u8,
        size,
    })
}

/// Brings a document of an older format version up to [`VERSION`], one step at a time. Version 1
/// is the first, so there is nothing to do yet; a version-2 change adds a `1 => …` arm here and a
/// test with a version-1 file.
pub fn migrate(doc: Json, from: u64) -> Result<Json, String> {
    match from {
        0 => Err("version 0 does not exist".into()),
        VERSION => Ok(doc),
        v => Err(format!("no migration from version {v}")),
    }
}

/// Reads a project file.
pub fn load(path: &Path) -> Result<Loaded, ProjectError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| ProjectError::Io {
        path: name.clone(),
        source,
    })?;
    from_bytes(&bytes, &name)
}

/// Reads a project from the bytes of a file (UTF-8 JSON); `path` is only used in messages, and
/// bytes that are not UTF-8 are reported at their line and column.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Loaded, ProjectError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let upto = &bytes[..e.valid_up_to()];
        let line = upto.iter().filter(|b| **b == b'\n').count() + 1;
        let column = upto.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        ProjectError::Syntax {
            path: path.to_string(),
            line,
            column,
            message: "not UTF-8 text".into(),
        }
    })?;
    from_str(text, path)
}

/// Saves atomically: the file on disk is the old project or the new one, never a mix.
pub fn save(graph: &Graph, path: &Path) -> Result<(), ProjectError> {
    write_atomic(path, to_string(graph).as_bytes()).map_err(|source| ProjectError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, synced, then renamed
/// over `path`. A crash leaves either the old file or the new one. Every file Grotto writes goes
/// through here (projects, and the exporters' images, meshes and programs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let mut file = atomic_write_file::AtomicWriteFile::options().open(path)?;
    file.write_all(bytes)?;
    file.commit()
}
