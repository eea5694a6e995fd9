//! A file name ⇒ `Source`: where a scenario or sweep file named on the command line is
//! found, with the shipped files built into the program so that `dacr` runs from any
//! folder.
//!
//! A name is looked up as given (relative to the current folder), then as
//! `scenarios/NAME` in the current folder, then among the shipped files built in
//! ([`SCENARIOS`], the one list of them). A shipped file read from the program behaves
//! as the file does in the repository's `scenarios/`: a relative path in it is taken
//! from there, so `../urdf/dacr.urdf` is the shipped URDF, built in too.

use std::path::{Component, Path, PathBuf};

/// A file shipped with dacr and built into the program.
#[derive(Debug, PartialEq, Eq)]
pub struct ShippedFile {
    /// Its path in the repository, e.g. `scenarios/mode2.ron`.
    pub path: &'static str,
    pub text: &'static str,
}

impl ShippedFile {
    /// The file name, e.g. `mode2.ron`.
    pub fn name(&self) -> &'static str {
        self.path.rsplit('/').next().unwrap_or(self.path)
    }
}

macro_rules! shipped_scenarios {
    ($($name:literal),* $(,)?) => {
        &[$(ShippedFile { path: concat!("scenarios/", $name), text: include_str!(concat!("../scenarios/", $name)) }),*]
    };
}

/// Every file of `scenarios/` (scenarios and sweep files), built in; a test holds this
/// list to the folder.
pub const SCENARIOS: &[ShippedFile] = shipped_scenarios![
    "collision_narrow_laneway.ron",
    "collision_paper_virtual_link.ron",
    "collision_synchronous_swing.ron",
    "continuity.ron",
    "hard_band.ron",
    "mode1.ron",
    "mode2.ron",
    "mode2_cutting.ron",
    "plan_5p2x4.ron",
    "plan_5p2x4_arch1p5.ron",
    "plan_5x3p5_arch2p5.ron",
    "sweep_gains.ron",
    "sweep_hard_band.ron",
    "sweep_mode2_64.ron",
    "sweep_swing.ron",
    "swing_offset.ron",
];

/// The robot the shipped scenarios name (`../urdf/dacr.urdf`), and the one a scenario
/// without `robot.urdf` uses.
pub const URDF: ShippedFile = ShippedFile { path: "urdf/dacr.urdf", text: include_str!("../urdf/dacr.urdf") };

/// Where an input file was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// A file on disk.
    File(PathBuf),
    /// A shipped file, read from the program.
    Shipped(&'static ShippedFile),
}

/// What a relative path inside a source names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Resolved {
    File(PathBuf),
    Shipped(&'static ShippedFile),
}

impl Source {
    /// The file's text.
    pub fn text(&self) -> std::io::Result<String> {
        match self {
            Source::File(path) => std::fs::read_to_string(path),
            Source::Shipped(file) => Ok(file.text.to_string()),
        }
    }

    /// How the file is named in messages: its path, or `scenarios/mode2.ron (built in)`.
    pub fn shown(&self) -> PathBuf {
        match self {
            Source::File(path) => path.clone(),
            Source::Shipped(file) => PathBuf::from(format!("{} (built in)", file.path)),
        }
    }

    /// The file's stem, e.g. `mode2`.
    pub fn stem(&self) -> Option<String> {
        match self {
            Source::File(path) => path.file_stem().map(|s| s.to_string_lossy().into_owned()),
            Source::Shipped(file) => Some(file.name().trim_end_matches(".ron").to_string()),
        }
    }

    /// A path written in this file, taken from the file's folder: for a shipped file, its
    /// folder in the repository, where a path to another shipped file names the built-in
    /// copy (anything else is taken from the current folder, as `scenarios/...`).
    pub fn resolve(&self, written: &Path) -> Resolved {
        if written.is_absolute() {
            return Resolved::File(written.to_path_buf());
        }
        match self {
            Source::File(path) => Resolved::File(path.parent().unwrap_or(Path::new("")).join(written)),
            Source::Shipped(file) => {
                let folder = Path::new(file.path).parent().unwrap_or(Path::new(""));
                let joined = folder.join(written);
                match shipped_at(&joined) {
                    Some(shipped) => Resolved::Shipped(shipped),
                    None => Resolved::File(joined),
                }
            }
        }
    }
}

/// The shipped file at a relative path of the repository (`scenarios/../urdf/dacr.urdf`
/// is `urdf/dacr.urdf`), if one is.
fn shipped_at(path: &Path) -> Option<&'static ShippedFile> {
    let mut parts: Vec<&str> = Vec::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::Normal(part) => parts.push(part.to_str()?),
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    let normal = parts.join("/");
    SCENARIOS.iter().chain(std::iter::once(&URDF)).find(|f| f.path == normal)
}

/// A name that matches no file: every place looked at.
#[derive(Debug, thiserror::Error)]
#[error(
    "{name}: no such file: looked for {}; and among the files built into dacr, which are the scenarios {} and the sweep files {}",
    looked.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", then "),
    names(false),
    names(true)
)]
pub struct NotFound {
    pub name: PathBuf,
    /// The places looked at on disk, in order.
    pub looked: Vec<PathBuf>,
}

/// The shipped scenarios' (or sweep files') names, comma-separated.
fn names(sweeps: bool) -> String {
    SCENARIOS.iter().map(|f| f.name()).filter(|n| n.starts_with("sweep") == sweeps).collect::<Vec<_>>().join(", ")
}

/// Finds a scenario or sweep file by the name given on the command line: as given,
/// then `scenarios/NAME` in the current folder, then among the shipped files (by file
/// name, or as `scenarios/NAME`).
pub fn find(name: &Path) -> Result<Source, NotFound> {
    find_beside(name, None)
}

/// As [`find`], but first beside another file (a sweep file's base scenario
/// is looked for next to the sweep file, a shipped sweep file's among the shipped files).
pub fn find_beside(name: &Path, beside: Option<&Source>) -> Result<Source, NotFound> {
    find_in(name, beside).map_err(|looked| NotFound { name: name.to_path_buf(), looked })
}

fn find_in(name: &Path, beside: Option<&Source>) -> Result<Source, Vec<PathBuf>> {
    let mut looked = Vec::new();
    match beside.map(|b| b.resolve(name)) {
        Some(Resolved::Shipped(file)) => return Ok(Source::Shipped(file)),
        Some(Resolved::File(path)) => {
            if path.is_file() {
                return Ok(Source::File(path));
            }
            looked.push(path);
        }
        None => {}
    }
    if name.exists() {
        return Ok(Source::File(name.to_path_buf()));
    }
    if name.is_absolute() {
        // an absolute path names one file only
        looked.push(name.to_path_buf());
        return Err(looked);
    }
    looked.push(here(name));
    let in_scenarios = Path::new("scenarios").join(name);
    if in_scenarios.is_file() {
        return Ok(Source::File(in_scenarios));
    }
    looked.push(here(&in_scenarios));
    let shipped = shipped_at(name).or_else(|| shipped_at(&in_scenarios)).filter(|f| f.path.starts_with("scenarios/"));
    shipped.map(Source::Shipped).ok_or(looked)
}

/// A relative path shown from the current folder, so a message says where it looked.
fn here(path: &Path) -> PathBuf {
    std::env::current_dir().map(|d| d.join(path)).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_of_the_scenarios_folder_is_shipped_and_nothing_else() {
        let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let mut on_disk: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".ron"))
            .collect();
        on_disk.sort();
        let listed: Vec<&str> = SCENARIOS.iter().map(|f| f.name()).collect();
        assert_eq!(listed, on_disk, "SCENARIOS lists the files of scenarios/, sorted");
        for file in SCENARIOS {
            let text = std::fs::read_to_string(folder.join(file.name())).unwrap();
            assert_eq!(file.text, text, "{}: the built-in copy is the file", file.path);
        }
    }

    #[test]
    fn a_relative_path_in_a_shipped_file_names_the_shipped_file_it_would_name_in_the_repository() {
        let mode2 = SCENARIOS.iter().find(|f| f.name() == "mode2.ron").unwrap();
        let source = Source::Shipped(mode2);
        assert_eq!(source.resolve(Path::new("../urdf/dacr.urdf")), Resolved::Shipped(&URDF), "the URDF");
        assert_eq!(source.resolve(Path::new("./mode1.ron")), Resolved::Shipped(&SCENARIOS[5]), "a sibling");
        assert_eq!(
            source.resolve(Path::new("../urdf/other.urdf")),
            Resolved::File(PathBuf::from("scenarios/../urdf/other.urdf")),
            "a file that is not shipped is taken from the current folder, as for scenarios/mode2.ron"
        );
        assert_eq!(source.shown(), Path::new("scenarios/mode2.ron (built in)"));
        assert_eq!(source.stem().as_deref(), Some("mode2"));
    }

    #[test]
    fn a_name_that_matches_nothing_says_where_it_looked_and_lists_the_shipped_files() {
        let message = find(Path::new("no_such_scenario.ron")).unwrap_err().to_string();
        for needle in
            ["no_such_scenario.ron: no such file", "scenarios/no_such_scenario.ron", "mode2.ron", "sweep_gains.ron"]
        {
            assert!(message.contains(needle), "`{needle}` in: {message}");
        }
        let message = find(Path::new("/no/such/mode2.ron")).unwrap_err().to_string();
        assert!(message.contains("looked for /no/such/mode2.ron;"), "an absolute path names one file: {message}");
    }

    #[test]
    fn a_shipped_name_is_found_by_file_name_or_as_scenarios_name() {
        // the tests run in the repository, where scenarios/mode2.ron is a file
        assert_eq!(find(Path::new("mode2.ron")).unwrap(), Source::File(PathBuf::from("scenarios/mode2.ron")));
        assert!(matches!(shipped_at(Path::new("scenarios/./mode2.ron")), Some(f) if f.name() == "mode2.ron"));
        assert_eq!(shipped_at(Path::new("../scenarios/mode2.ron")), None, "not beside the repository");
    }
}
