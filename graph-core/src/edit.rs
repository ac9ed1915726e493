//! Edit commands with undo and redo.
//!
//! Every change the editor makes to a graph is an [`Edit`]; [`History::apply`] performs it and
//! records its inverse, so undo restores the graph exactly (node ids, links, outputs and their
//! order included). Continuous edits — dragging a slider or a node — carry a gesture id; consecutive
//! edits of the same target with the same gesture coalesce into one undo step, which goes back to
//! the value before the gesture began. Edits are checked before they are applied: an edit that
//! names a missing node or pin changes nothing and returns an error.

use crate::model::{Graph, Link, Node, NodeId, Output, Size};
use crate::registry::registry;
use crate::value::ParamValue;

/// One change to a graph.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Adds `node` under `id` (`None` = a fresh id).
    AddNode {
        id: Option<NodeId>,
        node: Node,
    },
    /// Removes a node with its links and outputs.
    RemoveNode {
        id: NodeId,
    },
    /// Links `from`'s output into input `input` of `to`, replacing any link there.
    Connect {
        from: NodeId,
        to: NodeId,
        input: u8,
    },
    Disconnect {
        to: NodeId,
        input: u8,
    },
    /// Sets (`Some`) or resets to default (`None`) a parameter.
    SetParam {
        node: NodeId,
        param: String,
        value: Option<ParamValue>,
    },
    MoveNode {
        node: NodeId,
        pos: [f32; 2],
    },
    Rename {
        node: NodeId,
        name: Option<String>,
    },
    /// A generator's own size (`None` = the graph's).
    SetNodeSize {
        node: NodeId,
        size: Option<Size>,
    },
    SetGraphSize {
        size: Size,
    },
    AddOutput {
        index: usize,
        output: Output,
    },
    RemoveOutput {
        index: usize,
    },
    /// Several edits as one undo step (paste, duplicate, delete selection).
    Batch(Vec<Edit>),
}

/// Why an edit was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EditError {
    #[error("no node {0}")]
    NoNode(NodeId),
    #[error("node {0} already exists")]
    NodeExists(NodeId),
    #[error("node {node} has no input {input}")]
    NoInput { node: NodeId, input: u8 },
    #[error("node {0} cannot feed itself")]
    SelfLink(NodeId),
    #[error("no output {0}")]
    NoOutput(usize),
}

/// Applies `edit` and returns its inverse; on error the graph is unchanged.
pub fn apply(graph: &mut Graph, edit: &Edit) -> Result<Edit, EditError> {
    let node_mut = |g: &mut Graph, id: NodeId| {
        g.nodes
            .get_mut(&id)
            .ok_or(EditError::NoNode(id))
            .map(|_| ())
    };
    Ok(match edit {
        Edit::AddNode { id, node } => {
            let id = id.unwrap_or_else(|| graph.next_id());
            if graph.nodes.contains_key(&id) {
                return Err(EditError::NodeExists(id));
            }
            graph.insert(id, node.clone());
            Edit::RemoveNode { id }
        }
        Edit::RemoveNode { id } => {
            let (node, links, outputs) = graph.remove(*id).ok_or(EditError::NoNode(*id))?;
            let mut restore = vec![Edit::AddNode {
                id: Some(*id),
                node,
            }];
            restore.extend(links.into_iter().map(|l| Edit::Connect {
                from: l.from,
                to: l.to,
                input: l.input,
            }));
            restore.extend(
                outputs
                    .into_iter()
                    .map(|(index, output)| Edit::AddOutput { index, output }),
            );
            Edit::Batch(restore)
        }
        Edit::Connect { from, to, input } => {
            if from == to {
                return Err(EditError::SelfLink(*from));
            }
            if !graph.nodes.contains_key(from) {
                return Err(EditError::NoNode(*from));
            }
            let node = graph.nodes.get(to).ok_or(EditError::NoNode(*to))?;
            // Unknown operators keep their links (they came from a file); known ones must have the pin.
            if let Some(info) = registry().get(&node.op)
                && usize::from(*input) >= info.inputs.len()
            {
                return Err(EditError::NoInput {
                    node: *to,
                    input: *input,
                });
            }
            match graph.connect(*from, *to, *input) {
                Some(old) => Edit::Connect {
                    from: old.from,
                    to: old.to,
                    input: old.input,
                },
                None => Edit::Disconnect {
                    to: *to,
                    input: *input,
                },
            }
        }
        Edit::Disconnect { to, input } => {
            node_mut(graph, *to)?;
            match graph.disconnect(*to, *input) {
                Some(Link { from, to, input }) => Edit::Connect { from, to, input },
                None => Edit::Batch(Vec::new()),
            }
        }
        Edit::SetParam { node, param, value } => {
            let n = graph.nodes.get_mut(node).ok_or(EditError::NoNode(*node))?;
            let old = match value {
                Some(v) => n.params.insert(param.clone(), v.clone()),
                None => n.params.remove(param),
            };
            Edit::SetParam {
                node: *node,
                param: param.clone(),
                value: old,
            }
        }
        Edit::MoveNode { node, pos } => {
            let n = graph.nodes.get_mut(node).ok_or(EditError::NoNode(*node))?;
            let old = std::mem::replace(&mut n.pos, *pos);
            Edit::MoveNode {
                node: *node,
                pos: old,
            }
        }
        Edit::Rename { node, name } => {
            let n = graph.nodes.get_mut(node).ok_or(EditError::NoNode(*node))?;
            let old = std::mem::replace(&mut n.name, name.clone());
            Edit::Rename {
                node: *node,
                name: old,
            }
        }
        Edit::SetNodeSize { node, size } => {
            let n = graph.nodes.get_mut(node).ok_or(EditError::NoNode(*node))?;
            let old = std::mem::replace(&mut n.size, *size);
            Edit::SetNodeSize {
                node: *node,
                size: old,
            }
        }
        Edit::SetGraphSize { size } => {
            let old = std::mem::replace(&mut graph.size, *size);
            Edit::SetGraphSize { size: old }
        }
        Edit::AddOutput { index, output } => {
            let index = (*index).min(graph.outputs.len());
            graph.outputs.insert(index, output.clone());
            Edit::RemoveOutput { index }
        }
        Edit::RemoveOutput { index } => {
            if *index >= graph.outputs.len() {
                return Err(EditError::NoOutput(*index));
            }
            let output = graph.outputs.remove(*index);
            Edit::AddOutput {
                index: *index,
                output,
            }
        }
        Edit::Batch(edits) => {
            let mut inverses = Vec::with_capacity(edits.len());
            for e in edits {
                match apply(graph, e) {
                    Ok(inv) => inverses.push(inv),
                    Err(err) => {
                        // Roll back what this batch already did, so a failed batch changes nothing.
                        for inv in inverses.iter().rev() {
                            let _ = apply(graph, inv);
                        }
                        return Err(err);
                    }
                }
            }
            inverses.reverse();
            Edit::Batch(inverses)
        }
    })
}

/// Gives every `AddNode { id: None }` the id it will get, in order.
fn resolve_ids(edit: &mut Edit, next: &mut NodeId) {
    match edit {
        Edit::AddNode { id, .. } => {
            let chosen = id.unwrap_or(*next);
            *id = Some(chosen);
            if chosen >= *next {
                *next = NodeId(chosen.0.saturating_add(1));
            }
        }
        Edit::Batch(edits) => {
            for e in edits {
                resolve_ids(e, next);
            }
        }
        _ => {}
    }
}

/// What a gesture edits, for coalescing.
fn target(edit: &Edit) -> Option<(NodeId, Option<&str>)> {
    match edit {
        Edit::SetParam { node, param, .. } => Some((*node, Some(param.as_str()))),
        Edit::MoveNode { node, .. } => Some((*node, None)),
        _ => None,
    }
}

struct Step {
    /// Applying this undoes the step.
    inverse: Edit,
    /// Applying this redoes it.
    forward: Edit,
    gesture: Option<u64>,
}

/// Undo and redo stacks over a graph's edits.
#[derive(Default)]
pub struct History {
    undo: Vec<Step>,
    redo: Vec<Step>,
    /// Bumped on every change, so "unsaved changes" is `revision != saved_revision`.
    revision: u64,
}

impl std::fmt::Debug for History {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("History")
            .field("undo", &self.undo.len())
            .field("redo", &self.redo.len())
            .field("revision", &self.revision)
            .finish()
    }
}

impl History {
    pub fn new() -> Self {
        Self::default()
    }

    /// Applies an edit as a new undo step.
    pub fn apply(&mut self, graph: &mut Graph, edit: Edit) -> Result<(), EditError> {
        self.apply_gesture(graph, edit, None)
    }

    /// Applies an edit that is part of a continuous gesture (a drag): consecutive edits of the
    /// same parameter or node position with the same `gesture` become one undo step.
    pub fn apply_gesture(
        &mut self,
        graph: &mut Graph,
        mut edit: Edit,
        gesture: Option<u64>,
    ) -> Result<(), EditError> {
        // Redo must recreate the same ids, so fresh ids are fixed before the edit is recorded.
        resolve_ids(&mut edit, &mut graph.next_id());
        let inverse = apply(graph, &edit)?;
        self.revision += 1;
        self.redo.clear();
        if let (Some(g), Some(last)) = (gesture, self.undo.last_mut())
            && last.gesture == Some(g)
            && target(&last.forward).is_some()
            && target(&last.forward) == target(&edit)
        {
            last.forward = edit;
            return Ok(());
        }
        self.undo.push(Step {
            inverse,
            forward: edit,
            gesture,
        });
        Ok(())
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Undoes the last step; `false` if there was none.
    pub fn undo(&mut self, graph: &mut Graph) -> bool {
        let Some(step) = self.undo.pop() else {
            return false;
        };
        // Inverses were recorded against the graph they apply to, so they cannot fail.
        let _ = apply(graph, &step.inverse);
        self.revision += 1;
        self.redo.push(step);
        true
    }

    /// Redoes the last undone step; `false` if there was none.
    pub fn redo(&mut self, graph: &mut Graph) -> bool {
        let Some(mut step) = self.redo.pop() else {
            return false;
        };
        match apply(graph, &step.forward) {
            Ok(inverse) => step.inverse = inverse,
            Err(_) => return false,
        }
        self.revision += 1;
        self.undo.push(step);
        true
    }

    /// A number that changes with every edit, undo and redo.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (Graph, NodeId, NodeId) {
        let mut g = Graph::new();
        let a = g.add(Node::new("perlin"));
        let b = g.add(Node::new("invert").at(200.0, 0.0));
        g.connect(a, b, 0);
        g.outputs.push(Output {
            name: "out".into(),
            node: b,
        });
        (g, a, b)
    }

    #[test]
    fn every_edit_undoes_exactly() {
        let (mut g, a, b) = sample();
        let original = g.clone();
        let mut h = History::new();
        let edits = vec![
            Edit::AddNode {
                id: None,
                node: Node::new("voronoi"),
            },
            Edit::Connect {
                from: a,
                to: b,
                input: 0,
            },
            Edit::Disconnect { to: b, input: 0 },
            Edit::SetParam {
                node: a,
                param: "octaves".into(),
                value: Some(ParamValue::Num(3.0)),
            },
            Edit::SetParam {
                node: a,
                param: "octaves".into(),
                value: None,
            },
            Edit::MoveNode {
                node: b,
                pos: [5.0, 6.0],
            },
            Edit::Rename {
                node: a,
                name: Some("base".into()),
            },
            Edit::SetNodeSize {
                node: a,
                size: Some(Size::d2(64, 64)),
            },
            Edit::SetGraphSize {
                size: Size::d2(512, 512),
            },
            Edit::AddOutput {
                index: 0,
                output: Output {
                    name: "x".into(),
                    node: a,
                },
            },
            Edit::RemoveOutput { index: 1 },
            Edit::RemoveNode { id: a },
        ];
        let mut states = vec![g.clone()];
        for e in edits {
            h.apply(&mut g, e).unwrap();
            states.push(g.clone());
        }
        for expected in states.iter().rev().skip(1) {
            assert!(h.undo(&mut g));
            assert_eq!(&g, expected);
        }
        assert!(!h.undo(&mut g));
        assert_eq!(g, original);
        for expected in states.iter().skip(1) {
            assert!(h.redo(&mut g));
            assert_eq!(&g, expected);
        }
    }

    #[test]
    fn drags_coalesce_into_one_step() {
        let (mut g, a, _) = sample();
        let mut h = History::new();
        for i in 0..10 {
            h.apply_gesture(
                &mut g,
                Edit::MoveNode {
                    node: a,
                    pos: [i as f32, 0.0],
                },
                Some(7),
            )
            .unwrap();
        }
        h.apply_gesture(
            &mut g,
            Edit::SetParam {
                node: a,
                param: "seed".into(),
                value: Some(ParamValue::Num(3.0)),
            },
            Some(7),
        )
        .unwrap();
        assert_eq!(h.undo_len(), 2);
        h.undo(&mut g);
        h.undo(&mut g);
        assert_eq!(g.nodes[&a].pos, [0.0, 0.0]);
        // A new gesture id starts a new step.
        h.apply_gesture(
            &mut g,
            Edit::MoveNode {
                node: a,
                pos: [1.0, 0.0],
            },
            Some(8),
        )
        .unwrap();
        h.apply_gesture(
            &mut g,
            Edit::MoveNode {
                node: a,
                pos: [2.0, 0.0],
            },
            Some(9),
        )
        .unwrap();
        assert_eq!(h.undo_len(), 2);
    }

    #[test]
    fn bad_edits_change_nothing() {
        let (mut g, a, b) = sample();
        let before = g.clone();
        let mut h = History::new();
        assert_eq!(
            h.apply(
                &mut g,
                Edit::Connect {
                    from: a,
                    to: b,
                    input: 5
                }
            ),
            Err(EditError::NoInput { node: b, input: 5 })
        );
        assert_eq!(
            h.apply(
                &mut g,
                Edit::Connect {
                    from: a,
                    to: a,
                    input: 0
                }
            ),
            Err(EditError::SelfLink(a))
        );
        assert_eq!(
            h.apply(&mut g, Edit::RemoveNode { id: NodeId(99) }),
            Err(EditError::NoNode(NodeId(99)))
        );
        let batch = Edit::Batch(vec![
            Edit::MoveNode {
                node: a,
                pos: [9.0, 9.0],
            },
            Edit::RemoveNode { id: NodeId(99) },
        ]);
        assert!(h.apply(&mut g, batch).is_err());
        assert_eq!(g, before);
        assert!(!h.can_undo());
    }
}
