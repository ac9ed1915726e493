//! The operator list lines up: opcodes are dense, stable and append-only; every declaration is
//! internally consistent. `opcodes.txt` is the record of every opcode ever assigned — a test fails
//! if an opcode is renumbered, reused or removed. Append new operators to it (by hand, or with
//! `UPDATE_SNAPSHOTS=1`, which only ever appends).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::collections::BTreeSet;

use grotto_runtime::codec::Codec;
use grotto_runtime::ops::{self, Category, FIRST_OPCODE, ParamDefault};
use grotto_runtime::{Kind, OPS};

#[test]
fn opcodes_are_dense_and_match_their_position() {
    for (i, op) in OPS.iter().enumerate() {
        assert_eq!(
            usize::from(op.opcode),
            usize::from(FIRST_OPCODE) + i,
            "{} is out of place",
            op.name
        );
        assert!(std::ptr::eq(ops::by_opcode(op.opcode).unwrap(), op));
        assert!(std::ptr::eq(ops::by_name(op.name).unwrap(), op));
    }
    assert!(ops::by_opcode(FIRST_OPCODE - 1).is_none());
    assert!(ops::by_opcode(FIRST_OPCODE + OPS.len() as u8).is_none());
}

#[test]
fn opcodes_are_append_only() {
    let path = common::goldens_dir().join("../opcodes.txt");
    let recorded = std::fs::read_to_string(&path).unwrap_or_default();
    let mut lines: Vec<String> = recorded
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let current: Vec<String> = OPS
        .iter()
        .map(|op| format!("{:#04x} {}", op.opcode, op.name))
        .collect();
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(
            current.get(i),
            Some(line),
            "opcode record line {} changed: opcodes are append-only",
            i + 1
        );
    }
    if lines.len() < current.len() {
        assert!(
            common::update_snapshots(),
            "new operators {:?} are not in opcodes.txt (UPDATE_SNAPSHOTS=1 appends them)",
            &current[lines.len()..]
        );
        lines.extend_from_slice(&current[lines.len()..]);
        let text = format!(
            "# opcode name — append only; never renumber, reuse or delete a line\n{}\n",
            lines.join("\n")
        );
        std::fs::write(&path, text).unwrap();
    }
}

#[test]
fn declarations_are_consistent() {
    let mut names = BTreeSet::new();
    for op in &OPS {
        assert!(names.insert(op.name), "duplicate operator name {}", op.name);
        assert!(
            !op.label.is_empty() && !op.doc.is_empty(),
            "{}: label and doc are required",
            op.name
        );
        assert!(op.inputs.len() <= 8, "{}: at most 8 inputs", op.name);
        assert_eq!(
            op.sized,
            op.inputs.is_empty() && !op.output.is_scene_part(),
            "{}: generators (no inputs, making content) read the size register, others do not",
            op.name
        );
        assert_eq!(
            op.output.is_scene_part(),
            matches!(op.category, Category::Material | Category::Scene),
            "{}: scene parts and only they sit in the Material and Scene categories",
            op.name
        );
        let mut params = BTreeSet::new();
        for p in op.params {
            assert!(
                params.insert(p.name),
                "{}: duplicate parameter {}",
                op.name,
                p.name
            );
            assert!(
                !p.label.is_empty(),
                "{}.{}: label required",
                op.name,
                p.name
            );
            assert!(p.min <= p.max, "{}.{}: empty range", op.name, p.name);
            match (p.codec, p.default) {
                (Codec::Enum(n), ParamDefault::Num(d)) => {
                    assert_eq!(
                        p.labels.len(),
                        usize::from(n),
                        "{}.{}: one label per value",
                        op.name,
                        p.name
                    );
                    assert!(d < f32::from(n));
                }
                (Codec::Rgba8, ParamDefault::Rgba(_))
                | (Codec::Gradient, ParamDefault::Stops(_)) => {}
                (
                    Codec::Kernel,
                    ParamDefault::Kernel {
                        dims,
                        taps,
                        weights,
                    },
                ) => {
                    assert_eq!(weights.len(), usize::from(taps).pow(u32::from(dims)));
                }
                (
                    Codec::U8 | Codec::Seed | Codec::UVar | Codec::Q8 | Codec::Q16 | Codec::Small,
                    ParamDefault::Num(d),
                ) => {
                    assert!(
                        (p.min..=p.max).contains(&d),
                        "{}.{}: default {d} outside its range",
                        op.name,
                        p.name
                    );
                    if matches!(p.codec, Codec::U8 | Codec::UVar) {
                        assert!(
                            p.max <= 16_777_216.0 && p.min >= 0.0,
                            "{}.{}: integer range must fit f32 exactly",
                            op.name,
                            p.name
                        );
                    }
                }
                (Codec::Time, ParamDefault::Num(d)) => {
                    assert!(
                        p.min == 0.0 && (p.min..=p.max).contains(&d),
                        "{}.{}: times start at 0 and hold their default",
                        op.name,
                        p.name
                    );
                }
                (Codec::Keys, ParamDefault::Keys(keys)) => {
                    assert!(!keys.is_empty() && keys.windows(2).all(|w| w[0][0] <= w[1][0]));
                    assert!(keys.iter().flatten().all(|v| (p.min..=p.max).contains(v)));
                }
                (Codec::Text, ParamDefault::Text(t)) => {
                    assert!(
                        !t.is_empty()
                            && t.chars()
                                .all(|c| grotto_runtime::scene::font::index_of(c).is_some()),
                        "{}.{}: default text in the font",
                        op.name,
                        p.name
                    );
                }
                (c, d) => panic!("{}.{}: codec {c:?} with default {d:?}", op.name, p.name),
            }
        }
        let optional = op.inputs.iter().filter(|i| i.optional).count();
        assert!(optional <= 8);
        if op.output == Kind::Cube {
            assert!(
                op.inputs.iter().all(|i| i.kind == Kind::Cube),
                "{}: cube operators take cubes",
                op.name
            );
        }
    }
}
