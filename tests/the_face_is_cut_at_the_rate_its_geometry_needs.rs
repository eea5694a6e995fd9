//! The face cut when a drum has moved a tenth of a cell (`rock.cut_spacing`, the default)
//! and the monitor's checks when a shape has moved 0.5 mm (`clearance.check_spacing`) give
//! the run that both at every physics step give (both 0), on every
//! shipped scenario with a rock and the plan fixtures: the same removed volume to 0.1 %,
//! the same forming quality to a cell, the same drive energy (both heads) to 1 %, and
//! every collision and overload at the same time to a control period.
//!
//! A run whose own figures move by more than that under a change of one part in a million
//! of its drive power (`hard_band.ron` and `mode2_cutting.ron`: their overloaded drives
//! make them chaotic) is held instead to twice that change: a spaced cut may move it no
//! further than its own sensitivity does.

mod common;

use common::{repo_path, run_and_summarise};
use dacr::output::summary::Summary;
use dacr::sim::model::Model;
use dacr::sim::monitor::EventKind;

fn model(path: &str, overrides: &[&str]) -> Model {
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let file = dacr::scenario::Scenario::load(&repo_path(path), &sets).unwrap_or_else(|e| panic!("{path} loads: {e}"));
    Model::build(&file).unwrap_or_else(|e| panic!("{path} builds: {e}"))
}

/// (kind, start time s) of every collision episode and every overload of a run.
fn events(run: &dacr::sim::Run) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = run
        .monitor
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Collision))
        .map(|e| (format!("collision {} / {}", e.link, e.other), e.start))
        .collect();
    if let Some(loads) = &run.loads {
        out.extend(loads.events.iter().map(|e| (format!("overload {:?}", e.what), e.start)));
    }
    out
}

/// Every event of `a` has one of the same kind in `b` within `period` s.
fn matched(a: &[(String, f64)], b: &[(String, f64)], period: f64) -> Vec<String> {
    a.iter()
        .filter(|(kind, t)| !b.iter().any(|(k, u)| k == kind && (t - u).abs() <= period + 1e-9))
        .map(|(kind, t)| format!("{kind} at {t} s"))
        .collect()
}

fn same_run(path: &str, overrides: &[&str]) {
    let deferred = model(path, overrides);
    let with = |extra: &[&str]| -> Model {
        let sets: Vec<&str> = overrides.iter().copied().chain(extra.iter().copied()).collect();
        model(path, &sets)
    };
    let per_step = with(&["rock.cut_spacing=0.0", "clearance.check_spacing=0.0"]);
    assert!(deferred.rock.as_ref().is_some_and(|r| r.cut_spacing > 0.0), "{path}: the default spaces its cuts");
    assert_eq!(per_step.rock.as_ref().map(|r| r.cut_spacing), Some(0.0));
    let (run_a, a) = run_and_summarise(&per_step);
    let (run_b, b) = run_and_summarise(&deferred);
    let cell = per_step.rock.as_ref().unwrap().model.grid().cell;
    let period = per_step.control_period;

    // the run's own sensitivity: the per-step run with its drive power a millionth higher
    let power = per_step.rock.as_ref().unwrap().drums[0].as_ref().unwrap().cutter.power() / 1e3;
    let nudged = with(&[
        "rock.cut_spacing=0.0",
        "clearance.check_spacing=0.0",
        &format!("cutter.power={}", power * (1.0 + 1e-6)),
    ]);
    let (_, p) = run_and_summarise(&nudged);
    let volume = |s: &Summary| s.cutting.as_ref().unwrap().removed_volume_m3;
    let energy = |s: &Summary| s.loads.as_ref().map_or(0.0, |l| l.heads.iter().map(|h| h.drive_energy_j).sum());
    let sensitive = (volume(&p) - volume(&a)).abs() > 1e-3 * volume(&a);

    let (va, vb) = (volume(&a), volume(&b));
    let volume_tolerance = (1e-3 * va).max(if sensitive { 2.0 * (volume(&p) - va).abs() } else { 0.0 });
    assert!((va - vb).abs() <= volume_tolerance.max(1e-9), "{path}: removed {va} m³ at every step, {vb} m³ spaced");
    let (ea, eb) = (energy(&a), energy(&b));
    let energy_tolerance = (0.01 * ea).max(if sensitive { 2.0 * (energy(&p) - ea).abs() } else { 0.0 });
    assert!((ea - eb).abs() <= energy_tolerance.max(1.0), "{path}: drive energy {ea} J at every step, {eb} J spaced");
    assert_eq!(a.collision_count > 0, b.collision_count > 0, "{path}: collides");
    if sensitive {
        // only the overloaded runs are known to be so: the hard band, the paper's cycle
        // into coal (its heads stall against the face and leave their path)
        let overloaded = a.loads.as_ref().is_some_and(|l| l.overload_count > 0);
        assert!(overloaded, "{path}: a run moved {} m³ by a millionth of its power", volume(&p) - va);
        return;
    }
    forming(path, &a, &b, cell);

    // the cuts it saved, and every collision and overload at its time
    let (ca, cb) = (run_a.cutting.as_ref().unwrap(), run_b.cutting.as_ref().unwrap());
    if va > 0.01 {
        assert!(cb.cuts < ca.cuts, "{path}: {} cuts spaced against {} at every step", cb.cuts, ca.cuts);
    }
    let (ea, eb) = (events(&run_a), events(&run_b));
    let lost = matched(&ea, &eb, period);
    let found = matched(&eb, &ea, period);
    assert!(
        lost.is_empty() && found.is_empty(),
        "{path}: events only cut at every step {lost:?}, only spaced {found:?}"
    );
    assert_eq!(a.collision_count, b.collision_count, "{path}: collisions");
    match (&a.first_collision, &b.first_collision) {
        (Some(x), Some(y)) => assert!((x.time_s - y.time_s).abs() <= period + 1e-9, "{path}: first collision"),
        (None, None) => {}
        (x, y) => panic!("{path}: first collision {x:?} against {y:?}"),
    }
}

/// The thickest underbreak and overbreak and the ridges to a cell; their areas to a band one
/// cell wide around the section.
fn forming(path: &str, a: &Summary, b: &Summary, cell: f64) {
    let (ca, cb) = (a.cutting.as_ref().unwrap(), b.cutting.as_ref().unwrap());
    let band = cell * 4.0 * ca.design_area_m2.sqrt();
    for (name, x, y, tolerance) in [
        ("underbreak_max_m", ca.underbreak_max_m, cb.underbreak_max_m, cell),
        ("overbreak_max_m", ca.overbreak_max_m, cb.overbreak_max_m, cell),
        ("scallop_height_m", ca.scallop_height_m, cb.scallop_height_m, cell),
        ("underbreak_area_m2", ca.underbreak_area_m2, cb.underbreak_area_m2, band),
        ("overbreak_area_m2", ca.overbreak_area_m2, cb.overbreak_area_m2, band),
    ] {
        match (x, y) {
            (Some(x), Some(y)) => {
                assert!((x - y).abs() <= tolerance, "{path}: {name} {x} against {y} (to {tolerance})")
            }
            (None, None) => {}
            _ => panic!("{path}: {name} {x:?} against {y:?}"),
        }
    }
}

#[test]
fn the_papers_cycle_into_coal_moves_no_further_than_its_own_sensitivity() {
    same_run("scenarios/mode2_cutting.ron", &["rock=Some(())"]);
}

#[test]
fn the_papers_virtual_link_collides_at_the_same_time() {
    same_run("scenarios/collision_paper_virtual_link.ron", &[]);
}

#[test]
fn the_synchronous_swing_collides_at_the_same_time() {
    same_run("scenarios/collision_synchronous_swing.ron", &[]);
}

#[test]
fn the_narrow_laneway_collides_at_the_same_time() {
    same_run("scenarios/collision_narrow_laneway.ron", &[]);
}

#[test]
fn the_hard_band_moves_no_further_than_its_own_sensitivity() {
    same_run("scenarios/hard_band.ron", &[]);
}

#[test]
fn the_shipped_plan_over_its_first_600_s() {
    same_run("scenarios/plan_5p2x4.ron", &["duration=600.0"]);
}

#[test]
fn the_arched_plans_at_their_fastest_timing() {
    same_run("scenarios/plan_5x3p5_arch2p5.ron", &[]);
    same_run("scenarios/plan_5p2x4_arch1p5.ron", &[]);
    same_run("tests/fixtures/plans/plan_5p2x4_no_loads.ron", &[]);
}

#[test]
fn the_arched_plans_timed_for_their_loads() {
    same_run("tests/fixtures/plans/plan_5x3p5_arch2p5_loads.ron", &["duration=600.0"]);
    same_run("tests/fixtures/plans/plan_5p2x4_arch1p5_loads.ron", &["duration=600.0"]);
}

#[test]
fn a_run_gives_the_same_outputs_byte_for_byte_each_time() {
    let model = model("scenarios/hard_band.ron", &["duration=60.0"]);
    let (run_a, a) = run_and_summarise(&model);
    let (run_b, b) = run_and_summarise(&model);
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap(), "summary.json");
    assert_eq!(
        dacr::output::files::timeseries_csv(&model, &run_a),
        dacr::output::files::timeseries_csv(&model, &run_b),
        "timeseries.csv"
    );
    assert_eq!(dacr::output::files::events_csv(&model, &run_a), dacr::output::files::events_csv(&model, &run_b));
}

#[test]
fn a_spacing_beyond_a_cell_is_refused_with_its_range() {
    let sets = vec!["rock.cut_spacing=1.5".to_string()];
    let e = dacr::scenario::Scenario::load(&repo_path("scenarios/hard_band.ron"), &sets)
        .and_then(|f| Model::build(&f).map(|_| ()))
        .expect_err("a spacing of 1.5 cells");
    assert!(e.to_string().contains("cut_spacing") && e.to_string().contains("[0, 1]"), "{e}");
}

#[test]
fn a_check_spacing_beyond_a_centimetre_or_below_zero_is_refused_with_its_range() {
    for bad in ["0.02", "-0.001"] {
        let sets = vec![format!("clearance.check_spacing={bad}")];
        let e = dacr::scenario::Scenario::load(&repo_path("scenarios/mode2.ron"), &sets)
            .and_then(|f| Model::build(&f).map(|_| ()))
            .expect_err("a spacing outside [0, 0.01] m");
        assert!(e.to_string().contains("clearance.check_spacing") && e.to_string().contains("[0, 0.01]"), "{e}");
    }
}

#[test]
fn a_slow_cycle_is_checked_as_its_motion_needs_and_its_minima_move_by_less_than_the_spacing() {
    // the shipped plan's first 60 s (its sump: the rail at 0.021 m/s, the arms holding),
    // at 10 ms physics steps
    let spaced = model("scenarios/plan_5p2x4.ron", &["duration=60.0", "physics_step=0.01"]);
    let every =
        model("scenarios/plan_5p2x4.ron", &["duration=60.0", "physics_step=0.01", "clearance.check_spacing=0.0"]);
    let ((_, a), (_, b)) = (run_and_summarise(&every), run_and_summarise(&spaced));
    assert_eq!(a.monitor_checks, a.physics_steps + 1, "every physics step and the start");
    // 0.021 m/s moves a shape 0.5 mm in about 2.4 physics steps of 10 ms
    assert!(
        b.monitor_checks * 2 < a.monitor_checks,
        "{} checks spaced, {} at every step",
        b.monitor_checks,
        a.monitor_checks
    );
    for (name, x, y) in [
        ("arm-arm", a.min_arm_arm_distance_m, b.min_arm_arm_distance_m),
        ("arm-wall", a.min_arm_wall_distance_m, b.min_arm_wall_distance_m),
        ("arm-platform", a.min_arm_platform_distance_m, b.min_arm_platform_distance_m),
    ] {
        let (x, y) = (x.expect("a minimum"), y.expect("a minimum"));
        // a minimum read between checks is at most the spacing high, never low
        assert!(y >= x - 1e-6 && y - x <= 0.0005 + 1e-6, "{name}: {x} m at every step, {y} m spaced");
    }
}
