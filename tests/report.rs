//! report.html: one self-contained page per run, written by `dacr scenario`, by
//! `dacr plan --check` for the plan's run, by `dacr sweep --reports` for each run on
//! request, and for every merged sweep in its `report/` folder.

mod common;

use std::path::Path;

use common::{dacr, repo_path, scratch};

fn ok(output: &std::process::Output) -> String {
    let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "{text}");
    text
}

/// The replay document a report embeds.
fn replay_of(report: &Path) -> serde_json::Value {
    let page = std::fs::read_to_string(report).unwrap_or_else(|e| panic!("{}: {e}", report.display()));
    let open = "<script type=\"application/json\" id=\"dacr-replay\">";
    let start = page.find(open).expect("the replay data") + open.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).unwrap()
}

#[test]
fn a_mode2_run_writes_a_report_under_2_mb_with_every_control_step_and_no_report_when_asked() {
    let out = scratch("report-mode2");
    ok(&dacr(&["scenario", "mode2.ron", "--out", out.to_str().unwrap(), "--quiet"]));
    let report = out.join("report.html");
    let bytes = std::fs::metadata(&report).unwrap().len();
    assert!(bytes < 2_000_000, "report.html is {bytes} bytes");
    // mode2.ron: segments of 100, 20, 100, 20, 100, 20 and 100 control steps
    let data = replay_of(&report);
    assert_eq!(data["times"].as_array().unwrap().len(), 100 + 20 + 100 + 20 + 100 + 20 + 100);
    assert_eq!(data["face"]["x"], 7.5, "mode2.ron's laneway.face");
    let page = std::fs::read_to_string(&report).unwrap();
    assert!(page.contains("All 7 checks pass."), "mode2 passes every check");
    for figure in ["fig12_joint_rates.svg", "fig16_head_paths.svg", "clearance.svg"] {
        assert!(page.contains(&format!("<figcaption>{figure}</figcaption>")), "{figure} inline");
    }

    let bare = scratch("report-none");
    ok(&dacr(&["scenario", "mode2.ron", "--out", bare.to_str().unwrap(), "--quiet", "--no-report"]));
    assert!(bare.join("summary.json").is_file() && !bare.join("report.html").exists());
    // a folder with a report in it is an earlier output, replaced on the next run
    ok(&dacr(&["scenario", "mode2.ron", "--out", out.to_str().unwrap(), "--quiet", "--no-report"]));
    assert!(!report.exists());
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&bare);
}

#[test]
fn a_collision_run_reports_its_failed_checks_and_the_first_collision() {
    let out = scratch("report-collision");
    ok(&dacr(&["scenario", "collision_synchronous_swing.ron", "--out", out.to_str().unwrap(), "--quiet"]));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    // its laneway and coal face add two checks: the arm–wall clearance, passed, and the
    // underbreak, which the swing, no cutting cycle, fails (it leaves the section's rock)
    assert!(page.contains("3 of 8 checks fail: arm–arm clearance, collisions, underbreak."), "the verdict");
    let first = summary["first_collision"]["time_s"].as_f64().unwrap();
    assert!(page.contains(&format!("first at {first:.2} s")), "the outcome line names the first collision");
    let data = replay_of(&out.join("report.html"));
    let collisions: Vec<f64> = data["episodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "collision")
        .map(|e| e["start"].as_f64().unwrap())
        .collect();
    assert_eq!(collisions.len() as u64, summary["collision_count"].as_u64().unwrap());
    assert_eq!(collisions.iter().copied().fold(f64::INFINITY, f64::min), first);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_plans_checked_run_is_written_beside_its_scenario_file_with_its_report() {
    let dir = scratch("report-plan");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("plan_5p2x4.ron");
    let text = ok(&dacr(&["plan", "--section", "5.2x4", "--no-loads", "--out", file.to_str().unwrap(), "--check"]));
    assert!(text.contains("plan_5p2x4: completed"), "{text}");
    let checked = dir.join("plan_5p2x4");
    let data = replay_of(&checked.join("report.html"));
    // as many steps as the written scenario has
    let written = dacr::scenario::Scenario::load(&file, &[]).unwrap();
    let model = dacr::sim::model::Model::build(&written).unwrap();
    assert_eq!(data["times"].as_array().unwrap().len(), model.control_steps);
    assert!(checked.join("summary.json").is_file() && checked.join("events.csv").is_file());

    // elsewhere, and without a report
    let other = dir.join("elsewhere");
    // (the plan file is there from the run above: --force writes it again)
    let args = [
        "plan",
        "--section",
        "5.2x4",
        "--no-loads",
        "--out",
        file.to_str().unwrap(),
        "--force",
        "--check",
        "--check-out",
    ];
    ok(&dacr(&[&args[..], &[other.to_str().unwrap(), "--no-report"]].concat()));
    assert!(other.join("summary.json").is_file() && !other.join("report.html").exists());
    let refused = dacr(&["plan", "--section", "5.2x4", "--out", file.to_str().unwrap(), "--force", "--no-report"]);
    assert_eq!(refused.status.code(), Some(2), "--no-report without --check is a usage error");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_writes_one_merged_report_and_per_run_reports_only_when_asked() {
    let dir = scratch("report-sweep");
    let sweep = repo_path("tests/fixtures/sweeps/small.ron");
    ok(&dacr(&["sweep", sweep.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--jobs", "2"]));
    // small.ron: 2 offsets x 2 zipped swings x 2 random draws
    let ids: Vec<String> = (0..8).map(|i| format!("{i:04}")).collect();
    for id in &ids {
        assert!(dir.join("runs").join(id).join("summary.json").is_file(), "run {id}");
        assert!(!dir.join("runs").join(id).join("report.html").exists(), "run {id}: no report unless asked");
    }
    let merged = std::fs::read_to_string(dir.join("report/report.html")).unwrap();
    for id in &ids {
        assert!(merged.contains(&format!("<td>{id}</td>")), "run {id} in the table, unlinked");
    }
    assert!(merged.contains("<figcaption>metrics_vs_start_offsets_right.svg</figcaption>"));
    assert!(!merged.contains("dacr-replay"), "no replay in the sweep's page");

    // asked for: the runs done without a report are run again, and the merge links them
    let text = ok(&dacr(&["sweep", "run", dir.to_str().unwrap(), "--reports", "--jobs", "2"]));
    assert!(text.contains("8 runs done, 0 failed, 0 skipped"), "{text}");
    ok(&dacr(&["sweep", "merge", dir.to_str().unwrap()]));
    let merged = std::fs::read_to_string(dir.join("report/report.html")).unwrap();
    for id in &ids {
        let report = dir.join("runs").join(id).join("report.html");
        assert_eq!(replay_of(&report)["title"], "swing_offset", "run {id}");
        assert!(merged.contains(&format!("<a href=\"../runs/{id}/report.html\">{id}</a>")), "run {id} linked");
    }
    let again = ok(&dacr(&["sweep", "run", dir.to_str().unwrap(), "--reports"]));
    assert!(again.contains("0 runs done, 0 failed, 8 skipped"), "{again}");
    let _ = std::fs::remove_dir_all(&dir);
}
