//! `ScenarioFile` ⇒ `Model`: everything one run needs, checked once, then read-only.
//!
//! Like MuJoCo's mjModel the model never changes during a run; everything that does
//! lives in the simulation's state. Many runs (sweep points, threads) can share one.
//! Every check that can fail is made here, so that nothing downstream returns a
//! scenario error: each names the file, the field and the fix.

use std::path::{Path, PathBuf};

use crate::io::error::ScenarioError;
use crate::robot::ik::ArmGeometry;
use crate::robot::{Arm, Robot};
use crate::robot::{Geometry, Pose};
use crate::scenario::{
    ClearanceSpec, ControlLaw, Curve, JacobianAt, LanewaySpec, Mode, NullSpace, Scenario, ScenarioFile, SectionShape,
    TrajectorySpec,
};
use crate::scenario::{CutterSpec, RockSpec, SupervisorSpec};
use crate::sim::cutter::Cutter;
use crate::sim::rock::{DesignSection, Drum, RockModel};
use crate::sim::trajectory::{ArmPath, ArmPlan, Reference, VirtualLinkTurn, point_times};

/// Highest control rate accepted, Hz.
pub const MAX_CONTROL_RATE: f64 = 1000.0;

/// Smallest physics step accepted, s.
pub const MIN_PHYSICS_STEP: f64 = 1e-4;

/// Most physics steps a run may take (a guard against a mistyped step or duration:
/// about 20 minutes of computing).
pub const MAX_PHYSICS_STEPS: usize = 100_000_000;

/// Longest run accepted, in control steps (a guard against a mistyped duration: a
/// million steps, 28 hours at 10 Hz, keep about 400 MB of samples).
pub const MAX_CONTROL_STEPS: usize = 1_000_000;

/// The controller's settings, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerParams {
    /// K1 per control step, one per component of the relative pose error.
    pub gains: [f64; 6],
    pub null_space: NullSpace,
    /// K_N, 1/s.
    pub null_space_gain: f64,
    /// λ of the damped pseudo-inverse.
    pub damping: f64,
    pub jacobian_at: JacobianAt,
    /// Relative (Eq. 10) or joint-space tracking.
    pub law: ControlLaw,
    /// K_q of the joint-space law, 1/s.
    pub joint_gain: f64,
}

/// One run, ready to simulate.
#[derive(Clone, Debug)]
pub struct Model {
    /// The run's name.
    pub name: String,
    /// The scenario file it came from.
    pub file: PathBuf,
    /// The scenario as resolved (overrides applied, paths resolved).
    pub scenario: Scenario,
    /// The URDF text the robot was read from.
    pub urdf_text: String,
    /// The robot, with the scenario's limit overrides applied.
    pub robot: Robot,
    pub mode: Mode,
    /// The plan: q_d(t), q̇_d(t), rail included.
    pub reference: Reference,
    /// The configuration the physics starts from, all columns.
    pub initial: Vec<f64>,
    pub controller: ControllerParams,
    /// Seconds between control steps.
    pub control_period: f64,
    /// Seconds per physics step.
    pub physics_step: f64,
    /// Physics steps per control step.
    pub substeps: usize,
    /// Control steps in the run.
    pub control_steps: usize,
    pub laneway: Option<LanewaySpec>,
    /// The rock the drums cut, if the scenario has a face.
    pub rock: Option<RockSetup>,
    pub clearance: ClearanceSpec,
    /// The machine's own supervision, checked (`None`: neither governor nor guard, the
    /// plan's own timing).
    pub supervisor: Option<Supervision>,
    /// Where the outputs go.
    pub output: PathBuf,
}

/// A supervised run's settings, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Supervision {
    pub spec: SupervisorSpec,
    /// The plan's end, s: a run without a set `duration` ends once every plan clock has
    /// reached it, within the control steps the slowest governed rate and the guard's
    /// holds may need (`None`: the run lasts its `duration`).
    pub plan_end: Option<f64>,
}

/// Hold times a supervised run without a set duration may spend beyond its governed
/// cycle, in `guard.max_hold`s.
pub const HOLDS_ALLOWED: f64 = 4.0;

/// The rock of a run and the drums that cut it, checked.
#[derive(Clone, Debug)]
pub struct RockSetup {
    pub model: RockModel,
    /// The laneway's design section, which the cut is judged against.
    pub design: DesignSection,
    /// Each arm's drum (left, right); `None` where the tip has no drum.
    pub drums: [Option<DrumSetup>; 2],
    /// How far a drum in the rock moves between two cuts of the face, m (`rock.cut_spacing`
    /// cells; 0: a cut every physics step).
    pub cut_spacing: f64,
}

/// One arm's cutting drum.
#[derive(Clone, Debug)]
pub struct DrumSetup {
    /// The tip link that carries it, in `Robot::links`.
    pub link: usize,
    /// The drum frame (centre, axis along its z) in the link frame.
    pub local: Pose,
    pub drum: Drum,
    /// Its picks and drive.
    pub cutter: Cutter,
}

impl Model {
    /// Checks a scenario and builds its model.
    pub fn build(source: &ScenarioFile) -> Result<Model, ScenarioError> {
        let s = &source.scenario;
        let check = Check { file: &source.file };

        // the robot, with the scenario's limits
        let (robot, urdf_text) = crate::scenario::load_robot(source)?;
        let arm_dofs: Vec<usize> =
            robot.dofs.iter().enumerate().filter(|(_, d)| d.arm.is_some()).map(|(i, _)| i).collect();

        // rates and steps, the mode and the rail, the plan, its duration and start
        let timing = check.timing(s)?;
        let (rail_speed, rail_start) = check.rail(s, &robot)?;
        let sump = check.sump(s, &robot, timing.control_period)?;
        let offsets = check.start_offsets(s, timing.control_period)?;
        let (paths, virtual_link) = check.paths(s, &robot, &arm_dofs, timing.control_period)?;
        let [left_path, right_path] = paths;
        let own = |arm: Arm| robot.arm_dofs(arm).collect::<Vec<usize>>();
        let reference = Reference {
            ndofs: robot.ndofs(),
            rail: robot.rail,
            rail_start,
            rail_speed: if s.mode == Mode::Mode2 { rail_speed } else { 0.0 },
            sump,
            arms: [
                ArmPlan { dofs: own(Arm::Left), start_offset: offsets[0], path: left_path },
                ArmPlan { dofs: own(Arm::Right), start_offset: offsets[1], path: right_path },
            ],
            virtual_link,
        };
        let control_steps = check.control_steps(s, &robot, &reference, &timing, rail_speed, rail_start)?;
        let initial = check.initial(s, &robot, &reference, &arm_dofs, rail_start)?;

        // the controller, the laneway (which must hold the robot where it starts), the clearances
        let controller = check.controller(s, timing.control_period)?;
        check.laneway_and_clearances(s, &robot, &initial)?;
        let rock = check.rock(s, &robot)?;
        let (supervisor, control_steps) = check.supervisor(s, &reference, &rock, &timing, control_steps)?;

        let name = s.name.clone().unwrap_or_else(|| "scenario".into());
        check_name(&name).map_err(|problem| check.invalid("name", problem))?;
        let output = s.output.clone().unwrap_or_else(|| Path::new("out").join(&name));
        Ok(Model {
            name,
            file: source.file.clone(),
            scenario: s.clone(),
            urdf_text,
            robot,
            mode: s.mode,
            reference,
            initial,
            controller,
            control_period: timing.control_period,
            physics_step: timing.physics_step,
            substeps: timing.substeps,
            control_steps,
            laneway: s.laneway.clone(),
            rock,
            clearance: s.clearance,
            supervisor,
            output,
        })
    }

    /// Simulated time, s.
    pub fn duration(&self) -> f64 {
        self.control_steps as f64 * self.control_period
    }
}

/// The control period, the physics step and how many of them make a period.
struct Timing {
    control_period: f64,
    physics_step: f64,
    substeps: usize,
}

/// The checks of `Model::build`, each naming the scenario file and the field.
struct Check<'a> {
    file: &'a PathBuf,
}

impl Check<'_> {
    fn invalid(&self, field: &str, problem: String) -> ScenarioError {
        ScenarioError::Invalid { file: self.file.clone(), field: field.to_string(), problem }
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() { Ok(v) } else { Err(self.invalid(field, format!("{v} is not a finite number"))) }
    }

    /// The control rate and the physics step, which must divide its period.
    fn timing(&self, s: &Scenario) -> Result<Timing, ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        let control_rate = finite("control_rate", s.control_rate)?;
        if control_rate <= 0.0 || control_rate > MAX_CONTROL_RATE {
            return Err(invalid(
                "control_rate",
                format!("{control_rate} Hz; give a rate in (0, {MAX_CONTROL_RATE}], e.g. 10"),
            ));
        }
        let control_period = 1.0 / control_rate;
        let physics_step = finite("physics_step", s.physics_step)?;
        if !(MIN_PHYSICS_STEP - 1e-15..=control_period + 1e-12).contains(&physics_step) {
            return Err(invalid(
                "physics_step",
                format!(
                    "{physics_step} s; it must be in [{MIN_PHYSICS_STEP}, {control_period}] (at most the control period)"
                ),
            ));
        }
        let ratio = control_period / physics_step;
        let substeps = ratio.round() as usize;
        if substeps == 0 || (ratio - substeps as f64).abs() > 1e-6 {
            return Err(invalid(
                "physics_step",
                format!(
                    "{physics_step} s does not divide the control period {control_period} s; use {} s",
                    control_period / (ratio.ceil().max(1.0))
                ),
            ));
        }
        Ok(Timing { control_period, physics_step, substeps })
    }

    /// The rail's feed speed (mode 2) and start position.
    fn rail(&self, s: &Scenario, robot: &Robot) -> Result<(f64, f64), ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        let rail_speed = finite("rail_speed", s.rail_speed)?;
        let rail_limits = robot.dofs[robot.rail].limits;
        if s.mode == Mode::Mode2 && (rail_speed < 0.0 || rail_speed > rail_limits.velocity) {
            return Err(invalid(
                "rail_speed",
                format!("{rail_speed} m/s; it must be in [0, {}], the rail's velocity limit", rail_limits.velocity),
            ));
        }
        let rail_start = finite("initial.rail", s.initial.rail)?;
        if !rail_limits.contains(rail_start) {
            return Err(invalid(
                "initial.rail",
                format!("{rail_start} m is outside the rail's range [{}, {}]", rail_limits.lower, rail_limits.upper),
            ));
        }
        Ok((rail_speed, rail_start))
    }

    /// The rail's sump before the cycle, (depth, speed): mode 2 only, within the rail's
    /// speed, not with the paper's virtual link.
    fn sump(&self, s: &Scenario, robot: &Robot, control_period: f64) -> Result<Option<(f64, f64)>, ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        let Some(sump) = s.sump else { return Ok(None) };
        let (depth, speed) = (finite("sump.depth", sump.depth)?, finite("sump.speed", sump.speed)?);
        if s.mode != Mode::Mode2 {
            return Err(invalid(
                "sump",
                "a sump advances the rail, which mode 1 locks; use Mode2 or leave it out".into(),
            ));
        }
        if self.virtual_link(s) {
            return Err(invalid(
                "sump",
                "the paper's virtual link turns the yaws as the rail advances, a sump with it too; leave one out"
                    .into(),
            ));
        }
        if depth <= 0.0 {
            return Err(invalid("sump.depth", format!("{depth} m; a sump advances the rail by a positive depth")));
        }
        let limit = robot.dofs[robot.rail].limits.velocity;
        if !(speed > 0.0 && speed <= limit) {
            return Err(invalid(
                "sump.speed",
                format!("{speed} m/s; it must be in (0, {limit}], the rail's velocity limit"),
            ));
        }
        // the cycle starts on a control step
        let periods = depth / speed / control_period;
        if (periods - periods.round()).abs() > 1e-6 {
            let whole = periods.ceil().max(1.0);
            return Err(invalid(
                "sump.speed",
                format!(
                    "the sump lasts {} s (depth / speed), not a whole number of control periods ({control_period} s); \
                     use speed {:?} m/s ({} s)",
                    depth / speed,
                    depth / (whole * control_period),
                    whole * control_period
                ),
            ));
        }
        Ok(Some((depth, speed)))
    }

    /// Whether the scenario asks for the paper's virtual-link turn.
    fn virtual_link(&self, s: &Scenario) -> bool {
        matches!(s.trajectory, crate::scenario::TrajectorySpec::JointPoints { paper_virtual_link: true, .. })
    }

    /// Each arm's start offset, s.
    fn start_offsets(&self, s: &Scenario, control_period: f64) -> Result<[f64; 2], ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        let offsets = [s.start_offsets.left, s.start_offsets.right];
        for (arm, offset) in Arm::BOTH.iter().zip(offsets) {
            let field = format!("start_offsets.{}", arm.name());
            finite(&field, offset)?;
            if offset < 0.0 {
                return Err(invalid(&field, format!("{offset} s; an arm cannot start before the run")));
            }
            let longest = MAX_CONTROL_STEPS as f64 * control_period;
            if offset > longest {
                return Err(invalid(
                    &field,
                    format!("{offset:e} s; a run lasts at most {MAX_CONTROL_STEPS} control steps ({longest} s)"),
                ));
            }
        }
        Ok(offsets)
    }

    /// Each arm's path, and the paper's virtual-link turn if asked for.
    fn paths(
        &self,
        s: &Scenario,
        robot: &Robot,
        arm_dofs: &[usize],
        control_period: f64,
    ) -> Result<([ArmPath; 2], Option<VirtualLinkTurn>), ScenarioError> {
        match &s.trajectory {
            TrajectorySpec::JointPoints { points, segment_steps, stops, paper_virtual_link } => {
                let paths =
                    self.joint_point_paths(robot, arm_dofs, (points, segment_steps, stops.as_deref()), control_period)?;
                let virtual_link = if *paper_virtual_link { Some(self.virtual_link_turn(robot)?) } else { None };
                Ok((paths, virtual_link))
            }
            TrajectorySpec::Cartesian { left, right } => {
                Ok((self.cartesian_paths(robot, [left, right], control_period)?, None))
            }
        }
    }

    /// Quintic paths through joint points (with their segments' steps and the stops),
    /// checked point by point.
    fn joint_point_paths(
        &self,
        robot: &Robot,
        arm_dofs: &[usize],
        (points, segment_steps, stops): (&[Vec<f64>], &[u32], Option<&[usize]>),
        control_period: f64,
    ) -> Result<[ArmPath; 2], ScenarioError> {
        let invalid = |f: &str, p| self.invalid(f, p);
        let arm_names = || arm_dofs.iter().map(|&d| robot.dofs[d].name.as_str()).collect::<Vec<_>>().join(",");
        let own = |arm: Arm| robot.arm_dofs(arm).collect::<Vec<usize>>();
        if points.len() < 2 {
            return Err(invalid("trajectory.points", format!("{} points; give at least 2", points.len())));
        }
        if segment_steps.len() + 1 != points.len() {
            return Err(invalid(
                "trajectory.segment_steps",
                format!(
                    "{} segments for {} points; give one step count per segment",
                    segment_steps.len(),
                    points.len()
                ),
            ));
        }
        if let Some(k) = segment_steps.iter().position(|&n| n == 0) {
            return Err(invalid(
                &format!("trajectory.segment_steps.{k}"),
                "0 steps; a segment needs at least 1".into(),
            ));
        }
        for (k, point) in points.iter().enumerate() {
            if point.len() != arm_dofs.len() {
                return Err(invalid(
                    &format!("trajectory.points.{k}"),
                    format!("{} values; give {} ({})", point.len(), arm_dofs.len(), arm_names()),
                ));
            }
            for (&d, &v) in arm_dofs.iter().zip(point) {
                let dof = &robot.dofs[d];
                if !dof.limits.contains(v) {
                    return Err(invalid(
                        &format!("trajectory.points.{k}"),
                        format!(
                            "joint `{}` = {v} is outside its range [{}, {}]; change the point or lift the limit in robot.joint_limits",
                            dof.name, dof.limits.lower, dof.limits.upper
                        ),
                    ));
                }
            }
        }
        let last = points.len() - 1;
        if let Some(stops) = stops {
            let field = |k: usize| format!("trajectory.stops.{k}");
            if stops.first() != Some(&0) {
                return Err(invalid("trajectory.stops", "the first point (0) must be a stop".into()));
            }
            if let Some(k) = stops.iter().position(|&i| i > last) {
                return Err(invalid(
                    &field(k),
                    format!("point {} of {}; give an index up to {last}", stops[k], last + 1),
                ));
            }
            if let Some(k) = stops.windows(2).position(|w| w[1] <= w[0]) {
                return Err(invalid(
                    &field(k + 1),
                    format!("{} after {}; give the stops in increasing order, each once", stops[k + 1], stops[k]),
                ));
            }
            if stops.last() != Some(&last) {
                return Err(invalid("trajectory.stops", format!("the last point ({last}) must be a stop")));
            }
        }
        let times = point_times(segment_steps, control_period);
        Ok(Arm::BOTH.map(|arm| {
            let columns: Vec<usize> =
                own(arm).iter().map(|d| arm_dofs.iter().position(|a| a == d).expect("an arm joint")).collect();
            let points: Vec<Vec<f64>> = points.iter().map(|p| columns.iter().map(|&c| p[c]).collect()).collect();
            ArmPath::joint_points(times.clone(), points, stops)
        }))
    }

    /// The paper's virtual-link rail (mode 2 by its Eq. 3): the yaw reference turning.
    fn virtual_link_turn(&self, robot: &Robot) -> Result<VirtualLinkTurn, ScenarioError> {
        let geometry = Arm::BOTH.map(|arm| ArmGeometry::of(robot, arm));
        let [Ok(left), Ok(right)] = geometry else {
            let e = geometry.into_iter().find_map(Result::err).expect("one failed");
            return Err(self.invalid("trajectory.paper_virtual_link", e.to_string()));
        };
        let l1 = left.yaw_point.y.abs();
        // a heading turning towards the other arm: clockwise seen from above for
        // the arm on the +y side
        let inward = |g: &ArmGeometry| -g.yaw_point.y.signum() * g.yaw_sign;
        Ok(VirtualLinkTurn { yaw_dofs: [left.dofs[0], right.dofs[0]], signs: [inward(&left), inward(&right)], l1 })
    }

    /// Cartesian curves, one per arm, solved by closed-form IK as the run goes.
    fn cartesian_paths(
        &self,
        robot: &Robot,
        curves: [&Curve; 2],
        control_period: f64,
    ) -> Result<[ArmPath; 2], ScenarioError> {
        let invalid = |f: &str, p| self.invalid(f, p);
        let mut paths = Vec::new();
        for (arm, curve) in Arm::BOTH.iter().zip(curves) {
            let field = format!("trajectory.{}", arm.name());
            check_curve(curve, control_period).map_err(|p| invalid(&field, p))?;
            let geometry = ArmGeometry::of(robot, *arm).map_err(|e| invalid(&field, e.to_string()))?;
            let yaw = &robot.dofs[geometry.dofs[0]].limits;
            let yaw_near =
                if yaw.lower.is_finite() && yaw.upper.is_finite() { 0.5 * (yaw.lower + yaw.upper) } else { 0.0 };
            paths.push(ArmPath::Cartesian { curve: curve.clone(), geometry, yaw_near });
        }
        let [l, r]: [ArmPath; 2] = paths.try_into().expect("two arms");
        Ok([l, r])
    }

    /// The run's length in control steps, a whole number of periods, within the rail's
    /// travel and the joints' ranges.
    fn control_steps(
        &self,
        s: &Scenario,
        robot: &Robot,
        reference: &Reference,
        timing: &Timing,
        rail_speed: f64,
        rail_start: f64,
    ) -> Result<usize, ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        let Timing { control_period, physics_step, substeps } = *timing;
        let rail_limits = robot.dofs[robot.rail].limits;
        let duration = match s.duration {
            Some(d) => finite("duration", d)?,
            None => reference.duration(),
        };
        if duration <= 0.0 {
            return Err(invalid("duration", format!("{duration} s; give a positive duration")));
        }
        let periods = duration / control_period;
        let control_steps = periods.round() as usize;
        if (periods - control_steps as f64).abs() > 1e-6 {
            return Err(invalid(
                "duration",
                format!(
                    "{duration} s is not a whole number of control periods ({control_period} s); use {} s",
                    periods.round() * control_period
                ),
            ));
        }
        if control_steps > MAX_CONTROL_STEPS {
            return Err(invalid(
                "duration",
                format!("{duration} s is {control_steps} control steps; the most is {MAX_CONTROL_STEPS}"),
            ));
        }
        if control_steps.saturating_mul(substeps) > MAX_PHYSICS_STEPS {
            return Err(invalid(
                "duration",
                format!(
                    "{duration} s at a {physics_step} s physics step is more than {MAX_PHYSICS_STEPS} physics steps"
                ),
            ));
        }
        if s.mode == Mode::Mode2 {
            let (end, _) = reference.rail_at(duration);
            if end > rail_limits.upper + 1e-9 {
                let (sump, held) = (reference.sump.map_or(0.0, |(d, _)| d), reference.sump_time());
                let most = ((rail_limits.upper - rail_start - sump) / rail_speed + held) / control_period;
                let most = most.floor() * control_period;
                return Err(invalid(
                    "duration",
                    format!(
                        "the rail feed reaches {end} m (initial.rail + sump.depth + rail_speed × the time after the sump), beyond the rail's upper limit {} m at {most} s; shorten the duration to at most {most} s, lower rail_speed or start the rail further back",
                        rail_limits.upper
                    ),
                ));
            }
        }
        if let Some(point) = first_unreachable(reference, robot, control_period, control_steps) {
            return Err(invalid("trajectory", point));
        }
        Ok(control_steps)
    }

    /// The supervisor's settings and the run's control steps: a supervised run without a
    /// set duration gets the steps its slowest rate and its holds may need.
    fn supervisor(
        &self,
        s: &Scenario,
        reference: &Reference,
        rock: &Option<RockSetup>,
        timing: &Timing,
        control_steps: usize,
    ) -> Result<(Option<Supervision>, usize), ScenarioError> {
        let spec = &s.supervisor;
        spec.validate(s.clearance.arm_arm).map_err(|p| self.invalid("supervisor", p))?;
        if spec.governor.is_none() && spec.guard.is_none() {
            return Ok((None, control_steps));
        }
        if spec.governor.is_some() && !(s.loads && rock.is_some()) {
            return Err(self.invalid(
                "supervisor.governor",
                "the governor reads the drives' loads: it needs a rock and `loads: true`".into(),
            ));
        }
        if s.duration.is_some() {
            return Ok((Some(Supervision { spec: spec.clone(), plan_end: None }), control_steps));
        }
        let plan_end = reference.duration();
        let slowest = spec.governor.map_or(1.0, |g| g.rate_min.min(1.0));
        let holds = spec.guard.map_or(0.0, |g| HOLDS_ALLOWED * g.max_hold);
        let budget = ((plan_end / slowest + holds) / timing.control_period).ceil() as usize;
        let most = MAX_CONTROL_STEPS.min(MAX_PHYSICS_STEPS / timing.substeps);
        Ok((Some(Supervision { spec: spec.clone(), plan_end: Some(plan_end) }), budget.clamp(control_steps, most)))
    }

    /// Where the physics starts: the plan's first point, or `initial.joints`.
    fn initial(
        &self,
        s: &Scenario,
        robot: &Robot,
        reference: &Reference,
        arm_dofs: &[usize],
        rail_start: f64,
    ) -> Result<Vec<f64>, ScenarioError> {
        let invalid = |f: &str, p| self.invalid(f, p);
        let arm_names = || arm_dofs.iter().map(|&d| robot.dofs[d].name.as_str()).collect::<Vec<_>>().join(",");
        let mut initial = reference.at(0.0).q;
        if let Some(joints) = &s.initial.joints {
            if joints.len() != arm_dofs.len() {
                return Err(invalid(
                    "initial.joints",
                    format!("{} values; give {} ({})", joints.len(), arm_dofs.len(), arm_names()),
                ));
            }
            for (&d, &v) in arm_dofs.iter().zip(joints) {
                let dof = &robot.dofs[d];
                if !dof.limits.contains(v) {
                    return Err(invalid(
                        "initial.joints",
                        format!(
                            "joint `{}` = {v} is outside its range [{}, {}]",
                            dof.name, dof.limits.lower, dof.limits.upper
                        ),
                    ));
                }
                initial[d] = v;
            }
        }
        initial[robot.rail] = rail_start;
        Ok(initial)
    }

    /// The controller's gains, null-space gain and damping.
    fn controller(&self, s: &Scenario, control_period: f64) -> Result<ControllerParams, ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        let control_rate = s.control_rate;
        let c = &s.controller;
        if c.gains.len() != 6 {
            return Err(invalid(
                "controller.gains",
                format!(
                    "{} values; give 6, one per component of the relative pose error (x, y, z, rx, ry, rz)",
                    c.gains.len()
                ),
            ));
        }
        let mut gains = [0.0; 6];
        for (k, &g) in c.gains.iter().enumerate() {
            let field = format!("controller.gains.{k}");
            finite(&field, g)?;
            if g <= 0.0 || g > 1.0 {
                return Err(invalid(
                    &field,
                    format!("{g}; K1 is applied per control step (e shrinks by 1 − K1), so it must be in (0, 1]"),
                ));
            }
            gains[k] = g;
        }
        let null_space_gain = finite("controller.null_space_gain", c.null_space_gain)?;
        if null_space_gain < 0.0 || null_space_gain * control_period > 1.0 {
            return Err(invalid(
                "controller.null_space_gain",
                format!("{null_space_gain} 1/s; it must be in [0, {}] (at most one period's worth)", control_rate),
            ));
        }
        let damping = finite("controller.damping", c.damping)?;
        if damping < 0.0 {
            return Err(invalid("controller.damping", format!("{damping}; λ must not be negative")));
        }
        let joint_gain = finite("controller.joint_gain", c.joint_gain)?;
        if joint_gain < 0.0 || joint_gain * control_period > 1.0 {
            return Err(invalid(
                "controller.joint_gain",
                format!("{joint_gain} 1/s; it must be in [0, {control_rate}] (at most one period's worth)"),
            ));
        }
        Ok(ControllerParams {
            gains,
            null_space: c.null_space,
            null_space_gain,
            damping,
            jacobian_at: c.jacobian_at,
            law: c.law,
            joint_gain,
        })
    }

    /// The rock ahead of the face (`rock`, or the default rock at `laneway.face`), on the
    /// laneway's design section, and the drums that cut it with their cutter heads.
    fn rock(&self, s: &Scenario, robot: &Robot) -> Result<Option<RockSetup>, ScenarioError> {
        let face = s.laneway.as_ref().and_then(|l| l.face);
        let spec = match (&s.rock, face) {
            (None, None) => return Ok(None),
            (Some(spec), _) => spec.clone(),
            (None, Some(_)) => RockSpec::default(),
        };
        let Some(laneway) = &s.laneway else {
            return Err(
                self.invalid("rock", "a rock needs a laneway: give `laneway`, the design section it is cut to".into())
            );
        };
        let face = match (spec.face, face) {
            (Some(a), Some(b)) if a != b => {
                return Err(self
                    .invalid("rock.face", format!("{a} m, but laneway.face is {b} m: give the face once, in either")));
            }
            (Some(x), _) | (None, Some(x)) => x,
            (None, None) => {
                return Err(self.invalid("rock.face", "the rock has no face: give rock.face or laneway.face".into()));
            }
        };
        let (design, field) = match &spec.section {
            Some(d) => (
                DesignSection {
                    center_y: d.center_y,
                    width: d.width,
                    floor: d.floor,
                    wall_height: d.wall_height,
                    arch_rise: d.arch_rise,
                },
                "rock.section",
            ),
            None => (
                DesignSection {
                    center_y: laneway.center_y,
                    width: laneway.width,
                    floor: laneway.floor,
                    wall_height: laneway.wall_height,
                    arch_rise: if laneway.shape == SectionShape::Arched { laneway.arch_rise } else { 0.0 },
                },
                "laneway",
            ),
        };
        design.validate().map_err(|p| self.invalid(field, p))?;
        let (y, z) = design.bounds();
        let model = RockModel::build(&spec, face, y, z).map_err(|p| self.invalid("rock", p))?;
        let drums = [0, 1].map(|arm| {
            let field = if arm == 1 && s.right_cutter.is_some() { "right_cutter" } else { "cutter" };
            let spec = if arm == 1 { s.right_cutter.as_ref().unwrap_or(&s.cutter) } else { &s.cutter };
            self.drum(robot, arm, spec, field)
        });
        let [left, right] = drums;
        let cut_spacing = spec.cut_spacing * spec.cell;
        Ok(Some(RockSetup { model, design, drums: [left?, right?], cut_spacing }))
    }

    /// An arm's drum: the tip's collision shape `Robot::drums` names, with its cutter head.
    fn drum(
        &self,
        robot: &Robot,
        arm: usize,
        spec: &CutterSpec,
        field: &str,
    ) -> Result<Option<DrumSetup>, ScenarioError> {
        let link = robot.tips[arm];
        let Some(k) = robot.drums[arm] else { return Ok(None) };
        let shape = &robot.links[link].collisions[k];
        let Geometry::Cylinder { radius, length } = shape.geometry else { return Ok(None) };
        if (spec.picks.tip_radius - radius).abs() > 1e-9 {
            return Err(self.invalid(
                &format!("{field}.picks.tip_radius"),
                format!(
                    "{} m, but the drum of `{}` has a radius of {radius} m: the picks' tips lie on the drum's radius",
                    spec.picks.tip_radius, robot.links[link].name
                ),
            ));
        }
        let cutter = Cutter::new(spec, length).map_err(|p| self.invalid(field, p))?;
        Ok(Some(DrumSetup { link, local: shape.origin, drum: Drum { radius, half_length: 0.5 * length }, cutter }))
    }

    /// The laneway, which must hold the robot where it starts, and the clearances.
    fn laneway_and_clearances(&self, s: &Scenario, robot: &Robot, initial: &[f64]) -> Result<(), ScenarioError> {
        let (invalid, finite) = (|f: &str, p| self.invalid(f, p), |f: &str, v| self.finite(f, v));
        if let Some(l) = &s.laneway {
            check_laneway(l).map_err(|(field, problem)| invalid(&format!("laneway.{field}"), problem))?;
            let poses = crate::robot::kinematics::link_poses(robot, initial);
            if let Some((link, surface, depth)) =
                crate::sim::laneway::start_intrusion(&crate::sim::laneway::surfaces(l), robot, &poses)
            {
                return Err(invalid(
                    "laneway",
                    format!(
                        "at the start pose link `{link}` is {depth:.3} m into the {surface}; move the laneway's walls or change initial.joints"
                    ),
                ));
            }
        }
        for (field, v) in [("clearance.arm_arm", s.clearance.arm_arm), ("clearance.arm_wall", s.clearance.arm_wall)] {
            finite(field, v)?;
            if v < 0.0 {
                return Err(invalid(field, format!("{v} m; a clearance must not be negative")));
            }
        }
        let spacing = s.clearance.check_spacing;
        finite("clearance.check_spacing", spacing)?;
        if !(0.0..=0.01).contains(&spacing) {
            return Err(invalid(
                "clearance.check_spacing",
                format!("{spacing} m; give a spacing in [0, 0.01] m (0: a check at every physics step)"),
            ));
        }
        Ok(())
    }
}

/// The first control instant at which the plan leaves a joint's range (Cartesian paths
/// can; joint points were checked one by one), as a message.
fn first_unreachable(reference: &Reference, robot: &Robot, period: f64, steps: usize) -> Option<String> {
    let cartesian = reference.arms.iter().any(|a| matches!(a.path, ArmPath::Cartesian { .. }));
    if !cartesian && reference.virtual_link.is_none() {
        return None;
    }
    (0..=steps).find_map(|k| {
        let t = k as f64 * period;
        let q = reference.at(t).q;
        robot.dofs.iter().zip(&q).enumerate().find_map(|(d, (dof, &v))| {
            (d != robot.rail && !(dof.limits.contains(v) && v.is_finite())).then(|| {
                format!(
                    "at t = {t:.2} s the plan needs joint `{}` = {v:.4}, outside its range [{}, {}]; lift the limit in robot.joint_limits",
                    dof.name, dof.limits.lower, dof.limits.upper
                )
            })
        })
    })
}

/// A run's name, which names its output folder (`out/<name>`): not empty, `.`, `..`
/// or a path.
pub fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
        return Err(format!(
            "{name:?}; the name is the output folder's (out/<name>): give a plain name such as \"mode2\""
        ));
    }
    Ok(())
}

fn check_curve(curve: &Curve, control_period: f64) -> Result<(), String> {
    let positive = |what: &str, v: f64| {
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{what} is {v}; it must be positive")) }
    };
    // a curve traced faster than the controller samples it would alias: the heads would
    // be asked to jump between points of it, and a period of whole control steps would
    // look like standing still
    let sampled = |period: f64| {
        positive("period", period)?;
        if period < 10.0 * control_period {
            return Err(format!(
                "period is {period} s; the controller samples the curve every {control_period} s, so give at least 10 control periods ({} s)",
                10.0 * control_period
            ));
        }
        Ok(())
    };
    match curve {
        Curve::Circle { radius, period, .. } => {
            positive("radius", *radius)?;
            sampled(*period)
        }
        Curve::Rectangle { y, z, period, .. } => {
            sampled(*period)?;
            if y.0 >= y.1 || z.0 >= z.1 {
                return Err(format!("the rectangle's y {y:?} and z {z:?} must each be (low, high)"));
            }
            Ok(())
        }
    }
}

fn check_laneway(l: &LanewaySpec) -> Result<(), (&'static str, String)> {
    let positive = |field: &'static str, v: f64| {
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err((field, format!("{v} m; it must be positive"))) }
    };
    positive("width", l.width)?;
    positive("wall_height", l.wall_height)?;
    match l.shape {
        SectionShape::Rectangular if l.arch_rise != 0.0 => {
            return Err((
                "arch_rise",
                format!("{} m on a Rectangular section; use shape: Arched or arch_rise: 0", l.arch_rise),
            ));
        }
        SectionShape::Arched => {
            positive("arch_rise", l.arch_rise)?;
            if l.arch_rise > l.width / 2.0 {
                return Err((
                    "arch_rise",
                    format!("{} m; an arch rises at most half the width ({} m)", l.arch_rise, l.width / 2.0),
                ));
            }
        }
        _ => {}
    }
    for (field, v) in [("floor", l.floor), ("center_y", l.center_y)] {
        if !v.is_finite() {
            return Err((field, format!("{v} is not a finite number")));
        }
    }
    if let Some(face) = l.face
        && !face.is_finite()
    {
        return Err(("face", format!("{face} is not a finite number")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn build(text: &str) -> Result<Model, ScenarioError> {
        let file = Scenario::from_ron_str(text, Path::new("test.ron"), &[])?;
        Model::build(&file)
    }

    #[test]
    fn the_default_scenario_is_460_control_steps_of_10_physics_steps() {
        let model = build("()").unwrap();
        assert_eq!(model.control_steps, 460);
        assert_eq!(model.substeps, 10);
        assert!((model.duration() - 46.0).abs() < 1e-12);
        assert_eq!(model.initial[1..], crate::scenario::DEFAULT_START);
    }

    #[test]
    fn a_physics_step_that_does_not_divide_the_period_or_exceeds_it_is_refused() {
        let message = build("(physics_step: 0.003)").unwrap_err().to_string();
        assert!(message.contains("physics_step") && message.contains("does not divide"), "{message}");
        let message = build("(physics_step: 0.2)").unwrap_err().to_string();
        assert!(message.contains("[0.0001, 0.1]") && message.contains("at most the control period"), "{message}");
        let one_step_a_period = build("(physics_step: 0.1)").unwrap();
        assert_eq!(one_step_a_period.substeps, 1);
    }

    #[test]
    fn negative_durations_and_bad_gains_are_refused_by_field() {
        let message = build("(duration: -1.0)").unwrap_err().to_string();
        assert!(message.contains("test.ron: duration:"), "{message}");
        let message = build("(controller: (gains: [0.1, 0.1, 1.5, 0.1, 0.1, 0.1]))").unwrap_err().to_string();
        assert!(message.contains("controller.gains.2") && message.contains("(0, 1]"), "{message}");
        let message = build("(controller: (gains: [0.1, 0.1]))").unwrap_err().to_string();
        assert!(message.contains("give 6"), "{message}");
    }

    #[test]
    fn a_point_outside_the_limits_names_the_joint_and_the_way_out() {
        let text = "(trajectory: JointPoints(points: [[0.0, 0.5, 4.5, 0.0, 0.5, 4.5], [0.0, 0.5, 5.0, 0.0, 0.5, 4.5]], segment_steps: [10]))";
        let message = build(text).unwrap_err().to_string();
        assert!(
            message.contains("trajectory.points.1")
                && message.contains("left_boom")
                && message.contains("joint_limits"),
            "{message}"
        );
        let lifted = "(robot: (joint_limits: {\"left_boom\": (lower: 4.0, upper: None)}), trajectory: JointPoints(points: [[0.0, 0.5, 4.5, 0.0, 0.5, 4.5], [0.0, 0.5, 5.0, 0.0, 0.5, 4.5]], segment_steps: [10]))";
        let model = build(lifted).unwrap();
        assert_eq!(model.control_steps, 10);
    }

    #[test]
    fn stops_that_miss_an_end_run_past_the_points_or_go_back_are_refused_by_index() {
        let with = |stops: &str| {
            format!(
                "(trajectory: JointPoints(points: [[0.0, 0.5, 4.5, 0.0, 0.5, 4.5], [0.0, 0.5, 4.6, 0.0, 0.5, 4.5], [0.0, 0.5, 4.7, 0.0, 0.5, 4.5]], segment_steps: [10, 10], stops: {stops}))"
            )
        };
        for (stops, field, says) in [
            ("Some([1, 2])", "trajectory.stops", "the first point (0)"),
            ("Some([0, 1])", "trajectory.stops", "the last point (2)"),
            ("Some([0, 3])", "trajectory.stops.1", "index up to 2"),
            ("Some([0, 1, 1, 2])", "trajectory.stops.2", "increasing order"),
        ] {
            let message = build(&with(stops)).unwrap_err().to_string();
            assert!(message.contains(field) && message.contains(says), "{stops}: {message}");
        }
        // the ends alone, or every point, build
        assert!(build(&with("Some([0, 2])")).is_ok());
        assert!(build(&with("Some([0, 1, 2])")).is_ok());
    }
}
