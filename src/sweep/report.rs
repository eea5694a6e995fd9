//! (plan, the runs' results, the sweep figures) ⇒ `report/report.html`: one page with
//! the table of runs, each judged by the run report's checks, and the sweep's figures.
//!
//! No 3-D replay: the merge reads summaries, not runs. A run written with `--reports`
//! is linked to its own `runs/<id>/report.html`.

use std::fmt::Write as _;
use std::path::Path;

use serde::Deserialize as _;

use super::PlanInfo;
use super::row::Row;
use crate::io::html::{self, Cell};
use crate::output::report::Verdict;
use crate::output::summary::Summary;

/// Most runs listed in the page's table (results.csv has them all).
pub const MAX_RUN_ROWS: usize = 5000;

/// A run's status: completed, failed, missing or corrupt.
fn status(row: &Row) -> &'static str {
    match (&row.record, &row.corrupt) {
        (_, Some(_)) => "corrupt",
        (None, None) => "missing",
        (Some(r), None) if r.status == "completed" => "completed",
        (Some(_), None) => "failed",
    }
}

fn number(summary: Option<&serde_json::Value>, pointer: &str, digits: usize) -> Cell {
    match summary.and_then(|s| s.pointer(pointer)) {
        Some(serde_json::Value::Number(n)) if n.is_u64() || n.is_i64() => Cell::number(n.to_string()),
        Some(v) => match v.as_f64() {
            Some(x) => Cell::number(format!("{x:.digits$}")),
            None => Cell::number("—"),
        },
        None => Cell::number("—"),
    }
}

/// The sweep's page. `dir` is the sweep folder (for the links to the runs' reports).
pub(super) fn html(dir: &Path, plan: &PlanInfo, rows: &[Row], figures: &[(String, String)]) -> String {
    let mut body = String::new();
    let count = |s: &str| rows.iter().filter(|r| status(r) == s).count();
    let (completed, failed, missing, corrupt) =
        (count("completed"), count("failed"), count("missing"), count("corrupt"));
    // each run judged by the run report's checks, its summary.json read back typed
    let judged: Vec<Option<Result<Vec<Verdict>, String>>> = rows
        .iter()
        .map(|r| {
            let summary = r.summary.as_ref()?;
            Some(Summary::deserialize(summary).map(|s| crate::output::report::checks(&s)).map_err(|e| e.to_string()))
        })
        .collect();
    let passing = rows
        .iter()
        .zip(&judged)
        .filter(|(r, v)| {
            status(r) == "completed"
                && matches!(v, Some(Ok(v)) if !v.is_empty() && v.iter().all(|v| v.pass != Some(false)))
        })
        .count();

    // what the sweep is and how it went
    let _ = writeln!(body, "<h1>dacr sweep report: {}</h1>", html::escape(&plan.name));
    let _ = writeln!(
        body,
        "<p class=\"outcome\">{} runs: {completed} completed, {failed} failed, {missing} missing, {corrupt} corrupt; varied: {}.</p>",
        rows.len(),
        html::escape(&if plan.parameters.is_empty() { "nothing".to_string() } else { plan.parameters.join(", ") })
    );
    let class = if passing == rows.len() { "pass" } else { "fail" };
    let _ = writeln!(body, "<p class=\"{class}\">{passing} of {} runs completed and pass every check.</p>", rows.len());

    // the runs
    body.push_str("<h2>Runs</h2>\n");
    let mut header: Vec<&str> = vec!["run"];
    header.extend(plan.parameters.iter().map(String::as_str));
    header.extend([
        "status",
        "checks failed",
        "convergence step",
        "max |e_p| after step 100, m",
        "min arm–arm, m",
        "min arm–wall, m",
        "collisions",
        "first collision, s",
    ]);
    let table: Vec<Vec<Cell>> = rows
        .iter()
        .zip(&judged)
        .take(MAX_RUN_ROWS)
        .map(|(row, verdicts)| {
            let id = &row.entry.id;
            let report = dir.join("runs").join(id).join(crate::output::report::FILE_NAME);
            let mut cells = vec![if report.is_file() {
                Cell::link(id, format!("../runs/{id}/{}", crate::output::report::FILE_NAME))
            } else {
                Cell::text(id)
            }];
            for p in &plan.parameters {
                let text = match row.entry.parameters.get(p) {
                    Some(serde_json::Value::String(s)) => s.clone(),
                    Some(v) => v.to_string(),
                    None => String::new(),
                };
                cells.push(Cell::number(text));
            }
            let state = status(row);
            let why = row.corrupt.clone().or_else(|| row.record.as_ref().and_then(|r| r.reason.clone()));
            let state_text = match why {
                Some(why) => format!("{state}: {why}"),
                None => state.to_string(),
            };
            cells.push(Cell::class(state_text, if state == "completed" { "pass" } else { "fail" }));
            cells.push(match verdicts {
                None => Cell::class("—", "na"),
                // a summary.json this build cannot read (another program's, merged with
                // accept_mixed): not judged
                Some(Err(why)) => Cell::class(format!("not judged: {why}"), "na"),
                Some(Ok(verdicts)) => {
                    let failing: Vec<&str> =
                        verdicts.iter().filter(|v| v.pass == Some(false)).map(|v| v.name).collect();
                    if failing.is_empty() {
                        Cell::class("none", "pass")
                    } else {
                        Cell::class(failing.join(", "), "fail")
                    }
                }
            });
            let s = row.summary.as_ref();
            cells.push(number(s, "/convergence_step", 0));
            cells.push(number(s, "/max_relative_error_after_step_100_m", 4));
            cells.push(number(s, "/min_arm_arm_distance_m", 4));
            cells.push(number(s, "/min_arm_wall_distance_m", 4));
            cells.push(number(s, "/collision_count", 0));
            cells.push(number(s, "/first_collision/time_s", 2));
            cells
        })
        .collect();
    body.push_str(&html::table(&header, &table));
    if rows.len() > MAX_RUN_ROWS {
        let _ = writeln!(
            body,
            "<p class=\"note\">The first {MAX_RUN_ROWS} of {} runs; results.csv has them all.</p>",
            rows.len()
        );
    }

    // the sweep's figures
    body.push_str("<h2>Figures</h2>\n");
    if figures.is_empty() {
        body.push_str("<p>No figure: the sweep varies no numeric parameter.</p>\n");
    }
    for (name, svg) in figures {
        body.push_str(&html::figure(name, svg));
    }
    let _ = writeln!(body, "<p class=\"note\">{}.</p>", html::escape(&plan.program));
    html::page(&format!("dacr sweep report: {}", plan.name), &body)
}
