//! The C interface from C: the example intro gives `grotto run`'s pixels bit for bit, the
//! misuse program survives everything C can do wrong (under AddressSanitizer where `cc` has
//! it), and a library built with only the rock sample's operators runs rock and refuses cave.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stderr)] // reason: tests

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use grotto_runtime::{Encoder, Program, ops};

/// Runs the example intro built from `sample` against `lib` and compares its image with
/// `grotto run`'s first output.
fn intro_matches_grotto_run(sample: &str, lib: &Path, dir: &Path) {
    let (gbc, header) = program_and_header(sample, dir);
    let exe = dir.join(format!("intro-{sample}"));
    build_intro(&header, lib, &exe);
    let image = dir.join(format!("{sample}.ppm"));
    check(Command::new(&exe).arg(&image).arg("2"));
    let out = dir.join(format!("{sample}-run"));
    grotto(&[&"run", &gbc, &"--out", &out, &"--threads", &"1"]);
    assert_same_pixels(&image, &out.join("output0.png"));
}

#[test]
fn the_example_intro_writes_grotto_runs_pixels() {
    let dir = scratch("intro");
    // Rock's first output is RGBA, seaside's a grey height map, cells' an RGB texture.
    for sample in ["rock", "seaside_height", "cells"] {
        intro_matches_grotto_run(sample, staticlib(), &dir);
    }
}

/// A program with a 2D field as output 0 and a mesh as output 1, small enough for tight limits.
fn field_and_mesh() -> Vec<u8> {
    let by_name = |n: &str| ops::by_name(n).unwrap();
    let mut e = Encoder::new();
    e.size(2, [32, 32, 1]);
    e.op_defaults(by_name("perlin"), 0).unwrap();
    e.output();
    e.size(3, [12, 12, 12]);
    e.op_defaults(by_name("perlin"), 0).unwrap();
    e.op_defaults(by_name("marching_cubes"), 0).unwrap();
    e.output();
    e.finish()
}

#[test]
fn misuse_from_c_returns_errors_and_never_crashes() {
    let dir = scratch("misuse");
    let program = dir.join("field_and_mesh.gbc");
    std::fs::write(&program, field_and_mesh()).unwrap();
    let exe = dir.join("misuse");
    let mut build = cc();
    let asan = asan_available();
    if asan {
        eprintln!("misuse.c runs under AddressSanitizer and LeakSanitizer");
        build.args(["-fsanitize=address", "-fno-omit-frame-pointer"]);
    } else {
        eprintln!("cc has no AddressSanitizer here: the misuse test runs without it");
    }
    check(
        build
            .arg(crate_dir().join("tests/misuse.c"))
            .arg(staticlib())
            .args(SYSTEM_LIBS)
            .arg("-o")
            .arg(&exe),
    );
    let out = check(
        Command::new(&exe)
            .arg(&program)
            // Leak checking too: every handle the program made, it freed.
            .env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0"),
    );
    let report = String::from_utf8(out.stdout).unwrap();
    eprintln!("{}", report.trim());
    assert!(report.contains(", 0 failed"), "{report}");
    let checked: u64 = report
        .split_whitespace()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap();
    // Dozens of direct checks, every prefix and mutation of the program, 20,000 random inputs.
    assert!(checked > 20_000, "{report}");
}

/// The first operator of `program`, in program order, that `set` lacks.
fn first_missing(program: &Program, set: &[&str]) -> Option<(u8, u32)> {
    program
        .instrs
        .iter()
        .zip(&program.offsets)
        .find_map(|(instr, &offset)| {
            let def = instr.op_def()?;
            (!set.contains(&def.name)).then_some((def.opcode, offset))
        })
}

/// `grotto features` → a library with only those operators → the intro: rock runs with the
/// same bits as the full runtime's `grotto run`; cave is refused at its first missing operator.
#[test]
fn a_library_with_only_rocks_operators_runs_rock_and_refuses_cave() {
    let dir = scratch("rock-only");
    let (rock, _) = program_and_header("rock", &dir);
    let features = grotto(&[&"features", &rock]);
    let names = grotto(&[&"features", &rock, &"--format", &"names"]);
    let names: Vec<&str> = names.lines().collect();
    assert!(
        names.contains(&"voronoi") || names.contains(&"midpoint"),
        "{names:?}"
    );

    // The intro build: no `meta`, no `fast`, only rock's operators, in its own target folder.
    let target = profile_dir().join("../capi-rock-only");
    check(
        Command::new(env!("CARGO"))
            .current_dir(root())
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .args([
                "build",
                "--quiet",
                "--locked",
                "--offline",
                "-p",
                "grotto-capi",
                "--lib",
                "--no-default-features",
                "--features",
                features.trim(),
            ])
            .arg("--target-dir")
            .arg(&target),
    );
    let lib = target.join("debug/libgrotto_capi.a");
    intro_matches_grotto_run("rock", &lib, &dir);

    let (cave, header) = program_and_header("cave", &dir);
    let cave_program = Program::decode(&std::fs::read(&cave).unwrap()).unwrap();
    let (opcode, offset) = first_missing(&cave_program, &names).expect("cave uses more");
    let exe = dir.join("intro-cave");
    build_intro(&header, &lib, &exe);
    let out = Command::new(&exe)
        .arg(dir.join("cave.ppm"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let name = ops::by_opcode(opcode).unwrap().name;
    assert!(
        err.contains(&format!(
            "byte {offset}: operator {opcode:#04x} is not compiled"
        )),
        "cave's first operator outside rock's set is {name} ({opcode:#04x}) at byte {offset}: {err}"
    );
    assert!(err.contains("code 9"), "GROTTO_ERR_NOT_COMPILED: {err}");
}
