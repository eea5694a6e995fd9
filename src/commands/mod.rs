//! The `dacr` binary's command line: its clap definitions ([`Cli`]), and the subcommands,
//! one module each. Only `main` runs them; `tests/docs_commands.rs` parses with these.

/// Prints a line on stdout; a closed pipe (`dacr ... | head`) is not an error.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

pub mod kinematics;
pub mod plan;
pub mod scenario;
pub mod sweep;
pub mod workspace;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "dacr", version, about = "Dual-arm cutting robot co-simulation for coal-mine laneways")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run a scenario: the physics co-simulation of a cutting cycle, with its outputs.
    Scenario(scenario::ScenarioArgs),
    /// Batch sweeps of scenarios: plan, run (a shard), merge; or all three here.
    Sweep(sweep::SweepArgs),
    /// Both heads' positions, their relative pose, the relative Jacobian J_R and its singular values at one configuration.
    Kinematics(kinematics::KinematicsArgs),
    /// The associated workspace of a scenario's robot: volumes in modes 1 and 2, and the sections it covers.
    Workspace(workspace::WorkspaceArgs),
    /// The cutting cycle for a laneway section (the paper's Fig. 10), written as a scenario.
    Plan(plan::PlanArgs),
}
