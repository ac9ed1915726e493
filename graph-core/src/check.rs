//! Graph validation: cycles, unknown operators, type mismatches, missing inputs, and parameter
//! values out of range or not finite — each refused with the node named.
//!
//! Cycle detection is iterative (Kahn's algorithm, then a walk back along inputs to name a node
//! that is really on the cycle), so a 100,000-node chain does not touch the call stack. A graph with
//! a cycle can still be edited, saved and loaded; it is never compiled.

use std::collections::{BTreeMap, BTreeSet};

use grotto_runtime::Kind;
use grotto_runtime::codec::Codec;

use crate::model::{Graph, NodeId};
use crate::registry::registry;
use crate::value::ParamValue;

/// Why a graph cannot be compiled. Every variant names the node at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GraphError {
    #[error("node {node}: unknown operator \"{op}\"")]
    UnknownOperator { node: NodeId, op: String },
    #[error("node {node} is on a cycle")]
    Cycle { node: NodeId },
    #[error(
        "node {node}: input \"{input}\" takes {}, but node {from} gives {}",
        kind_text(*expected),
        kind_text(*found)
    )]
    TypeMismatch {
        node: NodeId,
        input: String,
        expected: Kind,
        from: NodeId,
        found: Kind,
    },
    #[error("node {node}: input \"{input}\" is not connected")]
    MissingInput { node: NodeId, input: String },
    #[error(
        "node {node}: a link into its {} input, which its operator does not have",
        crate::project::ordinal(usize::from(*input) + 1)
    )]
    NoSuchInput { node: NodeId, input: u8 },
    #[error("node {node}: a link from node {from}, which does not exist")]
    DanglingLink { node: NodeId, from: NodeId },
    #[error(
        "node {node}: input \"{input}\" has two links, from node {first} and from node {second}; an input takes one"
    )]
    TwoLinks {
        node: NodeId,
        input: String,
        first: NodeId,
        second: NodeId,
    },
    #[error(
        "node {node}: parameter \"{param}\" = {} is outside {} to {}",
        number_text(*value),
        number_text(*min),
        number_text(*max)
    )]
    OutOfRange {
        node: NodeId,
        param: String,
        value: f32,
        min: f32,
        max: f32,
    },
    #[error("node {node}: parameter \"{param}\" is not a finite number")]
    NotFinite { node: NodeId, param: String },
    #[error("node {node}: parameter \"{param}\" has the wrong kind of value for its type")]
    BadValue { node: NodeId, param: String },
    #[error("node {node}: parameter \"{param}\": {reason}")]
    BadText {
        node: NodeId,
        param: String,
        reason: String,
    },
    #[error("node {node}: parameter \"{param}\" needs 1 to {max} camera keys, it has {found}")]
    BadKeys {
        node: NodeId,
        param: String,
        found: usize,
        max: u32,
    },
    #[error(
        "node {node}: parameter \"{param}\" = {} must be a whole number (it picks one of its choices)",
        number_text(*value)
    )]
    NotWhole {
        node: NodeId,
        param: String,
        value: f32,
    },
    #[error(
        "node {node}: parameter \"{param}\" has {count} gradient stops; a gradient takes 1 to {}",
        grotto_runtime::codec::MAX_GRADIENT_STOPS
    )]
    StopCount {
        node: NodeId,
        param: String,
        count: usize,
    },
    #[error(
        "node {node}: parameter \"{param}\" is a kernel of {dims} dimensions, {taps} taps and {weights} weights; a kernel has 1 to 3 dimensions, an odd number of taps up to {}, and taps to the power of dimensions weights",
        grotto_runtime::codec::MAX_KERNEL_TAPS
    )]
    BadKernel {
        node: NodeId,
        param: String,
        dims: u8,
        taps: u8,
        weights: usize,
    },
    #[error("output \"{name}\" names node {node}, which does not exist")]
    MissingOutputNode { name: String, node: NodeId },
    #[error("the graph has no outputs")]
    NoOutputs,
    #[error("node {node}: more than 256 values shared at once")]
    TooManyShared { node: NodeId },
    /// The runtime's validator refused the compiled program (sizes that do not match, a volume
    /// operator given a 2D field, a size above the limits, ...); its byte offset is mapped to the
    /// node, so the message gives only what went wrong.
    #[error("node {node}: {}", source.kind)]
    Runtime {
        node: NodeId,
        #[source]
        source: grotto_runtime::ValidateError,
    },
}

/// A kind of value as people say it.
pub fn kind_text(kind: Kind) -> &'static str {
    kind.text()
}

/// A number as a file would hold it: whole numbers in full (2^31 as 2147483648, not the
/// `f32`'s shortest form 2147483600), others as the shortest decimal that reads back the same.
pub fn number_text(v: f32) -> String {
    if v.is_finite() && v.fract() == 0.0 && v.abs() < 1e16 {
        format!("{}", f64::from(v))
    } else {
        format!("{v}")
    }
}

impl GraphError {
    /// The message with the node named as people see it: `node #6 (gradient "albedo"): …`
    /// (its operator, and its name if it has one), for the command line and the editor.
    pub fn describe(&self, graph: &Graph) -> String {
        let message = self.to_string();
        match self.node() {
            Some(id) if graph.nodes.contains_key(&id) => {
                message.replacen(&format!("node {id}"), &graph.node_label(id), 1)
            }
            _ => message,
        }
    }

    /// The node the error is about, if any.
    pub fn node(&self) -> Option<NodeId> {
        use GraphError as E;
        match self {
            E::UnknownOperator { node, .. }
            | E::Cycle { node }
            | E::TypeMismatch { node, .. }
            | E::MissingInput { node, .. }
            | E::NoSuchInput { node, .. }
            | E::DanglingLink { node, .. }
            | E::TwoLinks { node, .. }
            | E::OutOfRange { node, .. }
            | E::NotFinite { node, .. }
            | E::BadValue { node, .. }
            | E::BadText { node, .. }
            | E::BadKeys { node, .. }
            | E::NotWhole { node, .. }
            | E::StopCount { node, .. }
            | E::BadKernel { node, .. }
            | E::MissingOutputNode { node, .. }
            | E::TooManyShared { node }
            | E::Runtime { node, .. } => Some(*node),
            E::NoOutputs => None,
        }
    }
}

/// A node on a cycle, if the graph has one.
pub fn find_cycle(graph: &Graph) -> Option<NodeId> {
    let mut indegree: BTreeMap<NodeId, usize> = graph.nodes.keys().map(|id| (*id, 0)).collect();
    let mut out_edges: BTreeMap<NodeId, Vec<NodeId>> = BTreeMap::new();
    let mut in_edges: BTreeMap<NodeId, Vec<NodeId>> = BTreeMap::new();
    for l in &graph.links {
        if graph.nodes.contains_key(&l.from) && graph.nodes.contains_key(&l.to) {
            *indegree.entry(l.to).or_default() += 1;
            out_edges.entry(l.from).or_default().push(l.to);
            in_edges.entry(l.to).or_default().push(l.from);
        }
    }
    let mut ready: Vec<NodeId> = indegree
        .iter()
        .filter(|(_, d)| **d == 0)
        .map(|(id, _)| *id)
        .collect();
    while let Some(n) = ready.pop() {
        for to in out_edges.get(&n).map(Vec::as_slice).unwrap_or(&[]) {
            if let Some(d) = indegree.get_mut(to) {
                *d -= 1;
                if *d == 0 {
                    ready.push(*to);
                }
            }
        }
        indegree.remove(&n);
    }
    // What remains is on a cycle or downstream of one; walking back along inputs that remain
    // must revisit a node, and that node is on a cycle.
    let remaining: BTreeSet<NodeId> = indegree.keys().copied().collect();
    let mut at = *remaining.first()?;
    let mut seen = BTreeSet::new();
    while seen.insert(at) {
        at = in_edges
            .get(&at)?
            .iter()
            .copied()
            .find(|from| remaining.contains(from))?;
    }
    Some(at)
}

/// Checks one node: its operator is known, every link into it comes from an existing node of the
/// right kind into an existing input, required inputs are connected, parameters fit and are in
/// range and finite.
pub fn check_node(graph: &Graph, id: NodeId, errors: &mut Vec<GraphError>) {
    let Some(node) = graph.nodes.get(&id) else {
        return;
    };
    let Some(info) = registry().get(&node.op) else {
        errors.push(GraphError::UnknownOperator {
            node: id,
            op: node.op.clone(),
        });
        return;
    };
    let lo = crate::model::Link {
        to: id,
        input: 0,
        from: NodeId(0),
    };
    let mut previous: Option<&crate::model::Link> = None;
    for l in graph.links.range(lo..).take_while(|l| l.to == id) {
        if let Some(p) = previous.replace(l)
            && p.input == l.input
        {
            let input = info
                .inputs
                .get(usize::from(l.input))
                .map_or_else(|| l.input.to_string(), |pin| pin.name.to_string());
            errors.push(GraphError::TwoLinks {
                node: id,
                input,
                first: p.from,
                second: l.from,
            });
            continue;
        }
        let Some(pin) = info.inputs.get(usize::from(l.input)) else {
            errors.push(GraphError::NoSuchInput {
                node: id,
                input: l.input,
            });
            continue;
        };
        let Some(from) = graph.nodes.get(&l.from) else {
            errors.push(GraphError::DanglingLink {
                node: id,
                from: l.from,
            });
            continue;
        };
        if let Some(from_info) = registry().get(&from.op)
            && from_info.output != pin.kind
        {
            errors.push(GraphError::TypeMismatch {
                node: id,
                input: pin.name.to_string(),
                expected: pin.kind,
                from: l.from,
                found: from_info.output,
            });
        }
    }
    for (i, pin) in info.inputs.iter().enumerate() {
        if !pin.optional && graph.input_link(id, i as u8).is_none() {
            errors.push(GraphError::MissingInput {
                node: id,
                input: pin.name.to_string(),
            });
        }
    }
    for p in &info.params {
        let Some(value) = node.params.get(p.name) else {
            continue;
        };
        let param = p.name.to_string();
        if !value.fits(p.def) {
            errors.push(GraphError::BadValue { node: id, param });
            continue;
        }
        if !value.is_finite() {
            errors.push(GraphError::NotFinite { node: id, param });
            continue;
        }
        let out_of_range = |v: f32| v < p.min || v > p.max;
        match value {
            ParamValue::Num(v) if out_of_range(*v) => {
                errors.push(GraphError::OutOfRange {
                    node: id,
                    param,
                    value: *v,
                    min: p.min,
                    max: p.max,
                });
            }
            ParamValue::Num(v) if matches!(p.def.codec, Codec::Enum(_)) && v.fract() != 0.0 => {
                errors.push(GraphError::NotWhole {
                    node: id,
                    param,
                    value: *v,
                });
            }
            ParamValue::Text(t) => {
                let max = grotto_runtime::codec::MAX_TEXT_CHARS as usize;
                let unknown = t
                    .chars()
                    .find(|c| grotto_runtime::scene::font::index_of(*c).is_none());
                let reason = if let Some(c) = unknown {
                    Some(format!(
                        "the font has no {c:?} (it has A-Z, 0-9, Á Č Ď É Ě Í Ň Ó Ř Š Ť Ú Ů Ý Ž, space and ! ? . : \" , - ')"
                    ))
                } else if t.is_empty() {
                    Some("a caption needs at least one character".to_string())
                } else if t.chars().count() > max {
                    Some(format!(
                        "{} characters, a caption holds at most {max}",
                        t.chars().count()
                    ))
                } else {
                    None
                };
                if let Some(reason) = reason {
                    errors.push(GraphError::BadText {
                        node: id,
                        param,
                        reason,
                    });
                }
            }
            ParamValue::Keys(k)
                if k.is_empty() || k.len() > grotto_runtime::codec::MAX_KEYS as usize =>
            {
                errors.push(GraphError::BadKeys {
                    node: id,
                    param,
                    found: k.len(),
                    max: grotto_runtime::codec::MAX_KEYS,
                });
            }
            ParamValue::Stops(s)
                if s.is_empty() || s.len() > grotto_runtime::codec::MAX_GRADIENT_STOPS =>
            {
                errors.push(GraphError::StopCount {
                    node: id,
                    param,
                    count: s.len(),
                });
            }
            ParamValue::Kernel {
                dims,
                taps,
                weights,
            } if !(1..=3).contains(dims)
                || taps % 2 == 0
                || *taps > grotto_runtime::codec::MAX_KERNEL_TAPS
                || weights.len() != usize::from(*taps).pow(u32::from(*dims)) =>
            {
                errors.push(GraphError::BadKernel {
                    node: id,
                    param,
                    dims: *dims,
                    taps: *taps,
                    weights: weights.len(),
                });
            }
            ParamValue::Kernel { weights, .. } if weights.iter().any(|w| out_of_range(*w)) => {
                let value = weights
                    .iter()
                    .copied()
                    .find(|w| out_of_range(*w))
                    .unwrap_or(0.0);
                errors.push(GraphError::OutOfRange {
                    node: id,
                    param,
                    value,
                    min: p.min,
                    max: p.max,
                });
            }
            _ => {}
        }
    }
}

/// Every problem in the whole graph (the editor shows them all), cycles first.
pub fn validate(graph: &Graph) -> Vec<GraphError> {
    let mut errors = Vec::new();
    if let Some(node) = find_cycle(graph) {
        errors.push(GraphError::Cycle { node });
    }
    for id in graph.nodes.keys() {
        check_node(graph, *id, &mut errors);
    }
    for o in &graph.outputs {
        if !graph.nodes.contains_key(&o.node) {
            errors.push(GraphError::MissingOutputNode {
                name: o.name.clone(),
                node: o.node,
            });
        }
    }
    errors
}
