//! The compiler and decompiler: round trips, determinism, sharing, and validation errors that
//! name their node.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use grotto_graph::*;
use grotto_runtime::{Executor, Kind, OPS};

/// A graph with one node per operator at its defaults, fed by generators (volumes in 3D),
/// each as an output — the same programs the runtime's goldens use, built as graphs.
fn per_operator_graphs() -> Vec<(String, Graph)> {
    let mut out = Vec::new();
    for def in &OPS {
        let mut best = None;
        for size in [Size::d2(32, 32), Size::d3(16, 16, 16)] {
            let mut g = Graph::new();
            g.size = if def
                .inputs
                .iter()
                .any(|i| i.kind == Kind::Cube && !i.optional)
                || def.output == Kind::Cube
            {
                Size::d2(16, 16)
            } else {
                size
            };
            let id = g.add(Node::new(def.name));
            for (k, input) in def.inputs.iter().enumerate() {
                if input.optional && k % 2 == 1 {
                    continue;
                }
                let f = feeder(&mut g, input.kind, k);
                g.connect(f, id, k as u8);
            }
            g.outputs.push(Output {
                name: "out".into(),
                node: id,
            });
            if compile(&g).is_ok() {
                best = Some(g);
                break;
            }
        }
        let g = best.unwrap_or_else(|| panic!("{}: no graph compiles", def.name));
        out.push((def.name.to_string(), g));
    }
    out
}

/// A node giving a value of `kind` for input `k`: a generator for fields, the sky for cube maps, a
/// terrain (2D graphs) or marching cubes (3D) for meshes, and for scene parts the first operator
/// of the list that makes the kind, its required inputs fed the same way.
fn feeder(g: &mut Graph, kind: Kind, k: usize) -> NodeId {
    let generator = ["perlin", "voronoi", "midpoint"][k % 3];
    match kind {
        Kind::Cube => g.add(Node::new("sky")),
        Kind::Field => g.add(Node::new(generator)),
        Kind::Mesh => {
            let mesher = if g.size.dims == 3 {
                "marching_cubes"
            } else {
                "terrain"
            };
            let field = g.add(Node::new(generator));
            let mesh = g.add(Node::new(mesher));
            g.connect(field, mesh, 0);
            mesh
        }
        _ => {
            let maker = OPS.iter().find(|o| o.output == kind).unwrap();
            let id = g.add(Node::new(maker.name));
            for (i, input) in maker.inputs.iter().enumerate() {
                if !input.optional {
                    let f = feeder(g, input.kind, i);
                    g.connect(f, id, i as u8);
                }
            }
            id
        }
    }
}

#[test]
fn compile_decompile_compile_is_identical_for_every_operator() {
    for (name, g) in per_operator_graphs() {
        let a = compile(&g).unwrap();
        let back = decompile(&a.bytes).unwrap();
        let b = compile(&back).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(a.bytes, b.bytes, "{name}");
    }
}

/// Every golden program of the runtime (`runtime/tests/goldens/programs.bin`: length-prefixed
/// name and bytes) decompiles to a graph that compiles back to the same bytes.
#[test]
fn compile_decompile_is_the_identity_on_every_runtime_golden() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../runtime/tests/goldens/programs.bin"
    );
    let packed = std::fs::read(path).unwrap();
    let next = |at: &mut usize| {
        let len = u32::from_le_bytes(packed[*at..*at + 4].try_into().unwrap()) as usize;
        *at += 4 + len;
        packed[*at - len..*at].to_vec()
    };
    let (mut at, mut count) = (0, 0);
    while at < packed.len() {
        let name = String::from_utf8(next(&mut at)).unwrap();
        let bytes = next(&mut at);
        let graph = decompile(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            compile(&graph)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .bytes,
            bytes,
            "{name}"
        );
        count += 1;
    }
    assert!(count >= OPS.len(), "only {count} golden programs");
}

/// A DAG with sharing, several outputs, a node used twice by one consumer, and two sizes.
fn shared_graph() -> (Graph, [NodeId; 6]) {
    let mut g = Graph::new();
    g.size = Size::d2(64, 64);
    let noise = g.add(Node::new("perlin").with("octaves", 4.0));
    let cells = g.add(
        Node::new("voronoi")
            .with("count", 9.0)
            .sized(Size::d2(64, 64)),
    );
    let sum = g.add(Node::new("add"));
    let twice = g.add(Node::new("multiply"));
    let colour = g.add(Node::new("gradient"));
    let small = g.add(Node::new("white_noise").sized(Size::d2(16, 16)));
    g.connect(noise, sum, 0);
    g.connect(cells, sum, 1);
    g.connect(sum, twice, 0);
    g.connect(sum, twice, 1);
    g.connect(twice, colour, 0);
    g.outputs.push(Output {
        name: "colour".into(),
        node: colour,
    });
    g.outputs.push(Output {
        name: "height".into(),
        node: sum,
    });
    g.outputs.push(Output {
        name: "noise".into(),
        node: small,
    });
    (g, [noise, cells, sum, twice, colour, small])
}

#[test]
fn shared_nodes_use_slots_and_round_trip() {
    let (g, [_, _, sum, ..]) = shared_graph();
    let c = compile(&g).unwrap();
    let text = grotto_runtime::disasm::disassemble(c.program.program());
    // `sum` feeds two inputs of `twice` and an output: one store, then load, take.
    assert_eq!(text.matches("store 0").count(), 1, "{text}");
    assert_eq!(text.matches("load 0").count(), 1, "{text}");
    assert_eq!(text.matches("take 0").count(), 1, "{text}");
    // Redundant sizes are not written: cells has the graph's size.
    assert_eq!(text.matches("size2").count(), 2, "{text}");
    assert!(c.bytes_per_node()[&sum] > 0);
    let back = decompile(&c.bytes).unwrap();
    assert_eq!(compile(&back).unwrap().bytes, c.bytes);
    assert_eq!(back.outputs.len(), 3);
    let out = Executor::new().run(&c.program).unwrap();
    assert_eq!(out.len(), 3);
    assert_eq!(out[2].field().unwrap().shape().width(), 16);
}

#[test]
fn the_same_graph_gives_the_same_bytes_whatever_the_node_ids_or_order() {
    let (g, ids) = shared_graph();
    let reference = compile(&g).unwrap().bytes;
    // Rebuild with ids in reverse order and extra dead nodes in between.
    let mut h = Graph::new();
    h.size = g.size;
    let mut map = std::collections::BTreeMap::new();
    for id in ids.iter().rev() {
        h.add(Node::new("constant"));
        map.insert(*id, h.add(g.nodes[id].clone()));
    }
    for l in g.links.iter().rev() {
        h.connect(map[&l.from], map[&l.to], l.input);
    }
    for o in &g.outputs {
        h.outputs.push(Output {
            name: o.name.clone(),
            node: map[&o.node],
        });
    }
    assert_eq!(compile(&h).unwrap().bytes, reference);
}

#[test]
fn dead_nodes_are_not_emitted() {
    let (mut g, _) = shared_graph();
    let before = compile(&g).unwrap().bytes.len();
    let dead = g.add(Node::new("perlin"));
    let dead2 = g.add(Node::new("invert"));
    g.connect(dead, dead2, 0);
    assert_eq!(compile(&g).unwrap().bytes.len(), before);
}

fn error_of(g: &Graph) -> GraphError {
    compile(g).map(|_| ()).unwrap_err()
}

#[test]
fn each_validation_error_names_its_node() {
    // Cycle.
    let mut g = Graph::new();
    let a = g.add(Node::new("invert"));
    let b = g.add(Node::new("invert"));
    g.connect(a, b, 0);
    g.connect(b, a, 0);
    g.outputs.push(Output {
        name: "o".into(),
        node: b,
    });
    assert!(matches!(error_of(&g), GraphError::Cycle { node } if node == a || node == b));
    assert!(find_cycle(&g).is_some());

    // Missing input.
    let mut g = Graph::new();
    let inv = g.add(Node::new("invert"));
    g.outputs.push(Output {
        name: "o".into(),
        node: inv,
    });
    assert_eq!(
        error_of(&g),
        GraphError::MissingInput {
            node: inv,
            input: "in".into()
        }
    );

    // Type mismatch: a field into a cube input.
    let mut g = Graph::new();
    let n = g.add(Node::new("perlin"));
    let sun = g.add(Node::new("sun"));
    g.connect(n, sun, 0);
    g.outputs.push(Output {
        name: "o".into(),
        node: sun,
    });
    assert!(
        matches!(error_of(&g), GraphError::TypeMismatch { node, expected: Kind::Cube, found: Kind::Field, .. } if node == sun)
    );

    // Out of range, NaN, the wrong kind of value, unknown operator.
    for (value, is) in [
        (ParamValue::Num(99.0), "range"),
        (ParamValue::Num(f32::NAN), "finite"),
        (ParamValue::Num(f32::INFINITY), "finite"),
        (ParamValue::Rgba([0.0; 4]), "kind"),
    ] {
        let mut g = Graph::new();
        let p = g.add(Node::new("perlin").with("octaves", value));
        g.outputs.push(Output {
            name: "o".into(),
            node: p,
        });
        let e = error_of(&g);
        assert_eq!(e.node(), Some(p));
        match is {
            "range" => assert!(matches!(e, GraphError::OutOfRange { .. }), "{e}"),
            "finite" => assert!(matches!(e, GraphError::NotFinite { .. }), "{e}"),
            _ => assert!(matches!(e, GraphError::BadValue { .. }), "{e}"),
        }
    }
    let mut g = Graph::new();
    let u = g.add(Node::new("teleport"));
    g.outputs.push(Output {
        name: "o".into(),
        node: u,
    });
    assert_eq!(
        error_of(&g),
        GraphError::UnknownOperator {
            node: u,
            op: "teleport".into()
        }
    );

    // Shapes the runtime refuses: two sizes into one add, named at the add.
    let mut g = Graph::new();
    let x = g.add(Node::new("perlin").sized(Size::d2(32, 32)));
    let y = g.add(Node::new("perlin").sized(Size::d2(64, 64)));
    let sum = g.add(Node::new("add"));
    g.connect(x, sum, 0);
    g.connect(y, sum, 1);
    g.outputs.push(Output {
        name: "o".into(),
        node: sum,
    });
    let e = error_of(&g);
    assert!(
        matches!(e, GraphError::Runtime { node, .. } if node == sum),
        "{e}"
    );

    // No outputs.
    assert_eq!(error_of(&Graph::new()), GraphError::NoOutputs);
}

#[test]
fn a_100000_node_chain_compiles_and_its_cycle_is_found_without_recursion() {
    let mut g = Graph::new();
    g.size = Size::d2(1, 1);
    let first = g.add(Node::new("constant"));
    let mut last = first;
    for _ in 0..100_000 {
        let n = g.add(Node::new("invert"));
        g.connect(last, n, 0);
        last = n;
    }
    g.outputs.push(Output {
        name: "o".into(),
        node: last,
    });
    let c = compile(&g).unwrap();
    assert_eq!(c.spans.len(), 100_000 + 3);
    // The size map is linear: each byte is coded once and each span finishes the coder once
    // (packing every prefix again took over a minute here), and it still adds up to lzma-rs's
    // size of the whole program.
    let (map, work) = size_map_counted(&c);
    assert_eq!(work.bytes_coded, c.bytes.len() as u64);
    assert_eq!(work.sizes_taken, c.spans.len() as u64 + 2);
    assert_eq!(map.total_packed, sizemap::packed_len(&c.bytes));
    let packed: i64 = map.nodes.values().map(|b| b.packed).sum();
    let header = sizemap::packed_len(&c.bytes[..c.header_len as usize]);
    assert_eq!(packed + i64::from(header), i64::from(map.total_packed));
    // Close the loop: constant has no input, so make the first invert read the last.
    let second = NodeId(first.0 + 1);
    g.connect(last, second, 0);
    assert!(find_cycle(&g).is_some());
    assert!(matches!(error_of(&g), GraphError::Cycle { .. }));
}

#[test]
fn quantised_values_are_what_runs() {
    let perlin = registry().get("perlin").unwrap();
    let p = perlin.param("persistence").unwrap();
    let q = quantised(p.def, &ParamValue::Num(0.3)).unwrap();
    // A graph with the raw value and one with the quantised value compile to the same bytes.
    let build = |v: ParamValue| {
        let mut g = Graph::new();
        let n = g.add(Node::new("perlin").with("persistence", v));
        g.outputs.push(Output {
            name: "o".into(),
            node: n,
        });
        compile(&g).unwrap().bytes
    };
    assert_eq!(build(ParamValue::Num(0.3)), build(q));
}

#[test]
fn size_map_adds_up() {
    let (g, ids) = shared_graph();
    let c = compile(&g).unwrap();
    let m = size_map(&c);
    let raw: u32 = m.nodes.values().map(|b| b.raw).sum();
    assert_eq!(raw + m.header_raw, m.total_raw);
    assert_eq!(m.total_raw as usize, c.bytes.len());
    let packed: i64 = m.nodes.values().map(|b| b.packed).sum();
    assert!(packed > 0 && (m.total_packed as i64) >= packed);
    for id in ids {
        assert!(m.nodes.contains_key(&id), "{id} has no size entry");
    }
    assert_eq!(
        m.nodes,
        packed_by_prefixes(&c),
        "the streaming map is the definition's"
    );
}

/// The size map by its definition: lzma-rs packs every prefix, each span is charged the growth.
fn packed_by_prefixes(c: &Compiled) -> std::collections::BTreeMap<NodeId, NodeBytes> {
    let mut map = std::collections::BTreeMap::<NodeId, NodeBytes>::new();
    let mut before = i64::from(sizemap::packed_len(&c.bytes[..c.header_len as usize]));
    for s in &c.spans {
        let after = i64::from(sizemap::packed_len(&c.bytes[..s.end as usize]));
        let e = map.entry(s.node).or_default();
        e.raw += s.end - s.start;
        e.packed += after - before;
        before = after;
    }
    map
}

#[test]
fn every_samples_size_map_is_the_definitions() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let g = project::load(&path).unwrap().graph;
        let c = compile(&g).unwrap();
        assert_eq!(
            size_map(&c).nodes,
            packed_by_prefixes(&c),
            "{}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 10, "{n} samples");
}

mod random_graphs {
    use super::*;
    use proptest::prelude::*;

    /// Random DAGs of field operators: each node picks an operator taking fields and links each
    /// required input to an earlier node (or to a fresh generator), all at one size.
    fn build(choices: &[(u8, u8, u8, u8)]) -> Graph {
        let field_ops: Vec<&str> = registry()
            .operators
            .iter()
            // 2D texture operators (volume operators refuse 2D fields).
            .filter(|o| o.output == Kind::Field && o.inputs.iter().all(|i| i.kind == Kind::Field))
            .filter(|o| o.category != grotto_runtime::ops::Category::Geometry)
            .map(|o| o.name)
            .collect();
        let mut g = Graph::new();
        g.size = Size::d2(16, 8);
        let mut nodes: Vec<NodeId> = Vec::new();
        for &(op, a, b, param) in choices {
            let name = field_ops[usize::from(op) % field_ops.len()];
            let info = registry().get(name).unwrap();
            let mut node = Node::new(name);
            // Set one parameter to a random in-range value.
            if let Some(p) = info
                .params
                .iter()
                .find(|p| matches!(p.default, ParamValue::Num(_)))
            {
                let t = f32::from(param) / 255.0;
                let mut v = p.min + (p.max - p.min) * t;
                if p.step == Some(1.0) {
                    v = v.round();
                }
                node = node.with(p.name, v);
            }
            let id = g.add(node);
            for (k, pin) in info.inputs.iter().enumerate() {
                let pick = if k == 0 {
                    a
                } else {
                    b.wrapping_add(k as u8 * 37)
                };
                if pin.optional && pick % 3 == 0 {
                    continue;
                }
                let from = if nodes.is_empty() || pick % 5 == 0 {
                    let gen_name = ["perlin", "voronoi", "white_noise", "midpoint", "constant"]
                        [usize::from(pick) % 5];
                    g.add(Node::new(gen_name))
                } else {
                    nodes[usize::from(pick) % nodes.len()]
                };
                g.connect(from, id, k as u8);
            }
            nodes.push(id);
        }
        if let Some(last) = nodes.last() {
            g.outputs.push(Output {
                name: "out".into(),
                node: *last,
            });
        }
        if nodes.len() > 2 {
            g.outputs.push(Output {
                name: "mid".into(),
                node: nodes[nodes.len() / 2],
            });
        }
        g
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

        #[test]
        fn random_valid_graphs_compile_validate_and_run(choices in proptest::collection::vec(any::<(u8, u8, u8, u8)>(), 1..24)) {
            let g = build(&choices);
            prop_assert!(validate(&g).is_empty(), "{:?}", validate(&g));
            let c = compile(&g).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let outputs = Executor::with_threads(2).run(&c.program).unwrap();
            prop_assert_eq!(outputs.len(), g.outputs.len());
            for v in &outputs {
                prop_assert!(v.field().unwrap().data().iter().all(|x| !x.is_nan()));
            }
            let back = decompile(&c.bytes).unwrap();
            prop_assert_eq!(compile(&back).unwrap().bytes, c.bytes);
        }
    }
}

#[test]
fn described_errors_name_the_nodes_operator_and_name() {
    use grotto_graph::Output;
    let mut g = Graph::new();
    let n = g.add(Node::new("invert").named("hole"));
    g.outputs.push(Output {
        name: "out".into(),
        node: n,
    });
    let e = compile(&g).unwrap_err();
    assert_eq!(
        e.describe(&g),
        format!("node {n} (invert \"hole\"): input \"in\" is not connected")
    );
}
