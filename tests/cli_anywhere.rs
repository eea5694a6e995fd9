//! `dacr` from any folder: the shipped scenarios and sweep files are built into the
//! program, found by name where no file of that name is, and behave as the files do.

mod common;

use std::path::Path;
use std::process::Output;

use common::{dacr, repo_path, scratch};
use dacr::shipped::{SCENARIOS, Source};

/// Runs the dacr binary in `folder`.
fn dacr_in(folder: &Path, args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
        .args(args)
        .current_dir(folder)
        .output()
        .expect("the dacr binary runs")
}

fn ok(output: &Output) -> String {
    let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "{text}");
    text
}

#[test]
fn every_shipped_scenario_read_from_the_program_is_the_file_in_scenarios() {
    for shipped in SCENARIOS.iter().filter(|f| !f.name().starts_with("sweep")) {
        let from_file = dacr::scenario::Scenario::load(&repo_path(shipped.path), &[]).unwrap();
        let built_in = dacr::scenario::Scenario::load_source(&Source::Shipped(shipped), &[]).unwrap();
        // the file names ../urdf/dacr.urdf, which is the URDF built in
        let mut expected = from_file.scenario.clone();
        if let Some(urdf) = &expected.robot.urdf {
            let text = std::fs::read_to_string(urdf).unwrap();
            assert_eq!(text, dacr::scenario::BUILT_IN_URDF, "{}: names the shipped URDF", shipped.path);
            expected.robot.urdf = None;
        }
        assert_eq!(built_in.scenario, expected, "{}: the built-in copy reads as the file", shipped.path);
        let (a, b) =
            (dacr::sim::model::Model::build(&from_file).unwrap(), dacr::sim::model::Model::build(&built_in).unwrap());
        assert_eq!(a.urdf_text, b.urdf_text, "{}: the same robot", shipped.path);
        assert_eq!((a.control_steps, &a.name, &a.output), (b.control_steps, &b.name, &b.output), "{}", shipped.path);
        assert_eq!(built_in.file, Path::new(&format!("{} (built in)", shipped.path)), "named as built in");
    }
}

#[test]
fn mode2_run_outside_the_repository_writes_the_same_bytes_as_inside() {
    let inside = scratch("anywhere-inside");
    ok(&dacr(&["scenario", "mode2.ron", "--quiet", "--out", inside.to_str().unwrap()]));
    let elsewhere = scratch("anywhere-elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let printed = ok(&dacr_in(&elsewhere, &["scenario", "mode2.ron", "--quiet"]));
    assert!(printed.starts_with("mode2: completed 460 control steps"), "{printed}");
    assert!(printed.trim_end().ends_with("-> out/mode2"), "the default output folder is in the current one: {printed}");
    for file in ["summary.json", "timeseries.csv", "events.csv"] {
        let a = std::fs::read(inside.join(file)).unwrap();
        let b = std::fs::read(elsewhere.join("out/mode2").join(file)).unwrap();
        assert!(a == b, "{file}: the built-in mode2.ron gives other bytes than scenarios/mode2.ron");
    }
    // the workspace of a shipped scenario, from there too
    let printed = ok(&dacr_in(&elsewhere, &["workspace", "mode1.ron", "--samples", "20000", "--exact-voxel", "0.1"]));
    assert!(printed.contains("workspace of dacr (scenario mode1)"), "{printed}");
    let _ = std::fs::remove_dir_all(&inside);
    let _ = std::fs::remove_dir_all(&elsewhere);
}

#[test]
fn every_shipped_sweep_planned_outside_the_repository_is_the_sweep_planned_inside() {
    let elsewhere = scratch("anywhere-sweep-elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    for sweep in SCENARIOS.iter().filter(|f| f.name().starts_with("sweep")) {
        let inside = scratch(&format!("anywhere-inside-{}", sweep.name()));
        ok(&dacr(&["sweep", "plan", sweep.path, "--out", inside.to_str().unwrap()]));
        let planned = elsewhere.join(sweep.name());
        ok(&dacr_in(&elsewhere, &["sweep", "plan", sweep.name(), "--out", planned.to_str().unwrap()]));
        for file in ["manifest.jsonl", "plan.json", "base.ron", "robot.urdf"] {
            let a = std::fs::read(inside.join(file)).unwrap();
            let b = std::fs::read(planned.join(file)).unwrap();
            assert!(a == b, "{}: {file} differs between the built-in copy and the file", sweep.path);
        }
        let _ = std::fs::remove_dir_all(&inside);
    }
    let _ = std::fs::remove_dir_all(&elsewhere);
}

#[test]
fn a_name_found_nowhere_says_every_place_looked_and_lists_the_shipped_files() {
    let elsewhere = scratch("anywhere-missing");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let here = elsewhere.canonicalize().unwrap();
    for args in [&["scenario", "mode3.ron"][..], &["workspace", "mode3.ron"], &["sweep", "plan", "mode3.ron"]] {
        let out = dacr_in(&elsewhere, args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        for needle in [
            "mode3.ron: no such file".to_string(),
            here.join("mode3.ron").display().to_string(),
            here.join("scenarios/mode3.ron").display().to_string(),
            "built into dacr".to_string(),
            "mode2.ron".to_string(),
            "sweep_gains.ron".to_string(),
        ] {
            assert!(stderr.contains(&needle), "{args:?}: `{needle}` in {stderr}");
        }
    }
    let _ = std::fs::remove_dir_all(&elsewhere);
}

#[test]
fn a_file_given_to_the_wrong_command_names_the_command_it_is_for() {
    for (args, needles) in [
        (
            &["scenario", "sweep_gains.ron"][..],
            &["sweep_gains.ron", "is a sweep file", "dacr sweep sweep_gains.ron"][..],
        ),
        (&["workspace", "sweep_swing.ron"], &["is a sweep file", "dacr sweep sweep_swing.ron"]),
        (&["sweep", "mode2.ron"], &["mode2.ron", "is a scenario, not a sweep file", "dacr scenario mode2.ron"]),
        (&["sweep", "plan", "mode2.ron"], &["is a scenario, not a sweep file", "Sweep(base: \"mode2.ron\""]),
    ] {
        let out = dacr(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        for needle in needles {
            assert!(stderr.contains(needle), "{args:?}: `{needle}` in {stderr}");
        }
    }
}
