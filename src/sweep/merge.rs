//! Manifest + run folders ⇒ `results.csv` (one row a run, by id) and `report/` (the
//! metrics against each varied parameter; the collision-free region of a two-parameter
//! grid; report.html with both and the table of runs), with the missing, failed and
//! corrupt runs listed. Runs made by another program than the one that planned the sweep
//! are refused, or with `accept_mixed` merged and listed; results.csv gives every run's
//! program.

use std::fmt::Write as _;
use std::path::Path;

use super::row::Row;
use super::{PlanInfo, RunResult, SweepDir, SweepError};
use crate::io::plot::{Panel, Series, panels_svg};
use crate::robot::{JointKind, Robot};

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

/// The cutting, rate and load columns of results.csv, after [`METRICS`]: empty where a
/// run has no rock (the cutting ones) or no loads (the load ones). From summary.json's
/// `cutting` and `loads`: the removed volume, the sustained rate and whether it was cut
/// within the drives' limits, the forming quality, the highest joint utilisation, the
/// drives' peak power and the overload episodes.
pub const CUTTING_METRICS: [&str; 10] = [
    "removed_volume_m3",
    "excavation_rate_m3_per_h",
    "rates_within_limits",
    "underbreak_area_m2",
    "underbreak_max_m",
    "overbreak_area_m2",
    "overbreak_max_m",
    "peak_utilisation",
    "peak_drive_power_w",
    "overload_count",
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

fn cell(value: &serde_json::Value) -> String {
    let text = match value {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text }
}

fn metric(summary: &serde_json::Value, key: &str) -> serde_json::Value {
    use serde_json::Value;
    let most = |values: Vec<f64>| values.into_iter().reduce(f64::max).map_or(Value::Null, Value::from);
    let loads = &summary["loads"];
    match key {
        "first_collision_time_s" => summary["first_collision"]["time_s"].clone(),
        "removed_volume_m3"
        | "excavation_rate_m3_per_h"
        | "rates_within_limits"
        | "underbreak_area_m2"
        | "underbreak_max_m"
        | "overbreak_area_m2"
        | "overbreak_max_m" => summary["cutting"][key].clone(),
        "overload_count" => loads[key].clone(),
        "peak_utilisation" => most(
            loads["joints"]
                .as_object()
                .map_or(Vec::new(), |joints| joints.values().filter_map(|j| j["peak_utilisation"].as_f64()).collect()),
        ),
        "peak_drive_power_w" => most(
            loads["heads"]
                .as_array()
                .map_or(Vec::new(), |heads| heads.iter().filter_map(|h| h["peak_power_w"].as_f64()).collect()),
        ),
        _ => summary.get(key).cloned().unwrap_or(Value::Null),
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
    for m in METRICS.iter().chain(&CUTTING_METRICS) {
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
        for m in METRICS.iter().chain(&CUTTING_METRICS) {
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

/// The unit of a scenario field a sweep varies, by its dotted path (a joint's by the
/// robot's joint kind, where the robot is known); `None` where none is known.
pub fn unit_of(path: &str, robot: Option<&Robot>) -> Option<&'static str> {
    let parts: Vec<&str> = path.split('.').collect();
    let joint_unit = |kind: Option<JointKind>| match kind {
        Some(JointKind::Prismatic) => "m",
        Some(_) => "rad",
        None => "m or rad",
    };
    let kind_of_name = |name: &str| robot.and_then(|r| r.dof_index(name).map(|d| r.dofs[d].kind));
    // the arm joints in column order, as trajectory points and initial.joints list them
    let kind_of_arm_joint = |k: &str| {
        let k: usize = k.parse().ok()?;
        let robot = robot?;
        robot.dofs.iter().filter(|d| d.arm.is_some()).nth(k).map(|d| d.kind)
    };
    Some(match parts.as_slice() {
        ["rail_speed"] => "m/s",
        ["control_rate"] => "Hz",
        ["physics_step" | "duration"] => "s",
        ["start_offsets", ..] => "s",
        ["initial", "rail"] => "m",
        ["initial", "joints", k] => joint_unit(kind_of_arm_joint(k)),
        ["controller", "gains", ..] => "1/control step",
        ["controller", "null_space_gain"] => "1/s",
        ["controller", "damping"] => "dimensionless",
        ["clearance", ..] => "m",
        ["laneway", "width" | "wall_height" | "arch_rise" | "floor" | "center_y" | "face"] => "m",
        ["trajectory", "points", _, k] => joint_unit(kind_of_arm_joint(k)),
        ["trajectory", "segment_steps", ..] => "control steps",
        ["trajectory", "left" | "right", "period"] => "s",
        ["trajectory", "left" | "right", ..] => "m",
        ["robot", "joint_limits", joint, "lower" | "upper"] => joint_unit(kind_of_name(joint)),
        _ => return None,
    })
}

/// An axis name with its unit: `rail_speed (m/s)`.
fn with_unit(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(unit) => format!("{name} ({unit})"),
        None => name.to_string(),
    }
}

/// The values of a varied parameter on a plot axis: numbers as they are, anything else
/// (an enum's variant, a flag) as categories in the order of the runs.
struct ParameterAxis {
    label: String,
    categories: Vec<String>,
}

impl ParameterAxis {
    fn of(path: &str, rows: &[Row], robot: Option<&Robot>) -> ParameterAxis {
        let values = rows.iter().filter_map(|r| r.entry.parameters.get(path));
        let numeric = values.clone().all(|v| v.is_number());
        let mut categories: Vec<String> = Vec::new();
        if !numeric {
            for v in values {
                let name = category(v);
                if !categories.contains(&name) {
                    categories.push(name);
                }
            }
        }
        let unit = if numeric { unit_of(path, robot) } else { None };
        ParameterAxis { label: with_unit(path, unit), categories }
    }

    /// The x of a run on this axis.
    fn x(&self, row: &Row, path: &str) -> Option<f64> {
        let v = row.entry.parameters.get(path)?;
        if self.categories.is_empty() {
            v.as_f64()
        } else {
            self.categories.iter().position(|c| *c == category(v)).map(|k| k as f64)
        }
    }
}

/// A parameter value as a category's name: a string as it is, anything else as JSON.
fn category(v: &serde_json::Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_string)
}

/// The robot planned into a sweep folder (for the units of joint parameters), if it loads.
fn folder_robot(dir: &Path) -> Option<Robot> {
    let folder = SweepDir::new(dir);
    let mut base = crate::scenario::Scenario::load(&folder.base(), &[]).ok()?;
    base.scenario.robot.urdf = Some(folder.urdf());
    crate::scenario::load_robot(&base).ok().map(|(robot, _)| robot)
}

fn write_report(dir: &Path, plan: &PlanInfo, rows: &[Row]) -> Result<(), SweepError> {
    let staging = crate::io::output::Staging::prepare(&dir.join("report"), 1 << 20)?;
    let mut figures = Vec::new();
    let robot = folder_robot(dir);
    let value = |row: &Row, key: &str| row.summary.as_ref().and_then(|s| metric(s, key).as_f64());
    let shown = [
        ("convergence_step", "convergence step (control step)"),
        ("max_relative_error_after_step_100_m", "max |e_p| after step 100 (m)"),
        ("min_arm_arm_distance_m", "min arm-arm distance (m)"),
        ("collision_count", "collisions (episodes)"),
        ("removed_volume_m3", "removed volume (m³)"),
        ("excavation_rate_m3_per_h", "sustained rate (m³/h)"),
        ("underbreak_max_m", "largest underbreak (m)"),
        ("peak_utilisation", "highest joint utilisation"),
        ("overload_count", "overloads (episodes)"),
    ];
    // the cutting and load panels where some run has them
    let always = 4;
    let shown: Vec<_> = shown
        .into_iter()
        .enumerate()
        .filter(|(k, (key, _))| *k < always || rows.iter().any(|r| value(r, key).is_some()))
        .map(|(_, shown)| shown)
        .collect();
    for p in &plan.parameters {
        let axis = ParameterAxis::of(p, rows, robot.as_ref());
        if !rows.iter().any(|r| axis.x(r, p).is_some()) {
            continue;
        }
        let panels: Vec<Panel> = shown
            .iter()
            .map(|(key, label)| Panel {
                title: key.to_string(),
                x_label: axis.label.clone(),
                y_label: label.to_string(),
                series: vec![Series::new(
                    *key,
                    rows.iter().filter_map(|r| Some((axis.x(r, p)?, value(r, key)?))).collect(),
                )],
                scatter: true,
                point_size: 4,
                x_categories: axis.categories.clone(),
                y_integer: matches!(*key, "convergence_step" | "collision_count" | "overload_count"),
                ..Panel::default()
            })
            .collect();
        let name = format!("metrics_vs_{}.svg", p.replace(['.', '/', '[', ']'], "_"));
        let svg = panels_svg(&format!("Metrics against {p}"), &panels, 2)?;
        staging.write(&name, svg.as_bytes())?;
        figures.push((name, svg));
    }
    // the collision-free region of a two-parameter grid
    let grid: Vec<&String> =
        plan.axes.iter().filter(|(paths, _)| paths.len() == 1).map(|(paths, _)| &paths[0]).collect();
    if grid.len() == 2 && plan.parameters.len() == 2 {
        let (px, py) = (grid[0], grid[1]);
        let (ax, ay) = (ParameterAxis::of(px, rows, robot.as_ref()), ParameterAxis::of(py, rows, robot.as_ref()));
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
                    rows.iter().filter(|r| class(r) == k).filter_map(|r| Some((ax.x(r, px)?, ay.x(r, py)?))).collect(),
                )
            })
            .collect();
        // a categorical y axis is drawn as numbered rows (one category a row)
        let y_label = if ay.categories.is_empty() {
            ay.label.clone()
        } else {
            let named: Vec<String> = ay.categories.iter().enumerate().map(|(k, c)| format!("{k} {c}")).collect();
            format!("{py}: {}", named.join(", "))
        };
        let panel = Panel {
            title: "collision-free region".into(),
            x_label: ax.label.clone(),
            y_label,
            series,
            scatter: true,
            point_size: 6,
            x_categories: ax.categories.clone(),
            ..Panel::default()
        };
        let svg = panels_svg(&format!("Sweep {}", plan.name), &[panel], 1)?;
        staging.write("collision_free_region.svg", svg.as_bytes())?;
        figures.push(("collision_free_region.svg".to_string(), svg));
    }
    // the page of it all: the runs, judged, and the figures
    staging.write(crate::output::report::FILE_NAME, super::report::html(dir, plan, rows, &figures).as_bytes())?;
    staging.commit()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped_robot() -> Robot {
        let names = crate::robot::RobotNames::default();
        Robot::from_urdf_str(crate::scenario::BUILT_IN_URDF, Path::new("urdf/dacr.urdf"), &names).unwrap()
    }

    #[test]
    fn a_varied_parameter_has_its_unit_from_the_schema_and_the_robot() {
        let robot = shipped_robot();
        for (path, unit) in [
            ("rail_speed", Some("m/s")),
            ("controller.null_space_gain", Some("1/s")),
            ("controller.damping", Some("dimensionless")),
            ("mode", None),
            ("start_offsets.right", Some("s")),
            ("clearance.arm_arm", Some("m")),
            ("laneway.face", Some("m")),
            // (q2, q3, a3, ...): column 2 is left_boom, a length; column 0 left_yaw, an angle
            ("trajectory.points.1.2", Some("m")),
            ("trajectory.points.1.0", Some("rad")),
            ("robot.joint_limits.left_boom.upper", Some("m")),
            ("robot.joint_limits.left_yaw.lower", Some("rad")),
            ("trajectory.segment_steps.0", Some("control steps")),
        ] {
            assert_eq!(unit_of(path, Some(&robot)), unit, "{path}");
        }
        assert_eq!(unit_of("robot.joint_limits.left_boom.upper", None), Some("m or rad"), "no robot");
        assert_eq!(with_unit("rail_speed", Some("m/s")), "rail_speed (m/s)");
    }
}
