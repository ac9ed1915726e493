//! Criterion helpers shared by the benchmark targets (included with `#[path]`: criterion is a
//! dev-dependency, which a `src/` module could not use).
#![allow(
    dead_code,
    reason = "each target that includes this module uses a subset"
)]

use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{BatchSize, BenchmarkGroup, BenchmarkId, Criterion};
use grotto_runtime::{Field, Shape};
use grotto_runtime_bench::{Call, Memcpy, case_inputs};

/// Short runs: on a shared 2-core machine longer ones do not make single numbers more stable
/// (the `ratios` bench measures the stated ratios side by side instead).
pub fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

/// Times `call` on fresh, unshared copies of `fields` (input 0 is written in place, as inside a
/// program where the value has no other user). Building the copies and dropping the output are
/// not timed.
pub fn in_place(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: BenchmarkId,
    call: &Call,
    fields: &[Field],
    threads: usize,
) {
    g.bench_function(id, |b| {
        b.iter_batched(
            || case_inputs(fields),
            |inputs| call.run(threads, None, inputs),
            BatchSize::LargeInput,
        )
    });
}

/// The memcpy baseline beside an operator: the bytes of a field of `shape` copied into a
/// preallocated buffer.
pub fn memcpy(g: &mut BenchmarkGroup<'_, WallTime>, id: BenchmarkId, shape: Shape) {
    let mut m = Memcpy::new(shape);
    g.bench_function(id, |b| b.iter(|| m.run()));
}
