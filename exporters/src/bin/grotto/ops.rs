//! `grotto ops`: the operator reference, from the operator list itself — what a project's nodes
//! may be, with their inputs and parameters as files write them.

use std::fmt::Write as _;

use grotto_graph::{OperatorInfo, Widget, category_name, kind_text, registry};

use crate::{CliError, Result};

/// Prints every operator by category (one line each), or one operator in full.
pub fn ops(name: Option<&str>) -> Result<()> {
    let text = match name {
        None => list(),
        Some(name) => {
            let r = registry();
            let info = r.get(name).ok_or_else(|| {
                let near: Vec<&str> = r.search(name).iter().take(5).map(|o| o.name).collect();
                CliError(if near.is_empty() {
                    format!("no operator is called {name:?} (`grotto ops` lists them)")
                } else {
                    format!(
                        "no operator is called {name:?}; did you mean {}?",
                        near.join(", ")
                    )
                })
            })?;
            detail(info)
        }
    };
    print!("{text}");
    Ok(())
}

/// One line per operator, grouped by category in opcode order.
pub fn list() -> String {
    let mut out = String::new();
    let mut last = None;
    let mut ops: Vec<&OperatorInfo> = registry().operators.iter().collect();
    ops.sort_by_key(|o| o.category as u8);
    for o in ops {
        if last != Some(o.category) {
            let _ = writeln!(
                out,
                "{}{}:",
                if last.is_some() { "\n" } else { "" },
                category_name(o.category)
            );
            last = Some(o.category);
        }
        let _ = writeln!(
            out,
            "  {:<20} {} → {}  {}",
            o.name,
            inputs(o),
            kind_text(o.output),
            o.doc
        );
    }
    out.push_str("\n`grotto ops NAME` shows an operator's inputs and parameters.\n");
    out
}

fn inputs(o: &OperatorInfo) -> String {
    let pins: Vec<String> = o
        .inputs
        .iter()
        .map(|p| format!("{}{}", kind_text(p.kind), if p.optional { "?" } else { "" }))
        .collect();
    format!("({})", pins.join(", "))
}

/// An operator's inputs and parameters, with ranges and defaults as project files write them.
pub fn detail(o: &OperatorInfo) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} — {} ({})",
        o.name,
        o.label,
        category_name(o.category)
    );
    let _ = writeln!(out, "{}", o.doc);
    let _ = writeln!(
        out,
        "output: {}{}",
        kind_text(o.output),
        if o.sized {
            " (at the graph's size or the node's own)"
        } else {
            ""
        }
    );
    if o.inputs.is_empty() {
        out.push_str("inputs: none\n");
    } else {
        out.push_str("inputs:\n");
        for p in &o.inputs {
            let _ = writeln!(
                out,
                "  {:<14} {}{}",
                p.name,
                kind_text(p.kind),
                if p.optional { ", optional" } else { "" }
            );
        }
    }
    if o.params.is_empty() {
        out.push_str("parameters: none\n");
    } else {
        out.push_str("parameters:\n");
        for p in &o.params {
            let range = match p.widget {
                Widget::Choice(labels) => {
                    let l: Vec<String> = labels
                        .iter()
                        .enumerate()
                        .map(|(i, l)| format!("{i} {l}"))
                        .collect();
                    l.join(", ")
                }
                Widget::Colour
                | Widget::Gradient
                | Widget::Keys
                | Widget::Text
                | Widget::Kernel => String::new(),
                _ => format!(
                    "{} … {}",
                    grotto_graph::number_text(p.min),
                    grotto_graph::number_text(p.max)
                ),
            };
            let _ = writeln!(
                out,
                "  {:<14} {:<34} {:<24} default {}",
                p.name,
                p.label,
                range,
                match p.default {
                    // The shortest decimal that reads back as the same f32.
                    grotto_graph::value::ParamValue::Num(v) => format!("{v}"),
                    ref d => d.to_json().to_string(),
                }
            );
        }
    }
    out
}
