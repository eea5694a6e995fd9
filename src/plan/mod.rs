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
//!   left path's central reflection through the section's centre. Under an arch the
//!   left arm's way back goes over the whole arch to the top pass, so no rock is left
//!   under it between the passes' ends, then down it again to wait at its wall, clear
//!   of the right arm, which holds its last point while it does.
//! - **Checked by running** ([`checked`]): the scenario is run before it is written,
//!   with the cutting loads on unless `PlanSpec::loads` is off; a plan the controller
//!   cannot follow or whose loads overload a drive or a joint is slowed, rail and all
//!   (with the loads, from the drives' feed speed: [`feed_limit`]; one the loads throw
//!   off its path is first run again with J_R⁺ damped, [`DAMPING_UNDER_LOAD`]), one that
//!   leaves underbreak gets denser passes, one that collides is refused (see [`verify`]).
//! - **Joints**: each segment split into pieces of at most `via_spacing` along the
//!   face, each point solved by the arm's closed-form inverse kinematics. The arms rest
//!   at the turning points and pass the points between at an even rate, each segment
//!   timed in whole control steps so that no joint exceeds its velocity limit
//!   (`timing`).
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

mod path;
mod joints;
mod timing;
mod scenario_file;
mod verify;
mod feed;
mod sump;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::io::error::ScenarioError;
use crate::robot::ik::{ArmGeometry, NotYawPitchBoom};
use crate::robot::{Arm, Robot};
use crate::scenario::{ScenarioFile, SumpSpec};
use crate::sim::trajectory::{ArmPath, point_times};
use crate::workspace::section::HeadSize;
pub use feed::{FeedLimit, feed_limit};
use joints::{best_face, lifts, lowest_reach, out_of_reach, solve_all};
use path::{Outline, Waypoint, pieces, s_path, sign_of, subdivide};
use scenario_file::scenario_text;
pub use sump::{START_CLEARANCE, SUMP_POWER_SHARE, sump_for};
use timing::{build, conflict_free, distances, heads_per_step};
use verify::verify_at;
pub use verify::{
    CHECK_PHYSICS_STEP, Fault, MAX_CONVERGENCE_STEP, MAX_TRACKING_ERROR_M, PLANNED_MAX_PHYSICS_STEP, SLOW_TIMING,
    Verdict, check_physics_step, planned_physics_step, underbreak_limit, verify,
};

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
    /// Each segment lasts this many times the least time its joints' velocity limits
    /// allow, and the rail advances as much slower, so a cycle cuts as deep (default: 1;
    /// [`checked`] slows a plan the controller cannot follow).
    pub slowdown: f64,
    /// Whether the written scenario has the cutting loads on (`loads: true`), and the plan
    /// is slowed until its drives and joints carry them (default: true).
    pub loads: bool,
    /// The sump runs this many times slower than its estimate ([`sump_for`]; default: 1;
    /// [`checked`] slows a sump whose loads overload it).
    pub sump_slowdown: f64,
    /// With the loads on: the written scenario runs the path at this timing with the feed
    /// governor on ([`GOVERNOR`]), which sets the feed in the run, and [`checked`] tries it
    /// first (default: true; false: the fixed timings of `--fixed-timing`).
    pub governed: bool,
}

/// The feed governor a governed plan is written with: the drums' power held to 0.8 and
/// the joints' efforts to 0.7 of their limits (below the governor's defaults: single
/// physics steps rise above what its look-ahead foresees), its clock as slow as
/// [`MAX_SLOWDOWN`] allows, both arms on one clock (the relative path holds), no guard
/// (the plan's run shows it collision-free).
pub const GOVERNOR: &str = "(governor: Some((rate_min: 0.0033333333333333335, power_set_point: 0.8, effort_set_point: 0.7)), guard: None, clocks: Shared)";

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
            slowdown: 1.0,
            loads: true,
            sump_slowdown: 1.0,
            governed: true,
        }
    }
}

/// Why a section cannot be planned.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{what} is {value}{unit}: {fix}")]
    BadSection { what: &'static str, value: f64, unit: &'static str, fix: String },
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
    #[error("the plan was run before it was written and does not hold: {tried}{advice}")]
    Refused { tried: String, advice: String },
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
    /// The points the arms rest at (the S path's turning points); they pass the others.
    pub stops: Vec<usize>,
    pub lifts: Vec<Lift>,
    /// The right arm's start offset, s.
    pub start_offset: f64,
    /// One arm's path, s.
    pub path_duration: f64,
    /// The whole cycle, the sump included, s.
    pub cycle_duration: f64,
    /// The physics step the file is written with, s ([`planned_physics_step`]).
    pub physics_step: f64,
    /// The physics step its check runs at, s ([`check_physics_step`]).
    pub check_step: f64,
    /// The rail's sump of the drums into the face before the cycle.
    pub sump: Option<SumpSpec>,
    /// Smallest distance of the head centres over the cycle, m.
    pub min_head_distance: f64,
    /// Largest distance of a head centre from the face plane over the cycle, m.
    pub max_face_deviation: f64,
    /// Whether each arm trims its outer side on the way back (see `plan`).
    pub trimmed: bool,
    /// The scenario file's text.
    pub scenario_text: String,
}

/// Slowdowns [`checked`] tries, in order, on a plan the controller cannot follow or whose
/// loads overload it: factors on the arms' fastest timing, or with the loads on, on the
/// timing at which the heads' peak feed is the drives' ([`feed_limit`]).
pub const SLOWDOWNS: [f64; 7] = [1.0, 1.25, 1.5, 2.0, 3.0, 4.0, 6.0];

/// The damping λ of J_R⁺ (Eq. 10) a loaded plan is run with once the loads throw the
/// controller off its path. Planned cycles pass near J_R's singular configurations (on the
/// 5.2 x 4 m arched plan, the right head crossing the middle of the floor pass while the
/// left comes down its wall: σ_min below 0.002); there the default 0.05 lets the
/// pseudo-inverse answer the loads' small push with large joint rates, which drove the left
/// pitch into its limit and the heads 0.9 m off their relative path. At 0.2 the same cycle
/// holds within 1.4 mm.
pub const DAMPING_UNDER_LOAD: f64 = 0.2;

/// The slowest timing a plan may have: 300 times the arms' fastest.
pub const MAX_SLOWDOWN: f64 = 300.0;

/// The slowest a sump may be made against its estimate ([`sump_for`]): 16 times.
pub const MAX_SUMP_SLOWDOWN: f64 = 16.0;

/// Pass margins [`checked`] tries, in order, on a plan that leaves underbreak: denser passes.
pub const PASS_MARGINS: [f64; 3] = [0.1, 0.25, 0.4];

/// A plan that was run and holds, with the runs that did not.
#[derive(Clone, Debug)]
pub struct Checked {
    pub plan: Plan,
    pub verdict: Verdict,
    /// The plans tried before it, in order.
    pub attempts: Vec<Attempt>,
    /// With the loads on: the feed the drives allow, which set the first slowdown tried.
    pub feed: Option<FeedLimit>,
}

/// One plan that was run and did not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Attempt {
    pub slowdown: f64,
    pub pass_margin: f64,
    /// The physics step it was run at, s.
    pub physics_step: f64,
    /// The damping λ of the controller's pseudo-inverse.
    pub damping: f64,
    /// How many times slower than its estimate the sump was.
    pub sump_slowdown: f64,
    /// Whether the feed governor set its feed.
    pub governed: bool,
    pub faults: Vec<Fault>,
}

impl std::fmt::Display for Attempt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let faults: Vec<String> = self.faults.iter().map(|x| x.to_string()).collect();
        let sump =
            if self.sump_slowdown > 1.0 { format!(", the sump slowed {}x", self.sump_slowdown) } else { String::new() };
        let timing = if self.governed { "governed" } else { "slowdown" };
        write!(
            f,
            "{timing} {} and pass margin {} (at a {} s physics step, damping {}{sump}): {}",
            self.slowdown,
            self.pass_margin,
            self.physics_step,
            self.damping,
            faults.join("; ")
        )
    }
}

/// Plans the cycle and runs it before it is written. A governed plan (`spec.governed`, the
/// loads on) is the path at `spec.slowdown` (1: the arms' fastest timing) with the feed
/// governor on ([`GOVERNOR`]): one run, at its own physics step, shows it holds. One that
/// does not, and a plan at fixed timings (`governed: false`), go as follows.
///
/// A plan at fixed timings the controller cannot follow,
/// or whose cutting loads overload a drive or a joint (and so may throw the heads into each
/// other or a wall), is slowed ([`SLOWDOWNS`]; with the
/// loads on, from the timing at which the heads' peak feed is the drives' feed speed in
/// the strongest rock, [`feed_limit`]), one that leaves underbreak gets denser passes
/// ([`PASS_MARGINS`]); one that collides, or still fails when both are spent (or the
/// slowed cycle outruns the rail), is refused with each run's reason.
///
/// Each candidate is written at the physics step its timing needs ([`planned_physics_step`]:
/// the base's, 10 ms by default, or its check's where that is longer) and checked at the
/// check's ([`check_physics_step`]). With the loads on and the file's step the longer, it
/// runs at both side by side: an overloaded or lagging cycle is slowed on the cheaper run's
/// word (the check is then stopped), the written one holds at the check's step. A loaded
/// run that loses its path is first run again at the same timing with the pseudo-inverse
/// damped to [`DAMPING_UNDER_LOAD`], which every later run and the written file keep.
pub fn checked(base: &ScenarioFile, robot: &Robot, spec: &PlanSpec, target: &Path) -> Result<Checked, PlanError> {
    checked_reporting(base, robot, spec, target, &mut |_| {})
}

/// [`checked`], saying before each run what it runs (for a progress line).
pub fn checked_reporting(
    base: &ScenarioFile,
    robot: &Robot,
    spec: &PlanSpec,
    target: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<Checked, PlanError> {
    // a governed plan: the path at its timing, the governor setting the feed in one run;
    // one that does not hold is planned at fixed timings, as `--fixed-timing` plans it
    // (a run the loads throw off its path is run again with the pseudo-inverse damped, as
    // at fixed timings)
    let mut tried: Vec<Attempt> = Vec::new();
    let mut damping = base.scenario.controller.damping;
    if spec.loads && spec.governed {
        loop {
            let mut damped = base.clone();
            damped.scenario.controller.damping = damping;
            let plan = plan(&damped, robot, spec, target)?;
            let what = format!("governed, pass margin {}, damping {damping}", spec.pass_margin);
            let verdict = judge(&plan, target, true, &what, progress)?;
            if verdict.faults.is_empty() {
                return Ok(Checked { plan, verdict, attempts: tried, feed: None });
            }
            let lost = verdict.faults.iter().any(|f| matches!(f, Fault::Tracking { .. }));
            tried.push(Attempt {
                slowdown: spec.slowdown,
                pass_margin: spec.pass_margin,
                physics_step: verdict.summary.physics_step_s,
                damping,
                sump_slowdown: spec.sump_slowdown,
                governed: true,
                faults: verdict.faults,
            });
            if !(lost && damping < DAMPING_UNDER_LOAD) {
                break;
            }
            damping = DAMPING_UNDER_LOAD;
        }
    }
    let fixed = PlanSpec { governed: false, ..spec.clone() };
    let mut checked = fixed_timings(base, robot, &fixed, target, progress, &tried)?;
    tried.append(&mut checked.attempts);
    checked.attempts = tried;
    Ok(checked)
}

/// [`checked_reporting`] at fixed timings: the ladder of slowed timings and denser passes;
/// `tried`, the runs before it, for the refusal's reasons.
fn fixed_timings(
    base: &ScenarioFile,
    robot: &Robot,
    spec: &PlanSpec,
    target: &Path,
    progress: &mut dyn FnMut(&str),
    tried: &[Attempt],
) -> Result<Checked, PlanError> {
    let feed = if spec.loads {
        let draft = plan(base, robot, spec, target)?;
        feed_limit(&build(&draft.scenario_text, target)?, spec.slowdown)
    } else {
        None
    };
    let first = feed.as_ref().map_or(spec.slowdown, |f| f.slowdown.max(spec.slowdown));
    let margins: Vec<f64> =
        std::iter::once(spec.pass_margin).chain(PASS_MARGINS.into_iter().filter(|&m| m > spec.pass_margin)).collect();
    let mut attempts: Vec<Attempt> = Vec::new();
    let mut advice = String::new();
    let (mut from, mut passes, mut underbreak) = (0, None, None);
    // the pseudo-inverse's damping, raised for good once the loads throw the controller off
    let mut damping = base.scenario.controller.damping;
    // the sump's slowdown, raised for good once its loads overload a drive or a joint
    let mut sump_slowdown = spec.sump_slowdown;
    let damped_base = |damping: f64| {
        let mut file = base.clone();
        file.scenario.controller.damping = damping;
        file
    };
    'margins: for (m, &pass_margin) in margins.iter().enumerate() {
        // a plan slowed for the controller stays slowed with denser passes
        let mut k = from;
        while k < SLOWDOWNS.len() {
            let factor = SLOWDOWNS[k];
            let first_of_margin = k == from && attempts.last().is_none_or(|a| a.damping == damping);
            from = k;
            k += 1;
            // whole hundredths, so the file says what was run
            let slowdown = ((first * factor) * 100.0).round() / 100.0;
            if slowdown > MAX_SLOWDOWN && !attempts.is_empty() {
                advice = format!("; slowed to the most a plan may be ({MAX_SLOWDOWN} x), it still does not hold");
                break 'margins;
            }
            let spec = PlanSpec { pass_margin, slowdown: slowdown.min(MAX_SLOWDOWN), sump_slowdown, ..spec.clone() };
            let base = &damped_base(damping);
            let plan = match plan(base, robot, &spec, target) {
                Err(PlanError::RailTooShort { .. }) if !attempts.is_empty() => {
                    advice = "; the cycle with denser passes outruns the rail".into();
                    break 'margins;
                }
                other => other?,
            };
            // a denser margin that gives as many passes as the last run is the same plan
            if m > 0 && first_of_margin && passes == Some(plan.levels.len()) {
                continue 'margins;
            }
            passes = Some(plan.levels.len());
            let what = |slowdown: f64| {
                let sump =
                    if sump_slowdown > 1.0 { format!(", the sump slowed {sump_slowdown}x") } else { String::new() };
                format!("slowed {slowdown}x, pass margin {pass_margin}, damping {damping}{sump}")
            };
            let verdict = judge(&plan, target, spec.loads, &what(slowdown), progress)?;
            if verdict.faults.is_empty() {
                // with the loads the ladder's steps cost excavation rate: once, the timing
                // halfway (geometrically) between the faster one that failed for want of
                // time and this one
                let faster = attempts.last().filter(|a| {
                    spec.loads
                        && a.pass_margin == pass_margin
                        && a.damping == damping
                        && a.sump_slowdown == sump_slowdown
                        && a.slowdown < spec.slowdown
                        && a.faults.iter().any(Fault::mended_by_time)
                        && !a.faults.iter().any(|f| matches!(f, Fault::Failed { .. }))
                });
                let between = faster
                    .map(|a| (a.slowdown, ((a.slowdown * spec.slowdown).sqrt() * 100.0).round() / 100.0))
                    .filter(|&(lo, mid)| mid > lo + 0.005 && mid < spec.slowdown - 0.005);
                if let Some((_, mid)) = between {
                    let spec = PlanSpec { slowdown: mid, ..spec.clone() };
                    // (a quicker timing that does not plan, say one whose cycle outruns the
                    // rail, is no way out: the one that held is written)
                    if let Ok(quicker) = self::plan(base, robot, &spec, target) {
                        let quick = judge(&quicker, target, spec.loads, &what(mid), progress)?;
                        if quick.faults.is_empty() {
                            return Ok(Checked { plan: quicker, verdict: quick, attempts, feed });
                        }
                        let physics_step = quick.summary.physics_step_s;
                        attempts.push(Attempt {
                            slowdown: mid,
                            pass_margin,
                            physics_step,
                            damping,
                            sump_slowdown,
                            governed: false,
                            faults: quick.faults,
                        });
                    }
                }
                return Ok(Checked { plan, verdict, attempts, feed });
            }
            let faults = verdict.faults.clone();
            let physics_step = verdict.summary.physics_step_s;
            attempts.push(Attempt {
                slowdown: spec.slowdown,
                pass_margin,
                physics_step,
                damping,
                sump_slowdown,
                governed: false,
                faults,
            });
            let faults = &attempts.last().expect("just pushed").faults;
            // the loads threw the controller off its path: the same timing with a pseudo-
            // inverse damped enough not to chase J_R's near-singular directions
            // the loads overloaded the sump: the same timing with the sump slower
            let in_sump = faults.iter().any(|f| matches!(f, Fault::Overload { in_sump: true, .. }));
            if spec.loads && in_sump && sump_slowdown < MAX_SUMP_SLOWDOWN {
                sump_slowdown *= 2.0;
                k -= 1;
                continue;
            }
            let lost = faults.iter().any(|f| matches!(f, Fault::Tracking { .. }));
            if spec.loads && lost && damping < DAMPING_UNDER_LOAD {
                damping = DAMPING_UNDER_LOAD;
                k -= 1;
                continue;
            }
            if faults.iter().any(|f| matches!(f, Fault::Failed { .. })) {
                advice = "; a run that fails is not mended by time or passes".into();
                break 'margins;
            }
            // (a collision of heads the loads threw off their path is the overload's: slower, it may not come)
            let overloaded = faults.iter().any(|f| matches!(f, Fault::Overload { .. }));
            if !overloaded && faults.iter().any(|f| matches!(f, Fault::Collision { .. })) {
                advice = "; a plan that collides is not mended by time or passes".into();
                break 'margins;
            }
            if !faults.iter().any(Fault::mended_by_time) {
                break;
            }
        }
        let last = &attempts.last().expect("one run at least").faults;
        let Some(left) = last.iter().find_map(|f| match f {
            // (a run that cuts nothing open leaves the whole section)
            Fault::Underbreak { largest, .. } => Some(largest.unwrap_or(f64::INFINITY)),
            _ => None,
        }) else {
            advice = if last.iter().any(|f| matches!(f, Fault::Overload { .. })) {
                "; slowed to the most it may be, its cutting loads still overload it (give a softer rock or stronger drives, or plan with --no-loads)"
            } else {
                "; slowed to the most it may be, the controller still cannot follow it"
            }
            .into();
            break;
        };
        advice = if last.iter().any(Fault::mended_by_time) {
            "; slowed to the most it may be the controller still cannot follow it, and the passes leave rock between their ends"
        } else {
            "; denser passes (pass margins up to 0.4) do not take the rock the S path leaves between the passes' ends"
        }
        .into();
        // denser passes that leave as much are no way out
        if underbreak.is_some_and(|before: f64| left > before - 0.005) {
            break;
        }
        underbreak = Some(left);
    }
    let tried: Vec<String> = tried.iter().chain(&attempts).map(|a| a.to_string()).collect();
    Err(PlanError::Refused { tried: tried.join(" | "), advice })
}

/// Sets its flag when dropped: a run side by side is told to stop however its partner ends.
struct StopOnDrop<'a>(&'a AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Runs a candidate plan and judges it, saying first what it runs (`what`). With the
/// loads on and a file's step longer than its check's, it runs at both side by side: the
/// check's verdict counts only where the cheaper run holds.
fn judge(
    plan: &Plan,
    target: &Path,
    loads: bool,
    what: &str,
    progress: &mut dyn FnMut(&str),
) -> Result<Verdict, ScenarioError> {
    let seconds = format!("a {:.1} s cycle", plan.cycle_duration);
    let never = AtomicBool::new(false);
    let (file_step, check_step) = (plan.physics_step, plan.check_step);
    let run = |fine: bool, stop: &AtomicBool| {
        let step = if fine { Some(check_step) } else { None };
        verify_at(&plan.scenario_text, target, (plan.head.inscribed, plan.spacing), step, stop)
    };
    if !loads || file_step <= check_step * (1.0 + 1e-12) {
        let step = file_step.min(check_step);
        progress(&format!("running the plan {what}: {seconds} at a {step} s physics step"));
        return run(true, &never);
    }
    // the check's run side by side with the cheaper one: its verdict stands only where the
    // cheaper run holds (it is given up where that fails), so this gives what one after the
    // other gives, in the time of the longer
    progress(&format!(
        "running the plan {what}: {seconds} at a {file_step} s and at a {check_step} s physics step, side by side"
    ));
    let stop = AtomicBool::new(false);
    let (verdict, checked) = std::thread::scope(|scope| {
        let fine = scope.spawn(|| run(true, &stop));
        // the check is given up unless the cheaper run returns and holds (a panic included)
        let give_up = StopOnDrop(&stop);
        let verdict = run(false, &never);
        if verdict.as_ref().is_ok_and(|v| v.faults.is_empty()) {
            std::mem::forget(give_up);
        }
        (verdict, fine.join())
    });
    let verdict = verdict?;
    if !verdict.faults.is_empty() {
        return Ok(verdict);
    }
    match checked {
        Ok(checked) => checked,
        Err(panic) => std::panic::resume_unwind(panic),
    }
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
    // a slowed plan advances the rail as much a cycle: the drums cut as deep as before;
    // and it is written at the physics step its timing needs
    let period = 1.0 / base.scenario.control_rate;
    let physics_step = planned_physics_step(base.scenario.physics_step, spec.slowdown, period);
    let slowed;
    let base = if spec.slowdown == 1.0 && physics_step == base.scenario.physics_step {
        base
    } else {
        let mut file = base.clone();
        file.scenario.rail_speed /= spec.slowdown;
        file.scenario.physics_step = physics_step;
        slowed = file;
        &slowed
    };
    let head = HeadSize::of(robot);
    if head.inscribed <= 0.0 {
        return Err(PlanError::NoHead);
    }
    let r = head.inscribed;
    let geometry = [ArmGeometry::of(robot, Arm::Left)?, ArmGeometry::of(robot, Arm::Right)?];

    // placement, passes and each arm's way points
    let passes = Passes::of(robot, &geometry[0], spec, r)?;
    let way = way_points(&passes, spec, trim);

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
    let turns: Vec<bool> = (0..points.len()).map(|k| way[0][k].turn || way[1][k].turn).collect();
    let (segment_steps, stops) = timing(robot, &arm_dofs, &points, &turns, period / spec.slowdown);

    // the rail must be able to advance through the sump and the whole cycle (it starts at 0)
    let rail_fits = |cycle: f64, sump: f64| {
        let speed = base.scenario.rail_speed;
        let room = robot.dofs[robot.rail].limits.upper;
        let advance = sump + speed * cycle;
        if advance > room + 1e-9 { Err(PlanError::RailTooShort { cycle, advance, speed, room }) } else { Ok(()) }
    };
    let path_seconds = segment_steps.iter().map(|&s| s as f64).sum::<f64>() * period;
    rail_fits(path_seconds, 0.0)?;

    // the right arm's start: the fewest control steps that keep the heads apart
    let floor = passes.floor;
    // the underbreak the passes may leave, as the check judges it, up to the next millimetre
    let cell = base.scenario.rock.as_ref().map_or(crate::scenario::RockSpec::default().cell, |rock| rock.cell);
    let tolerance = (underbreak_limit(head.inscribed, passes.spacing, cell) * 1e3).ceil() / 1e3;
    let draft = |offset: f64, sump: Option<SumpSpec>| {
        let timing = (&points[..], &segment_steps[..], &stops[..]);
        scenario_text(base, robot, spec, target, timing, &lifts, (offset, sump), floor, face, tolerance)
    };
    let model = build(&draft(0.0, None), target)?;
    let heads = heads_per_step(&model);
    let clearance = 2.0 * head.bounding + base.scenario.clearance.arm_arm;
    let strip = 0.5 * spec.overlap + r;
    let n = heads[0].len();
    let delay =
        (0..=n).find(|&d| conflict_free(&heads, d, strip, clearance)).ok_or(PlanError::TooNarrow { clearance })?;
    let start_offset = delay as f64 * period;
    // the drums start clear of the face and the rail sumps them in
    let sump = sump_for(&model, face, spec.sump_slowdown);
    rail_fits(path_seconds + start_offset, sump.map_or(0.0, |s| s.depth))?;
    let text = draft(start_offset, sump);
    let model = build(&text, target)?;
    let (min_head_distance, max_face_deviation) = distances(&model, face);
    // a governed plan: the same path and timing, the feed governor on in its run
    let governed = spec.loads && spec.governed;
    let text = if governed { with_governor(&text) } else { text };
    let path_duration = segment_steps.iter().map(|&s| s as f64).sum::<f64>() * period;
    Ok(Plan {
        spec: spec.clone(),
        floor,
        face,
        head,
        levels: passes.levels,
        spacing: passes.spacing,
        paths: way.map(|p| p.iter().map(|w| [w.b, w.z]).collect()),
        points,
        segment_steps,
        stops,
        lifts,
        start_offset,
        path_duration,
        cycle_duration: model.duration(),
        physics_step,
        // a governed plan is checked at its own step: the governor holds the drums at the
        // drives' limits, and its figures hold at 10 ms and 20 ms alike (docs/plan.md)
        check_step: if governed { physics_step } else { check_physics_step(spec.slowdown, period) },
        sump,
        min_head_distance,
        max_face_deviation,
        trimmed: trim,
        scenario_text: text,
    })
}

/// A planned scenario's text with the feed governor on ([`GOVERNOR`]), before its last `)`.
fn with_governor(text: &str) -> String {
    let body = text.trim_end().strip_suffix(')').unwrap_or(text);
    format!(
        "{body}    // the feed governor sets the feed in the run: the drums at their drives' power\n    supervisor: {GOVERNOR},\n)\n"
    )
}

/// Where the section sits and the heights of its passes.
struct Passes {
    /// Floor of the section, z in B, m.
    floor: f64,
    outline: Outline,
    /// Pass heights of the left arm, top first, m.
    levels: Vec<f64>,
    spacing: f64,
}

impl Passes {
    /// The section placed on the machine (floor at the lowest reach minus the head radius
    /// `r` unless given), and an even number of passes spaced evenly by at most
    /// (1 − margin) × 2r, bounded before anything is allocated.
    fn of(robot: &Robot, left: &ArmGeometry, spec: &PlanSpec, r: f64) -> Result<Passes, PlanError> {
        let floor = spec.floor.unwrap_or_else(|| lowest_reach(robot, left) - r);
        let outline = {
            let wall_top = floor + spec.height - spec.arch_rise;
            let circle = (spec.arch_rise > 0.0).then(|| {
                let radius =
                    (0.25 * spec.width * spec.width + spec.arch_rise * spec.arch_rise) / (2.0 * spec.arch_rise);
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
        Ok(Passes { floor, outline, levels, spacing })
    }
}

/// Each arm's way points: the left's levels top down, the right's bottom up, mirrored;
/// each segment cut into the same number of pieces for both arms.
fn way_points(passes: &Passes, spec: &PlanSpec, trim: bool) -> [Vec<Waypoint>; 2] {
    let Passes { outline, levels, .. } = passes;
    let inner = -0.5 * spec.overlap;
    let paths = [0, 1].map(|arm| {
        let (sign, order): (f64, Vec<f64>) =
            if arm == 0 { (1.0, levels.clone()) } else { (-1.0, levels.iter().rev().copied().collect()) };
        s_path(&order, inner, trim.then_some(0.5 * spec.overlap), outline, sign)
    });
    // the arms' paths turn together: one that ends sooner holds its last point
    let longest = paths[0].len().max(paths[1].len());
    let paths = paths.map(|mut p| {
        let last = p.last().expect("a pass at least").clone();
        p.resize(longest, Waypoint { label: format!("{}, held", last.label), ..last });
        p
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
    paths.each_ref().map(|p| subdivide(p, &counts, outline, inner, sign_of(p)))
}

/// Control steps of each segment (whole steps of `period`, the control period over the
/// plan's slowdown), and the points the arms rest at: the turning points (`turns`), the
/// ends and the ends of segments shorter than [`MIN_PASSING_STEPS`]. Between them the
/// arms pass the points ([`sim::trajectory::Passing`](crate::sim::trajectory::Passing)), so a pass is cut at an even feed. Each segment
/// first gets the time its slowest joint needs at its velocity limit, then, until no
/// joint's rate anywhere on the path exceeds its limit ([`ArmPath::peak_rates`]), each segment
/// where one does is lengthened by that ratio (a segment from rest to a pass's speed
/// peaks at 1.51 × its mean rate, a quintic between two rests at 1.875 ×). Where every
/// point is a stop, or should that not settle, each segment lasts 1.875 × its slowest
/// joint's time, the quintic's peak rate over its mean.
fn timing(
    robot: &Robot,
    arm_dofs: &[usize],
    points: &[Vec<f64>],
    turns: &[bool],
    period: f64,
) -> (Vec<u32>, Vec<usize>) {
    let limits: Vec<f64> = arm_dofs.iter().map(|&d| robot.dofs[d].limits.velocity).collect();
    let slowest: Vec<f64> = points
        .windows(2)
        .map(|w| (0..limits.len()).map(|i| (w[1][i] - w[0][i]).abs() / limits[i]).fold(0.0, f64::max))
        .collect();
    let whole = |seconds: f64| ((seconds / period - 1e-9).ceil() as u32).max(1);
    let last = points.len() - 1;
    let at_rest = || (slowest.iter().map(|&t| whole(QUINTIC_PEAK * t)).collect(), (0..=last).collect());
    let mut steps: Vec<u32> = slowest.iter().map(|&t| whole(t)).collect();
    // a point is passed only between segments long enough for whole steps to keep their
    // rates even
    let short = |k: usize| steps[k] < MIN_PASSING_STEPS;
    let stops: Vec<usize> =
        (0..=last).filter(|&k| k == 0 || k == last || turns[k] || short(k - 1) || short(k)).collect();
    if stops.len() == points.len() {
        return at_rest();
    }
    for _ in 0..MAX_TIMING_ROUNDS {
        let peaks = ArmPath::joint_points(point_times(&steps, period), points.to_vec(), Some(&stops)).peak_rates();
        let mut settled = true;
        for (n, peak) in steps.iter_mut().zip(&peaks) {
            let over = peak.iter().zip(&limits).map(|(p, l)| p / l).fold(0.0, f64::max);
            if over > 1.0 + 1e-9 {
                *n = (*n + 1).max(((*n as f64) * over - 1e-9).ceil() as u32);
                settled = false;
            }
        }
        if settled {
            return (steps, stops);
        }
    }
    at_rest()
}

/// Rounds of [`timing`] before it gives up passing points.
const MAX_TIMING_ROUNDS: usize = 100;

/// Fewest control steps of the segments either side of a point the arms pass: in whole
/// steps, a segment's time is then within 10 % of its share, and so is its pace. (At the
/// arms' fastest timing a piece lasts 2–6 steps; there, passing the points would make
/// the pace jump by up to half from one piece to the next, so the arms rest at every
/// point, as the quintic of Sec. 5.2.)
const MIN_PASSING_STEPS: u32 = 10;

/// Most joint points a plan may have (each is solved at every candidate face).
pub const MAX_JOINT_POINTS: usize = 10_000;

/// Most a joint range may be widened: prismatic joints by metres, revolute by radians.
pub const MAX_LIFT: (f64, f64) = (10.0, std::f64::consts::PI);

/// Finest via spacing, m.
pub const MIN_VIA_SPACING: f64 = 0.01;

/// The plan's inputs checked before anything is planned or any file looked at: each range
/// error states its limit.
pub fn check(spec: &PlanSpec) -> Result<(), PlanError> {
    let bad = |what, value, unit, fix: String| Err(PlanError::BadSection { what, value, unit, fix });
    let metres = |what, value, fix: String| bad(what, value, " m", fix);
    if !(spec.width > 0.0 && spec.width.is_finite()) {
        return metres("the width", spec.width, "give a positive width".into());
    }
    if !(spec.height > 0.0 && spec.height.is_finite()) {
        return metres("the height", spec.height, "give a positive height".into());
    }
    if !(spec.arch_rise >= 0.0 && spec.arch_rise <= 0.5 * spec.width && spec.arch_rise < spec.height) {
        let most = (0.5 * spec.width).min(spec.height);
        let below = if spec.height <= 0.5 * spec.width { "below" } else { "at most" };
        let fix = format!(
            "give a rise {below} {most} m for a {} x {} m section (at most half the width, below the height)",
            spec.width, spec.height
        );
        return metres("the arch rise", spec.arch_rise, fix);
    }
    if !(spec.overlap >= 0.0 && spec.overlap < spec.width) {
        let fix = format!("give a strip from 0 to below the section's {} m width", spec.width);
        return metres("the overlap", spec.overlap, fix);
    }
    for (what, value) in [("the floor", spec.floor), ("the face", spec.face)] {
        if let Some(v) = value.filter(|v| !v.is_finite()) {
            return metres(what, v, "give a finite position in the base frame".into());
        }
    }
    if spec.via_spacing.is_nan() || spec.via_spacing < MIN_VIA_SPACING {
        return metres("the via spacing", spec.via_spacing, format!("give at least {MIN_VIA_SPACING} m"));
    }
    if !(0.0..=MAX_LIFT.0).contains(&spec.max_lift_length) {
        let fix = format!("give 0 to {} m", MAX_LIFT.0);
        return metres("the most a prismatic joint may be lifted", spec.max_lift_length, fix);
    }
    if !(0.0..=MAX_LIFT.1).contains(&spec.max_lift_angle) {
        return Err(PlanError::BadLiftAngle { value: spec.max_lift_angle.to_degrees() });
    }
    if !(1.0..=MAX_SLOWDOWN).contains(&spec.slowdown) {
        return bad("the slowdown", spec.slowdown, "", format!("give 1 to {MAX_SLOWDOWN}"));
    }
    if !(0.0..0.9).contains(&spec.pass_margin) {
        return bad("the pass margin", spec.pass_margin, "", "give 0 to below 0.9".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lifted_bound_rounded_outwards_still_holds_the_value() {
        let below = 3.6799999999999997_f64;
        assert_eq!((below * 1e4).floor() / 1e4, 3.68, "the plain rounding goes past it");
        assert!(joints::outwards(below, -1.0) <= below && joints::outwards(below, -1.0) > below - 2e-4);
        assert_eq!(joints::outwards(3.68, -1.0), 3.68);
        let above = 5.8772_f64.next_up();
        assert!(joints::outwards(above, 1.0) >= above && joints::outwards(above, 1.0) < above + 2e-4);
    }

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
        let lifts = joints::lifts(&robot, &arm_dofs, &points);
        assert_eq!(lifts.len(), 2, "{lifts:?}");
        assert_eq!((lifts[0].joint.as_str(), lifts[0].bound, lifts[0].to), ("left_yaw", "lower", -1.6001));
        assert_eq!((lifts[1].joint.as_str(), lifts[1].bound, lifts[1].to), ("left_boom", "upper", 4.9001));
        assert!((lifts[1].by() - 0.0201).abs() < 1e-12);
    }
}
