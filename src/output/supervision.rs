//! The supervisor's record of a run ⇒ its summary, its timeseries columns and its rows of
//! events.csv (nothing in a run without a supervisor).

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::scenario::supervisor::Clocks;
use crate::sim::Run;
use crate::sim::model::Model;
use crate::sim::supervisor::{SupervisionKind, guard::side};

/// What the supervisor did in a run (summary.json's `supervision`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SupervisionSummary {
    /// Whether the feed governor and the arm–arm guard were on.
    pub governor: bool,
    pub guard: bool,
    /// `shared` or `per_arm`.
    pub clocks: String,
    /// The plan's own duration, s.
    pub plan_duration_s: f64,
    /// When every plan clock reached the plan's end, s (`None`: not within the run).
    pub cycle_time_s: Option<f64>,
    /// Each clock's lag behind the run's time at its end, s: the rail's, the left arm's,
    /// the right arm's.
    pub lag_s: [f64; 3],
    /// The governor's lowest rate and its mean over the run (1: the plan's timing).
    pub min_rate: f64,
    pub mean_rate: f64,
    /// Time the governor held the rate below its fastest, s.
    pub governor_limit_s: f64,
    /// The guard's holds, and the time an arm was held, s.
    pub hold_count: usize,
    pub hold_time_s: f64,
}

impl SupervisionSummary {
    /// The summary of a supervised run (`None` without a supervisor).
    pub fn of(model: &Model, run: &Run) -> Option<SupervisionSummary> {
        let (report, supervision) = (run.supervision.as_ref()?, model.supervisor.as_ref()?);
        let period = model.control_period;
        let samples = &report.samples;
        let n = samples.len().max(1) as f64;
        let fastest = supervision.spec.governor.map_or(1.0, |g| g.rate_max);
        Some(SupervisionSummary {
            governor: supervision.spec.governor.is_some(),
            guard: supervision.spec.guard.is_some(),
            clocks: match supervision.spec.clocks {
                Clocks::Shared => "shared",
                Clocks::PerArm => "per_arm",
            }
            .into(),
            plan_duration_s: report.plan_end,
            cycle_time_s: report.cycle_time,
            lag_s: report.lag,
            min_rate: samples.iter().map(|s| s.rate).fold(f64::INFINITY, f64::min).min(1.0),
            mean_rate: samples.iter().map(|s| s.rate).sum::<f64>() / n,
            governor_limit_s: samples.iter().filter(|s| s.rate < fastest).count() as f64 * period,
            hold_count: report.events.iter().filter(|e| matches!(e.kind, SupervisionKind::GuardHold { .. })).count(),
            hold_time_s: samples.iter().filter(|s| s.held.iter().any(|&h| h)).count() as f64 * period,
        })
    }
}

/// The supervisor's columns of timeseries.csv's header.
pub fn timeseries_header(run: &Run, out: &mut String) {
    if run.supervision.is_some() {
        out.push_str(",plan_time.rail,plan_time.left,plan_time.right,governed_rate,governor_load,held.left,held.right");
    }
}

/// The supervisor's columns of the row of control step `step`: the clocks at its time,
/// the rate and the holds over the period that starts there, the load that set them.
pub fn timeseries_row(run: &Run, step: usize, out: &mut String) {
    let Some(report) = &run.supervision else { return };
    match report.samples.get(step) {
        Some(s) => {
            let [rail, left, right] = s.plan_times;
            let [l, r] = s.held.map(u8::from);
            let _ = write!(out, ",{rail},{left},{right},{},{},{l},{r}", s.rate, s.load);
        }
        None => out.push_str(",,,,,,,"),
    }
}

/// The supervisor's rows of events.csv: `governor_limit` (link_a: `both`, the cause;
/// signed_distance_m empty) and `guard_hold` (link_a: the arm held, the pair's least
/// distance then), between `supervisor`.
pub fn events_rows(model: &Model, run: &Run, out: &mut String) {
    let Some(report) = &run.supervision else { return };
    let time = |t: f64| crate::sim::clock::on_step(t, model.control_period);
    for e in &report.events {
        let (kind, arm, distance) = match e.kind {
            SupervisionKind::GovernorLimit(_) => ("governor_limit", "both", String::new()),
            SupervisionKind::GuardHold { arm } => ("guard_hold", side(arm), e.extreme.to_string()),
        };
        let cause = e.cause.replace(',', ";");
        let _ = writeln!(
            out,
            "{},{},{kind},supervisor,{arm},{cause},{distance},{},,,,,,",
            time(e.start),
            time(e.end),
            time(e.start)
        );
    }
}
