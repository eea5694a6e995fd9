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
    assert_eq!(dacr::output::files::timeseries_csv(&m, &a), dacr::output::files::timeseries_csv(&m, &b));
    assert_eq!(dacr::output::files::events_csv(&m, &a), dacr::output::files::events_csv(&m, &b));
}
