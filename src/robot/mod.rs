//! URDF ⇒ `Robot` ⇒ kinematics: the robot stage, independent of the physics engine.
//!
//! The URDF text is checked as a document (every number, required element and shape,
//! with its line and column), read into the immutable `Robot` (links, joints, limits,
//! shapes, degrees of freedom in column order), and its two chains compiled for forward
//! kinematics. On that: link and head poses, per-arm Jacobians, the relative Jacobian
//! J_R of Eq. 6, batched forward kinematics for the workspace sampler, closed-form
//! inverse kinematics of the yaw–pitch–boom arms, and the damped pseudo-inverse. The
//! public API speaks nalgebra only; nothing here knows rapier's dynamics.
//!
//! In data-flow order:
//! - [`urdf_document`]: URDF text ⇒ checked document
//! - [`tree`]: the parts (links, joints, limits, shapes, degrees of freedom, `Pose`)
//! - [`chain`]: the two chains' joints ⇒ compiled straight-line forward kinematics
//! - [`description`]: `Robot`, the immutable description, and its queries
//! - [`urdf`]: URDF ⇒ `Robot`
//! - [`kinematics`]: (`Robot`, q) ⇒ link poses, head poses, Jacobians, J_R (Eq. 6)
//! - [`batch_fk`]: many configurations ⇒ head centres, eight at a time
//! - [`ik`]: a head centre ⇒ the arm's joints, in closed form
//! - [`pseudo_inverse`]: J ⇒ damped pseudo-inverse by SVD, with the singular values

pub mod urdf_document;
pub mod tree;
pub(crate) mod chain;
pub mod description;
pub mod urdf;
pub mod kinematics;
pub mod batch_fk;
pub mod ik;
pub mod pseudo_inverse;

pub use description::Robot;
pub use tree::{
    Arm, CollisionShape, Dof, Geometry, INLINE_JOINTS, Inertial, Joint, JointKind, JointValues, Limits, Link, Pose,
    RobotNames,
};
