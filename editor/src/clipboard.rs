//! Copy and paste as text: the selection is written as a project file (graph-core's format) so a
//! piece of graph can be pasted into another editor, a chat or a text file and back. Pasting
//! gives every node a fresh id, keeps the links between pasted nodes, and is one undo step.

use std::collections::{BTreeMap, BTreeSet};

use grotto_graph::{Edit, Graph, NodeId, project};

/// The selection as project text (links inside the selection only; no outputs).
pub fn copy_text(graph: &Graph, selection: &[NodeId]) -> String {
    let keep: BTreeSet<NodeId> = selection.iter().copied().collect();
    let mut sub = Graph::new();
    sub.size = graph.size;
    for id in &keep {
        if let Some(n) = graph.nodes.get(id) {
            sub.insert(*id, n.clone());
        }
    }
    for l in &graph.links {
        if keep.contains(&l.from) && keep.contains(&l.to) {
            sub.connect(l.from, l.to, l.input);
        }
    }
    project::to_string(&sub)
}

/// The edit that pastes project text into `graph`, offset by `offset` canvas units, and the ids
/// the pasted nodes get. Errors are the parser's message, for the status line.
pub fn paste_edit(
    graph: &Graph,
    text: &str,
    offset: [f32; 2],
) -> Result<(Edit, Vec<NodeId>), String> {
    let loaded = project::from_str(text, "clipboard").map_err(|e| e.to_string())?;
    let pasted = loaded.graph;
    if pasted.nodes.is_empty() {
        return Err("the clipboard holds no nodes".into());
    }
    let mut next = graph.next_id().0;
    let mut ids = BTreeMap::new();
    let mut edits = Vec::new();
    for (old, node) in &pasted.nodes {
        let id = NodeId(next);
        next = next.saturating_add(1);
        ids.insert(*old, id);
        let mut node = node.clone();
        node.pos = [node.pos[0] + offset[0], node.pos[1] + offset[1]];
        edits.push(Edit::AddNode { id: Some(id), node });
    }
    for l in &pasted.links {
        if let (Some(from), Some(to)) = (ids.get(&l.from), ids.get(&l.to)) {
            edits.push(Edit::Connect {
                from: *from,
                to: *to,
                input: l.input,
            });
        }
    }
    Ok((Edit::Batch(edits), ids.into_values().collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::Document;

    #[test]
    fn copy_then_paste_duplicates_nodes_and_inner_links() {
        let mut doc = Document::starter();
        let before = doc.graph.clone();
        let all: Vec<NodeId> = doc.graph.nodes.keys().copied().collect();
        let text = copy_text(&doc.graph, &all);
        let (edit, new) = paste_edit(&doc.graph, &text, [40.0, 40.0]).unwrap();
        doc.apply(edit).unwrap();
        assert_eq!(new.len(), all.len());
        assert_eq!(doc.graph.nodes.len(), 2 * all.len());
        assert_eq!(doc.graph.links.len(), 2 * before.links.len());
        assert!(doc.undo());
        assert_eq!(doc.graph, before);
        assert!(paste_edit(&doc.graph, "not json", [0.0, 0.0]).is_err());
    }
}
