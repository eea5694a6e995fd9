//! (the monitor's nearest arm–arm pair at a control step's end, the velocities of its two
//! points) ⇒ which arm's plan clock is held: a time to contact from the pair's distance
//! and closing speed.
//!
//! The pair's closing speed is the sum of each point's speed towards the other along the
//! line between them. Its time to contact is (distance − `clearance`) / closing speed.
//! Below `clearance`, or closing to it within `time`, the arm whose point moves faster
//! towards the other (the arm entering the overlap) is held: its clock stops. The hold
//! ends once the pair is `release` apart and not closing. A hold cannot end, and the run
//! stops, when the other arm closes on the held one as well (both arms would wait), when
//! it has lasted `max_hold`, or when the arms share one clock (a hold would hold both).
//! The guard reads the monitor's distances only, never the plan.

use crate::scenario::supervisor::{Clocks, GuardSpec};

/// The nearest arm–arm pair at a control step's end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// Distance between the pair's closest points, m.
    pub distance: f64,
    /// Each arm's (left, right) speed towards the other along the line between the closest
    /// points, m/s (negative: moving away).
    pub towards: [f64; 2],
}

impl Approach {
    /// The pair's closing speed, m/s (negative: opening).
    pub fn closing(&self) -> f64 {
        self.towards[0] + self.towards[1]
    }

    /// Time until the pair closes to `clearance` at its closing speed, s (0 inside it,
    /// infinite when not closing).
    pub fn time_to(&self, clearance: f64) -> f64 {
        let gap = self.distance - clearance;
        if gap <= 0.0 {
            0.0
        } else if self.closing() > 0.0 {
            gap / self.closing()
        } else {
            f64::INFINITY
        }
    }

    /// The pair in words, for a hold's cause.
    pub fn describe(&self, clearance: f64) -> String {
        let contact = self.time_to(clearance);
        let contact = if contact.is_finite() { format!("{contact:.1} s") } else { "never".into() };
        format!("arm-arm {:.3} m, closing at {:.3} m/s: at {clearance} m in {contact}", self.distance, self.closing())
    }
}

/// What the guard decided at a control step.
#[derive(Clone, Debug, PartialEq)]
pub enum Decision {
    /// No arm held.
    Clear,
    /// This arm (0 left, 1 right) is held; `started`: from this step.
    Hold { arm: usize, started: bool },
    /// A hold that cannot end: the run stops, for this reason.
    Deadlock(String),
}

/// The guard's state over a run.
#[derive(Clone, Debug)]
pub struct Guard {
    spec: GuardSpec,
    clocks: Clocks,
    /// The held arm and since when, s.
    held: Option<(usize, f64)>,
}

impl Guard {
    pub fn new(spec: GuardSpec, clocks: Clocks) -> Guard {
        Guard { spec, clocks, held: None }
    }

    /// The distance the guard keeps, m.
    pub fn clearance(&self) -> f64 {
        self.spec.clearance
    }

    /// The arm held now, if any.
    pub fn held(&self) -> Option<usize> {
        self.held.map(|(arm, _)| arm)
    }

    /// The decision at time `t` (s) on the nearest pair then.
    pub fn step(&mut self, t: f64, pair: &Approach) -> Decision {
        let GuardSpec { clearance, time, release, max_hold } = self.spec;
        let danger = pair.time_to(clearance) < time.max(f64::MIN_POSITIVE);
        if let Some((arm, since)) = self.held {
            if pair.distance >= release && pair.closing() <= 0.0 {
                self.held = None;
                return Decision::Clear;
            }
            let other = 1 - arm;
            if danger && pair.towards[other] > 0.0 {
                return Decision::Deadlock(format!(
                    "the guard holds the {} arm and the {} arm closes on it too: both arms would wait ({})",
                    side(arm),
                    side(other),
                    pair.describe(clearance)
                ));
            }
            if t - since > max_hold {
                return Decision::Deadlock(format!(
                    "the guard has held the {} arm for more than guard.max_hold = {max_hold} s ({})",
                    side(arm),
                    pair.describe(clearance)
                ));
            }
            return Decision::Hold { arm, started: false };
        }
        if !danger {
            return Decision::Clear;
        }
        let arm = usize::from(pair.towards[1] > pair.towards[0]);
        if self.clocks == Clocks::Shared {
            return Decision::Deadlock(format!(
                "the guard would hold the {} arm, but the arms share one clock (supervisor.clocks: Shared): a hold holds both, and cannot end ({})",
                side(arm),
                pair.describe(clearance)
            ));
        }
        self.held = Some((arm, t));
        Decision::Hold { arm, started: true }
    }
}

/// An arm's name.
pub fn side(arm: usize) -> &'static str {
    if arm == 0 { "left" } else { "right" }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard() -> Guard {
        Guard::new(GuardSpec::default(), Clocks::PerArm)
    }

    fn pair(distance: f64, towards: [f64; 2]) -> Approach {
        Approach { distance, towards }
    }

    #[test]
    fn the_time_to_contact_is_the_gap_over_the_closing_speed() {
        // 0.5 m apart, 0.3 m kept, closing at 0.05 + 0.03 m/s: 0.2 / 0.08 = 2.5 s
        assert!((pair(0.5, [0.05, 0.03]).time_to(0.3) - 2.5).abs() < 1e-12);
        assert_eq!(pair(0.25, [0.0, 0.0]).time_to(0.3), 0.0);
        assert_eq!(pair(0.5, [0.05, -0.06]).time_to(0.3), f64::INFINITY);
    }

    #[test]
    fn the_arm_entering_is_held_until_the_pair_is_apart_and_opening() {
        let mut g = guard();
        // 2.5 s from contact, within the 3 s of the default: the right arm moves in faster
        assert_eq!(g.step(10.0, &pair(0.5, [0.03, 0.05])), Decision::Hold { arm: 1, started: true });
        assert_eq!(g.step(10.1, &pair(0.45, [0.0, 0.01])), Decision::Hold { arm: 1, started: false });
        // the left arm leaves: held until 0.4 m apart
        assert_eq!(g.step(10.2, &pair(0.39, [-0.05, 0.0])), Decision::Hold { arm: 1, started: false });
        assert_eq!(g.step(10.3, &pair(0.41, [-0.05, 0.0])), Decision::Clear);
        assert_eq!(g.held(), None);
        assert_eq!(g.step(10.4, &pair(1.0, [0.0, 0.0])), Decision::Clear);
    }

    #[test]
    fn a_hold_that_cannot_end_stops_the_run() {
        // both arms closing on each other while one is held
        let mut g = guard();
        g.step(0.0, &pair(0.35, [0.05, 0.0]));
        assert!(matches!(g.step(0.1, &pair(0.34, [0.0, 0.02])), Decision::Deadlock(_)));
        // a hold longer than max_hold
        let mut g = guard();
        g.step(0.0, &pair(0.35, [0.05, 0.0]));
        assert_eq!(g.step(60.0, &pair(0.35, [0.0, 0.0])), Decision::Hold { arm: 0, started: false });
        assert!(matches!(g.step(60.1, &pair(0.35, [0.0, 0.0])), Decision::Deadlock(_)));
        // one clock for both arms: a hold holds both
        let mut g = Guard::new(GuardSpec::default(), Clocks::Shared);
        assert!(
            matches!(g.step(0.0, &pair(0.35, [0.05, 0.0])), Decision::Deadlock(m) if m.contains("share one clock"))
        );
    }
}
