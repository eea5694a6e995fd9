//! `dacr`: the command line. Parses arguments, calls the library, prints reports and errors.

mod commands;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "dacr", version, about = "Dual-arm cutting robot co-simulation for coal-mine laneways")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario: the physics co-simulation of a cutting cycle, with its outputs.
    Scenario(commands::scenario::ScenarioArgs),
    /// Batch sweeps of scenarios: plan, run (a shard), merge; or all three here.
    Sweep(commands::sweep::SweepArgs),
    /// Both heads' positions, their relative pose, the relative Jacobian J_R and its singular values at one configuration.
    Kinematics(commands::kinematics::KinematicsArgs),
    /// The associated workspace of a scenario's robot: volumes in modes 1 and 2, and the sections it covers.
    Workspace(commands::workspace::WorkspaceArgs),
    /// The cutting cycle for a laneway section (the paper's Fig. 10), written as a scenario.
    Plan(commands::plan::PlanArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    dacr::io::guard::quiet_panics();
    let outcome = dacr::io::guard::catch(|| match cli.command {
        Command::Scenario(args) => commands::scenario::run(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::Kinematics(args) => commands::kinematics::run(&args),
        Command::Workspace(args) => commands::workspace::run(&args),
        Command::Plan(args) => commands::plan::run(&args),
    })
    .unwrap_or_else(|message| Err(anyhow::anyhow!("internal error: {message}")));
    match outcome {
        Ok(code) => code,
        Err(error) => {
            let mut said = error.to_string();
            eprintln!("error: {said}");
            // a cause that a message above already quotes is not repeated
            for cause in error.chain().skip(1) {
                let cause = cause.to_string();
                if !said.contains(&cause) {
                    eprintln!("  caused by: {cause}");
                    said.push_str(&cause);
                }
            }
            ExitCode::from(2)
        }
    }
}
