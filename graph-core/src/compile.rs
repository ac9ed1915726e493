//! The compiler: graph → bytecode v1, with a source map from instructions to nodes.
//!
//! Only what reaches an output is emitted, in post-order from the outputs (each output in order,
//! each node's inputs in pin order), so the bytes depend on the graph's structure alone, never on
//! node ids or the order of nodes in a file. A node with several consumers is emitted once and
//! `store`d; each further use is a `load`, the last a `take`, which frees the slot; slots are the
//! lowest free number, so they are reused as soon as a value dies. A `size` instruction is written
//! only where the size a generator runs at changes. The walk is iterative (no recursion), so deep
//! chains compile.
//!
//! The result is validated by the runtime itself (shapes, sizes, limits) and a refusal is mapped
//! back to the node that caused it: the compiler never hands out a program the runtime rejects.

use std::collections::{BTreeMap, BTreeSet};

use grotto_runtime::encode::ParamValue as RtParam;
use grotto_runtime::{Encoder, Limits, Program, ValidatedProgram};

use crate::check::{GraphError, check_node};
use crate::model::{Graph, NodeId, Size};
use crate::value::ParamValue;

/// One instruction's bytes and the node it belongs to (`store`/`load`/`take` belong to the node
/// whose value they move, `size` to the generator that needs it; `output` to the output's node).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Span {
    pub node: NodeId,
    pub start: u32,
    pub end: u32,
}

/// Compiled bytecode and where each node's bytes are.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub bytes: Vec<u8>,
    /// One span per instruction, in order; offsets include the header.
    pub spans: Vec<Span>,
    /// The header's length (magic, version, output count).
    pub header_len: u32,
    /// The validated program, ready to run.
    pub program: ValidatedProgram,
}

impl Compiled {
    /// The node an instruction at byte `offset` belongs to.
    pub fn node_at(&self, offset: u32) -> Option<NodeId> {
        self.spans
            .iter()
            .find(|s| s.start <= offset && offset < s.end)
            .or(self.spans.last())
            .map(|s| s.node)
    }

    /// Raw bytes per node (header excluded).
    pub fn bytes_per_node(&self) -> BTreeMap<NodeId, u32> {
        let mut m = BTreeMap::new();
        for s in &self.spans {
            *m.entry(s.node).or_default() += s.end - s.start;
        }
        m
    }
}

/// What to compile.
#[derive(Clone, Debug, Default)]
pub struct CompileOptions {
    pub limits: Limits,
    /// The nodes to emit as outputs, in order; `None` = the graph's outputs.
    pub roots: Option<Vec<NodeId>>,
    /// Run every generator at its size scaled down so no axis exceeds this (previews).
    pub preview_max: Option<u32>,
}

/// Compiles the graph's outputs with default limits.
pub fn compile(graph: &Graph) -> Result<Compiled, GraphError> {
    compile_with(graph, &CompileOptions::default())
}

enum Task {
    Visit(NodeId),
    Emit(NodeId),
    Output(NodeId),
}

/// Compiles with options.
pub fn compile_with(graph: &Graph, options: &CompileOptions) -> Result<Compiled, GraphError> {
    let roots: Vec<NodeId> = match &options.roots {
        Some(r) => r.clone(),
        None => {
            for o in &graph.outputs {
                if !graph.nodes.contains_key(&o.node) {
                    return Err(GraphError::MissingOutputNode {
                        name: o.name.clone(),
                        node: o.node,
                    });
                }
            }
            graph.outputs.iter().map(|o| o.node).collect()
        }
    };
    if roots.is_empty() {
        return Err(GraphError::NoOutputs);
    }
    let order = reachable_post_order(graph, &roots)?;

    // Check every node that will be emitted.
    let mut errors = Vec::new();
    for id in &order {
        check_node(graph, *id, &mut errors);
    }
    if let Some(e) = errors.into_iter().next() {
        return Err(e);
    }

    // How many times each value is consumed (links from emitted consumers, and outputs).
    let mut uses: BTreeMap<NodeId, u32> = BTreeMap::new();
    for id in &order {
        for from in graph.inputs_of(*id).into_iter().flatten() {
            *uses.entry(from).or_default() += 1;
        }
    }
    for r in &roots {
        *uses.entry(*r).or_default() += 1;
    }

    let mut e = Encoder::new();
    let mut spans = Vec::new();
    let mut emitted: BTreeMap<NodeId, (u8, u32)> = BTreeMap::new(); // node → (slot, remaining uses)
    let mut free_slots: BTreeSet<u8> = (0..=255).collect();
    let mut size: Option<Size> = None;
    let mut tasks: Vec<Task> = roots
        .iter()
        .rev()
        .flat_map(|r| [Task::Output(*r), Task::Visit(*r)])
        .collect();
    let mark = |e: &Encoder, spans: &mut Vec<Span>, node: NodeId, start: usize| {
        spans.push(Span {
            node,
            start: start as u32,
            end: e.len() as u32,
        });
    };
    while let Some(task) = tasks.pop() {
        match task {
            Task::Visit(id) => {
                if let Some((slot, remaining)) = emitted.get_mut(&id) {
                    let start = e.len();
                    *remaining -= 1;
                    if *remaining == 0 {
                        e.take(*slot);
                        free_slots.insert(*slot);
                    } else {
                        e.load(*slot);
                    }
                    mark(&e, &mut spans, id, start);
                    continue;
                }
                tasks.push(Task::Emit(id));
                for from in graph.inputs_of(id).into_iter().rev().flatten() {
                    tasks.push(Task::Visit(from));
                }
            }
            Task::Emit(id) => {
                let Some(node) = graph.nodes.get(&id) else {
                    continue;
                };
                let Some(def) = node.def() else {
                    return Err(GraphError::UnknownOperator {
                        node: id,
                        op: node.op.clone(),
                    });
                };
                if def.sized {
                    let mut s = graph.size_of(id);
                    if let Some(max) = options.preview_max {
                        s = s.preview(max);
                    }
                    if size != Some(s) {
                        let start = e.len();
                        e.size(s.dims, s.size);
                        mark(&e, &mut spans, id, start);
                        size = Some(s);
                    }
                }
                let inputs = graph.inputs_of(id);
                let mut present = 0u8;
                let mut optional = 0;
                for (pin, from) in def.inputs.iter().zip(&inputs) {
                    if pin.optional {
                        if from.is_some() {
                            present |= 1 << optional;
                        }
                        optional += 1;
                    }
                }
                let start = e.len();
                encode_op(&mut e, graph, id, present)?;
                mark(&e, &mut spans, id, start);
                let total = uses.get(&id).copied().unwrap_or(1);
                if total > 1 {
                    let Some(slot) = free_slots.pop_first() else {
                        return Err(GraphError::TooManyShared { node: id });
                    };
                    let start = e.len();
                    e.store(slot);
                    mark(&e, &mut spans, id, start);
                    emitted.insert(id, (slot, total - 1));
                } else {
                    emitted.insert(id, (0, 0));
                }
            }
            Task::Output(id) => {
                let start = e.len();
                e.output();
                mark(&e, &mut spans, id, start);
            }
        }
    }

    let body_len = e.len();
    let bytes = e.finish();
    let header_len = (bytes.len() - body_len) as u32;
    for s in &mut spans {
        s.start += header_len;
        s.end += header_len;
    }
    let program = Program::load(&bytes, &options.limits).map_err(|err| {
        let node = spans
            .iter()
            .find(|s| s.start <= err.offset && err.offset < s.end)
            .or(spans.last())
            .map_or(NodeId(0), |s| s.node);
        GraphError::Runtime { node, source: err }
    })?;
    Ok(Compiled {
        bytes,
        spans,
        header_len,
        program,
    })
}

/// Nodes reachable from `roots`, each after its inputs; refuses a cycle among them.
fn reachable_post_order(graph: &Graph, roots: &[NodeId]) -> Result<Vec<NodeId>, GraphError> {
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        Open,
        Done,
    }
    let mut state: BTreeMap<NodeId, State> = BTreeMap::new();
    let mut order = Vec::new();
    for root in roots {
        let mut stack: Vec<(NodeId, bool)> = vec![(*root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if expanded {
                state.insert(id, State::Done);
                order.push(id);
                continue;
            }
            match state.get(&id) {
                Some(State::Done) => continue,
                Some(State::Open) => return Err(GraphError::Cycle { node: id }),
                None => {}
            }
            if !graph.nodes.contains_key(&id) {
                continue;
            }
            state.insert(id, State::Open);
            stack.push((id, true));
            for from in graph.inputs_of(id).into_iter().rev().flatten() {
                match state.get(&from) {
                    Some(State::Open) => return Err(GraphError::Cycle { node: from }),
                    Some(State::Done) => {}
                    None => stack.push((from, false)),
                }
            }
        }
    }
    Ok(order)
}

/// Writes one node's operator with its parameters (defaults where unset).
fn encode_op(e: &mut Encoder, graph: &Graph, id: NodeId, present: u8) -> Result<(), GraphError> {
    let Some(node) = graph.nodes.get(&id) else {
        return Ok(());
    };
    let Some(def) = node.def() else {
        return Err(GraphError::UnknownOperator {
            node: id,
            op: node.op.clone(),
        });
    };
    let values: Vec<ParamValue> = def
        .params
        .iter()
        .map(|p| {
            node.params
                .get(p.name)
                .cloned()
                .unwrap_or_else(|| ParamValue::default_for(p))
        })
        .collect();
    // Owned storage for the runtime's borrowed parameter forms.
    let stops: Vec<Vec<[f32; 5]>> = values
        .iter()
        .map(|v| match v {
            ParamValue::Stops(s) => s
                .iter()
                .map(|s| [s.at, s.color[0], s.color[1], s.color[2], s.color[3]])
                .collect(),
            _ => Vec::new(),
        })
        .collect();
    let keys: Vec<Vec<[f32; 11]>> = values
        .iter()
        .map(|v| match v {
            ParamValue::Keys(k) => k.iter().map(crate::value::key_lanes).collect(),
            _ => Vec::new(),
        })
        .collect();
    let mut rt = Vec::with_capacity(values.len());
    for (i, (v, p)) in values.iter().zip(def.params).enumerate() {
        rt.push(match v {
            ParamValue::Num(x) => RtParam::Num(*x),
            ParamValue::Rgba(c) => RtParam::Rgba(*c),
            ParamValue::Stops(_) => RtParam::Stops(&stops[i]),
            ParamValue::Kernel {
                dims,
                taps,
                weights,
            } => RtParam::Kernel {
                dims: *dims,
                taps: *taps,
                weights,
            },
            ParamValue::Keys(_) => RtParam::Keys(&keys[i]),
            ParamValue::Text(t) => RtParam::Text(t),
            ParamValue::Raw(_) => {
                return Err(GraphError::BadValue {
                    node: id,
                    param: p.name.to_string(),
                });
            }
        });
    }
    e.op(def, present, &rt).map_err(|err| {
        let param = match err {
            grotto_runtime::EncodeError::ParamShape { param }
            | grotto_runtime::EncodeError::ParamSize { param }
            | grotto_runtime::EncodeError::UnknownChar { param, .. } => {
                def.params.get(usize::from(param)).map_or("?", |p| p.name)
            }
            _ => "?",
        };
        GraphError::BadValue {
            node: id,
            param: param.to_string(),
        }
    })
}
