//! Never lose a file the user has: before anything is written, every planned output is checked
//! against the inputs and against projects.
//!
//! - An output that **is an input** is refused always: `grotto compile p.json -o p.json` would
//!   replace the project with its bytecode. "Is" means the same file, whatever the path says:
//!   compared by canonical path and, on Unix, by device and inode (so a hard link or a symbolic
//!   link to the input is caught too).
//! - An output over an existing **Grotto project** is refused unless forced (`--force`): a
//!   project is work, an image or a program can be made again from it.
//!
//! Checks run before the program runs, so a refusal costs nothing and writes nothing.

use std::path::{Path, PathBuf};

use crate::{ExportError, Refusal};

/// What a file is, to tell whether two paths name the same one.
#[derive(Clone, Debug, PartialEq, Eq)]
struct FileId {
    canonical: Option<PathBuf>,
    #[cfg(unix)]
    inode: Option<(u64, u64)>,
}

impl FileId {
    /// `None` when nothing exists at `path`.
    fn of(path: &Path) -> Option<FileId> {
        let meta = std::fs::metadata(path).ok()?;
        #[cfg(not(unix))]
        let _ = meta;
        Some(FileId {
            canonical: std::fs::canonicalize(path).ok(),
            #[cfg(unix)]
            inode: {
                use std::os::unix::fs::MetadataExt;
                Some((meta.dev(), meta.ino()))
            },
        })
    }

    fn same(&self, other: &FileId) -> bool {
        #[cfg(unix)]
        if let (Some(a), Some(b)) = (self.inode, other.inode) {
            return a == b;
        }
        matches!((&self.canonical, &other.canonical), (Some(a), Some(b)) if a == b)
    }
}

/// The inputs of one command, and whether projects may be overwritten.
#[derive(Clone, Debug)]
pub struct Guard {
    inputs: Vec<(PathBuf, FileId)>,
    force: bool,
}

impl Guard {
    /// A guard for a command reading `inputs`; `force` allows replacing projects (never inputs).
    pub fn new(inputs: &[&Path], force: bool) -> Self {
        Guard {
            inputs: inputs
                .iter()
                .filter_map(|p| Some((p.to_path_buf(), FileId::of(p)?)))
                .collect(),
            force,
        }
    }

    /// Refuses `target` if it is one of the inputs, or (unless forced) a Grotto project.
    pub fn check(&self, target: &Path) -> Result<(), ExportError> {
        let Some(id) = FileId::of(target) else {
            return Ok(());
        };
        let refuse = |reason| ExportError::Refused {
            path: target.to_path_buf(),
            reason,
        };
        if let Some((input, _)) = self.inputs.iter().find(|(_, i)| i.same(&id)) {
            return Err(refuse(Refusal::IsInput {
                input: input.clone(),
            }));
        }
        if !self.force && grotto_graph::project::is_project_file(target) {
            return Err(refuse(Refusal::IsProject));
        }
        Ok(())
    }

    /// [`Guard::check`] of every target, before any is written.
    pub fn check_all<'a>(
        &self,
        targets: impl IntoIterator<Item = &'a PathBuf>,
    ) -> Result<(), ExportError> {
        targets.into_iter().try_for_each(|t| self.check(t))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // reason: tests

    use super::*;

    #[test]
    fn inputs_are_refused_by_any_name_and_projects_unless_forced() {
        let dir = std::env::temp_dir().join(format!("grotto-guard-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("p.json");
        let project = grotto_graph::project::to_string(&grotto_graph::Graph::new());
        std::fs::write(&input, &project).unwrap();
        let other = dir.join("other.json");
        std::fs::write(&other, &project).unwrap();
        let image = dir.join("x.png");
        std::fs::write(&image, b"\x89PNG").unwrap();
        let plain_json = dir.join("data.json");
        std::fs::write(&plain_json, b"{\"format\": \"something else\"}").unwrap();
        for force in [false, true] {
            let g = Guard::new(&[&input], force);
            for same in [
                input.clone(),
                dir.join("sub/../p.json"),
                dir.join("./p.json"),
            ] {
                let e = g.check(&same).unwrap_err();
                assert!(
                    matches!(
                        e,
                        ExportError::Refused {
                            reason: Refusal::IsInput { .. },
                            ..
                        }
                    ),
                    "{e}"
                );
            }
            assert_eq!(
                g.check(&other).is_ok(),
                force,
                "a project is kept unless forced"
            );
            g.check(&image).unwrap();
            g.check(&plain_json).unwrap();
            g.check(&dir.join("new.gbc")).unwrap();
        }
        #[cfg(unix)]
        {
            let hard = dir.join("hard.json");
            std::fs::hard_link(&input, &hard).unwrap();
            let soft = dir.join("soft.gbc");
            std::os::unix::fs::symlink(&input, &soft).unwrap();
            let g = Guard::new(&[&input], true);
            assert!(g.check(&hard).is_err() && g.check(&soft).is_err());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
