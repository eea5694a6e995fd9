//! The rock in whole runs: a boom driven into uncut rock, drums set into the rock where they
//! start, one seed one rock, the planned 5.2 x 4 m cycle's section, and `--fail-on underbreak`.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{dacr, repo_path, run_and_summarise, scenario_model, scratch};
use dacr::sim::monitor::{Between, EventKind};

/// The tube behind the drum starts 0.5 m behind the head centre on the boom axis
/// (urdf/dacr.urdf: a 1.1 m box centred 1.05 m behind it), 0.3 m square.
const TUBE_FRONT_BEHIND_HEAD: f64 = 0.5;

#[test]
fn a_boom_driven_into_uncut_rock_is_a_collision_at_the_predicted_time() {
    // both booms straight ahead and out (head centres at x = s + 1 + 4.88), on drums of
    // radius 0.1 m: advancing along its axis a drum bores a 0.2 m hole, which the 0.3 m tube
    // behind it cannot follow into. The rail advances at V; the rock's face is at 5.6 m.
    let (speed, face) = (0.1, 5.6);
    let urdf = repo_path("tests/fixtures/urdf/thin_drums.urdf");
    let point = format!("[{:?},0,4.88,{:?},0,4.88]", -FRAC_PI_2, FRAC_PI_2);
    let model = scenario_model(
        "mode2.ron",
        &[
            &format!("robot.urdf={:?}", urdf.display().to_string()),
            &format!("rail_speed={speed}"),
            &format!("trajectory=JointPoints(points: [{point},{point}], segment_steps: [30])"),
            "initial.joints=None",
            "duration=3.0",
            &format!("laneway.face={face}"),
            "rock=()",
            "cutter.picks.tip_radius=0.1",
        ],
    );
    let (run, summary) = run_and_summarise(&model);

    // the tube's front meets the face when the rail has advanced face − (1 + 4.88 − 0.5)
    let advance = face - (1.0 + 4.88 - TUBE_FRONT_BEHIND_HEAD);
    let predicted = advance / speed;
    // the rail's position servo lags its reference V·t by at most this much, s
    let lag = run.samples.iter().map(|s| (speed * s.t - s.q[0]).abs()).fold(0.0, f64::max) / speed;
    let step = model.control_period / model.substeps as f64;
    let collisions: Vec<_> = run.monitor.events.iter().filter(|e| e.kind == EventKind::Collision).collect();
    for side in ["left_cutter", "right_cutter"] {
        let hit = collisions
            .iter()
            .find(|e| e.link == side && e.between == Between::ArmWall)
            .unwrap_or_else(|| panic!("{side}'s tube meets the rock: {collisions:?}"));
        assert!(
            (hit.start - predicted).abs() <= lag + step + 1e-9,
            "{side} at {} s, predicted {predicted} s (rail lag {lag} s, step {step} s)",
            hit.start
        );
    }
    assert!(
        collisions.iter().all(|e| e.start >= predicted - lag - step),
        "nothing meets the rock before: {collisions:?}"
    );
    // the drums cut all along: they bored a hole as deep as the rail advanced and more
    let cut = summary.cutting.expect("a rock");
    assert!(cut.removed_per_head_m3.iter().all(|&v| v > 0.0), "{cut:?}");
}

/// The files of a run that do not hold its wall-clock time.
#[test]
fn rock_the_drums_are_set_into_where_they_start_is_counted_apart_from_what_they_cut() {
    // both booms straight ahead and level, 4.5 m: each drum's axis along x, its centre at
    // x = 1 + 4.5 = 5.5 m, on the face plane, held still with the rail: each drum's front
    // half, π r² L/2 = π · 0.25 · 0.5 m³, lies in the rock, cleared without a step
    let point = format!("[{:?},0,4.5,{:?},0,4.5]", -FRAC_PI_2, FRAC_PI_2);
    let model = scenario_model(
        "mode2.ron",
        &[
            "rail_speed=0.0",
            &format!("trajectory=JointPoints(points: [{point},{point}], segment_steps: [10])"),
            "initial.joints=None",
            "duration=1.0",
            "laneway.face=5.5",
            "rock=()",
            "loads=true",
        ],
    );
    let (_, summary) = run_and_summarise(&model);
    let cut = summary.cutting.expect("a rock");
    let halves = 2.0 * std::f64::consts::PI * 0.25 * 0.5;
    assert!((cut.set_in_rock_m3 / halves - 1.0).abs() < 0.02, "{} m³ set in, {halves} m³ by hand", cut.set_in_rock_m3);
    // held still (by servos under load: within a few cubic centimetres) they cut nothing more:
    // the heads' removal and the first cycle's rate leave it out, the face's removal holds both
    assert!(cut.removed_per_head_m3.iter().all(|&v| v < 1e-4), "{:?}", cut.removed_per_head_m3);
    assert!(cut.first_cycle_rate_m3_per_h < 0.1, "{}", cut.first_cycle_rate_m3_per_h);
    let heads: f64 = cut.removed_per_head_m3.iter().sum();
    assert!((cut.removed_volume_m3 - cut.set_in_rock_m3 - heads).abs() < 1e-6, "{cut:?}");
    // the rail does not advance: no sustained rate
    assert_eq!((cut.advance_m, cut.excavation_rate_m3_per_h), (0.0, None));
}

fn outputs_of(out: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name != "timing.json" && name != "report.html"
        })
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn one_seed_gives_one_rock_byte_for_byte_and_another_seed_another() {
    let rock = |seed: u64| {
        format!(
            "rock=(face: Some(5.08), strength_field: Some((seed: {seed})), section: Some((center_y: 0.0, width: 5.2, floor: -0.5, wall_height: 4.0)))"
        )
    };
    // with the cutting loads on, so that the strength field reaches the outputs
    let run = |seed: u64, name: &str| {
        let out = scratch(name);
        let output = dacr(&[
            "scenario",
            common::PLAN_NO_LOADS,
            "--quiet",
            "--no-report",
            "--set",
            &rock(seed),
            "--set",
            "loads=true",
            "--set",
            "duration=8.0",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        outputs_of(&out)
    };
    let (first, again, other) = (run(7, "rock_seed_7_a"), run(7, "rock_seed_7_b"), run(8, "rock_seed_8"));
    let names = |files: &[(String, Vec<u8>)]| files.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert!(first.len() >= 5, "{:?}", names(&first));
    assert_eq!(names(&first), names(&again));
    for ((name, a), (_, b)) in first.iter().zip(&again) {
        assert!(a == b, "{name} differs between two runs of one seed");
    }
    // the loads follow the rock's strength: another seed, other forces in the time series
    let series = |files: &[(String, Vec<u8>)]| files.iter().find(|f| f.0 == "timeseries.csv").unwrap().1.clone();
    assert!(series(&first) != series(&other), "seeds 7 and 8 give the same time series");

    // another seed: another strength everywhere the field is drawn
    let model = |seed: u64| scenario_model(&format!("../{}", common::PLAN_NO_LOADS), &[&rock(seed)]);
    let (a, b, c) = (model(7), model(7), model(8));
    let field = |m: &dacr::sim::model::Model, p: [f64; 3]| {
        m.rock.as_ref().unwrap().model.field().expect("a strength field").multiplier(p)
    };
    let points: Vec<[f64; 3]> =
        (0..20).map(|k| [5.2 + 0.1 * k as f64, -2.0 + 0.2 * k as f64, 0.15 * k as f64]).collect();
    assert!(points.iter().all(|&p| field(&a, p) == field(&b, p)));
    let differing = points.iter().filter(|&&p| (field(&a, p) - field(&c, p)).abs() > 1e-6).count();
    assert!(differing >= 18, "seeds 7 and 8 differ at {differing} of 20 points");
}

#[test]
fn the_planned_5p2x4_cycle_leaves_no_underbreak_beyond_its_scallop_height() {
    let model = scenario_model(&format!("../{}", common::PLAN_NO_LOADS), &[]);
    let (_, summary) = run_and_summarise(&model);
    assert_eq!(summary.collision_count, 0);
    let cut = summary.cutting.expect("the plan writes its rock");
    assert!(cut.underbreak_max_m.unwrap() <= cut.scallop_height_m.unwrap(), "{cut:?}");
    // and none beyond what a round head of r = 0.5 m leaves in a corner, r (1 − 1/√2),
    // its passes 0.6 m apart leaving less (0.5 − √(0.25 − 0.09) = 0.1), plus one 0.02 m cell
    let corner = 0.5 * (1.0 - 0.5f64.sqrt()) + 0.02;
    assert!(cut.underbreak_max_m.unwrap() <= corner, "{} m", cut.underbreak_max_m.unwrap());
    // the section is cut: less than 1 % of the design area left
    assert!(cut.underbreak_area_m2.unwrap() < 0.01 * 5.2 * 4.0, "{} m2", cut.underbreak_area_m2.unwrap());
}

#[test]
fn fail_on_underbreak_fails_a_run_leaving_rock_in_the_section_beyond_the_tolerance() {
    let out = scratch("fail_on_underbreak");
    let run = |extra: &[&str]| {
        let mut args =
            vec!["scenario", common::PLAN_NO_LOADS, "--quiet", "--no-report", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        dacr(&args)
    };
    // the plan states what its passes may leave: in a square corner a round head of
    // r = 0.5 m leaves r (1 − 1/√2), plus a 2 cm cell, to the next millimetre
    let stated = (0.5 * (1.0 - std::f64::consts::FRAC_1_SQRT_2) + 0.02) * 1e3;
    let plan = std::fs::read_to_string(repo_path(common::PLAN_NO_LOADS)).unwrap();
    assert!(plan.contains(&format!("underbreak_tolerance: Some({:?}),", stated.ceil() / 1e3)), "0.167 m stated");
    // so the plan passes its own check: the corners' 0.100 m is within it
    let own = run(&["--fail-on", "collision,underbreak"]);
    assert_eq!(own.status.code(), Some(0), "{}", String::from_utf8_lossy(&own.stderr));
    // a tolerance typed overrides it: none at all fails the corners
    let strict = run(&["--fail-on", "collision,underbreak", "--underbreak-tolerance", "0"]);
    assert_eq!(strict.status.code(), Some(3), "{}", String::from_utf8_lossy(&strict.stderr));
    assert!(
        String::from_utf8_lossy(&strict.stderr).contains("underbreak"),
        "{}",
        String::from_utf8_lossy(&strict.stderr)
    );
    let tolerant = run(&["--fail-on", "underbreak", "--fail-on", "collision", "--underbreak-tolerance", "0.17"]);
    assert_eq!(tolerant.status.code(), Some(0), "{}", String::from_utf8_lossy(&tolerant.stderr));
    let alone = run(&["--underbreak-tolerance", "0.17"]);
    assert_eq!(alone.status.code(), Some(2), "a tolerance without its check is refused");
    assert!(String::from_utf8_lossy(&alone.stderr).contains("--fail-on underbreak"));
    let bad = run(&["--fail-on", "underbreak", "--underbreak-tolerance", "-1"]);
    assert_eq!(bad.status.code(), Some(2), "a refused input");
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--underbreak-tolerance -1"));
}

#[test]
fn the_shipped_arched_plan_cuts_its_section_without_touching_its_laneway() {
    // at the 2.5 ms physics step the plan's check ran at (converged; 10 ms reads |e_p| low)
    let model = scenario_model("plan_5x3p5_arch2p5.ron", &["physics_step=0.0025"]);
    let (_, summary) = run_and_summarise(&model);
    assert_eq!(summary.collision_count, 0, "{:?}", summary.first_collision);
    assert!(summary.convergence_step.is_some_and(|k| k <= 100));
    assert!(summary.max_relative_error_after_step_100_m.is_some_and(|e| e <= 0.02));
    let cut = summary.cutting.expect("the plan writes its rock");
    // 4 passes an arm 0.833 m apart leave a cusp of 0.5 − √(0.25 − 0.4167²) = 0.224 m at
    // most; the corners r (1 − 1/√2) = 0.146 m: the passes' cusp bounds it, plus a cell
    let spacing: f64 = (3.5 - 1.0) / 3.0;
    let cusp = 0.5 - (0.25 - 0.25 * spacing * spacing).sqrt();
    assert!(cut.underbreak_max_m.unwrap() <= cusp + 0.02, "{} m beyond {cusp} m", cut.underbreak_max_m.unwrap());
    assert!(cut.underbreak_max_m.unwrap() <= cut.scallop_height_m.unwrap());
    assert!(cut.underbreak_area_m2.unwrap() < 0.01 * cut.design_area_m2, "{cut:?}");
}

#[test]
fn a_face_the_drums_never_reach_has_no_forming_quality() {
    // mode2.ron: its face 7.5 m out, beyond the heads' reach
    let (_, summary) = run_and_summarise(&scenario_model("mode2.ron", &[]));
    let cut = summary.cutting.as_ref().expect("mode2.ron has a rock");
    assert_eq!((cut.removed_volume_m3, cut.cut_area_m2), (0.0, 0.0), "nothing cut");
    let quality = [
        cut.underbreak_area_m2,
        cut.underbreak_max_m,
        cut.overbreak_area_m2,
        cut.overbreak_max_m,
        cut.scallop_height_m,
        cut.face_relief_m,
    ];
    assert_eq!(quality, [None; 6], "not the whole section as underbreak");
    assert_eq!((cut.underbreak_at_m, cut.overbreak_at_m), (None, None));
    // summary.json writes them null, and the report judges no underbreak
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["cutting"]["underbreak_max_m"], serde_json::Value::Null);
    let checks = dacr::output::report::checks(&summary);
    assert!(checks.iter().all(|v| v.name != "underbreak"), "{:?}", checks.iter().map(|v| v.name).collect::<Vec<_>>());
}
