//! Every sample project loads without warnings, has a description, compiles, and evaluates to
//! finite values; the sizes table in graph-core/README.md is what the compiler measures
//! (`UPDATE_SNAPSHOTS=1` rewrites it).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use std::fmt::Write;
use std::path::{Path, PathBuf};

use grotto_graph::project;
use grotto_graph::*;

fn samples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_sample_loads_compiles_and_evaluates() {
    let files = samples();
    assert!(
        files.len() >= 9,
        "the sample library has {} projects",
        files.len()
    );
    let mut evaluator = Evaluator::new(1 << 30, 2);
    for path in files {
        let loaded = project::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        assert!(loaded.warnings.is_empty(), "{name}: {:?}", loaded.warnings);
        let g = loaded.graph;
        assert!(
            !g.description.is_empty() && !g.description.contains('\n'),
            "{name}: needs a one-line description"
        );
        assert!(validate(&g).is_empty(), "{name}: {:?}", validate(&g));
        compile(&g).unwrap_or_else(|e| panic!("{name}: {e}"));
        for o in &g.outputs {
            let v = evaluator
                .evaluate(&g, o.node, Some(64), None, &mut |_, _| {})
                .unwrap_or_else(|e| panic!("{name}/{}: {e}", o.name));
            if let Some(f) = v.value.field() {
                assert!(
                    f.data().iter().all(|x| x.is_finite()),
                    "{name}/{}: non-finite values",
                    o.name
                );
            }
        }
        // A saved sample is byte-for-byte the file (files in the library are in canonical form).
        assert_eq!(
            project::to_string(&g),
            std::fs::read_to_string(&path).unwrap(),
            "{name} is not in canonical form"
        );
    }
}

#[test]
fn the_readme_lists_each_samples_size() {
    let mut table = String::from(
        "| sample | description | texture operators | bytes/texture operator | raw bytes (all) | LZMA-packed |\n|---|---|---|---|---|---|\n",
    );
    let (mut ops_total, mut op_bytes_total) = (0usize, 0usize);
    for path in samples() {
        let g = project::load(&path).unwrap().graph;
        let c = compile(&g).unwrap();
        let map = size_map(&c);
        let program = c.program.program();
        // Texture operators: those that output fields (the sky's cube-map elements are counted apart).
        let ops: Vec<usize> = program
            .instrs
            .iter()
            .enumerate()
            .filter(|(_, i)| {
                i.op_def()
                    .is_some_and(|d| d.output == grotto_runtime::Kind::Field)
            })
            .map(|(k, _)| k)
            .collect();
        let op_bytes: usize = ops
            .iter()
            .map(|&k| {
                let end = program
                    .offsets
                    .get(k + 1)
                    .map_or(c.bytes.len(), |o| *o as usize);
                end - program.offsets[k] as usize
            })
            .sum();
        ops_total += ops.len();
        op_bytes_total += op_bytes;
        let name = path.file_stem().unwrap().to_string_lossy();
        writeln!(
            table,
            "| {name} | {} | {} | {:.2} | {} | {} |",
            g.description,
            ops.len(),
            op_bytes as f64 / ops.len() as f64,
            map.total_raw,
            map.total_packed
        )
        .unwrap();
    }
    writeln!(table, "\nAll samples: {ops_total} texture operators, {:.2} bytes per texture operator on average (raw; the format's target is at most 6).", op_bytes_total as f64 / ops_total as f64).unwrap();
    let readme_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let readme = std::fs::read_to_string(&readme_path).unwrap();
    let (start, end) = ("<!-- sizes -->\n", "<!-- /sizes -->");
    let (head, rest) = readme
        .split_once(start)
        .expect("README has a sizes section");
    let (_, tail) = rest
        .split_once(end)
        .expect("README's sizes section is closed");
    let updated = format!("{head}{start}{table}{end}{tail}");
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&readme_path, updated).unwrap();
    } else {
        assert_eq!(
            readme, updated,
            "graph-core/README.md's sample sizes are stale: UPDATE_SNAPSHOTS=1 cargo test -p grotto-graph --test samples"
        );
    }
    assert!(op_bytes_total as f64 / ops_total as f64 <= 6.0);
}
