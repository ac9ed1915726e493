//! Any bytes: decode, validate, disassemble, and (under small limits, so each input stays quick)
//! run what validates. Nothing may panic; every error must point inside the input.
#![no_main]

use grotto_runtime::{Executor, Limits, Program};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(p) = Program::decode(data) {
        let _ = grotto_runtime::disasm::disassemble(&p);
    }
    let limits = Limits { max_width: 128, max_height: 128, max_depth: 32, max_fuel: 1 << 24, max_bytes: 1 << 24, ..Limits::default() };
    match Program::load(data, &limits) {
        Ok(p) => {
            let out = Executor::with_threads(2).run(&p).expect("a validated program runs");
            assert_eq!(out.len(), p.outputs().len());
            for (v, t) in out.iter().zip(p.outputs()) {
                assert!(t.admits(&v.value_type()));
            }
        }
        Err(e) => assert!(e.offset as usize <= data.len()),
    }
});
