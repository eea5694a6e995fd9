//! Times in the files a run writes are the step's decimals: the control step k of a
//! 0.1 s period is at 45.8 s, not 45.800000000000004, and an episode starts on a physics step.

mod common;

/// Whether a time written in a file is a whole number of steps of `decimals` decimals,
/// written with no more digits than that.
fn on_grid(text: &str, decimals: usize) -> bool {
    let digits = text.split_once('.').map_or(0, |(_, fraction)| fraction.len());
    let value: f64 = text.parse().unwrap();
    let scaled = value * 10f64.powi(decimals as i32);
    digits <= decimals && (scaled - scaled.round()).abs() < 1e-6
}

#[test]
fn timeseries_events_and_summary_times_are_written_on_their_steps() {
    // collides: events and a first collision to write (physics step 0.01 s, control period 0.1 s)
    let model = common::scenario_model("collision_synchronous_swing.ron", &[]);
    let (run, summary) = common::run_and_summarise(&model);
    assert!(summary.collision_count > 0, "the scenario collides");

    let timeseries = dacr::output::files::timeseries_csv(&model, &run);
    for (k, line) in timeseries.lines().skip(1).enumerate() {
        let t = line.split(',').nth(1).unwrap();
        // k / 10 as a decimal: 0, 0.1, ..., 45.8
        let expected = if k % 10 == 0 { format!("{}", k / 10) } else { format!("{}.{}", k / 10, k % 10) };
        assert_eq!(t, expected, "timeseries.csv, control step {k}");
    }

    let events = dacr::output::files::events_csv(&model, &run);
    assert!(events.lines().count() > 1, "events to check");
    for line in events.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        for (column, text) in [("start_s", cells[0]), ("end_s", cells[1]), ("at_s", cells[7])] {
            assert!(on_grid(text, 2), "events.csv {column} = {text} is not on a 0.01 s step: {line}");
        }
    }

    let json = serde_json::to_value(&summary).unwrap();
    for key in ["sim_time_s", "min_arm_arm_time_s"] {
        let text = json[key].to_string();
        assert!(on_grid(&text, 2), "summary.json {key} = {text}");
    }
    let first = json["first_collision"]["time_s"].to_string();
    assert!(on_grid(&first, 2), "summary.json first_collision.time_s = {first}");
}
