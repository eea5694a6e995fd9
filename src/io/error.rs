//! Errors of the library, each naming the file, the place and the problem.
//!
//! Everything that can be wrong with an input is found while loading, before any
//! computation starts; after `Robot::load` succeeds nothing downstream returns a
//! `RobotError`.

use std::path::PathBuf;

use thiserror::Error;

/// A URDF that cannot be used as a dual-arm cutting robot.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The file could not be read at all.
    #[error("{file}: cannot read the URDF: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The text is not a URDF that urdf-rs can parse.
    #[error("{file}: not a valid URDF: {message}")]
    Parse { file: PathBuf, message: String },
    /// A link named by the user does not exist.
    #[error("{file}: there is no link `{name}` (links: {known})")]
    UnknownLink { file: PathBuf, name: String, known: String },
    /// A joint named by the user does not exist.
    #[error("{file}: there is no joint `{name}` (joints: {known})")]
    UnknownJoint { file: PathBuf, name: String, known: String },
    /// A tip link whose chain from the root does not pass through the rail joint.
    #[error(
        "{file}: tip link `{tip}` is not carried by the rail joint `{rail}` (its chain from the root: {chain}); name a tip below the rail"
    )]
    TipNotOnRail { file: PathBuf, tip: String, rail: String, chain: String },
    /// An element or attribute that is malformed, missing, repeated, not supported or
    /// beyond what the physics can hold, found in the XML before urdf-rs reads it.
    /// `owner` is the link, joint or material it belongs to; `element` the element as
    /// written (with the offending attribute), `problem` what is wrong and the fix.
    #[error("{file}:{line}:{column}: {owner}: {element}: {problem}")]
    Malformed { file: PathBuf, line: usize, column: usize, owner: String, element: String, problem: String },
    /// A joint type the kinematic model cannot represent.
    #[error(
        "{file}{line}: joint `{joint}` is of type {kind}, which is not supported {place} (use revolute, continuous, prismatic or fixed)"
    )]
    UnsupportedJoint { file: PathBuf, line: LineRef, joint: String, kind: String, place: String },
    /// A movable joint on neither arm's chain from the root to its tip; `detail` gives
    /// both chains and the fix.
    #[error(
        "{file}{line}: joint `{joint}` is {kind} but lies on neither arm's chain, so nothing would drive it (only fixed joints may hang off the chains): {detail}"
    )]
    MovableOffChain { file: PathBuf, line: LineRef, joint: String, kind: String, detail: String },
    /// A joint limit with lower above upper.
    #[error("{file}{line}: joint `{joint}`: lower limit {lower} is above upper limit {upper}; swap them")]
    InvertedLimit { file: PathBuf, line: LineRef, joint: String, lower: f64, upper: f64 },
    /// A number that is NaN or infinite.
    #[error("{file}{line}: {place}: {field} is {value}, which is not a finite number")]
    NonFinite { file: PathBuf, line: LineRef, place: String, field: String, value: f64 },
    /// Any other structural or physical problem, described in words.
    #[error("{file}{line}: {place}: {problem}")]
    Invalid { file: PathBuf, line: LineRef, place: String, problem: String },
}

/// An optional line number in a source file, shown as `:LINE` after the file name.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LineRef(pub Option<usize>);

impl std::fmt::Display for LineRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(line) => write!(f, ":{line}"),
            None => Ok(()),
        }
    }
}

/// A joint value outside its limits.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("joint `{joint}` = {value} is outside its range [{lower}, {upper}]")]
pub struct OutOfLimits {
    pub joint: String,
    pub value: f64,
    pub lower: f64,
    pub upper: f64,
}

/// A scenario that cannot be run.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read at all.
    #[error("{file}: cannot read the scenario: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The text is not RON of the scenario's shape (unknown fields included).
    #[error("{file}:{line}:{column}: {message}")]
    Syntax { file: PathBuf, line: usize, column: usize, message: String },
    /// A `--set PATH=VALUE` that names no field or gives a value of the wrong type.
    #[error("{file}: --set {path}: {message}")]
    Override { file: PathBuf, path: String, message: String },
    /// A value that is out of range or inconsistent with the rest.
    #[error("{file}: {field}: {problem}")]
    Invalid { file: PathBuf, field: String, problem: String },
    /// The scenario's robot cannot be loaded.
    #[error("{file}: robot.urdf: {source}")]
    Robot {
        file: PathBuf,
        #[source]
        source: Box<RobotError>,
    },
}

/// A position-limit override that cannot be applied.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LimitOverrideError {
    #[error("there is no movable joint `{name}` (joints: {known})")]
    UnknownJoint { name: String, known: String },
    #[error("joint `{name}`: lower limit {lower} is above upper limit {upper}; swap them")]
    Inverted { name: String, lower: f64, upper: f64 },
}
