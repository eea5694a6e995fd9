//! (the drives' loads over a control step, the loads the face ahead would give) ⇒ the rate
//! of the plan's clock over the next: a PI law on the highest load against its set-point.
//!
//! It governs each drum's feed speed, as a cutting machine's constant-power control
//! governs its boom's swing, and runs the clock at the rate that gives it: the plan's
//! own speed varies (it slows into every stop), and a drum's load follows its speed
//! through the rock, not the clock.
//!
//! Each arm's load is the highest of its drum's peak demanded power over its drive's
//! rated power, over `power_set_point`, and its joints' (and the shared rail's) peak
//! effort utilisation (|effort| / limit), over `effort_set_point`: 1 at the set-point
//! (the supervisor reads it as the highest over the last line period).
//! The law works on logarithms, since a drum's power grows with its feed about in
//! proportion. Each control step, per arm, with e = −ln(load):
//!
//! - ln F += K_p (e − e_prev) + K_i e Δt, the PI law in its incremental form, on the
//!   arm's allowed feed speed F (m/s), while the arm runs at F (the governor limits
//!   it; else F is left as it is: anti-windup); F rises by at most a factor
//!   exp(`slew` × Δt) a step, and never beyond the plan's fastest speed of that drum
//!   times `rate_max`;
//! - relief: a load above its set-point brings F to at most the arm's last feed / load
//!   at once;
//! - the rate is the least over the arms of F / (the drum's planned speed at the clock),
//!   within [`rate_min`, `rate_max`]; where no drum moves in the plan, `rate_max`; it too
//!   rises by at most exp(`slew` × Δt) a step;
//! - the look-ahead: where the load the pick model gives for the drum on the face ahead,
//!   fed at the plan's motion times the rate, is above 1, the rate is divided by it (a
//!   few times), and that feed becomes the arm's allowed feed. A chip follows the feed
//!   of the last line period, so a load measured comes a line period late.
//!
//! In rock whose load grows with the feed, the feed settles where the load is at its
//! set-point; out of rock (load near 0) it climbs at the slew.

use crate::scenario::supervisor::GovernorSpec;

/// What set the governor's load at a control step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// The demanded power of head `arm` (0 left, 1 right).
    Power { arm: usize },
    /// The effort of the drive of column `dof`.
    Effort { dof: usize },
}

/// The highest load of a control step and what set it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Load over its set-point (1: at the set-point).
    pub load: f64,
    pub cause: Cause,
}

/// The governor's state over a run.
#[derive(Clone, Debug)]
pub struct Governor {
    spec: GovernorSpec,
    period: f64,
    /// Each drum's fastest planned speed, m/s (at the plan's timing).
    fastest: [f64; 2],
    /// Each arm's allowed feed speed F, m/s.
    feed: [f64; 2],
    /// Each arm's e at the last step (none before the first).
    last_error: [Option<f64>; 2],
    /// Each drum's planned speed at the start of the period under way, m/s.
    speeds: [f64; 2],
    rate: f64,
}

/// The least load the law takes the logarithm of (a drum out of rock reads 0).
const LEAST_LOAD: f64 = 1e-3;

/// A drum's planned speed below this is taken as at rest, m/s.
const AT_REST: f64 = 1e-6;

/// How often the look-ahead divides the rate by its load. A drum's power grows faster than
/// its feed where the chip term leads and slower where the picks are relieved by their
/// spacing, so a few tries bring the load to within its set-point or below it.
const LOOK_AHEAD_TRIES: usize = 4;

impl Governor {
    /// A governor at the plan's timing (1, within its bounds), stepped every `period` s,
    /// for drums whose fastest planned speeds are `fastest` (m/s).
    pub fn new(spec: GovernorSpec, period: f64, fastest: [f64; 2]) -> Governor {
        let rate = 1.0f64.clamp(spec.rate_min, spec.rate_max);
        let feed = fastest.map(|v| v * spec.rate_max);
        Governor { spec, period, fastest, feed, last_error: [None; 2], speeds: [0.0; 2], rate }
    }

    /// The set-points: the drums' power and the joints' effort, shares of their limits.
    pub fn set_points(&self) -> (f64, f64) {
        (self.spec.power_set_point, self.spec.effort_set_point)
    }

    /// The rate over the coming control period.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Whether the governor holds the rate below its fastest.
    pub fn limiting(&self) -> bool {
        self.rate < self.spec.rate_max
    }

    /// Each arm's load over a control step: its drum's mean demanded power over its
    /// drive's rated power (W, `None` without a drum) and the peak utilisation of the
    /// joints `joints[arm]` (columns).
    pub fn readings(
        &self,
        demanded: [f64; 2],
        rated: [Option<f64>; 2],
        utilisation: &[f64],
        joints: &[Vec<usize>; 2],
    ) -> [Reading; 2] {
        std::array::from_fn(|arm| {
            let mut best = Reading { load: 0.0, cause: Cause::Power { arm } };
            if let Some(rated) = rated[arm].filter(|p| *p > 0.0) {
                best.load = demanded[arm] / rated / self.spec.power_set_point;
            }
            for &dof in &joints[arm] {
                let load = utilisation.get(dof).copied().unwrap_or(0.0) / self.spec.effort_set_point;
                if load > best.load {
                    best = Reading { load, cause: Cause::Effort { dof } };
                }
            }
            best
        })
    }

    /// One step of the law on each arm's load over the control step that ended, with each
    /// drum's planned speed where the clock now stands (m/s); then the look-ahead:
    /// `ahead(arm, rate)` is the load (over its set-point) the arm's drum would take on the
    /// face as it stands, fed at the plan's speed times `rate` (`None`: nothing to ask).
    /// The new rate.
    pub fn step(&mut self, loads: [f64; 2], speeds: [f64; 2], ahead: &mut dyn FnMut(usize, f64) -> Option<f64>) -> f64 {
        let GovernorSpec { rate_min, rate_max, gain, integral_gain, slew, .. } = self.spec;
        for (arm, &load) in loads.iter().enumerate() {
            let error = -load.max(LEAST_LOAD).ln();
            let change = gain * (error - self.last_error[arm].unwrap_or(error)) + integral_gain * error * self.period;
            self.last_error[arm] = Some(error);
            let ran = self.rate * self.speeds[arm];
            let allowed = self.feed[arm];
            // the PI acts where the arm ran at its allowed feed (the governor limited it)
            let limited = ran >= allowed * (1.0 - 1e-9);
            let mut feed =
                if limited { (allowed * change.exp()).min(allowed * (slew * self.period).exp()) } else { allowed };
            if load > 1.0 {
                feed = feed.min(ran / load);
            }
            self.feed[arm] = feed.min(self.fastest[arm] * rate_max).max(0.0);
        }
        self.speeds = speeds;
        let wanted = (0..2)
            .filter(|&arm| speeds[arm] > AT_REST)
            .map(|arm| self.feed[arm] / speeds[arm])
            .fold(rate_max, f64::min);
        // the clock speeds up at the slew too: where the plan slows into a stop its feed
        // would let the clock race, and the arms' joints would take that acceleration
        // (where the plan is at rest nothing moves, and the clock runs at its fastest)
        let at_rest = speeds.iter().all(|&v| v <= AT_REST);
        let rising = if at_rest { rate_max } else { self.rate * (slew * self.period).exp() };
        let mut rate = wanted.min(rising).clamp(rate_min, rate_max);
        // the look-ahead: a rate whose feed would take a drum beyond its set-point on the
        // face ahead is brought down to it, and that feed becomes the arm's allowed feed
        for (arm, &speed) in speeds.iter().enumerate() {
            if speed <= AT_REST {
                continue;
            }
            let mut safe = rate;
            for _ in 0..LOOK_AHEAD_TRIES {
                match ahead(arm, safe) {
                    Some(load) if load > 1.0 && safe > rate_min => safe = (safe / load).max(rate_min),
                    _ => break,
                }
            }
            if safe < rate {
                rate = safe;
                self.feed[arm] = self.feed[arm].min(safe * speed);
            }
        }
        self.rate = rate;
        self.rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A governor for drums whose fastest planned speed is 1 m/s, at 0.1 s a step.
    fn governor() -> Governor {
        Governor::new(GovernorSpec::default(), 0.1, [1.0, 1.0])
    }

    impl Governor {
        /// A step on the loads measured, with nothing ahead to ask.
        fn step_back(&mut self, loads: [f64; 2], speeds: [f64; 2]) -> f64 {
            self.step(loads, speeds, &mut |_, _| None)
        }
    }

    #[test]
    fn out_of_rock_the_plan_keeps_its_timing_and_under_load_the_feed_falls_at_once() {
        let mut g = governor();
        for _ in 0..50 {
            g.step_back([0.1, 0.0], [0.5, 0.5]);
        }
        assert_eq!(g.rate(), 1.0, "the plan's own timing");
        assert!(!g.limiting());
        // the left drum at 3x its set-point while it ran at 0.5 m/s: its feed is relieved
        // to 0.5 / 3 at once, and the rate is that over its planned speed, 0.5 m/s
        g.step_back([3.0, 0.0], [0.5, 0.5]);
        assert!((g.rate() - 1.0 / 3.0).abs() < 1e-12, "{}", g.rate());
        assert!(g.limiting());
        // the load at its set-point, the plan slowing to 0.25 m/s (into a stop): the PI's
        // kick up (e from -ln 3 to 0) is held to the slew, a factor e^0.03; the feed at
        // half the planned speed would be a rate twice as high, but the clock too rises
        // by e^0.03 a step
        g.step_back([1.0, 0.0], [0.25, 0.25]);
        assert!((g.rate() - 1.0 / 3.0 * 0.03f64.exp()).abs() < 1e-12, "{}", g.rate());
        g.step_back([0.0, 0.0], [0.25, 0.25]);
        assert!((g.rate() - 1.0 / 3.0 * 0.06f64.exp()).abs() < 1e-12, "{}", g.rate());
    }

    #[test]
    fn on_a_load_that_grows_with_the_feed_the_feed_settles_where_the_load_is_at_its_set_point() {
        // load = feed / 0.037 m/s, the plan's speed 0.2 m/s: at the set-point the feed is
        // 0.037 m/s, the rate 0.185
        let mut g = governor();
        let mut load = 0.0;
        for _ in 0..3000 {
            g.step_back([load, 0.0], [0.2, 0.2]);
            load = g.rate() * 0.2 / 0.037;
        }
        assert!((g.rate() - 0.185).abs() < 1e-6, "{}", g.rate());
        assert!((load - 1.0).abs() < 1e-5, "{load}");
    }

    #[test]
    fn the_rate_keeps_to_its_bounds_and_at_rest_the_plan_runs_at_its_fastest() {
        let spec = GovernorSpec { rate_min: 0.1, ..GovernorSpec::default() };
        let mut g = Governor::new(spec, 0.1, [1.0, 1.0]);
        for _ in 0..100 {
            g.step_back([10.0, 0.0], [0.5, 0.5]);
        }
        assert_eq!(g.rate(), 0.1);
        // both drums at rest in the plan (a stop): nothing to govern
        g.step_back([10.0, 0.0], [0.0, 0.0]);
        assert_eq!(g.rate(), 1.0);
    }

    #[test]
    fn the_look_ahead_brings_the_feed_down_before_the_drum_takes_the_rock() {
        // out of rock at the plan's timing; the face ahead of the right drum would load it
        // as (rate / 0.2)^1.5 (a chip term leading): within its set-point at rate 0.2
        let mut g = governor();
        g.step_back([0.0, 0.0], [0.5, 0.5]);
        assert_eq!(g.rate(), 1.0);
        let ahead = |arm: usize, rate: f64| (arm == 1).then(|| (rate / 0.2f64).powf(1.5));
        let rate = g.step([0.0, 0.0], [0.5, 0.5], &mut { ahead });
        // tries: 1 -> 1 / 5^1.5 = 0.0894 (load 0.30 within it): at or below 0.2, above rate_min
        assert!(rate <= 0.2 && rate > 0.02, "{rate}");
        assert!((rate - 1.0 / 5f64.powf(1.5)).abs() < 1e-12, "{rate}");
        // and the right arm's allowed feed is that rate's feed: out of rock it climbs back
        // at the slew, not at once
        let next = g.step_back([0.0, 0.0], [0.5, 0.5]);
        assert!((next - rate * 0.03f64.exp()).abs() < 1e-12, "{next}");
    }

    #[test]
    fn an_arms_load_is_the_highest_over_its_set_point() {
        let g = governor();
        let joints = [vec![0, 1], vec![0, 2]];
        // 144 kW of 160 kW is 0.9: at the power set-point; the left's joint 1 at 0.88 is 1.1
        // of its set-point, 0.8
        let r = g.readings([0.0, 144_000.0], [Some(160_000.0), Some(160_000.0)], &[0.45, 0.88, 0.0], &joints);
        assert!((r[0].load - 1.1).abs() < 1e-12 && r[0].cause == Cause::Effort { dof: 1 }, "{r:?}");
        assert!((r[1].load - 1.0).abs() < 1e-12 && r[1].cause == Cause::Power { arm: 1 }, "{r:?}");
    }
}
