//! `dacr`: the command line. Parses arguments, calls the library, prints reports and errors.

use std::path::PathBuf;
use std::process::ExitCode;

use std::io::IsTerminal;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use dacr::model::Model;
use dacr::output::Staging;
use dacr::scenario::Scenario;
use dacr::sim::Outcome;
use dacr::summary::Summary;
use dacr::{Kinematics, Robot, RobotNames, damped_pseudo_inverse};

#[derive(Parser)]
#[command(name = "dacr", version, about = "Dual-arm cutting robot co-simulation for coal-mine laneways")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario: the physics co-simulation of a cutting cycle, with its outputs.
    Scenario(ScenarioArgs),
    /// Both heads' positions, their relative pose, the relative Jacobian J_R and its singular values at one configuration.
    Kinematics(KinematicsArgs),
}

#[derive(clap::Args)]
struct ScenarioArgs {
    /// The scenario file (RON), looked up in the current folder, then in scenarios/.
    file: PathBuf,
    /// Override a field by its dotted path, e.g. --set controller.damping=0.1 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Output folder (default: the scenario's `output`, else out/<name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar, only the outcome line.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args)]
struct KinematicsArgs {
    /// Joint values in column order, comma-separated: s,q2,q3,a3,q5,q6,a6 for urdf/dacr.urdf (m, rad).
    #[arg(long, value_name = "VALUES", allow_hyphen_values = true)]
    q: String,
    /// The robot's URDF.
    #[arg(long, default_value = "urdf/dacr.urdf")]
    urdf: PathBuf,
    /// The rail joint.
    #[arg(long, default_value = "rail")]
    rail: String,
    /// The left cutter-head link.
    #[arg(long, default_value = "left_cutter")]
    left_tip: String,
    /// The right cutter-head link.
    #[arg(long, default_value = "right_cutter")]
    right_tip: String,
    /// Accept joint values outside the URDF limits (the paper lifts them for some tests).
    #[arg(long)]
    ignore_limits: bool,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Scenario(args) => scenario(&args),
        Command::Kinematics(args) => kinematics(&args),
    };
    match outcome {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error}");
            for cause in error.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(2)
        }
    }
}

/// A scenario file as given, else the same name in scenarios/.
fn find_scenario(file: &std::path::Path) -> PathBuf {
    if file.exists() || file.is_absolute() {
        return file.to_path_buf();
    }
    let shipped = std::path::Path::new("scenarios").join(file);
    if shipped.exists() { shipped } else { file.to_path_buf() }
}

/// Wall-clock times of one `dacr scenario` run (timing.json; never in summary.json).
#[derive(serde::Serialize)]
struct Timing {
    load_s: f64,
    simulate_s: f64,
    write_s: f64,
    total_s: f64,
    control_steps_per_s: f64,
}

fn scenario(args: &ScenarioArgs) -> Result<ExitCode> {
    let start = Instant::now();
    let file = find_scenario(&args.file);
    let source = Scenario::load(&file, &args.set)?;
    let model = Model::build(&source)?;
    let target = args.out.clone().unwrap_or_else(|| model.output.clone());
    let staging = Staging::prepare(&target, dacr::report::expected_size(&model))?;
    let loaded = start.elapsed().as_secs_f64();

    // simulate, with a progress bar on a terminal
    let bar = (!args.quiet && std::io::stdout().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(model.control_steps as u64),
            indicatif::ProgressDrawTarget::stdout(),
        );
        bar.set_style(
            indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} control steps ({eta})")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(model.name.clone());
        bar
    });
    let simulate_start = Instant::now();
    let run = dacr::sim::run(&model, &mut |k| {
        if let Some(bar) = &bar
            && k % 10 == 0
        {
            bar.set_position(k as u64);
        }
    });
    let simulated = simulate_start.elapsed().as_secs_f64();
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }

    // outputs, swapped in whole
    let write_start = Instant::now();
    let summary = Summary::of(&model, &run);
    if let Err(e) = dacr::report::write(&model, &run, &summary, &staging) {
        staging.abandon();
        return Err(e.into());
    }
    let written = write_start.elapsed().as_secs_f64();
    let timing = Timing {
        load_s: loaded,
        simulate_s: simulated,
        write_s: written,
        total_s: start.elapsed().as_secs_f64(),
        control_steps_per_s: run.samples.len() as f64 / simulated.max(1e-9),
    };
    staging.write("timing.json", serde_json::to_string_pretty(&timing)?.as_bytes())?;
    let out = staging.commit()?;

    // one line says the outcome
    let converged = match summary.convergence_step {
        Some(k) => format!("converged at step {k}"),
        None => "did not converge".to_string(),
    };
    let tail = summary
        .max_relative_error_after_step_100_m
        .map(|e| format!(", max |e_p| after step 100 {e:.4} m"))
        .unwrap_or_default();
    match &run.outcome {
        Outcome::Completed => {
            println!(
                "{}: completed {} control steps ({:.1} s simulated, {} physics steps) in {:.3} s; {converged}{tail} -> {}",
                model.name,
                summary.control_steps,
                summary.sim_time_s,
                summary.physics_steps,
                timing.total_s,
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Outcome::Failed { step, t, cause } => {
            println!(
                "{}: FAILED at control step {step} (t = {t:.2} s): {cause}; the {} samples before it are in {}",
                model.name,
                run.samples.len(),
                out.display()
            );
            Ok(ExitCode::from(1))
        }
    }
}

/// The JSON printed by `dacr kinematics --json`, fields in this order.
#[derive(serde::Serialize)]
struct KinematicsReport {
    head_left: [f64; 3],
    head_right: [f64; 3],
    relative_position: [f64; 3],
    relative_rotation_vector: [f64; 3],
    relative_jacobian: Vec<Vec<f64>>,
    singular_values: Vec<f64>,
}

fn kinematics(args: &KinematicsArgs) -> Result<ExitCode> {
    let names =
        RobotNames { rail: args.rail.clone(), left_tip: args.left_tip.clone(), right_tip: args.right_tip.clone() };
    let robot = Robot::load(&args.urdf, &names)?;
    let q = parse_joint_values(&args.q, &robot)?;
    if !args.ignore_limits
        && let Err(e) = robot.check_limits(&q)
    {
        bail!("--q: {e}; pass --ignore-limits to evaluate it anyway");
    }
    let kin = Kinematics::at(&robot, &q);
    let relative = kin.relative_pose();
    let j_r = kin.relative_jacobian();
    let svd = damped_pseudo_inverse(&j_r, 0.0).context("relative Jacobian")?;
    let v3 = |v: &dacr::na::Vector3<f64>| [v.x, v.y, v.z];
    let report = KinematicsReport {
        head_left: v3(&kin.heads[0].translation.vector),
        head_right: v3(&kin.heads[1].translation.vector),
        relative_position: v3(&relative.position),
        relative_rotation_vector: v3(&relative.rotation_vector()),
        relative_jacobian: j_r.row_iter().map(|r| r.iter().copied().collect()).collect(),
        singular_values: svd.singular_values.clone(),
    };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    let f3 = |v: [f64; 3]| format!("[{:9.4} {:9.4} {:9.4}]", v[0], v[1], v[2]);
    println!("robot {} from {}", robot.name, robot.file.display());
    println!("q ({})", robot.dof_names());
    println!("  = {}", q.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "));
    println!("left head centre         {} m", f3(report.head_left));
    println!("right head centre        {} m", f3(report.head_right));
    println!("relative position 3p6    {} m (right head in the left head's frame)", f3(report.relative_position));
    println!("relative rotation vector {} rad", f3(report.relative_rotation_vector));
    println!("relative Jacobian J_R (rows: rate of 3p6, relative angular velocity; columns: {})", robot.dof_names());
    for row in &report.relative_jacobian {
        println!("  {}", row.iter().map(|v| format!("{v:9.4}")).collect::<Vec<_>>().join(" "));
    }
    println!(
        "singular values          {}",
        report.singular_values.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(" ")
    );
    Ok(ExitCode::SUCCESS)
}

/// Parses `--q`: exactly one finite number per degree of freedom.
fn parse_joint_values(text: &str, robot: &Robot) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != robot.ndofs() {
        bail!(
            "--q has {} values but {} has {} degrees of freedom: give {}",
            parts.len(),
            robot.file.display(),
            robot.ndofs(),
            robot.dof_names()
        );
    }
    parts
        .iter()
        .zip(&robot.dofs)
        .map(|(part, dof)| {
            let value: f64 =
                part.parse().with_context(|| format!("--q: `{part}` for joint `{}` is not a number", dof.name))?;
            if !value.is_finite() {
                bail!("--q: joint `{}` = {value} is not a finite number", dof.name);
            }
            Ok(value)
        })
        .collect()
}
