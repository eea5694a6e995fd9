//! "Does this cutting cycle collide, where and when": the monitor's answers held to
//! predictions made here, from the kinematic model and the solids' sizes, not from the
//! program's own output.

mod common;

use common::{Solid, arm_arm_distance, run_and_summarise, scenario_model, to_f32, typed_in_arm_solids};
use dacr::link_poses;
use dacr::sim::Outcome;
use dacr::sim::model::Model;
use dacr::sim::monitor::{EventKind, Monitor};

/// The first time (sampled every `dt` along the plan) at which a left-arm and a right-arm
/// solid touch, and the two links.
fn predicted_first_contact(model: &Model, dt: f64) -> Option<(f64, &'static str, &'static str)> {
    let steps = (model.duration() / dt).round() as usize;
    (0..=steps).find_map(|k| {
        let t = k as f64 * dt;
        let (d, a, b) = arm_arm_distance(&model.robot, &model.reference.at(t).q);
        (d <= 0.0).then_some((t, a, b))
    })
}

#[test]
fn mode2_has_no_collision_no_wall_proximity_and_the_geometric_minimum_distance() {
    let model = scenario_model("mode2.ron", &[]);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(summary.collision_count, 0, "{:?}", run.monitor.events);
    let wall_proximity =
        run.monitor.events.iter().filter(|e| e.kind == EventKind::Proximity && e.other.contains("wall"));
    assert_eq!(wall_proximity.count(), 0);
    assert_eq!(summary.proximity_count, 0);
    // the smallest distance along the executed (measured) path, computed here
    let (geometric, a, b) =
        run.samples.iter().map(|s| arm_arm_distance(&model.robot, &s.q)).min_by(|x, y| x.0.total_cmp(&y.0)).unwrap();
    let reported = summary.min_arm_arm_distance_m.unwrap();
    assert!((reported - geometric).abs() < 0.01, "monitor {reported:.4} m, geometry {geometric:.4} m");
    assert_eq!(summary.min_arm_arm_pair.unwrap(), [a.to_string(), b.to_string()]);
    // with both arms pointing ahead the two drums are 2 m apart: 1 m between them
    assert!((geometric - 1.0).abs() < 0.01, "{geometric}");
}

/// `--set` overrides that take the rock and its loads out of a shipped collision
/// scenario: the same plan in free space.
const FREE_SPACE: [&str; 2] = ["rock=None", "loads=false"];

/// The paper's timing of Table 2 (100 control steps along x, 20 along z, the rail at its
/// V = 0.02 m/s), to the end of the first pass (10 s).
const PAPER_TIMING: [&str; 3] =
    ["trajectory.segment_steps=[100, 20, 100, 20, 100, 20, 100]", "rail_speed=0.02", "duration=10.0"];

/// The x of a scenario's face, m, as its file gives it.
fn face_x(model: &Model) -> f64 {
    model.scenario.rock.as_ref().and_then(|r| r.face).expect("the scenario states its face")
}

/// The typed-in drum of a tip link.
fn drum_of(solids: &[Solid], link: &str) -> usize {
    use rapier3d::parry::shape::Cylinder;
    solids.iter().position(|s| s.link == link && s.shape.as_shape::<Cylinder>().is_some()).expect("a drum")
}

/// The first time (sampled every `dt` along the plan) at which each drum (left, right)
/// reaches past the face plane.
fn predicted_first_cut(model: &Model, dt: f64) -> [Option<f64>; 2] {
    let solids = typed_in_arm_solids();
    let face = face_x(model);
    let steps = (model.duration() / dt).round() as usize;
    ["left_cutter", "right_cutter"].map(|link| {
        let drum = &solids[drum_of(&solids, link)];
        (0..=steps).map(|k| k as f64 * dt).find(|&t| {
            let poses = link_poses(&model.robot, &model.reference.at(t).q);
            extent(drum, &poses[model.robot.link_index(link).unwrap()], 0).1 > face
        })
    })
}

/// When each drum (left, right) of a run first cut `what` (`rock`: the rock ahead of the
/// face; or a laneway surface), s.
fn cutting_from(run: &dacr::sim::Run, what: &str) -> [Option<f64>; 2] {
    ["left_cutter", "right_cutter"].map(|link| {
        run.monitor
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Cutting && e.link == link && e.other == what)
            .map(|e| e.start)
            .min_by(f64::total_cmp)
    })
}

/// Rock each head (left, right) removed in the control steps up to `t`, m³.
fn removed_until(run: &dacr::sim::Run, t: f64) -> [f64; 2] {
    let cutting = run.cutting.as_ref().expect("a run with a rock");
    [0, 1]
        .map(|arm| run.samples.iter().zip(&cutting.samples).filter(|(s, _)| s.t <= t).map(|(_, c)| c[arm].volume).sum())
}

/// What a shipped collision scenario in coal with its loads on must show: the file
/// states a coal face and the loads; the drums reach the face when the plan says, before
/// the contact at `contact` s, and remove coal before it; no drive is overloaded and no
/// joint reaches its effort limit over the run, and each head stays within 1 cm of its
/// plan (so the contact is the plan's).
fn assert_cuts_coal_before_and_carries_the_loads(
    model: &Model,
    run: &dacr::sim::Run,
    summary: &dacr::output::summary::Summary,
    contact: f64,
) {
    let rock = model.scenario.rock.as_ref().expect("a rock");
    assert!(model.scenario.loads && model.rock.is_some(), "the file has a rock and the loads on");
    assert_eq!((&rock.material, rock.layers.len()), (&dacr::scenario::rock::MaterialSpec::Coal, 0), "all coal");
    let predicted = predicted_first_cut(model, 0.01);
    let cut = cutting_from(run, "rock");
    let removed = removed_until(run, contact);
    for arm in 0..2 {
        let predicted = predicted[arm].expect("the plan takes both drums past the face");
        let start = cut[arm].expect("both drums cut the rock");
        assert!((start - predicted).abs() <= 0.1, "drum {arm} cuts from {start} s, predicted {predicted} s");
        assert!(start < contact, "drum {arm} cuts from {start} s, the contact is at {contact} s");
        assert!(removed[arm] > 0.01, "drum {arm} removed {} m³ before the contact", removed[arm]);
    }
    let loads = summary.loads.as_ref().expect("the loads block");
    assert_eq!((loads.drive_overload_count, loads.effort_limit_count), (0, 0), "{loads:?}");
    assert!(loads.heads.iter().all(|h| h.peak_power_w > 0.0), "both drives worked: {:?}", loads.heads);
    assert!(loads.max_head_deviation_m.iter().all(|&d| d < 0.01), "{:?}", loads.max_head_deviation_m);
}

/// Both drums of a run are cutting the rock ahead of the face at `t`.
fn assert_both_drums_in_the_rock_at(run: &dacr::sim::Run, t: f64) {
    for drum in ["left_cutter", "right_cutter"] {
        let cutting = |e: &&dacr::sim::monitor::Event| {
            e.kind == EventKind::Cutting && e.link == drum && e.other == "rock" && e.start <= t
        };
        assert!(run.monitor.events.iter().filter(cutting).any(|e| e.end >= t), "{drum} out of the rock at {t} s");
    }
}

/// Runs a model whose plan brings the heads together and checks that the run's first
/// collision is the plan's: the same two links, within 0.1 s of its time.
fn run_to_the_plans_head_contact(model: &Model) -> (dacr::sim::Run, dacr::output::summary::Summary) {
    let (t_predicted, a, b) = predicted_first_contact(model, 0.01).expect("the plan brings the heads together");
    let (run, summary) = run_and_summarise(model);
    assert_eq!(run.outcome, Outcome::Completed);
    let first = summary.first_collision.as_ref().expect("the heads collide");
    assert_eq!((first.link.as_str(), first.other.as_str()), (a, b));
    assert!(
        (first.time_s - t_predicted).abs() <= 0.1,
        "first collision at {} s, predicted {t_predicted} s",
        first.time_s
    );
    (run, summary)
}

/// `slow`'s plan is `fast`'s `factor` times slower: the same joints at `factor` times the
/// time, checked every 0.01 s of `fast`'s over its first `until` s.
fn assert_same_path_slower(slow: &Model, fast: &Model, factor: f64, until: f64) {
    for k in 0..=(until / 0.01).round() as usize {
        let t = k as f64 * 0.01;
        let (a, b) = (slow.reference.at(factor * t).q, fast.reference.at(t).q);
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9), "at {t} s of the faster: {a:?}, {b:?}");
    }
}

/// A shipped scenario in coal: its heads meet when the plan says, in the coal, having cut
/// it with the loads carried (`assert_cuts_coal_before_and_carries_the_loads`).
fn assert_heads_meet_in_the_coal_when_planned(model: &Model) {
    let (run, summary) = run_to_the_plans_head_contact(model);
    let contact = summary.first_collision.as_ref().unwrap().time_s;
    assert_cuts_coal_before_and_carries_the_loads(model, &run, &summary, contact);
    assert_both_drums_in_the_rock_at(&run, contact);
}

#[test]
fn the_papers_virtual_link_model_makes_the_cutter_heads_collide_when_predicted() {
    let model = scenario_model("collision_paper_virtual_link.ron", &FREE_SPACE);
    assert!(model.rock.is_none() && !model.scenario.loads);
    // over the whole cycle (the run stops after the first pass) the plan takes the head
    // centres within a millimetre of each other at the control steps
    let dacr::scenario::TrajectorySpec::JointPoints { segment_steps, .. } = &model.scenario.trajectory else {
        panic!("joint points")
    };
    let cycle: u32 = segment_steps.iter().sum();
    let closest_centres = (0..=cycle)
        .map(|k| {
            let heads = dacr::head_poses(&model.robot, &model.reference.at(k as f64 * 0.1).q);
            (heads[0].translation.vector - heads[1].translation.vector).norm()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(closest_centres < 0.001, "closest head centres {closest_centres} m");
    let (_, summary) = run_to_the_plans_head_contact(&model);
    let first = summary.first_collision.unwrap();
    assert_eq!((first.link.as_str(), first.other.as_str()), ("left_cutter", "right_cutter"));
}

#[test]
fn in_coal_with_the_loads_on_the_virtual_link_heads_cut_and_meet_when_predicted_at_a_tenth_of_the_papers_speed() {
    let model = scenario_model("collision_paper_virtual_link.ron", &[]);
    // the path of the paper's timing, ten times slower: the rail too, so that the virtual
    // link turns the yaws by the same angle at the same point of the path
    let paper = scenario_model("collision_paper_virtual_link.ron", &PAPER_TIMING);
    assert_same_path_slower(&model, &paper, 10.0, 10.0);
    let (t_predicted, ..) = predicted_first_contact(&model, 0.01).unwrap();
    let (t_paper, ..) = predicted_first_contact(&paper, 0.001).unwrap();
    assert!((t_predicted - 10.0 * t_paper).abs() <= 0.01, "{t_predicted} s, ten times {t_paper} s");
    assert_heads_meet_in_the_coal_when_planned(&model);
}

#[test]
fn at_the_papers_speed_the_same_coal_overloads_the_drives_and_the_heads_meet_late() {
    let fast = scenario_model("collision_paper_virtual_link.ron", &PAPER_TIMING);
    let (t_predicted, ..) = predicted_first_contact(&fast, 0.001).unwrap();
    let (run, summary) = run_and_summarise(&fast);
    assert!(cutting_from(&run, "rock").iter().all(Option::is_some), "both drums reach the coal");
    let loads = summary.loads.as_ref().unwrap();
    assert!(loads.drive_overload_count > 0 && loads.effort_limit_count > 0, "{loads:?}");
    // dragged off their plan (ten times the 1 cm the slowed timing keeps to), the heads
    // still meet in the first pass, where the plan brings them together, but later
    assert!(loads.max_head_deviation_m.iter().all(|&d| d > 0.05), "{:?}", loads.max_head_deviation_m);
    let first = summary.first_collision.as_ref().expect("the heads meet");
    assert_eq!((first.link.as_str(), first.other.as_str()), ("left_cutter", "right_cutter"));
    assert!(first.time_s > t_predicted + 0.1, "at {} s, the plan's {t_predicted} s", first.time_s);
}

#[test]
fn arms_swinging_into_the_middle_together_collide_and_one_started_later_does_not() {
    let together = scenario_model("collision_synchronous_swing.ron", &FREE_SPACE);
    run_to_the_plans_head_contact(&together);

    // swing_offset.ron is the same swing thirty times faster, the right arm held 8 s
    let offset = |s: f64| format!("start_offsets.right={s}");
    assert_same_path_slower(&together, &scenario_model("swing_offset.ron", &[&offset(0.0)]), 30.0, 8.0);
    // at its speed, the smallest start offset of the right arm that keeps the plan clear, by bisection
    let collides = |s: f64| predicted_first_contact(&scenario_model("swing_offset.ron", &[&offset(s)]), 0.01).is_some();
    let (mut lo, mut hi) = (0.0, 8.0);
    assert!(collides(lo) && !collides(hi));
    for _ in 0..10 {
        let mid = 0.5 * (lo + hi);
        if collides(mid) { lo = mid } else { hi = mid }
    }
    let shipped = scenario_model("swing_offset.ron", &[]);
    let start = shipped.reference.arms[1].start_offset;
    assert!(start >= hi, "swing_offset.ron starts the right arm at {start} s, the plan needs {hi:.2} s");
    let (run, summary) = run_and_summarise(&shipped);
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(summary.collision_count, 0, "{:?}", run.monitor.events);
    // and an offset a second short of what the plan needs collides in the physics too
    let short = scenario_model("swing_offset.ron", &[&offset(lo - 1.0)]);
    assert!(run_and_summarise(&short).1.collision_count > 0);
}

#[test]
fn in_coal_with_the_loads_on_the_slow_synchronous_swing_cuts_and_its_heads_meet_when_predicted() {
    let model = scenario_model("collision_synchronous_swing.ron", &[]);
    assert_heads_meet_in_the_coal_when_planned(&model);
}

#[test]
fn in_rock_the_loads_hold_back_the_fast_synchronous_swing_whose_heads_meet_without_them() {
    // swing_offset.ron's speed: 40 control steps a segment
    let fast = ["trajectory.segment_steps=[40, 40]", "duration=16.0"];
    // into the shipped face, the yaws reach their effort limits, the heads fall off their
    // plan and meet later than it says
    let model = scenario_model("collision_synchronous_swing.ron", &fast);
    let (t_predicted, ..) = predicted_first_contact(&model, 0.01).unwrap();
    let (_, summary) = run_and_summarise(&model);
    let loads = summary.loads.as_ref().unwrap();
    assert!(loads.effort_limit_count > 0, "{loads:?}");
    assert!(loads.max_head_deviation_m.iter().all(|&d| d > 0.1), "{:?}", loads.max_head_deviation_m);
    let first = summary.first_collision.as_ref().expect("the heads still meet");
    assert!(first.time_s > t_predicted + 0.1, "at {} s, the plan's {t_predicted} s", first.time_s);

    // with the face at 4.3 m the swing's heads, which sweep x ≈ 4.3–5.9 m, start in coal
    let fast = [&fast[..], &["rock.face=4.3"]].concat();
    let free = scenario_model("collision_synchronous_swing.ron", &[&fast[..], &["loads=false"]].concat());
    let (run, summary) = run_and_summarise(&free);
    assert!(cutting_from(&run, "rock").iter().all(|t| t.is_some_and(|t| t < 0.1)), "the drums start in the rock");
    let first = summary.first_collision.expect("without loads the rock stops nothing");
    assert_eq!((first.link.as_str(), first.other.as_str()), ("left_cutter", "right_cutter"));
    let loaded = scenario_model("collision_synchronous_swing.ron", &fast);
    assert!(loaded.scenario.loads);
    let (_, summary) = run_and_summarise(&loaded);
    let loads = summary.loads.as_ref().unwrap();
    assert!(loads.effort_limit_count > 0 && loads.drive_overload_count > 0, "{loads:?}");
    // the yaws at their effort limits cannot turn the drums through the coal: each head
    // stays farther from its plan than the 1 m by which the planned heads overlap, and
    // the heads never meet
    assert!(loads.max_head_deviation_m.iter().all(|&d| d > 1.0), "{:?}", loads.max_head_deviation_m);
    assert_eq!(summary.collision_count, 0, "{:?}", summary.first_collision);
}

/// How far a solid reaches along world axis `k`: its least and greatest coordinate.
fn extent(solid: &Solid, link_pose: &dacr::Pose, k: usize) -> (f64, f64) {
    use rapier3d::parry::shape::{Cuboid, Cylinder};
    let pose = to_f32(link_pose) * solid.local;
    let (centre, rotation) = (pose.translation, pose.rotation);
    // the solid's own axis i, its component along world axis k
    let along = |i: usize| {
        let mut e = rapier3d::math::Vector::ZERO;
        e[i] = 1.0;
        (rotation * e)[k]
    };
    let reach = if let Some(c) = solid.shape.as_shape::<Cuboid>() {
        (0..3).map(|i| c.half_extents[i] * along(i).abs()).sum::<f32>()
    } else if let Some(c) = solid.shape.as_shape::<Cylinder>() {
        let a = along(1).abs();
        c.half_height * a + c.radius * (1.0 - a * a).max(0.0).sqrt()
    } else {
        unreachable!("only boxes and drums")
    };
    ((centre[k] - reach) as f64, (centre[k] + reach) as f64)
}

/// The narrow laneway's right wall, y in W, m: 1 m left of the rail, 14 m wide.
const RIGHT_WALL_Y: f64 = 1.0 - 14.0 / 2.0;

/// The first time (sampled every 0.01 s along the plan) at which one of the right arm's
/// solids that `counts` reaches the narrow laneway's right wall, and its link.
fn predicted_at_right_wall(model: &Model, counts: impl Fn(&Solid) -> bool) -> Option<(f64, &'static str)> {
    let solids = typed_in_arm_solids();
    let steps = (model.duration() / 0.01).round() as usize;
    (0..=steps).find_map(|k| {
        let t = k as f64 * 0.01;
        let poses = link_poses(&model.robot, &model.reference.at(t).q);
        solids
            .iter()
            .filter(|s| s.link.starts_with("right") && counts(s))
            .find(|s| extent(s, &poses[model.robot.link_index(s.link).unwrap()], 1).0 <= RIGHT_WALL_Y)
            .map(|s| (t, s.link))
    })
}

#[test]
fn a_laneway_narrower_than_the_sweep_is_hit_on_the_right_wall_when_predicted() {
    let model = scenario_model("collision_narrow_laneway.ron", &FREE_SPACE);
    let (t_predicted, link) = predicted_at_right_wall(&model, |_| true).expect("the right arm reaches past the wall");
    let (_, summary) = run_and_summarise(&model);
    let first = summary.first_collision.expect("a wall contact");
    assert_eq!(first.other, "right_wall");
    assert_eq!(first.link, link);
    assert!(link == "right_cutter" || link == "right_arm", "a head or a boom: {link}");
    assert!((first.time_s - t_predicted).abs() <= 0.1, "at {} s, predicted {t_predicted} s", first.time_s);
}

#[test]
fn in_coal_the_narrow_laneways_right_drum_cuts_into_the_wall_and_the_head_behind_it_hits_it_when_predicted() {
    use rapier3d::parry::shape::Cylinder;
    let model = scenario_model("collision_narrow_laneway.ron", &[]);
    let is_drum = |s: &Solid| s.shape.as_shape::<Cylinder>().is_some();
    // the walls are rock too: where the drum reaches the wall it cuts it, and the first
    // contact is the first other solid to reach it
    let (t_drum, _) = predicted_at_right_wall(&model, is_drum).expect("the right drum reaches past the wall");
    let (t_predicted, link) =
        predicted_at_right_wall(&model, |s| !is_drum(s)).expect("more of the right arm reaches past the wall");
    assert!(t_drum < t_predicted);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, Outcome::Completed);
    let into_wall = cutting_from(&run, "right_wall");
    assert_eq!(into_wall[0], None, "the left drum stays clear of the walls");
    let cut = into_wall[1].expect("the right drum cuts the wall");
    assert!((cut - t_drum).abs() <= 0.1, "the right drum cuts the wall from {cut} s, predicted {t_drum} s");
    let first = summary.first_collision.as_ref().expect("a wall contact");
    assert_eq!((first.link.as_str(), first.other.as_str()), (link, "right_wall"));
    assert!((first.time_s - t_predicted).abs() <= 0.1, "at {} s, predicted {t_predicted} s", first.time_s);
    assert_cuts_coal_before_and_carries_the_loads(&model, &run, &summary, first.time_s);
}

/// Link poses at a configuration of the shipped robot, as the monitor takes them.
fn poses_at(model: &Model, q: &[f64]) -> Vec<rapier3d::math::Pose> {
    link_poses(&model.robot, q).iter().map(to_f32).collect()
}

#[test]
fn moving_one_head_by_a_known_distance_changes_the_arm_arm_minimum_by_that_distance() {
    let model = scenario_model("mode2.ron", &[]);
    let mut monitor = Monitor::with_geometry(&model.robot, Vec::new(), [0.2, 0.1]);
    // both arms straight ahead: the drums face each other across 2 m
    let q = [0.0, -std::f64::consts::FRAC_PI_2, 0.3, 4.4, std::f64::consts::FRAC_PI_2, 0.3, 4.4];
    let poses = poses_at(&model, &q);
    let (base, a, b) = monitor.arm_arm_distance(&poses);
    assert_eq!((a.as_str(), b.as_str()), ("left_cutter", "right_cutter"));
    assert!((base - 1.0).abs() < 1e-5, "{base}");
    let cutter = model.robot.link_index("right_cutter").unwrap();
    for shift in [-0.3f32, -0.1, 0.05, 0.2] {
        let mut moved = poses.clone();
        moved[cutter].translation.y -= shift; // away from the left arm for a positive shift
        let (d, _, _) = monitor.arm_arm_distance(&moved);
        assert!(((d - base) - shift as f64).abs() < 1e-5, "moved {shift} m: the minimum changed by {}", d - base);
    }
}

#[test]
fn a_fast_pass_of_one_head_through_the_other_between_control_steps_is_caught() {
    let model = scenario_model("mode2.ron", &[]);
    let q = [0.0, -std::f64::consts::FRAC_PI_2, 0.3, 4.4, std::f64::consts::FRAC_PI_2, 0.3, 4.4];
    let start = poses_at(&model, &q);
    let cutter = model.robot.link_index("right_cutter").unwrap();
    // the right head alone sweeps 4 m across the left head and back within one control
    // period: 0.1 s, ten physics steps
    let at = |u: f32| {
        let mut p = start.clone();
        p[cutter].translation.y += 4.0 * (std::f32::consts::PI * u).sin();
        p
    };
    let mut every_step = Monitor::with_geometry(&model.robot, Vec::new(), [0.2, 0.1]);
    for i in 0..=10 {
        every_step.check(i as f64 * 0.01, &at(i as f32 / 10.0), i == 0 || i == 10);
    }
    let report = every_step.finish();
    let hit = report.first_collision().expect("the pass is caught");
    assert_eq!((hit.link.as_str(), hit.other.as_str()), ("left_cutter", "right_cutter"));
    assert!(hit.start > 0.0 && hit.end < 0.1, "between the control steps: {hit:?}");
    // at the two control steps themselves the heads are apart: checking only there misses it
    let mut control_only = Monitor::with_geometry(&model.robot, Vec::new(), [0.2, 0.1]);
    assert!(control_only.arm_arm_distance(&at(0.0)).0 > 0.5 && control_only.arm_arm_distance(&at(1.0)).0 > 0.5);

    // a pass within a single physics step is found by sweeping the shapes over the step
    let mut jump = Monitor::with_geometry(&model.robot, Vec::new(), [0.2, 0.1]);
    let mut across = start.clone();
    across[cutter].translation.y += 4.0;
    jump.check(0.0, &start, true);
    jump.check(0.01, &across, true);
    let report = jump.finish();
    assert!(report.sweeps > 0);
    // the head passes through the left boom and the left head on its way
    let hits: Vec<(&str, &str)> = report
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Collision)
        .map(|e| (e.link.as_str(), e.other.as_str()))
        .collect();
    assert!(hits.contains(&("left_cutter", "right_cutter")), "{hits:?}");
}

#[test]
fn fail_on_collision_makes_the_exit_status_non_zero() {
    let out = std::env::temp_dir().join(format!("dacr-fail-on-{}", std::process::id()));
    let run = |file: &str, fail_on: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
            .args(["scenario", file, "--quiet", "--fail-on", fail_on, "--out", out.to_str().unwrap()])
            .current_dir(common::repo_path(""))
            .output()
            .unwrap()
            .status
            .code()
    };
    // the shipped collision scenarios are collision regressions: each fails the run
    for file in ["collision_paper_virtual_link.ron", "collision_synchronous_swing.ron", "collision_narrow_laneway.ron"]
    {
        assert_eq!(run(file, "collision"), Some(3), "{file}");
    }
    assert_eq!(run("swing_offset.ron", "collision"), Some(0));
    assert_eq!(run("collision_synchronous_swing.ron", "proximity"), Some(3));
    let _ = std::fs::remove_dir_all(&out);
}

/// With a rock, a drum near a laneway wall cuts it as it cuts the face (overbreak, which
/// the forming quality reports), so the arm–wall clearance is the other links': a drum
/// clear of a wall used to set it (7.9 µm on the shipped 5.2 × 4 m plan, the right drum a
/// step before it cut the right wall), failing the check and hiding a boom or tube behind it.
#[test]
fn with_a_rock_the_arm_wall_figure_is_the_other_links_and_a_drum_by_a_wall_sets_none_of_it() {
    use dacr::sim::monitor::Between;
    use std::f64::consts::FRAC_PI_2;
    // urdf/dacr.urdf, typed in: each yaw axis 1 m off the centre line, the pitch axis 1 m
    // out along the heading; the drum 0.5 m in radius and 1 m long on the boom's axis; the
    // carriage a box 2.8 m wide on the centre line
    let (l1, a2, drum_radius, drum_half_length, carriage_half_width) = (1.0, 1.0, 0.5, 0.5, 1.4);
    // the left arm out to the left and level with its boom at 4.4 m: its drum's end at
    // y = 1 + 1 + 4.4 + 0.5 = 6.9 m; the right arm straight ahead and level: its drum's
    // side at y = −1 − 0.5 = −1.5 m
    let a3 = 4.4;
    let left_drum_end = l1 + a2 + a3 + drum_half_length;
    let right_drum_side = -l1 - drum_radius;
    // the left wall at 6.5 m (the left drum 0.4 m into it), the right wall at −1.55 m (the
    // right drum 0.05 m clear of it, the carriage 0.15 m, every other link farther)
    let (left_wall, right_wall) = (6.5, -1.55);
    let (cut_into, drum_clear, carriage_clear) =
        (left_drum_end - left_wall, right_drum_side - right_wall, -right_wall - carriage_half_width);
    assert!(cut_into > 0.0 && drum_clear > 0.0 && drum_clear < carriage_clear, "the case is as described");
    let point = format!("[0.0, 0.0, {a3}, {FRAC_PI_2}, 0.0, 4.08]");
    let set = |extra: &[&str]| {
        let mut set = vec![
            format!("trajectory=JointPoints(points: [{point}, {point}], segment_steps: [10])"),
            "initial.joints=None".to_string(),
            "duration=1.0".to_string(),
            format!("laneway.width={}", left_wall - right_wall),
            format!("laneway.center_y={}", 0.5 * (left_wall + right_wall)),
            // the carriage is closer than this: a proximity episode of its own
            "clearance.arm_wall=0.2".to_string(),
        ];
        set.extend(extra.iter().map(|s| s.to_string()));
        set
    };
    let simulate = |extra: &[&str]| {
        let set = set(extra);
        let model = scenario_model("mode1.ron", &set.iter().map(String::as_str).collect::<Vec<_>>());
        let (run, summary) = run_and_summarise(&model);
        assert_eq!(run.outcome, Outcome::Completed, "{extra:?}");
        (model, run, summary)
    };
    let episodes = |run: &dacr::sim::Run, kind: EventKind, link: &str, other: &str| {
        run.monitor.events.iter().filter(|e| e.kind == kind && e.link == link && e.other == other).count()
    };

    // with the face of mode1.ron (7.5 m, out of reach) a rock is there: the left drum cuts
    // the left wall and the figure is the carriage's, 0.15 m from the right wall
    let (model, run, summary) = simulate(&[]);
    assert!(model.rock.is_some(), "a rock");
    let figure = summary.min_arm_wall_distance_m.expect("measured");
    assert!((figure - carriage_clear).abs() < 1e-4, "min arm–wall {figure} m, the carriage is {carriage_clear} m off");
    assert_eq!(summary.min_arm_wall_pair, Some(["carriage".to_string(), "right_wall".to_string()]));
    let carriage = model.robot.link_index("carriage").unwrap();
    for (k, step) in run.monitor.series.iter().enumerate() {
        let d = step.arm_wall.expect("a laneway");
        assert!((d - carriage_clear).abs() < 1e-4, "step {k}: arm–wall {d} m");
        let closest = step.closest[Between::ArmWall as usize].as_ref().expect("measured exactly");
        assert_eq!(closest.link, carriage, "step {k}: the closest pair is the carriage's");
    }
    assert_eq!(episodes(&run, EventKind::Cutting, "left_cutter", "left_wall"), 1, "{:?}", run.monitor.events);
    assert_eq!(episodes(&run, EventKind::Proximity, "carriage", "right_wall"), 1, "{:?}", run.monitor.events);
    assert!(
        !run.monitor.events.iter().any(|e| e.link == "right_cutter" && e.between == Between::ArmWall),
        "the right drum, 0.05 m from the wall, opens no episode: {:?}",
        run.monitor.events
    );
    assert_eq!(summary.collision_count, 0, "{:?}", summary.first_collision);

    // without a rock the walls are a boundary: the left drum collides with its wall and is
    // the figure, and the right drum is closer than the clearance
    let (model, run, summary) = simulate(&["laneway.face=None"]);
    assert!(model.rock.is_none(), "no rock");
    let figure = summary.min_arm_wall_distance_m.expect("measured");
    assert!((figure + cut_into).abs() < 1e-4, "min arm–wall {figure} m, the left drum is {cut_into} m in");
    assert_eq!(summary.min_arm_wall_pair, Some(["left_cutter".to_string(), "left_wall".to_string()]));
    assert_eq!(episodes(&run, EventKind::Collision, "left_cutter", "left_wall"), 1, "{:?}", run.monitor.events);
    assert_eq!(episodes(&run, EventKind::Proximity, "right_cutter", "right_wall"), 1, "{:?}", run.monitor.events);
}
