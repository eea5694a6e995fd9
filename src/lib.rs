//! `dacr`: a physics co-simulation of a dual-arm cutting robot (DACR) for coal-mine
//! laneways, after Liu et al., "On the Relative Kinematics and Control of Dual-Arm
//! Cutting Robots for a Coal Mine", Actuators 2024, 13, 157.
//!
//! Modules in data-flow order (the command line lives in the binary's `commands`):
/// Shared plumbing: errors naming file and place, atomic output folders, plots, the random stream, the panic guard.
pub mod io;
/// URDF ⇒ `Robot` ⇒ kinematics, J_R (Eq. 6), closed-form IK, pseudo-inverse.
pub mod robot;
/// A file name ⇒ where it is: as given, in `scenarios/`, or among the shipped files built in.
pub mod shipped;
/// RON file (+ `--set`) ⇒ `Scenario`, and the robot it names.
pub mod scenario;
/// `Scenario` ⇒ `Model` ⇒ the loop (trajectory, controller, plant, rock, loads, monitor) ⇒ `Run`.
pub mod sim;
/// (`Model`, `Run`) ⇒ `Summary`, figures, report.html and the files of the output folder.
pub mod output;
/// (Robot, spec) ⇒ the associated workspace (Algorithm 1, exact grids) ⇒ sections ⇒ report.
pub mod workspace;
/// A laneway section ⇒ a cutting cycle written as a scenario, verified by running it.
pub mod plan;
/// Sweep file ⇒ manifest ⇒ runs (in shards) ⇒ merged results and report.
pub mod sweep;

pub use io::error::{OutOfLimits, RobotError, ScenarioError};
pub use robot::kinematics::{Kinematics, RelativePose, head_poses, link_poses};
pub use robot::pseudo_inverse::{PseudoInverse, damped_pseudo_inverse};
pub use robot::{Arm, Pose, Robot, RobotNames};

/// The linear algebra crate of the physics engine, re-exported so users build one copy.
pub use rapier3d::na;
