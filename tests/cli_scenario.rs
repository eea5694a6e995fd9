//! `dacr scenario`: what a user runs, what it writes, what it prints.

mod common;

use common::{dacr, scratch};

#[test]
fn mode2_runs_from_the_scenarios_folder_and_writes_every_output() {
    let out = scratch("mode2");
    let result = dacr(&["scenario", "mode2.ron", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "{stdout}{}", String::from_utf8_lossy(&result.stderr));
    assert_eq!(stdout.lines().count(), 1, "one line says the outcome: {stdout}");
    assert!(stdout.starts_with("mode2: completed 460 control steps"), "{stdout}");
    for file in [
        "timeseries.csv",
        "summary.json",
        "timing.json",
        "fig12_joint_rates.svg",
        "fig13_joints.svg",
        "fig14_relative_position.svg",
        "fig15_relative_error.svg",
        "fig16_head_paths.svg",
        "clearance.svg",
        "events.csv",
    ] {
        assert!(out.join(file).is_file(), "{file} is missing");
    }
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "mode",
        "physics_steps",
        "control_steps",
        "sim_time_s",
        "convergence_step",
        "max_relative_error_after_convergence_m",
        "joint_rmse",
        "min_singular_value",
        "paper",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks `{key}`");
    }
    assert_eq!(summary["mode"], "mode2");
    assert_eq!(summary["overrides"], serde_json::json!([]), "the file as it is");
    assert_eq!(summary["paper"]["relative_error_after_convergence_m"], 0.01837);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 461, "a header and one row a control step");
    assert!(csv.lines().next().unwrap().starts_with("step,t,q_desired.rail,"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn set_overrides_a_field_and_the_summary_shows_it() {
    let out = scratch("set");
    let result = dacr(&[
        "scenario",
        "mode2.ron",
        "--set",
        "mode=Mode1",
        "--set",
        "duration=5.0",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.starts_with("mode2 --set mode=Mode1 --set duration=5.0: completed 50 control steps"),
        "the line says what ran, not plain mode2: {stdout}"
    );
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["mode"], "mode1");
    assert_eq!(summary["control_steps"], 50);
    assert_eq!(summary["overrides"], serde_json::json!(["mode=Mode1", "duration=5.0"]), "summary.json says so too");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_bad_set_is_an_error_naming_the_path() {
    let result = dacr(&["scenario", "mode2.ron", "--set", "controller.gainz=0.1"]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2));
    assert!(stderr.contains("--set controller.gainz") && stderr.contains("no field `gainz`"), "{stderr}");
}

#[test]
fn summaries_hold_no_wall_clock_so_two_runs_give_the_same_bytes() {
    let (a, b) = (scratch("same-a"), scratch("same-b"));
    for out in [&a, &b] {
        let result = dacr(&["scenario", "mode2.ron", "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(result.status.success());
    }
    for file in ["summary.json", "timeseries.csv"] {
        assert_eq!(std::fs::read(a.join(file)).unwrap(), std::fs::read(b.join(file)).unwrap(), "{file} differs");
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn an_output_that_is_a_file_or_a_folder_of_other_files_is_refused_before_the_run_and_kept() {
    let root = scratch("refused-out");
    std::fs::create_dir_all(root.join("notes")).unwrap();
    std::fs::write(root.join("notes/precious.txt"), "keep").unwrap();
    std::fs::write(root.join("a-file"), "keep").unwrap();
    for (name, why) in [("notes", "files dacr did not write"), ("a-file", "not a folder")] {
        let out = dacr(&["scenario", "mode2.ron", "--quiet", "--out", root.join(name).to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(why) && !stderr.contains("completed"), "{stderr}");
    }
    assert_eq!(std::fs::read_to_string(root.join("notes/precious.txt")).unwrap(), "keep");
    assert_eq!(std::fs::read_to_string(root.join("a-file")).unwrap(), "keep");
    // an earlier output is replaced as before
    let previous = root.join("previous");
    for _ in 0..2 {
        let out = dacr(&["scenario", "mode2.ron", "--quiet", "--out", previous.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_output_folder_that_cannot_be_made_is_named_as_given_not_by_its_staging_folder() {
    if !cfg!(target_os = "linux") {
        return;
    }
    // /proc takes no new entries, even from root
    let out = dacr(&["scenario", "mode2.ron", "--quiet", "--out", "/proc/nope"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with("error: /proc/nope: cannot create the output folder"), "{stderr}");
    assert!(!stderr.contains(".partial") && !stderr.contains(".nope"), "no staging name: {stderr}");
}
