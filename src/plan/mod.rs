//! (a laneway section, a robot) ⇒ `Plan`: the cutting cycle of the paper's Figure 10 as
//! a scenario that `dacr scenario` runs.
//!
//! - **Placement**: the section is centred on the machine's centre line (b = 0), its
//!   floor at the lowest head-centre reach minus the head radius unless given; the
//!   face is a plane across the rail at x = `face` in the base frame B (chosen to
//!   lift the joint limits least unless given). Everything moves with the rail.
//! - **Split**: the left arm's head centre works b ∈ [−overlap/2, W/2 − r], the right
//!   arm's its mirror, so both heads pass over the overlap strip |b| ≤ overlap/2 in
//!   the middle and their bands meet on the floor and the roof too.
//! - **Passes**: horizontal passes of the head centre, from the highest (crown − r) to
//!   the lowest (floor + r), spaced evenly by at most (1 − margin) × the head
//!   diameter 2r, so the drums' bands overlap and no rock is left between them; an
//!   even number of them, so each arm starts and ends at its outer side. The head
//!   stays r inside the section: along the walls, and along the arch's offset curve
//!   (a circle r smaller) where the passes are joined on the outer side.
//! - **S path**: the left arm from its outer top corner inwards, down along the
//!   strip's edge, outwards, down along the outer boundary, and so on; then back up
//!   the outer boundary to its start, which trims the scallops a round head leaves on
//!   the wall between the passes' outer ends and closes the cycle. The right arm
//!   takes the same levels in reverse order, mirrored, which for a rectangle is the
//!   left path's central reflection through the section's centre.
//! - **Joints**: each segment split into pieces of at most `via_spacing` along the
//!   face, each point solved by the arm's closed-form inverse kinematics; each
//!   segment lasts 1.875 × (largest joint move / its velocity limit), the quintic's
//!   peak rate over its mean, rounded up to whole control steps, so no joint exceeds
//!   its velocity limit.
//! - **Limits**: a joint the points need beyond its URDF range has its range widened
//!   just enough (rounded outwards to 1e-4) in `robot.joint_limits`, and the plan
//!   says by how much. A section still out of reach when every prismatic joint may
//!   be lifted by `max_lift_length` and every revolute one by `max_lift_angle`, or
//!   that needs a pitch beyond ±90° (the boom pointing back past its pitch axis), is
//!   refused, naming the first point of the path that cannot be reached and by how far.
//! - **Timing of the arms**: the right arm starts late by the fewest control steps
//!   for which, at every control step, at most one head cuts in the overlap strip and
//!   the heads' centres stay 2 × (the drum's bounding radius) + the scenario's arm–arm
//!   clearance apart.
//! - **The rail** advances at the scenario's rail speed (mode 2, the paper's 0.02 m/s).

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;
use std::path::Path;

use rapier3d::na::Vector3;

use crate::io::error::ScenarioError;
use crate::robot::ik::{ArmGeometry, NotYawPitchBoom};
use crate::robot::kinematics::head_poses;
use crate::robot::{Arm, JointKind, Robot};
use crate::scenario::{Scenario, ScenarioFile};
use crate::sim::model::Model;
use crate::workspace::section::HeadSize;

/// The quintic blend's peak rate over its mean rate (ds/du at u = 1/2).
pub const QUINTIC_PEAK: f64 = 1.875;

/// What to plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSpec {
    /// Net width W, m.
    pub width: f64,
    /// Net height, floor to crown, m.
    pub height: f64,
    /// Rise of the arch above the walls, m (0: a rectangular section).
    pub arch_rise: f64,
    /// Width of the strip in the middle both arms cut, m (default: 0.5).
    pub overlap: f64,
    /// Height of the floor in B, m (default: lowest head-centre reach − head radius).
    pub floor: Option<f64>,
    /// The face plane x in B, m (default: the one that lifts the limits least).
    pub face: Option<f64>,
    /// Pass spacing ≤ (1 − margin) × head diameter (default: 0.1).
    pub pass_margin: f64,
    /// Longest piece of a path between two joint points, m (default: 0.25).
    pub via_spacing: f64,
    /// Most a prismatic joint's range may be widened, m (default: 1.0).
    pub max_lift_length: f64,
    /// Most a revolute joint's range may be widened, rad (default: π/4).
    pub max_lift_angle: f64,
}

impl PlanSpec {
    /// A section of the given size with the defaults.
    pub fn section(width: f64, height: f64) -> PlanSpec {
        PlanSpec {
            width,
            height,
            arch_rise: 0.0,
            overlap: 0.5,
            floor: None,
            face: None,
            pass_margin: 0.1,
            via_spacing: 0.25,
            max_lift_length: 1.0,
            max_lift_angle: std::f64::consts::FRAC_PI_4,
        }
    }
}

/// Why a section cannot be planned.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{what} is {value} m: {fix}")]
    BadSection { what: &'static str, value: f64, fix: &'static str },
    #[error(
        "the plan would have {points} joint points (at most {MAX_JOINT_POINTS}): the section is too large for one cycle, or --via-spacing too fine; give a smaller section or a larger spacing"
    )]
    TooManyPoints { points: f64 },
    #[error(
        "the cycle lasts {cycle:.1} s, in which the rail would advance {advance:.3} m at {speed} m/s, beyond the {room:.3} m it can travel: give a smaller section, a larger --via-spacing, or a scenario with a slower rail_speed (--scenario)"
    )]
    RailTooShort { cycle: f64, advance: f64, speed: f64, room: f64 },
    #[error("the most a revolute joint may be lifted is {value}°: give 0 to 180°")]
    BadLiftAngle { value: f64 },
    #[error(
        "the tip links have no collision shape centred on the head, so the head's diameter (the pass spacing) is unknown; give the cutter link its drum"
    )]
    NoHead,
    #[error(transparent)]
    Form(#[from] NotYawPitchBoom),
    #[error(
        "the section is out of reach even with the limits lifted: {point} needs joint `{joint}` = {value:.4}, {beyond:.4} beyond the most the plan may lift it to ({limit:.4}); at the face x = {face:.3} m, the one that comes closest"
    )]
    Unreachable { point: String, joint: String, value: f64, limit: f64, beyond: f64, face: f64 },
    #[error(
        "no start offset of the right arm keeps the head centres {clearance:.3} m apart with one head at a time in the overlap strip: the section is too narrow for two arms; widen it or narrow the strip"
    )]
    TooNarrow { clearance: f64 },
    #[error("the written scenario does not build: {0}")]
    Scenario(#[from] ScenarioError),
}

/// One widened joint limit.
#[derive(Clone, Debug, PartialEq)]
pub struct Lift {
    pub joint: String,
    /// "lower" or "upper".
    pub bound: &'static str,
    /// The URDF's value.
    pub from: f64,
    /// The plan's value.
    pub to: f64,
}

impl Lift {
    /// How far the limit moved (m or rad, positive).
    pub fn by(&self) -> f64 {
        (self.to - self.from).abs()
    }
}

/// A planned cutting cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub spec: PlanSpec,
    /// Floor of the section, z in B, m.
    pub floor: f64,
    /// Face plane x in B, m.
    pub face: f64,
    /// Head radius used (inscribed) and the drum's bounding radius, m.
    pub head: HeadSize,
    /// Pass heights of the left arm, top first, m.
    pub levels: Vec<f64>,
    /// Pass spacing, m.
    pub spacing: f64,
    /// Each arm's path on the face, (b, z) of every joint point, m.
    pub paths: [Vec<[f64; 2]>; 2],
    /// The arm joints at each point, column order without the rail.
    pub points: Vec<Vec<f64>>,
    pub segment_steps: Vec<u32>,
    pub lifts: Vec<Lift>,
    /// The right arm's start offset, s.
    pub start_offset: f64,
    /// One arm's path, s.
    pub path_duration: f64,
    /// The whole cycle, s.
    pub cycle_duration: f64,
    /// Smallest distance of the head centres over the cycle, m.
    pub min_head_distance: f64,
    /// Largest distance of a head centre from the face plane over the cycle, m.
    pub max_face_deviation: f64,
    /// Whether each arm trims its outer side on the way back (see `plan`).
    pub trimmed: bool,
    /// The scenario file's text.
    pub scenario_text: String,
}

/// The section's boundary as the head centre must follow it (r inside).
struct Outline {
    half: f64,
    r: f64,
    /// The arch's circle (centre z, radius), if arched.
    circle: Option<(f64, f64)>,
}

impl Outline {
    /// The outermost |b| of a head centre at height z.
    fn outer(&self, z: f64) -> f64 {
        let walls = self.half - self.r;
        match self.circle {
            Some((zc, radius)) if z > zc => {
                let inner = radius - self.r;
                walls.min((inner * inner - (z - zc) * (z - zc)).max(0.0).sqrt())
            }
            _ => walls,
        }
    }
}

/// One joint point of one arm: where on the face, and a name for messages.
#[derive(Clone, Debug)]
struct Waypoint {
    b: f64,
    z: f64,
    /// At the outer end of a pass.
    outer: bool,
    label: String,
}

/// Pieces of a segment from `a` to `b` (b, z) no longer than `spacing`.
fn pieces(a: [f64; 2], b: [f64; 2], spacing: f64) -> usize {
    ((a[0] - b[0]).hypot(a[1] - b[1]) / spacing).ceil().max(1.0) as usize
}

/// Plans the cycle for `robot` (with the base scenario's rates, controller and
/// clearances) and writes it as a scenario that will live at `target`. Where the trim
/// back up the outer side would leave no start offset that keeps the heads apart (an
/// arch whose crown both heads must visit), the cycle goes without it.
pub fn plan(base: &ScenarioFile, robot: &Robot, spec: &PlanSpec, target: &Path) -> Result<Plan, PlanError> {
    match plan_with(base, robot, spec, target, true) {
        Err(PlanError::TooNarrow { .. }) => plan_with(base, robot, spec, target, false),
        other => other,
    }
}

fn plan_with(
    base: &ScenarioFile,
    robot: &Robot,
    spec: &PlanSpec,
    target: &Path,
    trim: bool,
) -> Result<Plan, PlanError> {
    check(spec)?;
    let head = HeadSize::of(robot);
    if head.inscribed <= 0.0 {
        return Err(PlanError::NoHead);
    }
    let r = head.inscribed;
    let geometry = [ArmGeometry::of(robot, Arm::Left)?, ArmGeometry::of(robot, Arm::Right)?];

    // placement and passes
    let floor = spec.floor.unwrap_or_else(|| lowest_reach(robot, &geometry[0]) - r);
    let outline = {
        let wall_top = floor + spec.height - spec.arch_rise;
        let circle = (spec.arch_rise > 0.0).then(|| {
            let radius = (0.25 * spec.width * spec.width + spec.arch_rise * spec.arch_rise) / (2.0 * spec.arch_rise);
            (wall_top + spec.arch_rise - radius, radius)
        });
        Outline { half: 0.5 * spec.width, r, circle }
    };
    let (top, bottom) = (floor + spec.height - r, floor + r);
    let most = 2.0 * r * (1.0 - spec.pass_margin);
    // a bound before anything is allocated: every pass crosses half the section
    let estimate = ((top - bottom) / most + 2.0) * (0.5 * (spec.width + spec.overlap) / spec.via_spacing + 1.0);
    if estimate.is_nan() || estimate > MAX_JOINT_POINTS as f64 {
        return Err(PlanError::TooManyPoints { points: estimate.round() });
    }
    let mut passes = (((top - bottom) / most).ceil() as usize + 1).max(2);
    passes += passes % 2;
    let spacing = (top - bottom) / (passes - 1) as f64;
    let levels: Vec<f64> = (0..passes).map(|k| top - k as f64 * spacing).collect();
    let inner = -0.5 * spec.overlap;

    // each arm's way points: the left's levels top down, the right's bottom up, mirrored
    let paths = [0, 1].map(|arm| {
        let (sign, order): (f64, Vec<f64>) =
            if arm == 0 { (1.0, levels.clone()) } else { (-1.0, levels.iter().rev().copied().collect()) };
        s_path(&order, inner, trim.then_some(0.5 * spec.overlap), &outline, sign)
    });
    let counts: Vec<usize> = (0..paths[0].len() - 1)
        .map(|i| {
            (0..2)
                .map(|a| {
                    pieces([paths[a][i].b, paths[a][i].z], [paths[a][i + 1].b, paths[a][i + 1].z], spec.via_spacing)
                })
                .max()
                .expect("two arms")
        })
        .collect();
    let way = paths.each_ref().map(|p| subdivide(p, &counts, &outline, inner, sign_of(p)));

    // the face, the joint points and the limits they need
    let face = match spec.face {
        Some(x) => x,
        None => best_face(robot, &geometry, &way, spec),
    };
    let solved = solve_all(robot, &geometry, &way, face);
    if let Some(e) = out_of_reach(robot, &geometry, &way, &solved, spec, face) {
        return Err(e);
    }
    let arm_dofs: Vec<usize> = (0..robot.ndofs()).filter(|&d| robot.dofs[d].arm.is_some()).collect();
    let points: Vec<Vec<f64>> = solved.iter().map(|q| arm_dofs.iter().map(|&d| q[d]).collect()).collect();
    let lifts = lifts(robot, &arm_dofs, &points);
    let period = 1.0 / base.scenario.control_rate;
    let segment_steps: Vec<u32> = points
        .windows(2)
        .map(|w| {
            let slowest = arm_dofs
                .iter()
                .enumerate()
                .map(|(i, &d)| (w[1][i] - w[0][i]).abs() / robot.dofs[d].limits.velocity)
                .fold(0.0, f64::max);
            ((QUINTIC_PEAK * slowest / period - 1e-9).ceil() as u32).max(1)
        })
        .collect();

    // the rail must be able to advance through the whole cycle (it starts at 0)
    let rail_fits = |cycle: f64| {
        let speed = base.scenario.rail_speed;
        let room = robot.dofs[robot.rail].limits.upper;
        let advance = speed * cycle;
        if advance > room + 1e-9 { Err(PlanError::RailTooShort { cycle, advance, speed, room }) } else { Ok(()) }
    };
    let path_seconds = segment_steps.iter().map(|&s| s as f64).sum::<f64>() * period;
    rail_fits(path_seconds)?;

    // the right arm's start: the fewest control steps that keep the heads apart
    let draft =
        |offset: f64| scenario_text(base, robot, spec, target, &points, &segment_steps, &lifts, offset, floor, &head);
    let model = build(&draft(0.0), target)?;
    let heads = heads_per_step(&model);
    let clearance = 2.0 * head.bounding + base.scenario.clearance.arm_arm;
    let strip = 0.5 * spec.overlap + r;
    let n = heads[0].len();
    let delay =
        (0..=n).find(|&d| conflict_free(&heads, d, strip, clearance)).ok_or(PlanError::TooNarrow { clearance })?;
    let start_offset = delay as f64 * period;
    rail_fits(path_seconds + start_offset)?;
    let text = draft(start_offset);
    let model = build(&text, target)?;
    let (min_head_distance, max_face_deviation) = distances(&model, face);
    let path_duration = segment_steps.iter().map(|&s| s as f64).sum::<f64>() * period;
    Ok(Plan {
        spec: spec.clone(),
        floor,
        face,
        head,
        levels,
        spacing,
        paths: way.map(|p| p.iter().map(|w| [w.b, w.z]).collect()),
        points,
        segment_steps,
        lifts,
        start_offset,
        path_duration,
        cycle_duration: model.duration(),
        min_head_distance,
        max_face_deviation,
        trimmed: trim,
        scenario_text: text,
    })
}

/// Most joint points a plan may have (each is solved at every candidate face).
pub const MAX_JOINT_POINTS: usize = 10_000;

/// Most a joint range may be widened: prismatic joints by metres, revolute by radians.
pub const MAX_LIFT: (f64, f64) = (10.0, std::f64::consts::PI);

/// Finest via spacing, m.
pub const MIN_VIA_SPACING: f64 = 0.01;

fn check(spec: &PlanSpec) -> Result<(), PlanError> {
    let bad = |what, value, fix| Err(PlanError::BadSection { what, value, fix });
    if !(spec.width > 0.0 && spec.width.is_finite()) {
        return bad("the width", spec.width, "give a positive width");
    }
    if !(spec.height > 0.0 && spec.height.is_finite()) {
        return bad("the height", spec.height, "give a positive height");
    }
    if !(spec.arch_rise >= 0.0 && spec.arch_rise <= 0.5 * spec.width && spec.arch_rise < spec.height) {
        return bad("the arch rise", spec.arch_rise, "give a rise of at most half the width and below the height");
    }
    if !(spec.overlap >= 0.0 && spec.overlap < spec.width) {
        return bad("the overlap", spec.overlap, "give a strip narrower than the section");
    }
    for (what, value) in [("the floor", spec.floor), ("the face", spec.face)] {
        if let Some(v) = value.filter(|v| !v.is_finite()) {
            return bad(what, v, "give a finite position in the base frame");
        }
    }
    if spec.via_spacing.is_nan() || spec.via_spacing < MIN_VIA_SPACING {
        return bad("the via spacing", spec.via_spacing, "give at least 0.01 m");
    }
    if !(0.0..=MAX_LIFT.0).contains(&spec.max_lift_length) {
        return bad("the most a prismatic joint may be lifted", spec.max_lift_length, "give 0 to 10 m");
    }
    if !(0.0..=MAX_LIFT.1).contains(&spec.max_lift_angle) {
        return Err(PlanError::BadLiftAngle { value: spec.max_lift_angle.to_degrees() });
    }
    Ok(())
}

/// The sign of the path's side (+1 left, −1 right), from its first point.
fn sign_of(path: &[Waypoint]) -> f64 {
    if path[0].b >= 0.0 { 1.0 } else { -1.0 }
}

/// The turning points of one arm's S path on its side (`sign`), through the levels in
/// order; with `trim`, the half-width of the strip, back up the outer side after.
fn s_path(levels: &[f64], inner: f64, trim: Option<f64>, outline: &Outline, sign: f64) -> Vec<Waypoint> {
    let side = if sign > 0.0 { "left" } else { "right" };
    let mut out = Vec::new();
    for (k, &z) in levels.iter().enumerate() {
        let outer = outline.outer(z).max(inner);
        let (from, to) = if k % 2 == 0 { (outer, inner) } else { (inner, outer) };
        for (b, outer) in [(from, k % 2 == 0), (to, k % 2 == 1)] {
            let end = if outer { "outer" } else { "inner" };
            out.push(Waypoint {
                b: sign * b,
                z,
                outer,
                label: format!("the {side} arm's pass {} at its {end} end", k + 1),
            });
        }
    }
    // back along the outer boundary towards the start, as far as the highest pass whose
    // outer end is clear of the strip: this trims the scallops the passes leave between
    // their outer ends, and for a rectangle the next cycle starts where this one did
    let clear = |z: f64| trim.is_some_and(|strip| outline.outer(z) - outline.r >= strip);
    if let Some(&z) = levels.iter().find(|&&z| clear(z)) {
        let b = sign * outline.outer(z);
        out.push(Waypoint { b, z, outer: true, label: format!("the {side} arm's way back up its outer side") });
    }
    out
}

/// The path with each segment cut into `counts[i]` pieces; a segment between two
/// passes on the outer side follows the outline, the others are straight.
fn subdivide(path: &[Waypoint], counts: &[usize], outline: &Outline, inner: f64, sign: f64) -> Vec<Waypoint> {
    let mut out = vec![path[0].clone()];
    for (i, w) in path.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let along_outer = a.outer && b.outer && a.z != b.z;
        for j in 1..counts[i] {
            let u = j as f64 / counts[i] as f64;
            let z = a.z + (b.z - a.z) * u;
            let bb = if along_outer { sign * outline.outer(z).max(inner) } else { a.b + (b.b - a.b) * u };
            let label =
                format!("the way from {} to {}", a.label.replacen("the ", "", 1), b.label.replacen("the ", "", 1));
            out.push(Waypoint { b: bb, z, outer: false, label });
        }
        out.push(b.clone());
    }
    out
}

/// The lowest z the arm's head centre reaches within its URDF limits.
fn lowest_reach(robot: &Robot, g: &ArmGeometry) -> f64 {
    let (pitch, boom) = (robot.dofs[g.dofs[1]].limits, robot.dofs[g.dofs[2]].limits);
    let mut low = f64::INFINITY;
    for p in [pitch.lower, pitch.upper] {
        for l in [boom.lower, boom.upper] {
            low = low.min(g.pitch_height + (l + g.head_offset) * (p * g.pitch_sign).sin());
        }
    }
    if pitch.contains(-FRAC_PI_2 * g.pitch_sign) {
        low = low.min(g.pitch_height - (boom.upper + g.head_offset));
    }
    low
}

/// The full joint vector (rail at 0) at each joint point, both arms solved at `face`.
fn solve_all(robot: &Robot, geometry: &[ArmGeometry; 2], way: &[Vec<Waypoint>; 2], face: f64) -> Vec<Vec<f64>> {
    let mut yaw_near = geometry.each_ref().map(|g| {
        let l = robot.dofs[g.dofs[0]].limits;
        if l.lower.is_finite() && l.upper.is_finite() { 0.5 * (l.lower + l.upper) } else { 0.0 }
    });
    (0..way[0].len())
        .map(|i| {
            let mut q = vec![0.0; robot.ndofs()];
            for a in 0..2 {
                let w = &way[a][i];
                let frame = crate::workspace::reach::RailFrame::of(&geometry[a].rail_axis).expect("a horizontal rail");
                let p = frame.point(face, w.b, w.z);
                let joints = geometry[a].solve(&Vector3::new(p[0], p[1], p[2]), 0.0, yaw_near[a]);
                yaw_near[a] = joints[0];
                for (k, &d) in geometry[a].dofs.iter().enumerate() {
                    q[d] = joints[k];
                }
            }
            q
        })
        .collect()
}

/// A joint value beyond the most the plan may lift its limit to.
struct Excess {
    arm: usize,
    point: usize,
    dof: usize,
    value: f64,
    limit: f64,
    beyond: f64,
}

/// Every joint value of every point beyond the most the plan may lift its limits to:
/// a prismatic joint's range by `max_lift_length`, a revolute joint's by
/// `max_lift_angle`, and a pitch never past ±90°. In path order, left arm first.
fn excesses(robot: &Robot, geometry: &[ArmGeometry; 2], solved: &[Vec<f64>], spec: &PlanSpec) -> Vec<Excess> {
    let mut out = Vec::new();
    for (arm, g) in geometry.iter().enumerate() {
        for (point, q) in solved.iter().enumerate() {
            for (k, &dof) in g.dofs.iter().enumerate() {
                let d = &robot.dofs[dof];
                let lift = if d.kind == JointKind::Prismatic { spec.max_lift_length } else { spec.max_lift_angle };
                let (mut lo, mut hi) = (d.limits.lower - lift, d.limits.upper + lift);
                if k == 1 {
                    (lo, hi) = (lo.max(-FRAC_PI_2), hi.min(FRAC_PI_2));
                }
                let value = q[dof];
                let (limit, beyond) = if value < lo {
                    (lo, lo - value)
                } else if value > hi {
                    (hi, value - hi)
                } else {
                    continue;
                };
                out.push(Excess { arm, point, dof, value, limit, beyond });
            }
        }
    }
    out
}

/// The lifting a set of points needs: Σ over arm joints of the widening over the URDF
/// range, relative to that range's width.
fn lift_cost(robot: &Robot, solved: &[Vec<f64>]) -> f64 {
    (0..robot.ndofs())
        .filter(|&d| robot.dofs[d].arm.is_some())
        .map(|d| {
            let l = robot.dofs[d].limits;
            let (lo, hi) =
                solved.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q[d]), b.max(q[d])));
            let width = (l.upper - l.lower).max(1e-9);
            ((l.lower - lo).max(0.0) + (hi - l.upper).max(0.0)) / width
        })
        .sum()
}

/// The face x that needs the least lifting among those within reach, else the one that
/// comes closest to reach; on a 5 mm grid out to the arms' longest reach.
fn best_face(robot: &Robot, geometry: &[ArmGeometry; 2], way: &[Vec<Waypoint>; 2], spec: &PlanSpec) -> f64 {
    let reach = geometry
        .iter()
        .map(|g| g.reach_to_pitch.abs() + robot.dofs[g.dofs[2]].limits.upper.abs() + g.head_offset.abs())
        .fold(0.0, f64::max)
        + spec.max_lift_length;
    let mut best: Option<((f64, f64), f64)> = None;
    let steps = (reach / 0.005).ceil() as usize;
    for i in 1..=steps {
        let x = i as f64 * 0.005;
        let solved = solve_all(robot, geometry, way, x);
        let worst = excesses(robot, geometry, &solved, spec).iter().map(|e| e.beyond).fold(0.0, f64::max);
        let key = (worst, lift_cost(robot, &solved));
        if best.is_none_or(|(k, _)| key < k) {
            best = Some((key, x));
        }
    }
    best.map(|(_, x)| x).expect("at least one candidate")
}

fn out_of_reach(
    robot: &Robot,
    geometry: &[ArmGeometry; 2],
    way: &[Vec<Waypoint>; 2],
    solved: &[Vec<f64>],
    spec: &PlanSpec,
    face: f64,
) -> Option<PlanError> {
    excesses(robot, geometry, solved, spec).into_iter().next().map(|e| {
        let w = &way[e.arm][e.point];
        PlanError::Unreachable {
            point: format!("{} (y {:.3}, z {:.3}) m", w.label, w.b, w.z),
            joint: robot.dofs[e.dof].name.clone(),
            value: e.value,
            limit: e.limit,
            beyond: e.beyond,
            face,
        }
    })
}

/// The arm joints' ranges widened to hold every point, rounded outwards to 1e-4.
fn lifts(robot: &Robot, arm_dofs: &[usize], points: &[Vec<f64>]) -> Vec<Lift> {
    let mut out = Vec::new();
    for (i, &d) in arm_dofs.iter().enumerate() {
        let dof = &robot.dofs[d];
        let lo = points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max);
        if lo < dof.limits.lower {
            out.push(Lift { joint: dof.name.clone(), bound: "lower", from: dof.limits.lower, to: outwards(lo, -1.0) });
        }
        if hi > dof.limits.upper {
            out.push(Lift { joint: dof.name.clone(), bound: "upper", from: dof.limits.upper, to: outwards(hi, 1.0) });
        }
    }
    out
}

/// `value` rounded outwards (`direction` −1 down, +1 up) to a multiple of 1e-4 that
/// still holds it: `(value · 1e4).floor() / 1e4` alone can round back past it
/// (3.6799999999999997 · 1e4 is 36800.0 in floating point).
fn outwards(value: f64, direction: f64) -> f64 {
    let mut k = if direction < 0.0 { (value * 1e4).floor() } else { (value * 1e4).ceil() };
    while (k / 1e4 - value) * direction < 0.0 {
        k += direction;
    }
    k / 1e4
}

/// Loads and builds a scenario text as the file `target`.
fn build(text: &str, target: &Path) -> Result<Model, ScenarioError> {
    let file = Scenario::from_ron_str(text, target, &[])?;
    Model::build(&file)
}

/// Both head centres in the base frame B (the rail at 0: both arms ride it alike) at
/// every control step of a model's plan.
fn heads_per_step(model: &Model) -> [Vec<[f64; 3]>; 2] {
    let mut out = [Vec::new(), Vec::new()];
    for k in 0..=model.control_steps {
        let mut q = model.reference.at(k as f64 * model.control_period).q;
        q[model.robot.rail] = 0.0;
        let heads = head_poses(&model.robot, &q);
        for a in 0..2 {
            let p = heads[a].translation.vector;
            out[a].push([p.x, p.y, p.z]);
        }
    }
    out
}

/// Whether starting the right arm `delay` steps late keeps at most one head in the
/// strip |b| < `strip` and the head centres `clearance` apart at every step. `heads`
/// were taken with both arms starting at once.
fn conflict_free(heads: &[Vec<[f64; 3]>; 2], delay: usize, strip: f64, clearance: f64) -> bool {
    let n = heads[0].len();
    (0..n + delay).all(|k| {
        let l = heads[0][k.min(n - 1)];
        let r = heads[1][k.saturating_sub(delay).min(n - 1)];
        let both_in_strip = l[1] < strip && r[1] > -strip;
        let d = ((l[0] - r[0]).powi(2) + (l[1] - r[1]).powi(2) + (l[2] - r[2]).powi(2)).sqrt();
        !both_in_strip && d >= clearance
    })
}

/// The smallest head-centre distance and the largest distance from the face plane
/// (in B) over a model's cycle, sampled at 100 Hz.
fn distances(model: &Model, face: f64) -> (f64, f64) {
    let steps = (model.duration() * 100.0).round() as usize;
    let mut closest = f64::INFINITY;
    let mut deviation: f64 = 0.0;
    for k in 0..=steps {
        let q = model.reference.at(k as f64 * 0.01).q;
        let heads = head_poses(&model.robot, &q);
        let (l, r) = (heads[0].translation.vector, heads[1].translation.vector);
        closest = closest.min((l - r).norm());
        let rail = q[model.robot.rail];
        deviation = deviation.max((l.x - rail - face).abs()).max((r.x - rail - face).abs());
    }
    (closest, deviation)
}

/// The scenario file of a plan.
#[allow(clippy::too_many_arguments)]
fn scenario_text(
    base: &ScenarioFile,
    robot: &Robot,
    spec: &PlanSpec,
    target: &Path,
    points: &[Vec<f64>],
    segment_steps: &[u32],
    lifts: &[Lift],
    start_offset: f64,
    floor: f64,
    head: &HeadSize,
) -> String {
    let s = &base.scenario;
    let name = target.file_stem().map_or("plan".into(), |n| n.to_string_lossy().into_owned());
    let mut out = String::new();
    let _ = writeln!(
        out,
        "// The cutting cycle `dacr plan` made for a {} x {} m {} section (net width x height, m){}.",
        spec.width,
        spec.height,
        if spec.arch_rise > 0.0 { "arched" } else { "rectangular" },
        if spec.arch_rise > 0.0 { format!(", arch rise {} m", spec.arch_rise) } else { String::new() }
    );
    let _ = writeln!(
        out,
        "// Centred on the machine's centre line, floor at z = {floor:.3} m in the base frame B; overlap strip {} m.",
        spec.overlap
    );
    let _ = writeln!(
        out,
        "// Regenerate with: dacr plan --section {}x{}{} --overlap {}",
        spec.width,
        spec.height,
        if spec.arch_rise > 0.0 { format!(" --arch {}", spec.arch_rise) } else { String::new() },
        spec.overlap
    );
    out.push_str("(\n");
    let _ = writeln!(out, "    name: {name:?},");
    out.push_str("    robot: (\n");
    if let Some(urdf) = &s.robot.urdf {
        let _ = writeln!(out, "        urdf: {:?},", relative_to(urdf, target).display().to_string());
    }
    let _ = writeln!(
        out,
        "        rail: {:?},\n        left_tip: {:?},\n        right_tip: {:?},",
        s.robot.rail, s.robot.left_tip, s.robot.right_tip
    );
    // the scenario's own overrides, then the plan's (which include them)
    let mut limits: std::collections::BTreeMap<String, (f64, f64)> = std::collections::BTreeMap::new();
    for (joint, range) in &s.robot.joint_limits {
        let d = robot.dof_index(joint).expect("checked by the robot");
        limits.insert(
            joint.clone(),
            (range.lower.unwrap_or(robot.dofs[d].limits.lower), range.upper.unwrap_or(robot.dofs[d].limits.upper)),
        );
    }
    for lift in lifts {
        let d = robot.dof_index(&lift.joint).expect("a joint of the robot");
        let entry =
            limits.entry(lift.joint.clone()).or_insert((robot.dofs[d].limits.lower, robot.dofs[d].limits.upper));
        if lift.bound == "lower" { entry.0 = lift.to } else { entry.1 = lift.to }
    }
    if !limits.is_empty() {
        out.push_str(
            "        // limits the section needs lifted (the URDF's in the comments)\n        joint_limits: {\n",
        );
        for (joint, (lo, hi)) in &limits {
            let d = robot.dof_index(joint).expect("a joint");
            let l = robot.dofs[d].limits;
            let _ = writeln!(
                out,
                "            {joint:?}: (lower: {lo:?}, upper: {hi:?}), // URDF [{}, {}]",
                l.lower, l.upper
            );
        }
        out.push_str("        },\n");
    }
    out.push_str("    ),\n");
    let _ = writeln!(out, "    mode: Mode2,\n    rail_speed: {:?}, // m/s", s.rail_speed);
    let arm_names: Vec<&str> = robot.dofs.iter().filter(|d| d.arm.is_some()).map(|d| d.name.as_str()).collect();
    let _ = writeln!(
        out,
        "    // joint points ({}) in rad and m: each arm's S path on the face, turning points and the points between",
        arm_names.join(", ")
    );
    out.push_str("    trajectory: JointPoints(\n        points: [\n");
    for p in points {
        let values: Vec<String> = p.iter().map(|v| format!("{v:?}")).collect();
        let _ = writeln!(out, "            [{}],", values.join(", "));
    }
    out.push_str("        ],\n");
    let steps: Vec<String> = segment_steps.iter().map(|n| n.to_string()).collect();
    let _ = writeln!(out, "        segment_steps: [{}],", steps.join(", "));
    out.push_str("    ),\n");
    let _ = writeln!(
        out,
        "    // the right arm starts late so that only one head is in the overlap strip at a time\n    start_offsets: (left: 0.0, right: {start_offset:?}), // s"
    );
    out.push_str("    initial: (rail: 0.0, joints: None), // on the paths' first points\n");
    let c = &s.controller;
    let gains: Vec<String> = c.gains.iter().map(|g| format!("{g:?}")).collect();
    let _ = writeln!(
        out,
        "    controller: (\n        gains: [{}],\n        null_space: {:?},\n        null_space_gain: {:?},\n        damping: {:?},\n        jacobian_at: {:?},\n    ),",
        gains.join(", "),
        c.null_space,
        c.null_space_gain,
        c.damping,
        c.jacobian_at
    );
    let _ =
        writeln!(out, "    control_rate: {:?}, // Hz\n    physics_step: {:?}, // s", s.control_rate, s.physics_step);
    // the laneway: the section grown by the drum's reach beyond its inscribed ball and
    // the wall clearance, its floor below the machine's body
    let margin = (head.bounding - head.inscribed) + s.clearance.arm_wall;
    let body = lowest_body_point(robot);
    let laneway_floor = (floor - margin).min(body - s.clearance.arm_wall - 0.01);
    let wall_top = floor + spec.height - spec.arch_rise + if spec.arch_rise > 0.0 { 0.0 } else { margin };
    let _ = writeln!(
        out,
        "    // the section grown by {margin:.3} m (the drum beyond its inscribed radius, and the wall clearance), its floor under the machine\n    laneway: (\n        shape: {},\n        width: {:?},\n        wall_height: {:?},\n        arch_rise: {:?},\n        floor: {:?},\n        center_y: 0.0,\n    ),",
        if spec.arch_rise > 0.0 { "Arched" } else { "Rectangular" },
        spec.width + 2.0 * margin,
        wall_top - laneway_floor,
        if spec.arch_rise > 0.0 { spec.arch_rise + margin } else { 0.0 },
        laneway_floor
    );
    let _ = writeln!(out, "    clearance: (arm_arm: {:?}, arm_wall: {:?}),", s.clearance.arm_arm, s.clearance.arm_wall);
    out.push_str(")\n");
    out
}

/// The lowest point of the robot's collision shapes at the zero configuration (the
/// parts that do not move up or down: rail, platform), m.
fn lowest_body_point(robot: &Robot) -> f64 {
    let poses = crate::robot::kinematics::link_poses(robot, &vec![0.0; robot.ndofs()]);
    let mut low = f64::INFINITY;
    for (link, pose) in robot.links.iter().zip(&poses) {
        if link.arm.is_some() {
            continue;
        }
        for shape in &link.collisions {
            let at = pose * shape.origin;
            let extent = match shape.geometry {
                crate::robot::Geometry::Box { size } => {
                    let m = at.rotation.matrix();
                    0.5 * (m[(2, 0)].abs() * size.x + m[(2, 1)].abs() * size.y + m[(2, 2)].abs() * size.z)
                }
                crate::robot::Geometry::Cylinder { radius, length }
                | crate::robot::Geometry::Capsule { radius, length } => radius + 0.5 * length,
                crate::robot::Geometry::Sphere { radius } => radius,
            };
            low = low.min(at.translation.vector.z - extent);
        }
    }
    if low.is_finite() { low } else { 0.0 }
}

/// `path` relative to the folder of `target` where both are relative (or both absolute).
fn relative_to(path: &Path, target: &Path) -> std::path::PathBuf {
    let folder = target.parent().unwrap_or(Path::new(""));
    let (Ok(path), Ok(folder)) = (std::path::absolute(path), std::path::absolute(folder)) else {
        return path.to_path_buf();
    };
    let (p, f): (Vec<_>, Vec<_>) = (path.components().collect(), folder.components().collect());
    let common = p.iter().zip(&f).take_while(|(a, b)| a == b).count();
    let mut out = std::path::PathBuf::new();
    for _ in common..f.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_lifted_bound_rounded_outwards_still_holds_the_value() {
        let below = 3.6799999999999997_f64;
        assert_eq!((below * 1e4).floor() / 1e4, 3.68, "the plain rounding goes past it");
        assert!(super::outwards(below, -1.0) <= below && super::outwards(below, -1.0) > below - 2e-4);
        assert_eq!(super::outwards(3.68, -1.0), 3.68);
        let above = 5.8772_f64.next_up();
        assert!(super::outwards(above, 1.0) >= above && super::outwards(above, 1.0) < above + 2e-4);
    }

    use super::*;

    #[test]
    fn the_head_follows_the_walls_and_the_arch_a_radius_inside() {
        // semicircular arch of span 4 m springing at z = 1: circle centre z = 1, radius 2
        let outline = Outline { half: 2.0, r: 0.5, circle: Some((1.0, 2.0)) };
        assert_eq!(outline.outer(0.0), 1.5);
        assert_eq!(outline.outer(1.0), 1.5);
        // 1.5 m above the springing line the circle 0.5 m inside has |b| = 0
        assert!(outline.outer(2.5).abs() < 1e-12);
        assert!((outline.outer(2.2) - (1.5f64 * 1.5 - 1.2 * 1.2).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn an_s_path_alternates_its_ends_and_comes_back_up_its_outer_side() {
        let outline = Outline { half: 2.6, r: 0.5, circle: None };
        let path = s_path(&[3.0, 2.4, 1.8, 1.2], -0.25, Some(0.25), &outline, 1.0);
        let ends: Vec<(f64, f64)> = path.iter().map(|w| (w.b, w.z)).collect();
        assert_eq!(
            ends,
            [
                (2.1, 3.0),
                (-0.25, 3.0),
                (-0.25, 2.4),
                (2.1, 2.4),
                (2.1, 1.8),
                (-0.25, 1.8),
                (-0.25, 1.2),
                (2.1, 1.2),
                (2.1, 3.0)
            ]
        );
        assert!(path.iter().filter(|w| w.outer).all(|w| w.b == 2.1));
    }

    #[test]
    fn lifted_limits_are_rounded_outwards_to_a_ten_thousandth() {
        let robot = Robot::load(Path::new("urdf/dacr.urdf"), &crate::robot::RobotNames::default()).unwrap();
        let arm_dofs: Vec<usize> = (1..7).collect();
        let points = vec![vec![-1.60001, 0.5, 4.9000001, 0.2, 0.5, 4.5], vec![-1.0, 0.4, 4.5, 0.3, 0.2, 4.2]];
        let lifts = lifts(&robot, &arm_dofs, &points);
        assert_eq!(lifts.len(), 2, "{lifts:?}");
        assert_eq!((lifts[0].joint.as_str(), lifts[0].bound, lifts[0].to), ("left_yaw", "lower", -1.6001));
        assert_eq!((lifts[1].joint.as_str(), lifts[1].bound, lifts[1].to), ("left_boom", "upper", 4.9001));
        assert!((lifts[1].by() - 0.0201).abs() < 1e-12);
    }
}
