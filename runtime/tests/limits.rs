//! The default limits bound a run to what a preview or an intro could want; batch work asks for
//! `Limits::batch()` (the figures and how they were measured: `runtime/BENCHMARKS.md`, "Fuel").

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use grotto_runtime::{Encoder, Limits, Program, ValidateErrorKind, ops};

/// `size`, a constant, then `inverts` inverts, output.
fn inverts(n: u32, count: usize) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(2, [n, n, 1]);
    e.op_defaults(ops::by_name("constant").unwrap(), 0).unwrap();
    let invert = ops::by_name("invert").unwrap();
    for _ in 0..count {
        e.op_defaults(invert, 0).unwrap();
    }
    e.output();
    e.finish()
}

/// The program: a megabyte of inverts of a large field, minutes of work. Refused by the
/// defaults (at the byte of the invert that runs out), accepted as batch work.
#[test]
fn a_megabyte_of_inverts_is_batch_work() {
    let bytes = inverts(512, (1 << 20) - 64);
    assert!(bytes.len() <= 1 << 20);
    let err = Program::load(&bytes, &Limits::default()).unwrap_err();
    let ValidateErrorKind::OutOfFuel { needed, limit } = err.kind else {
        panic!("{err:?}")
    };
    assert_eq!(limit, Limits::default().max_fuel);
    assert!(needed > limit);
    // 512² samples per invert: the default admits 2³¹ / 512² = 8192 of them.
    let (first, last) = (inverts(512, 8191), inverts(512, 8192));
    assert!(Program::load(&first, &Limits::default()).is_ok());
    assert!(Program::load(&last, &Limits::default()).is_err());
    assert!(Program::load(&last, &Limits::batch()).is_ok());
    assert!(Program::load(&bytes, &Limits::batch()).is_ok());
}

#[test]
fn batch_raises_fuel_and_memory_only() {
    let (d, b) = (Limits::default(), Limits::batch());
    assert_eq!(b.max_fuel, 128 * d.max_fuel);
    assert!(b.max_bytes > d.max_bytes);
    let same = Limits {
        max_fuel: d.max_fuel,
        max_bytes: d.max_bytes,
        ..b
    };
    assert_eq!(same, d);
}
