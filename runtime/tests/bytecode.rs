//! The decoder and validator take any bytes without panicking: random bytes, mutations of valid
//! programs, every strict prefix of every golden program, and sizes around every limit.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use common::*;
use grotto_runtime::validate::ValidateErrorKind as K;
use grotto_runtime::{Encoder, Executor, Limits, Program, ValidateError};
use proptest::prelude::*;

/// Decode + validate must give `Ok` or an error whose offset lies inside (or at the end of) the
/// input, and must never panic.
fn check_any(bytes: &[u8]) -> Result<(), ValidateError> {
    match Program::load(bytes, &Limits::default()) {
        Ok(_) => Ok(()),
        Err(e) => {
            assert!(
                e.offset as usize <= bytes.len(),
                "offset {} past the end {}",
                e.offset,
                bytes.len()
            );
            Err(e)
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
        let _ = check_any(&bytes);
    }

    #[test]
    fn random_bodies_behind_a_valid_header_never_panic(body in proptest::collection::vec(any::<u8>(), 0..96), outputs in 0u8..3) {
        let mut bytes = vec![b'G', b'R', b'T', 1, outputs];
        bytes.extend(body);
        let _ = check_any(&bytes);
    }

    #[test]
    fn mutated_goldens_never_panic(which in any::<prop::sample::Index>(), edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..6)) {
        let all = goldens();
        let mut bytes = all[which.index(all.len())].bytes.clone();
        for (at, value, how) in edits {
            if bytes.is_empty() { break; }
            let i = at.index(bytes.len());
            match how {
                0 => bytes[i] = value,
                1 => { bytes.insert(i, value); }
                _ => { bytes.remove(i); }
            }
        }
        if check_any(&bytes).is_ok() {
            // A mutation that still validates must also run (on small limits, so it stays quick).
            let small = Limits { max_width: 256, max_height: 256, max_depth: 64, max_fuel: 1 << 26, ..Limits::default() };
            if let Ok(p) = Program::load(&bytes, &small) {
                Executor::new().run(&p).unwrap();
            }
        }
    }
}

#[test]
fn every_strict_prefix_of_every_golden_is_an_error() {
    for g in goldens() {
        assert!(check_any(&g.bytes).is_ok(), "{} must validate", g.name);
        for cut in 0..g.bytes.len() {
            let e = check_any(&g.bytes[..cut])
                .expect_err(&format!("{}: prefix of {cut} bytes validated", g.name));
            assert!(
                e.offset as usize <= cut,
                "{}: error offset {} beyond prefix {cut}",
                g.name,
                e.offset
            );
        }
    }
}

fn white_noise(dims: u8, size: [u32; 3]) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(dims, size);
    e.op_defaults(op("white_noise"), 0).unwrap();
    e.output();
    e.finish()
}

#[test]
fn sizes_at_the_limits() {
    let limits = Limits {
        max_width: 1000,
        max_height: 600,
        max_depth: 40,
        ..Limits::default()
    };
    let load = |bytes: &[u8]| {
        Program::load(bytes, &limits)
            .map(|_| ())
            .map_err(|e| e.kind)
    };
    for (axis, limit) in [(0usize, 1000u32), (1, 600), (2, 40)] {
        for (size, ok) in [
            (limit - 1, true),
            (limit, true),
            (limit + 1, false),
            (u32::MAX, false),
            (0, false),
        ] {
            let mut s = [1, 1, 1];
            s[axis] = size;
            let got = load(&white_noise(3, s));
            if ok {
                assert_eq!(got, Ok(()), "axis {axis} size {size}");
            } else {
                assert_eq!(
                    got,
                    Err(K::BadSize {
                        axis: axis as u8,
                        size,
                        limit
                    }),
                    "axis {axis} size {size}"
                );
            }
        }
    }
}

#[test]
fn bytes_and_fuel_at_the_limits() {
    // 100 × 100 grey = 40 000 bytes.
    let bytes = white_noise(2, [100, 100, 1]);
    let with = |max_bytes, max_fuel| {
        Program::load(
            &bytes,
            &Limits {
                max_bytes,
                max_fuel,
                ..Limits::default()
            },
        )
        .map(|p| (p.peak_bytes(), p.fuel()))
    };
    let (peak, fuel) = with(u64::MAX, u64::MAX).unwrap();
    assert_eq!(peak, 40_000);
    assert!(with(peak, fuel).is_ok());
    assert_eq!(
        with(peak - 1, fuel).unwrap_err().kind,
        K::TooManyBytes {
            needed: peak,
            limit: peak - 1
        }
    );
    assert_eq!(
        with(peak, fuel - 1).unwrap_err().kind,
        K::OutOfFuel {
            needed: fuel,
            limit: fuel - 1
        }
    );
    // The largest sizes overflow nothing: u32::MAX on every axis is refused by the limits...
    let huge = white_noise(3, [u32::MAX; 3]);
    assert!(matches!(
        Program::load(&huge, &Limits::default()).unwrap_err().kind,
        K::BadSize { .. }
    ));
    // ...and with no limits at all the byte count overflows u64 and is refused, not wrapped.
    let none = Limits {
        max_width: u32::MAX,
        max_height: u32::MAX,
        max_depth: u32::MAX,
        max_bytes: u64::MAX,
        max_fuel: u64::MAX,
        ..Limits::default()
    };
    assert_eq!(Program::load(&huge, &none).unwrap_err().kind, K::Overflow);
}

#[test]
fn structural_errors_are_reported() {
    let check = |build: &dyn Fn(&mut Encoder), kind: K| {
        let mut e = Encoder::new();
        build(&mut e);
        let bytes = e.finish();
        assert_eq!(
            Program::load(&bytes, &Limits::default())
                .map(|_| ())
                .map_err(|e| e.kind),
            Err(kind)
        );
    };
    let noise = |e: &mut Encoder| e.op_defaults(op("white_noise"), 0).unwrap();
    check(
        &|e| {
            noise(e);
            e.output();
        },
        K::Type(grotto_runtime::ops::TypeError::NoSize),
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            e.op_defaults(op("invert"), 0).unwrap();
            e.output();
        },
        K::StackUnderflow,
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
        },
        K::LeftOnStack { count: 1 },
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.store(3);
            e.output();
        },
        K::SlotLeftFull { slot: 3 },
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.store(0);
            e.store(0);
            e.output();
        },
        K::SlotInUse { slot: 0 },
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.output();
            e.load(1);
            e.output();
        },
        K::SlotEmpty { slot: 1 },
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.store(200);
            e.take(200);
            e.output();
            e.output();
        },
        K::SlotOutOfRange {
            slot: 200,
            limit: 64,
        },
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            e.size(2, [8, 8, 1]);
            noise(e);
            e.output();
        },
        K::DeadSize,
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.output();
            e.size(2, [8, 8, 1]);
        },
        K::DeadSize,
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.size(2, [8, 8, 1]);
            noise(e);
            e.op_defaults(op("add"), 0).unwrap();
            e.output();
        },
        K::Type(grotto_runtime::ops::TypeError::GridMismatch { input: 1 }),
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            noise(e);
            e.op_defaults(op("sun"), 0).unwrap();
            e.output();
        },
        K::WrongKind {
            input: 0,
            expected: grotto_runtime::Kind::Cube,
            found: grotto_runtime::Kind::Field,
        },
    );
    check(
        &|e| {
            e.size(2, [4, 4, 1]);
            for _ in 0..65 {
                noise(e);
            }
        },
        K::StackOverflow { limit: 64 },
    );
    // Declared outputs must match: the header says 1 (from the encoder) but we strip one output.
    let mut e = Encoder::new();
    e.size(2, [4, 4, 1]);
    noise(&mut e);
    e.output();
    let mut bytes = e.finish();
    bytes[4] = 2;
    assert_eq!(
        Program::load(&bytes, &Limits::default()).unwrap_err().kind,
        K::OutputCount {
            declared: 2,
            found: 1
        }
    );
}

#[test]
fn shared_values_cost_one_store_and_one_load() {
    // a = white_noise; out = a + a: the tree with one shared node costs `store` + `take`.
    let mut e = Encoder::new();
    e.size(2, [4, 4, 1]);
    e.op_defaults(op("white_noise"), 0).unwrap();
    let before = e.len();
    e.store(0);
    e.take(0);
    assert_eq!(e.len() - before, 4);
    e.op_defaults(op("add"), 0).unwrap();
    e.output();
    let bytes = e.finish();
    let p = Program::load(&bytes, &Limits::default()).unwrap();
    // Peak: the shared input once, plus the output (written in place is not assumed).
    assert_eq!(p.peak_bytes(), 2 * 64);
    let out = Executor::new().run(&p).unwrap();
    let a = run(&white_noise(2, [4, 4, 1]), 1);
    let doubled: Vec<f32> = a[0].field().unwrap().data().iter().map(|v| v + v).collect();
    assert_eq!(out[0].field().unwrap().data(), &doubled[..]);
}

/// The example in BYTECODE.md is what the encoder writes.
#[test]
fn the_documented_example_is_exact() {
    let mut e = Encoder::new();
    e.size(2, [256, 256, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.op_defaults(op("invert"), 0).unwrap();
    e.output();
    let bytes = e.finish();
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/BYTECODE.md")).unwrap();
    let example = doc.split("## Example").nth(1).unwrap();
    let hex: Vec<u8> = example
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_hexdigit()))
        .flat_map(|l| {
            l.split("  ")
                .next()
                .unwrap()
                .split_whitespace()
                .map(|h| u8::from_str_radix(h, 16).unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(bytes, hex);
}

#[test]
fn op_with_sets_parameters_by_name_and_refuses_unknown_names() {
    use grotto_runtime::EncodeError;
    use grotto_runtime::encode::ParamValue as P;
    let perlin = grotto_runtime::ops::by_name("perlin").unwrap();
    // Every parameter at its default, written both ways: the same bytes.
    let (mut a, mut b) = (Encoder::new(), Encoder::new());
    a.op_defaults(perlin, 0).unwrap();
    b.op_with(perlin, 0, &[]).unwrap();
    assert_eq!(a.finish(), b.finish());
    // A named parameter takes the given value; the others keep their defaults.
    let seed = perlin.params.iter().position(|p| p.name == "seed").unwrap();
    let mut explicit: Vec<P<'_>> = perlin
        .params
        .iter()
        .map(|p| match p.default {
            grotto_runtime::ops::ParamDefault::Num(v) => P::Num(v),
            _ => unreachable!("perlin has scalar parameters only"),
        })
        .collect();
    explicit[seed] = P::Num(77.0);
    let (mut a, mut b) = (Encoder::new(), Encoder::new());
    a.op(perlin, 0, &explicit).unwrap();
    b.op_with(perlin, 0, &[("seed", P::Num(77.0))]).unwrap();
    let (a, b) = (a.finish(), b.finish());
    assert_eq!(a, b);
    let mut d = Encoder::new();
    d.op_defaults(perlin, 0).unwrap();
    assert_ne!(b, d.finish(), "the seed was not written");
    assert_eq!(
        Encoder::new().op_with(perlin, 0, &[("sede", P::Num(1.0))]),
        Err(EncodeError::NoSuchParam)
    );
}
