//! RON ⇒ `SupervisorSpec`: the machine's own supervision (feed governor, arm–arm guard),
//! and its checks.
//!
//! Every field has a default (in its doc comment, with its unit). [`SupervisorSpec::validate`]
//! checks the values once, at the edge: its message names the field by its path inside
//! the supervisor section (e.g. `governor.rate_min`), and the caller adds the file.

use serde::{Deserialize, Serialize};

/// What the machine does for itself while it cuts: a governor that sets the plan's clock
/// from the drives' loads, and a guard that holds an arm before the heads meet.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorSpec {
    /// The feed governor (default: none: the plan's own timing).
    pub governor: Option<GovernorSpec>,
    /// The arm–arm guard (default: none).
    pub guard: Option<GuardSpec>,
    /// Whether the two arms keep one plan clock (`Shared`: the relative path holds, and a
    /// guard's hold stops both) or one each (`PerArm`: the guard may hold one arm while the
    /// other goes on; the rail waits while either is held) (default: `Shared`).
    pub clocks: Clocks,
}

/// How many plan clocks the arms keep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Clocks {
    /// One clock for both arms and the rail: the heads' relative path is kept.
    #[default]
    Shared,
    /// A clock per arm: each head's own path is kept, not their relative timing.
    PerArm,
}

/// The feed governor: every control step the plan's clock advances at a rate in
/// [`rate_min`, `rate_max`] (1: the plan's timing), set by a PI law on the highest load
/// against its set-point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GovernorSpec {
    /// Slowest rate of the plan's clock, in (0, `rate_max`] (default: 0.02).
    pub rate_min: f64,
    /// Fastest rate of the plan's clock, at least `rate_min` (default: 1: the plan's timing).
    pub rate_max: f64,
    /// Set-point of the drums' demanded power, a share of the drive's rated power in
    /// (0, 1] (default: 0.9).
    pub power_set_point: f64,
    /// Set-point of the joints' effort utilisation (|effort| / limit), in (0, 1] (default:
    /// 0.8: a joint's effort rises for single physics steps up to a quarter above what the
    /// look-ahead foresees).
    pub effort_set_point: f64,
    /// Proportional gain on the logarithm of the load: change of ln(rate) per change of
    /// ln(load) (default: 0.3).
    pub gain: f64,
    /// Integral gain, 1/s: change of ln(rate) per second per unit of ln(load) (default: 0.5).
    pub integral_gain: f64,
    /// Fastest rise of each drum's allowed feed and of the clock's rate, 1/s, as a share of
    /// itself: a rise by at most a factor exp(slew × the control period) a step; both fall
    /// at once (default: 0.3).
    pub slew: f64,
}

impl Default for GovernorSpec {
    fn default() -> Self {
        GovernorSpec {
            rate_min: 0.02,
            rate_max: 1.0,
            power_set_point: 0.9,
            effort_set_point: 0.8,
            gain: 0.3,
            integral_gain: 0.5,
            slew: 0.3,
        }
    }
}

/// The arm–arm guard: from the monitor's nearest arm–arm pair every control step, its
/// distance and closing speed give a time to contact; below the guard's clearance, or
/// closing to it within `time`, the arm moving into the other is held.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuardSpec {
    /// Distance the guard keeps between the arms, m: at least the monitor's
    /// `clearance.arm_arm` (default: 0.3).
    pub clearance: f64,
    /// Time to contact (to `clearance`, at the closing speed) below which an arm is held,
    /// s (default: 3).
    pub time: f64,
    /// A hold ends once the arms are this far apart and not closing, m: more than
    /// `clearance` (default: 0.4).
    pub release: f64,
    /// The longest hold, s: a hold that lasts longer cannot end and stops the run
    /// (default: 60).
    pub max_hold: f64,
}

impl Default for GuardSpec {
    fn default() -> Self {
        GuardSpec { clearance: 0.3, time: 3.0, release: 0.4, max_hold: 60.0 }
    }
}

impl SupervisorSpec {
    /// Checks every value against the monitor's arm–arm clearance (m); the error names the
    /// field and says how to fix it.
    pub fn validate(&self, monitor_arm_arm: f64) -> Result<(), String> {
        if let Some(g) = &self.governor {
            g.validate()?;
        }
        if let Some(g) = &self.guard {
            g.validate(monitor_arm_arm)?;
        }
        Ok(())
    }
}

impl GovernorSpec {
    fn validate(&self) -> Result<(), String> {
        let field = |name: &str| format!("governor.{name}");
        if !(self.rate_min > 0.0 && self.rate_min.is_finite()) {
            return Err(format!(
                "`{}` = {}: give a positive rate (a share of the plan's timing; 1 is the plan's)",
                field("rate_min"),
                self.rate_min
            ));
        }
        if !(self.rate_max >= self.rate_min && self.rate_max.is_finite()) {
            return Err(format!(
                "`{}` = {}: give a rate of at least rate_min ({})",
                field("rate_max"),
                self.rate_max,
                self.rate_min
            ));
        }
        for (name, v) in [("power_set_point", self.power_set_point), ("effort_set_point", self.effort_set_point)] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(format!("`{}` = {v}: give a share of the limit in (0, 1]", field(name)));
            }
        }
        for (name, v, unit) in [("gain", self.gain, ""), ("integral_gain", self.integral_gain, " 1/s")] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!("`{}` = {v}{unit}: give a gain of 0 or more", field(name)));
            }
        }
        if self.gain == 0.0 && self.integral_gain == 0.0 {
            return Err(format!(
                "`{}` and `{}` are both 0: the governor would never move",
                field("gain"),
                field("integral_gain")
            ));
        }
        if !(self.slew > 0.0 && self.slew.is_finite()) {
            return Err(format!("`{}` = {} 1/s: give a positive rate of change", field("slew"), self.slew));
        }
        Ok(())
    }
}

impl GuardSpec {
    fn validate(&self, monitor_arm_arm: f64) -> Result<(), String> {
        if !(self.clearance >= monitor_arm_arm && self.clearance.is_finite()) {
            return Err(format!(
                "`guard.clearance` = {} m: the guard must keep at least the monitor's clearance.arm_arm ({monitor_arm_arm} m)",
                self.clearance
            ));
        }
        if !(self.time >= 0.0 && self.time.is_finite()) {
            return Err(format!("`guard.time` = {} s: give a time to contact of 0 s or more", self.time));
        }
        if !(self.release > self.clearance && self.release.is_finite()) {
            return Err(format!(
                "`guard.release` = {} m: give a distance beyond guard.clearance ({} m), or a hold would end as it starts",
                self.release, self.clearance
            ));
        }
        if !(self.max_hold > 0.0 && self.max_hold.is_finite()) {
            return Err(format!("`guard.max_hold` = {} s: give a positive time", self.max_hold));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_bad_settings_name_their_field() {
        let on = SupervisorSpec {
            governor: Some(GovernorSpec::default()),
            guard: Some(GuardSpec::default()),
            clocks: Clocks::PerArm,
        };
        assert_eq!(on.validate(0.2), Ok(()));
        let governor = |g: GovernorSpec| SupervisorSpec { governor: Some(g), ..SupervisorSpec::default() };
        let guard = |g: GuardSpec| SupervisorSpec { guard: Some(g), ..SupervisorSpec::default() };
        for (spec, field) in [
            (governor(GovernorSpec { rate_min: -0.1, ..GovernorSpec::default() }), "governor.rate_min"),
            (governor(GovernorSpec { rate_min: 0.0, ..GovernorSpec::default() }), "governor.rate_min"),
            (governor(GovernorSpec { rate_max: 0.01, ..GovernorSpec::default() }), "governor.rate_max"),
            (governor(GovernorSpec { power_set_point: 1.2, ..GovernorSpec::default() }), "governor.power_set_point"),
            (governor(GovernorSpec { effort_set_point: 0.0, ..GovernorSpec::default() }), "governor.effort_set_point"),
            (governor(GovernorSpec { gain: -1.0, ..GovernorSpec::default() }), "governor.gain"),
            (governor(GovernorSpec { slew: 0.0, ..GovernorSpec::default() }), "governor.slew"),
            (guard(GuardSpec { clearance: 0.1, ..GuardSpec::default() }), "guard.clearance"),
            (guard(GuardSpec { time: -1.0, ..GuardSpec::default() }), "guard.time"),
            (guard(GuardSpec { release: 0.3, ..GuardSpec::default() }), "guard.release"),
            (guard(GuardSpec { max_hold: 0.0, ..GuardSpec::default() }), "guard.max_hold"),
        ] {
            let message = spec.validate(0.2).expect_err(field);
            assert!(message.starts_with(&format!("`{field}`")), "{field}: {message}");
        }
    }
}
