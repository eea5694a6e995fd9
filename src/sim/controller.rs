//! (JointState, t) ⇒ Command: the closed-loop relative kinematic controller of Eq. (10).
//!
//! q̇ = J_R⁺ (Ẋ_Rd + K1 e) + (I − J_R⁺ J_R) q̇_N over the arm joints, with e = X_Rd − X_R
//! (Eq. 8: position difference and the rotation vector of R_d Rᵀ, in the left head's
//! frame). In mode 2 the rail is driven at V and not solved for, in mode 1 it is held;
//! its column of J_R is zero in any case. Discretised at the control rate:
//!
//! - K1 is applied per control step: with the rate K1 e / Δt the error shrinks by
//!   (1 − K1) a step (dacr-geometry.md, item 5);
//! - Ẋ_Rd is the secant (X_Rd(t + Δt) ⊖ X_Rd(t)) / Δt over the coming period;
//! - J_R is evaluated at the configuration predicted for the middle of the period
//!   (`JacobianAt::Midpoint`, second-order accurate) or where it is (`Start`, the plain
//!   Euler form; its linearisation error is about ten times larger on Table 2's path).
//!
//! With `ControlLaw::JointSpace` the arms are driven instead by conventional joint-space
//! tracking, q̇ = (q_d(t + Δt) − q_d(t)) / Δt + K_q (q_d − q) on every arm joint: the plan's
//! rate over the period plus a position loop, with no relative feedback; e, X_R and the
//! smallest singular value of J_R are still computed for the record.
//!
//! The commanded arm rates are scaled down together, if need be, so that none exceeds
//! its velocity limit: the direction of the relative motion is kept.

use rapier3d::na::{DVector, Vector6};

use crate::robot::kinematics::{Kinematics, RelativePose};
use crate::robot::pseudo_inverse::{PseudoInverseError, damped_pseudo_inverse};
use crate::scenario::{ControlLaw, JacobianAt, NullSpace};
use crate::sim::model::Model;
use crate::sim::plant::{Command, JointState};
use crate::sim::trajectory::JointTarget;

/// The command and what the controller saw on the way to it.
#[derive(Clone, Debug)]
pub struct ControlStep {
    pub command: Command,
    /// The plan at this instant.
    pub target: JointTarget,
    /// X_Rd: the desired relative pose.
    pub desired: RelativePose,
    /// X_R: the measured relative pose.
    pub measured: RelativePose,
    /// e = X_Rd − X_R (position, then rotation vector).
    pub error: Vector6<f64>,
    /// The smallest singular value of J_R at the measured configuration.
    pub min_singular_value: f64,
    /// The factor (≤ 1) the arm rates were scaled by to respect the velocity limits.
    pub rate_scale: f64,
}

impl ControlStep {
    /// |e_p|, the norm of the relative-position error, m.
    pub fn position_error(&self) -> f64 {
        self.error.fixed_rows::<3>(0).norm()
    }
}

/// A controller step that could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("the relative Jacobian at t = {t:.2} s: {source}")]
    Jacobian {
        t: f64,
        #[source]
        source: PseudoInverseError,
    },
    /// A commanded rate that is not finite.
    #[error("the controller diverged at t = {t:.2} s: the rate of joint `{joint}` is {value}")]
    NonFinite { t: f64, joint: String, value: f64 },
}

/// One control step of Eq. (10) at time `t` from the measured state.
pub fn command(model: &Model, state: &JointState, t: f64) -> Result<ControlStep, ControlError> {
    let robot = &model.robot;
    let params = &model.controller;
    let dt = model.control_period;
    let n = robot.ndofs();

    // the plan now and at the end of the period
    let target = model.reference.at(t);
    let next = model.reference.at(t + dt);
    let desired = Kinematics::at(robot, &target.q).relative_pose();
    let desired_next = Kinematics::at(robot, &next.q).relative_pose();

    // measured relative pose and error (Eq. 8)
    let kin = Kinematics::at(robot, &state.q);
    let measured = kin.relative_pose();
    let error = measured.error_to(&desired);

    // desired relative rate over the period plus the per-step correction K1 e
    let feed_forward = desired.error_to(&desired_next) / dt;
    let task = feed_forward + Vector6::from_fn(|i, _| params.gains[i] * error[i] / dt);

    // null-space motion: follow the plan where the relative task leaves the joints free
    let arm = |d: usize| d != robot.rail;
    let q_dot_null = match params.null_space {
        NullSpace::TrackPlan => DVector::from_fn(n, |d, _| {
            if arm(d) { target.q_dot[d] + params.null_space_gain * (target.q[d] - state.q[d]) } else { 0.0 }
        }),
        NullSpace::MinimumNorm => DVector::zeros(n),
    };

    // solve Eq. (10) over the arm joints, at the start or the predicted middle
    let jacobian_error = |source| ControlError::Jacobian { t, source };
    let solve = |j_r: &rapier3d::na::Matrix6xX<f64>| -> Result<(DVector<f64>, f64), ControlError> {
        let mut j = j_r.clone();
        j.column_mut(robot.rail).fill(0.0);
        let pinv = damped_pseudo_inverse(&j, params.damping).map_err(jacobian_error)?;
        let primary = &pinv.matrix * task;
        let projected = &q_dot_null - &pinv.matrix * (&j * &q_dot_null);
        Ok((primary + projected, pinv.min_singular_value()))
    };
    let (mut rates, min_singular_value) = solve(&kin.relative_jacobian())?;
    if params.law == ControlLaw::JointSpace {
        // joint-space tracking instead: the plan's rate over the period plus a position loop
        rates = DVector::from_fn(n, |d, _| {
            if arm(d) { (next.q[d] - target.q[d]) / dt + params.joint_gain * (target.q[d] - state.q[d]) } else { 0.0 }
        });
    } else if params.jacobian_at == JacobianAt::Midpoint {
        let mid: Vec<f64> = (0..n).map(|d| state.q[d] + 0.5 * dt * rates[d]).collect();
        rates = solve(&Kinematics::at(robot, &mid).relative_jacobian())?.0;
    }

    // respect the velocity limits, keeping the direction
    let mut rate_scale: f64 = 1.0;
    for d in (0..n).filter(|&d| arm(d)) {
        let limit = robot.dofs[d].limits.velocity;
        if rates[d].abs() > limit {
            rate_scale = rate_scale.min(limit / rates[d].abs());
        }
    }
    if let Some(d) = (0..n).find(|&d| !rates[d].is_finite()) {
        return Err(ControlError::NonFinite { t, joint: robot.dofs[d].name.clone(), value: rates[d] });
    }
    let mut q_dot: Vec<f64> = (0..n).map(|d| if arm(d) { rates[d] * rate_scale } else { 0.0 }).collect();
    q_dot[robot.rail] = target.q_dot[robot.rail];
    Ok(ControlStep {
        command: Command { q_dot, rail_position: target.q[robot.rail] },
        target,
        desired,
        measured,
        error,
        min_singular_value,
        rate_scale,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn a_non_finite_measurement_is_an_error_not_a_nan_command() {
        let file = Scenario::from_ron_str("(duration: 1.0)", std::path::Path::new("test.ron"), &[]).unwrap();
        let model = Model::build(&file).unwrap();
        let mut q = model.initial.clone();
        q[2] = f64::NAN;
        let state = JointState { t: 0.0, q, q_dot: vec![0.0; 7] };
        assert!(command(&model, &state, 0.0).is_err());
    }

    #[test]
    fn on_the_path_the_error_is_zero_and_the_command_is_the_planned_rate() {
        let file = Scenario::from_ron_str("(initial: (joints: None))", std::path::Path::new("test.ron"), &[]).unwrap();
        let model = Model::build(&file).unwrap();
        let t = 5.0;
        let target = model.reference.at(t);
        let state = JointState { t, q: target.q.clone(), q_dot: target.q_dot.clone() };
        let step = command(&model, &state, t).unwrap();
        assert!(step.error.norm() < 1e-12, "{}", step.error);
        // the secant over the period and the midpoint Jacobian reproduce the plan's step
        let next = model.reference.at(t + model.control_period);
        for d in 1..7 {
            let planned = (next.q[d] - target.q[d]) / model.control_period;
            assert!(
                (step.command.q_dot[d] - planned).abs() < 2e-3,
                "joint {d}: {} vs {planned}",
                step.command.q_dot[d]
            );
        }
    }
}
