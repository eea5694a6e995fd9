//! Head position ⇒ one arm's joints, in closed form.
//!
//! For arms of the DACR's structure: a yaw joint about a vertical axis, a pitch joint
//! about a horizontal axis across the arm's heading, and a telescopic boom through the
//! pitch axis. The dimensions (yaw axis, yaw-to-pitch distance a2, pitch height,
//! heading and sign conventions, head offset along the boom) are read off the robot's
//! own forward kinematics, so the solver works for any URDF of that structure and is
//! checked against it when it is built.

use std::f64::consts::PI;

use rapier3d::na::Vector3;

use crate::robot::kinematics::Kinematics;
use crate::robot::{Arm, JointKind, Robot};

/// Why an arm has no closed-form inverse kinematics.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the {arm} arm is not of the yaw, pitch, boom form needed for closed-form inverse kinematics: {reason}")]
pub struct NotYawPitchBoom {
    pub arm: &'static str,
    pub reason: String,
}

/// The dimensions of one yaw–pitch–boom arm, read off the robot at rail position 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmGeometry {
    /// Columns of the yaw, pitch and boom joints.
    pub dofs: [usize; 3],
    /// A point on the yaw axis, root frame, rail at 0, m.
    pub yaw_point: Vector3<f64>,
    /// The rail's direction of travel (unit).
    pub rail_axis: Vector3<f64>,
    /// Heading (angle from +x, counter-clockwise) of the boom at yaw = 0, rad.
    pub heading_at_zero: f64,
    /// +1 if a positive yaw turns the arm counter-clockwise seen from above, else −1.
    pub yaw_sign: f64,
    /// Horizontal distance from the yaw axis to the pitch axis along the heading (a2), m.
    pub reach_to_pitch: f64,
    /// Height of the pitch axis, root frame, m.
    pub pitch_height: f64,
    /// +1 if a positive pitch raises the boom, else −1.
    pub pitch_sign: f64,
    /// Head distance from the pitch axis minus the boom coordinate, m.
    pub head_offset: f64,
}

impl ArmGeometry {
    /// Reads an arm's dimensions off the robot and checks the closed form against the
    /// robot's forward kinematics.
    pub fn of(robot: &Robot, arm: Arm) -> Result<ArmGeometry, NotYawPitchBoom> {
        let fail = |reason: &str| NotYawPitchBoom { arm: arm.name(), reason: reason.to_string() };
        let own: Vec<usize> = robot.arm_dofs(arm).collect();
        let kinds: Vec<JointKind> = own.iter().map(|&d| robot.dofs[d].kind).collect();
        if kinds != [JointKind::Revolute, JointKind::Revolute, JointKind::Prismatic] {
            return Err(fail("its own joints must be revolute (yaw), revolute (pitch), prismatic (boom)"));
        }
        let shared: Vec<usize> =
            robot.dofs.iter().enumerate().filter(|(_, d)| d.arm.is_none()).map(|(i, _)| i).collect();
        if shared != [robot.rail] {
            return Err(fail("the rail must be the only joint the two arms share"));
        }
        let dofs = [own[0], own[1], own[2]];
        let boom_at = 0.5 * (robot.dofs[dofs[2]].limits.lower.max(-1e3) + robot.dofs[dofs[2]].limits.upper.min(1e3));
        let mut q = vec![0.0; robot.ndofs()];
        q[dofs[2]] = boom_at;
        let kin = Kinematics::at(robot, &q);
        let frames = &kin.joint_frames[arm.index()];
        let frame_of = |dof: usize| frames.iter().find(|f| f.dof == dof).copied().expect("a chain joint");
        let (rail, yaw, pitch, boom) = (frame_of(robot.rail), frame_of(dofs[0]), frame_of(dofs[1]), frame_of(dofs[2]));
        let vertical = yaw.axis.z.abs();
        if (vertical - 1.0).abs() > 1e-9 {
            return Err(fail("the yaw axis is not vertical"));
        }
        if pitch.axis.z.abs() > 1e-9 || boom.axis.z.abs() > 1e-9 {
            return Err(fail("at zero pitch the pitch axis and the boom must be horizontal"));
        }
        if pitch.axis.dot(&boom.axis).abs() > 1e-9 {
            return Err(fail("the boom is not perpendicular to the pitch axis"));
        }
        let to_pitch = pitch.origin - yaw.origin;
        let lateral = to_pitch.x * -boom.axis.y + to_pitch.y * boom.axis.x;
        if lateral.abs() > 1e-9 {
            return Err(fail("the pitch axis is offset sideways from the arm's vertical plane"));
        }
        let head = kin.heads[arm.index()].translation.vector;
        let boom_line = (head - pitch.origin).cross(&boom.axis).norm();
        if boom_line > 1e-9 {
            return Err(fail("the head centre is not on the boom axis through the pitch axis"));
        }
        let raise = pitch.axis.cross(&boom.axis).z;
        let geometry = ArmGeometry {
            dofs,
            yaw_point: yaw.origin,
            rail_axis: rail.axis,
            heading_at_zero: boom.axis.y.atan2(boom.axis.x),
            yaw_sign: yaw.axis.z.signum(),
            reach_to_pitch: to_pitch.x * boom.axis.x + to_pitch.y * boom.axis.y,
            pitch_height: pitch.origin.z,
            pitch_sign: raise.signum(),
            head_offset: (head - pitch.origin).dot(&boom.axis) - boom_at,
        };
        geometry.check_against(robot, arm).map_err(|reason| fail(&reason))?;
        Ok(geometry)
    }

    /// Joint values (yaw, pitch, boom) that put the head centre at `head` (root frame)
    /// with the rail at `rail`. The yaw angle is taken within ±π of `yaw_near`.
    pub fn solve(&self, head: &Vector3<f64>, rail: f64, yaw_near: f64) -> [f64; 3] {
        let d = head - (self.yaw_point + self.rail_axis * rail);
        let heading = d.y.atan2(d.x);
        let raw = (heading - self.heading_at_zero) * self.yaw_sign;
        let yaw = raw + (2.0 * PI) * ((yaw_near - raw) / (2.0 * PI)).round();
        let horizontal = d.x.hypot(d.y) - self.reach_to_pitch;
        let vertical = head.z - self.pitch_height;
        let pitch = vertical.atan2(horizontal) * self.pitch_sign;
        let boom = horizontal.hypot(vertical) - self.head_offset;
        [yaw, pitch, boom]
    }

    /// Holds the closed form to the robot's forward kinematics at sampled joint values.
    fn check_against(&self, robot: &Robot, arm: Arm) -> Result<(), String> {
        let mut q = vec![0.0; robot.ndofs()];
        for (k, (yaw, pitch, rail)) in [(0.3, 0.2, 0.0), (-1.1, 0.9, 1.5), (2.0, -0.4, -0.7)].iter().enumerate() {
            q[robot.rail] = *rail;
            q[self.dofs[0]] = *yaw;
            q[self.dofs[1]] = *pitch;
            q[self.dofs[2]] = 3.0 + k as f64;
            let head = crate::robot::kinematics::head_poses(robot, &q)[arm.index()].translation.vector;
            let solved = self.solve(&head, *rail, *yaw);
            let expected = [*yaw, *pitch, q[self.dofs[2]]];
            if solved.iter().zip(expected).any(|(a, b)| (a - b).abs() > 1e-9) {
                return Err(format!("the closed form gives {solved:?} where the joints were {expected:?}"));
            }
        }
        Ok(())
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
    fn the_shipped_arms_have_the_papers_dimensions() {
        let robot = robot();
        let left = ArmGeometry::of(&robot, Arm::Left).unwrap();
        assert!((left.yaw_point - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
        assert!((left.reach_to_pitch - 1.0).abs() < 1e-12);
        assert!((left.heading_at_zero - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!((left.yaw_sign, left.pitch_sign), (1.0, 1.0));
        assert!(left.head_offset.abs() < 1e-12);
        let right = ArmGeometry::of(&robot, Arm::Right).unwrap();
        assert!((right.heading_at_zero + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn solving_a_forward_kinematics_head_gives_back_the_joints() {
        let robot = robot();
        for arm in Arm::BOTH {
            let geometry = ArmGeometry::of(&robot, arm).unwrap();
            for (yaw, pitch, boom, rail) in [(-0.4, 0.3, 4.2, 0.5), (0.9, 1.0, 4.8, 2.0), (-1.5, 0.0, 4.1, 0.0)] {
                let mut q = vec![0.0; 7];
                q[0] = rail;
                q[geometry.dofs[0]] = yaw;
                q[geometry.dofs[1]] = pitch;
                q[geometry.dofs[2]] = boom;
                let head = crate::robot::kinematics::head_poses(&robot, &q)[arm.index()].translation.vector;
                let solved = geometry.solve(&head, rail, 0.0);
                for (got, want) in solved.iter().zip([yaw, pitch, boom]) {
                    assert!((got - want).abs() < 1e-12, "{}: {solved:?} vs {:?}", arm.name(), [yaw, pitch, boom]);
                }
            }
        }
    }

    #[test]
    fn an_arm_with_an_elbow_has_no_closed_form() {
        let robot =
            Robot::load(Path::new("tests/fixtures/urdf/three_pitch_links.urdf"), &RobotNames::default()).unwrap();
        let error = ArmGeometry::of(&robot, Arm::Left).unwrap_err();
        assert!(error.to_string().contains("yaw, pitch, boom"), "{error}");
    }
}
