//! The one atomic writer: every file Grotto writes (projects, autosaves, and the exporters'
//! images, meshes and programs) goes through [`write_atomic`], so a crash, a kill or a full disk
//! leaves either the old file or the complete new one, never a torn or a lost one.
//!
//! How: the bytes go to a temporary file beside the target, which is synced and then renamed over
//! the target (a rename within one folder is atomic), and the folder is synced. The rules around
//! that, each tested:
//!
//! - **Links are followed.** A symbolic link keeps pointing where it pointed: the file it names
//!   is replaced (the temporary file goes next to that file), not the link. A link to nothing is
//!   refused, as is a target that is a folder or not a regular file — before anything is written.
//! - **Modes.** A new file gets the usual `0666 & !umask`. Rewriting an existing regular file keeps
//!   its permission bits (and, where allowed, its owner and group); set-id bits are dropped, as any
//!   rewrite drops them.
//! - **Temporary files never outlive an error.** On every error path after the temporary file was
//!   created it is removed. A process killed mid-write cannot clean up, so each write first
//!   removes stale temporary files of its own pattern next to the target: those whose process is
//!   gone (Linux: no `/proc/PID`), or, where that cannot be told, those older than an hour.
//!   Temporary files are named `.NAME.grotto-PID-N.tmp`; nothing else is ever deleted.
//!
//! The `atomic-write-file` crate was used before; it copied a link's own mode (0777) onto the new
//! file, replaced the link with a regular file, and left its temporary file behind when the rename
//! failed. The writer is small enough to own.

use std::ffi::{OsStr, OsString};
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

/// A temporary file older than this is stale even when its process cannot be checked.
const STALE_AFTER: Duration = Duration::from_secs(3600);

/// The suffix of every temporary file.
const TEMP_SUFFIX: &str = ".tmp";

/// Writes `bytes` to `path` atomically: a crash leaves either the old file or the new one.
/// Errors are the operating system's, or say why the target was refused (a folder, a link to
/// nothing, not a regular file); the caller names the path.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(path, bytes, &mut |_| Ok(()))
}

/// The steps of a write after the temporary file exists, where a test can make it fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    Created,
    Written,
    Synced,
}

fn write_with(
    path: &Path,
    bytes: &[u8],
    fault: &mut dyn FnMut(Step) -> io::Result<()>,
) -> io::Result<()> {
    let target = resolve(path)?;
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "names no file"))?
        .to_os_string();
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    remove_stale(&dir, &name);
    let existing = fs::metadata(&target).ok().filter(fs::Metadata::is_file);
    let (temp, mut file) = create_temp(&dir, &name)?;
    let mut temp = TempFile {
        path: temp,
        keep: false,
    };
    fault(Step::Created)?;
    if let Some(meta) = &existing {
        keep_mode(&file, meta)?;
    }
    file.write_all(bytes)?;
    fault(Step::Written)?;
    file.sync_all()?;
    drop(file);
    fault(Step::Synced)?;
    fs::rename(&temp.path, &target)?;
    temp.keep = true;
    sync_dir(&dir);
    Ok(())
}

/// The file a write to `path` replaces: `path` itself, or where its links lead.
fn resolve(path: &Path) -> io::Result<PathBuf> {
    let meta = match fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(e) => return Err(e),
    };
    let (target, meta) = if meta.file_type().is_symlink() {
        let real = fs::canonicalize(path).map_err(|e| match e.kind() {
            io::ErrorKind::NotFound => io::Error::new(
                io::ErrorKind::NotFound,
                "is a symbolic link to a file that does not exist; not written",
            ),
            _ => e,
        })?;
        let meta = fs::metadata(&real)?;
        (real, meta)
    } else {
        (path.to_path_buf(), meta)
    };
    if meta.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "is a folder, not a file; not written",
        ));
    }
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "is not a regular file; not written",
        ));
    }
    Ok(target)
}

/// Removes the temporary file unless it became the target.
struct TempFile {
    path: PathBuf,
    keep: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.keep {
            // Nothing more can be done about a file that cannot be removed; the next write
            // next to it retries once its process is gone.
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// `.NAME.grotto-` — every temporary file of target NAME starts so.
fn temp_prefix(name: &OsStr) -> OsString {
    let mut prefix = OsString::from(".");
    prefix.push(name);
    prefix.push(".grotto-");
    prefix
}

fn create_temp(dir: &Path, name: &OsStr) -> io::Result<(PathBuf, File)> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let pid = std::process::id();
    let mut last = None;
    for _ in 0..64 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut file_name = temp_prefix(name);
        file_name.push(format!("{pid}-{n}{TEMP_SUFFIX}"));
        let path = dir.join(file_name);
        // `create_new`: never opens (and so never truncates) an existing file, never follows a
        // link planted under the temporary name. New files get 0666 & !umask.
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(file) => return Ok((path, file)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no free temporary file name")))
}

/// Gives the new file the permission bits (and owner, where allowed) of the file it replaces.
#[cfg(unix)]
fn keep_mode(file: &File, old: &fs::Metadata) -> io::Result<()> {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    file.set_permissions(fs::Permissions::from_mode(old.mode() & 0o777))?;
    // Only a privileged process may give a file away; for others this is a no-op or refused, and
    // the new file is then theirs, as a new file would be.
    let _ = std::os::unix::fs::fchown(file, Some(old.uid()), Some(old.gid()));
    Ok(())
}

#[cfg(not(unix))]
fn keep_mode(file: &File, old: &fs::Metadata) -> io::Result<()> {
    file.set_permissions(old.permissions())
}

/// Syncs the folder so the rename itself survives a power cut (best effort: not every platform
/// can open a folder).
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Removes temporary files of target `name` in `dir` left by processes that no longer run.
fn remove_stale(dir: &Path, name: &OsStr) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let prefix = temp_prefix(name);
    let prefix = prefix.as_encoded_bytes();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.as_encoded_bytes().strip_prefix(prefix) else {
            continue;
        };
        let Some(pid) = temp_pid(rest) else {
            continue;
        };
        if is_stale(pid, &entry) {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// The process id in `PID-N.tmp`, if the rest of a name has exactly that form.
fn temp_pid(rest: &[u8]) -> Option<u32> {
    let rest = rest.strip_suffix(TEMP_SUFFIX.as_bytes())?;
    let dash = rest.iter().position(|b| *b == b'-')?;
    let (pid, n) = (&rest[..dash], &rest[dash + 1..]);
    let digits = |s: &[u8]| !s.is_empty() && s.iter().all(u8::is_ascii_digit);
    if !digits(pid) || !digits(n) {
        return None;
    }
    std::str::from_utf8(pid).ok()?.parse().ok()
}

fn is_stale(pid: u32, entry: &fs::DirEntry) -> bool {
    let old = || {
        entry
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| SystemTime::now().duration_since(t).ok())
            .is_some_and(|age| age >= STALE_AFTER)
    };
    if pid == std::process::id() {
        // Maybe another thread's write in progress; or a reused id of a long-dead process.
        return old();
    }
    match process_alive(pid) {
        Some(alive) => !alive,
        None => old(),
    }
}

/// Whether process `pid` runs, where the platform can tell.
fn process_alive(pid: u32) -> Option<bool> {
    if cfg!(target_os = "linux") && Path::new("/proc/self").exists() {
        Some(Path::new("/proc").join(pid.to_string()).exists())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // reason: tests

    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("grotto-atomic-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failure_at_any_step_keeps_the_old_file_and_leaves_no_temporary_file() {
        let d = dir("fault");
        let path = d.join("a.json");
        fs::write(&path, "old").unwrap();
        for step in [Step::Created, Step::Written, Step::Synced] {
            let e = write_with(&path, b"new", &mut |s| {
                if s == step {
                    Err(io::Error::other("injected"))
                } else {
                    Ok(())
                }
            })
            .unwrap_err();
            assert_eq!(e.to_string(), "injected");
            assert_eq!(fs::read_to_string(&path).unwrap(), "old", "{step:?}");
            assert_eq!(names(&d), ["a.json"], "{step:?}");
        }
        write_atomic(&path, b"new").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn a_folder_or_a_missing_folder_is_refused_before_anything_is_written() {
        let d = dir("folder");
        fs::create_dir(d.join("sub")).unwrap();
        let e = write_atomic(&d.join("sub"), b"x").unwrap_err();
        assert!(e.to_string().contains("is a folder"), "{e}");
        assert!(write_atomic(&d.join("missing/x.png"), b"x").is_err());
        assert_eq!(names(&d), ["sub"]);
        assert!(names(&d.join("sub")).is_empty());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn temp_names_are_recognised_exactly() {
        assert_eq!(temp_pid(b"123-4.tmp"), Some(123));
        for bad in [
            &b"123-4.tmpx"[..],
            b"-4.tmp",
            b"12a-4.tmp",
            b"123-.tmp",
            b"123.tmp",
        ] {
            assert_eq!(temp_pid(bad), None, "{}", String::from_utf8_lossy(bad));
        }
    }

    #[test]
    fn stale_temporary_files_of_dead_processes_are_removed_and_others_kept() {
        let d = dir("stale");
        let path = d.join("p.json");
        // No process has id 4294967295 (Linux caps ids at 2^22); process 1 always runs.
        let dead = d.join(".p.json.grotto-4294967295-0.tmp");
        let alive = d.join(".p.json.grotto-1-0.tmp");
        let other_target = d.join(".q.json.grotto-4294967295-0.tmp");
        let look_alike = d.join(".p.json.grotto-4294967295-0.tmp.keep");
        for f in [&dead, &alive, &other_target, &look_alike] {
            fs::write(f, "partial").unwrap();
        }
        write_atomic(&path, b"{}").unwrap();
        let left = names(&d);
        assert!(!left.contains(&".p.json.grotto-4294967295-0.tmp".to_string()));
        if cfg!(target_os = "linux") {
            assert!(alive.exists(), "a live process's file is kept");
        }
        assert!(other_target.exists() && look_alike.exists() && path.exists());
        let _ = fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn new_files_get_the_usual_mode_and_rewrites_keep_theirs() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir("mode");
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o7777;
        // What `File::create` gives here is 0666 & !umask.
        let reference = d.join("reference");
        File::create(&reference).unwrap();
        let fresh = d.join("fresh.png");
        write_atomic(&fresh, b"1").unwrap();
        assert_eq!(mode(&fresh), mode(&reference));
        fs::set_permissions(&fresh, fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&fresh, b"2").unwrap();
        assert_eq!(mode(&fresh), 0o640);
        fs::set_permissions(&fresh, fs::Permissions::from_mode(0o4755)).unwrap();
        write_atomic(&fresh, b"3").unwrap();
        assert_eq!(mode(&fresh), 0o755, "set-id bits are dropped");
        let _ = fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn links_are_followed_and_a_link_to_nothing_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir("link");
        fs::create_dir(d.join("real")).unwrap();
        let target = d.join("real/project.json");
        fs::write(&target, "old").unwrap();
        fs::set_permissions(&target, fs::Permissions::from_mode(0o600)).unwrap();
        let link = d.join("link.json");
        std::os::unix::fs::symlink("real/project.json", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(
            fs::metadata(&target).unwrap().permissions().mode() & 0o777,
            0o600
        );
        let dangling = d.join("dangling.json");
        std::os::unix::fs::symlink("real/nothing.json", &dangling).unwrap();
        let e = write_atomic(&dangling, b"x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(!d.join("real/nothing.json").exists());
        assert!(
            fs::symlink_metadata(&dangling)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(names(&d), ["dangling.json", "link.json", "real"]);
        assert_eq!(names(&d.join("real")), ["project.json"]);
        let _ = fs::remove_dir_all(&d);
    }
}
