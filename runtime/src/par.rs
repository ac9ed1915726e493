//! Row-parallel loops whose results do not depend on the thread count.
//!
//! Work is cut into blocks of rows whose boundaries depend only on the data (never on the number
//! of threads); a block is computed by one call of the kernel, and threads take contiguous runs of
//! blocks. A kernel that keeps state along rows (a running sum) restarts it at each block, so one
//! thread and sixteen compute the very same operations. Without the `std` feature, or with one
//! thread, blocks run in order on the calling thread.

use core::sync::atomic::{AtomicBool, Ordering};

/// Evaluation was cancelled (the caller's flag was set).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled;

/// How to run parallel loops: the thread count and an optional cancellation flag.
#[derive(Clone, Copy, Debug, Default)]
pub struct Par<'a> {
    pub threads: usize,
    pub cancel: Option<&'a AtomicBool>,
}

impl<'a> Par<'a> {
    /// One thread, no cancellation.
    pub const SERIAL: Par<'static> = Par {
        threads: 1,
        cancel: None,
    };

    pub fn is_cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// Calls `kernel(first_row, rows)` for consecutive blocks of `block_rows` rows of `out`, where
    /// a row is `row_len` values. `rows` holds whole rows; the last block may be shorter.
    pub fn blocks<F>(
        &self,
        out: &mut [f32],
        row_len: usize,
        block_rows: usize,
        kernel: F,
    ) -> Result<(), Cancelled>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        if out.is_empty() || row_len == 0 {
            return Ok(());
        }
        let block_len = row_len * block_rows.max(1);
        let blocks = out.len().div_ceil(block_len);
        let threads = self.threads.clamp(1, blocks);
        if threads == 1 {
            return run_blocks(self, out, 0, row_len, block_len, &kernel);
        }
        self.spawn(out, row_len, block_len, blocks, threads, &kernel)
    }

    /// [`Par::blocks`] with a block size chosen for load balance; for kernels without state
    /// across rows (each row's result depends only on its index).
    pub fn rows<F>(&self, out: &mut [f32], row_len: usize, kernel: F) -> Result<(), Cancelled>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        // About 64 KiB of output per block: small enough to balance, large enough to amortise.
        let block_rows = (16_384 / row_len.max(1)).max(1);
        self.blocks(out, row_len, block_rows, |first, rows| {
            for (i, row) in rows.chunks_exact_mut(row_len).enumerate() {
                kernel(first + i, row);
            }
        })
    }

    #[cfg(feature = "std")]
    fn spawn<F>(
        &self,
        out: &mut [f32],
        row_len: usize,
        block_len: usize,
        blocks: usize,
        threads: usize,
        kernel: &F,
    ) -> Result<(), Cancelled>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        let per_thread = blocks.div_ceil(threads) * block_len;
        let mut result = Ok(());
        std::thread::scope(|s| {
            let handles: alloc::vec::Vec<_> = out
                .chunks_mut(per_thread)
                .enumerate()
                .map(|(t, chunk)| {
                    let first_value = t * per_thread;
                    s.spawn(move || {
                        run_blocks(self, chunk, first_value, row_len, block_len, kernel)
                    })
                })
                .collect();
            for h in handles {
                // A panicking kernel is a bug in the runtime, not bad input: propagate it.
                let r = h.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
                if r.is_err() {
                    result = r;
                }
            }
        });
        result
    }

    #[cfg(not(feature = "std"))]
    fn spawn<F>(
        &self,
        out: &mut [f32],
        row_len: usize,
        block_len: usize,
        _blocks: usize,
        _threads: usize,
        kernel: &F,
    ) -> Result<(), Cancelled>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        run_blocks(self, out, 0, row_len, block_len, kernel)
    }
}

fn run_blocks<F>(
    par: &Par<'_>,
    out: &mut [f32],
    first_value: usize,
    row_len: usize,
    block_len: usize,
    kernel: &F,
) -> Result<(), Cancelled>
where
    F: Fn(usize, &mut [f32]) + Sync,
{
    for (i, block) in out.chunks_mut(block_len).enumerate() {
        if par.is_cancelled() {
            return Err(Cancelled);
        }
        kernel((first_value + i * block_len) / row_len, block);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn blocks_cover_every_row_once_whatever_the_thread_count() {
        for threads in [1, 2, 3, 8] {
            let mut out = vec![0.0f32; 7 * 5];
            let par = Par {
                threads,
                cancel: None,
            };
            par.blocks(&mut out, 5, 2, |first, rows| {
                for (i, row) in rows.chunks_mut(5).enumerate() {
                    for v in row.iter_mut() {
                        *v += (first + i) as f32 + 1.0;
                    }
                }
            })
            .unwrap();
            for (r, row) in out.chunks(5).enumerate() {
                assert!(
                    row.iter().all(|v| *v == r as f32 + 1.0),
                    "threads {threads} row {r}"
                );
            }
        }
    }

    #[test]
    fn a_set_flag_cancels() {
        let flag = AtomicBool::new(true);
        let par = Par {
            threads: 2,
            cancel: Some(&flag),
        };
        let mut out = vec![0.0f32; 100];
        assert_eq!(par.rows(&mut out, 10, |_, _| {}), Err(Cancelled));
    }
}
