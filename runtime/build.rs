//! Which operators this build compiles in, from the cargo features `all-ops` and `op-<name>`.
//!
//! Cargo tells a build script the features it enables as `CARGO_FEATURE_<NAME>` variables. The
//! names map to opcodes through `tests/opcodes.txt`, the append-only record of every opcode
//! (a test checks it against the operator list and the features in `Cargo.toml`). The result
//! is `$OUT_DIR/compiled_ops.rs`: a 256-bit mask by opcode that `src/ops/gate.rs` applies to the
//! operator list, so no entry of the list needs a `cfg` of its own.

#![allow(clippy::print_stdout)] // reason: a build script talks to cargo on stdout

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let record = Path::new(&manifest).join("tests/opcodes.txt");
    println!("cargo::rerun-if-changed={}", record.display());
    let text = match std::fs::read_to_string(&record) {
        Ok(t) => t,
        Err(e) => fail(&format!("{}: {e}", record.display())),
    };
    let all = std::env::var_os("CARGO_FEATURE_ALL_OPS").is_some();
    let mut mask = [0u64; 4];
    let mut known = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (code, name) = line.split_once(' ').unwrap_or((line, ""));
        let Some(opcode) = code
            .strip_prefix("0x")
            .and_then(|h| u8::from_str_radix(h, 16).ok())
        else {
            fail(&format!(
                "{}:{}: expected `0xNN name`, found {line:?}",
                record.display(),
                n + 1
            ))
        };
        let var = format!("CARGO_FEATURE_OP_{}", name.trim().to_ascii_uppercase());
        if std::env::var_os(&var).is_some() {
            mask[usize::from(opcode >> 6)] |= 1 << (opcode & 63);
        }
        known.push(var);
    }
    // A feature `op-x` for an operator the record lacks is a typo or a stale intro build.
    for (var, _) in std::env::vars_os() {
        let var = var.to_string_lossy();
        if var.starts_with("CARGO_FEATURE_OP_") && !known.iter().any(|k| *k == var) {
            fail(&format!(
                "{var}: no operator of that name in tests/opcodes.txt"
            ));
        }
    }
    if all {
        // Every operator, including one appended to the list but not yet to the record.
        mask = [u64::MAX; 4];
    }
    let mut out = String::from("/// Bit `o` set: the operator with opcode `o` is compiled in.\n");
    let _ = writeln!(out, "const COMPILED: [u64; 4] = {mask:#x?};");
    let out_dir = std::env::var("OUT_DIR").unwrap_or_else(|_| ".".into());
    if let Err(e) = std::fs::write(Path::new(&out_dir).join("compiled_ops.rs"), out) {
        fail(&format!("{out_dir}/compiled_ops.rs: {e}"));
    }
}

fn fail(message: &str) -> ! {
    println!("cargo::error={message}");
    std::process::exit(1)
}
