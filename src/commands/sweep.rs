//! `dacr sweep`: plan a sweep file into a folder, run (a shard of) it, merge the results;
//! without a subcommand, all three on this machine.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use dacr::scenario::Scenario;
use dacr::sweep::SweepError;
use dacr::sweep::run::{RunOptions, Shard};

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// The sweep file (RON) to plan, run and merge here, found as for `sweep plan` (required without a subcommand).
    pub file: Option<PathBuf>,
    /// The sweep folder (default: out/<the sweep file's stem> in the current folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Runs at a time, one physics world a thread (default: all cores).
    #[arg(long, value_name = "K")]
    pub jobs: Option<usize>,
    /// Write each run's report.html too (the merged report/report.html is always written).
    #[arg(long)]
    pub reports: bool,
}

/// What `--accept-mixed` says, on `run` and `merge`.
const ACCEPT_MIXED: &str = "Accept runs made by another program than the one that planned the sweep (a rebuilt or another copy of dacr), recording each run's program in results.csv (default: refuse them)";

#[derive(clap::Subcommand)]
pub enum SweepAction {
    /// Expand a sweep file into a sweep folder: DIR/manifest.jsonl (one fully resolved run a line), plan.json, base.ron and robot.urdf.
    Plan {
        /// The sweep file (RON): the path as given, else scenarios/FILE in the current folder, else a shipped sweep file built into dacr.
        file: PathBuf,
        /// The sweep folder to write (default: out/<the sweep file's stem> in the current folder); planning the same sweep into it again changes nothing.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Run the runs of one shard into DIR/runs/<id>/, skipping those already done.
    Run {
        /// The sweep folder made by `dacr sweep plan`.
        dir: PathBuf,
        /// Runs at a time, one physics world a thread (default: all cores).
        #[arg(long, value_name = "K")]
        jobs: Option<usize>,
        /// Shard I of N (run i belongs to shard i mod N), as I/N, or N with I from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (default: a Slurm array's SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT, else all runs).
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Write each run's report.html too (runs done without one are run again).
        #[arg(long)]
        reports: bool,
        #[arg(long, help = ACCEPT_MIXED)]
        accept_mixed: bool,
    },
    /// Check every run against the manifest and write DIR/results.csv and DIR/report/.
    Merge {
        /// The sweep folder made by `dacr sweep plan` and run by `dacr sweep run`.
        dir: PathBuf,
        #[arg(long, help = ACCEPT_MIXED)]
        accept_mixed: bool,
    },
}

fn default_dir(file: &Path, out: &Option<PathBuf>) -> PathBuf {
    out.clone().unwrap_or_else(|| Path::new("out").join(file.file_stem().unwrap_or_default()))
}

/// Plans the sweep file named on the command line (as given, in scenarios/, or shipped)
/// into `dir`; a scenario given instead is refused, naming the command it is for.
fn plan(file: &Path, dir: &Path) -> Result<dacr::sweep::plan::Planned> {
    let source = dacr::shipped::find(file)?;
    dacr::sweep::plan::plan_source(&source, dir).map_err(|e| match e {
        SweepError::Syntax { .. }
            if source.text().is_ok_and(|text| Scenario::from_ron_str(&text, &source.shown(), &[]).is_ok()) =>
        {
            anyhow::anyhow!(
                "{}: this is a scenario, not a sweep file: run it with `dacr scenario {}`; to sweep it, \
                 name it as the base of a sweep file: Sweep(base: \"{}\", vary: [Grid(path: \"rail_speed\", values: [0.01, 0.02])])",
                source.shown().display(),
                file.display(),
                file.display()
            )
        }
        e => e.into(),
    })
}

pub fn run(args: &SweepArgs) -> Result<ExitCode> {
    match &args.action {
        Some(SweepAction::Plan { file, out }) => {
            let dir = default_dir(file, out);
            let planned = plan(file, &dir)?;
            say!(
                "{}: {} runs planned -> {}",
                planned.info.name,
                planned.info.runs,
                dir.join("manifest.jsonl").display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(SweepAction::Run { dir, jobs, shard, reports, accept_mixed }) => {
            let shard =
                Shard::from_args(shard.as_deref(), &|name| std::env::var(name).ok()).map_err(anyhow::Error::msg)?;
            run_shard(dir, shard, *jobs, RunOptions { reports: *reports, accept_mixed: *accept_mixed })?;
            Ok(ExitCode::SUCCESS)
        }
        Some(SweepAction::Merge { dir, accept_mixed }) => merge(dir, *accept_mixed),
        None => {
            let Some(file) = &args.file else { bail!("give a sweep file, or one of plan, run, merge (see --help)") };
            let dir = default_dir(file, &args.out);
            let planned = plan(file, &dir)?;
            say!("{}: {} runs planned in {}", planned.info.name, planned.info.runs, dir.display());
            run_shard(&dir, Shard::ALL, args.jobs, RunOptions { reports: args.reports, accept_mixed: false })?;
            merge(&dir, false)
        }
    }
}

fn run_shard(dir: &Path, shard: Shard, jobs: Option<usize>, options: RunOptions) -> Result<()> {
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let start = Instant::now();
    let terminal = std::io::stderr().is_terminal();
    let bar = terminal.then(|| {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {msg} ({eta} left)")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar
    });
    let last_line = Mutex::new(Instant::now());
    let report = dacr::sweep::run::run_shard_with(dir, shard, jobs, options, &|done, failed, skipped, total| {
        let finished = done + failed + skipped;
        if let Some(bar) = &bar {
            bar.set_length(total as u64);
            bar.set_position(finished as u64);
            bar.set_message(format!("{failed} failed, {skipped} skipped"));
        } else {
            let mut last = last_line.lock().expect("not poisoned");
            if last.elapsed() >= Duration::from_secs(5) || finished == total {
                *last = Instant::now();
                let elapsed = start.elapsed().as_secs_f64();
                let left = if done + failed > 0 {
                    format!("about {:.0} s left", elapsed / (done + failed) as f64 * (total - finished) as f64)
                } else {
                    "time left unknown".to_string()
                };
                eprintln!(
                    "sweep shard {}/{}: {finished}/{total} runs ({failed} failed, {skipped} skipped), {elapsed:.0} s elapsed, {left}",
                    shard.index, shard.count
                );
            }
        }
    })?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let ran = report.done + report.failed;
    say!(
        "sweep shard {}/{}: {} runs done, {} failed, {} skipped (already there) in {:.2} s with {jobs} jobs ({:.1} runs/s)",
        shard.index,
        shard.count,
        report.done,
        report.failed,
        report.skipped,
        report.seconds,
        ran as f64 / report.seconds.max(1e-9)
    );
    Ok(())
}

fn merge(dir: &Path, accept_mixed: bool) -> Result<ExitCode> {
    let merged = dacr::sweep::merge::merge_mixed(dir, accept_mixed)?;
    say!(
        "sweep merge: {} of {} runs completed -> {}",
        merged.completed,
        merged.runs,
        dir.join("results.csv").display()
    );
    if !merged.mixed.is_empty() {
        let ids: Vec<&str> = merged.mixed.iter().map(|(id, _)| id.as_str()).collect();
        say!(
            "accepted (--accept-mixed) {} run(s) made by another program than the one that planned the sweep ({}): {}; each run's program is in results.csv's program_sha256",
            ids.len(),
            merged.planned_program,
            ids.join(" ")
        );
    }
    if !merged.missing.is_empty() {
        say!("missing ({}): {}", merged.missing.len(), merged.missing.join(" "));
    }
    for (id, reason) in &merged.failed {
        say!("failed {id}: {reason}");
    }
    for (id, reason) in &merged.corrupt {
        say!("corrupt {id}: {reason} (dacr sweep run runs it again)");
    }
    Ok(if merged.is_complete() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
