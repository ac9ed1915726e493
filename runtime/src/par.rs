//! Parallel loops whose results do not depend on the thread count, and the persistent worker
//! threads they run on.
//!
//! Work is cut into blocks (of rows, slabs, runs) whose boundaries depend only on the data, never
//! on the number of threads; a block is computed by one call of the kernel. A kernel that keeps
//! state along rows (a running sum) restarts it at each block, so one thread and sixteen compute
//! the very same operations. Which thread computes which block is decided at run time — each
//! participant takes the next untaken block — so a thread that the operating system holds back
//! does not hold back the loop; the blocks are the same whoever computes them.
//!
//! # Threads
//!
//! With the `std` feature an executor owns a [`Workers`] pool: `threads − 1` threads started
//! once, parked on a condition variable between loops, and woken for each parallel loop, in which
//! the calling thread takes part. Starting threads per loop (`std::thread::scope`, the first
//! version) cost more than a 1–2 ms operator gained on two threads. A loop whose [`Par`] carries
//! no pool (tests, direct library calls) still runs in parallel on scoped threads. One loop runs
//! on a pool at a time: a loop started while another is running (a second executor sharing the
//! pool, or a kernel nested in a loop) runs on its calling thread alone, which gives the same
//! result. Without `std` everything runs in order on the calling thread; the runtime stays
//! `no_std` + `alloc`.
//!
//! Rejected: a global pool (rayon's model) — a hidden global that outlives every executor and
//! that an intro without `std` could not have anyway; and work stealing — blocks are
//! independent and even, so a shared "next block" counter balances them as well.

use core::sync::atomic::{AtomicBool, Ordering};

/// Evaluation was cancelled (the caller's flag was set).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled;

/// How to run parallel loops: the thread count, an optional cancellation flag, and the worker
/// pool to run on.
#[derive(Clone, Copy, Debug, Default)]
pub struct Par<'a> {
    /// Most threads a loop may use (the caller's included).
    pub threads: usize,
    pub cancel: Option<&'a AtomicBool>,
    /// Persistent threads to run on; `None` starts scoped threads for each loop (with `std`).
    pub workers: Option<&'a Workers>,
}

impl<'a> Par<'a> {
    /// One thread, no cancellation.
    pub const SERIAL: Par<'static> = Par {
        threads: 1,
        cancel: None,
        workers: None,
    };

    /// Up to `threads` threads (scoped ones, started for each loop), no cancellation.
    pub const fn new(threads: usize) -> Par<'static> {
        Par {
            threads,
            cancel: None,
            workers: None,
        }
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// How many threads a loop over `items` independent items uses.
    pub fn participants(&self, items: usize) -> usize {
        self.threads.clamp(1, items.max(1))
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
        self.blocks_with(
            out,
            row_len,
            block_rows,
            || Ok(()),
            |_, first, rows| kernel(first, rows),
        )
    }

    /// [`Par::blocks`] with scratch: each participating thread makes one `S` with `init` and
    /// passes it to every block it computes (so a kernel's buffers are allocated once per thread,
    /// not once per block). Stops at the first error of `init`.
    pub fn blocks_with<S, E, I, F>(
        &self,
        out: &mut [f32],
        row_len: usize,
        block_rows: usize,
        init: I,
        kernel: F,
    ) -> Result<(), E>
    where
        E: From<Cancelled> + Send,
        I: Fn() -> Result<S, E> + Sync,
        F: Fn(&mut S, usize, &mut [f32]) + Sync,
    {
        if out.is_empty() || row_len == 0 {
            return Ok(());
        }
        let block_rows = block_rows.max(1);
        let block_len = row_len.saturating_mul(block_rows);
        let blocks = out.len().div_ceil(block_len);
        self.each(
            out.chunks_mut(block_len).enumerate(),
            blocks,
            init,
            |scratch, (i, block)| {
                kernel(scratch, i * block_rows, block);
                Ok(())
            },
        )
    }

    /// [`Par::blocks`] with a block size chosen for load balance; for kernels without state
    /// across rows (each row's result depends only on its index).
    pub fn rows<F>(&self, out: &mut [f32], row_len: usize, kernel: F) -> Result<(), Cancelled>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        self.blocks(out, row_len, rows_per_block(row_len), |first, rows| {
            for (i, row) in rows.chunks_exact_mut(row_len).enumerate() {
                kernel(first + i, row);
            }
        })
    }

    /// Calls `f(scratch, item)` for each of the `count` items of `items`, on up to `threads`
    /// threads, each with its own scratch from `init`. Each item is visited once; which thread
    /// visits it is not specified, so `f`'s effect on an item must not depend on the scratch's
    /// history. Stops at the first error (any one of them if several threads fail at once) or
    /// when the cancellation flag is set.
    pub fn each<It, S, E, I, F>(&self, items: It, count: usize, init: I, f: F) -> Result<(), E>
    where
        It: Iterator + Send,
        E: From<Cancelled> + Send,
        I: Fn() -> Result<S, E> + Sync,
        F: Fn(&mut S, It::Item) -> Result<(), E> + Sync,
    {
        let participants = self.participants(count);
        if participants == 1 {
            let mut scratch = init()?;
            for item in items {
                if self.is_cancelled() {
                    return Err(Cancelled.into());
                }
                f(&mut scratch, item)?;
            }
            return Ok(());
        }
        self.each_parallel(participants, items, init, f)
    }

    #[cfg(feature = "std")]
    fn each_parallel<It, S, E, I, F>(
        &self,
        participants: usize,
        items: It,
        init: I,
        f: F,
    ) -> Result<(), E>
    where
        It: Iterator + Send,
        E: From<Cancelled> + Send,
        I: Fn() -> Result<S, E> + Sync,
        F: Fn(&mut S, It::Item) -> Result<(), E> + Sync,
    {
        use std::sync::Mutex;
        let queue = Mutex::new(items);
        let failure: Mutex<Option<E>> = Mutex::new(None);
        let stop = AtomicBool::new(false);
        let fail = |e: E| {
            stop.store(true, Ordering::Relaxed);
            let mut slot = pool::lock(&failure);
            if slot.is_none() {
                *slot = Some(e);
            }
        };
        let job = || {
            let mut scratch = match init() {
                Ok(s) => s,
                Err(e) => return fail(e),
            };
            loop {
                if stop.load(Ordering::Relaxed) {
                    return;
                }
                if self.is_cancelled() {
                    return fail(Cancelled.into());
                }
                // The lock is held only to take the next item, never while computing it.
                let next = pool::lock(&queue).next();
                let Some(item) = next else { return };
                if let Err(e) = f(&mut scratch, item) {
                    return fail(e);
                }
            }
        };
        match self.workers {
            Some(w) => w.broadcast(participants, &job),
            None => pool::scoped(participants, &job),
        }
        match failure
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
        {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    #[cfg(not(feature = "std"))]
    fn each_parallel<It, S, E, I, F>(
        &self,
        _participants: usize,
        items: It,
        init: I,
        f: F,
    ) -> Result<(), E>
    where
        It: Iterator + Send,
        E: From<Cancelled> + Send,
        I: Fn() -> Result<S, E> + Sync,
        F: Fn(&mut S, It::Item) -> Result<(), E> + Sync,
    {
        Par::SERIAL.each(items, 1, init, f)
    }
}

/// Rows per block of [`Par::rows`]: about 64 KiB of output per block, small enough to balance
/// the threads and to stay in cache, large enough to amortise the loop.
pub fn rows_per_block(row_len: usize) -> usize {
    (16_384 / row_len.max(1)).max(1)
}

/// A pool of persistent worker threads (with `std`; without it, a count and nothing else). An
/// executor makes one and lends it to every loop of every operator it runs; clones share the
/// threads, which end when the last clone is dropped.
#[derive(Clone)]
pub struct Workers {
    threads: usize,
    #[cfg(feature = "std")]
    inner: Option<std::sync::Arc<pool::Inner>>,
}

impl core::fmt::Debug for Workers {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Workers")
            .field("threads", &self.threads)
            .finish()
    }
}

impl Workers {
    /// A pool for loops on `threads` threads: `threads − 1` worker threads are started (the
    /// caller of each loop is the other one). Without `std`, or if the system refuses to start a
    /// thread, there are fewer; [`Workers::threads`] says how many took part.
    pub fn new(threads: usize) -> Workers {
        #[cfg(feature = "std")]
        {
            let inner = pool::Inner::start(threads.max(1) - 1);
            Workers {
                threads: 1 + inner.as_ref().map_or(0, |i| i.helpers()),
                inner: inner.map(std::sync::Arc::new),
            }
        }
        #[cfg(not(feature = "std"))]
        {
            let _ = threads;
            Workers { threads: 1 }
        }
    }

    /// Threads a loop can run on, the caller's included.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `job` on `participants` threads (this one and `participants − 1` workers) and returns
    /// when every one has returned from it. A panic in any of them is resumed here.
    #[cfg(feature = "std")]
    fn broadcast(&self, participants: usize, job: &(dyn Fn() + Sync)) {
        match &self.inner {
            Some(inner) => inner.broadcast(participants, job),
            None => job(),
        }
    }
}

#[cfg(feature = "std")]
mod pool {
    //! The worker threads: a generation counter and a job reference under one mutex, a condition
    //! variable that wakes the workers for a new generation and one that wakes the caller when
    //! the last helper is done.

    use std::any::Any;
    use std::boxed::Box;
    use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError, TryLockError};
    use std::thread::JoinHandle;
    use std::vec::Vec;

    /// Locks `m`, ignoring poisoning: no lock here is held while a kernel runs, so a panic
    /// cannot leave the data half-updated.
    pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
        m.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A job as the workers see it. Its true lifetime is one `broadcast` call, which does not
    /// return before every worker has finished with it.
    type Job = &'static (dyn Fn() + Sync);

    #[derive(Default)]
    struct State {
        generation: u64,
        job: Option<Job>,
        /// Workers `0..wanted` run the current generation's job.
        wanted: usize,
        /// Of those, how many have not finished yet.
        running: usize,
        panic: Option<Box<dyn Any + Send>>,
        quit: bool,
    }

    #[derive(Default)]
    struct Shared {
        state: Mutex<State>,
        wake: Condvar,
        done: Condvar,
    }

    pub struct Inner {
        shared: Arc<Shared>,
        handles: Vec<JoinHandle<()>>,
        /// Held by the loop running on the pool.
        turn: Mutex<()>,
    }

    impl Inner {
        /// Starts `helpers` worker threads; `None` when none was wanted or none could start.
        pub fn start(helpers: usize) -> Option<Inner> {
            let shared = Arc::new(Shared::default());
            let mut handles = Vec::new();
            handles.try_reserve_exact(helpers).ok()?;
            for id in 0..helpers {
                let s = Arc::clone(&shared);
                let spawned = std::thread::Builder::new()
                    .name(std::format!("grotto-worker-{}", id + 1))
                    .spawn(move || work(&s, id));
                match spawned {
                    Ok(h) => handles.push(h),
                    Err(_) => break,
                }
            }
            (!handles.is_empty()).then(|| Inner {
                shared,
                handles,
                turn: Mutex::new(()),
            })
        }

        pub fn helpers(&self) -> usize {
            self.handles.len()
        }

        #[allow(
            unsafe_code,
            reason = "a borrowed job is lent to threads that outlive the borrow; see SAFETY"
        )]
        pub fn broadcast(&self, participants: usize, job: &(dyn Fn() + Sync)) {
            let helpers = participants.saturating_sub(1).min(self.handles.len());
            if helpers == 0 {
                return job();
            }
            let _turn = match self.turn.try_lock() {
                Ok(g) => g,
                Err(TryLockError::Poisoned(p)) => p.into_inner(),
                // Another loop holds the pool: this one runs alone, with the same result.
                Err(TryLockError::WouldBlock) => return job(),
            };
            // SAFETY: only the lifetime is changed. The workers call the job only between
            // publishing it below and `running` reaching zero, and `Wait` (dropped at the end of
            // this function, also when `job()` here unwinds) does not return before `running`
            // is zero and the job is withdrawn. So no worker can call it after the borrow ends.
            let erased: Job = unsafe {
                core::mem::transmute::<&(dyn Fn() + Sync + '_), &'static (dyn Fn() + Sync)>(job)
            };
            {
                let mut st = lock(&self.shared.state);
                st.generation = st.generation.wrapping_add(1);
                st.job = Some(erased);
                st.wanted = helpers;
                st.running = helpers;
            }
            self.shared.wake.notify_all();
            let wait = Wait(&self.shared);
            job();
            drop(wait);
            let panic = lock(&self.shared.state).panic.take();
            if let Some(p) = panic {
                std::panic::resume_unwind(p);
            }
        }
    }

    /// Waits, when dropped, until every helper has finished the current job, then withdraws it.
    struct Wait<'a>(&'a Shared);

    impl Drop for Wait<'_> {
        fn drop(&mut self) {
            let mut st = lock(&self.0.state);
            while st.running > 0 {
                st = self.0.done.wait(st).unwrap_or_else(PoisonError::into_inner);
            }
            st.job = None;
        }
    }

    impl Drop for Inner {
        fn drop(&mut self) {
            lock(&self.shared.state).quit = true;
            self.shared.wake.notify_all();
            for h in self.handles.drain(..) {
                // A worker catches its jobs' panics, so joining cannot fail in practice.
                let _ = h.join();
            }
        }
    }

    /// A worker's life: wait for a generation that wants it, run the job, report, repeat.
    fn work(shared: &Shared, id: usize) {
        let mut seen = 0u64;
        loop {
            let job = {
                let mut st = lock(&shared.state);
                loop {
                    if st.quit {
                        return;
                    }
                    if st.generation != seen {
                        seen = st.generation;
                        if let Some(job) = st.job.filter(|_| id < st.wanted) {
                            break job;
                        }
                    }
                    st = shared.wake.wait(st).unwrap_or_else(PoisonError::into_inner);
                }
            };
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(job));
            let mut st = lock(&shared.state);
            if let Err(p) = result {
                st.panic.get_or_insert(p);
            }
            st.running -= 1;
            if st.running == 0 {
                shared.done.notify_all();
            }
        }
    }

    /// Runs `job` on `participants` threads started for this call (a [`super::Par`] without a
    /// pool).
    pub fn scoped(participants: usize, job: &(dyn Fn() + Sync)) {
        std::thread::scope(|s| {
            for _ in 1..participants {
                s.spawn(job);
            }
            job();
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;
    use alloc::vec::Vec;
    use core::sync::atomic::AtomicUsize;

    fn pars(workers: &Workers) -> Vec<Par<'_>> {
        let mut v: Vec<Par<'_>> = [1, 2, 3, 8].map(Par::new).to_vec();
        v.push(Par {
            threads: workers.threads(),
            cancel: None,
            workers: Some(workers),
        });
        v
    }

    #[test]
    fn blocks_cover_every_row_once_whatever_the_thread_count() {
        let workers = Workers::new(3);
        for par in pars(&workers) {
            let mut out = vec![0.0f32; 7 * 5];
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
                    "threads {} row {r}",
                    par.threads
                );
            }
        }
    }

    #[test]
    fn a_set_flag_cancels() {
        let flag = AtomicBool::new(true);
        let workers = Workers::new(2);
        for w in [None, Some(&workers)] {
            let par = Par {
                threads: 2,
                cancel: Some(&flag),
                workers: w,
            };
            let mut out = vec![0.0f32; 100];
            assert_eq!(par.rows(&mut out, 10, |_, _| {}), Err(Cancelled));
        }
    }

    #[test]
    fn scratch_is_made_once_per_participating_thread() {
        let workers = Workers::new(4);
        for par in pars(&workers) {
            let made = AtomicUsize::new(0);
            let mut out = vec![0.0f32; 1000];
            par.blocks_with(
                &mut out,
                10,
                1,
                || {
                    made.fetch_add(1, Ordering::Relaxed);
                    Ok::<_, Cancelled>(())
                },
                |_, first, rows| rows.fill(first as f32),
            )
            .unwrap();
            let made = made.into_inner();
            assert!(made >= 1 && made <= par.threads.max(1), "{made}");
            assert!(out.chunks(10).enumerate().all(|(i, r)| r[0] == i as f32));
        }
    }

    #[cfg(feature = "std")]
    #[test]
    fn the_pool_is_reused_and_shared_loops_run_alone() {
        let workers = Workers::new(2);
        assert_eq!(workers.threads(), 2);
        let par = Par {
            threads: 2,
            cancel: None,
            workers: Some(&workers),
        };
        // Many loops on one pool; a loop nested in a kernel runs on its own thread.
        for round in 0..200 {
            let mut out = vec![0.0f32; 64];
            par.blocks(&mut out, 4, 1, |first, rows| {
                let mut inner = [0.0f32; 8];
                par.blocks(&mut inner, 1, 1, |i, v| v[0] = i as f32)
                    .unwrap();
                rows.fill(first as f32 + inner[7] + round as f32);
            })
            .unwrap();
            assert!(
                out.chunks(4)
                    .enumerate()
                    .all(|(i, r)| r[0] == (i + 7 + round) as f32)
            );
        }
    }

    #[cfg(feature = "std")]
    #[test]
    fn a_panicking_kernel_panics_the_caller_and_the_pool_survives() {
        let workers = Workers::new(2);
        let par = Par {
            threads: 2,
            cancel: None,
            workers: Some(&workers),
        };
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut out = vec![0.0f32; 64];
            par.blocks(&mut out, 1, 1, |first, _| assert!(first != 40, "boom"))
                .unwrap();
        }));
        assert!(caught.is_err());
        let mut out = vec![0.0f32; 64];
        par.blocks(&mut out, 1, 1, |first, v| v[0] = first as f32)
            .unwrap();
        assert_eq!(out[63], 63.0);
    }
}
