//! Shared test helpers: the geometry page's closed-form model of the DACR, typed in
//! independently of the URDF, and the paper's Table 2.
#![allow(dead_code)]

pub mod cut_face;
pub mod docs;

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

use dacr::na::Vector3;
use dacr::{Robot, RobotNames};

/// Distance from the machine's centre line to each yaw axis, L1 (m).
pub const L1: f64 = 1.0;
/// Yaw axis to pitch axis, a2 = a5 (m).
pub const A2: f64 = 1.0;

/// The shipped robot.
pub fn shipped_robot() -> Robot {
    Robot::load(&repo_path("urdf/dacr.urdf"), &RobotNames::default()).expect("urdf/dacr.urdf loads")
}

/// A path inside the repository.
pub fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// Cutter-head centres (left, right) from the closed form of the geometry page:
/// p_L = (s + ρ_L cos θ_L, L1 + ρ_L sin θ_L, a3 sin q3), ρ_L = a2 + a3 cos q3, θ_L = q2 + π/2;
/// the right arm mirrored, θ_R = q5 − π/2.
/// `q` = (s, q2, q3, a3, q5, q6, a6).
pub fn closed_form_heads(q: &[f64; 7], l1: f64, a2: f64) -> [Vector3<f64>; 2] {
    let [s, q2, q3, a3, q5, q6, a6] = *q;
    let theta_l = q2 + FRAC_PI_2;
    let rho_l = a2 + a3 * q3.cos();
    let theta_r = q5 - FRAC_PI_2;
    let rho_r = a2 + a6 * q6.cos();
    [
        Vector3::new(s + rho_l * theta_l.cos(), l1 + rho_l * theta_l.sin(), a3 * q3.sin()),
        Vector3::new(s + rho_r * theta_r.cos(), -l1 + rho_r * theta_r.sin(), a6 * q6.sin()),
    ]
}

/// The paper's Table 2: (base, q2, q3, a3, q5, q6, a6) at the 8 points of the S path.
pub const TABLE_2: [[f64; 7]; 8] = [
    [0.0, 0.0, PI / 3.0, 4.88, 0.0, PI / 3.0, 4.88],
    [0.2174, -FRAC_PI_2, PI / 3.0, 4.08, FRAC_PI_2, PI / 3.0, 4.08],
    [0.2609, -FRAC_PI_2, 2.0 * PI / 9.0, 4.08, FRAC_PI_2, 2.0 * PI / 9.0, 4.08],
    [0.4783, 0.0, 2.0 * PI / 9.0, 4.88, 0.0, 2.0 * PI / 9.0, 4.88],
    [0.5217, 0.0, PI / 9.0, 4.88, 0.0, PI / 9.0, 4.88],
    [0.7391, -FRAC_PI_2, PI / 9.0, 4.08, FRAC_PI_2, PI / 9.0, 4.08],
    [0.7826, -FRAC_PI_2, 0.0, 4.08, FRAC_PI_2, 0.0, 4.08],
    [1.0, 0.0, 0.0, 4.88, 0.0, 0.0, 4.88],
];

/// The model of a shipped scenario, with `--set` overrides.
pub fn scenario_model(name: &str, overrides: &[&str]) -> dacr::sim::model::Model {
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let file = dacr::scenario::Scenario::load(&repo_path(&format!("scenarios/{name}")), &sets)
        .unwrap_or_else(|e| panic!("scenarios/{name} loads: {e}"));
    dacr::sim::model::Model::build(&file).unwrap_or_else(|e| panic!("scenarios/{name} builds: {e}"))
}

/// Runs a model and summarises it.
pub fn run_and_summarise(model: &dacr::sim::model::Model) -> (dacr::sim::Run, dacr::output::summary::Summary) {
    let run = dacr::sim::run(model, &mut |_| {});
    let summary = dacr::output::summary::Summary::of(model, &run);
    (run, summary)
}

/// One collision solid of the shipped robot, typed in from urdf/dacr.urdf (not read
/// from it), for distance computations independent of the monitor.
pub struct Solid {
    pub link: &'static str,
    pub shape: rapier3d::parry::shape::SharedShape,
    /// Pose in the link frame.
    pub local: rapier3d::math::Pose,
}

/// The arms' solids: turret box, outer boom box, cutter drum and telescope tube.
pub fn typed_in_arm_solids() -> Vec<Solid> {
    use rapier3d::math::{Pose, Vector};
    use rapier3d::parry::shape::{Cuboid, Cylinder, SharedShape};
    let cuboid = |link, size: [f32; 3], at: [f32; 3]| Solid {
        link,
        shape: SharedShape::new(Cuboid::new(Vector::new(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0))),
        local: Pose::from_translation(Vector::new(at[0], at[1], at[2])),
    };
    // a drum of radius 0.5 m and length 1 m on the link's x axis (parry cylinders lie along y)
    let drum = |link| Solid {
        link,
        shape: SharedShape::new(Cylinder::new(0.5, 0.5)),
        local: Pose::rotation(Vector::Z * std::f32::consts::FRAC_PI_2),
    };
    vec![
        cuboid("left_turret", [1.4, 0.6, 0.6], [0.5, 0.0, 0.0]),
        cuboid("left_arm", [3.0, 0.35, 0.35], [1.8, 0.0, 0.0]),
        drum("left_cutter"),
        cuboid("left_cutter", [1.1, 0.3, 0.3], [-1.05, 0.0, 0.0]),
        cuboid("right_turret", [1.4, 0.6, 0.6], [0.5, 0.0, 0.0]),
        cuboid("right_arm", [3.0, 0.35, 0.35], [1.8, 0.0, 0.0]),
        drum("right_cutter"),
        cuboid("right_cutter", [1.1, 0.3, 0.3], [-1.05, 0.0, 0.0]),
    ]
}

/// An f64 pose as rapier's f32 pose.
pub fn to_f32(pose: &dacr::Pose) -> rapier3d::math::Pose {
    let q = dacr::na::UnitQuaternion::from_rotation_matrix(&pose.rotation);
    let t = pose.translation.vector;
    rapier3d::math::Pose::from_parts(
        rapier3d::math::Vector::new(t.x as f32, t.y as f32, t.z as f32),
        rapier3d::math::Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    )
}

/// The smallest distance between a left-arm and a right-arm solid at configuration `q`,
/// with the two links, by parry's plain distance query on the typed-in solids.
pub fn arm_arm_distance(robot: &dacr::Robot, q: &[f64]) -> (f64, &'static str, &'static str) {
    let poses = dacr::link_poses(robot, q);
    let solids = typed_in_arm_solids();
    let world = |s: &Solid| to_f32(&poses[robot.link_index(s.link).unwrap()]) * s.local;
    let mut best = (f64::INFINITY, "", "");
    for a in solids.iter().filter(|s| s.link.starts_with("left")) {
        for b in solids.iter().filter(|s| s.link.starts_with("right")) {
            let d =
                rapier3d::parry::query::distance(&world(a), &*a.shape, &world(b), &*b.shape).unwrap().distance as f64;
            if d < best.0 {
                best = (d, a.link, b.link);
            }
        }
    }
    best
}

/// A fresh scratch folder in the system's temporary folder (removed first if there).
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dacr-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs the dacr binary in the repository's folder.
pub fn dacr(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
        .args(args)
        .current_dir(repo_path(""))
        .output()
        .expect("the dacr binary runs")
}

/// The 5.2 x 4 m plan without the cutting loads, at the arms' fastest timing (what
/// `dacr plan --section 5.2x4 --no-loads` writes), from the repository's root.
pub const PLAN_NO_LOADS: &str = "tests/fixtures/plans/plan_5p2x4_no_loads.ron";
