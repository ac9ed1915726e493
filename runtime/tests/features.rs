//! Per-program operator sets: `Cargo.toml` declares one feature `op-<name>` per operator of the
//! list and no other, `build.rs`'s record (`opcodes.txt`) names the same operators, and the
//! validator refuses an operator left out (checked end to end by runtime/capi's tests, which
//! build a library with only the rock sample's operators).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

use grotto_runtime::ops::{self, FEATURE_PREFIX};
use grotto_runtime::{Encoder, OPS, Program};

/// The `op-*` features `Cargo.toml` declares, in order.
fn declared_features() -> Vec<String> {
    let manifest =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap();
    let features = manifest
        .split("[features]")
        .nth(1)
        .unwrap()
        .split("\n[")
        .next()
        .unwrap();
    features
        .lines()
        .filter_map(|l| l.split_once('=').map(|(k, _)| k.trim()))
        .filter(|k| k.starts_with(FEATURE_PREFIX))
        .map(str::to_string)
        .collect()
}

#[test]
fn cargo_declares_one_feature_per_operator() {
    let wanted: Vec<String> = OPS.iter().map(ops::feature).collect();
    assert_eq!(
        declared_features(),
        wanted,
        "runtime/Cargo.toml's op-* features must list the operators in opcode order \
         (add `op-<name> = []` for a new operator)"
    );
}

#[test]
fn build_rs_maps_the_features_through_the_opcode_record() {
    let record =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/opcodes.txt")).unwrap();
    let names: Vec<String> = record
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| format!("{FEATURE_PREFIX}{}", l.split_once(' ').unwrap().1.trim()))
        .collect();
    assert_eq!(names, declared_features());
}

#[test]
fn a_program_uses_its_operators_once_each_in_opcode_order() {
    let by_name = |n: &str| ops::by_name(n).unwrap();
    let mut e = Encoder::new();
    e.size(2, [8, 8, 1]);
    e.op_defaults(by_name("voronoi"), 0).unwrap();
    e.size(2, [8, 8, 1]);
    e.op_defaults(by_name("perlin"), 0).unwrap();
    e.op_defaults(by_name("add"), 0).unwrap();
    e.size(2, [8, 8, 1]);
    e.op_defaults(by_name("perlin"), 0).unwrap();
    e.op_defaults(by_name("multiply"), 0).unwrap();
    e.output();
    let program = Program::decode(&e.finish()).unwrap();
    let used: Vec<&str> = ops::used_by(&program).iter().map(|d| d.name).collect();
    assert_eq!(used, ["perlin", "voronoi", "add", "multiply"]);
    assert_eq!(ops::feature(by_name("voronoi")), "op-voronoi");
}

#[test]
fn this_build_compiles_every_operator() {
    // `all-ops` is a default feature; the refusal of one left out is tested by runtime/capi.
    for op in &OPS {
        assert!(ops::compiled(op.opcode), "{}", op.name);
    }
}

#[test]
fn the_refusal_names_the_operator_and_its_feature() {
    let e = grotto_runtime::ValidateError {
        offset: 12,
        kind: grotto_runtime::ValidateErrorKind::NotCompiled { opcode: 0x13 },
    };
    assert_eq!(
        e.to_string(),
        "byte 12: operator voronoi (0x13) is not compiled into this runtime (cargo feature op-voronoi)"
    );
}
