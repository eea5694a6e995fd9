//! report.html: one self-contained page per run, written by `dacr scenario`, by
//! `dacr plan --check` for the plan's run, by `dacr sweep --reports` for each run on
//! request, and for every merged sweep in its `report/` folder.

mod common;

use std::path::Path;

use common::{dacr, repo_path, run_and_summarise, scenario_model, scratch};
use dacr::output::report::{Verdict, checks};
use dacr::sim::loads::Overload;

fn ok(output: &std::process::Output) -> String {
    let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "{text}");
    text
}

/// The replay document a report embeds.
fn replay_of(report: &Path) -> serde_json::Value {
    let page = std::fs::read_to_string(report).unwrap_or_else(|e| panic!("{}: {e}", report.display()));
    let text = dacr::output::report::replay_document(&page).unwrap_or_else(|e| panic!("{}: {e}", report.display()));
    serde_json::from_str(&text).unwrap()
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
    // its drums never reach the face: the first screen states that nothing was cut open
    // and shows no forming quality
    assert!(page.contains("<div class=\"answer\">"), "the answer on the first screen");
    assert!(page.contains("nothing cut open at the station"));
    assert!(!page.contains("<b>underbreak</b>") && !page.contains("<b>overbreak</b>"));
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
    // its laneway, coal face and loads add four checks: the arm–wall clearance, passed; the
    // underbreak, which the swing, no cutting cycle, fails (it leaves the section's rock);
    // and the two overload rows, passed (the drives carry the slow swing's loads)
    assert!(page.contains("3 of 10 checks fail: arm–arm clearance, collisions, underbreak."), "the verdict");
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
    // each run judged by the run report's checks, read back from its summary.json
    assert!(!merged.contains("not judged"), "every summary.json reads back");
    // the wider swing with the right arm started at once collides (two runs), the rest pass
    let failing = "<td class=\"fail\">arm–arm clearance, collisions</td>";
    assert_eq!(merged.matches(failing).count(), 2, "runs 0002 and 0003 fail their clearance and collide");
    assert_eq!(merged.matches("<td class=\"pass\">none</td>").count(), 6, "the other six fail no check");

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

/// A run judged: its row of `name`, if shown.
fn row<'a>(verdicts: &'a [Verdict], name: &str) -> Option<&'a Verdict> {
    verdicts.iter().find(|v| v.name == name)
}

#[test]
fn every_check_that_applies_to_a_shipped_scenario_shows_in_its_report() {
    // the shipped scenarios but the sweeps' bases, each over its first 20 s at most
    let mut files: Vec<String> = std::fs::read_dir(repo_path("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".ron") && !name.starts_with("sweep_"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "{files:?}");
    let (mut loaded, mut cut, mut walled) = (0, 0, 0);
    for file in &files {
        let shortened = scenario_model(file, &[]).duration() > 20.0;
        let model = scenario_model(file, if shortened { &["duration=20.0"] } else { &[] });
        let (run, summary) = run_and_summarise(&model);
        let verdicts = checks(&summary);

        // every run: its outcome, its clearances, its collisions and its tracking
        for name in [
            "run completed",
            "arm–arm clearance",
            "arm–platform clearance",
            "arm–wall clearance",
            "collisions",
            "tracking: |e_p| converged within 100 control steps",
            "tracking: max |e_p| after step 100",
        ] {
            assert!(row(&verdicts, name).is_some(), "{file}: no `{name}` row");
        }
        // a laneway: the arm–wall clearance is measured, and judged
        let laneway = model.laneway.is_some();
        let arm_wall = row(&verdicts, "arm–wall clearance").unwrap();
        assert_eq!(arm_wall.pass.is_some(), laneway, "{file}: laneway {laneway}, arm–wall {arm_wall:?}");
        // drums that cut rock (the removal the rock stage recorded step by step): the underbreak
        let removed: f64 = run.cutting.as_ref().map_or(0.0, |c| c.samples.iter().flatten().map(|h| h.volume).sum());
        let underbreak = row(&verdicts, "underbreak");
        assert_eq!(underbreak.is_some(), removed > 0.0, "{file}: {removed} m³ cut, underbreak {underbreak:?}");
        // the loads on (the file says so, and it has a rock): both overload rows, judged
        let loads = model.scenario.loads && model.rock.is_some();
        for name in ["drum drive overloads", "joints at their effort limit"] {
            let overload = row(&verdicts, name);
            assert_eq!(overload.is_some(), loads, "{file}: loads {loads}, `{name}` {overload:?}");
            assert!(overload.is_none_or(|v| v.pass.is_some()), "{file}: `{name}` judged");
        }
        (loaded, cut, walled) =
            (loaded + usize::from(loads), cut + usize::from(removed > 0.0), walled + usize::from(laneway));

        // and the page shows each row and counts them in its verdict
        let page = dacr::output::files::report_html(&model, &run, &summary);
        let table = &page[page.find("<h2>Checks</h2>").expect("the checks")..];
        let table = &table[..table.find("</table>").unwrap()];
        for v in &verdicts {
            let name = v.name.replace('&', "&amp;");
            assert!(table.contains(&format!("<tr><td>{name}</td>")), "{file}: the page has no `{}` row", v.name);
        }
        assert_eq!(table.matches("<tr><td>").count(), verdicts.len(), "{file}: one table row a check");
        let judged = verdicts.iter().filter(|v| v.pass.is_some()).count();
        assert!(page.contains(&format!(" {judged} checks")), "{file}: the verdict counts {judged} checks");
    }
    // the shipped files cover each case
    assert!(loaded >= 5 && cut >= 5 && walled >= 10, "loads {loaded}, cut {cut}, laneway {walled}");
}

#[test]
fn a_plan_whose_drum_drives_are_overloaded_fails_its_overload_check() {
    // the 5.2 x 4 m plan with 40 kW drums instead of its 160 kW: over its first 20 s the
    // picks demand more than the drives give, episode after episode
    let weak = scenario_model("plan_5p2x4.ron", &["cutter.power=40", "duration=20.0"]);
    let (run, summary) = run_and_summarise(&weak);
    let events = &run.loads.as_ref().expect("the loads ran").events;
    let drive = events.iter().filter(|e| matches!(e.what, Overload::Drive { .. })).count();
    let effort = events.iter().filter(|e| matches!(e.what, Overload::Effort { .. })).count();
    assert!(drive > 0, "the 40 kW drives overload within 20 s");
    let verdicts = checks(&summary);
    let overloads = row(&verdicts, "drum drive overloads").expect("the overload row");
    assert_eq!((overloads.value.clone(), overloads.pass), (drive.to_string(), Some(false)), "{drive} episodes");
    let at_limit = row(&verdicts, "joints at their effort limit").expect("the effort row");
    assert_eq!((at_limit.value.clone(), at_limit.pass), (effort.to_string(), Some(effort == 0)));
    let page = dacr::output::files::report_html(&weak, &run, &summary);
    let verdict = &page[page.find("checks fail: ").expect("a failing verdict")..];
    assert!(verdict[..verdict.find("</p>").unwrap()].contains("drum drive overloads"), "the verdict names it");
    // and its rates are the path's geometry, not what such drives could cut
    assert_eq!(summary.cutting.as_ref().map(|c| c.rates_within_limits), Some(Some(false)), "40 kW drums");
    // the first screen says so: the drum tile fails beside its 40 kW, the rate is marked
    let tiles = dacr::output::report::answer(&summary, &verdicts);
    let tile = |label: &str| tiles.iter().find(|t| t.label == label).unwrap_or_else(|| panic!("no {label} tile"));
    assert_eq!(tile("drum power, peak").pass, Some(false));
    assert!(tile("drum power, peak").limit.starts_with("of 40 kW"), "{:?}", tile("drum power, peak"));
    assert_eq!(tile("excavation rate").limit, "beyond the drives' limits");
    let removed = summary.cutting.as_ref().unwrap().removed_volume_m3;
    assert_eq!(tile("cut").value, format!("{removed:.2} m³"));
    assert!(page.contains("<div class=\"tile fail\"><b>drum power, peak</b>"), "drawn as failing");

    // at the plan's own 160 kW the same 20 s pass it
    let (_, shipped) = run_and_summarise(&scenario_model("plan_5p2x4.ron", &["duration=20.0"]));
    let verdicts = checks(&shipped);
    assert_eq!(row(&verdicts, "drum drive overloads").map(|v| v.pass), Some(Some(true)), "160 kW drums");
    let tiles = dacr::output::report::answer(&shipped, &verdicts);
    let drum = tiles.iter().find(|t| t.label == "drum power, peak").expect("the drum tile");
    assert_eq!(drum.pass, Some(true));
    assert!(drum.limit.starts_with("of 160 kW"), "{drum:?}");
}
