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
//!
//! A run keeps a [`ControllerState`]: the last step and room for every vector and matrix
//! on the way to it (the plan's targets, the forward kinematics, J_R, its pseudo-inverse),
//! sized once for the robot, so that a control step allocates nothing (up to
//! `INLINE_JOINTS` joints, see `pseudo_inverse`).

use rapier3d::na::{DVector, Matrix6xX, Rotation3, Vector3, Vector6};

use crate::robot::kinematics::{Kinematics, RelativePose};
use crate::robot::pseudo_inverse::{PseudoInverse, PseudoInverseError, damped_pseudo_inverse_into};
use crate::scenario::{ControlLaw, JacobianAt, NullSpace};
use crate::sim::model::Model;
use crate::sim::plant::{Command, JointState};
use crate::sim::trajectory::{JointTarget, PlanTimes};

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

/// What the controller keeps from one control step to the next: the step it computed
/// and room for everything on the way to it, sized once for the model's robot.
#[derive(Clone, Debug)]
pub struct ControllerState {
    /// The last step computed.
    step: ControlStep,
    /// The plan at the end of the period.
    next: JointTarget,
    /// Forward kinematics, at each configuration of a step in turn.
    kinematics: Kinematics,
    /// The configuration predicted for the middle of the period.
    mid: Vec<f64>,
    solver: Solver,
}

impl ControllerState {
    /// Room for the controller of `model`'s robot.
    pub fn new(model: &Model) -> ControllerState {
        let robot = &model.robot;
        let n = robot.ndofs();
        let step = ControlStep {
            command: Command { q_dot: vec![0.0; n], rail_position: 0.0 },
            target: JointTarget::zeros(n),
            desired: RelativePose { position: Vector3::zeros(), rotation: Rotation3::identity() },
            measured: RelativePose { position: Vector3::zeros(), rotation: Rotation3::identity() },
            error: Vector6::zeros(),
            min_singular_value: 0.0,
            rate_scale: 1.0,
        };
        ControllerState {
            step,
            next: JointTarget::zeros(n),
            kinematics: Kinematics::new(robot),
            mid: vec![0.0; n],
            solver: Solver {
                j_r: Matrix6xX::zeros(n),
                pinv: PseudoInverse::zeros(n),
                q_dot_null: DVector::zeros(n),
                rates: DVector::zeros(n),
                back: DVector::zeros(n),
            },
        }
    }
}

/// Eq. (10)'s solve over the arm joints, with room for its matrices and vectors.
#[derive(Clone, Debug)]
struct Solver {
    /// J_R with the rail's column removed.
    j_r: Matrix6xX<f64>,
    /// J_R⁺ and the singular values of J_R.
    pinv: PseudoInverse,
    /// q̇_N, the null-space motion.
    q_dot_null: DVector<f64>,
    /// The solved joint rates.
    rates: DVector<f64>,
    /// J_R⁺ J_R q̇_N.
    back: DVector<f64>,
}

impl Solver {
    /// q̇ = J_R⁺ task + (q̇_N − J_R⁺ J_R q̇_N) at the configuration of `kinematics`, into
    /// `rates`; the smallest singular value of J_R.
    fn solve(
        &mut self,
        kinematics: &Kinematics,
        rail: usize,
        damping: f64,
        task: &Vector6<f64>,
    ) -> Result<f64, PseudoInverseError> {
        kinematics.relative_jacobian_into(&mut self.j_r);
        self.j_r.column_mut(rail).fill(0.0);
        damped_pseudo_inverse_into(&self.j_r, damping, &mut self.pinv)?;
        self.rates.gemv(1.0, &self.pinv.matrix, task, 0.0);
        let j_q_null: Vector6<f64> = &self.j_r * &self.q_dot_null;
        self.back.gemv(1.0, &self.pinv.matrix, &j_q_null, 0.0);
        for ((rate, &null), &back) in self.rates.iter_mut().zip(&self.q_dot_null).zip(&self.back) {
            *rate += null - back;
        }
        Ok(self.pinv.min_singular_value())
    }
}

/// One control step of Eq. (10) at time `t` from the measured state.
pub fn command(model: &Model, state: &JointState, t: f64) -> Result<ControlStep, ControlError> {
    command_into(model, state, t, &mut ControllerState::new(model)).cloned()
}

/// [`command`] with the run's controller state: the step is computed into it, and
/// nothing is allocated for a robot of up to
/// [`INLINE_JOINTS`](crate::robot::INLINE_JOINTS) joints (the widest relative Jacobian
/// whose SVD runs on fixed sizes).
pub fn command_into<'a>(
    model: &Model,
    state: &JointState,
    t: f64,
    work: &'a mut ControllerState,
) -> Result<&'a ControlStep, ControlError> {
    let (now, next) = (PlanTimes::at(t), PlanTimes::at(t + model.control_period));
    command_at(model, state, t, (&now, &next), work)
}

/// [`command_into`] at time `t` with the plan read where its clocks stand now and at the
/// end of the period (a governed run's, `plan`): the relative controller tracks the plan
/// at the clocks' pace.
pub fn command_at<'a>(
    model: &Model,
    state: &JointState,
    t: f64,
    plan: (&PlanTimes, &PlanTimes),
    work: &'a mut ControllerState,
) -> Result<&'a ControlStep, ControlError> {
    let robot = &model.robot;
    let params = &model.controller;
    let dt = model.control_period;
    let n = robot.ndofs();
    let ControllerState { step, next, kinematics, mid, solver } = work;
    let target = &mut step.target;

    // the plan now and at the end of the period
    model.reference.at_times_into(plan.0, target);
    model.reference.at_times_into(plan.1, next);
    kinematics.update(robot, &target.q);
    let desired = kinematics.relative_pose();
    kinematics.update(robot, &next.q);
    let desired_next = kinematics.relative_pose();

    // measured relative pose and error (Eq. 8)
    kinematics.update(robot, &state.q);
    let measured = kinematics.relative_pose();
    let error = measured.error_to(&desired);

    // desired relative rate over the period plus the per-step correction K1 e
    let feed_forward = desired.error_to(&desired_next) / dt;
    let task = feed_forward + Vector6::from_fn(|i, _| params.gains[i] * error[i] / dt);

    // null-space motion: follow the plan where the relative task leaves the joints free
    let arm = |d: usize| d != robot.rail;
    for d in 0..n {
        solver.q_dot_null[d] = match params.null_space {
            NullSpace::TrackPlan if arm(d) => target.q_dot[d] + params.null_space_gain * (target.q[d] - state.q[d]),
            _ => 0.0,
        };
    }

    // solve Eq. (10) over the arm joints, at the start or the predicted middle
    let jacobian_error = |source| ControlError::Jacobian { t, source };
    let min_singular_value = solver.solve(kinematics, robot.rail, params.damping, &task).map_err(jacobian_error)?;
    let rates = &mut solver.rates;
    if params.law == ControlLaw::JointSpace {
        // joint-space tracking instead: the plan's rate over the period plus a position loop
        for d in 0..n {
            rates[d] = if arm(d) {
                (next.q[d] - target.q[d]) / dt + params.joint_gain * (target.q[d] - state.q[d])
            } else {
                0.0
            };
        }
    } else if params.jacobian_at == JacobianAt::Midpoint {
        for (d, m) in mid.iter_mut().enumerate() {
            *m = state.q[d] + 0.5 * dt * rates[d];
        }
        kinematics.update(robot, mid);
        solver.solve(kinematics, robot.rail, params.damping, &task).map_err(jacobian_error)?;
    }
    let rates = &solver.rates;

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
    let q_dot = &mut step.command.q_dot;
    for (d, v) in q_dot.iter_mut().enumerate() {
        *v = if arm(d) { rates[d] * rate_scale } else { 0.0 };
    }
    q_dot[robot.rail] = target.q_dot[robot.rail];
    step.command.rail_position = target.q[robot.rail];
    step.desired = desired;
    step.measured = measured;
    step.error = error;
    step.min_singular_value = min_singular_value;
    step.rate_scale = rate_scale;
    Ok(step)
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
