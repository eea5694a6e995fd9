//! The motion-continuity tests of the paper's Sec. 5.1: a rectangle (left head) and a
//! circle (right head) in Cartesian space, through the arms' closed-form inverse
//! kinematics with the mechanical limits lifted; the joint paths have no jumps.

mod common;

use common::{run_and_summarise, scenario_model};
use dacr::head_poses;
use dacr::sim::Outcome;
use dacr::sim::trajectory::curve_point;

#[test]
fn inverse_kinematics_puts_each_head_on_its_curve() {
    let model = scenario_model("continuity.ron", &[]);
    let curves = match &model.scenario.trajectory {
        dacr::scenario::TrajectorySpec::Cartesian { left, right } => [left.clone(), right.clone()],
        other => panic!("continuity.ron is Cartesian, not {other:?}"),
    };
    for k in 0..=2000 {
        let t = k as f64 * 0.01;
        let q = model.reference.at(t).q;
        let heads = head_poses(&model.robot, &q);
        for (arm, curve) in curves.iter().enumerate() {
            let want = curve_point(curve, t);
            let got = heads[arm].translation.vector;
            let off = ((got.x - want[0]).powi(2) + (got.y - want[1]).powi(2) + (got.z - want[2]).powi(2)).sqrt();
            assert!(off < 1e-9, "t = {t}: arm {arm} head {off:e} m off its curve");
        }
    }
}

#[test]
fn the_joint_paths_have_no_jumps() {
    // the heads move at 0.4 m/s (rectangle) and 0.63 m/s (circle) on levers of over 4 m:
    // no joint moves more than about 0.007 rad or m in 10 ms; a jump would be far larger
    let model = scenario_model("continuity.ron", &[]);
    let dt = 0.01;
    let mut previous = model.reference.at(0.0).q;
    let mut largest: f64 = 0.0;
    for k in 1..=2000 {
        let q = model.reference.at(k as f64 * dt).q;
        for (a, b) in q.iter().zip(&previous) {
            largest = largest.max((a - b).abs());
        }
        previous = q;
    }
    assert!(largest < 0.01, "a joint moved {largest} in 10 ms");
    assert!(largest > 1e-4, "the joints hardly move ({largest}): the test would not see a jump");
}

#[test]
fn the_paths_need_the_limits_lifted_as_the_paper_says() {
    // the boom must reach past 4.88 m at the far corners: with the limits in place the
    // scenario is refused, naming the joint
    let file = dacr::scenario::Scenario::load(&common::repo_path("scenarios/continuity.ron"), &[]).unwrap();
    let mut scenario = file.scenario.clone();
    scenario.robot.joint_limits.clear();
    let message = dacr::sim::model::Model::build(&dacr::scenario::ScenarioFile { file: file.file, scenario })
        .unwrap_err()
        .to_string();
    assert!(message.contains("_boom") && message.contains("outside its range"), "{message}");
}

#[test]
fn the_co_simulation_tracks_both_curves() {
    let model = scenario_model("continuity.ron", &[]);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(summary.control_steps, 200);
    assert_eq!(summary.convergence_step, Some(0), "it starts on the path");
    assert!(summary.max_relative_error_after_step_100_m.unwrap() < 0.01);
}
