//! The subcommands of the `dacr` binary, one module each.

pub mod kinematics;
pub mod plan;
pub mod scenario;
pub mod workspace;
