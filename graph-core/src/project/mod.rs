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
//! older versions are migrated step by step (`check_version`).
//!
//! Reading goes straight from the text into the graph (`read`); a file larger than
//! [`MAX_FILE_BYTES`] is refused before it is read, which bounds the memory reading takes to
//! [`READ_BUDGET_BYTES`]. Links must name nodes that exist, and an input takes one link: a file
//! that breaks either is refused with the link and the nodes named.
//!
//! Saving goes through [`write_atomic`] (a temporary file beside the target, synced, renamed over
//! it), so a crash or power cut leaves either the old file or the new one.

mod read;

use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::Path;

use serde::Serialize;
use serde_json::Value as Json;

pub use crate::atomic::write_atomic;
use crate::model::{Graph, Link, NodeId, Output};
use crate::registry::registry;
use read::{Pin, Scalar};

/// The `format` field of every project file.
pub const FORMAT: &str = "grotto-project";
/// The format version this build writes.
pub const VERSION: u64 = 1;

/// Most memory reading a project takes per byte of file, measured on the worst cases the format
/// allows (`tests/project_memory.rs`: the worst, about 24, is nodes with one tiny parameter each,
/// each node's parameter map being a B-tree node of its own).
pub const READ_BYTES_PER_FILE_BYTE: u64 = 32;
/// The memory reading one project may take.
pub const READ_BUDGET_BYTES: u64 = 1 << 30;
/// Largest project file read: the read budget over the worst case per byte, 32 MiB (a project of
/// 100,000 nodes is about 20 MB; typical files take 4 to 6 bytes of memory per byte, so a file at
/// the limit takes about 200 MB). Larger files are refused before they are read.
pub const MAX_FILE_BYTES: u64 = READ_BUDGET_BYTES / READ_BYTES_PER_FILE_BYTE;

/// Why a project could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    /// Not JSON, truncated, or a value of the wrong form: the position is where reading stopped.
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// JSON, but not a Grotto project of a version this build reads, or links that do not fit
    /// its nodes.
    #[error("{path}: {message}")]
    Format { path: String, message: String },
    #[error(
        "{path}: version {found} is newer than this Grotto reads (up to {VERSION}); update Grotto"
    )]
    Newer { path: String, found: u64 },
    #[error(
        "{path}: the file is {len} bytes; projects are read up to {} MiB (reading takes up to {READ_BYTES_PER_FILE_BYTE} times the file's size in memory)",
        MAX_FILE_BYTES >> 20
    )]
    TooLarge { path: String, len: u64 },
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
    /// A link into a pin the operator does not have (dropped).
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
                write!(
                    f,
                    "node {node}: a link into input \"{input}\", which its operator does not have, is dropped"
                )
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

#[derive(Serialize)]
struct NodeOut<'a> {
    id: u32,
    op: &'a str,
    pos: [Json; 2],
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    size: Option<&'a [u32]>,
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    params: BTreeMap<&'a str, ParamOut>,
}

/// A parameter's value in a file: its file form, or the text it was kept as.
#[derive(Serialize)]
#[serde(untagged)]
enum ParamOut {
    Value(Json),
    Raw(Box<serde_json::value::RawValue>),
}

impl ParamOut {
    fn of(value: &crate::value::ParamValue) -> ParamOut {
        match value {
            crate::value::ParamValue::Raw(raw) => {
                serde_json::value::RawValue::from_string(raw.text().to_string())
                    .map_or(ParamOut::Value(Json::Null), ParamOut::Raw)
            }
            v => ParamOut::Value(v.to_json()),
        }
    }
}

#[derive(Serialize)]
struct LinkOut {
    from: u32,
    to: u32,
    input: Json,
}

#[derive(Serialize)]
struct OutputOut<'a> {
    name: &'a str,
    node: u32,
}

#[derive(Serialize)]
struct DocOut<'a> {
    format: &'a str,
    version: u64,
    description: &'a str,
    size: &'a [u32],
    nodes: Vec<NodeOut<'a>>,
    links: Vec<LinkOut>,
    outputs: Vec<OutputOut<'a>>,
}

/// The text of a project file.
pub fn to_string(graph: &Graph) -> String {
    let nodes = graph
        .nodes
        .iter()
        .map(|(id, n)| NodeOut {
            id: id.0,
            op: &n.op,
            pos: n.pos.map(crate::value::num),
            name: n.name.as_deref(),
            size: n.size.as_ref().map(|s| s.axes()),
            params: n
                .params
                .iter()
                .map(|(k, v)| (k.as_str(), ParamOut::of(v)))
                .collect(),
        })
        .collect();
    let links = graph
        .links
        .iter()
        .map(|l| {
            let pin = graph
                .nodes
                .get(&l.to)
                .and_then(|n| registry().get(&n.op))
                .and_then(|o| o.inputs.get(usize::from(l.input)))
                .map(|p| p.name);
            LinkOut {
                from: l.from.0,
                to: l.to.0,
                input: pin.map_or_else(|| Json::from(l.input), Json::from),
            }
        })
        .collect();
    let outputs = graph
        .outputs
        .iter()
        .map(|o| OutputOut {
            name: &o.name,
            node: o.node.0,
        })
        .collect();
    let doc = DocOut {
        format: FORMAT,
        version: VERSION,
        description: &graph.description,
        size: graph.size.axes(),
        nodes,
        links,
        outputs,
    };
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

fn syntax(e: &serde_json::Error, path: &str) -> ProjectError {
    ProjectError::Syntax {
        path: path.into(),
        line: e.line().max(1),
        // serde_json counts columns from 0 at the start of a line; people count from 1.
        column: e.column().max(1),
        message: strip_position(&e.to_string()),
    }
}

/// `n` as an English ordinal: 1st, 2nd, 3rd, 4th, 11th, 21st.
pub(crate) fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// Reads a project from text; `path` is only used in messages.
pub fn from_str(text: &str, path: &str) -> Result<Loaded, ProjectError> {
    let len = text.len() as u64;
    if len > MAX_FILE_BYTES {
        return Err(ProjectError::TooLarge {
            path: path.into(),
            len,
        });
    }
    let bad = |message: String| ProjectError::Format {
        path: path.into(),
        message,
    };
    if text.trim().is_empty() {
        return Err(bad("the file is empty".into()));
    }
    // First pass: format and version only, so a newer file is refused as newer.
    let header: read::Header = serde_json::from_str(text).map_err(|e| match e.classify() {
        serde_json::error::Category::Data => {
            bad("not a Grotto project (no \"format\": \"grotto-project\")".into())
        }
        _ => syntax(&e, path),
    })?;
    if header.format != Some(Scalar::Str(FORMAT.into())) {
        return Err(bad(
            "not a Grotto project (no \"format\": \"grotto-project\")".into(),
        ));
    }
    let version = match header.version {
        Some(Scalar::UInt(v)) => v,
        None => return Err(bad("no \"version\"".into())),
        Some(Scalar::Float(v)) => {
            return Err(bad(format!(
                "\"version\" must be a whole number such as {VERSION}, not {v:?}"
            )));
        }
        Some(_) => {
            return Err(bad(format!(
                "\"version\" must be a whole number such as {VERSION}"
            )));
        }
    };
    if version > VERSION {
        return Err(ProjectError::Newer {
            path: path.into(),
            found: version,
        });
    }
    check_version(version).map_err(bad)?;
    // Second pass: the graph itself.
    let doc: read::Doc = serde_json::from_str(text).map_err(|e| syntax(&e, path))?;
    if !doc.has_nodes {
        return Err(bad("no \"nodes\" list".into()));
    }
    let read::Doc {
        mut graph,
        mut warnings,
        links,
        outputs,
        ..
    } = doc;
    add_links(&mut graph, &mut warnings, links).map_err(bad)?;
    graph.outputs = outputs
        .into_iter()
        .map(|o| Output {
            name: o.name,
            node: o.node,
        })
        .collect();
    Ok(Loaded { graph, warnings })
}

/// Adds the file's links to the graph: each from and to a node that exists, at most one into each
/// input. A link into a pin the operator does not have is dropped with a warning.
fn add_links(
    graph: &mut Graph,
    warnings: &mut Vec<Warning>,
    links: Vec<read::LinkDoc>,
) -> Result<(), String> {
    // Which link of the file filled each input, to name both when a second one comes.
    let mut filled: BTreeMap<(NodeId, u8), (usize, NodeId)> = BTreeMap::new();
    for (i, l) in links.into_iter().enumerate() {
        let which = format!("the {} link", ordinal(i + 1));
        let pin_text = match &l.input {
            Pin::Name(p) => format!("input \"{p}\""),
            Pin::Index(k) => format!("input {k}"),
        };
        let Some(to_node) = graph.nodes.get(&l.to) else {
            return Err(format!(
                "{which} goes into node {}, which does not exist (from node {}, {pin_text})",
                l.to, l.from
            ));
        };
        if !graph.nodes.contains_key(&l.from) {
            return Err(format!(
                "{which} comes from node {}, which does not exist (into node {}, {pin_text})",
                l.from, l.to
            ));
        }
        let input = match l.input {
            Pin::Name(pin) => match registry().get(&to_node.op).and_then(|o| o.input(&pin)) {
                Some(k) => k as u8,
                None => {
                    warnings.push(Warning::UnknownInput {
                        node: l.to,
                        input: pin,
                    });
                    continue;
                }
            },
            Pin::Index(k) => k,
        };
        if let Some((first, from)) = filled.get(&(l.to, input)) {
            return Err(format!(
                "{which} goes into node {}'s {pin_text}, which already has a link from node {from} (the {} link); an input takes one link",
                l.to,
                ordinal(first + 1)
            ));
        }
        filled.insert((l.to, input), (i, l.from));
        graph.links.insert(Link {
            to: l.to,
            input,
            from: l.from,
        });
    }
    Ok(())
}

/// Whether this build reads format version `from` (and how it is brought up to [`VERSION`]).
/// Version 1 is the first, so there is nothing to migrate yet; a version-2 change keeps a reader of
/// version 1 beside the new one, converts here, and adds a test with a version-1 file.
fn check_version(from: u64) -> Result<(), String> {
    match from {
        0 => Err("version 0 does not exist".into()),
        VERSION => Ok(()),
        v => Err(format!("no migration from version {v}")),
    }
}

/// Reads a whole file, refusing one larger than `max` bytes before reading it (by its length, and
/// again while reading, for files that grow or have no length).
fn read_limited(path: &Path, max: u64) -> Result<Vec<u8>, ProjectError> {
    let name = || path.display().to_string();
    let io = |source| ProjectError::Io {
        path: name(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > max {
        return Err(ProjectError::TooLarge { path: name(), len });
    }
    let mut bytes = Vec::new();
    file.take(max + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > max {
        return Err(ProjectError::TooLarge {
            path: name(),
            len: bytes.len() as u64,
        });
    }
    Ok(bytes)
}

/// The bytes of a project file, refused before reading if it is over [`MAX_FILE_BYTES`].
pub fn read_file(path: &Path) -> Result<Vec<u8>, ProjectError> {
    read_limited(path, MAX_FILE_BYTES)
}

/// Reads a project file.
pub fn load(path: &Path) -> Result<Loaded, ProjectError> {
    let bytes = read_file(path)?;
    from_bytes(&bytes, &path.display().to_string())
}

/// Reads a project from the bytes of a file (UTF-8 JSON); `path` is only used in messages, and
/// bytes that are not UTF-8 are reported at their line and column.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Loaded, ProjectError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ProjectError::TooLarge {
            path: path.into(),
            len: bytes.len() as u64,
        });
    }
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

/// Whether the file at `path` is a Grotto project (so that writing another file over it would
/// lose work). Reads only what it must: a file that does not start like JSON is not one; a JSON
/// file is scanned for its `format` without being stored.
pub fn is_project_file(path: &Path) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let reader = std::io::BufReader::new(file.take(MAX_FILE_BYTES));
    match serde_json::from_reader::<_, read::Header>(reader) {
        Ok(h) => h.format == Some(Scalar::Str(FORMAT.into())),
        Err(_) => false,
    }
}

/// Saves atomically: the file on disk is the old project or the new one, never a mix.
pub fn save(graph: &Graph, path: &Path) -> Result<(), ProjectError> {
    write_atomic(path, to_string(graph).as_bytes()).map_err(|source| ProjectError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn ordinals_read_as_english() {
        let words: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 101, 111]
            .into_iter()
            .map(super::ordinal)
            .collect();
        assert_eq!(
            words,
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st",
                "111th"
            ]
        );
    }
}
