//! The program being played and its reloads: the first load, then (with `--watch`) a reload each
//! time the file changes. A reload that fails keeps the last good program playing and holds the
//! error for the screen; one that succeeds replaces the program and clears it. A change while a
//! reload runs starts another one after it, so the last save always wins.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use grotto_runtime::Intro;

use crate::load::{Loaded, Loader, Progress, Timings};

/// What a poll of the session brought.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// The first load finished.
    Loaded(Timings),
    /// The first load failed: nothing to play.
    Failed(String),
    /// A reload replaced the program.
    Reloaded,
    /// A reload failed; the last good program goes on.
    ReloadFailed(String),
}

#[derive(Debug)]
pub struct Session {
    path: PathBuf,
    /// The last good program.
    pub intro: Option<Intro>,
    /// Why the last reload failed, until one succeeds.
    pub error: Option<String>,
    loader: Option<Loader>,
    /// Set (from any thread) when the file changed.
    changed: Arc<AtomicBool>,
    pub reloads: u64,
}

impl Session {
    /// Starts loading `path`.
    pub fn new(path: &Path) -> Self {
        Session {
            path: path.to_path_buf(),
            intro: None,
            error: None,
            loader: Some(Loader::start(path)),
            changed: Arc::new(AtomicBool::new(false)),
            reloads: 0,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A flag a watcher sets when the file changes (checked by [`Session::poll`]).
    pub fn change_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.changed)
    }

    /// The running load's progress (the loading screen's bar).
    pub fn progress(&self) -> Option<&Progress> {
        self.loader.as_ref().map(|l| &*l.progress)
    }

    pub fn is_loading(&self) -> bool {
        self.loader.is_some()
    }

    /// Starts a reload now (or after the one running).
    pub fn request_reload(&self) {
        self.changed.store(true, Ordering::Relaxed);
    }

    /// Takes a finished load's result and starts a reload the file asked for.
    pub fn poll(&mut self) -> Option<Event> {
        let mut event = None;
        if let Some(loader) = &mut self.loader
            && let Some(result) = loader.poll()
        {
            self.loader = None;
            event = Some(self.apply(result));
        }
        if self.loader.is_none()
            && self.intro.is_some()
            && self.changed.swap(false, Ordering::Relaxed)
        {
            self.loader = Some(Loader::start(&self.path));
        }
        event
    }

    fn apply(&mut self, result: Result<Loaded, String>) -> Event {
        let first = self.intro.is_none();
        match result {
            Ok(loaded) => {
                self.intro = Some(loaded.intro);
                self.error = None;
                if first {
                    Event::Loaded(loaded.timings)
                } else {
                    self.reloads += 1;
                    Event::Reloaded
                }
            }
            Err(e) if first => Event::Failed(e),
            Err(e) => {
                self.error = Some(e.clone());
                Event::ReloadFailed(e)
            }
        }
    }
}
