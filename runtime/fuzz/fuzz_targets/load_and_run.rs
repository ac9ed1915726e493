//! Any bytes: decode, validate, disassemble, and (under small limits, so each input stays quick)
//! run what validates, and play its scenes. Nothing may panic; every error must point inside the input.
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
            // Scene outputs play: frames at a few times, forwards and backwards, must agree.
            if let Ok(mut intro) = grotto_runtime::Intro::new(&out) {
                let times = [0.0, 0.5, 3.0, 1e9, -1.0, f32::NAN, 0.5];
                let digests: Vec<u64> = times
                    .iter()
                    .map(|t| grotto_runtime::digest::frame(&intro.frame(*t)))
                    .collect();
                assert_eq!(digests[1], digests[6], "the frame at t depends on t alone");
            }
        }
        Err(e) => assert!(e.offset as usize <= data.len()),
    }
});
