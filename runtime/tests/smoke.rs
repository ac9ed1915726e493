use grotto_runtime::{Encoder, Executor, Limits, Program, Value, ops};

#[test]
fn constant_then_invert_runs_end_to_end() {
    let mut e = Encoder::new();
    e.size(2, [8, 4, 1]);
    e.op_defaults(ops::by_name("constant").unwrap(), 0).unwrap();
    e.store(0);
    e.op_defaults(ops::by_name("invert").unwrap(), 0).unwrap();
    e.take(0);
    e.op_defaults(ops::by_name("add").unwrap(), 0).unwrap();
    e.output();
    let bytes = e.finish();
    let program = Program::load(&bytes, &Limits::default()).unwrap();
    let out = Executor::new().run(&program).unwrap();
    let Value::Field(f) = &out[0] else { panic!() };
    assert_eq!(f.shape().width(), 8);
    // 128/255 + (1 - 128/255) = 1 on colour channels, alpha from the first input.
    assert_eq!(&f.data()[..4], &[1.0, 1.0, 1.0, 1.0]);
    println!("{}", grotto_runtime::disasm::disassemble(program.program()));
}
