//! The decompiler: bytecode → graph, the inverse of the compiler.
//!
//! It replays the program on a stack of node ids: each operator becomes a node linked to the nodes
//! it pops, `store`/`load`/`take` move ids, `size` sets the size of the generators that follow, and
//! each `output` becomes a graph output. Parameters equal to their defaults are left unset. For
//! every program the compiler writes, `compile(decompile(b)) == b` (tested on every golden).

use grotto_runtime::ops::Params;
use grotto_runtime::{Instr, Limits, Program};

use crate::model::{Graph, Node, NodeId, Output, Size};
use crate::value::ParamValue;

/// Why bytecode could not become a graph.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecompileError {
    /// The runtime refused the bytes (the message names the byte offset).
    #[error("{0}")]
    Invalid(#[source] grotto_runtime::ValidateError),
}

/// The graph a program encodes. Validates first, so only programs the runtime would run are
/// accepted. Nodes are laid out in columns by their distance from the outputs.
pub fn decompile(bytes: &[u8]) -> Result<Graph, DecompileError> {
    let validated = Program::load(
        bytes,
        &Limits {
            max_width: u32::MAX,
            max_height: u32::MAX,
            max_depth: u32::MAX,
            max_bytes: u64::MAX,
            max_fuel: u64::MAX,
            ..Limits::default()
        },
    )
    .map_err(DecompileError::Invalid)?;
    let p = validated.program();
    let mut g = Graph::new();
    let mut stack: Vec<NodeId> = Vec::new();
    let mut slots: Vec<Option<NodeId>> = vec![None; 256];
    let mut size: Option<Size> = None;
    let mut first_size: Option<Size> = None;
    let mut sized_nodes: Vec<(NodeId, Size)> = Vec::new();
    for instr in &p.instrs {
        match *instr {
            Instr::Size { dims, size: s } => {
                let s = Size { dims, size: s };
                first_size.get_or_insert(s);
                size = Some(s);
            }
            Instr::Store(s) => slots[usize::from(s)] = stack.last().copied(),
            Instr::Load(s) => stack.extend(slots[usize::from(s)]),
            Instr::Take(s) => stack.extend(slots[usize::from(s)].take()),
            Instr::Output => {
                if let Some(id) = stack.pop() {
                    let name = format!("output{}", g.outputs.len());
                    g.outputs.push(Output { name, node: id });
                }
            }
            Instr::Op { present, .. } => {
                let Some(def) = instr.op_def() else { continue };
                let mut node = Node::new(def.name);
                let mut lanes = Params::new(p.params(instr));
                for param in def.params {
                    let value = ParamValue::from_lanes(param, &mut lanes);
                    if crate::value::quantised(param, &ParamValue::default_for(param)).as_ref()
                        != Some(&value)
                    {
                        node.params.insert(param.name.to_string(), value);
                    }
                }
                let (here, count) = def.present_inputs(present);
                let popped = stack.split_off(stack.len().saturating_sub(count));
                let id = g.add(node);
                if def.sized
                    && let Some(s) = size
                {
                    sized_nodes.push((id, s));
                }
                let mut popped = popped.into_iter();
                for (i, here) in here.iter().take(def.inputs.len()).enumerate() {
                    if *here && let Some(from) = popped.next() {
                        g.connect(from, id, i as u8);
                    }
                }
                stack.push(id);
            }
        }
    }
    if let Some(s) = first_size {
        g.size = s;
    }
    for (id, s) in sized_nodes {
        if s != g.size
            && let Some(n) = g.nodes.get_mut(&id)
        {
            n.size = Some(s);
        }
    }
    layout(&mut g);
    Ok(g)
}

/// Columns by longest distance to an output (outputs on the right), rows in id order.
fn layout(g: &mut Graph) {
    let ids: Vec<NodeId> = g.nodes.keys().copied().collect();
    let mut depth: std::collections::BTreeMap<NodeId, u32> =
        ids.iter().map(|id| (*id, 0)).collect();
    // Ids are in emission order (inputs before consumers), so one backwards pass settles depths.
    for id in ids.iter().rev() {
        let d = depth.get(id).copied().unwrap_or(0);
        for from in g.inputs_of(*id).into_iter().flatten() {
            let e = depth.entry(from).or_default();
            *e = (*e).max(d + 1);
        }
    }
    let mut rows: std::collections::BTreeMap<u32, f32> = std::collections::BTreeMap::new();
    for id in ids {
        let d = depth.get(&id).copied().unwrap_or(0);
        let row = rows.entry(d).or_default();
        if let Some(n) = g.nodes.get_mut(&id) {
            n.pos = [-(d as f32) * 220.0, *row];
        }
        *row += 140.0;
    }
}
