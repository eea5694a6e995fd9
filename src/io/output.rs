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

/// A file or folder that could not be written. `path` is always a place the user named
/// (the output folder, a file in it, the file to write), never the staging folder or
/// temporary file dacr writes into first, whose names mean nothing to the user.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {what}: {source}")]
pub struct OutputError {
    pub path: PathBuf,
    pub what: String,
    #[source]
    pub source: std::io::Error,
}

fn error<'a>(path: &'a Path, what: &'a str) -> impl FnOnce(std::io::Error) -> OutputError + 'a {
    move |source| OutputError { path: path.to_path_buf(), what: what.to_string(), source }
}

/// The file that marks a folder as a dacr output, which the next run may replace.
pub const MARKER: &str = ".dacr-output";

const MARKER_TEXT: &[u8] = b"a dacr output folder: the next run into it replaces it whole\n";

fn refused(path: &Path, why: &str) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        what: "refused as an output folder".into(),
        source: std::io::Error::new(std::io::ErrorKind::AlreadyExists, why.to_string()),
    }
}

/// Refuses a target that is not free, an empty folder or an earlier output.
fn check_replaceable(target: &Path) -> Result<(), OutputError> {
    let Ok(meta) = std::fs::symlink_metadata(target) else { return Ok(()) };
    if meta.file_type().is_symlink() {
        return Err(refused(target, "is a symbolic link; give the folder it points to, or another --out"));
    }
    if !meta.is_dir() {
        return Err(refused(target, "exists and is not a folder (outputs are a folder of files); give another --out"));
    }
    if let (Ok(here), Ok(there)) = (std::env::current_dir().and_then(|d| d.canonicalize()), target.canonicalize())
        && here.starts_with(&there)
    {
        return Err(refused(target, "is the current folder or holds it; give a folder of its own, e.g. out/run"));
    }
    let entries = std::fs::read_dir(target).map_err(error(target, "cannot read the output folder"))?;
    let names: Vec<std::ffi::OsString> = entries.flatten().map(|e| e.file_name()).collect();
    if target.join(MARKER).is_file() || names.iter().all(|n| n.to_str().is_some_and(is_output_file)) {
        return Ok(());
    }
    Err(refused(
        target,
        "holds files dacr did not write, and an output folder is replaced whole; give another --out, or empty it",
    ))
}

/// Whether a file name is one dacr writes into an output folder (so a folder of only
/// these, written before outputs were marked, is an earlier output too).
fn is_output_file(name: &str) -> bool {
    const NAMES: [&str; 23] = [
        "summary.json",
        "report.html",
        "timing.json",
        "timeseries.csv",
        "events.csv",
        "run.json",
        "clearance.svg",
        "fig12_joint_rates.svg",
        "fig13_joints.svg",
        "fig14_relative_position.svg",
        "fig15_relative_error.svg",
        "fig16_head_paths.svg",
        "fig_face_depth.svg",
        "fig_cut_section.svg",
        "fig_removed_volume.svg",
        "fig6_single_arm_workspace.svg",
        "fig7_associated_workspace.svg",
        "fig8_projection_sections.svg",
        "workspace_left_mode1.ply",
        "workspace_left_mode2.ply",
        "workspace_right_mode1.ply",
        "workspace_right_mode2.ply",
        "collision_free_region.svg",
    ];
    NAMES.contains(&name) || (name.starts_with("metrics_vs_") && name.ends_with(".svg"))
}

/// Clears what a killed run left beside `target`: the previous output moved aside
/// goes back if the new one never arrived (else it goes), and staging folders of
/// processes that no longer run go.
fn recover(parent: &Path, name: &str, target: &Path) -> Result<(), OutputError> {
    let aside_name = format!(".{name}.old");
    let aside = parent.join(&aside_name);
    // only an earlier output moved aside by dacr (marked), never a folder of the user's
    if aside.join(MARKER).is_file() {
        if std::fs::symlink_metadata(target).is_err() {
            let what =
                format!("cannot put back the previous output, which an interrupted run left beside it as {aside_name}");
            std::fs::rename(&aside, target).map_err(error(target, &what))?;
        } else {
            let what = format!("cannot remove the previous output an interrupted run left beside it as {aside_name}");
            std::fs::remove_dir_all(&aside).map_err(error(target, &what))?;
        }
    }
    // the staging folders: once a folder a process (a sweep prepares every run folder in
    // one), and only this machine's and process namespace's (on a shared file system
    // another machine's or container's run may be alive)
    static SCANNED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
    {
        let mut scanned = SCANNED.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if scanned.iter().any(|p| p == parent) {
            return Ok(());
        }
        scanned.push(parent.to_path_buf());
    }
    let mine = format!(".partial-{}-", host());
    let Ok(entries) = std::fs::read_dir(parent) else { return Ok(()) };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) =
            file_name.to_str().and_then(|n| n.starts_with('.').then_some(n)?.rsplit_once(&mine)).map(|(_, pid)| pid)
        else {
            continue;
        };
        if pid.parse::<u32>().is_ok_and(|pid| pid != std::process::id() && !process_runs(pid)) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
    Ok(())
}

/// Where this process's id means something: the machine's name and, on Linux, the
/// process-id namespace (containers sharing a file system and a host name differ in it).
fn host() -> String {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_default();
    let namespace =
        std::fs::read_link("/proc/self/ns/pid").map(|l| l.to_string_lossy().into_owned()).unwrap_or_default();
    let name: String =
        format!("{}{namespace}", name.trim()).chars().filter(|c| c.is_ascii_alphanumeric() || *c == '-').collect();
    if name.is_empty() { "host".into() } else { name }
}

/// Whether a process with this id runs (where that cannot be known: assume it does).
fn process_runs(pid: u32) -> bool {
    if cfg!(target_os = "linux") { Path::new("/proc").join(pid.to_string()).exists() } else { true }
}

/// A folder being filled, to become `target` on `commit`.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
}

impl Staging {
    /// Creates the staging folder beside `target` and checks that `expected_bytes` fit.
    ///
    /// `target` must be free, an empty folder or an earlier output (it holds
    /// [`MARKER`]): an output folder is replaced whole, so a file, a device, a link or
    /// a folder of other files there is refused, as is the current folder or one that
    /// holds it. What a killed run left beside it is cleared first: a previous output
    /// moved aside is put back if the new one never arrived, and staging folders of
    /// processes that no longer run are removed.
    pub fn prepare(target: &Path, expected_bytes: usize) -> Result<Staging, OutputError> {
        let name = match target.file_name() {
            Some(n) if !matches!(target.components().next_back(), Some(std::path::Component::ParentDir)) => {
                n.to_string_lossy().into_owned()
            }
            _ => return Err(refused(target, "is not a folder name dacr can replace")),
        };
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(error(parent, "cannot create the output folder's parent"))?;
        recover(parent, &name, target)?;
        check_replaceable(target)?;
        // the staging folder's name is dacr's own: messages name the target
        let staging = parent.join(format!(".{name}.partial-{}-{}", host(), std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging)
                .map_err(error(target, "cannot clear what an earlier write of this output left beside it"))?;
        }
        std::fs::create_dir(&staging).map_err(error(target, "cannot create the output folder"))?;
        std::fs::write(staging.join(MARKER), MARKER_TEXT)
            .map_err(error(target, "cannot write into the output folder"))?;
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
                path: target.to_path_buf(),
                what: "the output does not fit (or cannot be written)".into(),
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

    /// Writes one file into the staging folder (an error names it in the target).
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let shown = self.target.join(name);
        let mut f = std::fs::File::create(self.staging.join(name)).map_err(error(&shown, "cannot create"))?;
        f.write_all(bytes).map_err(error(&shown, "cannot write"))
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
            std::fs::remove_dir_all(&old).map_err(error(&self.target, "cannot remove the previous output"))?;
        }
        Ok(self.target.clone())
    }

    /// Drops the staging folder without touching the target.
    pub fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

/// Writes one file whole or not at all: into a temporary file beside it, then renamed
/// over it, so a killed or failed write leaves the previous file or none.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    if path.is_dir() {
        return Err(refused(path, "is a folder; give a file name"));
    }
    let name = path.file_name().map_or("output".into(), |n| n.to_string_lossy().into_owned());
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let temporary = parent.join(format!(".{name}.partial-{}-{}", host(), std::process::id()));
    let written = std::fs::File::create(&temporary)
        .and_then(|mut f| f.write_all(bytes))
        .map_err(error(path, "cannot write"))
        .and_then(|()| std::fs::rename(&temporary, path).map_err(error(path, "cannot move the new file in")));
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written
}

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Plot(#[from] crate::io::plot::PlotError),
    #[error("summary.json: {0}")]
    Json(#[from] serde_json::Error),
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
        std::fs::write(target.join(MARKER), "").unwrap();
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
        // an output written before outputs were marked: only files dacr writes
        std::fs::write(target.join("summary.json"), "previous").unwrap();
        std::fs::write(target.join("fig12_joint_rates.svg"), "previous").unwrap();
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

    #[test]
    fn a_file_a_link_or_a_folder_of_other_files_is_refused_and_left_as_it_was() {
        let root = scratch("refused");
        std::fs::create_dir_all(root.join("theirs")).unwrap();
        std::fs::write(root.join("theirs/precious.txt"), "keep").unwrap();
        std::fs::write(root.join("a-file"), "keep").unwrap();
        std::os::unix::fs::symlink(root.join("theirs"), root.join("a-link")).unwrap();
        // named like dacr's figures, but not one of them
        std::fs::create_dir_all(root.join("figures")).unwrap();
        std::fs::write(root.join("figures/fig2_results.svg"), "keep").unwrap();
        for (name, why) in [
            ("theirs", "files dacr did not write"),
            ("a-file", "not a folder"),
            ("a-link", "link"),
            ("figures", "files dacr did not write"),
        ] {
            let error = Staging::prepare(&root.join(name), 10).unwrap_err();
            let message = format!("{error}");
            assert!(message.contains(name) && message.contains(why), "{message}");
        }
        assert_eq!(std::fs::read_to_string(root.join("theirs/precious.txt")).unwrap(), "keep");
        assert_eq!(std::fs::read_to_string(root.join("a-file")).unwrap(), "keep");
        let names: Vec<_> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 4, "no staging folder is left: {names:?}");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn the_current_folder_and_those_holding_it_are_refused() {
        let here = std::env::current_dir().unwrap();
        for target in [here.clone(), here.parent().unwrap().to_path_buf()] {
            let message = Staging::prepare(&target, 10).unwrap_err().to_string();
            assert!(message.contains("current folder"), "{message}");
        }
    }

    #[test]
    fn what_a_run_killed_in_the_swap_left_is_recovered() {
        let root = scratch("recover");
        std::fs::create_dir_all(&root).unwrap();
        // killed after moving the previous output aside, before the new one came in
        let aside = root.join(".run.old");
        std::fs::create_dir_all(&aside).unwrap();
        std::fs::write(aside.join(MARKER), "").unwrap();
        std::fs::write(aside.join("summary.json"), "previous").unwrap();
        // and a staging folder of a process that no longer runs
        let dead = root.join(format!(".run.partial-{}-{}", host(), u32::MAX));
        std::fs::create_dir_all(&dead).unwrap();
        std::fs::write(dead.join("timeseries.csv"), "torn").unwrap();
        let staging = Staging::prepare(&root.join("run"), 10).unwrap();
        assert_eq!(std::fs::read_to_string(root.join("run/summary.json")).unwrap(), "previous");
        assert!(!aside.exists() && !dead.exists());
        staging.write("summary.json", b"new").unwrap();
        staging.commit().unwrap();
        assert_eq!(std::fs::read_to_string(root.join("run/summary.json")).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("run")]);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_file_is_written_whole_and_a_failed_write_leaves_nothing() {
        let root = scratch("file");
        std::fs::create_dir_all(&root).unwrap();
        write_file(&root.join("plan.ron"), b"()").unwrap();
        assert_eq!(std::fs::read(root.join("plan.ron")).unwrap(), b"()");
        assert!(write_file(&root, b"()").unwrap_err().to_string().contains("is a folder"));
        assert!(write_file(&root.join("missing/plan.ron"), b"()").is_err());
        let names: Vec<_> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("plan.ron")]);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn an_error_names_the_place_given_never_the_staging_folder_or_temporary_file() {
        let plain = |message: &str, place: &Path| {
            assert!(message.starts_with(&format!("{}: ", place.display())), "names {}: {message}", place.display());
            assert!(!message.contains(".partial") && !message.contains(&host()), "no staging name: {message}");
        };
        // a place where nothing can be created (on Linux, /proc takes no new entries, even from root)
        if cfg!(target_os = "linux") {
            let target = Path::new("/proc/nope");
            plain(&Staging::prepare(target, 10).unwrap_err().to_string(), target);
            let file = Path::new("/proc/nope.ron");
            plain(&write_file(file, b"()").unwrap_err().to_string(), file);
        }
        // a staging folder that went away under a write and a commit
        let root = scratch("names");
        let target = root.join("run");
        let staging = Staging::prepare(&target, 10).unwrap();
        std::fs::remove_dir_all(staging.path()).unwrap();
        plain(&staging.write("summary.json", b"{}").unwrap_err().to_string(), &target.join("summary.json"));
        plain(&staging.commit().unwrap_err().to_string(), &target);
        // a file in a folder that does not exist
        let file = root.join("missing/plan.ron");
        plain(&write_file(&file, b"()").unwrap_err().to_string(), &file);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_users_folder_named_like_an_aside_output_is_left_alone() {
        let root = scratch("aside");
        for target in ["present", "absent"] {
            let aside = root.join(format!(".{target}.old"));
            std::fs::create_dir_all(&aside).unwrap();
            std::fs::write(aside.join("thesis.tex"), "keep").unwrap();
        }
        std::fs::create_dir_all(root.join("present")).unwrap();
        for target in ["present", "absent"] {
            Staging::prepare(&root.join(target), 10).unwrap().abandon();
            let kept = root.join(format!(".{target}.old/thesis.tex"));
            assert_eq!(std::fs::read_to_string(kept).unwrap(), "keep");
        }
        assert!(!root.join("absent").exists());
        let _ = std::fs::remove_dir_all(&root);
    }
}
