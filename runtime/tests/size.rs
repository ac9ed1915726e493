//! Bytecode size: bytes per operator at its defaults, the format's target of at most 6 bytes per
//! texture operator on average (raw), and what sharing costs.

#![allow(clippy::unwrap_used, clippy::print_stdout)] // reason: test code that reports a table

mod common;

use grotto_runtime::ops::Category;
use grotto_runtime::{Encoder, Kind, OPS};

/// Raw bytes of one operator instruction at its defaults (opcode, presence byte, parameters).
fn op_bytes(def: &grotto_runtime::OpDef) -> usize {
    let mut e = Encoder::new();
    e.op_defaults(def, 0).unwrap();
    e.len()
}

#[test]
fn texture_operators_average_at_most_six_bytes_at_their_defaults() {
    let mut total = 0;
    let mut count = 0;
    println!("| operator | bytes |\n|---|---|");
    for def in &OPS {
        let b = op_bytes(def);
        println!("| {} | {b} |", def.name);
        if def.category != Category::Sky && def.output == Kind::Field {
            total += b;
            count += 1;
        }
    }
    let average = total as f64 / count as f64;
    println!("average over {count} texture operators: {average:.2} bytes");
    assert!(
        average <= 6.0,
        "texture operators average {average:.2} bytes at their defaults"
    );
}

#[test]
fn a_tree_costs_no_references() {
    // perlin → invert → output: the program is the operators' bytes, a size and an output.
    let mut e = Encoder::new();
    e.size(2, [256, 256, 1]);
    let size_bytes = e.len();
    e.op_defaults(common::op("perlin"), 0).unwrap();
    e.op_defaults(common::op("invert"), 0).unwrap();
    e.output();
    let body = e.len();
    assert_eq!(
        body,
        size_bytes + op_bytes(common::op("perlin")) + op_bytes(common::op("invert")) + 1
    );
}
