//! (a drafted plan's scenario text) ⇒ `Verdict`: the plan run as `dacr scenario` would run
//! it (co-simulation, monitor, rock), and what, if anything, it fails.
//!
//! A plan holds when its run completes with no collision, the controller follows it (the
//! relative position converged within [`MAX_CONVERGENCE_STEP`] control steps and |e_p| at most
//! [`MAX_TRACKING_ERROR_M`] from step 100 on) and, with a rock, it leaves no underbreak thicker
//! than the cusp its passes leave (see [`underbreak_limit`]); with the cutting loads on, no
//! drive asked for more than its power and no joint reached its effort limit. The planner's
//! check runs at the physics step the plan's timing needs ([`check_physics_step`]), whatever
//! the written file's: at the default 10 ms the fastest planned cycle's |e_p| reads up to a
//! quarter low (docs/performance.md). [`verify`], which does not know the timing, runs at
//! [`CHECK_PHYSICS_STEP`].

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::io::error::ScenarioError;
use crate::output::summary::Summary;
use crate::scenario::Scenario;
use crate::sim::loads::Overload;
use crate::sim::model::Model;
use crate::sim::run::{Outcome, run_while};

/// The control step by which the relative position must have converged (the report's).
pub const MAX_CONVERGENCE_STEP: usize = crate::output::report::CONVERGENCE_WITHIN_STEPS as usize;

/// The largest |e_p| a followed plan may show from control step 100 on, m (the
/// convergence threshold).
pub const MAX_TRACKING_ERROR_M: f64 = crate::output::summary::CONVERGENCE_THRESHOLD_M;

/// The physics step the check runs at for a plan slowed less than [`SLOW_TIMING`], s: the
/// cheapest whose figures agree with a 1 ms run's within 1 mm on the planned 5.2 x 4 m
/// cycle at its fastest timing (docs/performance.md).
pub const CHECK_PHYSICS_STEP: f64 = 0.0025;

/// The physics step a plan slowed at least [`SLOW_TIMING`] times is checked and written
/// at, s: the longest whose figures agree with a 1 ms run's on the loaded 5.2 x 4 m plans
/// slowed 24.79x and 88.55x (docs/performance.md, "The loaded plan's physics step").
pub const PLANNED_MAX_PHYSICS_STEP: f64 = 0.02;

/// The least slowdown the longer step [`PLANNED_MAX_PHYSICS_STEP`] was found to hold at.
/// At 6.61x the drives' peak efforts hold at no step: the steps of the rate command
/// between control periods, met within one physics step, read higher the shorter the step.
pub const SLOW_TIMING: f64 = 24.79;

/// The physics step the check of a plan slowed `slowdown` times runs at, s, for a control
/// `period`, a whole fraction of it: [`PLANNED_MAX_PHYSICS_STEP`] for a plan slowed at
/// least [`SLOW_TIMING`] times, [`CHECK_PHYSICS_STEP`] for a faster one.
pub fn check_physics_step(slowdown: f64, period: f64) -> f64 {
    let bound = if slowdown >= SLOW_TIMING { PLANNED_MAX_PHYSICS_STEP } else { CHECK_PHYSICS_STEP };
    whole_step(period, bound)
}

/// The physics step a plan slowed `slowdown` times is written with, s: the base
/// scenario's `base_step`; for a plan slowed at least [`SLOW_TIMING`] times, its check's
/// step where that is longer (the cheapest step its figures hold at, so its check is the
/// file's own run).
pub fn planned_physics_step(base_step: f64, slowdown: f64, period: f64) -> f64 {
    let check = check_physics_step(slowdown, period);
    if slowdown >= SLOW_TIMING && check > base_step { check } else { base_step }
}

/// The longest step of at most `bound` that divides `period` whole, s.
fn whole_step(period: f64, bound: f64) -> f64 {
    period / (period / bound - 1e-9).ceil()
}

/// The checked run of a plan.
#[derive(Clone, Debug)]
pub struct Verdict {
    pub summary: Summary,
    /// The thickest underbreak the plan may leave, m.
    pub underbreak_limit: f64,
    /// What the run fails, worst first (empty: the plan holds).
    pub faults: Vec<Fault>,
}

/// Why a planned run does not hold.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The run stopped before the end.
    Failed { cause: String },
    /// A link met another, a wall or uncut rock.
    Collision { count: usize, first: String },
    /// The relative controller did not follow the plan.
    Tracking { convergence_step: Option<usize>, error_after_step_100: Option<f64> },
    /// Rock left inside the design section beyond what the passes may leave.
    /// (`largest` None: the drums cut nothing open at the station.)
    Underbreak { largest: Option<f64>, at: Option<[f64; 2]>, limit: f64 },
    /// The cutting loads overloaded a drive or drove a joint to its effort limit; the first
    /// episode said in words and its time, s, and whether it came while the rail sumped.
    Overload { drive: usize, effort: usize, first: String, at: f64, in_sump: bool },
}

impl Fault {
    /// Whether slower timing may mend it (the controller's lag grows with the joint rates,
    /// the picks' chips with the feed).
    pub fn mended_by_time(&self) -> bool {
        matches!(self, Fault::Tracking { .. } | Fault::Overload { .. })
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fault::Failed { cause } => write!(f, "the run failed: {cause}"),
            Fault::Collision { count, first } => write!(f, "{count} collision(s), the first {first}"),
            Fault::Tracking { convergence_step, error_after_step_100 } => {
                let step = convergence_step.map_or("never".into(), |k| format!("at step {k}"));
                let error = error_after_step_100.map_or("none".into(), |e| format!("{e:.4} m"));
                write!(
                    f,
                    "the controller cannot follow it: converged {step} (at most {MAX_CONVERGENCE_STEP}), |e_p| after step 100 {error} (at most {MAX_TRACKING_ERROR_M} m)"
                )
            }
            Fault::Underbreak { largest: None, .. } => write!(f, "it cuts nothing open at the station"),
            Fault::Underbreak { largest: Some(largest), at, limit } => {
                let at = at.map_or(String::new(), |[y, z]| format!(" at y = {y:.2}, z = {z:.2} m"));
                write!(f, "it leaves {largest:.3} m of underbreak{at}, beyond the {limit:.3} m its passes may leave")
            }
            Fault::Overload { drive, effort, first, in_sump, .. } => write!(
                f,
                "the cutting loads overload it: {drive} drive overload(s) and {effort} joint(s) at the effort limit, the first {first}{}",
                if *in_sump { ", in the sump" } else { "" }
            ),
        }
    }
}

/// The thickest rock a plan may leave inside its section, m: the cusp between two passes
/// `spacing` apart of a round head of radius `r`, r − √(r² − (s/2)²), or what a round head
/// leaves in a square corner, r (1 − 1/√2), whichever is larger, plus one face cell `cell`
/// (the height field's resolution).
pub fn underbreak_limit(r: f64, spacing: f64, cell: f64) -> f64 {
    let half = (0.5 * spacing).min(r);
    let cusp = r - (r * r - half * half).sqrt();
    let corner = r * (1.0 - std::f64::consts::FRAC_1_SQRT_2);
    cusp.max(corner) + cell
}

/// Runs the scenario text of a plan, as the file `target`, and judges it at a physics step
/// of at most [`CHECK_PHYSICS_STEP`] (the fastest timing's).
pub fn verify(text: &str, target: &Path, r: f64, spacing: f64) -> Result<Verdict, ScenarioError> {
    verify_at(text, target, (r, spacing), Some(CHECK_PHYSICS_STEP), &AtomicBool::new(false))
}

/// [`verify`] at a physics step of at most `check_step`, or at the file's own (None); a
/// run is given up once `stop` is set (its verdict then says it stopped).
pub(super) fn verify_at(
    text: &str,
    target: &Path,
    (r, spacing): (f64, f64),
    check_step: Option<f64>,
    stop: &AtomicBool,
) -> Result<Verdict, ScenarioError> {
    let written = Scenario::from_ron_str(text, target, &[])?;
    let (period, step) = (1.0 / written.scenario.control_rate, written.scenario.physics_step);
    let model = if let Some(check) = check_step.filter(|&check| step > check * (1.0 + 1e-12)) {
        // whole substeps of the control period, none longer than the check's step
        let fine = format!("physics_step={:?}", whole_step(period, check));
        Model::build(&Scenario::from_ron_str(text, target, &[fine])?)?
    } else {
        Model::build(&written)?
    };
    let ran = run_while(&model, &mut |_| !stop.load(Ordering::Relaxed));
    let summary = Summary::of(&model, &ran);
    let cell = model.rock.as_ref().map_or(0.0, |rock| rock.model.grid().cell);
    let underbreak_limit = underbreak_limit(r, spacing, cell);
    let mut faults = Vec::new();
    if let Outcome::Failed { cause, .. } = &ran.outcome {
        faults.push(Fault::Failed { cause: cause.clone() });
    }
    if summary.collision_count > 0 {
        let first = summary
            .first_collision
            .as_ref()
            .map_or("unknown".into(), |c| format!("{} / {} at {:.2} s", c.link, c.other, c.time_s));
        faults.push(Fault::Collision { count: summary.collision_count, first });
    }
    let converged = summary.convergence_step.is_some_and(|k| k <= MAX_CONVERGENCE_STEP);
    let held = summary.max_relative_error_after_step_100_m.is_none_or(|e| e <= MAX_TRACKING_ERROR_M);
    if !(converged && held) {
        faults.push(Fault::Tracking {
            convergence_step: summary.convergence_step,
            error_after_step_100: summary.max_relative_error_after_step_100_m,
        });
    }
    if let Some(cutting) = &summary.cutting
        && cutting.underbreak_max_m.is_none_or(|largest| largest > underbreak_limit)
    {
        faults.push(Fault::Underbreak {
            largest: cutting.underbreak_max_m,
            at: cutting.underbreak_at_m,
            limit: underbreak_limit,
        });
    }
    if let Some(loads) = &ran.loads
        && let Some(first) = loads.events.iter().min_by(|a, b| a.start.total_cmp(&b.start))
    {
        let drive = loads.events.iter().filter(|e| matches!(e.what, Overload::Drive { .. })).count();
        let described = match first.what {
            Overload::Drive { arm } => format!(
                "the {} head's drive at {:.2} s ({:.2} x its power)",
                ["left", "right"][arm],
                first.start,
                first.peak_ratio
            ),
            Overload::Effort { dof } => {
                format!("`{}` at its effort limit at {:.2} s", model.robot.dofs[dof].name, first.start)
            }
        };
        let first_at = first.start;
        let (at, in_sump) = (first_at, first_at <= model.reference.sump_time());
        faults.push(Fault::Overload { drive, effort: loads.events.len() - drive, first: described, at, in_sump });
    }
    Ok(Verdict { summary, underbreak_limit, faults })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_is_the_passes_cusp_or_a_corners_whichever_is_larger() {
        // r = 0.5, passes 0.6 apart: 0.5 − √(0.25 − 0.09) = 0.1; a corner 0.5 (1 − 0.7071) = 0.1464
        assert!((underbreak_limit(0.5, 0.6, 0.0) - 0.5 * (1.0 - 0.5f64.sqrt())).abs() < 1e-12);
        // passes 0.9 apart: 0.5 − √(0.25 − 0.2025) = 0.2821, beyond the corner's
        assert!((underbreak_limit(0.5, 0.9, 0.02) - (0.5 - 0.0475f64.sqrt() + 0.02)).abs() < 1e-12);
        // passes farther apart than the head is wide leave at most its radius
        assert_eq!(underbreak_limit(0.5, 3.0, 0.0), 0.5);
    }

    #[test]
    fn a_plan_is_checked_finer_below_the_slow_timing_and_written_no_finer_than_its_check() {
        // at 10 Hz: 2.5 ms (40 substeps) below 24.79x, 20 ms (5 substeps) from it on
        assert_eq!(check_physics_step(1.0, 0.1), 0.0025);
        assert_eq!(check_physics_step(24.78, 0.1), 0.0025);
        assert_eq!(check_physics_step(24.79, 0.1), 0.02);
        assert_eq!(check_physics_step(88.55, 0.1), 0.02);
        // at 40 Hz (25 ms) 20 ms does not divide the period: 12.5 ms, two substeps
        assert_eq!(check_physics_step(88.55, 0.025), 0.0125);
        // at 7 Hz no round step divides 1/7 s: 1/7 / 58 = 2.463 ms, the longest ≤ 2.5 ms
        let seventh = 1.0 / 7.0;
        assert!((check_physics_step(1.0, seventh) - seventh / 58.0).abs() < 1e-15);
        // the file keeps the base's step unless its check's is longer
        assert_eq!(planned_physics_step(0.01, 1.0, 0.1), 0.01);
        assert_eq!(planned_physics_step(0.01, 88.55, 0.1), 0.02);
        assert_eq!(planned_physics_step(0.05, 88.55, 0.1), 0.05);
        // a fast plan keeps a base finer than its check
        assert_eq!(planned_physics_step(0.001, 1.0, 0.1), 0.001);
    }

    #[test]
    fn a_run_told_to_stop_is_judged_as_stopped_not_as_held() {
        let file =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/plans/plan_5p2x4_no_loads.ron");
        let text = std::fs::read_to_string(&file).unwrap();
        let verdict = verify_at(&text, &file, (0.5, 0.6), None, &AtomicBool::new(true)).unwrap();
        let stopped = Fault::Failed { cause: crate::sim::run::STOPPED.into() };
        assert_eq!(verdict.faults.first(), Some(&stopped), "{:?}", verdict.faults);
        // and one that goes on holds (the shipped fixture is a plan that was written)
        let held = verify_at(&text, &file, (0.5, 0.6), None, &AtomicBool::new(false)).unwrap();
        assert!(held.faults.is_empty(), "{:?}", held.faults);
    }
}
