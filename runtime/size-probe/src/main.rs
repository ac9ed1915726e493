//! Links the runtime with every operator, the way an intro does, to measure its code size
//! (`scripts/size-probe.sh`).
//!
//! It reads bytecode on stdin, loads (decodes and validates) and runs it, and writes every output's
//! samples to stdout as little-endian `f32`. Which operators run is only known at run time, and
//! the executor dispatches through the operator table, so every operator's code is linked and
//! none is dead-code eliminated. Built with the runtime's default features off: no threads and no
//! `meta`, so no operator or parameter names are linked (the script checks with `strings`).

mod shell;

use grotto_runtime::{Executor, Limits, Program, Value};

fn run(bytecode: &[u8]) -> Option<Vec<u8>> {
    let program = Program::load(bytecode, &Limits::default()).ok()?;
    let outputs = Executor::new().run(&program).ok()?;
    let mut bytes = Vec::new();
    for v in &outputs {
        // Matched by hand: `Value` grows kinds (meshes) whose data an intro hands on differently.
        let f = match v {
            Value::Field(f) | Value::Cube(f) => f,
            #[allow(
                unreachable_patterns,
                reason = "reachable once Value has kinds without a field"
            )]
            _ => continue,
        };
        for s in f.data() {
            bytes.extend_from_slice(&s.to_le_bytes());
        }
    }
    Some(bytes)
}

fn main() -> std::process::ExitCode {
    shell::main_with(run)
}
