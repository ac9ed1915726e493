//! The text disassembler: one line per instruction, with its byte offset, operator name and
//! parameter values. Used for golden tests of compiled programs and by `grotto disasm`.
//!
//! ```text
//! ; grotto bytecode v1, 17 bytes, 1 output
//! 0005  size2 256 256
//! 0008  perlin seed=0 frequency=4 octaves=6 persistence=0.5 amplitude=1
//! 0010  output
//! ```

use alloc::format;
use alloc::string::String;
use core::fmt::Write;

use crate::bytecode::{Instr, Program, VERSION};
use crate::codec::Codec;
use crate::ops::{OPS, Params};

/// The disassembly of a decoded program (valid or not).
pub fn disassemble(program: &Program) -> String {
    let mut out = String::new();
    let plural = if program.outputs == 1 { "" } else { "s" };
    let _ = writeln!(
        out,
        "; grotto bytecode v{VERSION}, {} bytes, {} output{plural}",
        program.len, program.outputs
    );
    for (instr, offset) in program.instrs.iter().zip(&program.offsets) {
        let _ = write!(out, "{offset:04x}  ");
        let _ = match *instr {
            Instr::Output => writeln!(out, "output"),
            Instr::Store(s) => writeln!(out, "store {s}"),
            Instr::Load(s) => writeln!(out, "load {s}"),
            Instr::Take(s) => writeln!(out, "take {s}"),
            Instr::Size { dims, size } => {
                let dims_text: String = size
                    .iter()
                    .take(usize::from(dims))
                    .map(|s| format!(" {s}"))
                    .collect();
                writeln!(out, "size{dims}{dims_text}")
            }
            Instr::Op { op, present, .. } => {
                let def = &OPS[usize::from(op)];
                out.push_str(def.name);
                if def.optional_inputs() > 0 {
                    let _ = write!(out, " inputs={present:#06b}");
                }
                let mut reader = Params::new(program.params(instr));
                for p in def.params {
                    let _ = write!(out, " {}=", p.name);
                    match p.codec {
                        Codec::Rgba8 => {
                            let c = reader.rgba().map(|v| libm::roundf(v * 255.0) as u8);
                            let _ =
                                write!(out, "#{:02x}{:02x}{:02x}{:02x}", c[0], c[1], c[2], c[3]);
                        }
                        Codec::Gradient => {
                            let stops = reader.stops();
                            out.push('[');
                            for (i, s) in stops.chunks_exact(5).enumerate() {
                                let b = [s[0], s[1], s[2], s[3], s[4]]
                                    .map(|v| libm::roundf(v * 255.0) as u8);
                                let sep = if i == 0 { "" } else { " " };
                                let _ = write!(
                                    out,
                                    "{sep}{}:#{:02x}{:02x}{:02x}{:02x}",
                                    b[0], b[1], b[2], b[3], b[4]
                                );
                            }
                            out.push(']');
                        }
                        Codec::Kernel => {
                            let (dims, taps, w) = reader.kernel();
                            let _ = write!(out, "{dims}d{taps}[");
                            for (i, v) in w.iter().enumerate() {
                                let sep = if i == 0 { "" } else { " " };
                                let _ = write!(out, "{sep}{v}");
                            }
                            out.push(']');
                        }
                        Codec::Keys => {
                            out.push('[');
                            for (i, k) in reader.keys().chunks_exact(11).enumerate() {
                                let sep = if i == 0 { "" } else { " " };
                                let _ = write!(
                                    out,
                                    "{sep}{}s:({},{},{})({},{},{})({},{},{}){}",
                                    k[0],
                                    k[1],
                                    k[2],
                                    k[3],
                                    k[4],
                                    k[5],
                                    k[6],
                                    k[7],
                                    k[8],
                                    k[9],
                                    k[10]
                                );
                            }
                            out.push(']');
                        }
                        Codec::Text => {
                            out.push('"');
                            for g in reader.text() {
                                match crate::scene::font::char_of(*g as u8) {
                                    Some('"') => out.push_str("\\\""),
                                    Some(c) => out.push(c),
                                    None => out.push('?'),
                                }
                            }
                            out.push('"');
                        }
                        Codec::Enum(_) => {
                            let i = reader.u32() as usize;
                            match p.labels.get(i) {
                                Some(l) => {
                                    let _ = write!(out, "{}", l.replace(' ', ""));
                                }
                                None => {
                                    let _ = write!(out, "{i}");
                                }
                            }
                        }
                        _ => {
                            let _ = write!(out, "{}", reader.f32());
                        }
                    }
                }
                writeln!(out)
            }
        };
    }
    out
}
