//! Issue 12, item 1: the cutting rule was applied per link, so the inner telescope tube
//! behind the drum (a shape of `*_cutter` too) counted as cutting when it was in the rock,
//! and the cutting depth was the whole link's: 2.03 m for a 1 m drum.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{run_and_summarise, scenario_model};
use dacr::sim::monitor::{Between, EventKind};

/// The tube behind the drum: 1.1 m long, 0.3 m square, from 0.5 to 1.6 m behind the head
/// centre on the boom axis (urdf/dacr.urdf, typed in).
const TUBE: (f64, f64, f64) = (0.5, 1.6, 0.15);

/// How far along x the left tube reaches at (q2, q3, a3), with the left yaw axis at
/// (s, 1, 0) and the pitch axis 1 m out along the heading (the geometry page's model).
fn left_tube_front_x(s: f64, q2: f64, q3: f64, a3: f64) -> f64 {
    let heading = q2 + FRAC_PI_2;
    let axis = [q3.cos() * heading.cos(), q3.cos() * heading.sin(), q3.sin()];
    let centre_x = s + (1.0 + a3 * q3.cos()) * heading.cos();
    // the box's corners reach ±0.15 along its two cross directions
    let across = [-heading.sin(), heading.cos(), 0.0];
    let up = [-q3.sin() * heading.cos(), -q3.sin() * heading.sin(), q3.cos()];
    centre_x - TUBE.0 * axis[0] + TUBE.2 * (across[0].abs() + up[0].abs())
}

#[test]
fn a_tube_started_in_the_rock_is_a_collision_and_the_cutting_depth_is_the_drums_alone() {
    // both arms straight ahead, booms out: head centres at x = 1 + 4.88 = 5.88, the drum
    // from 5.38 to 6.38 and the tube from 4.28 to 5.38; the face at 4.35
    let point = "[-1.5707963,0,4.88,1.5707963,0,4.88]";
    let model = scenario_model(
        "mode1.ron",
        &[
            &format!("trajectory=JointPoints(points: [{point},{point}], segment_steps: [10])"),
            "initial.joints=None",
            "duration=2.0",
            "laneway.face=4.35",
        ],
    );
    let (run, summary) = run_and_summarise(&model);
    // the yaw as the user typed it (1.5707963, short of π/2)
    #[allow(clippy::approx_constant)]
    let typed_yaw = -1.5707963;
    let tube_front = left_tube_front_x(0.0, typed_yaw, 0.0, 4.88);
    assert!((tube_front - 5.38).abs() < 1e-6 && tube_front > 4.35, "the tube reaches {tube_front} m");
    let collisions: Vec<_> = run.monitor.events.iter().filter(|e| e.kind == EventKind::Collision).collect();
    for side in ["left_cutter", "right_cutter"] {
        assert!(
            collisions.iter().any(|e| e.link == side && e.between == Between::ArmWall && e.start == 0.0),
            "{side}'s tube in the rock from the start: {collisions:?}"
        );
    }
    assert!(summary.collision_count >= 2, "{}", summary.collision_count);
    // the drum is wholly in the rock: its depth is its own length, 1 m, not the link's 2.03 m
    let depth = summary.max_cutting_depth_m.expect("the drums cut");
    assert!((depth - 1.0).abs() < 1e-4, "cutting depth {depth} m");
}

#[test]
fn on_table_2_with_the_face_at_4_45_the_tube_in_the_rock_is_a_collision_when_predicted() {
    let model = scenario_model("mode1.ron", &["laneway.face=4.45"]);
    let (run, _) = run_and_summarise(&model);
    // the control steps at which the measured left tube reaches past the face (the first
    // one, and those at least 5 mm past it, which the physics steps between cannot undo)
    let reach = |s: &dacr::sim::Sample| left_tube_front_x(s.q[0], s.q[1], s.q[2], s.q[3]);
    let first_in = run.samples.iter().find(|s| reach(s) > 4.45).expect("the tube reaches the rock").t;
    let into_rock: Vec<f64> = run.samples.iter().filter(|s| reach(s) > 4.45 + 0.005).map(|s| s.t).collect();
    assert!(into_rock.len() > 20, "the tube is in the rock at {} control steps", into_rock.len());
    let tube = run
        .monitor
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Collision && e.link == "left_cutter" && e.other == "face")
        .collect::<Vec<_>>();
    let first = tube.first().unwrap_or_else(|| panic!("no collision of the left tube: {:?}", run.monitor.events));
    assert!(
        first.start <= first_in && first.start > first_in - 0.1,
        "tube collision from {} s, predicted within the control period before {first_in} s",
        first.start
    );
    for t in into_rock {
        assert!(tube.iter().any(|e| e.start <= t && t <= e.end), "t = {t}: the tube is in the rock, no collision");
    }
}
