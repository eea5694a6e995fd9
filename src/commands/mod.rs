//! The subcommands of the `dacr` binary, one module each.

pub mod kinematics;
pub mod scenario;
pub mod workspace;
