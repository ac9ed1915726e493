//! The size probe's baseline: the same shape as `grotto-size-probe` (std, stdin to stdout, the
//! same exit codes) without calling the runtime. It echoes its input, refusing an empty one.

mod shell;

fn echo(input: &[u8]) -> Option<Vec<u8>> {
    (!input.is_empty()).then(|| input.to_vec())
}

fn main() -> std::process::ExitCode {
    shell::main_with(echo)
}
