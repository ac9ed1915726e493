//! The shape both binaries share: read all of stdin, transform it, write the result to stdout,
//! exit 0, or exit 2 without a message when the transform refuses the input (an intro has no
//! use for error text, so none is linked).

use std::io::{Read, Write};
use std::process::ExitCode;

pub fn main_with(transform: fn(&[u8]) -> Option<Vec<u8>>) -> ExitCode {
    let mut input = Vec::new();
    if std::io::stdin().read_to_end(&mut input).is_err() {
        return ExitCode::from(1);
    }
    let Some(output) = transform(&input) else {
        return ExitCode::from(2);
    };
    if std::io::stdout().write_all(&output).is_err() {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
