//! Project files: round trips, unknown operators and parameters kept, clear errors for bad
//! files, random bytes never panic, and saves that survive being killed.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use std::path::PathBuf;

use grotto_graph::project::{self, ProjectError, Warning};
use grotto_graph::*;
use proptest::prelude::*;

fn sample() -> Graph {
    let mut g = Graph::new();
    g.description = "stone".into();
    g.size = Size::d2(128, 64);
    let a = g.add(
        Node::new("midpoint")
            .with("smoothing", 1.75)
            .at(-200.0, 10.0)
            .named("height"),
    );
    let b = g.add(Node::new("voronoi").sized(Size::d2(128, 64)));
    let c = g.add(Node::new("gradient").with(
        "stops",
        vec![
            Stop {
                at: 0.0,
                color: [0.0, 0.0, 0.0, 1.0],
            },
            Stop {
                at: 1.0,
                color: [1.0, 0.5, 0.25, 1.0],
            },
        ],
    ));
    let d = g.add(Node::new("compose"));
    g.connect(a, c, 0);
    g.connect(a, d, 0);
    g.connect(b, d, 2);
    g.outputs.push(Output {
        name: "albedo".into(),
        node: c,
    });
    g.outputs.push(Output {
        name: "mask".into(),
        node: d,
    });
    g
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grotto-graph-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn graph_file_graph_round_trips() {
    let g = sample();
    let text = project::to_string(&g);
    let back = project::from_str(&text, "mem").unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    // Colours go through 8-bit hex, so compare after a second round: the file is a fixed point.
    assert_eq!(project::to_string(&back.graph), text);
    assert_eq!(back.graph.nodes.len(), g.nodes.len());
    assert_eq!(back.graph.links, g.links);
    assert_eq!(back.graph.outputs, g.outputs);
    assert_eq!(back.graph.size, g.size);
    assert_eq!(
        compile(&back.graph).unwrap().bytes,
        compile(&g).unwrap().bytes
    );
}

#[test]
fn graph_bytecode_graph_bytecode_round_trips() {
    let g = sample();
    let a = compile(&g).unwrap();
    let b = compile(&decompile(&a.bytes).unwrap()).unwrap();
    assert_eq!(a.bytes, b.bytes);
}

#[test]
fn files_are_diffable_text_in_a_stable_order() {
    let text = project::to_string(&sample());
    assert!(
        text.starts_with("{\n  \"format\": \"grotto-project\",\n  \"version\": 1,"),
        "{text}"
    );
    assert!(text.contains("\"input\": \"in\""));
    assert!(text.contains("\"color\": \"#ff7f40ff\""), "{text}");
}

#[test]
fn unknown_operators_and_parameters_are_kept_with_warnings() {
    let text = r##"{
      "format": "grotto-project", "version": 1, "size": [64, 64],
      "nodes": [
        {"id": 1, "op": "perlin", "pos": [0, 0], "params": {"octaves": 3, "sparkle": 9, "seed": "x"}},
        {"id": 2, "op": "hyperdrive", "pos": [1, 2], "params": {"warp": [1, 2]}}
      ],
      "links": [{"from": 1, "to": 2, "input": 0}],
      "outputs": [{"name": "o", "node": 1}]
    }"##;
    let loaded = project::from_str(text, "mem").unwrap();
    assert!(loaded.warnings.contains(&Warning::UnknownOperator {
        node: NodeId(2),
        op: "hyperdrive".into()
    }));
    assert!(loaded.warnings.contains(&Warning::UnknownParameter {
        node: NodeId(1),
        param: "sparkle".into()
    }));
    assert!(loaded.warnings.contains(&Warning::BadValue {
        node: NodeId(1),
        param: "seed".into()
    }));
    // Written back, nothing is lost.
    let again = project::from_str(&project::to_string(&loaded.graph), "mem").unwrap();
    assert_eq!(again.graph, loaded.graph);
    let out = project::to_string(&loaded.graph);
    assert!(out.contains("hyperdrive") && out.contains("sparkle") && out.contains("\"x\""));
    // The graph still compiles around the unknown node (it is not reached) and the bad value
    // is refused with the node named.
    let err = compile(&loaded.graph).unwrap_err();
    assert_eq!(err.node(), Some(NodeId(1)));
}

#[test]
fn bad_files_give_clear_errors_with_positions() {
    let e = project::from_str(
        "{\n  \"format\": \"grotto-project\",\n  \"version\": 1,\n  \"nodes\": [,]\n}",
        "f.json",
    )
    .unwrap_err();
    assert!(matches!(e, ProjectError::Syntax { line: 4, .. }), "{e}");
    assert!(e.to_string().starts_with("f.json:4:"), "{e}");
    let text = project::to_string(&sample());
    let e = project::from_str(&text[..text.len() / 2], "cut.json").unwrap_err();
    assert!(matches!(e, ProjectError::Syntax { .. }), "{e}");
    let e = project::from_str(
        &text.replace("\"version\": 1", "\"version\": 7"),
        "new.json",
    )
    .unwrap_err();
    assert!(matches!(e, ProjectError::Newer { found: 7, .. }), "{e}");
    assert!(e.to_string().contains("newer"));
    let e = project::from_str("{\"format\": \"something\"}", "x.json").unwrap_err();
    assert!(matches!(e, ProjectError::Format { .. }));
    let e = project::from_str(&text.replace("\"id\": 2", "\"id\": 1"), "dup.json").unwrap_err();
    assert!(e.to_string().contains("appears twice"), "{e}");
    let dir = temp_dir("bad");
    let path = dir.join("bin.json");
    std::fs::write(&path, [b'{', 0xff, 0xfe]).unwrap();
    let e = project::load(&path).unwrap_err();
    assert!(
        matches!(
            e,
            ProjectError::Syntax {
                line: 1,
                column: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(matches!(
        project::load(&dir.join("missing.json")).unwrap_err(),
        ProjectError::Io { .. }
    ));
}

/// Every way a file can be wrong gives one message naming where, in words: a position for what
/// the reader meets, the link and its nodes for links that do not fit the nodes.
#[test]
fn each_kind_of_bad_file_has_its_message() {
    let good = project::to_string(&sample());
    let err = |text: &str| project::from_str(text, "f.json").unwrap_err().to_string();
    let cases: Vec<(String, &[&str])> = vec![
        ("".into(), &["f.json: the file is empty"]),
        ("  \n ".into(), &["the file is empty"]),
        ("[1, 2]".into(), &["not a Grotto project"]),
        ("{\"format\": 3}".into(), &["not a Grotto project"]),
        (
            good.replace("\"version\": 1", "\"version\": 1.0"),
            &["\"version\" must be a whole number such as 1, not 1.0"],
        ),
        (
            good.replace("\"version\": 1", "\"version\": \"1\""),
            &["\"version\" must be a whole number"],
        ),
        (good.replace("\"version\": 1,", ""), &["no \"version\""]),
        (
            good.replace("\"version\": 1", "\"version\": 0"),
            &["version 0 does not exist"],
        ),
        (
            good.replace("\"id\": 2", "\"id\": 0"),
            &["f.json:", "node id 0 is not from 1"],
        ),
        (
            good.replace("\"id\": 2", "\"id\": 2.5"),
            &["node id 2.5 is not a whole number"],
        ),
        (
            good.replace("\"id\": 2", "\"id\": 1"),
            &["node id #1 appears twice"],
        ),
        (
            good.replace("\"op\": \"voronoi\",", ""),
            &["f.json:", "a node without \"op\""],
        ),
        (
            good.replacen("\"pos\": [", "\"pos\": [1, ", 1),
            &["\"pos\" as [x, y]"],
        ),
        (
            good.replacen("\"size\": [", "\"size\": [0, ", 1),
            &["\"size\" as 1 to 3 whole numbers"],
        ),
        (
            good.replacen("\"nodes\": [", "\"nodes\": [[1, \"x\"], ", 1),
            &["expected a node"],
        ),
        (
            good.replace("\"nodes\"", "\"knots\""),
            &["no \"nodes\" list"],
        ),
    ];
    for (text, needles) in &cases {
        let e = err(text);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.starts_with("f.json"), "{e}");
        for n in *needles {
            assert!(e.contains(n), "{e:?} lacks {n:?}");
        }
        assert!(!e.contains("column 0") && !e.contains(":0:"), "{e}");
    }
}

#[test]
fn links_must_fit_the_nodes() {
    let doc = |links: &str| {
        format!(
            "{{\"format\": \"grotto-project\", \"version\": 1, \"nodes\": [{{\"id\": 1, \"op\": \"perlin\"}}, {{\"id\": 2, \"op\": \"voronoi\"}}, {{\"id\": 3, \"op\": \"invert\"}}], \"links\": [{links}]}}"
        )
    };
    let err = |links: &str| {
        project::from_str(&doc(links), "l.json")
            .unwrap_err()
            .to_string()
    };
    let e = err(
        "{\"from\": 1, \"to\": 3, \"input\": \"in\"}, {\"from\": 2, \"to\": 3, \"input\": \"in\"}",
    );
    assert_eq!(
        e,
        "l.json: the 2nd link goes into node #3's input \"in\", which already has a link from node #1 (the 1st link); an input takes one link"
    );
    let e = err("{\"from\": 99, \"to\": 3, \"input\": \"in\"}");
    assert_eq!(
        e,
        "l.json: the 1st link comes from node #99, which does not exist (into node #3, input \"in\")"
    );
    let e = err("{\"from\": 1, \"to\": 99, \"input\": \"in\"}");
    assert_eq!(
        e,
        "l.json: the 1st link goes into node #99, which does not exist (from node #1, input \"in\")"
    );
    // A pin the operator does not have is dropped with a warning (a newer build may add pins).
    let loaded = project::from_str(
        &doc("{\"from\": 1, \"to\": 3, \"input\": \"colour\"}"),
        "l.json",
    )
    .unwrap();
    assert!(loaded.graph.links.is_empty());
    assert_eq!(
        loaded.warnings,
        [Warning::UnknownInput {
            node: NodeId(3),
            input: "colour".into()
        }]
    );
    // Graphs built in code are checked too: two links into one input name both sources.
    let mut g = project::from_str(
        &doc("{\"from\": 1, \"to\": 3, \"input\": \"in\"}"),
        "l.json",
    )
    .unwrap()
    .graph;
    g.links.insert(Link {
        to: NodeId(3),
        input: 0,
        from: NodeId(2),
    });
    g.outputs.push(Output {
        name: "o".into(),
        node: NodeId(3),
    });
    let e = compile(&g).unwrap_err();
    assert_eq!(
        e.describe(&g),
        "node #3 (invert): input \"in\" has two links, from node #1 and from node #2; an input takes one"
    );
}

/// A graph with a cycle is kept: it saves and loads, it just does not compile.
#[test]
fn cyclic_graphs_save_and_load() {
    let mut g = Graph::new();
    let a = g.add(Node::new("invert"));
    let b = g.add(Node::new("invert"));
    g.connect(a, b, 0);
    g.connect(b, a, 0);
    let dir = temp_dir("cycle");
    let path = dir.join("cycle.json");
    project::save(&g, &path).unwrap();
    let back = project::load(&path).unwrap().graph;
    assert_eq!(back, g);
    assert!(find_cycle(&back).is_some());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn garbage_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = project::from_str(&text, "garbage");
    }

    #[test]
    fn truncated_and_mutated_files_never_panic(cut in 0usize..2000, at in 0usize..2000, byte in any::<u8>()) {
        let text = project::to_string(&sample());
        let mut bytes = text.into_bytes();
        let i = at % bytes.len();
        bytes[i] = byte;
        bytes.truncate(cut.min(bytes.len()));
        let _ = project::from_str(&String::from_utf8_lossy(&bytes), "mutated");
    }
}

/// The child side of the kill test: saves two versions in turn, forever.
#[test]
#[ignore = "run by kill_during_save_leaves_the_old_or_the_new_file"]
fn save_loop_child() {
    let Some(path) = std::env::var_os("GROTTO_SAVE_LOOP") else {
        return;
    };
    let (a, b) = versions();
    for i in 0.. {
        project::save(
            if i % 2 == 0 { &a } else { &b },
            std::path::Path::new(&path),
        )
        .unwrap();
    }
}

fn versions() -> (Graph, Graph) {
    let a = sample();
    let mut b = sample();
    for i in 0..200 {
        b.add(Node::new("white_noise").at(i as f32, 0.0));
    }
    (a, b)
}

#[test]
fn kill_during_save_leaves_the_old_or_the_new_file() {
    let dir = temp_dir("kill");
    let path = dir.join("project.json");
    let (a, b) = versions();
    project::save(&a, &path).unwrap();
    let (ta, tb) = (project::to_string(&a), project::to_string(&b));
    let exe = std::env::current_exe().unwrap();
    let mut seed = 0x1234_5678u32;
    for _ in 0..20 {
        let mut child = std::process::Command::new(&exe)
            .args(["--ignored", "--exact", "save_loop_child", "--nocapture"])
            .env("GROTTO_SAVE_LOOP", &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        std::thread::sleep(std::time::Duration::from_millis(
            20 + u64::from(seed >> 24) % 80,
        ));
        child.kill().unwrap();
        child.wait().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text == ta || text == tb,
            "a killed save left a torn file ({} bytes)",
            text.len()
        );
        project::from_str(&text, "killed").unwrap();
    }
    // A kill leaves a temporary file behind; the next save reclaims those of dead processes.
    project::save(&a, &path).unwrap();
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["project.json"], "stale temporary files are removed");
    let _ = std::fs::remove_dir_all(&dir);
}
