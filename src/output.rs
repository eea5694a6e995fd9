//! Output folders that are never left half-written.
//!
//! A run writes into a staging folder next to its output folder; `commit` then swaps
//! it in with two renames. A run killed at any moment leaves the previous complete
//! output or none, never a truncated file. `prepare` creates the staging folder, checks
//! that the file system has room for the expected size and that a file can be written
//! there, before any simulation starts, so an unwritable folder or a full disk is
//! reported at once. Files are not fsync'ed: the
//! renames make them safe against a killed process (the kernel keeps what was
//! written), which is the failure a long sweep on a shared machine meets.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file or folder that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {what}: {source}")]
pub struct OutputError {
    pub path: PathBuf,
    pub what: &'static str,
    #[source]
    pub source: std::io::Error,
}

fn error<'a>(path: &'a Path, what: &'static str) -> impl FnOnce(std::io::Error) -> OutputError + 'a {
    move |source| OutputError { path: path.to_path_buf(), what, source }
}

/// A folder being filled, to become `target` on `commit`.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
}

impl Staging {
    /// Creates the staging folder beside `target` and checks that `expected_bytes` fit.
    pub fn prepare(target: &Path, expected_bytes: usize) -> Result<Staging, OutputError> {
        let name = target.file_name().map_or("output".into(), |n| n.to_string_lossy().into_owned());
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(error(parent, "cannot create the output folder's parent"))?;
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(error(&staging, "cannot clear an old staging folder"))?;
        }
        std::fs::create_dir(&staging).map_err(error(&staging, "cannot create the staging folder"))?;
        // the room on the file system, then a probe write into the staging folder
        let probe = staging.join(".write-check");
        let room = fs4::available_space(&staging).and_then(|available| {
            if available < expected_bytes as u64 {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::StorageFull,
                    format!("{available} bytes free, {expected_bytes} needed"),
                ));
            }
            std::fs::write(&probe, b"dacr")?;
            std::fs::remove_file(&probe)
        });
        if let Err(source) = room {
            let _ = std::fs::remove_dir_all(&staging);
            return Err(OutputError {
                path: parent.to_path_buf(),
                what: "the output does not fit (or cannot be written)",
                source,
            });
        }
        Ok(Staging { target: target.to_path_buf(), staging })
    }

    /// The folder the files are written into until `commit`.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the files will be in after `commit`.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes one file into the staging folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.staging.join(name);
        let mut f = std::fs::File::create(&path).map_err(error(&path, "cannot create"))?;
        f.write_all(bytes).map_err(error(&path, "cannot write"))
    }

    /// Puts the staging folder in place of the target (the old target, if any, goes).
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        let old = self.staging.with_extension("old");
        if self.target.exists() {
            std::fs::rename(&self.target, &old)
                .map_err(error(&self.target, "cannot move the previous output aside"))?;
        }
        std::fs::rename(&self.staging, &self.target).map_err(error(&self.target, "cannot move the new output in"))?;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(error(&old, "cannot remove the previous output"))?;
        }
        Ok(self.target.clone())
    }

    /// Drops the staging folder without touching the target.
    pub fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("dacr-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_commit_replaces_the_previous_output_whole() {
        let root = scratch("commit");
        let target = root.join("run");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("stale.csv"), "old").unwrap();
        let staging = Staging::prepare(&target, 1000).unwrap();
        staging.write("summary.json", b"{}").unwrap();
        assert!(!target.join("summary.json").exists(), "nothing is visible before the commit");
        staging.commit().unwrap();
        assert_eq!(std::fs::read(target.join("summary.json")).unwrap(), b"{}");
        assert!(!target.join("stale.csv").exists());
        let leftovers: Vec<_> = std::fs::read_dir(&root).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "only the output folder remains");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn an_abandoned_run_leaves_the_previous_output() {
        let root = scratch("abandon");
        let target = root.join("run");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("summary.json"), "previous").unwrap();
        let staging = Staging::prepare(&target, 10).unwrap();
        staging.write("summary.json", b"new").unwrap();
        staging.abandon();
        assert_eq!(std::fs::read_to_string(target.join("summary.json")).unwrap(), "previous");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn an_output_larger_than_the_free_space_is_refused_before_any_work() {
        let root = scratch("full");
        let error = Staging::prepare(&root.join("run"), usize::MAX / 2).unwrap_err();
        let message =
            format!("{error}: {}", std::error::Error::source(&error).map(|s| s.to_string()).unwrap_or_default());
        assert!(message.contains("does not fit") && message.contains("bytes free"), "{message}");
        assert!(!root.join("run").exists());
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn an_unwritable_place_is_an_error_before_any_work() {
        let root = scratch("unwritable");
        std::fs::create_dir_all(&root).unwrap();
        let blocker = root.join("file");
        std::fs::write(&blocker, "a file, not a folder").unwrap();
        let error = Staging::prepare(&blocker.join("run"), 10).unwrap_err();
        assert!(error.to_string().contains("file"), "{error}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
