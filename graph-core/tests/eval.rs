//! The cached evaluator: previews through the runtime, cache counters, cancellation, progress.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use std::sync::atomic::AtomicBool;

use grotto_graph::*;
use grotto_runtime::{Executor, Value};

/// perlin → blur → gradient, and voronoi on the side; `add(perlin, voronoi)` as a second output.
fn chain() -> (Graph, [NodeId; 5]) {
    let mut g = Graph::new();
    g.size = Size::d2(128, 128);
    let noise = g.add(Node::new("perlin"));
    let blur = g.add(Node::new("blur"));
    let colour = g.add(Node::new("gradient"));
    let cells = g.add(Node::new("voronoi"));
    let sum = g.add(Node::new("add"));
    g.connect(noise, blur, 0);
    g.connect(blur, colour, 0);
    g.connect(noise, sum, 0);
    g.connect(cells, sum, 1);
    g.outputs.push(Output {
        name: "colour".into(),
        node: colour,
    });
    g.outputs.push(Output {
        name: "sum".into(),
        node: sum,
    });
    (g, [noise, blur, colour, cells, sum])
}

fn eval(e: &mut Evaluator, g: &Graph, node: NodeId, preview: Option<u32>) -> Evaluation {
    e.evaluate(g, node, preview, None, &mut |_, _| {}).unwrap()
}

#[test]
fn a_preview_is_what_the_full_program_computes() {
    let (g, [_, _, colour, ..]) = chain();
    let mut e = Evaluator::default();
    let preview = eval(&mut e, &g, colour, None);
    let full = compile(&g).unwrap();
    let outputs = Executor::new().run(&full.program).unwrap();
    assert_eq!(*preview.value, outputs[0]);
}

#[test]
fn changing_one_parameter_recomputes_only_that_node_and_what_depends_on_it() {
    let (mut g, [noise, blur, colour, cells, sum]) = chain();
    let mut e = Evaluator::default();
    eval(&mut e, &g, colour, Some(64));
    assert_eq!(e.stats().computed, 3);
    assert_eq!(e.stats().hits, 0);
    // Everything again: all from the cache.
    e.reset_stats();
    eval(&mut e, &g, colour, Some(64));
    assert_eq!(
        (e.stats().computed, e.stats().hits),
        (0, 1),
        "the output itself is cached"
    );
    // The blur's radius changes: blur and gradient run again, perlin does not.
    g.nodes
        .get_mut(&blur)
        .unwrap()
        .params
        .insert("radius".into(), ParamValue::Num(0.05));
    e.reset_stats();
    eval(&mut e, &g, colour, Some(64));
    assert_eq!(e.stats().computed, 2);
    assert_eq!(e.stats().hits, 1, "perlin came from the cache");
    // A sibling subgraph shares perlin.
    e.reset_stats();
    eval(&mut e, &g, sum, Some(64));
    assert_eq!((e.stats().computed, e.stats().hits), (2, 1));
    // A parameter change that quantises to the same stored value is not a change.
    let before = e.stats();
    let persistence = registry()
        .get("perlin")
        .unwrap()
        .param("persistence")
        .unwrap();
    let stored = quantised(persistence.def, &ParamValue::Num(0.5)).unwrap();
    g.nodes
        .get_mut(&noise)
        .unwrap()
        .params
        .insert("persistence".into(), stored);
    eval(&mut e, &g, sum, Some(64));
    assert_eq!(e.stats().computed, before.computed);
    // A different preview size is a different result.
    e.reset_stats();
    eval(&mut e, &g, cells, Some(32));
    assert_eq!(e.stats().computed, 1);
}

#[test]
fn previews_run_at_the_preview_size() {
    let (g, [_, _, colour, ..]) = chain();
    let mut e = Evaluator::default();
    let v = eval(&mut e, &g, colour, Some(32));
    let Value::Field(f) = &*v.value else { panic!() };
    assert_eq!((f.shape().width(), f.shape().height()), (32, 32));
}

#[test]
fn cancellation_stops_the_evaluation_and_progress_is_reported() {
    let (g, [_, _, colour, ..]) = chain();
    let mut e = Evaluator::default();
    let cancel = AtomicBool::new(true);
    let r = e.evaluate(&g, colour, None, Some(&cancel), &mut |_, _| {});
    assert_eq!(r.unwrap_err(), EvalError::Cancelled);
    let mut calls = Vec::new();
    e.evaluate(&g, colour, None, None, &mut |done, total| {
        calls.push((done, total))
    })
    .unwrap();
    assert!(!calls.is_empty());
    assert_eq!(calls.last().map(|(d, t)| d == t), Some(true));
}

#[test]
fn the_thread_count_never_changes_a_result() {
    let (g, [.., sum]) = chain();
    let one = Evaluator::new(1 << 30, 1)
        .evaluate(&g, sum, None, None, &mut |_, _| {})
        .unwrap();
    let two = Evaluator::new(1 << 30, 2)
        .evaluate(&g, sum, None, None, &mut |_, _| {})
        .unwrap();
    assert_eq!(one.value, two.value);
}

#[test]
fn a_small_budget_evicts_old_results() {
    let (g, [_, _, colour, ..]) = chain();
    let mut e = Evaluator::new(100_000, 1);
    eval(&mut e, &g, colour, None);
    assert!(e.stats().evicted > 0);
}

#[test]
fn errors_name_the_node() {
    let (mut g, [noise, _, colour, ..]) = chain();
    g.nodes
        .get_mut(&noise)
        .unwrap()
        .params
        .insert("octaves".into(), ParamValue::Num(100.0));
    let err = Evaluator::default()
        .evaluate(&g, colour, None, None, &mut |_, _| {})
        .unwrap_err();
    assert!(matches!(err, EvalError::Graph(GraphError::OutOfRange { node, .. }) if node == noise));
}
