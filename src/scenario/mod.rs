//! RON file (+ `--set path=value`) ⇒ `Scenario`: the plain description of one run.
//!
//! Every field has a default (given in its doc comment, with its unit and the paper's
//! symbol where there is one); unknown fields are rejected with their line and column.
//! Relative paths are resolved next to the scenario file. `--set` overrides any field
//! by its dotted path (`controller.gains.2=0.1`, `mode=Mode1`, `laneway.width=12`);
//! the sweep files use the same paths. Checking that the values make sense is
//! `Model::build`'s job; this module only reads, and loads the robot the scenario names
//! (`load_robot`), which the simulation, the workspace and the sweeps all start from.

pub mod rock;
pub mod cutter;
pub mod supervisor;

pub use cutter::CutterSpec;
pub use rock::RockSpec;
pub use supervisor::SupervisorSpec;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::io::error::ScenarioError;
use crate::robot::{Robot, RobotNames};
use crate::shipped::{self, Resolved, Source};

/// The paper's K1 = diag(0.08, 0.068, 0.083, 0.07, 0.065, 0.08) (Sec. 5.3).
pub const PAPER_GAINS: [f64; 6] = [0.08, 0.068, 0.083, 0.07, 0.065, 0.08];

/// The default start (q2, q3, a3, q5, q6, a6): inside every limit of `urdf/dacr.urdf`,
/// and 5.78 m = |[4, 3, −2.9]| of relative-position error from the first point of Table 2.
pub const DEFAULT_START: [f64; 6] = [-0.5225, 0.6989, 4.6139, 0.5225, 0.6989, 4.6139];

/// One run of the co-simulation, as read from a scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name of the run, used for the default output folder (default: the file's stem).
    pub name: Option<String>,
    /// The robot: its URDF, the names that tie it to the DACR shape, limit overrides.
    pub robot: RobotSpec,
    /// `Mode1` (rail locked) or `Mode2` (rail advancing at `rail_speed`) (default: `Mode2`).
    pub mode: Mode,
    /// Rail speed V, m/s, used in mode 2 (default: 0.02; paper symbol V).
    pub rail_speed: f64,
    /// The drums' sump into the face before the cycle, mode 2 only (default: none): the rail
    /// first advances `depth` at `speed`, both arms holding their first points, so the drums
    /// cut their way into the rock under load; then the cycle runs, the rail at `rail_speed`.
    pub sump: Option<SumpSpec>,
    /// The planned path (default: the paper's S-shaped cycle of Table 2).
    pub trajectory: TrajectorySpec,
    /// Delay before each arm starts along its path, s (default: 0 and 0).
    pub start_offsets: StartOffsets,
    /// The configuration the physics starts from.
    pub initial: InitialSpec,
    /// The relative-kinematics controller of Eq. (10).
    pub controller: ControllerSpec,
    /// Control steps per second, Hz (default: 10, the paper's).
    pub control_rate: f64,
    /// Physics time step, s; it must divide the control period and be at most 0.01
    /// (default: 0.01).
    pub physics_step: f64,
    /// Simulated time, s (default: the trajectory's duration plus the larger start offset).
    pub duration: Option<f64>,
    /// The laneway the arms work in, for the wall checks (default: none).
    pub laneway: Option<LanewaySpec>,
    /// The rock ahead of the face that the drums cut: its face plane, cells, strata and
    /// strength (default: none; a `laneway.face` alone gives the default rock, coal, at
    /// that plane). It needs a laneway: the design section it is cut to.
    pub rock: Option<RockSpec>,
    /// The cutter head of both arms: drum speed, drive power, picks, pick-force model
    /// (default: an EBZ160-class head, see `CutterSpec`).
    pub cutter: CutterSpec,
    /// The right arm's cutter head, where it differs from `cutter` (default: none).
    pub right_cutter: Option<CutterSpec>,
    /// Clearances below which the monitor reports a proximity event.
    pub clearance: ClearanceSpec,
    /// Output folder (default: `out/<name>` in the current folder).
    pub output: Option<PathBuf>,
    /// Whether the picks' forces act on the cutter heads in the physics, with the load
    /// outputs (default: false, until planned cycles set their feed from the drives' power:
    /// at the planned speeds every cycle into rock overloads its drives). They act only
    /// where a drum is in rock, so a run whose drums stay clear of the face moves as it
    /// would without them.
    pub loads: bool,
    /// The machine's own supervision while it cuts: a feed governor that sets the plan's
    /// clock from the drives' loads, an arm–arm guard that holds an arm before the heads
    /// meet (default: neither: the plan's own timing).
    pub supervisor: SupervisorSpec,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: None,
            robot: RobotSpec::default(),
            mode: Mode::Mode2,
            rail_speed: 0.02,
            sump: None,
            trajectory: TrajectorySpec::default(),
            start_offsets: StartOffsets::default(),
            initial: InitialSpec::default(),
            controller: ControllerSpec::default(),
            control_rate: 10.0,
            physics_step: 0.01,
            duration: None,
            laneway: None,
            rock: None,
            cutter: CutterSpec::default(),
            right_cutter: None,
            clearance: ClearanceSpec::default(),
            output: None,
            loads: false,
            supervisor: SupervisorSpec::default(),
        }
    }
}

/// A sump by the rail before the cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumpSpec {
    /// How far the rail advances, m (required, positive).
    pub depth: f64,
    /// At what speed, m/s (required, positive, at most the rail's velocity limit).
    pub speed: f64,
}

impl SumpSpec {
    /// How long it takes, s.
    pub fn duration(&self) -> f64 {
        self.depth / self.speed
    }
}

/// The robot of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// URDF file, relative to the scenario file (default: none, the built-in copy of
    /// `urdf/dacr.urdf`).
    pub urdf: Option<PathBuf>,
    /// The prismatic joint carrying both arms (default: `rail`).
    pub rail: String,
    /// The left cutter-head link (default: `left_cutter`).
    pub left_tip: String,
    /// The right cutter-head link (default: `right_cutter`).
    pub right_tip: String,
    /// Position limits that replace the URDF's, by joint name, m or rad (default: none).
    /// A bound given replaces the URDF's, a bound left out keeps it, a bound given as
    /// `None` is lifted: `"left_boom": (upper: 5.2)` keeps the URDF's lower limit,
    /// `"left_boom": (lower: None, upper: 5.2)` lifts it, and `"left_yaw": ()` (no bound
    /// named) frees the joint entirely, as the paper does for some tests.
    pub joint_limits: BTreeMap<String, RangeSpec>,
}

impl Default for RobotSpec {
    fn default() -> Self {
        let names = crate::robot::RobotNames::default();
        RobotSpec {
            urdf: None,
            rail: names.rail,
            left_tip: names.left_tip,
            right_tip: names.right_tip,
            joint_limits: BTreeMap::new(),
        }
    }
}

/// The position limits of one joint in `robot.joint_limits`, m or rad.
///
/// In a file (and `--set`): a number replaces the URDF's bound, a bound left out keeps
/// it, `None` lifts it; an entry naming no bound, `()`, lifts both (the joint is free).
/// Here: `None` keeps the URDF's bound and ±∞ is a lifted one, as the robot holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeSpec {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

impl RangeSpec {
    /// Both bounds lifted: `()` in a file.
    pub const FREE: RangeSpec = RangeSpec { lower: Some(f64::NEG_INFINITY), upper: Some(f64::INFINITY) };

    /// The limits over the URDF's `(lower, upper)`: each kept where this leaves it.
    pub fn over(&self, urdf: (f64, f64)) -> (f64, f64) {
        (self.lower.unwrap_or(urdf.0), self.upper.unwrap_or(urdf.1))
    }
}

impl Default for RangeSpec {
    /// `()`: the joint free.
    fn default() -> Self {
        RangeSpec::FREE
    }
}

/// A `RangeSpec` as written: each bound absent (`None` here), `None` (`Some(None)`) or a
/// number.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "RangeSpec")]
struct WrittenRange {
    #[serde(default, deserialize_with = "written_bound", serialize_with = "write_bound")]
    #[serde(skip_serializing_if = "Option::is_none")]
    lower: Option<Option<f64>>,
    #[serde(default, deserialize_with = "written_bound", serialize_with = "write_bound")]
    #[serde(skip_serializing_if = "Option::is_none")]
    upper: Option<Option<f64>>,
}

/// A bound that is there: `None` (lifted) or a finite number.
fn written_bound<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Option<Option<f64>>, D::Error> {
    let bound = Option::<f64>::deserialize(deserializer)?;
    if let Some(v) = bound
        && !v.is_finite()
    {
        return Err(serde::de::Error::custom(format!(
            "{v} is not a finite number; write None to lift the bound, or leave it out to keep the URDF's"
        )));
    }
    Ok(Some(bound))
}

fn write_bound<S: serde::Serializer>(bound: &Option<Option<f64>>, serializer: S) -> Result<S::Ok, S::Error> {
    bound.flatten().serialize(serializer)
}

impl<'de> Deserialize<'de> for RangeSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let written = WrittenRange::deserialize(deserializer)?;
        let bound = |b: Option<Option<f64>>, lifted: f64| b.map(|v| v.unwrap_or(lifted));
        Ok(match (written.lower, written.upper) {
            (None, None) => RangeSpec::FREE,
            (lower, upper) => RangeSpec { lower: bound(lower, f64::NEG_INFINITY), upper: bound(upper, f64::INFINITY) },
        })
    }
}

impl Serialize for RangeSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let bound = |b: Option<f64>| b.map(|v| v.is_finite().then_some(v));
        WrittenRange { lower: bound(self.lower), upper: bound(self.upper) }.serialize(serializer)
    }
}

/// The two working modes of the paper (Sec. 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// Mode 1: the rail is locked where it starts.
    Mode1,
    /// Mode 2: the rail advances at `rail_speed` while the arms cut.
    Mode2,
}

/// The planned path of both arms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TrajectorySpec {
    /// Points in joint space, quintic per joint with zero velocity and acceleration at
    /// every point (Sec. 5.2), or at the `stops` only.
    JointPoints {
        /// The arm joints at each point, in column order without the rail: (q2, q3, a3,
        /// q5, q6, a6) for `urdf/dacr.urdf` (m, rad).
        points: Vec<Vec<f64>>,
        /// Control steps on each segment (one fewer than points).
        segment_steps: Vec<u32>,
        /// The points at which the arms come to rest (indices into `points`, increasing,
        /// the first and the last among them); between two stops the joints pass through
        /// the points without stopping, along one monotone curve through them
        /// (`sim::trajectory::Passing`).
        /// None: the arms rest at every point, the paper's (default).
        #[serde(default)]
        stops: Option<Vec<usize>>,
        /// Add the paper's virtual-link yaw turn −atan(s / L1) to both yaw references as
        /// the rail advances (its mode-2 model; see docs/paper-comparison.md) (default: false).
        #[serde(default)]
        paper_virtual_link: bool,
    },
    /// A closed curve in Cartesian space for each head, in the base frame B (which moves
    /// with the rail), through one arm's closed-form inverse kinematics (Sec. 5.1).
    Cartesian { left: Curve, right: Curve },
}

impl Default for TrajectorySpec {
    /// The paper's Table 2: 8 points, 100 control steps along x and 20 along z.
    fn default() -> Self {
        use std::f64::consts::{FRAC_PI_2, PI};
        let (p3, p9) = (PI / 3.0, PI / 9.0);
        let points = [
            [0.0, p3, 4.88, 0.0, p3, 4.88],
            [-FRAC_PI_2, p3, 4.08, FRAC_PI_2, p3, 4.08],
            [-FRAC_PI_2, 2.0 * p9, 4.08, FRAC_PI_2, 2.0 * p9, 4.08],
            [0.0, 2.0 * p9, 4.88, 0.0, 2.0 * p9, 4.88],
            [0.0, p9, 4.88, 0.0, p9, 4.88],
            [-FRAC_PI_2, p9, 4.08, FRAC_PI_2, p9, 4.08],
            [-FRAC_PI_2, 0.0, 4.08, FRAC_PI_2, 0.0, 4.08],
            [0.0, 0.0, 4.88, 0.0, 0.0, 4.88],
        ];
        TrajectorySpec::JointPoints {
            points: points.iter().map(|p| p.to_vec()).collect(),
            segment_steps: vec![100, 20, 100, 20, 100, 20, 100],
            stops: None,
            paper_virtual_link: false,
        }
    }
}

/// A closed curve for one head, in a plane x = const of the base frame B, repeated with
/// its period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Curve {
    /// y = y0 + r cos(2π t / T), z = z0 + r sin(2π t / T), at x.
    Circle { x: f64, center: (f64, f64), radius: f64, period: f64 },
    /// Corner (y0, z1) → (y1, z1) → (y1, z0) → (y0, z0) → back, each side in a quarter
    /// of the period, at x.
    Rectangle { x: f64, y: (f64, f64), z: (f64, f64), period: f64 },
}

/// Start offsets of the two arms along their paths, s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartOffsets {
    /// The left arm holds its first point this long (default: 0).
    pub left: f64,
    /// The right arm holds its first point this long (default: 0).
    pub right: f64,
}

/// Where the physics starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSpec {
    /// Rail position s, m (default: 0).
    pub rail: f64,
    /// Arm joints in column order without the rail; `None` starts on the path's first
    /// point (default: (−0.5225, 0.6989, 4.6139, 0.5225, 0.6989, 4.6139), see docs/co-simulation.md).
    pub joints: Option<Vec<f64>>,
}

impl Default for InitialSpec {
    fn default() -> Self {
        InitialSpec { rail: 0.0, joints: Some(DEFAULT_START.to_vec()) }
    }
}

/// Settings of the controller of Eq. (10).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    /// K1, one gain per component of the relative pose error (x, y, z, and the three of
    /// the rotation vector), applied per control step: e shrinks by (1 − K1) a step
    /// (default: the paper's 0.08, 0.068, 0.083, 0.07, 0.065, 0.08).
    pub gains: Vec<f64>,
    /// The null-space term q̇_N (default: `TrackPlan`).
    pub null_space: NullSpace,
    /// K_N of `TrackPlan`, 1/s (default: 1).
    pub null_space_gain: f64,
    /// λ of the damped pseudo-inverse J_R⁺ (default: 0.05).
    pub damping: f64,
    /// Where J_R is evaluated within a control period (default: `Midpoint`).
    pub jacobian_at: JacobianAt,
    /// The control law (default: `Relative`, Eq. 10).
    pub law: ControlLaw,
    /// K_q of `JointSpace`, 1/s: the position loop on every arm joint (default: 1).
    pub joint_gain: f64,
}

/// Which controller drives the arms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControlLaw {
    /// The closed-loop relative kinematic controller of Eq. (10): the heads' relative pose
    /// is fed back.
    #[default]
    Relative,
    /// Conventional joint-space tracking: q̇ = q̇_d + K_q (q_d − q) on every arm joint, the
    /// plan's rates plus a position loop; no relative feedback.
    JointSpace,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec {
            gains: PAPER_GAINS.to_vec(),
            null_space: NullSpace::TrackPlan,
            null_space_gain: 1.0,
            damping: 0.05,
            jacobian_at: JacobianAt::Midpoint,
            law: ControlLaw::Relative,
            joint_gain: 1.0,
        }
    }
}

/// The null-space term of Eq. (10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum NullSpace {
    /// q̇_N = q̇_d + K_N (q_d − q): the joints follow the planned path wherever the
    /// relative task leaves them free.
    TrackPlan,
    /// q̇_N = 0: the paper's minimum-norm solution.
    MinimumNorm,
}

/// Where the relative Jacobian of Eq. (10) is evaluated in each control period.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum JacobianAt {
    /// At the measured configuration (the plain Euler form of Eq. 10).
    Start,
    /// At the configuration predicted for the middle of the period (second order).
    Midpoint,
}

/// The laneway's cross-section, constant along the rail (x).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LanewaySpec {
    /// `Rectangular`, or `Arched` with a circular arch on top (default: `Rectangular`).
    pub shape: SectionShape,
    /// Distance between the side walls, m (default: 16).
    pub width: f64,
    /// Height of the side walls above the floor, m (default: 8).
    pub wall_height: f64,
    /// Rise of the arch above the top of the side walls, m; `Arched` only (default: 0).
    pub arch_rise: f64,
    /// Height of the floor in the root frame, m (default: −1.9, the underside of the rail).
    pub floor: f64,
    /// Lateral position of the laneway's centre line, m (default: 0, on the rail).
    pub center_y: f64,
    /// The initial rock face, the plane x = face in the world frame, m: the rock ahead
    /// of it is what the drums cut (`rock` describes it; coal by default) (default: none).
    pub face: Option<f64>,
}

impl Default for LanewaySpec {
    fn default() -> Self {
        LanewaySpec {
            shape: SectionShape::Rectangular,
            width: 16.0,
            wall_height: 8.0,
            arch_rise: 0.0,
            floor: -1.9,
            center_y: 0.0,
            face: None,
        }
    }
}

/// The shape of a laneway cross-section.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SectionShape {
    Rectangular,
    Arched,
}

/// Clearances of the proximity monitor, m, and how often it checks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClearanceSpec {
    /// Between a left-arm and a right-arm link (default: 0.2).
    pub arm_arm: f64,
    /// Between an arm link and a laneway surface (default: 0.1).
    pub arm_wall: f64,
    /// How far a collision shape's farthest point may move between two checks, m: within a
    /// control step the monitor checks once a shape has moved this far since its last
    /// check, and at the control step's end always (default: 0.0005; 0: at every physics step).
    pub check_spacing: f64,
}

impl Default for ClearanceSpec {
    fn default() -> Self {
        ClearanceSpec { arm_arm: 0.2, arm_wall: 0.1, check_spacing: 0.0005 }
    }
}

/// A scenario with the file it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioFile {
    /// The file (as given, for messages).
    pub file: PathBuf,
    pub scenario: Scenario,
}

impl Scenario {
    /// Reads a scenario file, applies `--set` overrides and resolves relative paths.
    pub fn load(file: &Path, overrides: &[String]) -> Result<ScenarioFile, ScenarioError> {
        Scenario::load_source(&Source::File(file.to_path_buf()), overrides)
    }

    /// Reads a scenario from a file or the shipped files (see `shipped::find`), applies
    /// `--set` overrides and resolves relative paths as for the file.
    pub fn load_source(source: &Source, overrides: &[String]) -> Result<ScenarioFile, ScenarioError> {
        let text = source.text().map_err(|e| ScenarioError::Io { file: source.shown(), source: e })?;
        Scenario::parse(&text, source, overrides, false)
    }

    /// As [`Scenario::load_source`], the overrides typed on a command line: a `robot.urdf`
    /// they set is taken from the current folder, as a path typed there is.
    pub fn load_typed(source: &Source, overrides: &[String]) -> Result<ScenarioFile, ScenarioError> {
        let text = source.text().map_err(|e| ScenarioError::Io { file: source.shown(), source: e })?;
        Scenario::parse(&text, source, overrides, true)
    }

    /// Parses scenario text; `file` locates relative paths and names the file in messages.
    pub fn from_ron_str(text: &str, file: &Path, overrides: &[String]) -> Result<ScenarioFile, ScenarioError> {
        Scenario::parse(text, &Source::File(file.to_path_buf()), overrides, false)
    }

    fn parse(text: &str, source: &Source, overrides: &[String], typed: bool) -> Result<ScenarioFile, ScenarioError> {
        let file = &source.shown();
        let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let mut scenario: Scenario = read_ron(text, &options).map_err(|(line, column, message)| {
            ScenarioError::Syntax { file: file.to_path_buf(), line, column, message }
        })?;
        if let Some((field, value)) = first_non_finite(&scenario) {
            return Err(ScenarioError::Invalid {
                file: file.to_path_buf(),
                field,
                problem: format!("{value} is not a finite number"),
            });
        }
        let file_urdf = scenario.robot.urdf.clone();
        if !overrides.is_empty() {
            scenario = scenario.with_overrides(overrides).map_err(|(path, message)| ScenarioError::Override {
                file: file.to_path_buf(),
                path,
                message,
            })?;
        }
        // a URDF typed with --set is the user's, taken from the current folder
        let typed_urdf = typed && scenario.robot.urdf != file_urdf;
        if scenario.name.is_none() {
            scenario.name = Some(source.stem().unwrap_or_else(|| "scenario".into()));
        }
        // a relative URDF of the file is taken from the scenario's folder; the shipped one is built in
        if let Some(urdf) = scenario.robot.urdf.as_ref().filter(|_| !typed_urdf) {
            scenario.robot.urdf = match source.resolve(urdf) {
                Resolved::File(path) => Some(path),
                Resolved::Shipped(file) if file == &shipped::URDF => None,
                Resolved::Shipped(file) => Some(PathBuf::from(file.path)),
            };
        }
        Ok(ScenarioFile { file: file.to_path_buf(), scenario })
    }

    /// This scenario with `path=value` overrides applied in order; an error is (path,
    /// reason). Each override is checked against the schema before the next is applied,
    /// so `laneway=(width: 12)` followed by `laneway.face=7` works.
    pub fn with_overrides(&self, overrides: &[String]) -> Result<Scenario, (String, String)> {
        let mut scenario = self.clone();
        for item in overrides {
            let (path, value) = item
                .split_once('=')
                .ok_or_else(|| (item.clone(), "expected PATH=VALUE, e.g. controller.damping=0.1".to_string()))?;
            let (path, value) = (path.trim(), value.trim());
            let generic = parse_value(value).map_err(|reason| {
                // a path or a name typed bare: RON wants it quoted
                let looks_like_text = !value.is_empty()
                    && !value.starts_with(['(', '[', '"', '{'])
                    && value.chars().all(|c| c.is_alphanumeric() || "._-/\\:~ ".contains(c))
                    && value.chars().any(|c| c.is_alphabetic());
                let hint = if looks_like_text {
                    format!("; a path or a name is a string: put it in quotes, --set '{path}=\"{value}\"'")
                } else {
                    String::new()
                };
                (path.to_string(), format!("{reason}{hint}"))
            });
            // read as the field's own type where the path allows it (enum variants with
            // data keep their names: `trajectory=Cartesian(left: Circle(...), ...)`)
            let value = match (generic, typed_value(path, value)) {
                (Err(e), _) if e.1.contains("not finite") => return Err(e),
                (_, Some(typed)) => typed,
                (generic, None) => generic?,
            };
            scenario = scenario.with_value(path, value)?;
        }
        Ok(scenario)
    }

    /// This scenario with the value at one dotted path replaced.
    pub fn with_value(&self, path: &str, value: serde_json::Value) -> Result<Scenario, (String, String)> {
        let mut tree = serde_json::to_value(self).map_err(|e| (path.to_string(), e.to_string()))?;
        set_path(&mut tree, path, value).map_err(|reason| (path.to_string(), reason))?;
        serde_path_to_error::deserialize(tree).map_err(|e| {
            let at = e.path().to_string();
            let reason = e.into_inner().to_string();
            (path.to_string(), if at == "." || at == path { reason } else { format!("{reason} (at {at})") })
        })
    }
}

/// RON text read as a `T`; an error is (line, column, message), the message led by
/// the dotted path of the field it lies in, where it lies in one.
pub fn read_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    options: &ron::Options,
) -> Result<T, (usize, usize, String)> {
    let place = |e: ron::error::SpannedError, field: Option<String>| {
        let message = match field {
            Some(field) => format!("{field}: {}", e.code),
            None => e.code.to_string(),
        };
        (e.span.start.line, e.span.start.col, message)
    };
    let mut reader = ron::Deserializer::from_str_with_options(text, options).map_err(|e| place(e, None))?;
    match serde_path_to_error::deserialize(&mut reader) {
        Ok(value) => {
            reader.end().map_err(|e| place(reader.span_error(e), None))?;
            Ok(value)
        }
        Err(e) => {
            let path = e.path().to_string();
            let field = (path != "." && !path.is_empty()).then_some(path);
            Err(place(reader.span_error(e.into_inner()), field))
        }
    }
}

/// The VALUE of `--set PATH=VALUE` read as the type of the field at PATH, by reading
/// `(a: (b: VALUE))` as a scenario; `None` where that does not work (list indices,
/// map keys, a value of the wrong type), which the generic reading then reports.
fn typed_value(path: &str, text: &str) -> Option<serde_json::Value> {
    let parts: Vec<&str> = path.split('.').collect();
    let identifier = |p: &&str| {
        p.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if !parts.iter().all(identifier) {
        return None;
    }
    let nested = parts.iter().rev().fold(text.to_string(), |inner, part| format!("({part}: {inner})"));
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let parsed: Scenario = options.from_str(&nested).ok()?;
    let tree = serde_json::to_value(&parsed).ok()?;
    parts.iter().try_fold(&tree, |node, part| node.get(*part)).cloned()
}

/// Parses the VALUE of `--set PATH=VALUE` as RON; a bare word is a string (so
/// `mode=Mode1` works), and a non-finite number is refused.
pub fn parse_value(text: &str) -> Result<serde_json::Value, String> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let parsed: Result<ron::Value, _> = options.from_str(text);
    let value = match parsed {
        Ok(ron::Value::Unit) | Err(_) if is_word(text) => return Ok(serde_json::Value::String(text.to_string())),
        Ok(value) => unit_as_empty_struct(value),
        Err(e) => return Err(format!("`{text}` is not a RON value: {}", e.code)),
    };
    let json = serde_json::to_value(&value).map_err(|_| format!("`{text}` holds a number that is not finite"))?;
    if contains_null_from_number(&value) {
        return Err(format!("`{text}` holds a number that is not finite"));
    }
    Ok(json)
}

/// The dotted path and value of the first NaN or infinite number in a scenario.
pub fn first_non_finite(scenario: &Scenario) -> Option<(String, f64)> {
    let text = ron::to_string(scenario).ok()?;
    let value: ron::Value = ron::from_str(&text).ok()?;
    fn walk(value: &ron::Value, path: &mut Vec<String>) -> Option<(String, f64)> {
        match value {
            ron::Value::Number(n) if !n.into_f64().is_finite() => Some((path.join("."), n.into_f64())),
            ron::Value::Seq(items) => items.iter().enumerate().find_map(|(i, v)| {
                path.push(i.to_string());
                let found = walk(v, path);
                path.pop();
                found
            }),
            ron::Value::Map(map) => map.iter().find_map(|(k, v)| {
                path.push(match k {
                    ron::Value::String(s) => s.clone(),
                    other => format!("{other:?}"),
                });
                let found = walk(v, path);
                path.pop();
                found
            }),
            ron::Value::Option(Some(inner)) => walk(inner, path),
            _ => None,
        }
    }
    walk(&value, &mut Vec::new())
}

fn is_word(text: &str) -> bool {
    !text.is_empty()
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !text.starts_with(|c: char| c.is_ascii_digit())
}

/// `()` in a value is a struct with every field at its default, as it is in a scenario
/// file (RON reads it as the unit value, which would become JSON's null).
fn unit_as_empty_struct(value: ron::Value) -> ron::Value {
    match value {
        ron::Value::Unit => ron::Value::Map(ron::Map::new()),
        ron::Value::Seq(items) => ron::Value::Seq(items.into_iter().map(unit_as_empty_struct).collect()),
        ron::Value::Map(map) => ron::Value::Map(map.into_iter().map(|(k, v)| (k, unit_as_empty_struct(v))).collect()),
        ron::Value::Option(Some(inner)) => ron::Value::Option(Some(Box::new(unit_as_empty_struct(*inner)))),
        other => other,
    }
}

fn contains_null_from_number(value: &ron::Value) -> bool {
    match value {
        ron::Value::Number(n) => !n.into_f64().is_finite(),
        ron::Value::Seq(items) => items.iter().any(contains_null_from_number),
        ron::Value::Map(map) => map.iter().any(|(k, v)| contains_null_from_number(k) || contains_null_from_number(v)),
        ron::Value::Option(Some(inner)) => contains_null_from_number(inner),
        _ => false,
    }
}

/// The scenario's fields that are maps by name, into which a path may add a key
/// (`robot.joint_limits.left_boom.upper=5.0`).
const KEYED_FIELDS: [&str; 1] = ["robot.joint_limits"];

/// Replaces the value at a dotted path (`a.b.3.c`; `a.b[3]` also works). The path must
/// exist; a single-key object whose key is a variant name (an enum with data) is
/// stepped into without naming it.
pub fn set_path(tree: &mut serde_json::Value, path: &str, value: serde_json::Value) -> Result<(), String> {
    let normalised = path.replace('[', ".").replace(']', "");
    let parts: Vec<&str> = normalised.split('.').filter(|p| !p.is_empty()).collect();
    if parts.is_empty() {
        return Err("the path is empty".into());
    }
    let mut node = tree;
    let mut walked = String::new();
    let mut fresh = false;
    for (i, part) in parts.iter().enumerate() {
        // a map's keys are names, not enum variants (URDF joint names may be capitalised)
        if !KEYED_FIELDS.contains(&walked.as_str()) {
            node = step_into_variant(node, part);
        }
        let last = i + 1 == parts.len();
        let next = match node {
            serde_json::Value::Object(map) => {
                if !map.contains_key(*part) && (fresh || KEYED_FIELDS.contains(&walked.as_str())) {
                    // a new key of a map, or a field of an entry just added at its
                    // defaults (the schema checks the name when the tree is read back)
                    map.insert(part.to_string(), serde_json::Value::Object(serde_json::Map::new()));
                    fresh = true;
                }
                if !map.contains_key(*part) {
                    let known: Vec<&str> = map.keys().map(String::as_str).collect();
                    let place = if walked.is_empty() { "the scenario".to_string() } else { format!("`{walked}`") };
                    return Err(format!("{place} has no field `{part}` (fields: {})", known.join(", ")));
                }
                map.get_mut(*part).expect("checked")
            }
            serde_json::Value::Array(items) => {
                let index: usize =
                    part.parse().map_err(|_| format!("`{walked}` is a list; `{part}` is not an index"))?;
                let len = items.len();
                items
                    .get_mut(index)
                    .ok_or_else(|| format!("`{walked}` has {len} items; index {index} is past its end"))?
            }
            serde_json::Value::Null => {
                return Err(format!(
                    "`{walked}` is not set (None), so it has no `{part}`; set `{walked}` as a whole first"
                ));
            }
            _ => return Err(format!("`{walked}` is a single value; it has no `{part}`")),
        };
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(part);
        if last {
            *next = value;
            return Ok(());
        }
        node = next;
    }
    unreachable!("the loop returns at the last part")
}

/// Steps into `{"Variant": {...}}` when `part` is not the variant's name.
fn step_into_variant<'a>(node: &'a mut serde_json::Value, part: &str) -> &'a mut serde_json::Value {
    let is_variant = match &*node {
        serde_json::Value::Object(map) => {
            map.len() == 1
                && map.keys().next().is_some_and(|k| k.starts_with(|c: char| c.is_ascii_uppercase()) && k != part)
                && map.values().next().is_some_and(|v| v.is_object())
        }
        _ => false,
    };
    if is_variant { node.as_object_mut().expect("checked").values_mut().next().expect("one entry") } else { node }
}

/// The URDF used when a scenario names none: `urdf/dacr.urdf`, built into the program.
pub const BUILT_IN_URDF: &str = shipped::URDF.text;

/// How the built-in URDF is named in messages.
pub const BUILT_IN_URDF_NAME: &str = "urdf/dacr.urdf (built in)";

/// A scenario's robot, with its limit overrides applied, and the URDF text it was read
/// from. Only the robot is checked here (`Model::build` checks the rest), so that a
/// workspace study may narrow a joint range that the scenario's own path would leave.
pub fn load_robot(source: &ScenarioFile) -> Result<(Robot, String), ScenarioError> {
    let (file, spec) = (&source.file, &source.scenario.robot);
    let names =
        RobotNames { rail: spec.rail.clone(), left_tip: spec.left_tip.clone(), right_tip: spec.right_tip.clone() };
    let robot_error = |source| ScenarioError::Robot { file: file.clone(), source: Box::new(source) };
    let (urdf_text, urdf_path) = match &spec.urdf {
        Some(path) => match std::fs::read_to_string(path) {
            Ok(text) => (text, path.clone()),
            // the line to change, where the file names its URDF
            Err(e) => {
                let line = std::fs::read_to_string(file)
                    .ok()
                    .and_then(|text| text.lines().position(|l| l.contains("urdf:")))
                    .map_or("its `urdf`".to_string(), |k| format!("line {}", k + 1));
                return Err(ScenarioError::Invalid {
                    file: file.clone(),
                    field: "robot.urdf".into(),
                    problem: format!(
                        "cannot read the URDF {}: {e}; change {line} to a path relative to this file (or give one \
                         from the current folder with --set 'robot.urdf=\"FILE\"'), or leave `urdf` out for the \
                         built-in robot (urdf/dacr.urdf)",
                        path.display()
                    ),
                });
            }
        },
        None => (BUILT_IN_URDF.to_string(), PathBuf::from(BUILT_IN_URDF_NAME)),
    };
    let robot = Robot::from_urdf_str(&urdf_text, &urdf_path, &names).map_err(robot_error)?;
    // each bound given replaces the URDF's, one left out keeps it (±∞: lifted)
    let overrides: Vec<(String, Option<f64>, Option<f64>)> = spec
        .joint_limits
        .iter()
        .map(|(name, range)| match robot.dof_index(name) {
            Some(d) => {
                let (lower, upper) = range.over((robot.dofs[d].limits.lower, robot.dofs[d].limits.upper));
                (name.clone(), Some(lower), Some(upper))
            }
            // not a joint: the robot names the ones there are
            None => (name.clone(), range.lower, range.upper),
        })
        .collect();
    let robot = robot.with_position_limits(&overrides).map_err(|e| ScenarioError::Invalid {
        file: file.clone(),
        field: "robot.joint_limits".into(),
        problem: e.to_string(),
    })?;
    Ok((robot, urdf_text))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_ron_str(text, Path::new("test.ron"), &[]).map(|f| f.scenario)
    }

    #[test]
    fn an_empty_scenario_is_the_papers_mode_2_run() {
        let s = parse("()").unwrap();
        assert_eq!(s.mode, Mode::Mode2);
        assert_eq!(s.rail_speed, 0.02);
        assert_eq!(s.controller.gains, PAPER_GAINS.to_vec());
        assert_eq!(s.name.as_deref(), Some("test"));
        let TrajectorySpec::JointPoints { points, segment_steps, .. } = &s.trajectory else { panic!() };
        assert_eq!(points.len(), 8);
        assert_eq!(segment_steps.iter().sum::<u32>(), 460);
    }

    #[test]
    fn an_unknown_field_is_rejected_with_its_line() {
        let error = parse("(\n  mode: Mode1,\n  rail_sped: 0.03,\n)").unwrap_err();
        let message = error.to_string();
        assert!(message.contains("test.ron:3:"), "{message}");
        assert!(message.contains("rail_sped"), "{message}");
    }

    #[test]
    fn overrides_reach_nested_fields_list_items_and_variants() {
        let base = Scenario::default();
        let s = base
            .with_overrides(&[
                "controller.gains.2=0.5".into(),
                "mode=Mode1".into(),
                "trajectory.segment_steps[0]=50".into(),
                "laneway=(width: 12.0)".into(),
                "laneway.face=7.5".into(),
            ])
            .unwrap();
        assert_eq!(s.controller.gains[2], 0.5);
        assert_eq!(s.mode, Mode::Mode1);
        let TrajectorySpec::JointPoints { segment_steps, .. } = &s.trajectory else { panic!() };
        assert_eq!(segment_steps[0], 50);
        let laneway = s.laneway.unwrap();
        assert_eq!((laneway.width, laneway.face), (12.0, Some(7.5)));
        assert_eq!(laneway.wall_height, LanewaySpec::default().wall_height);
    }

    #[test]
    fn an_empty_struct_in_an_override_is_every_field_at_its_default_as_in_a_file() {
        let s = Scenario::default().with_overrides(&["robot.joint_limits={\"right_yaw\": ()}".into()]).unwrap();
        assert_eq!(s.robot.joint_limits["right_yaw"], RangeSpec::FREE);
        let s = Scenario::default().with_overrides(&["laneway=()".into()]).unwrap();
        assert_eq!(s.laneway, Some(LanewaySpec::default()));
    }

    #[test]
    fn a_path_may_add_a_joint_to_the_limit_overrides_whole_or_one_bound_at_a_time() {
        let s = Scenario::default()
            .with_overrides(&[
                "robot.joint_limits.left_boom=(lower: 4.0, upper: 5.0)".into(),
                "robot.joint_limits.right_boom.upper=5.2".into(),
            ])
            .unwrap();
        assert_eq!(s.robot.joint_limits["left_boom"], RangeSpec { lower: Some(4.0), upper: Some(5.0) });
        assert_eq!(s.robot.joint_limits["right_boom"], RangeSpec { lower: None, upper: Some(5.2) }, "lower kept");
        // beside a joint whose name reads like an enum variant
        let s = Scenario::default()
            .with_overrides(&[
                "robot.joint_limits={\"Left_yaw\": ()}".into(),
                "robot.joint_limits.left_boom.upper=5.8".into(),
            ])
            .unwrap();
        assert_eq!(s.robot.joint_limits["left_boom"], RangeSpec { lower: None, upper: Some(5.8) });
        let (_, reason) =
            Scenario::default().with_overrides(&["robot.joint_limits.left_boom.uper=5.2".into()]).unwrap_err();
        assert!(reason.contains("uper"), "{reason}");
    }

    /// The robot of a scenario text with overrides: (lower, upper) of each named joint.
    fn limits(text: &str, overrides: &[&str], joints: &[&str]) -> Vec<(f64, f64)> {
        let overrides: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
        let file = Scenario::from_ron_str(text, Path::new("test.ron"), &overrides).unwrap();
        let (robot, _) = load_robot(&file).unwrap();
        joints.iter().map(|j| robot.dofs[robot.dof_index(j).unwrap()].limits).map(|l| (l.lower, l.upper)).collect()
    }

    #[test]
    fn one_bound_given_keeps_the_urdfs_other_and_none_lifts_it() {
        // urdf/dacr.urdf: left_boom [4.08, 4.88] m, left_yaw [-pi/2, 0] rad, left_pitch [0, 1.0471975511965976] rad
        let inf = f64::INFINITY;
        let text = r#"(robot: (joint_limits: {"left_boom": (upper: 5.2), "left_yaw": (lower: -2.0), "right_boom": (lower: None, upper: 5.0), "right_yaw": ()}))"#;
        let cases = [
            ("left_boom", (4.08, 5.2), "upper given: the URDF's lower kept"),
            ("left_yaw", (-2.0, 0.0), "lower given: the URDF's upper kept"),
            ("right_boom", (-inf, 5.0), "lower None: lifted"),
            ("right_yaw", (-inf, inf), "(): the joint free"),
            ("left_pitch", (0.0, 1.0471975511965976), "no entry: the URDF's"),
        ];
        let names: Vec<&str> = cases.iter().map(|c| c.0).collect();
        for ((joint, expected, case), got) in cases.iter().zip(limits(text, &[], &names)) {
            assert_eq!(got, *expected, "{joint}: {case}");
        }
        // the README's --set, one bound at a time, either bound
        let got = limits(
            "()",
            &[
                "robot.joint_limits.left_boom.upper=5.2",
                "robot.joint_limits.right_boom.lower=4.0",
                "robot.joint_limits.left_yaw.lower=None",
            ],
            &["left_boom", "right_boom", "left_yaw"],
        );
        assert_eq!(got[0], (4.08, 5.2), "--set upper keeps the URDF's lower");
        assert_eq!(got[1], (4.0, 4.88), "--set lower keeps the URDF's upper");
        assert_eq!(got[2], (-inf, 0.0), "--set lower=None lifts it and keeps the upper");
        // a bound set on a freed joint leaves the other lifted
        let got = limits(
            r#"(robot: (joint_limits: {"left_yaw": ()}))"#,
            &["robot.joint_limits.left_yaw.upper=0.5"],
            &["left_yaw"],
        );
        assert_eq!(got[0], (-inf, 0.5), "a freed joint stays free on the side not set");
    }

    #[test]
    fn joint_limits_read_back_from_what_they_write() {
        let text = r#"(robot: (joint_limits: {"a": (upper: 5.2), "b": (lower: None, upper: 1.0), "c": (), "d": (lower: 0.5, upper: 0.7)}))"#;
        let s = parse(text).unwrap();
        let written = ron::to_string(&s).unwrap();
        let back = Scenario::from_ron_str(&written, Path::new("test.ron"), &[]).unwrap().scenario;
        assert_eq!(back.robot.joint_limits, s.robot.joint_limits, "RON: {written}");
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(
            json["robot"]["joint_limits"]["a"],
            serde_json::json!({"upper": 5.2}),
            "a kept bound is not written"
        );
        assert_eq!(json["robot"]["joint_limits"]["c"], serde_json::json!({"lower": null, "upper": null}), "free");
        let back: Scenario = serde_json::from_value(json).unwrap();
        assert_eq!(back.robot.joint_limits, s.robot.joint_limits, "JSON");
    }

    #[test]
    fn an_enum_variant_with_data_may_be_set_whole() {
        let s = Scenario::default()
            .with_overrides(&[
                "trajectory=Cartesian(left: Circle(x: 5.2, center: (2.0, 1.7), radius: 1.0, period: 10.0), right: Circle(x: 5.2, center: (-2.0, 1.7), radius: 0.5, period: 20.0))".into(),
            ])
            .unwrap();
        let TrajectorySpec::Cartesian { right, .. } = &s.trajectory else { panic!("{:?}", s.trajectory) };
        let Curve::Circle { radius, period, .. } = right else { panic!("{right:?}") };
        assert_eq!((*radius, *period), (0.5, 20.0));
        let (_, reason) = Scenario::default().with_overrides(&["duration=NaN".into()]).unwrap_err();
        assert!(reason.contains("not finite"), "{reason}");
    }

    #[test]
    fn an_override_of_a_missing_path_or_the_wrong_type_names_the_path() {
        let base = Scenario::default();
        let (path, reason) = base.with_overrides(&["controller.gainz=1".into()]).unwrap_err();
        assert_eq!(path, "controller.gainz");
        assert!(reason.contains("no field `gainz`") && reason.contains("gains"), "{reason}");
        let (path, reason) = base.with_overrides(&["rail_speed=fast".into()]).unwrap_err();
        assert_eq!(path, "rail_speed");
        assert!(reason.contains("expected f64"), "{reason}");
        let (_, reason) = base.with_overrides(&["duration=inf".into()]).unwrap_err();
        assert!(reason.contains("not finite"), "{reason}");
        let (_, reason) = base.with_overrides(&["laneway.width=3".into()]).unwrap_err();
        assert!(reason.contains("not set"), "{reason}");
    }

    #[test]
    fn a_non_finite_number_in_the_file_is_named_by_its_path() {
        let error = parse("(controller: (gains: [0.1, 0.1, NaN, 0.1, 0.1, 0.1]))").unwrap_err();
        let message = error.to_string();
        assert!(message.contains("controller.gains.2") && message.contains("NaN"), "{message}");
        let error = parse("(robot: (joint_limits: {\"left_yaw\": (lower: -inf)}))").unwrap_err();
        assert!(error.to_string().contains("joint_limits.left_yaw.lower"), "{error}");
    }

    #[test]
    fn a_relative_urdf_path_is_resolved_next_to_the_scenario() {
        let f =
            Scenario::from_ron_str("(robot: (urdf: \"../urdf/x.urdf\"))", Path::new("scenarios/a.ron"), &[]).unwrap();
        assert_eq!(f.scenario.robot.urdf.unwrap(), Path::new("scenarios/../urdf/x.urdf"));
    }
}
