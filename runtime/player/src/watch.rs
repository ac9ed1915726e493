//! `--watch`: notices when the played file changes on disk (the `notify` crate: inotify on Linux,
//! FSEvents on macOS). The *folder* is watched, not the file, because editors and Grotto itself
//! save by writing a temporary file and renaming it over the old one, which replaces the file a
//! watch on it would follow; events are kept when they name the file.

use std::path::{Path, PathBuf};

use notify::{EventKind, RecursiveMode, Watcher};

/// A running watch; dropping it stops it.
#[derive(Debug)]
pub struct Watch {
    _watcher: notify::RecommendedWatcher,
    pub path: PathBuf,
}

/// Watches `path`; `changed` runs (on the watcher's thread) whenever the file is written,
/// created or renamed into place.
pub fn watch(path: &Path, changed: impl Fn() + Send + 'static) -> Result<Watch, String> {
    let name = path
        .file_name()
        .ok_or_else(|| {
            format!(
                "{}: cannot watch a path without a file name",
                path.display()
            )
        })?
        .to_os_string();
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        let Ok(event) = event else {
            return;
        };
        let relevant = matches!(
            event.kind,
            EventKind::Create(_) | EventKind::Modify(_) | EventKind::Any
        );
        if relevant && event.paths.iter().any(|p| p.file_name() == Some(&name)) {
            changed();
        }
    })
    .map_err(|e| format!("{}: cannot watch: {e}", path.display()))?;
    watcher
        .watch(&folder, RecursiveMode::NonRecursive)
        .map_err(|e| format!("{}: cannot watch: {e}", folder.display()))?;
    Ok(Watch {
        _watcher: watcher,
        path: path.to_path_buf(),
    })
}
