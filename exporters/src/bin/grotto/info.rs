//! `grotto info`: where the bytes go, and what comes out.
//!
//! For a project: bytes per node (raw, and packed: the growth of the LZMA-packed program as the
//! node's instructions are appended, see graph-core's size map), per operator category, the
//! header, and the total. For a program: the same per instruction, with control instructions
//! (size, store, load, take, output) as their own class. Outputs are listed with their types;
//! mesh outputs are run to count their triangles unless `--no-run` is given.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use grotto_graph::{Compiled, Graph, NodeId, SizeMap, Span, category_name, registry, size_map};
use grotto_runtime::{Instr, Kind, Limits, ValidatedProgram};

use crate::commands::{at_byte, compile_graph, describe, load_program, load_project};
use crate::progress::Progress;
use crate::{CliError, Result};

/// One row of the byte table.
struct Row {
    id: String,
    /// The operator (or control instruction).
    what: String,
    /// The node's name, if it has one.
    name: Option<String>,
    class: String,
    raw: u32,
    packed: i64,
}

pub fn info(path: &Path, run: bool, json: bool, limits: &Limits) -> Result<()> {
    let mut graph = None;
    let (compiled, map, rows, names) = if is_program(path)? {
        program_rows(path, limits)?
    } else {
        let g = load_project(path)?;
        let compiled = compile_graph(path, &g, limits)?;
        let map = size_map(&compiled);
        let rows = node_rows(&g, &map);
        let names = g.outputs.iter().map(|o| o.name.clone()).collect();
        graph = Some(g);
        (compiled, map, rows, names)
    };
    // Where a run fails: the node of a project, the byte and instruction of a program.
    let at = |offset: u32| match (&graph, compiled.node_at(offset)) {
        (Some(g), Some(node)) => g.node_label(node),
        _ => at_byte(compiled.program.program(), offset),
    };
    let program = &compiled.program;
    let triangles = if run && program.outputs().iter().any(|t| t.kind == Kind::Mesh) {
        let mut progress = Progress::new(json, program);
        let values = grotto_runtime::Executor::with_threads(
            std::thread::available_parallelism().map_or(1, |n| n.get()),
        )
        .run_observed(program, &mut progress, None)
        .map_err(|e| CliError::at(path, format!("{}: {}", at(e.offset), e.kind)))?;
        progress.finish();
        values
            .iter()
            .map(|v| v.mesh().map(|m| (m.triangle_count(), m.vertex_count())))
            .collect()
    } else {
        vec![None; program.outputs().len()]
    };
    let mut classes: BTreeMap<&str, (u32, i64, u32)> = BTreeMap::new();
    for r in &rows {
        let c = classes.entry(&r.class).or_default();
        c.0 += r.raw;
        c.1 += r.packed;
        c.2 += 1;
    }
    let report = Report {
        path,
        rows: &rows,
        classes: &classes,
        map: &map,
        program,
        names: &names,
        triangles: &triangles,
    };
    if json {
        print_json(&report);
    } else {
        print_text(&report);
    }
    Ok(())
}

/// Whether the file starts with the bytecode magic (else it is read as a project).
fn is_program(path: &Path) -> Result<bool> {
    use std::io::Read;
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            f.take(grotto_runtime::MAGIC.len() as u64)
                .read_to_end(&mut head)
        })
        .map_err(|e| CliError::at(path, e))?;
    Ok(head == grotto_runtime::MAGIC)
}

fn node_rows(graph: &Graph, map: &SizeMap) -> Vec<Row> {
    map.nodes
        .iter()
        .map(|(id, b)| {
            let node = graph.nodes.get(id);
            let op = node.map_or("?", |n| n.op.as_str());
            let class = registry()
                .get(op)
                .map_or("unknown", |i| category_name(i.category));
            Row {
                id: id.to_string(),
                what: op.to_string(),
                name: node.and_then(|n| n.name.clone()),
                class: class.to_string(),
                raw: b.raw,
                packed: b.packed,
            }
        })
        .collect()
}

/// A program has no nodes: each instruction is a row (its index standing in for a node id).
fn program_rows(
    path: &Path,
    limits: &Limits,
) -> Result<(Compiled, SizeMap, Vec<Row>, Vec<String>)> {
    let (bytes, program) = load_program(path, limits)?;
    let p = program.program();
    let header_len = p.offsets.first().copied().unwrap_or(bytes.len() as u32);
    let spans: Vec<Span> = p
        .offsets
        .iter()
        .enumerate()
        .map(|(i, &start)| Span {
            node: NodeId(i as u32),
            start,
            end: p.offsets.get(i + 1).copied().unwrap_or(bytes.len() as u32),
        })
        .collect();
    let names = (0..program.outputs().len())
        .map(|i| format!("output{i}"))
        .collect();
    let instrs = p.instrs.clone();
    let compiled = Compiled {
        bytes,
        spans,
        header_len,
        program,
    };
    let map = size_map(&compiled);
    let rows = instrs
        .iter()
        .zip(map.nodes.values())
        .enumerate()
        .map(|(i, (instr, b))| {
            let (what, class) = match instr {
                Instr::Op { .. } => {
                    let def = instr.op_def();
                    let name = def.map_or("?", |d| d.name);
                    let class = def.map_or("unknown", |d| category_name(d.category));
                    (name.to_string(), class.to_string())
                }
                Instr::Output => ("output".into(), "control".into()),
                Instr::Store(s) => (format!("store {s}"), "control".into()),
                Instr::Load(s) => (format!("load {s}"), "control".into()),
                Instr::Take(s) => (format!("take {s}"), "control".into()),
                Instr::Size { dims, size } => {
                    let axes: Vec<String> = size[..usize::from(*dims).min(3)]
                        .iter()
                        .map(u32::to_string)
                        .collect();
                    (format!("size {}", axes.join("×")), "control".into())
                }
            };
            Row {
                id: format!("#{i}"),
                what,
                name: None,
                class,
                raw: b.raw,
                packed: b.packed,
            }
        })
        .collect();
    Ok((compiled, map, rows, names))
}

/// Everything `info` prints.
struct Report<'a> {
    path: &'a Path,
    rows: &'a [Row],
    classes: &'a BTreeMap<&'a str, (u32, i64, u32)>,
    map: &'a SizeMap,
    program: &'a ValidatedProgram,
    names: &'a [String],
    triangles: &'a [Option<(usize, usize)>],
}

fn print_text(report: &Report<'_>) {
    let Report {
        path,
        rows,
        classes,
        map,
        program,
        names,
        triangles,
    } = *report;
    let mut s = String::new();
    let _ = writeln!(s, "{}", path.display());
    let (unit, what) = if rows.first().is_some_and(|r| r.id.starts_with("#0")) {
        ("instr", "instruction")
    } else {
        ("node", "operator")
    };
    let _ = writeln!(
        s,
        "{:>6}  {:<32} {:<10} {:>6} {:>7}",
        unit, what, "class", "bytes", "packed"
    );
    for r in rows {
        let what = match &r.name {
            Some(name) => format!("{} \"{name}\"", r.what),
            None => r.what.clone(),
        };
        let _ = writeln!(
            s,
            "{:>6}  {:<32} {:<10} {:>6} {:>7}",
            r.id, what, r.class, r.raw, r.packed
        );
    }
    let _ = writeln!(s, "\nper class:");
    for (class, (raw, packed, n)) in classes {
        let _ = writeln!(
            s,
            "  {class:<10} {n:>4} × {raw:>6} bytes {packed:>7} packed"
        );
    }
    let _ = writeln!(s, "  {:<10}        {:>6} bytes", "header", map.header_raw);
    let _ = writeln!(
        s,
        "total: {} bytes, {} packed with LZMA (peak memory {} MiB, work {} Msamples)",
        map.total_raw,
        map.total_packed,
        program.peak_bytes().div_ceil(1 << 20),
        program.fuel() / 1_000_000
    );
    let _ = writeln!(s, "\noutputs:");
    for ((name, ty), tris) in names.iter().zip(program.outputs()).zip(triangles) {
        let what = match tris {
            Some((t, v)) => format!("mesh, {t} triangles, {v} vertices"),
            None => describe(ty),
        };
        let _ = writeln!(s, "  {name}: {what}");
    }
    print!("{s}");
}

fn print_json(report: &Report<'_>) {
    let Report {
        path,
        rows,
        classes,
        map,
        program,
        names,
        triangles,
    } = *report;
    let doc = serde_json::json!({
        "file": path.display().to_string(),
        "nodes": rows.iter().map(|r| serde_json::json!({
            "id": r.id, "operator": r.what, "name": r.name, "class": r.class, "bytes": r.raw,
            "packed": r.packed,
        })).collect::<Vec<_>>(),
        "classes": classes.iter().map(|(c, (raw, packed, n))| (c.to_string(), serde_json::json!({
            "count": n, "bytes": raw, "packed": packed,
        }))).collect::<serde_json::Map<_, _>>(),
        "header_bytes": map.header_raw,
        "bytes": map.total_raw,
        "packed_bytes": map.total_packed,
        "peak_memory_bytes": program.peak_bytes(),
        "outputs": names.iter().zip(program.outputs()).zip(triangles).map(|((name, ty), tris)| {
            serde_json::json!({
                "name": name,
                "type": describe(ty),
                "triangles": tris.map(|t| t.0),
                "vertices": tris.map(|t| t.1),
            })
        }).collect::<Vec<_>>(),
    });
    println!("{doc}");
}
