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
/// lines s = 0.07 m apart, tip radius 0.5 m, 80° cone, ψ 10°, the calibrated model) sumped
/// `depth` into coal (σc 15, σt 1.3 MPa) draws its drive's power, the force scaled by
/// `scale`: the steady crescent, P = (depth / s) · m · (n / 60) · R · ∫ FC(h cos β) dβ,
/// h = v · 60 / (n m), with FC = scale · (σc d 0.026 + ½ · 4π sin² 50° / cos 50° · σt d²) ·
/// min(1, s / 6d), integrated here by the midpoint rule and solved by bisection.
fn coal_feed(scale: f64, depth: f64) -> f64 {
    use std::f64::consts::PI;
    let (sc, st, s, m, rpm, r) = (15e6, 1.3e6, 0.07, 3.0, 46.0, 0.5);
    let chip = 0.5 * 4.0 * PI * 50f64.to_radians().sin().powi(2) / 50f64.to_radians().cos();
    let fc =
        |d: f64| if d > 0.0 { scale * (sc * d * 0.026 + chip * st * d * d) * (s / (6.0 * d)).min(1.0) } else { 0.0 };
    let power = |v: f64| {
        let h = v * 60.0 / (rpm * m);
        let n = 20_000;
        let work: f64 =
            (0..n).map(|k| fc(h * (PI * (k as f64 + 0.5) / n as f64 - PI / 2.0).cos())).sum::<f64>() * PI / n as f64;
        depth / s * m * rpm / 60.0 * r * work
    };
    let (mut slow, mut fast) = (0.0, 10.0);
    for _ in 0..60 {
        let v = 0.5 * (slow + fast);
        if power(v) < 160e3 { slow = v } else { fast = v }
    }
    0.5 * (slow + fast)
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
    let draft = plan(&base, &robot, &PlanSpec { governed: false, ..PlanSpec::section(5.2, 4.0) }, target).unwrap();
    let model = Model::build(&Scenario::from_ron_str(&draft.scenario_text, target, &[]).unwrap()).unwrap();
    let feed = feed_limit(&model, 1.0).expect("a rock and two cutters");
    // the sump: the drum's front half (0.5 m) plus the cycle's rail advance after the rail's
    // own sump, at most its length
    let advance = 0.02 * (model.duration() - model.reference.sump_time());
    assert!(advance > 0.5, "{advance}");
    assert_eq!(feed.sump, 1.0);
    assert_eq!(feed.material, "coal");
    let v = coal_feed(1.0, 1.0);
    for drive in feed.drive_feed {
        assert!((drive - v).abs() < 1e-4 * v, "{drive} against {v}");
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
    // picks a fifth as hard on the rock of a 5 x 3 m section: a short check, the same search
    let base = base("(cutter: (scale: 0.2))");
    let robot = scenario_robot(&base).unwrap();
    let target = Path::new("plan_5x3_soft.ron");
    let checked = checked(&base, &robot, &PlanSpec { governed: false, ..PlanSpec::section(5.0, 3.0) }, target).unwrap();
    let feed = checked.feed.as_ref().expect("the loads are on by default");
    let first = (feed.slowdown * 100.0).ceil() / 100.0;
    assert!(first > 1.0, "the drives' feed slows even soft rock's first run: {first}");
    // a fifth of the force: the feed speed at which a fifth of the force draws the power
    assert!((feed.drive_feed[0] - coal_feed(0.2, 1.0)).abs() < 1e-4 * feed.drive_feed[0]);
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

    // the same section governed (the default): the path at the arms' fastest timing, the
    // feed governor setting the feed, holds in one run and cuts faster than the timing
    // fixed for its rock
    let governed = dacr::plan::checked(&base, &robot, &PlanSpec::section(5.0, 3.0), target).unwrap();
    let plan = &governed.plan;
    assert!(plan.spec.governed && plan.spec.slowdown == 1.0, "{:?}", plan.spec);
    assert!(governed.attempts.is_empty(), "one run: {:?}", governed.attempts);
    assert!(plan.scenario_text.contains(&format!(
        "
    supervisor: {},
",
        dacr::plan::GOVERNOR
    )));
    assert!(plan.scenario_text.contains("--overlap 0.5\n// Governed: "));
    assert!(governed.verdict.faults.is_empty(), "{:?}", governed.verdict.faults);
    let summary = &governed.verdict.summary;
    assert_eq!(summary.loads.as_ref().expect("a loaded run").overload_count, 0);
    let supervision = summary.supervision.as_ref().expect("a governed run");
    let cycle = supervision.cycle_time_s.expect("the whole plan ran");
    assert!(cycle > plan.cycle_duration, "the governor slowed the plan: {cycle} s for {} s", plan.cycle_duration);
    // removed rock per hour over the first cycle, sump included: the run's own rate
    let rate = |s: &dacr::output::summary::Summary| s.cutting.as_ref().expect("a rock").first_cycle_rate_m3_per_h;
    let (fast, fixed) = (rate(summary), rate(&checked.verdict.summary));
    assert!(fast > fixed, "governed {fast} m3/h, fixed at {slowdown}x {fixed} m3/h");
}

// The arched plans timed for the loads, each at the damping its check run chose: the
// default, or, where the loads threw the controller off near a singular J_R (on 5.2 x 4 m
// with a 1.5 m rise the right head crossing the floor pass's middle as the left comes down
// its wall), the damped one (dacr::plan::DAMPING_UNDER_LOAD); kept in tests/fixtures/plans,
// too long for shipped examples.

#[test]
fn the_low_arched_plan_timed_for_the_loads_cuts_its_section_in_coal_at_the_damping_its_check_chose() {
    arched_plan_holds("plan_5p2x4_arch1p5_loads.ron");
}

#[test]
fn the_high_arched_plan_timed_for_the_loads_cuts_its_section_in_coal_at_the_damping_its_check_chose() {
    arched_plan_holds("plan_5x3p5_arch2p5_loads.ron");
}

fn arched_plan_holds(file: &str) {
    let path = repo_path(&format!("tests/fixtures/plans/{file}"));
    let model = Model::build(&Scenario::load(&path, &[]).unwrap()).unwrap();
    assert!(model.scenario.loads);
    assert!([0.05, DAMPING_UNDER_LOAD].contains(&model.controller.damping), "{file}: {}", model.controller.damping);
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
    assert!(cut.underbreak_max_m.unwrap() <= 0.5 * (1.0 - 0.5f64.sqrt()) + 0.02, "{file}: {cut:?}");
    assert!(cut.underbreak_area_m2.unwrap() < 0.01 * cut.design_area_m2, "{file}: {cut:?}");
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
    assert!(cut.underbreak_max_m.unwrap() <= 0.5 * (1.0 - 0.5f64.sqrt()) + 0.02, "{cut:?}");
    assert!(cut.underbreak_area_m2.unwrap() < 0.01 * 5.2 * 4.0, "{cut:?}");

    // no rock removed without a step: the drums start clear of the face, and the rail's sump
    // takes them in under load, its first cut after the run's start
    assert_eq!(cut.set_in_rock_m3, 0.0, "the drums start clear of the face");
    let Some(dacr::scenario::SumpSpec { depth, speed }) = model.scenario.sump else { panic!("a planned cycle sumps") };
    let first_cut =
        run.monitor.events.iter().filter(|e| e.other == "rock").map(|e| e.start).fold(f64::INFINITY, f64::min);
    assert!(first_cut > 0.0 && first_cut < depth / speed, "the drums meet the rock at {first_cut} s, in the sump");
    // the sustained rates: the rail's advance after the sump over the section as cut (its
    // design section, 5.2 x 4 m, and the overbreak the drums take, less the underbreak they
    // leave), worked out here from the file's rail speed and the cycle's length
    let cycle = summary.sim_time_s - depth / speed;
    let advance = model.scenario.rail_speed * cycle;
    assert!((cut.advance_m - advance).abs() < 1e-3, "advance {} m against {advance} m", cut.advance_m);
    let section = 5.2 * 4.0 + cut.overbreak_area_m2.unwrap() - cut.underbreak_area_m2.unwrap();
    let sustained = section * advance / cycle * 3600.0;
    let rate = cut.excavation_rate_m3_per_h.expect("the rail advances");
    assert!((rate / sustained - 1.0).abs() < 0.01, "{rate} m³/h against {sustained} m³/h");
    // the first cycle from a flat face cuts the sump's depth as well: faster
    assert!(cut.first_cycle_rate_m3_per_h > rate, "{} against {rate}", cut.first_cycle_rate_m3_per_h);
    // cut with no overload: the rates are the machine's
    assert_eq!(cut.rates_within_limits, Some(true), "{:?}", summary.loads.map(|l| l.overload_count));
}

#[test]
fn with_a_harder_stratum_the_governed_plan_cuts_more_an_hour_than_the_timing_fixed_for_it() {
    // the 5.2 x 4 m section in coal with a sandstone stratum and a seeded strength field
    let base_file = repo_path("tests/fixtures/plans/sandstone_base.ron");
    let base = Scenario::load(&base_file, &[]).unwrap();
    let robot = scenario_robot(&base).unwrap();

    // at a fixed timing, planned for its strongest rock (`dacr plan --fixed-timing`, 33 s
    // a plan): the fixture is what the planner writes at the slowdown its check chose
    let fixed_file = repo_path("tests/fixtures/plans/plan_5p2x4_sandstone_fixed.ron");
    let fixed_text = std::fs::read_to_string(&fixed_file).unwrap();
    let slowdown: f64 = fixed_text
        .split_once("slowed ")
        .and_then(|(_, rest)| rest.split_once('x'))
        .map(|(v, _)| v.parse().unwrap())
        .expect("the header says its slowdown");
    let spec = PlanSpec { slowdown, governed: false, ..PlanSpec::section(5.2, 4.0) };
    let replanned = plan(&base, &robot, &spec, &fixed_file).unwrap();
    assert!(
        replanned.scenario_text == fixed_text,
        "regenerate with: dacr plan --section 5.2x4 --scenario sandstone_base.ron --fixed-timing --out plan_5p2x4_sandstone_fixed.ron --force (in tests/fixtures/plans)"
    );
    let (_, fixed) = run_and_summarise(&Model::build(&Scenario::load(&fixed_file, &[]).unwrap()).unwrap());
    assert_eq!(fixed.loads.as_ref().expect("loads").overload_count, 0, "the fixed timing holds");

    // governed (the default): one run, no overload
    let target = repo_path("tests/fixtures/plans/plan_5p2x4_sandstone_governed.ron");
    let governed = checked(&base, &robot, &PlanSpec::section(5.2, 4.0), &target).unwrap();
    assert!(governed.attempts.is_empty(), "{:?}", governed.attempts);
    assert!(governed.verdict.faults.is_empty(), "{:?}", governed.verdict.faults);
    let summary = &governed.verdict.summary;
    assert_eq!(summary.loads.as_ref().expect("loads").overload_count, 0);

    // the rock removed an hour over the first cycle, sump included
    let rate = |s: &dacr::output::summary::Summary| s.cutting.as_ref().expect("a rock").first_cycle_rate_m3_per_h;
    let (fast, slow) = (rate(summary), rate(&fixed));
    assert!(fast > slow, "governed {fast} m3/h, fixed at {slowdown}x {slow} m3/h");
}
