//! `dacr workspace SCENARIO`: the associated workspace of the scenario's robot, its
//! volumes in both modes and the sections it covers, written as a report.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use dacr::io::output::Staging;
use dacr::scenario::ScenarioFile;
use dacr::sim::model::Model;
use dacr::workspace::report::{Sections, WorkspaceSummary};
use dacr::workspace::section::HeadSize;
use dacr::workspace::{Workspace, WorkspaceSpec, scenario_robot};

#[derive(clap::Args)]
pub struct WorkspaceArgs {
    /// The scenario file (RON) whose robot is studied: the path as given, else scenarios/FILE in the current folder, else a shipped scenario built into dacr.
    pub file: PathBuf,
    /// Monte Carlo configurations N per mode (the paper: 10000).
    #[arg(long, default_value_t = 10_000_000)]
    pub samples: u64,
    /// Seed of the random stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores); the results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Rail travel T of mode 2, m (default: the scenario's rail_speed × duration, within the rail's range).
    #[arg(long, allow_hyphen_values = true)]
    pub rail_travel: Option<f64>,
    /// Mode 2 by the paper's virtual-link rail (the yaw reference turns by −atan(s/L1)); Monte Carlo only.
    #[arg(long)]
    pub paper_virtual_link: bool,
    /// The finest exact-grid voxel, m; the others are 2 and 4 times it.
    #[arg(long, default_value_t = 0.025)]
    pub exact_voxel: f64,
    /// The Monte Carlo voxel, m (default: about 20 samples a voxel).
    #[arg(long)]
    pub voxel: Option<f64>,
    /// Rise of the arched sections over their width (0.5: semicircular).
    #[arg(long, default_value_t = 0.5)]
    pub arch_ratio: f64,
    /// Head centres written per arm and mode to the PLY files.
    #[arg(long, default_value_t = 200_000)]
    pub cloud_points: usize,
    /// Override a scenario field by its dotted path, e.g. --set robot.joint_limits.left_boom.upper=5.0 (repeatable; default: none).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Output folder (default: out/<scenario name>-workspace in the current folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Wall-clock times of one `dacr workspace` run (timing.json; never in summary.json).
#[derive(serde::Serialize)]
struct Timing {
    load_s: f64,
    compute_s: f64,
    sections_s: f64,
    write_s: f64,
    total_s: f64,
    threads: usize,
}

/// Most worker threads `--threads` may ask for.
const MAX_THREADS: usize = 256;

/// Mode 2's rail travel by default: what the rail covers in the scenario's cycle at its
/// rail speed, within the rail's range from where it starts.
fn cycle_rail_travel(source: &ScenarioFile, robot: &dacr::Robot) -> Result<f64> {
    let s = &source.scenario;
    let duration = match s.duration {
        Some(d) => d,
        None => Model::build(source)
            .with_context(|| "the scenario's cycle duration is needed for the default rail travel; give --rail-travel, or fix the scenario")?
            .duration(),
    };
    let room = robot.dofs[robot.rail].limits.upper - s.initial.rail;
    Ok((s.rail_speed * duration).min(room).max(0.0))
}

/// A `--rail-travel` the rail can make from where the scenario starts it (a negative
/// one is left to the workspace's own check).
fn check_rail_travel(travel: f64, source: &ScenarioFile, robot: &dacr::Robot) -> Result<f64> {
    let rail = &robot.dofs[robot.rail];
    let start = source.scenario.initial.rail;
    let room = rail.limits.upper - start;
    if travel > room + 1e-12 {
        bail!(
            "--rail-travel {travel} m: the rail `{}` ({} … {} m) can travel at most {room} m from initial.rail = {start} m; give at most that, or widen robot.joint_limits.{}",
            rail.name,
            rail.limits.lower,
            rail.limits.upper,
            rail.name
        );
    }
    Ok(travel)
}

pub fn run(args: &WorkspaceArgs) -> Result<ExitCode> {
    let start = Instant::now();
    let source = super::scenario::load(&args.file, &args.set, "workspace")?;
    let robot = scenario_robot(&source)?;
    if !(args.arch_ratio > 0.0 && args.arch_ratio <= 0.5) {
        bail!("--arch-ratio {}: give a rise over width in (0, 0.5] (0.5: semicircular)", args.arch_ratio);
    }
    let rail_travel = match args.rail_travel {
        Some(t) => check_rail_travel(t, &source, &robot)?,
        None => cycle_rail_travel(&source, &robot)?,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = args.threads.unwrap_or(cores);
    if threads > MAX_THREADS {
        bail!(
            "--threads {threads}: give at most {MAX_THREADS} (this machine has {cores} cores; more threads than cores only wait)"
        );
    }
    let spec = WorkspaceSpec {
        samples: args.samples,
        seed: args.seed,
        threads,
        rail_travel,
        paper_virtual_link: args.paper_virtual_link,
        exact_voxel: args.exact_voxel,
        monte_carlo_voxel: args.voxel,
        cloud_points: args.cloud_points,
    };
    let name = source.scenario.name.clone().unwrap_or_else(|| "scenario".into());
    if let Err(problem) = dacr::sim::model::check_name(&name) {
        bail!("{}: name: {problem}", source.file.display());
    }
    let target = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{name}-workspace")));
    let staging = Staging::prepare(&target, dacr::workspace::report::expected_size(args.cloud_points))?;
    let loaded = start.elapsed().as_secs_f64();

    // the workspace, then the sections it covers
    let compute_start = Instant::now();
    let workspace = match Workspace::compute(&robot, &spec) {
        Ok(w) => w,
        Err(e) => {
            staging.abandon();
            return Err(anyhow::Error::new(e).context(format!("{}: the workspace of its robot", source.file.display())));
        }
    };
    let computed = compute_start.elapsed().as_secs_f64();
    let sections_start = Instant::now();
    let sections = Sections::of(&workspace, HeadSize::of(&robot), args.arch_ratio);
    let sectioned = sections_start.elapsed().as_secs_f64();

    // the report, swapped in whole
    let write_start = Instant::now();
    let summary = WorkspaceSummary::of(&name, &robot.name, &workspace, &sections);
    if let Err(e) = dacr::workspace::report::write(&summary, &workspace, &sections, &staging) {
        staging.abandon();
        return Err(e.into());
    }
    let written = write_start.elapsed().as_secs_f64();
    let timing = Timing {
        load_s: loaded,
        compute_s: computed,
        sections_s: sectioned,
        write_s: written,
        total_s: start.elapsed().as_secs_f64(),
        threads,
    };
    staging.write("timing.json", serde_json::to_string_pretty(&timing)?.as_bytes())?;
    let out = staging.commit()?;
    print!("{}", dacr::workspace::report::text(&summary));
    println!(
        "took {:.2} s on {threads} threads (volumes {:.2} s, sections {:.2} s, files {:.2} s) -> {}",
        timing.total_s,
        computed,
        sectioned,
        written,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
