//! The graph model: nodes, typed links between pins, named outputs. No UI types.
//!
//! Containers are ordered (`BTreeMap`/`BTreeSet`/`Vec`), so iteration, files and bytecode are
//! deterministic. A node names its operator by the operator list's stable `name`; an operator this
//! build does not know is kept as it is (with a warning when loaded), so a file from a newer build
//! loses nothing. Parameters that are absent take the operator's default; unknown ones are kept.

use std::collections::{BTreeMap, BTreeSet};

use grotto_runtime::OpDef;
use grotto_runtime::ops;

use crate::value::ParamValue;

/// A node's identity, stable for the life of the graph (and in files).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct NodeId(pub u32);

impl std::fmt::Display for NodeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// The size register a generator runs at: 1, 2 or 3 axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Size {
    pub dims: u8,
    pub size: [u32; 3],
}

impl Size {
    pub const fn d2(w: u32, h: u32) -> Self {
        Size {
            dims: 2,
            size: [w, h, 1],
        }
    }

    pub const fn d3(w: u32, h: u32, d: u32) -> Self {
        Size {
            dims: 3,
            size: [w, h, d],
        }
    }

    /// The axes in use.
    pub fn axes(&self) -> &[u32] {
        &self.size[..usize::from(self.dims.clamp(1, 3))]
    }

    /// This size scaled down by powers of two until no axis exceeds `max` (at least 1 each), for
    /// previews. Operators take sizes as fractions of the texture, so a preview looks like the
    /// final result.
    pub fn preview(&self, max: u32) -> Size {
        let mut s = *self;
        while s.axes().iter().any(|a| *a > max.max(1)) {
            for a in s.size.iter_mut().take(usize::from(s.dims)) {
                *a = (*a / 2).max(1);
            }
        }
        s
    }
}

/// One node: an operator, its parameter values, where it sits on the canvas, and an optional name.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The operator's stable name in the operator list.
    pub op: String,
    /// Values the user set; absent parameters take the operator's default.
    pub params: BTreeMap<String, ParamValue>,
    /// Canvas position, in canvas units.
    pub pos: [f32; 2],
    pub name: Option<String>,
    /// For generators: the size to run at instead of the graph's default size.
    pub size: Option<Size>,
}

impl Node {
    pub fn new(op: &str) -> Self {
        Node {
            op: op.to_string(),
            params: BTreeMap::new(),
            pos: [0.0, 0.0],
            name: None,
            size: None,
        }
    }

    pub fn at(mut self, x: f32, y: f32) -> Self {
        self.pos = [x, y];
        self
    }

    pub fn with(mut self, param: &str, value: impl Into<ParamValue>) -> Self {
        self.params.insert(param.to_string(), value.into());
        self
    }

    pub fn named(mut self, name: &str) -> Self {
        self.name = Some(name.to_string());
        self
    }

    pub fn sized(mut self, size: Size) -> Self {
        self.size = Some(size);
        self
    }

    /// The operator definition, if this build knows the operator.
    pub fn def(&self) -> Option<&'static OpDef> {
        ops::by_name(&self.op)
    }
}

/// A link from a node's output into input `input` (an index into the operator's inputs) of
/// node `to`. An input takes at most one link. Ordered by destination so links iterate in pin order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Link {
    pub to: NodeId,
    pub input: u8,
    pub from: NodeId,
}

/// A named result of the graph: what the command line exports and the intro receives, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Output {
    pub name: String,
    pub node: NodeId,
}

/// What [`Graph::remove`] took out: the node, its links, and its outputs with their indices.
pub type Removed = (Node, Vec<Link>, Vec<(usize, Output)>);

/// A graph of operators. Equality compares content (size, nodes, links, outputs, description),
/// not the id allocator: a graph after "add, then undo" equals the graph before.
#[derive(Clone, Debug)]
pub struct Graph {
    /// The size generators run at unless they say otherwise.
    pub size: Size,
    pub nodes: BTreeMap<NodeId, Node>,
    pub links: BTreeSet<Link>,
    pub outputs: Vec<Output>,
    /// A one-line description (samples carry one).
    pub description: String,
    next_id: u32,
}

impl PartialEq for Graph {
    fn eq(&self, other: &Self) -> bool {
        self.size == other.size
            && self.nodes == other.nodes
            && self.links == other.links
            && self.outputs == other.outputs
            && self.description == other.description
    }
}

impl Default for Graph {
    fn default() -> Self {
        Graph {
            size: Size::d2(256, 256),
            nodes: BTreeMap::new(),
            links: BTreeSet::new(),
            outputs: Vec::new(),
            description: String::new(),
            next_id: 1,
        }
    }
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a node with a fresh id.
    pub fn add(&mut self, node: Node) -> NodeId {
        let id = NodeId(self.next_id);
        self.insert(id, node);
        id
    }

    /// Inserts a node under a given id (undo, files); later fresh ids never collide with it.
    pub fn insert(&mut self, id: NodeId, node: Node) {
        self.next_id = self.next_id.max(id.0.saturating_add(1));
        self.nodes.insert(id, node);
    }

    /// The id the next `add` will use.
    pub fn next_id(&self) -> NodeId {
        NodeId(self.next_id)
    }

    /// Connects `from`'s output to input `input` of `to`, replacing what was there. Returns the
    /// link it replaced.
    pub fn connect(&mut self, from: NodeId, to: NodeId, input: u8) -> Option<Link> {
        let old = self.input_link(to, input);
        if let Some(old) = old {
            self.links.remove(&old);
        }
        self.links.insert(Link { to, input, from });
        old
    }

    /// Removes the link into input `input` of `to`, if any.
    pub fn disconnect(&mut self, to: NodeId, input: u8) -> Option<Link> {
        let old = self.input_link(to, input)?;
        self.links.remove(&old);
        Some(old)
    }

    /// The link into input `input` of `to`.
    pub fn input_link(&self, to: NodeId, input: u8) -> Option<Link> {
        let lo = Link {
            to,
            input,
            from: NodeId(0),
        };
        self.links
            .range(lo..)
            .next()
            .filter(|l| l.to == to && l.input == input)
            .copied()
    }

    /// The node feeding each input of `to`, in pin order (`None` where unconnected).
    pub fn inputs_of(&self, to: NodeId) -> Vec<Option<NodeId>> {
        let count = self
            .nodes
            .get(&to)
            .and_then(Node::def)
            .map_or(0, |d| d.inputs.len());
        let mut out = vec![None; count];
        let lo = Link {
            to,
            input: 0,
            from: NodeId(0),
        };
        for l in self.links.range(lo..).take_while(|l| l.to == to) {
            if let Some(slot) = out.get_mut(usize::from(l.input)) {
                *slot = Some(l.from);
            }
        }
        out
    }

    /// Links leaving `from`.
    pub fn consumers(&self, from: NodeId) -> impl Iterator<Item = &Link> + '_ {
        self.links.iter().filter(move |l| l.from == from)
    }

    /// Removes a node, its links and its outputs; returns them.
    pub fn remove(&mut self, id: NodeId) -> Option<Removed> {
        let node = self.nodes.remove(&id)?;
        let links: Vec<Link> = self
            .links
            .iter()
            .filter(|l| l.to == id || l.from == id)
            .copied()
            .collect();
        for l in &links {
            self.links.remove(l);
        }
        let mut outputs = Vec::new();
        let mut i = 0;
        let mut index = 0;
        while i < self.outputs.len() {
            if self.outputs[i].node == id {
                outputs.push((index, self.outputs.remove(i)));
            } else {
                i += 1;
            }
            index += 1;
        }
        Some((node, links, outputs))
    }

    /// A node as messages name it: `node #6 (gradient "albedo")` — its operator, and its name
    /// if it has one; `node #6` alone if there is no such node.
    pub fn node_label(&self, id: NodeId) -> String {
        match self.nodes.get(&id) {
            Some(Node {
                op, name: Some(n), ..
            }) => format!("node {id} ({op} \"{n}\")"),
            Some(node) => format!("node {id} ({})", node.op),
            None => format!("node {id}"),
        }
    }

    /// The size a generator node runs at.
    pub fn size_of(&self, id: NodeId) -> Size {
        self.nodes
            .get(&id)
            .and_then(|n| n.size)
            .unwrap_or(self.size)
    }
}
