//! Manifest + run folders ⇒ `results.csv` (one row a run, by id) and `report/` (the
//! metrics against each varied parameter; the collision-free region of a two-parameter
//! grid), with the missing, failed and corrupt runs listed. Runs made by another program
//! than the one that planned the sweep are refused, or with `accept_mixed` merged and
//! listed; results.csv gives every run's program.

use std::fmt::Write as _;
use std::path::Path;

use super::{ManifestEntry, PlanInfo, RunRecord, RunResult, SweepDir, SweepError};
use crate::io::plot::{Panel, Series, panels_svg};

/// The summary metrics in results.csv, in order (keys of summary.json).
pub const METRICS: [&str; 14] = [
    "convergence_step",
    "max_relative_error_after_convergence_m",
    "max_relative_error_after_step_100_m",
    "max_rotation_error_after_step_100_rad",
    "min_singular_value",
    "min_rate_scale",
    "min_arm_arm_distance_m",
    "min_arm_wall_distance_m",
    "collision_count",
    "proximity_count",
    "cutting_count",
    "max_cutting_depth_m",
    "first_collision_time_s",
    "physics_steps",
];

/// What merging found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Merged {
    pub runs: usize,
    pub completed: usize,
    /// Ids of the runs with no result.
    pub missing: Vec<String>,
    /// (id, reason) of the runs that failed.
    pub failed: Vec<(String, String)>,
    /// (id, what is wrong) of the runs whose folder holds a result that cannot be
    /// trusted (a summary.json cut short, unreadable or disagreeing with run.json);
    /// `dacr sweep run` runs them again.
    pub corrupt: Vec<(String, String)>,
    /// The program that planned the sweep (the manifest's `program_hash`).
    pub planned_program: String,
    /// (id, program hash) of the runs made by another program, merged with
    /// `accept_mixed` (without it the merge is refused).
    pub mixed: Vec<(String, String)>,
}

impl Merged {
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty() && self.failed.is_empty() && self.corrupt.is_empty()
    }
}

/// A result: the run's record and its summary, if any, or why it cannot be trusted.
struct Row<'a> {
    entry: &'a ManifestEntry,
    record: Option<RunRecord>,
    summary: Option<serde_json::Value>,
    corrupt: Option<String>,
}

fn cell(value: &serde_json::Value) -> String {
    let text = match value {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text }
}

fn metric(summary: &serde_json::Value, key: &str) -> serde_json::Value {
    match key {
        "first_collision_time_s" => summary["first_collision"]["time_s"].clone(),
        _ => summary.get(key).cloned().unwrap_or(serde_json::Value::Null),
    }
}

/// Merges the sweep in `dir`: writes results.csv and report/, and says what is missing.
/// Runs made by another program than the one that planned the sweep are refused.
pub fn merge(dir: &Path) -> Result<Merged, SweepError> {
    merge_mixed(dir, false)
}

/// As [`merge`]; with `accept_mixed`, runs made by another program are merged too, and
/// listed in `Merged::mixed` (results.csv gives every run's program).
pub fn merge_mixed(dir: &Path, accept_mixed: bool) -> Result<Merged, SweepError> {
    let folder = SweepDir::new(dir);
    let (plan, entries) = folder.read()?;
    folder.check_inputs(&plan, &entries)?;
    let mut mixed = Vec::new();
    let rows: Vec<Row> = entries
        .iter()
        .map(|entry| match folder.result(entry) {
            RunResult::Missing => Row { entry, record: None, summary: None, corrupt: None },
            RunResult::Corrupt(why) => Row { entry, record: None, summary: None, corrupt: Some(why) },
            RunResult::Done { record, summary } => Row { entry, record: Some(record), summary, corrupt: None },
            RunResult::OtherProgram { record, summary, .. } => {
                mixed.push((entry.id.clone(), record.program_hash.clone()));
                Row { entry, record: Some(record), summary, corrupt: None }
            }
        })
        .collect();
    let planned_program = entries.first().map(|e| e.program_hash.clone()).unwrap_or_default();
    if !mixed.is_empty() && !accept_mixed {
        return Err(SweepError::MixedPrograms { dir: dir.to_path_buf(), planned: planned_program, runs: mixed });
    }

    // the RMSE columns, from the first summary that has them
    let rmse: Vec<String> = rows
        .iter()
        .find_map(|r| r.summary.as_ref()?.get("joint_rmse")?.as_object().map(|m| m.keys().cloned().collect()))
        .unwrap_or_default();

    let mut csv = String::from("id");
    for p in &plan.parameters {
        let _ = write!(csv, ",{}", cell(&serde_json::Value::String(p.clone())));
    }
    csv.push_str(",status,failure,program_sha256");
    for m in METRICS {
        let _ = write!(csv, ",{m}");
    }
    for r in &rmse {
        let _ = write!(csv, ",rmse_{r}");
    }
    csv.push('\n');
    let mut merged = Merged { runs: entries.len(), planned_program, mixed, ..Merged::default() };
    for row in &rows {
        let _ = write!(csv, "{}", row.entry.id);
        for p in &plan.parameters {
            let _ = write!(csv, ",{}", cell(row.entry.parameters.get(p).unwrap_or(&serde_json::Value::Null)));
        }
        let (status, reason) = match &row.record {
            None if row.corrupt.is_some() => {
                let why = row.corrupt.clone().unwrap_or_default();
                merged.corrupt.push((row.entry.id.clone(), why.clone()));
                ("corrupt".to_string(), why)
            }
            None => {
                merged.missing.push(row.entry.id.clone());
                ("missing".to_string(), String::new())
            }
            Some(r) if r.status == "completed" => {
                merged.completed += 1;
                (r.status.clone(), String::new())
            }
            Some(r) => {
                let reason = r.reason.clone().unwrap_or_default();
                merged.failed.push((row.entry.id.clone(), reason.clone()));
                (r.status.clone(), reason)
            }
        };
        let program = row.record.as_ref().map_or(String::new(), |r| r.program_hash.clone());
        let _ = write!(csv, ",{status},{},{program}", cell(&serde_json::Value::String(reason)));
        let null = serde_json::Value::Null;
        for m in METRICS {
            let v = row.summary.as_ref().map_or(null.clone(), |s| metric(s, m));
            let _ = write!(csv, ",{}", cell(&v));
        }
        for r in &rmse {
            let v = row.summary.as_ref().map_or(null.clone(), |s| s["joint_rmse"][r].clone());
            let _ = write!(csv, ",{}", cell(&v));
        }
        csv.push('\n');
    }
    let results = dir.join("results.csv");
    crate::io::output::write_file(&results, csv.as_bytes())?;
    write_report(dir, &plan, &rows)?;
    Ok(merged)
}

fn write_report(dir: &Path, plan: &PlanInfo, rows: &[Row]) -> Result<(), SweepError> {
    let staging = crate::io::output::Staging::prepare(&dir.join("report"), 1 << 20)?;
    let numeric = |row: &Row, p: &str| row.entry.parameters.get(p).and_then(|v| v.as_f64());
    let value = |row: &Row, key: &str| row.summary.as_ref().and_then(|s| metric(s, key).as_f64());
    let shown = [
        ("convergence_step", "control step"),
        ("max_relative_error_after_step_100_m", "m"),
        ("min_arm_arm_distance_m", "m"),
        ("collision_count", "episodes"),
    ];
    for p in &plan.parameters {
        if !rows.iter().any(|r| numeric(r, p).is_some()) {
            continue;
        }
        let panels: Vec<Panel> = shown
            .iter()
            .map(|(key, unit)| Panel {
                title: key.to_string(),
                x_label: p.clone(),
                y_label: unit.to_string(),
                series: vec![Series::new(
                    *key,
                    rows.iter().filter_map(|r| Some((numeric(r, p)?, value(r, key)?))).collect(),
                )],
                scatter: true,
                point_size: 4,
                ..Panel::default()
            })
            .collect();
        let name = format!("metrics_vs_{}.svg", p.replace(['.', '/', '[', ']'], "_"));
        staging.write(&name, panels_svg(&format!("Metrics against {p}"), &panels, 2)?.as_bytes())?;
    }
    // the collision-free region of a two-parameter grid
    let grid: Vec<&String> =
        plan.axes.iter().filter(|(paths, _)| paths.len() == 1).map(|(paths, _)| &paths[0]).collect();
    if grid.len() == 2 && plan.parameters.len() == 2 {
        let (px, py) = (grid[0], grid[1]);
        let class = |r: &Row| match (&r.record, r.summary.as_ref().and_then(|s| s["collision_count"].as_u64())) {
            (Some(rec), Some(0)) if rec.status == "completed" => 0,
            (Some(rec), Some(_)) if rec.status == "completed" => 1,
            _ => 2,
        };
        let series = ["collision-free", "collision", "failed or missing"]
            .iter()
            .enumerate()
            .map(|(k, name)| {
                Series::new(
                    *name,
                    rows.iter()
                        .filter(|r| class(r) == k)
                        .filter_map(|r| Some((numeric(r, px)?, numeric(r, py)?)))
                        .collect(),
                )
            })
            .collect();
        let panel = Panel {
            title: "collision-free region".into(),
            x_label: px.clone(),
            y_label: py.clone(),
            series,
            scatter: true,
            point_size: 6,
            ..Panel::default()
        };
        staging
            .write("collision_free_region.svg", panels_svg(&format!("Sweep {}", plan.name), &[panel], 1)?.as_bytes())?;
    }
    staging.commit()?;
    Ok(())
}
