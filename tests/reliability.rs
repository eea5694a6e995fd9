//! What engineers trust with safety decisions must not crash, return nonsense or lose
//! results: failing runs keep their data, singular poses pass without NaN, outputs are
//! never torn, a bad output folder is refused before any work, results repeat to the bit.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{dacr, repo_path, run_and_summarise, scenario_model, scratch};

fn fixture(name: &str) -> String {
    repo_path(&format!("tests/fixtures/scenarios/{name}")).display().to_string()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn a_run_that_fails_keeps_what_it_had_marked_failed_with_the_step_and_cause() {
    let out = scratch("failed");
    let result = dacr(&["scenario", &fixture("heavy_booms.ron"), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(result.status.code(), Some(1), "{}", String::from_utf8_lossy(&result.stdout));
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("FAILED at control step"), "{stdout}");
    let s = summary(&out);
    assert_eq!(s["status"], "failed");
    let step = s["failure"]["step"].as_u64().unwrap() as usize;
    assert!(step > 0 && step < 460, "failed at step {step}");
    assert!(s["failure"]["cause"].as_str().unwrap().contains("past its range"), "{}", s["failure"]);
    // the samples up to the failure are kept
    let rows = std::fs::read_to_string(out.join("timeseries.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows, step + 1);
    assert!(out.join("events.csv").exists() && out.join("fig13_joints.svg").exists());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_path_through_a_singular_pose_completes_without_nan_and_records_the_smallest_singular_value() {
    let model = scenario_model("../tests/fixtures/scenarios/boom_straight_up.ron", &[]);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, dacr::sim::Outcome::Completed);
    for s in &run.samples {
        let values = s.q.iter().chain(&s.q_dot_command).chain(&s.error).chain([&s.min_singular_value]);
        assert!(values.into_iter().all(|v| v.is_finite()), "non-finite value at step {}", s.step);
    }
    // the boom points straight up at step 40, where J_R comes closest to losing rank
    let (lowest, step) =
        run.samples.iter().map(|s| (s.min_singular_value, s.step)).min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    assert!((39..=41).contains(&step), "lowest singular value {lowest} at step {step}");
    assert_eq!(summary.min_singular_value, lowest);
    let csv = dacr::output::files::timeseries_csv(&model, &run);
    assert!(csv.lines().next().unwrap().split(',').any(|c| c == "min_singular_value"));
    // and the S path runs through exactly rank-deficient poses (both arms ahead) likewise
    let (mode2, s2) = run_and_summarise(&scenario_model("mode2.ron", &[]));
    assert!(s2.min_singular_value < 1e-9, "{}", s2.min_singular_value);
    assert!(mode2.samples.iter().all(|s| s.q_dot_command.iter().all(|v| v.is_finite())));
}

#[test]
fn an_unwritable_output_folder_is_an_error_before_the_simulation_starts() {
    let root = scratch("unwritable");
    std::fs::create_dir_all(&root).unwrap();
    let blocker = root.join("a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let start = Instant::now();
    let result = dacr(&["scenario", "mode2.ron", "--out", blocker.join("out").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("a-file"), "{stderr}");
    assert!(result.stdout.is_empty(), "something ran: {}", String::from_utf8_lossy(&result.stdout));
    assert!(start.elapsed() < Duration::from_secs(20));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_full_disk_is_an_error_before_the_simulation_starts() {
    // a 64 KiB file system: mounting it needs root, which CI has
    let mount = scratch("tiny-fs");
    std::fs::create_dir_all(&mount).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", mount.to_str().unwrap()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(mounted, "mounting a small tmpfs failed (this test needs root)");
    let result = dacr(&["scenario", "mode2.ron", "--out", mount.join("out").to_str().unwrap()]);
    let _ = Command::new("umount").arg(&mount).status();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("does not fit"), "{stderr}");
    assert!(result.stdout.is_empty());
    let _ = std::fs::remove_dir_all(&mount);
}

#[test]
fn a_run_killed_at_any_moment_leaves_the_previous_complete_output_or_none() {
    let out = scratch("killed");
    let args = ["scenario", "mode2.ron", "--out", out.to_str().unwrap(), "--quiet"];
    assert!(dacr(&args).status.success());
    let complete: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap() != "timing.json")
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    // kill later runs into the same folder at spread-out moments
    for delay_ms in [5u64, 30, 60, 90, 120, 150, 200] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_dacr"))
            .args(args)
            .current_dir(repo_path(""))
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        child.wait().unwrap();
        if !out.exists() {
            continue; // between the two renames: none, which is allowed
        }
        for (name, bytes) in &complete {
            let now =
                std::fs::read(out.join(name)).unwrap_or_else(|_| panic!("killed at {delay_ms} ms: {name} is gone"));
            assert_eq!(&now, bytes, "killed at {delay_ms} ms: {name} differs from a complete run");
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_same_scenario_gives_the_same_bytes_run_twice_in_parallel_and_inside_a_sweep() {
    let files = ["summary.json", "timeseries.csv", "events.csv"];
    let (a, b) = (scratch("twice-a"), scratch("twice-b"));
    // two runs at once, on two threads of the machine
    let spawn = |dir: &Path| {
        Command::new(env!("CARGO_BIN_EXE_dacr"))
            .args(["scenario", "collision_synchronous_swing.ron", "--out", dir.to_str().unwrap(), "--quiet"])
            .current_dir(repo_path(""))
            .stdout(Stdio::null())
            .spawn()
            .unwrap()
    };
    let (mut ca, mut cb) = (spawn(&a), spawn(&b));
    assert!(ca.wait().unwrap().success() && cb.wait().unwrap().success());
    for f in files {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between two runs"
        );
    }
    // two runs in the threads of one process
    let model = scenario_model("collision_synchronous_swing.ron", &[]);
    let (x, y) = std::thread::scope(|s| {
        let x = s.spawn(|| dacr::output::files::timeseries_csv(&model, &dacr::sim::run(&model, &mut |_| {})));
        let y = s.spawn(|| dacr::output::files::timeseries_csv(&model, &dacr::sim::run(&model, &mut |_| {})));
        (x.join().unwrap(), y.join().unwrap())
    });
    assert_eq!(x, y);
    assert_eq!(x.as_bytes(), std::fs::read(a.join("timeseries.csv")).unwrap().as_slice());
    // the same run inside a sweep (its only run, with both jobs busy) gives the same files
    let sweep_dir = scratch("in-sweep");
    let sweep_file = sweep_dir.with_extension("ron");
    std::fs::write(
        &sweep_file,
        format!(
            "Sweep(base: {:?}, vary: [Grid(path: \"start_offsets.right\", values: [0.0, 4.0])])",
            repo_path("scenarios/collision_synchronous_swing.ron").display().to_string()
        ),
    )
    .unwrap();
    assert!(
        dacr(&["sweep", sweep_file.to_str().unwrap(), "--out", sweep_dir.to_str().unwrap(), "--jobs", "2"])
            .status
            .success()
    );
    // run 0000 is the file with start_offsets.right = 0.0, as its summary's overrides say
    let c = scratch("twice-c");
    let set = ["scenario", "collision_synchronous_swing.ron", "--set", "start_offsets.right=0.0", "--quiet", "--out"];
    assert!(dacr(&[&set[..], &[c.to_str().unwrap()]].concat()).status.success());
    for f in files {
        let inside = std::fs::read(sweep_dir.join("runs/0000").join(f)).unwrap();
        assert_eq!(inside, std::fs::read(c.join(f)).unwrap(), "{f} differs inside a sweep");
        if f != "summary.json" {
            assert_eq!(inside, std::fs::read(a.join(f)).unwrap(), "{f} differs from the file's run");
        }
    }
    for d in [a, b, c, sweep_dir] {
        let _ = std::fs::remove_dir_all(d);
    }
    let _ = std::fs::remove_file(sweep_file);
}

#[test]
fn a_run_stopped_by_its_caller_keeps_the_steps_before_and_says_it_was_stopped() {
    let model = scenario_model("mode2.ron", &[]);
    let stopped = dacr::sim::run::run_while(&model, &mut |k| k < 7);
    assert_eq!(stopped.samples.len(), 7, "the seven control steps before the stop are kept");
    match &stopped.outcome {
        dacr::sim::run::Outcome::Failed { step, cause, .. } => {
            assert_eq!(*step, 7);
            assert_eq!(cause, dacr::sim::run::STOPPED);
        }
        other => panic!("a stopped run is not {other:?}"),
    }
    // up to the stop it is the run that goes on; it is told of every control step, the
    // last too, and told stop at the last it still completes
    let mut told = Vec::new();
    let whole = dacr::sim::run(&model, &mut |k| told.push(k));
    assert_eq!(&whole.samples[..7], &stopped.samples[..]);
    assert_eq!(told, (1..=model.control_steps).collect::<Vec<_>>());
    let last = dacr::sim::run::run_while(&model, &mut |k| k < model.control_steps);
    assert!(matches!(last.outcome, dacr::sim::run::Outcome::Completed), "{:?}", last.outcome);
}
