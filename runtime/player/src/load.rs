//! From a file to an [`Intro`]: bytecode is validated as it is; a project is compiled through
//! graph-core first. The program runs on a thread of its own ([`Loader`]) while the window shows
//! its progress (the runtime's `Observer::progress`, one step per instruction). Every error is one
//! line naming the file and, for bytecode, the byte offset.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use grotto_runtime::{Executor, Intro, Limits, MAGIC, Observer, Program, ValidatedProgram};

/// Largest project file read (as the command line's limit).
const MAX_PROJECT_BYTES: u64 = 256 << 20;

/// Reads `path`, refusing a file longer than `max` bytes before reading it all.
pub fn read_limited(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "{}: longer than the {max} bytes accepted",
            path.display()
        ));
    }
    Ok(bytes)
}

/// The validated program in `path`: bytecode (by its magic bytes), or a project compiled.
pub fn program(path: &Path) -> Result<ValidatedProgram, String> {
    let limits = Limits::default();
    let max = u64::from(limits.max_program_bytes).max(MAX_PROJECT_BYTES);
    let bytes = read_limited(path, max)?;
    program_of(path, &bytes)
}

/// The validated program of a file's bytes (`path` names it in messages).
pub fn program_of(path: &Path, bytes: &[u8]) -> Result<ValidatedProgram, String> {
    let limits = Limits::default();
    if bytes.starts_with(&MAGIC) {
        return Program::load(bytes, &limits).map_err(|e| format!("{}: {e}", path.display()));
    }
    let name = path.display().to_string();
    let loaded = grotto_graph::project::from_bytes(bytes, &name).map_err(|e| e.to_string())?;
    grotto_graph::compile(&loaded.graph)
        .map(|c| c.program)
        .map_err(|e| format!("{name}: {}", e.describe(&loaded.graph)))
}

/// How far a run is: instructions done of all.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicU64,
    total: AtomicU64,
}

impl Progress {
    /// Done as a fraction in [0, 1] (0 before the run starts).
    pub fn fraction(&self) -> f32 {
        let total = self.total.load(Ordering::Relaxed);
        if total == 0 {
            return 0.0;
        }
        (self.done.load(Ordering::Relaxed) as f64 / total as f64).clamp(0.0, 1.0) as f32
    }
}

struct Watcher<'a>(&'a Progress);

impl Observer for Watcher<'_> {
    fn progress(&mut self, done: usize, total: usize) {
        self.0.total.store(total as u64, Ordering::Relaxed);
        self.0.done.store(done as u64, Ordering::Relaxed);
    }
}

/// What loading took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Reading and validating (and compiling a project).
    pub compile: Duration,
    /// Running the program.
    pub run: Duration,
}

/// A program run into an intro.
#[derive(Debug)]
pub struct Loaded {
    pub intro: Intro,
    pub timings: Timings,
}

/// Reads, validates, runs: the whole load on the calling thread.
pub fn load(
    path: &Path,
    progress: &Progress,
    cancel: Option<&AtomicBool>,
) -> Result<Loaded, String> {
    let start = Instant::now();
    let program = program(path)?;
    let compiled = Instant::now();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let outputs = Executor::with_threads(threads)
        .run_observed(&program, &mut Watcher(progress), cancel)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let ran = Instant::now();
    let intro = Intro::new(&outputs).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Loaded {
        intro,
        timings: Timings {
            compile: compiled - start,
            run: ran - compiled,
        },
    })
}

/// A load running on its own thread.
#[derive(Debug)]
pub struct Loader {
    pub path: PathBuf,
    pub progress: Arc<Progress>,
    cancel: Arc<AtomicBool>,
    handle: Option<JoinHandle<Result<Loaded, String>>>,
}

impl Loader {
    pub fn start(path: &Path) -> Self {
        let progress = Arc::new(Progress::default());
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c, owned) = (
            Arc::clone(&progress),
            Arc::clone(&cancel),
            path.to_path_buf(),
        );
        let handle = std::thread::Builder::new()
            .name("grotto load".into())
            .spawn(move || load(&owned, &p, Some(&c)))
            .ok();
        Loader {
            path: path.to_path_buf(),
            progress,
            cancel,
            handle,
        }
    }

    /// The result once the thread is done; `None` while it runs.
    pub fn poll(&mut self) -> Option<Result<Loaded, String>> {
        if self.handle.as_ref().is_some_and(|h| !h.is_finished()) {
            return None;
        }
        Some(self.join())
    }

    fn join(&mut self) -> Result<Loaded, String> {
        match self.handle.take() {
            Some(h) => h.join().unwrap_or_else(|_| {
                Err(format!(
                    "{}: the load stopped unexpectedly",
                    self.path.display()
                ))
            }),
            None => Err(format!(
                "{}: could not start a thread to load it",
                self.path.display()
            )),
        }
    }

    /// Blocks until the result is in.
    pub fn wait(mut self) -> Result<Loaded, String> {
        self.join()
    }
}

impl Drop for Loader {
    /// A load that is no longer wanted (a newer reload, the window closed) stops early.
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}
