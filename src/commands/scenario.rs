//! `dacr scenario FILE`: load, check, simulate, write the outputs, say the outcome.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use dacr::ScenarioError;
use dacr::io::output::Staging;
use dacr::output::summary::Summary;
use dacr::scenario::{Scenario, ScenarioFile};
use dacr::sim::Outcome;
use dacr::sim::model::Model;

#[derive(clap::Args)]
pub struct ScenarioArgs {
    /// The scenario file (RON): the path as given, else scenarios/FILE in the current folder, else a shipped scenario of that name built into dacr.
    pub file: PathBuf,
    /// Override a field by its dotted path, e.g. --set controller.damping=0.1, applied in order (repeatable; default: none).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Output folder (default: the scenario's `output`, else out/<name> in the current folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar, only the outcome line.
    #[arg(long)]
    pub quiet: bool,
    /// Exit with status 3 if the run has an event of this kind (`proximity` also fails on
    /// collisions; `hold`: a hold of the arm–arm guard), or leaves rock inside the design section thicker than
    /// --underbreak-tolerance (`underbreak`); repeat or separate by commas to join them, e.g.
    /// `--fail-on collision,underbreak` (default: none, the exit status is the run's).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub fail_on: Vec<FailOn>,
    /// The thickest underbreak `--fail-on underbreak` lets pass, m (default: the scenario's
    /// `rock.underbreak_tolerance`, which `dacr plan` writes as the cusp its passes may leave;
    /// else 0, any rock left inside the design section fails).
    #[arg(long, value_name = "METRES", allow_hyphen_values = true)]
    pub underbreak_tolerance: Option<f64>,
    /// Write no report.html (the page with the checks, the figures and the 3-D replay).
    #[arg(long)]
    pub no_report: bool,
}

/// The event kind that makes `--fail-on` exit non-zero.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum FailOn {
    Collision,
    Proximity,
    Underbreak,
    /// A hold of the arm–arm guard (`supervisor.guard`).
    Hold,
}

impl FailOn {
    /// Why a run fails this check (None: it passes). A run without a rock has no
    /// underbreak to measure, which fails too: the check cannot be made.
    fn failure(self, summary: &Summary, tolerance: f64) -> Option<String> {
        match self {
            FailOn::Collision => {
                (summary.collision_count > 0).then(|| format!("{} collision(s)", summary.collision_count))
            }
            FailOn::Proximity => (summary.collision_count + summary.proximity_count > 0).then(|| {
                format!("{} collision(s), {} proximity event(s)", summary.collision_count, summary.proximity_count)
            }),
            FailOn::Hold => summary
                .supervision
                .as_ref()
                .filter(|s| s.hold_count > 0)
                .map(|s| format!("{} guard hold(s), {:.1} s held", s.hold_count, s.hold_time_s)),
            FailOn::Underbreak => match &summary.cutting {
                None => Some("no rock in the scenario: no underbreak to measure".into()),
                Some(c) => match (c.underbreak_area_m2, c.underbreak_max_m) {
                    (Some(area), Some(largest)) => (largest > tolerance).then(|| {
                        format!(
                            "underbreak {area:.3} m2, at most {largest:.3} m{} (tolerance {tolerance} m)",
                            c.underbreak_at_m.map_or(String::new(), |[y, z]| format!(" at y = {y:.2}, z = {z:.2} m"))
                        )
                    }),
                    _ => Some("the drums cut nothing open at the station: the section is not formed".into()),
                },
            },
        }
    }
}

/// The scenario named on the command line (as given, in scenarios/, or shipped), read
/// with its overrides; a sweep file given instead is refused, naming the command it is for.
pub(crate) fn load(name: &Path, set: &[String], command: &str) -> Result<ScenarioFile> {
    let source = dacr::shipped::find(name)?;
    Scenario::load_typed(&source, set).map_err(|e| match e {
        ScenarioError::Syntax { .. } if source.text().is_ok_and(|text| dacr::sweep::plan::is_sweep_file(&text)) => {
            anyhow::anyhow!(
                "{}: this is a sweep file (a base scenario and the parameters to vary), not a scenario: \
                 `dacr {command}` takes a scenario; run the sweep with `dacr sweep {}`",
                source.shown().display(),
                name.display()
            )
        }
        e => e.into(),
    })
}

/// A run as the outcome line names it: `mode2`, or `mode2 --set mode=Mode1` with the
/// overrides as they could be typed again (quoted where a shell would split them).
fn shown_run(name: &str, overrides: &[String]) -> String {
    let mut shown = name.to_string();
    for item in overrides {
        let plain = item.chars().all(|c| c.is_ascii_alphanumeric() || "_.,=+-:/".contains(c));
        let item = if plain { item.clone() } else { format!("'{}'", item.replace('\'', r"'\''")) };
        shown.push_str(&format!(" --set {item}"));
    }
    shown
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

pub fn run(args: &ScenarioArgs) -> Result<ExitCode> {
    let start = Instant::now();
    if let Some(t) = args.underbreak_tolerance.filter(|t| !(*t >= 0.0 && t.is_finite())) {
        anyhow::bail!("--underbreak-tolerance {t}: give a thickness of 0 m or more");
    }
    if args.underbreak_tolerance.is_some() && !args.fail_on.iter().any(|f| matches!(f, FailOn::Underbreak)) {
        anyhow::bail!("--underbreak-tolerance is the limit of --fail-on underbreak: give that too, or leave it out");
    }
    let source = load(&args.file, &args.set, "scenario")?;
    let model = Model::build(&source)?;
    let target = args.out.clone().unwrap_or_else(|| model.output.clone());
    let staging = Staging::prepare(&target, dacr::output::files::expected_size(&model))?;
    let loaded = start.elapsed().as_secs_f64();
    // what runs: the scenario's name and the overrides that changed it
    let what = shown_run(&model.name, &args.set);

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
        bar.set_prefix(what.clone());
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
    let summary = Summary::of(&model, &run).with_overrides(&args.set);
    if let Err(e) = dacr::output::files::write(&model, &run, &summary, &staging, !args.no_report) {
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
    let clearances = match summary.first_collision.as_ref() {
        Some(c) => {
            format!("; {} collision(s), first at {:.2} s: {} / {}", summary.collision_count, c.time_s, c.link, c.other)
        }
        None => format!(
            "; no collision, {} proximity event(s), min arm-arm {}",
            summary.proximity_count,
            summary.min_arm_arm_distance_m.map_or("-".into(), |d| format!("{d:.3} m"))
        ),
    };
    match &run.outcome {
        Outcome::Completed => {
            say!(
                "{what}: completed {} control steps ({:.1} s simulated, {} physics steps) in {:.3} s; {converged}{tail}{clearances}{} -> {}",
                summary.control_steps,
                summary.sim_time_s,
                summary.physics_steps,
                timing.total_s,
                dacr::output::report::cutting_outcome(&summary).replace('³', "3").replace('²', "2"),
                out.display()
            );
            let failures: Vec<String> = {
                // the tolerance typed, else the scenario's own, else none
                let stated = summary.cutting.as_ref().and_then(|c| c.underbreak_tolerance_m);
                let tolerance = args.underbreak_tolerance.or(stated).unwrap_or(0.0);
                args.fail_on.iter().filter_map(|check| check.failure(&summary, tolerance)).collect()
            };
            if failures.is_empty() {
                return Ok(ExitCode::SUCCESS);
            }
            eprintln!("{what}: fails --fail-on: {}", failures.join("; "));
            Ok(ExitCode::from(3))
        }
        Outcome::Deadlock { step, t, cause } => {
            say!(
                "{what}: STOPPED by the arm-arm guard at control step {step} (t = {t:.2} s): {cause}{clearances}; the {} samples before it are in {}",
                run.samples.len(),
                out.display()
            );
            Ok(ExitCode::from(1))
        }
        Outcome::Failed { step, t, cause } => {
            say!(
                "{what}: FAILED at control step {step} (t = {t:.2} s): {cause}; the {} samples before it are in {}",
                run.samples.len(),
                out.display()
            );
            Ok(ExitCode::from(1))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outcome_line_names_the_run_with_its_overrides_as_they_could_be_typed_again() {
        assert_eq!(shown_run("mode2", &[]), "mode2");
        let overrides = ["mode=Mode1".to_string(), "laneway=(width: 12.0)".to_string(), "name=it's".to_string()];
        assert_eq!(
            shown_run("mode2", &overrides),
            r"mode2 --set mode=Mode1 --set 'laneway=(width: 12.0)' --set 'name=it'\''s'"
        );
    }
}
