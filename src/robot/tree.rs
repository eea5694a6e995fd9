//! The parts of a robot's kinematic tree: links, joints, limits, inertials, collision
//! shapes and degrees of freedom, and the pose type every stage uses.

use rapier3d::na::{Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A rigid transform in f64; all kinematics is done in f64.
pub type Pose = rapier3d::na::IsometryMatrix3<f64>;

/// The two arms. `Arm::Left` has its yaw joint at +y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Arm {
    Left,
    Right,
}

impl Arm {
    /// Both arms, left first (the order of every `[_; 2]` in this crate).
    pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

    /// 0 for the left arm, 1 for the right.
    pub fn index(self) -> usize {
        self as usize
    }

    /// "left" or "right".
    pub fn name(self) -> &'static str {
        match self {
            Arm::Left => "left",
            Arm::Right => "right",
        }
    }
}

/// The names that tie a URDF to the DACR shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotNames {
    /// The prismatic joint that carries both arms (default: `rail`).
    pub rail: String,
    /// The left cutter-head link (default: `left_cutter`).
    pub left_tip: String,
    /// The right cutter-head link (default: `right_cutter`).
    pub right_tip: String,
}

impl Default for RobotNames {
    fn default() -> Self {
        RobotNames { rail: "rail".into(), left_tip: "left_cutter".into(), right_tip: "right_cutter".into() }
    }
}

/// How a joint moves its child.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    /// Rotation about the axis; `continuous` joints are revolute with infinite limits.
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// Position, effort and velocity limits of a movable joint (SI units; rad for angles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
    /// N or N·m.
    pub effort: f64,
    /// m/s or rad/s.
    pub velocity: f64,
}

impl Limits {
    /// Whether `value` lies in [lower, upper].
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }
}

/// One joint of the tree.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Index of the parent link in `Robot::links`.
    pub parent: usize,
    /// Index of the child link in `Robot::links`.
    pub child: usize,
    /// Child joint frame in the parent link's frame, at zero joint coordinate.
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits; `None` for fixed joints.
    pub limits: Option<Limits>,
    /// Viscous damping from `<dynamics damping>` (N·s/m or N·m·s/rad).
    pub damping: f64,
    /// Coulomb friction from `<dynamics friction>` (N or N·m).
    pub friction: f64,
    /// Column of this joint in the joint vector; `None` for fixed joints.
    pub dof: Option<usize>,
}

/// Mass properties of a link, in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub center: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in link axes, kg·m².
    pub inertia: Matrix3<f64>,
}

/// A collision primitive, as the URDF gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geometry {
    /// Full side lengths, m.
    Box {
        size: Vector3<f64>,
    },
    /// Along the local z axis.
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// Along the local z axis; `length` is that of the cylindrical part.
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
}

/// One `<collision>` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionShape {
    /// Shape frame in the link frame.
    pub origin: Pose,
    pub geometry: Geometry,
}

/// One link of the tree.
#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    /// Index of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// `None` for a link without mass (allowed only where nothing moves it).
    pub inertial: Option<Inertial>,
    pub collisions: Vec<CollisionShape>,
    /// The arm this link belongs to (below that arm's first own joint), if any.
    pub arm: Option<Arm>,
}

/// How many columns a [`JointValues`] holds inline, without allocating (the shipped
/// robot has 7: the rail and three joints an arm).
pub const INLINE_JOINTS: usize = 8;

/// One value a degree of freedom, in column order, held inline for up to
/// [`INLINE_JOINTS`] columns (a larger robot's spill to the heap): the joint vectors of
/// the records a run keeps every control step.
pub type JointValues = smallvec::SmallVec<[f64; INLINE_JOINTS]>;

/// A degree of freedom: one movable joint on one of the two chains.
#[derive(Clone, Debug)]
pub struct Dof {
    pub name: String,
    /// Index in `Robot::joints`.
    pub joint: usize,
    pub kind: JointKind,
    pub limits: Limits,
    /// The arm whose own joint this is; `None` for joints shared by both (the rail).
    pub arm: Option<Arm>,
}

/// A URDF `<origin xyz rpy>`: rotation Rz(yaw)·Ry(pitch)·Rx(roll), then translation.
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    let rotation = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]).to_rotation_matrix();
    Pose::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_is_fixed_axis_roll_pitch_yaw() {
        // yaw of 90 degrees turns x into y
        let p = pose_from_xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let x = p.rotation * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-15);
        // pitch of 90 degrees turns z into x
        let p = pose_from_xyz_rpy([0.0; 3], [0.0, std::f64::consts::FRAC_PI_2, 0.0]);
        assert!((p.rotation * Vector3::z() - Vector3::x()).norm() < 1e-15);
    }
}
