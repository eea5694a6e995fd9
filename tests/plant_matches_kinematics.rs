//! The physics plant and the kinematic model describe the same robot: for sampled
//! configurations, rapier's link poses equal the model's forward kinematics.

mod common;

use common::scenario_model;
use dacr::link_poses;
use dacr::sim::plant::{Command, Plant};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// rapier works in f32: about 1e-6 relative on a 7 m arm.
const TOLERANCE_M: f64 = 2e-5;
const TOLERANCE_RAD: f64 = 2e-5;

fn assert_plant_matches_model(model: &dacr::sim::model::Model, plant: &Plant, case: &str) {
    let q = plant.read().q;
    let expected = link_poses(&model.robot, &q);
    for (link, (want, got)) in model.robot.links.iter().zip(expected.iter().zip(plant.link_poses())) {
        let position = (want.translation.vector - got.translation.vector).norm();
        let angle = dacr::na::UnitQuaternion::from_rotation_matrix(&(want.rotation.inverse() * got.rotation)).angle();
        assert!(position < TOLERANCE_M, "{case}: link `{}` is {position:e} m from the model", link.name);
        assert!(angle < TOLERANCE_RAD, "{case}: link `{}` is turned {angle:e} rad from the model", link.name);
    }
}

fn random_start(model: &mut dacr::sim::model::Model, rng: &mut Xoshiro256PlusPlus) {
    for (d, dof) in model.robot.dofs.iter().enumerate() {
        model.initial[d] = rng.random_range(dof.limits.lower..=dof.limits.upper);
    }
}

#[test]
fn link_poses_equal_forward_kinematics_at_sampled_start_configurations() {
    let mut model = scenario_model("mode2.ron", &[]);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for k in 0..50 {
        random_start(&mut model, &mut rng);
        let plant = Plant::new(&model).unwrap();
        let q = plant.read().q;
        for (d, (&got, &want)) in q.iter().zip(&model.initial).enumerate() {
            assert!((got - want).abs() < 1e-6, "sample {k}: column {d} starts at {got}, not {want}");
        }
        assert_plant_matches_model(&model, &plant, &format!("start sample {k}"));
    }
}

#[test]
fn link_poses_equal_forward_kinematics_while_the_joints_move() {
    let mut model = scenario_model("mode2.ron", &[]);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    for k in 0..5 {
        random_start(&mut model, &mut rng);
        // start well inside the limits so that a second of motion stays inside them
        for (d, dof) in model.robot.dofs.iter().enumerate() {
            let (lo, hi) = (dof.limits.lower, dof.limits.upper);
            model.initial[d] = lo + (hi - lo) * (0.3 + 0.4 * (model.initial[d] - lo) / (hi - lo));
        }
        let mut plant = Plant::new(&model).unwrap();
        let q_dot: Vec<f64> =
            model.robot.dofs.iter().map(|d| rng.random_range(-0.15..0.15) * d.limits.velocity).collect();
        plant.apply(&Command { q_dot, rail_position: model.initial[model.robot.rail] });
        for _ in 0..100 {
            plant.step().unwrap();
        }
        assert_plant_matches_model(&model, &plant, &format!("moving sample {k}"));
    }
}

#[test]
fn joint_limits_are_enforced_by_the_physics() {
    let model = scenario_model("mode2.ron", &[]);
    let mut plant = Plant::new(&model).unwrap();
    // drive every arm joint hard towards its upper limit for 10 s
    let q_dot: Vec<f64> = model.robot.dofs.iter().map(|d| d.limits.velocity).collect();
    plant.apply(&Command { q_dot, rail_position: 0.0 });
    for _ in 0..1000 {
        plant.step().unwrap();
    }
    let q = plant.read().q;
    for (d, dof) in model.robot.dofs.iter().enumerate().filter(|(d, _)| *d != model.robot.rail) {
        assert!(
            q[d] <= dof.limits.upper + 1e-3 && q[d] >= dof.limits.upper - 1e-2,
            "joint `{}` ended at {}, its upper limit is {}",
            dof.name,
            q[d],
            dof.limits.upper
        );
    }
}
