//! `dacr plan`: the cycle for a section, held to what the issue asks of it with the
//! kinematic model (the physics collision check comes with the monitor).

mod common;

use std::path::{Path, PathBuf};

use common::repo_path;
use dacr::plan::{Plan, PlanSpec, plan};
use dacr::scenario::Scenario;
use dacr::sim::model::Model;
use dacr::workspace::scenario_robot;

/// The head radius of urdf/dacr.urdf's drum (radius 0.5 m, length 1 m), m.
const HEAD_RADIUS: f64 = 0.5;

/// A plan without the cutting loads: the kinematic cycle, at the arms' fastest timing.
fn plan_for(width: f64, height: f64, rise: f64, target: &Path) -> Result<Plan, dacr::plan::PlanError> {
    let base = Scenario::from_ron_str("()", Path::new("plan.ron"), &[]).unwrap();
    let robot = scenario_robot(&base).unwrap();
    let spec = PlanSpec { arch_rise: rise, loads: false, ..PlanSpec::section(width, height) };
    plan(&base, &robot, &spec, target)
}

/// The slowdown a planned file's header says its check run chose (1 where it says none).
fn stated_slowdown(text: &str) -> f64 {
    text.lines()
        .take_while(|l| l.starts_with("//"))
        .find_map(|l| {
            l.split_once("slowed ").and_then(|(_, rest)| rest.split_once('x')).map(|(v, _)| v.parse().unwrap())
        })
        .unwrap_or(1.0)
}

/// The damping of the controller's pseudo-inverse a scenario file was written with.
fn stated_damping(text: &str) -> f64 {
    text.lines()
        .find_map(|l| l.trim().strip_prefix("damping: "))
        .map(|v| v.trim_end_matches(',').parse().unwrap())
        .unwrap()
}

/// The default scenario, its controller's damping set to `damping`.
fn base_damped(damping: f64) -> dacr::scenario::ScenarioFile {
    let mut base = Scenario::from_ron_str("()", Path::new("plan.ron"), &[]).unwrap();
    base.scenario.controller.damping = damping;
    base
}

/// The 5.2 x 4 m plan without loads, as tests/fixtures/plans holds it.
const NO_LOADS_5P2X4: &str = common::PLAN_NO_LOADS;

fn model_of(text: &str, target: &Path) -> Model {
    let file = Scenario::from_ron_str(text, target, &[]).unwrap_or_else(|e| panic!("{e}"));
    Model::build(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn shipped() -> (Plan, Model) {
    let target = repo_path(NO_LOADS_5P2X4);
    let plan = plan_for(5.2, 4.0, 0.0, &target).unwrap();
    let model = model_of(&plan.scenario_text, &target);
    (plan, model)
}

/// Both heads in the base frame B at time t.
fn heads_b(model: &Model, t: f64) -> [[f64; 3]; 2] {
    let mut q = model.reference.at(t).q;
    q[model.robot.rail] = 0.0;
    dacr::head_poses(&model.robot, &q).map(|p| {
        let v = p.translation.vector;
        [v.x, v.y, v.z]
    })
}

/// The slowdowns a check may write: the ladder's, and between two neighbours of it their
/// geometric mean in hundredths (the one timing tried between the faster that failed and
/// the slower that held).
fn with_midpoints(ladder: Vec<f64>) -> Vec<f64> {
    let between = ladder.windows(2).map(|w| ((w[0] * w[1]).sqrt() * 100.0).round() / 100.0);
    ladder.iter().copied().chain(between).collect()
}

#[test]
fn the_large_section_scenarios_are_what_the_planner_writes_with_and_without_loads() {
    let (unloaded, _) = shipped();
    let fixture = std::fs::read_to_string(repo_path(NO_LOADS_5P2X4)).unwrap();
    assert_eq!(
        unloaded.scenario_text, fixture,
        "regenerate with: dacr plan --section 5.2x4 --no-loads --out {NO_LOADS_5P2X4} --force"
    );
    assert!(fixture.contains("loads: false"));
    // the shipped plan has the loads on, timed as its check run chose (tests/plan_loads.rs runs it)
    let target = repo_path("scenarios/plan_5p2x4.ron");
    let shipped = std::fs::read_to_string(&target).unwrap();
    let slowdown = stated_slowdown(&shipped);
    assert!(shipped.contains("\n    loads: true,"));
    let base = Scenario::from_ron_str("()", Path::new("plan.ron"), &[]).unwrap();
    let robot = scenario_robot(&base).unwrap();
    // one of the slowdowns the check tries: a factor on the drives' feed estimate
    let draft = plan(&base, &robot, &PlanSpec { governed: false, ..PlanSpec::section(5.2, 4.0) }, &target).unwrap();
    let feed = dacr::plan::feed_limit(&model_of(&draft.scenario_text, &target), 1.0).unwrap();
    let first = (feed.slowdown * 100.0).ceil() / 100.0;
    let tried = with_midpoints(dacr::plan::SLOWDOWNS.iter().map(|k| (first * k * 100.0).round() / 100.0).collect());
    assert!(tried.contains(&slowdown), "{slowdown} is none of {tried:?}");
    // the damping its check run chose: the default, or the one for a controller the loads
    // threw off (dacr::plan::DAMPING_UNDER_LOAD)
    let damping = stated_damping(&shipped);
    assert!([base.scenario.controller.damping, dacr::plan::DAMPING_UNDER_LOAD].contains(&damping), "{damping}");
    let loaded = plan(
        &base_damped(damping),
        &robot,
        &PlanSpec { slowdown, governed: false, ..PlanSpec::section(5.2, 4.0) },
        &target,
    )
    .unwrap();
    assert!(
        loaded.scenario_text == shipped,
        "regenerate with: dacr plan --section 5.2x4 --fixed-timing --out scenarios/plan_5p2x4.ron --force"
    );
}

#[test]
fn the_planned_cycle_runs_to_completion_in_the_co_simulation() {
    let model = common::scenario_model(&format!("../{NO_LOADS_5P2X4}"), &[]);
    let (run, summary) = common::run_and_summarise(&model);
    assert_eq!(run.outcome, dacr::sim::Outcome::Completed, "{:?}", summary.failure);
    assert_eq!(summary.mode, "mode2");
    // the controller tracks the planned relative pose to the paper's accuracy (0.01837 m)
    assert!(summary.max_relative_error_after_step_100_m.unwrap() < 0.05, "{summary:?}");
    // and the run has no collision and no proximity event, arm-arm or arm-wall, in the
    // laneway the plan writes
    assert!(model.laneway.is_some());
    assert_eq!(summary.collision_count, 0, "{:?}", run.monitor.events);
    assert_eq!(summary.proximity_count, 0, "{:?}", run.monitor.events);
    assert!(summary.min_arm_arm_distance_m.unwrap() > model.clearance.arm_arm);
}

#[test]
fn only_one_head_is_in_the_overlap_strip_and_the_heads_keep_apart() {
    let (plan, model) = shipped();
    let strip = 0.5 * plan.spec.overlap;
    let near = strip + HEAD_RADIUS + 0.2;
    let least = 2.0 * HEAD_RADIUS + 0.2;
    for k in 0..=model.control_steps {
        let t = k as f64 * model.control_period;
        let [l, r] = heads_b(&model, t);
        // a head cuts in the strip when its drum (radius 0.5 m) reaches |y| < strip
        let (l_in, r_in) = (l[1] - HEAD_RADIUS < strip, r[1] + HEAD_RADIUS > -strip);
        assert!(!(l_in && r_in), "t = {t:.1} s: both heads in the overlap strip ({l:?}, {r:?})");
        if l[1] < near || r[1] > -near {
            let d = ((l[0] - r[0]).powi(2) + (l[1] - r[1]).powi(2) + (l[2] - r[2]).powi(2)).sqrt();
            assert!(d >= least, "t = {t:.1} s: heads {d:.3} m apart < {least} m near the strip");
        }
    }
    assert!(plan.start_offset > 0.0, "the second arm starts late");
}

#[test]
fn no_rock_is_left_between_the_passes() {
    let (plan, model) = shipped();
    // head centres on the face at 100 Hz, in (y, z)
    let steps = (model.duration() * 100.0).round() as usize;
    let mut centres = Vec::new();
    for k in 0..=steps {
        for head in heads_b(&model, k as f64 * 0.01) {
            centres.push((head[1], head[2]));
        }
    }
    // every point of the 5.2 x 4 m section (5 cm grid) lies within the head radius of a
    // centre, but for the corners no round head reaches: those beyond r of the
    // rectangle r inside the section
    let (floor, width, height) = (plan.floor, 5.2, 4.0);
    let (half, top) = (0.5 * width - HEAD_RADIUS, floor + height - HEAD_RADIUS);
    for i in 0..=104 {
        for j in 0..=80 {
            let (y, z) = (-0.5 * width + width * i as f64 / 104.0, floor + height * j as f64 / 80.0);
            let (cy, cz) = (y.clamp(-half, half), z.clamp(floor + HEAD_RADIUS, top));
            if (y - cy).hypot(z - cz) > HEAD_RADIUS {
                continue;
            }
            let nearest = centres.iter().map(|&(cy, cz)| (y - cy).hypot(z - cz)).fold(f64::INFINITY, f64::min);
            assert!(nearest <= HEAD_RADIUS + 0.01, "rock left at (y {y:.2}, z {z:.2}): nearest head {nearest:.3} m");
        }
    }
    // and the heads stay on the face plane
    assert!(plan.max_face_deviation < 0.01, "{} m", plan.max_face_deviation);
}

#[test]
fn the_joints_keep_within_their_velocity_limits_and_the_lifted_ranges() {
    let (plan, model) = shipped();
    let robot = &model.robot;
    let h = 0.01;
    let steps = (model.duration() / h).round() as usize;
    for k in 0..steps {
        let (a, b) = (model.reference.at(k as f64 * h).q, model.reference.at((k + 1) as f64 * h).q);
        for (d, dof) in robot.dofs.iter().enumerate() {
            let rate = (b[d] - a[d]).abs() / h;
            assert!(
                rate <= dof.limits.velocity * 1.001,
                "{}: {rate:.4} > {} at t = {:.2}",
                dof.name,
                dof.limits.velocity,
                k as f64 * h
            );
            assert!(
                dof.limits.contains(a[d]),
                "{} = {} outside [{}, {}]",
                dof.name,
                a[d],
                dof.limits.lower,
                dof.limits.upper
            );
        }
    }
    // the large section needs the booms longer and the yaws further in than the URDF allows
    let urdf = common::shipped_robot();
    let lifted: Vec<(&str, &str)> = plan.lifts.iter().map(|l| (l.joint.as_str(), l.bound)).collect();
    for expected in [("left_boom", "upper"), ("left_yaw", "lower"), ("right_boom", "upper"), ("right_yaw", "upper")] {
        assert!(lifted.contains(&expected), "{expected:?} not lifted: {lifted:?}");
    }
    for lift in &plan.lifts {
        let d = urdf.dof_index(&lift.joint).unwrap();
        let column = d - 1;
        let reached = plan.points.iter().map(|p| p[column]);
        let extreme = if lift.bound == "upper" {
            reached.fold(f64::NEG_INFINITY, f64::max)
        } else {
            reached.fold(f64::INFINITY, f64::min)
        };
        // lifted just enough: the written bound is the points' extreme, rounded out to 1e-4
        assert!((lift.to - extreme).abs() <= 1e-4, "{}: {} vs {extreme}", lift.joint, lift.to);
        let range = model.robot.dofs[d].limits;
        assert_eq!(if lift.bound == "upper" { range.upper } else { range.lower }, lift.to, "{}", lift.joint);
    }
}

#[test]
fn timed_for_the_loads_the_arms_rest_at_the_turning_points_only_and_pass_the_others_in_stride() {
    use rapier3d::na::Vector3 as V3;
    let target = repo_path("scenarios/plan_5p2x4.ron");
    let model = model_of(&std::fs::read_to_string(&target).unwrap(), &target);
    let dacr::scenario::TrajectorySpec::JointPoints { points, segment_steps, stops: Some(stops), .. } =
        &model.scenario.trajectory
    else {
        panic!("the loaded plan names its stops");
    };
    let period = 1.0 / model.scenario.control_rate;
    let times = dacr::sim::trajectory::point_times(segment_steps, period);
    // each head on the face at each point, from the joints (the rail held at 0)
    let heads: Vec<[[f64; 3]; 2]> = points
        .iter()
        .map(|p| {
            let mut q = vec![0.0; model.robot.ndofs()];
            let arm_dofs = (0..model.robot.ndofs()).filter(|&d| d != model.robot.rail);
            for (d, v) in arm_dofs.zip(p) {
                q[d] = *v;
            }
            dacr::head_poses(&model.robot, &q).map(|h| h.translation.vector.into())
        })
        .collect();
    // the turning points, found from the heads alone: where either head's way turns by more
    // than 30° or either holds still beside it, and the two ends
    let turns = |k: usize| {
        (0..2).any(|a| {
            let d0 = V3::from(heads[k][a]) - V3::from(heads[k - 1][a]);
            let d1 = V3::from(heads[k + 1][a]) - V3::from(heads[k][a]);
            d0.norm() < 1e-9 || d1.norm() < 1e-9 || d0.angle(&d1) > 30f64.to_radians()
        })
    };
    let expected: Vec<usize> = (0..points.len()).filter(|&k| k == 0 || k == points.len() - 1 || turns(k)).collect();
    assert_eq!(stops, &expected);
    // the left arm (no start offset) at rest at its stops, and at every point it passes
    // at least half as fast as the mean of the segments either side (resting, it would stop)
    // (the arms hold their first points through the rail's sump)
    let sump = model.reference.sump_time();
    let left_head = |t: f64| V3::from(heads_b(&model, sump + t)[0]);
    let speed = |t: f64| (left_head(t + 1e-3) - left_head(t - 1e-3)).norm() / 2e-3;
    let mut passed = 0;
    for k in 1..points.len() - 1 {
        let mean = |i: usize| (V3::from(heads[i + 1][0]) - V3::from(heads[i][0])).norm() / (times[i + 1] - times[i]);
        let (v, around) = (speed(times[k]), 0.5 * (mean(k - 1) + mean(k)));
        if stops.contains(&k) {
            assert!(v < 1e-3 * around, "point {k}: {v} m/s at a stop");
        } else if around > 0.0 {
            assert!(v >= 0.5 * around, "point {k}: {v} m/s passing, {around} m/s around it");
            passed += 1;
        }
    }
    assert!(passed > points.len() / 2, "{passed} of {} points passed", points.len());
}

#[test]
fn an_arched_section_is_planned_and_builds() {
    let target = std::env::temp_dir().join(format!("dacr-plan-arch-{}.ron", std::process::id()));
    let plan = plan_for(5.2, 4.0, 1.5, &target).unwrap();
    let model = model_of(&plan.scenario_text, &target);
    assert!(model.laneway.as_ref().is_some_and(|l| l.shape == dacr::scenario::SectionShape::Arched));
    // the top pass runs just under the crown
    assert!((plan.levels[0] - (plan.floor + 4.0 - HEAD_RADIUS)).abs() < 1e-9);
}

#[test]
fn under_an_arch_the_left_head_goes_back_over_the_whole_arch_and_waits_at_its_wall() {
    let target = std::env::temp_dir().join(format!("dacr-plan-arch-way-{}.ron", std::process::id()));
    let plan = plan_for(5.2, 4.0, 1.5, &target).unwrap();
    assert!(plan.trimmed);
    // the arch's circle through the wall tops (±2.6, floor + 2.5) and the crown (0, floor + 4):
    // R = (2.6² + 1.5²) / (2 · 1.5), its centre R below the crown
    let radius = (2.6f64.powi(2) + 1.5f64.powi(2)) / 3.0;
    let centre = plan.floor + 4.0 - radius;
    let left = &plan.paths[0];
    // after the lowest pass (the path's lowest point) it climbs back to the top pass's
    // outer end, on the circle r inside the arch at the top level, then comes down to the
    // wall, r inside it, at the highest pass below the springing line
    let lowest = (0..left.len()).min_by(|&a, &b| left[a][1].total_cmp(&left[b][1])).unwrap();
    let top = left[lowest..].iter().copied().max_by(|a, b| a[1].total_cmp(&b[1])).unwrap();
    assert!((top[1] - plan.levels[0]).abs() < 1e-9, "{top:?}");
    assert!((top[0].hypot(top[1] - centre) - (radius - HEAD_RADIUS)).abs() < 1e-9, "{top:?}");
    let wait = left[left.len() - 1];
    assert!((wait[0] - (2.6 - HEAD_RADIUS)).abs() < 1e-9, "{wait:?}");
    assert!(wait[1] <= plan.floor + 2.5 && plan.levels.contains(&wait[1]), "{wait:?}");
    // on the way the head follows the circle r inside the arch: every point above the
    // springing line on its own side (b ≥ 0; the passes' inner ends lie in the strip) is on
    // it or inside
    for p in left.iter().filter(|p| p[1] > plan.floor + 2.5 && p[0] >= 0.0) {
        assert!(p[0].hypot(p[1] - centre) <= radius - HEAD_RADIUS + 1e-9, "{p:?} outside the arch's offset");
    }
    // both arms' paths have as many points, the right holding its last
    assert_eq!(plan.paths[0].len(), plan.paths[1].len());
}

#[test]
fn a_section_out_of_reach_is_refused_naming_the_first_point_and_how_far() {
    let target = PathBuf::from("plan_8x6.ron");
    let error = plan_for(8.0, 6.0, 0.0, &target).unwrap_err().to_string();
    for word in ["out of reach", "left arm's pass 1", "left_boom", "beyond"] {
        assert!(error.contains(word), "`{word}` not in: {error}");
    }
}

#[test]
fn a_section_too_large_for_one_cycle_is_refused_before_any_point_is_made() {
    // 1 km square: about 1,100 passes of about 2,000 points each, far beyond the bound
    let target = PathBuf::from("plan_1000x1000.ron");
    let error = plan_for(1000.0, 1000.0, 0.0, &target).unwrap_err().to_string();
    assert!(error.contains("joint points") && error.contains("at most 10000"), "{error}");
}

#[test]
fn the_plan_command_writes_a_scenario_that_loads() {
    let out = std::env::temp_dir().join(format!("dacr-plan-cli-{}.ron", std::process::id()));
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
        .args(["plan", "--section", "5.2x4", "--overlap", "0.5", "--no-loads", "--out", out.to_str().unwrap()])
        .current_dir(repo_path(""))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "{stdout}{}", String::from_utf8_lossy(&result.stderr));
    assert!(stdout.contains("lifted left_boom upper limit 4.88 ->"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    let model = model_of(&text, &out);
    assert_eq!(model.mode, dacr::scenario::Mode::Mode2);
    assert!((model.reference.rail_speed - 0.02).abs() < 1e-15);
    let _ = std::fs::remove_file(&out);
}

#[test]
fn a_plan_the_controller_cannot_follow_is_slowed_with_its_rail_until_it_can() {
    // a controller at half the paper's rate, 5 Hz
    let base = Scenario::from_ron_str("(control_rate: 5.0)", Path::new("plan.ron"), &[]).unwrap();
    let robot = scenario_robot(&base).unwrap();
    let target = PathBuf::from("plan_6x4p5.ron");
    let spec = PlanSpec { loads: false, ..PlanSpec::section(6.0, 4.5) };
    let checked = dacr::plan::checked(&base, &robot, &spec, &target).unwrap();
    // every run before the one written failed on tracking alone, and was slowed
    assert!(!checked.attempts.is_empty(), "at 5 Hz and full speed the controller lags on 6 x 4.5 m");
    for attempt in &checked.attempts {
        assert!(attempt.faults.iter().all(|f| matches!(f, dacr::plan::Fault::Tracking { .. })), "{attempt}");
    }
    let slowdown = checked.plan.spec.slowdown;
    assert!(slowdown > 1.0 && dacr::plan::SLOWDOWNS.contains(&slowdown), "{slowdown}");
    // the written plan holds as its own run says, against the thresholds typed in here
    let summary = &checked.verdict.summary;
    assert!(checked.verdict.faults.is_empty());
    assert!(summary.convergence_step.is_some_and(|k| k <= 100), "{:?}", summary.convergence_step);
    assert!(summary.max_relative_error_after_step_100_m.is_some_and(|e| e <= 0.02));
    assert_eq!(summary.collision_count, 0);
    // the rail slowed as much: one cycle advances as far as at full speed
    let rail = format!("rail_speed: {:?}", 0.02 / slowdown);
    assert!(checked.plan.scenario_text.contains(&rail), "{rail}");
    assert!(checked.plan.scenario_text.contains(&format!("slowed {slowdown}x")));
}

#[test]
fn a_plan_that_holds_at_full_speed_is_written_as_planned() {
    let base = Scenario::from_ron_str("()", Path::new("plan.ron"), &[]).unwrap();
    let robot = scenario_robot(&base).unwrap();
    let target = repo_path(NO_LOADS_5P2X4);
    let spec = PlanSpec { loads: false, ..PlanSpec::section(5.2, 4.0) };
    let checked = dacr::plan::checked(&base, &robot, &spec, &target).unwrap();
    assert!(checked.attempts.is_empty());
    assert_eq!(checked.plan.spec.slowdown, 1.0);
    assert_eq!(checked.plan.scenario_text, std::fs::read_to_string(&target).unwrap());
}

#[test]
fn the_shipped_arched_scenarios_are_what_the_planner_writes() {
    // as planned with the slowdown and damping their check run chose (the header states the
    // slowdown, the controller the damping): the shipped ones without the loads (`dacr plan
    // --no-loads` itself, check and all, is held to the 5.2 x 4 m one in tests/cli_plan.rs),
    // the ones timed for the loads kept in tests/fixtures/plans (a run takes 33-37 s)
    for (width, height, rise, file, loads) in [
        (5.0, 3.5, 2.5, "scenarios/plan_5x3p5_arch2p5.ron", false),
        (5.2, 4.0, 1.5, "scenarios/plan_5p2x4_arch1p5.ron", false),
        (5.0, 3.5, 2.5, "tests/fixtures/plans/plan_5x3p5_arch2p5_loads.ron", true),
        (5.2, 4.0, 1.5, "tests/fixtures/plans/plan_5p2x4_arch1p5_loads.ron", true),
    ] {
        let target = repo_path(file);
        let shipped = std::fs::read_to_string(&target).unwrap();
        let slowdown = stated_slowdown(&shipped);
        assert!(shipped.contains(&format!("\n    loads: {loads},")), "{file}");
        let base = base_damped(stated_damping(&shipped));
        let robot = scenario_robot(&base).unwrap();
        let spec = PlanSpec { arch_rise: rise, slowdown, loads, governed: false, ..PlanSpec::section(width, height) };
        let plan = plan(&base, &robot, &spec, &target).unwrap();
        let flag = if loads { " --fixed-timing" } else { " --no-loads" };
        assert!(
            plan.scenario_text == shipped,
            "regenerate with: dacr plan --section {width}x{height} --arch {rise}{flag} --out {file} --force"
        );
    }
}
