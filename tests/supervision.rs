//! The machine's own supervision (`supervisor:`): the feed governor runs the plan's clock
//! at the drives' loads, the arm–arm guard holds an arm before the heads meet, and bad
//! settings are refused naming their field.

use std::path::Path;

use dacr::output::summary::Summary;
use dacr::scenario::Scenario;
use dacr::sim::model::Model;
use dacr::sim::{Outcome, Run};

fn model(file: &str, set: &[&str]) -> Model {
    let sets: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let file = Scenario::load(Path::new(file), &sets).unwrap_or_else(|e| panic!("{file}: {e}"));
    Model::build(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn run(model: &Model) -> Run {
    dacr::sim::run(model, &mut |_| {})
}

fn build_error(text: &str) -> String {
    let file = Scenario::from_ron_str(text, Path::new("bad.ron"), &[]).expect("it reads");
    Model::build(&file).map(|_| ()).expect_err("it is refused").to_string()
}

#[test]
fn bad_supervisor_settings_are_refused_naming_the_file_and_the_field() {
    let rock = "laneway: (), rock: (face: Some(5.75)), loads: true";
    for (supervisor, field) in [
        ("(governor: Some((rate_min: -0.1)))", "`governor.rate_min` = -0.1"),
        ("(governor: Some((rate_max: 0.01)))", "`governor.rate_max` = 0.01"),
        ("(governor: Some((power_set_point: 1.5)))", "`governor.power_set_point` = 1.5"),
        ("(governor: Some((effort_set_point: 0.0)))", "`governor.effort_set_point` = 0"),
        // the monitor keeps 0.2 m (clearance.arm_arm): the guard may not keep less
        ("(guard: Some((clearance: 0.15)))", "`guard.clearance` = 0.15"),
        ("(guard: Some((release: 0.25)))", "`guard.release` = 0.25"),
    ] {
        let message = build_error(&format!("({rock}, supervisor: {supervisor})"));
        assert!(message.starts_with("bad.ron: supervisor: "), "{message}");
        assert!(message.contains(field), "{field}: {message}");
    }
    // the governor reads the loads: without them it has nothing to read
    let message = build_error("(supervisor: (governor: Some(())))");
    assert!(message.starts_with("bad.ron: supervisor.governor: ") && message.contains("loads"), "{message}");
}

#[test]
fn two_arms_swinging_into_each_other_are_stopped_apart_and_the_run_ends_in_a_deadlock() {
    // both arms swing into the middle at once: without the guard the heads meet at 70.30 s
    let fixed = model("scenarios/collision_synchronous_swing.ron", &[]);
    let unguarded = run(&fixed);
    assert!(unguarded.monitor.first_collision().is_some(), "the scenario collides without the guard");

    let guarded = model("scenarios/collision_synchronous_swing.ron", &["supervisor=(guard: Some(()), clocks: PerArm)"]);
    let ran = run(&guarded);
    // the left arm is held first; the right arm closes on it too: both would wait
    let Outcome::Deadlock { t, cause, .. } = &ran.outcome else { panic!("{:?}", ran.outcome) };
    assert!(cause.contains("both arms would wait") && *t < 70.3, "{t}: {cause}");
    assert!(ran.monitor.first_collision().is_none(), "{:?}", ran.monitor.first_collision());
    let least = ran.monitor.min(dacr::sim::monitor::Between::ArmArm).expect("an arm-arm minimum").distance;
    // the guard keeps 0.3 m (its default clearance)
    assert!(least > 0.3, "least arm-arm distance {least} m");
    let report = ran.supervision.as_ref().expect("a supervised run");
    let holds: Vec<_> = report.events.iter().filter(|e| e.cause.starts_with("arm-arm")).collect();
    assert!(!holds.is_empty(), "the guard held an arm: {:?}", report.events);
    // a held arm's clock stands still: its plan time lags the run's time at the end
    let summary = Summary::of(&guarded, &ran);
    let supervision = summary.supervision.expect("a supervision summary");
    assert!(supervision.hold_count >= 1 && supervision.hold_time_s > 0.0, "{supervision:?}");
    assert!(supervision.lag_s[1].max(supervision.lag_s[2]) > 0.0, "{supervision:?}");

    // the report's time slider shows each hold as a band: the held arm, its cause, from
    // its first control step to the end of its last
    let replay = serde_json::to_value(dacr::output::report::replay(&guarded, &ran)).unwrap();
    let bands: Vec<_> = replay["episodes"].as_array().unwrap().iter().filter(|e| e["kind"] == "hold").collect();
    assert_eq!(bands.len(), holds.len(), "{bands:?}");
    for (band, hold) in bands.iter().zip(&holds) {
        let dacr::sim::supervisor::SupervisionKind::GuardHold { arm } = hold.kind else { panic!("{hold:?}") };
        assert_eq!(band["a"], ["left", "right"][arm]);
        assert_eq!(band["b"], hold.cause.as_str());
        assert_eq!(band["start"].as_f64(), Some(hold.start));
        assert!((band["end"].as_f64().unwrap() - (hold.end + guarded.control_period)).abs() < 1e-9, "{band}");
    }
}

#[test]
fn with_one_clock_for_both_arms_a_hold_cannot_end_and_the_run_stops_before_the_heads_meet() {
    let shared = model("scenarios/collision_synchronous_swing.ron", &["supervisor=(guard: Some(()))"]);
    let ran = run(&shared);
    let Outcome::Deadlock { t, cause, .. } = &ran.outcome else { panic!("{:?}", ran.outcome) };
    assert!(cause.contains("share one clock"), "{cause}");
    // it stopped before the 70.30 s at which the heads meet unguarded, with no collision
    assert!(*t < 70.3, "{t}");
    assert!(ran.monitor.first_collision().is_none());
    assert_eq!(Summary::of(&shared, &ran).status, "deadlock");
}

#[test]
fn a_supervised_run_gives_the_same_outputs_from_the_same_seed() {
    // the sump ends at 171.6 s: the last 18 s are cut under the governor
    let set = [
        "duration=190.0",
        "rock.strength_field=Some((seed: 7))",
        "supervisor=(governor: Some(()), guard: Some(()), clocks: PerArm)",
    ];
    let m = model("scenarios/hard_band.ron", &set);
    let (a, b) = (run(&m), run(&m));
    let report = a.supervision.as_ref().expect("a supervised run");
    assert!(report.samples.iter().any(|s| s.rate < 1.0), "the governor slowed the clock");
    // and the report's time slider shows where, one band an episode
    let replay = serde_json::to_value(dacr::output::report::replay(&m, &a)).unwrap();
    let governed = replay["episodes"].as_array().unwrap().iter().filter(|e| e["kind"] == "governor").count();
    assert!(governed >= 1 && governed == report.events.iter().filter(|e| !e.cause.starts_with("arm-arm")).count());
    assert_eq!(dacr::output::files::timeseries_csv(&m, &a), dacr::output::files::timeseries_csv(&m, &b));
    assert_eq!(dacr::output::files::events_csv(&m, &a), dacr::output::files::events_csv(&m, &b));
}

#[test]
fn in_a_steady_cut_the_governor_settles_at_the_feed_whose_power_is_its_set_point() {
    use dacr::robot::kinematics::Kinematics;
    use dacr::sim::cutter::{FlatFace, drum_load};
    use rapier3d::na::Vector3;

    // both drums sumped into uniform coal at 40 mm/s, beyond what their drives allow
    let model = model("tests/fixtures/scenarios/steady_sump.ron", &["duration=34.0"]);
    let result = run(&model);
    assert!(matches!(result.outcome, Outcome::Completed), "{:?}", result.outcome);
    let loads = result.loads.as_ref().expect("loads on");
    assert!(loads.events.is_empty(), "no overload: {:?}", loads.events);

    // the steady part: the drums wholly in the face (from 16 s), the sump not yet over
    // (it ends at 30 s of the plan, near 36 s governed)
    let at = |t: f64| result.samples.iter().find(|s| (s.t - t).abs() < 1e-6).expect("a sample at t");
    let (first, last) = (at(20.0), result.samples.last().expect("samples"));
    assert!(last.t > 33.0, "{}", last.t);
    let feeds =
        [0, 1].map(|arm| (Vector3::from(last.heads[arm]) - Vector3::from(first.heads[arm])) / (last.t - first.t));
    let governed = feeds.map(|v| v.norm());
    assert!(governed[0] < 0.9 * 0.04, "the governor slowed the sump: {governed:?} m/s");

    // the pick model, asked here: each drum where it stands, plunging along its feed into
    // a flat coal face (a steady plunge takes its chips from the leading half only, as a
    // flat face gives them). The governor reads a drum's peak power over a line period, so
    // the feed it should settle at is the one whose peak over the picks' pattern (a third
    // of a turn, 3 starts) is 0.9 of the drive's 160 kW.
    let rock = model.rock.as_ref().expect("a rock");
    let coal = &rock.model.strata().materials()[0];
    // the fixture's face, at 5.801 m
    let face = FlatFace { x: 5.801, strength: (coal.ucs, coal.tensile) };
    let kinematics = Kinematics::at(&model.robot, &last.q);
    let peak_power = |arm: usize, speed: f64| {
        let d = rock.drums[arm].as_ref().expect("a drum");
        let pose = kinematics.heads[arm] * d.local;
        let feed: [f64; 3] = (feeds[arm].normalize() * speed).into();
        let pattern = std::f64::consts::TAU / 3.0;
        (0..240)
            .map(|k| drum_load(&d.cutter, &pose, feed, [0.0; 3], pattern * k as f64 / 240.0, &face))
            .fold(0.0f64, |most, load| most.max(load.demanded_power))
    };
    let set_point = 0.9 * 160e3;
    let expected = [0, 1].map(|arm| {
        // bisection: the power grows with the feed
        let (mut lo, mut hi) = (1e-4, 0.2);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if peak_power(arm, mid) > set_point { hi = mid } else { lo = mid }
        }
        0.5 * (lo + hi)
    });
    // the rail carries both drums: the one that reaches its set-point first sets the feed
    let binding = if expected[0] < expected[1] { 0 } else { 1 };
    let ratio = governed[binding] / expected[binding];
    assert!(
        (ratio - 1.0).abs() < 0.03,
        "the governed feed {:.2} mm/s against {:.2} mm/s, where the pick model's peak power is 144 kW (left {:.2}, right {:.2} mm/s)",
        governed[binding] * 1e3,
        expected[binding] * 1e3,
        expected[0] * 1e3,
        expected[1] * 1e3
    );
}

#[test]
fn the_hard_band_governed_cuts_its_whole_cycle_with_no_overload_and_no_collision() {
    // at its fixed timing the cycle overloads its drives (and under the joint-space law
    // its heads meet: tests/cutting_loads.rs)
    let fixed = model("scenarios/hard_band.ron", &["duration=None"]);
    let at_fixed_timing = run(&fixed);
    assert!(!at_fixed_timing.loads.as_ref().expect("loads").events.is_empty(), "the fixed timing overloads");

    let governed = model(
        "scenarios/hard_band.ron",
        &["duration=None", "supervisor=(governor: Some(()), guard: Some(()), clocks: PerArm)"],
    );
    let ran = run(&governed);
    assert!(matches!(ran.outcome, Outcome::Completed), "{:?}", ran.outcome);
    assert!(ran.monitor.first_collision().is_none(), "{:?}", ran.monitor.first_collision());
    let overloads = &ran.loads.as_ref().expect("loads").events;
    assert!(overloads.is_empty(), "{} overloads, the first {:?}", overloads.len(), overloads.first());
    // the whole plan was cut: every clock reached its end, and slower than planned
    let summary = Summary::of(&governed, &ran);
    let supervision = summary.supervision.expect("a supervision summary");
    let cycle = supervision.cycle_time_s.expect("every clock reached the plan's end");
    assert!(cycle > supervision.plan_duration_s, "{cycle} s against the plan's {} s", supervision.plan_duration_s);
    let cutting = summary.cutting.expect("a rock");
    assert_eq!(cutting.rates_within_limits, Some(true));
    let fixed_cut = Summary::of(&fixed, &at_fixed_timing).cutting.expect("a rock");
    // the same face: the governed cycle removes what the fixed one does, to 5 %
    assert!(
        (cutting.removed_volume_m3 / fixed_cut.removed_volume_m3 - 1.0).abs() < 0.05,
        "{} m3 governed, {} m3 fixed",
        cutting.removed_volume_m3,
        fixed_cut.removed_volume_m3
    );
}

#[test]
fn with_the_supervisor_off_every_output_is_what_the_build_before_the_look_ahead_wrote() {
    // tests/fixtures/outputs/hard_band_180s: the rock, the loads, the sump and the band's
    // first cut, as `dacr scenario hard_band.ron --set duration=180.0` wrote them before
    // this stage's governor changed (its README says which build)
    use sha2::{Digest, Sha256};
    let m = model("scenarios/hard_band.ron", &["duration=180.0"]);
    let ran = run(&m);
    assert!(ran.supervision.is_none());
    let stored = |name: &str| std::fs::read_to_string(format!("tests/fixtures/outputs/hard_band_180s/{name}")).unwrap();
    assert!(dacr::output::files::events_csv(&m, &ran) == stored("events.csv"), "events.csv differs");
    let summary = Summary::of(&m, &ran).with_overrides(&["duration=180.0".to_string()]);
    let mut summary = serde_json::to_string_pretty(&summary).unwrap();
    summary.push('\n');
    assert!(summary == stored("summary.json"), "summary.json differs");
    let timeseries = dacr::output::files::timeseries_csv(&m, &ran);
    let digest: String = Sha256::digest(timeseries.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(format!("{digest}  timeseries.csv\n"), stored("timeseries.csv.sha256"));
}
