//! (&Robot, q) ⇒ poses and Jacobians, in f64, in the root frame (the world frame W).
//!
//! Forward kinematics of every link, the two cutter heads, each arm's geometric
//! Jacobian at its head centre, the pose of the right head in the left head's frame
//! (the paper's ³p₆ and ³R₆) and the 6 × n relative Jacobian J_R of Eq. (6).
//!
//! Eq. (6) prints the left block as +Ψ_R ³Ω₀ J_L; differentiating Eq. (5) gives
//! −Ψ_R ³Ω₀ J_L (the relative velocity decreases when the left head moves towards
//! the right one). We use the derived sign; a test holds J_R to finite differences.

use rapier3d::na::{Matrix6xX, Rotation3, Translation3, Unit, UnitQuaternion, Vector3, Vector6};

use wide::f64x2;

use crate::robot::chain::{Frame, Step, rotation_about};
use crate::robot::{Arm, JointKind, Pose, Robot};

/// One joint coordinate's motion of the child frame, in the joint frame.
fn joint_motion(kind: JointKind, axis: &Unit<Vector3<f64>>, q: f64) -> Pose {
    match kind {
        JointKind::Revolute => Pose::from_parts(Translation3::identity(), rotation_about(axis, q)),
        JointKind::Prismatic => Pose::from_parts(Translation3::from(axis.into_inner() * q), Rotation3::identity()),
        JointKind::Fixed => Pose::identity(),
    }
}

/// The pose of every link in the root frame, indexed as `Robot::links`.
pub fn link_poses(robot: &Robot, q: &[f64]) -> Vec<Pose> {
    assert_eq!(q.len(), robot.ndofs(), "one value per degree of freedom");
    let mut poses = Vec::with_capacity(robot.links.len());
    poses.push(Pose::identity());
    for joint in &robot.joints {
        let value = joint.dof.map_or(0.0, |d| q[d]);
        let pose = poses[joint.parent] * joint.origin * joint_motion(joint.kind, &joint.axis, value);
        poses.push(pose);
    }
    poses
}

/// The poses of the two tip links (cutter-head centres), left first.
pub fn head_poses(robot: &Robot, q: &[f64]) -> [Pose; 2] {
    assert_eq!(q.len(), robot.ndofs(), "one value per degree of freedom");
    let chains = &robot.chains;
    let mut branch = Frame::<f64>::identity();
    for step in &chains.prefix {
        branch.advance(step, q);
    }
    let ends = match &chains.paired {
        Some(paired) => {
            let mut both = Frame::<f64x2>::splat(&branch);
            both.advance_paired(paired, q);
            both.lanes()
        }
        None => Arm::BOTH.map(|arm| {
            let mut frame = branch;
            for step in &chains.branches[arm.index()] {
                frame.advance(step, q);
            }
            frame
        }),
    };
    [ends[0].pose(&chains.tip_offsets[0]), ends[1].pose(&chains.tip_offsets[1])]
}

/// A movable joint's axis and position in the root frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFrame {
    /// Column of the joint.
    pub dof: usize,
    pub kind: JointKind,
    /// Unit axis in the root frame.
    pub axis: Vector3<f64>,
    /// A point on the axis (the joint frame's origin) in the root frame.
    pub origin: Vector3<f64>,
}

/// The pose of the right head in the left head's frame (Eq. 5: ³p₆ and ³R₆).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelativePose {
    /// ³p₆, m.
    pub position: Vector3<f64>,
    /// ³R₆.
    pub rotation: Rotation3<f64>,
}

impl RelativePose {
    /// The rotation as a rotation vector (axis times angle, rad), in the left head's frame.
    pub fn rotation_vector(&self) -> Vector3<f64> {
        rotation_vector(&self.rotation)
    }

    /// The error e = X_d − X (Eq. 8): position difference, then the rotation vector of
    /// R_d Rᵀ, both in the left head's frame.
    pub fn error_to(&self, desired: &RelativePose) -> Vector6<f64> {
        let dp = desired.position - self.position;
        let dr = rotation_vector(&(desired.rotation * self.rotation.transpose()));
        Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
    }
}

/// The rotation vector (axis times angle in [0, π], rad) of a rotation matrix, accurate
/// for small angles too (through the quaternion and atan2, not acos of the trace).
pub fn rotation_vector(rotation: &Rotation3<f64>) -> Vector3<f64> {
    UnitQuaternion::from_rotation_matrix(rotation).scaled_axis()
}

/// Everything forward kinematics gives at one configuration: the heads and the joint frames.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// Cutter-head poses in the root frame, left first.
    pub heads: [Pose; 2],
    /// The movable joints of each chain, root to tip (shared joints in both).
    pub joint_frames: [Vec<JointFrame>; 2],
    ndofs: usize,
}

impl Kinematics {
    /// Forward kinematics of both chains at `q`.
    pub fn at(robot: &Robot, q: &[f64]) -> Kinematics {
        let mut kinematics = Kinematics::new(robot);
        kinematics.update(robot, q);
        kinematics
    }

    /// Room for the kinematics of `robot`, heads at the identity until [`Kinematics::update`].
    pub fn new(robot: &Robot) -> Kinematics {
        let chains = &robot.chains;
        let room = |arm: Arm| Vec::with_capacity(chains.prefix.len() + chains.branches[arm.index()].len());
        Kinematics { heads: [Pose::identity(); 2], joint_frames: Arm::BOTH.map(room), ndofs: robot.ndofs() }
    }

    /// Forward kinematics of both chains at `q`, in place: no allocation once made by
    /// [`Kinematics::new`] for the same robot.
    pub fn update(&mut self, robot: &Robot, q: &[f64]) {
        assert_eq!(q.len(), robot.ndofs(), "one value per degree of freedom");
        let chains = &robot.chains;
        // the shared joints, into both chains
        let [left, right] = &mut self.joint_frames;
        left.clear();
        let mut branch = Frame::<f64>::identity();
        for step in &chains.prefix {
            branch.enter_joint(step);
            left.push(frame_of(&branch, step));
            branch.apply_motion(step, q[step.dof]);
        }
        right.clear();
        right.extend_from_slice(left);
        // each arm's own joints, then its head
        for arm in Arm::BOTH {
            let frames = &mut self.joint_frames[arm.index()];
            let mut frame = branch;
            for step in &chains.branches[arm.index()] {
                frame.enter_joint(step);
                frames.push(frame_of(&frame, step));
                frame.apply_motion(step, q[step.dof]);
            }
            self.heads[arm.index()] = frame.pose(&chains.tip_offsets[arm.index()]);
        }
        self.ndofs = robot.ndofs();
    }

    /// The arm's geometric Jacobian at its head centre: 6 × n, root frame, linear rows
    /// first; columns of the other arm's joints are zero.
    pub fn arm_jacobian(&self, arm: Arm) -> Matrix6xX<f64> {
        let mut j = Matrix6xX::zeros(self.ndofs);
        for c in 0..self.ndofs {
            let (linear, angular) = self.arm_column(arm, c);
            j.fixed_view_mut::<3, 1>(0, c).copy_from(&linear);
            j.fixed_view_mut::<3, 1>(3, c).copy_from(&angular);
        }
        j
    }

    /// Column `dof` of the arm's geometric Jacobian, (linear, angular); zero for a joint
    /// that does not move the arm's head.
    fn arm_column(&self, arm: Arm, dof: usize) -> (Vector3<f64>, Vector3<f64>) {
        let tip = self.heads[arm.index()].translation.vector;
        match self.joint_frames[arm.index()].iter().rfind(|f| f.dof == dof) {
            Some(f) => match f.kind {
                JointKind::Revolute => (f.axis.cross(&(tip - f.origin)), f.axis),
                JointKind::Prismatic => (f.axis, Vector3::zeros()),
                JointKind::Fixed => (Vector3::zeros(), Vector3::zeros()),
            },
            None => (Vector3::zeros(), Vector3::zeros()),
        }
    }

    /// The right head's pose in the left head's frame.
    pub fn relative_pose(&self) -> RelativePose {
        let [left, right] = &self.heads;
        let r_left_t = left.rotation.transpose();
        RelativePose {
            position: r_left_t * (right.translation.vector - left.translation.vector),
            rotation: r_left_t * right.rotation,
        }
    }

    /// The relative Jacobian J_R (Eq. 6, left block with the derived sign):
    /// Ẋ_R = J_R q̇, with Ẋ_R the rate of ³p₆ and the relative angular velocity, both in
    /// the left head's frame.
    pub fn relative_jacobian(&self) -> Matrix6xX<f64> {
        let mut j_r = Matrix6xX::zeros(self.ndofs);
        self.relative_jacobian_into(&mut j_r);
        j_r
    }

    /// [`Kinematics::relative_jacobian`] into `j_r` (6 × n, every entry written), column by
    /// column from the two arms' Jacobian columns: no allocation.
    pub fn relative_jacobian_into(&self, j_r: &mut Matrix6xX<f64>) {
        assert_eq!(j_r.ncols(), self.ndofs, "one column per degree of freedom");
        let r = self.heads[0].rotation.transpose();
        let r = r.matrix();
        let p = self.relative_pose().position;
        let s = p.cross_matrix();
        for c in 0..self.ndofs {
            let (v_left, w_left) = self.arm_column(Arm::Left, c);
            let (v_right, w_right) = self.arm_column(Arm::Right, c);
            // ṗ_rel = Rᵀ(v_R − v_L) + S(p_rel) Rᵀ ω_L;  ω_rel = Rᵀ(ω_R − ω_L)
            let w_left_local = r * w_left;
            let linear = r * (v_right - v_left) + s * w_left_local;
            let angular = r * (w_right - w_left);
            j_r.fixed_view_mut::<3, 1>(0, c).copy_from(&linear);
            j_r.fixed_view_mut::<3, 1>(3, c).copy_from(&angular);
        }
    }
}

fn frame_of(joint_frame: &Frame<f64>, step: &Step) -> JointFrame {
    JointFrame {
        dof: step.dof,
        kind: step.kind,
        axis: Vector3::from(joint_frame.axis(step)),
        origin: Vector3::from(joint_frame.p),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotNames;
    use std::path::Path;

    fn robot() -> Robot {
        Robot::from_urdf_str(include_str!("../../urdf/dacr.urdf"), Path::new("urdf/dacr.urdf"), &RobotNames::default())
            .unwrap()
    }

    #[test]
    fn head_poses_equal_the_heads_of_link_poses() {
        let robot = robot();
        let q = [0.4, -0.8, 0.5, 4.3, 1.1, 0.2, 4.7];
        let all = link_poses(&robot, &q);
        let heads = head_poses(&robot, &q);
        let kin = Kinematics::at(&robot, &q);
        for arm in Arm::BOTH {
            let from_all = all[robot.tips[arm.index()]];
            assert!((from_all.to_homogeneous() - heads[arm.index()].to_homogeneous()).norm() < 1e-12);
            assert!((kin.heads[arm.index()].to_homogeneous() - heads[arm.index()].to_homogeneous()).norm() < 1e-12);
        }
    }

    #[test]
    fn relative_error_is_zero_at_the_desired_pose_and_antisymmetric_in_position() {
        let robot = robot();
        let a = Kinematics::at(&robot, &[0.0, -0.3, 0.4, 4.5, 0.2, 0.6, 4.2]).relative_pose();
        let b = Kinematics::at(&robot, &[0.0, -0.5, 0.1, 4.1, 0.9, 0.3, 4.8]).relative_pose();
        assert_eq!(a.error_to(&a), Vector6::zeros());
        let ab = a.error_to(&b);
        let ba = b.error_to(&a);
        assert!((ab.fixed_rows::<3>(0) + ba.fixed_rows::<3>(0)).norm() < 1e-15);
    }
}
