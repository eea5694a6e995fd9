//! `dacr`: a physics co-simulation of a dual-arm cutting robot (DACR) for coal-mine
//! laneways, after Liu et al., "On the Relative Kinematics and Control of Dual-Arm
//! Cutting Robots for a Coal Mine", Actuators 2024, 13, 157.
//!
//! Modules in data-flow order:
//!
//! - [`error`]: what can be wrong with an input, naming the file, the place and the fix
//! - [`urdf_document`]: URDF text ⇒ checked (every number, required part and shape, with its line and column)
//! - [`robot`]: URDF ⇒ `Robot`, the immutable kinematic tree (rail + two arms)
//! - [`kinematics`]: (`Robot`, q) ⇒ link poses, head poses, Jacobians, relative Jacobian J_R
//! - [`pseudo_inverse`]: J ⇒ damped pseudo-inverse by SVD, with the singular values
//! - [`random`], [`batch_fk`], [`reach`] ⇒ [`workspace`] ⇒ [`section`] ⇒ [`workspace_report`]:
//!   the associated workspace (Algorithm 1 and an exact grid) and the sections it covers
//! - [`plan`]: a section ⇒ a cutting cycle (S paths, joint points, timing) as a scenario
//! - [`rock`]: `RockSpec` ⇒ the rock ahead of the face (strata, strength field), what the
//!   drums remove from it (`Face::cut`) and the forming quality of the section left

pub mod batch_fk;
pub(crate) mod chain;
pub mod controller;
pub mod error;
pub mod guard;
pub mod ik;
pub mod kinematics;
pub mod laneway;
pub mod model;
pub mod monitor;
pub mod output;
pub mod plan;
pub mod plant;
pub mod plot;
pub mod pseudo_inverse;
pub mod random;
pub mod reach;
pub mod report;
pub mod robot;
pub mod rock;
pub mod scenario;
pub mod section;
pub mod sim;
pub mod summary;
pub mod sweep;
pub mod trajectory;
pub mod urdf_document;
pub mod workspace;
pub mod workspace_report;

pub use error::{OutOfLimits, RobotError, ScenarioError};
pub use kinematics::{Kinematics, RelativePose, head_poses, link_poses};
pub use pseudo_inverse::{PseudoInverse, damped_pseudo_inverse};
pub use robot::{Arm, Pose, Robot, RobotNames};

/// The linear algebra crate of the physics engine, re-exported so users build one copy.
pub use rapier3d::na;
