//! The runs of one shard ⇒ `runs/<id>/`: each written into a staging folder and renamed
//! into place, skipped when already there with matching hashes, a failure (invalid
//! parameters, a diverging physics, a panic) recorded with its reason without stopping
//! the others. Runs go K at a time, one physics world a thread.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::{ManifestEntry, RunRecord, RunResult, SweepDir, SweepError};
use crate::io::output::Staging;
use crate::output::summary::Summary;
use crate::scenario::{Scenario, ScenarioFile};
use crate::sim::Outcome;
use crate::sim::model::Model;

/// Which runs of the manifest a process takes: run i belongs to shard i mod `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// All runs.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N`, or `N` with I from `SLURM_ARRAY_TASK_ID` or `JOB_COMPLETION_INDEX`;
    /// without `--shard`, a Slurm array's own task count. The array task id is the shard
    /// index as it is, so a single shard can be resubmitted with `--array=I`.
    pub fn from_args(arg: Option<&str>, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let env_index = || -> Option<Result<usize, String>> {
            let parse =
                |name: &str, v: String| v.trim().parse::<usize>().map_err(|_| format!("{name}={v} is not an index"));
            if let Some(v) = env("SLURM_ARRAY_TASK_ID") {
                return Some(parse("SLURM_ARRAY_TASK_ID", v));
            }
            env("JOB_COMPLETION_INDEX").map(|v| parse("JOB_COMPLETION_INDEX", v))
        };
        let shard = match arg {
            Some(text) => match text.split_once('/') {
                Some((i, n)) => Shard {
                    index: i.trim().parse().map_err(|_| format!("--shard {text}: `{i}` is not an index"))?,
                    count: n.trim().parse().map_err(|_| format!("--shard {text}: `{n}` is not a count"))?,
                },
                None => Shard {
                    index: env_index().ok_or_else(|| {
                        format!("--shard {text}: no index; give I/N or set SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX")
                    })??,
                    count: text.trim().parse().map_err(|_| format!("--shard {text}: `{text}` is not a count"))?,
                },
            },
            None => match (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT")) {
                (Some(_), Some(n)) => Shard {
                    index: env_index().expect("SLURM_ARRAY_TASK_ID is set")?,
                    count: n.trim().parse().map_err(|_| format!("SLURM_ARRAY_TASK_COUNT={n} is not a count"))?,
                },
                _ => Shard::ALL,
            },
        };
        if shard.count == 0 || shard.index >= shard.count {
            return Err(format!("shard {}/{}: the index must be below the count", shard.index, shard.count));
        }
        Ok(shard)
    }

    pub fn contains(&self, run: usize) -> bool {
        run % self.count == self.index
    }
}

/// How a shard went.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShardReport {
    pub done: usize,
    pub failed: usize,
    pub skipped: usize,
    pub seconds: f64,
}

/// What one run produced.
struct Outcomes {
    record: RunRecord,
    summary: Option<Summary>,
    events: Option<String>,
    timeseries: Option<String>,
    /// report.html, when asked for.
    report: Option<String>,
}

/// How a shard runs its runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Write each run's report.html (off by default: a thousand runs would carry a
    /// thousand copies of the viewer). A run already done without one is run again.
    pub reports: bool,
    /// Run a sweep planned by another program (a rebuilt or other copy of dacr), each run
    /// recording its own program (off by default: the results of two builds never mix).
    pub accept_mixed: bool,
}

/// The run's resolved scenario: the folder's base with the run's parameters.
pub fn scenario_of(base: &Scenario, entry: &ManifestEntry) -> Result<Scenario, String> {
    let mut scenario = base.clone();
    for (path, value) in &entry.parameters {
        scenario = scenario.with_value(path, value.clone()).map_err(|(p, r)| format!("{p}: {r}"))?;
    }
    Ok(scenario)
}

/// A run's parameters as the `--set PATH=VALUE` overrides that make the run from its base.
pub fn overrides_of(entry: &ManifestEntry) -> Vec<String> {
    entry
        .parameters
        .iter()
        .map(|(path, value)| match value {
            serde_json::Value::String(word) => format!("{path}={word}"),
            other => format!("{path}={other}"),
        })
        .collect()
}

fn execute(dir: &SweepDir, base: &Scenario, entry: &ManifestEntry, program: &str, options: RunOptions) -> Outcomes {
    let record = |status: &str, reason: Option<String>| RunRecord {
        id: entry.id.clone(),
        status: status.to_string(),
        reason,
        scenario_hash: entry.scenario_hash.clone(),
        urdf_hash: entry.urdf_hash.clone(),
        program_hash: program.to_string(),
        summary_hash: None,
        events_hash: None,
    };
    let attempt = crate::io::guard::catch(|| {
        let scenario = scenario_of(base, entry)?;
        let mut source = ScenarioFile { file: dir.base(), scenario };
        source.scenario.robot.urdf = Some(dir.urdf());
        let model = Model::build(&source).map_err(|e| format!("invalid parameters: {e}"))?;
        let urdf_hash = super::content_hash(model.urdf_text.as_bytes());
        if urdf_hash != entry.urdf_hash {
            return Err(format!(
                "robot.urdf changed while the sweep ran: it hashes to {urdf_hash}, the plan recorded {}; plan the sweep again into a fresh folder",
                entry.urdf_hash
            ));
        }
        let run = crate::sim::run(&model, &mut |_| {});
        let summary = Summary::of(&model, &run).with_overrides(&overrides_of(entry));
        let report = options.reports.then(|| crate::output::files::report_html(&model, &run, &summary));
        Ok::<_, String>((
            summary,
            crate::output::files::events_csv(&model, &run),
            crate::output::files::timeseries_csv(&model, &run),
            run.outcome,
            report,
        ))
    });
    match attempt {
        Ok(Ok((summary, events, timeseries, outcome, report))) => {
            let (status, reason) = match outcome {
                Outcome::Completed => ("completed", None),
                Outcome::Failed { step, t, cause } => {
                    ("failed", Some(format!("at control step {step} (t = {t:.2} s): {cause}")))
                }
                Outcome::Deadlock { step, t, cause } => {
                    ("deadlock", Some(format!("at control step {step} (t = {t:.2} s): {cause}")))
                }
            };
            Outcomes {
                record: record(status, reason),
                summary: Some(summary),
                events: Some(events),
                timeseries: Some(timeseries),
                report,
            }
        }
        Ok(Err(reason)) => Outcomes {
            record: record("failed", Some(reason)),
            summary: None,
            events: None,
            timeseries: None,
            report: None,
        },
        Err(message) => Outcomes {
            record: record("failed", Some(format!("internal error: {message}"))),
            summary: None,
            events: None,
            timeseries: None,
            report: None,
        },
    }
}

/// Whether `runs/<id>/` holds a whole result for this entry: run.json with the entry's
/// hashes, the program that planned the sweep among them (with `accept_mixed`, any
/// program), and (unless the run failed before it simulated) a summary.json that parses,
/// is whole, has run.json's status and is the file the run wrote. Anything less is run
/// again, its folder replaced whole.
pub fn is_done(dir: &SweepDir, entry: &ManifestEntry, accept_mixed: bool) -> bool {
    match dir.result(entry) {
        RunResult::Done { .. } => true,
        RunResult::OtherProgram { .. } => accept_mixed,
        RunResult::Missing | RunResult::Corrupt(_) => false,
    }
}

/// The scenario hash of a run as the planner computed it: the folder's URDF named as
/// the planner names it, `robot.urdf`, whatever folder the sweep is in now.
fn planned_hash(scenario: &Scenario) -> String {
    let mut scenario = scenario.clone();
    scenario.robot.urdf = Some(std::path::PathBuf::from("robot.urdf"));
    super::plan::scenario_hash(&scenario)
}

fn write(dir: &SweepDir, outcomes: &Outcomes) -> Result<(), SweepError> {
    let report_size = outcomes.report.as_ref().map_or(0, |r| r.len());
    let staging = Staging::prepare(&dir.run(&outcomes.record.id), 512 * 1024 + report_size)?;
    let mut record = outcomes.record.clone();
    if let Some(summary) = &outcomes.summary {
        let json = serde_json::to_string_pretty(summary).expect("a summary serialises") + "\n";
        staging.write("summary.json", json.as_bytes())?;
        record.summary_hash = Some(super::content_hash(json.as_bytes()));
    }
    if let Some(events) = &outcomes.events {
        staging.write("events.csv", events.as_bytes())?;
        record.events_hash = Some(super::content_hash(events.as_bytes()));
    }
    if let Some(timeseries) = &outcomes.timeseries {
        staging.write("timeseries.csv", timeseries.as_bytes())?;
    }
    if let Some(report) = &outcomes.report {
        staging.write(crate::output::report::FILE_NAME, report.as_bytes())?;
    }
    // run.json last, with the hashes of what it vouches for: with it the run counts as done
    let record = serde_json::to_string_pretty(&record).expect("a record serialises") + "\n";
    staging.write("run.json", record.as_bytes())?;
    staging.commit()?;
    Ok(())
}

/// Runs a shard of the sweep in `dir`, `jobs` at a time, with the program that planned
/// it (see [`run_shard_with`]). `progress(done, failed, skipped, total)` is called as
/// runs finish.
pub fn run_shard(
    dir: &Path,
    shard: Shard,
    jobs: usize,
    progress: &(dyn Fn(usize, usize, usize, usize) + Sync),
) -> Result<ShardReport, SweepError> {
    run_shard_with(dir, shard, jobs, RunOptions::default(), progress)
}

/// Runs a shard of the sweep in `dir` with options. A program other than the one that
/// planned the sweep (a rebuilt or other copy of dacr) is refused, naming both hashes,
/// since its results would be mixed with the planning program's; with
/// `options.accept_mixed` it runs the runs that have no whole result yet, by any program,
/// and records its own hash in them. With `options.reports` each run writes its
/// report.html too.
pub fn run_shard_with(
    dir: &Path,
    shard: Shard,
    jobs: usize,
    options: RunOptions,
    progress: &(dyn Fn(usize, usize, usize, usize) + Sync),
) -> Result<ShardReport, SweepError> {
    let start = std::time::Instant::now();
    let folder = SweepDir::new(dir);
    let (plan, entries) = folder.read()?;
    folder.check_inputs(&plan, &entries)?;
    let base = Scenario::load(&folder.base(), &[]).map_err(Box::new)?.scenario;
    let program = super::program_hash();
    let mine: Vec<&ManifestEntry> =
        entries.iter().enumerate().filter(|(i, _)| shard.contains(*i)).map(|(_, e)| e).collect();
    // the program that planned the sweep runs it
    if let Some(entry) = mine.iter().find(|e| e.program_hash != program)
        && !options.accept_mixed
    {
        return Err(SweepError::Invalid {
            file: folder.manifest(),
            problem: format!(
                "the sweep was planned by the program hashing to {}, and this program hashes to {program} (a \
                 rebuilt or another copy of dacr): a sweep's runs are made by the program that planned it, so \
                 that results of two builds never mix; run it with that program, or plan the sweep again into a \
                 fresh folder (dacr sweep plan SWEEP.ron --out NEW_DIR) and run every shard with this one; \
                 --accept-mixed runs it anyway, each run recording its program",
                entry.program_hash
            ),
        });
    }
    // every run's scenario, as it will run, is the one the manifest planned
    for entry in &mine {
        if let Ok(scenario) = scenario_of(&base, entry) {
            let hash = planned_hash(&scenario);
            if hash != entry.scenario_hash {
                return Err(SweepError::Invalid {
                    file: folder.manifest(),
                    problem: format!(
                        "run {}: base.ron with the run's parameters hashes to {hash}, the manifest recorded {}, \
                         so the run would not run what was planned (base.ron or the manifest changed after \
                         planning); plan the sweep again into a fresh folder",
                        entry.id, entry.scenario_hash
                    ),
                });
            }
        }
    }
    let (done, failed, skipped) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0));
    let total = mine.len();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs.max(1)).build().map_err(|e| SweepError::Invalid {
        file: dir.to_path_buf(),
        problem: format!("cannot start {jobs} workers: {e}"),
    })?;
    let first_error = std::sync::Mutex::new(None);
    pool.scope(|scope| {
        for entry in &mine {
            let (folder, base, program, done, failed, skipped, first_error) =
                (&folder, &base, &program, &done, &failed, &skipped, &first_error);
            scope.spawn(move |_| {
                if first_error.lock().expect("not poisoned").is_some() {
                    return;
                }
                // with reports asked for, a run done without one is run again (one that
                // failed before it simulated has nothing to report)
                let run_dir = folder.run(&entry.id);
                let reported = !options.reports
                    || run_dir.join(crate::output::report::FILE_NAME).is_file()
                    || !run_dir.join("summary.json").is_file();
                if is_done(folder, entry, options.accept_mixed) && reported {
                    skipped.fetch_add(1, Ordering::Relaxed);
                } else {
                    let outcomes = execute(folder, base, entry, program, options);
                    if let Err(e) = write(folder, &outcomes) {
                        first_error.lock().expect("not poisoned").get_or_insert(e);
                        return;
                    }
                    if outcomes.record.status == "completed" { done } else { failed }.fetch_add(1, Ordering::Relaxed);
                }
                progress(
                    done.load(Ordering::Relaxed),
                    failed.load(Ordering::Relaxed),
                    skipped.load(Ordering::Relaxed),
                    total,
                );
            });
        }
    });
    if let Some(e) = first_error.into_inner().expect("not poisoned") {
        return Err(e);
    }
    Ok(ShardReport {
        done: done.into_inner(),
        failed: failed.into_inner(),
        skipped: skipped.into_inner(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let owned: Vec<(String, String)> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |name| owned.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone())
    }

    #[test]
    fn a_shard_comes_from_the_flag_then_slurm_then_kubernetes() {
        assert_eq!(Shard::from_args(Some("2/4"), &env(&[])).unwrap(), Shard { index: 2, count: 4 });
        assert_eq!(
            Shard::from_args(Some("4"), &env(&[("SLURM_ARRAY_TASK_ID", "3")])).unwrap(),
            Shard { index: 3, count: 4 }
        );
        // a resubmitted single task (--array=1) keeps its index
        assert_eq!(
            Shard::from_args(Some("4"), &env(&[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1")])).unwrap(),
            Shard { index: 1, count: 4 }
        );
        assert_eq!(
            Shard::from_args(Some("3"), &env(&[("JOB_COMPLETION_INDEX", "2")])).unwrap(),
            Shard { index: 2, count: 3 }
        );
        assert_eq!(
            Shard::from_args(None, &env(&[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap(),
            Shard { index: 1, count: 4 }
        );
        assert_eq!(Shard::from_args(None, &env(&[])).unwrap(), Shard::ALL);
    }

    #[test]
    fn a_bad_shard_is_refused_with_the_reason() {
        assert!(Shard::from_args(Some("4/4"), &env(&[])).unwrap_err().contains("below the count"));
        assert!(Shard::from_args(Some("x/4"), &env(&[])).unwrap_err().contains("not an index"));
        assert!(Shard::from_args(Some("4"), &env(&[])).unwrap_err().contains("no index"));
    }

    #[test]
    fn shards_split_the_runs_without_overlap() {
        let shards: Vec<Shard> = (0..3).map(|index| Shard { index, count: 3 }).collect();
        for run in 0..100 {
            assert_eq!(shards.iter().filter(|s| s.contains(run)).count(), 1);
        }
    }
}
