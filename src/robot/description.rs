//! `Robot`: the immutable kinematic description of a dual-arm cutting robot, checked and
//! indexed once (built from a URDF by `urdf.rs`).
//!
//! The user names the rail joint and the two tip links (the cutter heads); any URDF
//! of that shape is accepted: a prismatic rail carrying two serial chains of
//! revolute, continuous, prismatic and fixed joints. Every number is checked to be
//! a number where the XML has it (so an error gives its line and column), finite and
//! within what the single-precision physics holds, every limit ordered, every moving
//! link to have a positive mass and a physical inertia. After `Robot::load` succeeds nothing downstream can fail on the
//! robot's description.
//!
//! Degrees of freedom are numbered once, as the columns of every Jacobian: the
//! joints shared by both chains from the root outwards (for the DACR: the rail),
//! then the left arm's joints from the rail outwards, then the right arm's.

use std::path::PathBuf;

use rapier3d_urdf::urdf_rs;

use crate::robot::chain::Chains;
use crate::robot::tree::{Arm, Dof, Joint, Link};

/// A dual-arm cutting robot: the immutable kinematic description.
#[derive(Clone, Debug)]
pub struct Robot {
    /// `<robot name>`.
    pub name: String,
    /// The URDF it was read from.
    pub file: PathBuf,
    /// Links in tree order: every parent before its children; `links[0]` is the root.
    pub links: Vec<Link>,
    /// Joints in the order of their child links: `joints[i].child == i + 1`.
    pub joints: Vec<Joint>,
    /// Degrees of freedom in column order.
    pub dofs: Vec<Dof>,
    /// The rail's column in `dofs`.
    pub rail: usize,
    /// The two tip links (cutter heads), indices in `links`, left first.
    pub tips: [usize; 2],
    /// Each tip's cutting drum, an index into its link's `collisions`: the collision
    /// named `drum`, else the tip's only cylinder centred on its origin; `None`: the head
    /// has no drum and cannot cut. Every other shape in rock is a collision.
    pub drums: [Option<usize>; 2],
    /// Each arm's columns from the root to its tip (shared ones included).
    pub chain_dofs: [Vec<usize>; 2],
    /// Both chains compiled for forward kinematics.
    pub(crate) chains: Chains,
    /// The parsed URDF, for building the physics from it.
    pub(crate) urdf: urdf_rs::Robot,
}

impl Robot {
    /// Number of degrees of freedom (columns of the Jacobians).
    pub fn ndofs(&self) -> usize {
        self.dofs.len()
    }

    /// The arm's own columns (without the shared ones), from the rail outwards.
    pub fn arm_dofs(&self, arm: Arm) -> impl Iterator<Item = usize> + '_ {
        self.dofs.iter().enumerate().filter(move |(_, d)| d.arm == Some(arm)).map(|(i, _)| i)
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Column of the movable joint named `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// The first joint value outside its limits, if any.
    pub fn check_limits(&self, q: &[f64]) -> Result<(), crate::io::error::OutOfLimits> {
        for (dof, &value) in self.dofs.iter().zip(q) {
            if !dof.limits.contains(value) {
                return Err(crate::io::error::OutOfLimits {
                    joint: dof.name.clone(),
                    value,
                    lower: dof.limits.lower,
                    upper: dof.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// This robot with the position limits of some joints replaced; a bound that is
    /// `None` is lifted (±∞). An error names the joint that does not exist or the range
    /// that is inverted.
    pub fn with_position_limits(
        &self,
        overrides: &[(String, Option<f64>, Option<f64>)],
    ) -> Result<Robot, crate::io::error::LimitOverrideError> {
        let mut robot = self.clone();
        for (name, lower, upper) in overrides {
            let d = robot.dof_index(name).ok_or_else(|| crate::io::error::LimitOverrideError::UnknownJoint {
                name: name.clone(),
                known: self.dof_names(),
            })?;
            let lower = lower.unwrap_or(f64::NEG_INFINITY);
            let upper = upper.unwrap_or(f64::INFINITY);
            if lower > upper {
                return Err(crate::io::error::LimitOverrideError::Inverted { name: name.clone(), lower, upper });
            }
            let dof = &mut robot.dofs[d];
            dof.limits.lower = lower;
            dof.limits.upper = upper;
            let limits = dof.limits;
            robot.joints[dof.joint].limits = Some(limits);
        }
        Ok(robot)
    }

    /// The names of the degrees of freedom, comma-separated, in column order.
    pub fn dof_names(&self) -> String {
        self.dofs.iter().map(|d| d.name.as_str()).collect::<Vec<_>>().join(",")
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::robot::tree::RobotNames;

    const SHIPPED: &str = include_str!("../../urdf/dacr.urdf");

    fn shipped() -> Robot {
        Robot::from_urdf_str(SHIPPED, Path::new("urdf/dacr.urdf"), &RobotNames::default()).unwrap()
    }

    #[test]
    fn shipped_robot_has_the_papers_seven_columns_in_order() {
        let robot = shipped();
        assert_eq!(robot.dof_names(), "rail,left_yaw,left_pitch,left_boom,right_yaw,right_pitch,right_boom");
        assert_eq!(robot.rail, 0);
        assert_eq!(robot.chain_dofs[0], vec![0, 1, 2, 3]);
        assert_eq!(robot.chain_dofs[1], vec![0, 4, 5, 6]);
    }

    #[test]
    fn links_are_in_tree_order_and_know_their_arm() {
        let robot = shipped();
        assert_eq!(robot.links[0].name, "base");
        for (i, joint) in robot.joints.iter().enumerate() {
            assert_eq!(joint.child, i + 1, "joint `{}`", joint.name);
            assert!(joint.parent < joint.child, "joint `{}`: parent after child", joint.name);
        }
        let arm_of = |name: &str| robot.links[robot.link_index(name).unwrap()].arm;
        assert_eq!(arm_of("carriage"), None);
        assert_eq!(arm_of("left_turret"), Some(Arm::Left));
        assert_eq!(arm_of("left_cutter"), Some(Arm::Left));
        assert_eq!(arm_of("right_arm"), Some(Arm::Right));
    }

    #[test]
    fn boom_limits_are_the_papers_boom_lengths() {
        let robot = shipped();
        let boom = &robot.dofs[robot.dof_index("left_boom").unwrap()];
        assert_eq!((boom.limits.lower, boom.limits.upper), (4.08, 4.88));
        let yaw = &robot.dofs[robot.dof_index("right_yaw").unwrap()];
        assert_eq!((yaw.limits.lower, yaw.limits.upper), (0.0, std::f64::consts::FRAC_PI_2));
    }
}
