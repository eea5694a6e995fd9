//! `dacr plan` with the cutting loads on (its default): the heads' feed set from the
//! drives' power, the plan slowed until no drive and no joint is overloaded, each figure
//! derived here from the cutter's and the rock's numbers.

mod common;

use std::path::Path;

use common::{repo_path, run_and_summarise, scenario_model};
use dacr::plan::{DAMPING_UNDER_LOAD, Fault, PlanSpec, SLOWDOWNS, checked, feed_limit, plan, verify};
use dacr::scenario::Scenario;
use dacr::sim::model::Model;
use dacr::workspace::scenario_robot;

/// The feed speed at which a drum of the default cutter (46 rpm, 160 kW, 3 helical starts,
/// lines 0.07 m apart, tip radius 0.5 m, 80° cone, Evans with mean/peak 0.5) sumped
/// `depth` into coal (σc 15, σt 1.3 MPa) draws its drive's power, the force scaled by
/// `scale`: v = √(4 s P / (π C T 2R d)), C = scale · 0.5 · 16π σt² / (σc cos²(θ/2)), T = 60 / (n m).
fn coal_feed(scale: f64, depth: f64) -> f64 {
    let (sc, st) = (15e6, 1.3e6);
    let c = scale * 0.5 * 16.0 * std::f64::consts::PI * st * st / (sc * 40f64.to_radians().cos().powi(2));
    let t = 60.0 / (46.0 * 3.0);
    (4.0 * 0.07 * 160e3 / (std::f64::consts::PI * c * t * 1.0 * depth)).sqrt()
}

/// The largest speed of each head centre along a model's plan, sampled every millisecond.
fn peak_speeds(model: &Model) -> [f64; 2] {
    let dt = 0.001;
    let centre = |t: f64| dacr::head_poses(&model.robot, &model.reference.at(t).q).map(|p| p.translation.vector);
    let mut peak = [0.0f64; 2];
    let mut before = centre(0.0);
    for k in 1..=(model.duration() / dt).round() as usize {
        let now = centre(k as f64 * dt);
        for a in 0..2 {
            peak[a] = peak[a].max((now[a] - before[a]).norm() / dt);
        }
        before = now;
    }
    peak
}

fn base(text: &str) -> dacr::scenario::ScenarioFile {
    Scenario::from_ron_str(text, Path::new("plan.ron"), &[]).unwrap()
}

#[test]
fn the_first_slowdown_brings_the_heads_peak_feed_to_the_drives_feed_speed_in_coal() {
    let base = base("()");
    let robot = scenario_robot(&base).unwrap();
    let target = Path::new("plan_5p2x4.ron");
    let draft = plan(&base, &robot, &PlanSpec::section(5.2, 4.0), target).unwrap();
    let model = Model::build(&Scenario::from_ron_str(&draft.scenario_text, target, &[]).unwrap()).unwrap();
    let feed = feed_limit(&model, 1.0).expect("a rock and two cutters");
    // the sump: the drum's front half (0.5 m) plus the cycle's rail advance, at most its length
    let advance = 0.02 * model.duration();
    assert!(advance > 0.5, "{advance}");
    assert_eq!(feed.sump, 1.0);
    assert_eq!(feed.material, "coal");
    let v = coal_feed(1.0, 1.0);
    for drive in feed.drive_feed {
        assert!((drive - v).abs() < 1e-9 * v, "{drive} against {v}");
    }
    let peak = peak_speeds(&model);
    for (found, exact) in feed.peak_feed.iter().zip(peak) {
        assert!((found - exact).abs() < 0.02 * exact, "{found} against {exact}");
    }
    let expected = peak[0].max(peak[1]) / v;
    assert!((feed.slowdown - expected).abs() < 0.02 * expected, "{} against {expected}", feed.slowdown);
}

#[test]
fn the_unslowed_plan_with_its_loads_on_is_overloaded_and_time_may_mend_it() {
    let file = repo_path("tests/fixtures/plans/plan_5p2x4_no_loads.ron");
    let text = std::fs::read_to_string(&file).unwrap();
    let loaded = text.replace("    loads: false,", "    loads: true,");
    assert_ne!(loaded, text);
    let verdict = verify(&loaded, &file, 0.5, 0.6).unwrap();
    let overload = verdict.faults.iter().find(|f| matches!(f, Fault::Overload { .. }));
    let Some(Fault::Overload { effort, first, .. }) = overload else { panic!("{:?}", verdict.faults) };
    assert!(*effort > 0 && first.contains("at its effort limit"), "{first}");
    assert!(overload.unwrap().mended_by_time());
    // the same plan without the loads holds (its own check)
    assert!(verify(&text, &file, 0.5, 0.6).unwrap().faults.is_empty());
}

#[test]
fn a_plan_is_slowed_from_the_drives_feed_until_its_loads_hold() {
    // picks a hundredth as hard on the rock: a short check, the same search
    let base = base("(cutter: (scale: 0.01))");
    let robot = scenario_robot(&base).unwrap();
    let target = Path::new("plan_5p2x4_soft.ron");
    let checked = checked(&base, &robot, &PlanSpec::section(5.2, 4.0), target).unwrap();
    let feed = checked.feed.as_ref().expect("the loads are on by default");
    let first = (feed.slowdown * 100.0).ceil() / 100.0;
    // a hundredth of the force: ten times the feed speed (v ∝ 1/√C)
    assert!((feed.drive_feed[0] - coal_feed(0.01, 1.0)).abs() < 1e-9 * feed.drive_feed[0]);
    assert!((feed.drive_feed[0] / coal_feed(1.0, 1.0) - 10.0).abs() < 1e-9);
    // the runs before the written one were faster and failed on what time mends (a
    // collision only beside an overload, of heads the loads threw off their paths)
    assert!(!checked.attempts.is_empty(), "the drives' feed alone does not hold the yaws");
    // each run slower than the last, except the one after the controller first lost its
    // path: the same timing again, its pseudo-inverse damped (and from then on)
    // (the last run may be the one tried between the faster timing that failed and the
    // slower that held: the geometric mean of the two, in hundredths, which failed too)
    let written = checked.plan.spec.slowdown;
    let ladder_runs = match checked.attempts.split_last() {
        Some((last, before)) if last.slowdown < written => {
            let faster = before.last().expect("a faster run failed first").slowdown;
            assert_eq!(last.slowdown, ((faster * written).sqrt() * 100.0).round() / 100.0, "{last}");
            assert!(last.faults.iter().any(Fault::mended_by_time), "{last}");
            before
        }
        _ => &checked.attempts[..],
    };
    let (mut k, mut damping) = (0, base.scenario.controller.damping);
    for (n, attempt) in ladder_runs.iter().enumerate() {
        let retried = n > 0 && attempt.damping != ladder_runs[n - 1].damping;
        if n > 0 && !retried {
            k += 1;
        }
        assert_eq!(attempt.damping, damping, "{attempt}");
        let lost = attempt.faults.iter().any(|f| matches!(f, Fault::Tracking { .. }));
        if lost {
            damping = damping.max(DAMPING_UNDER_LOAD);
        }
        assert_eq!(attempt.slowdown, (first * SLOWDOWNS[k] * 100.0).round() / 100.0, "{attempt}");
        assert!(attempt.faults.iter().any(Fault::mended_by_time), "{attempt}");
        let overloaded = attempt.faults.iter().any(|f| matches!(f, Fault::Overload { .. }));
        for fault in &attempt.faults {
            assert!(fault.mended_by_time() || matches!(fault, Fault::Collision { .. }) && overloaded, "{attempt}");
        }
    }
    let slowdown = checked.plan.spec.slowdown;
    let retried = ladder_runs.last().is_some_and(|a| a.damping != damping);
    let held = (first * SLOWDOWNS[if retried { k } else { k + 1 }] * 100.0).round() / 100.0;
    // the ladder's next step, or the timing between it and the last that failed
    let between = ladder_runs.last().map(|a| ((a.slowdown * held).sqrt() * 100.0).round() / 100.0);
    assert!(slowdown == held || Some(slowdown) == between, "{slowdown}: neither {held} nor {between:?}");
    assert!(
        checked.plan.scenario_text.contains(&format!("\n        damping: {damping:?},")),
        "written with damping {damping}"
    );
    // the written plan has its loads on, and its run (at the check's step) overloaded nothing
    assert!(checked.plan.scenario_text.contains("\n    loads: true,"));
    assert!(checked.plan.scenario_text.contains(&format!("slowed {slowdown}x")));
    assert!(checked.verdict.faults.is_empty(), "{:?}", checked.verdict.faults);
    let loads = checked.verdict.summary.loads.as_ref().expect("a loaded run");
    assert_eq!(loads.overload_count, 0);
    assert!(loads.joints.values().all(|j| j.peak_utilisation < 1.0));
}

#[test]
fn the_arched_plans_timed_for_the_loads_cut_their_sections_in_coal_at_the_damping_their_check_chose() {
    // at the default damping the loads threw the controller off near a singular J_R (on
    // 5.2 x 4 m the right head crossing the floor pass's middle as the left comes down its
    // wall): the plans were damped (dacr::plan::DAMPING_UNDER_LOAD) and hold with it
    // (kept in tests/fixtures/plans: each run takes 33-37 s, too long for a shipped example)
    for file in ["plan_5p2x4_arch1p5_loads.ron", "plan_5x3p5_arch2p5_loads.ron"] {
        arched_plan_holds(file);
    }
}

fn arched_plan_holds(file: &str) {
    let path = repo_path(&format!("tests/fixtures/plans/{file}"));
    let model = Model::build(&Scenario::load(&path, &[]).unwrap()).unwrap();
    assert!(model.scenario.loads);
    assert_eq!(model.controller.damping, DAMPING_UNDER_LOAD);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, dacr::sim::Outcome::Completed);
    assert_eq!(summary.collision_count, 0, "{:?}", summary.first_collision);
    assert!(summary.max_relative_error_after_step_100_m.is_some_and(|e| e <= 0.02), "{file}: {summary:?}");
    let loads = summary.loads.as_ref().unwrap();
    assert_eq!(loads.overload_count, 0, "{file}: {loads:?}");
    for (joint, j) in &loads.joints {
        assert!(j.peak_effort < j.effort_limit, "{file}, {joint}: {j:?}");
    }
    // the section is cut: no underbreak beyond a round head's corner, r (1 − 1/√2), plus a cell
    let cut = summary.cutting.unwrap();
    assert!(cut.underbreak_max_m <= 0.5 * (1.0 - 0.5f64.sqrt()) + 0.02, "{file}: {cut:?}");
    assert!(cut.underbreak_area_m2 < 0.01 * cut.design_area_m2, "{file}: {cut:?}");
}

#[test]
fn the_shipped_plan_cuts_its_section_in_coal_with_no_drive_or_joint_overloaded() {
    let model = scenario_model("plan_5p2x4.ron", &[]);
    assert!(model.scenario.loads);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, dacr::sim::Outcome::Completed);
    assert_eq!(summary.collision_count, 0, "{:?}", summary.first_collision);
    let loads = summary.loads.as_ref().unwrap();
    assert_eq!(loads.overload_count, 0, "{loads:?}");
    // every head below its drive, every joint below its URDF effort limit
    for head in &loads.heads {
        assert!(head.peak_demanded_power_w <= 160e3, "{head:?}");
    }
    for (joint, j) in &loads.joints {
        assert!(j.peak_effort < j.effort_limit, "{joint}: {j:?}");
    }
    // and the section is cut: no underbreak beyond a round head's corner, r (1 − 1/√2), plus a cell
    let cut = summary.cutting.unwrap();
    assert!(cut.underbreak_max_m <= 0.5 * (1.0 - 0.5f64.sqrt()) + 0.02, "{cut:?}");
    assert!(cut.underbreak_area_m2 < 0.01 * 5.2 * 4.0, "{cut:?}");
}
