//! `Model` ⇒ `Run`: the physics co-simulation of one scenario.
//!
//! The scenario is checked once into the immutable `Model` (robot, plan, controller,
//! laneway, clearances); the loop then owns everything that changes: every control step
//! the plant (rapier) is read, the reference taken from the trajectory, the controller
//! (Eq. 10) sets the joint motors, the physics steps with the monitor (parry) checking
//! as the links move (`clearance.check_spacing`, and at every control step's end), and a
//! sample is recorded. The output stage ([`crate::output`]) turns
//! the `Run` into a `Summary` and the files of the output folder.
//!
//! In data-flow order:
//! - [`clock`]: step index ⇒ time, the decimal each step is
//! - [`model`]: `ScenarioFile` ⇒ `Model`, checked once, then read-only
//! - [`trajectory`]: the plan ⇒ `Reference` q_d(t), q̇_d(t)
//! - [`controller`]: (`JointState`, `Reference`) ⇒ `Command` (Eq. 10)
//! - [`plant`]: `Command` ⇒ rapier joint motors ⇒ `JointState`
//! - [`laneway`]: `LanewaySpec` ⇒ the rock surfaces as parry shapes
//! - [`rock`]: `RockSpec` ⇒ the rock ahead of the face (strata, strength field, height
//!   field): what the drums remove, and the forming quality of the section left
//! - [`cutter`]: (drum pose and motion, rock) ⇒ the pick forces on a cutter drum
//! - [`cutting`]: drum poses ⇒ the face cut as the drums move through it, what each head removed
//! - [`loads`]: (face, drum poses and velocities) ⇒ the picks' loads on the heads in the physics, efforts, overloads
//! - [`monitor`]: link poses (and the face) ⇒ arm–arm, arm–platform and arm–wall events and minima
//! - [`supervisor`]: (loads, the nearest arm–arm pair) ⇒ the plan's clocks: feed governor, arm–arm guard
//! - [`run`]: `Model` ⇒ `Run`, the loop

pub mod clock;
pub mod model;
pub mod trajectory;
pub mod controller;
pub mod plant;
pub mod laneway;
pub mod rock;
pub mod cutter;
pub mod cutting;
pub mod loads;
pub mod monitor;
pub mod supervisor;
pub mod run;

pub use run::{Outcome, Run, Sample, run};
