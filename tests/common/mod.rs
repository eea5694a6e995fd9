//! Shared test helpers: the geometry page's closed-form model of the DACR, typed in
//! independently of the URDF, and the paper's Table 2.
#![allow(dead_code)]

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
pub fn scenario_model(name: &str, overrides: &[&str]) -> dacr::model::Model {
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let file = dacr::scenario::Scenario::load(&repo_path(&format!("scenarios/{name}")), &sets)
        .unwrap_or_else(|e| panic!("scenarios/{name} loads: {e}"));
    dacr::model::Model::build(&file).unwrap_or_else(|e| panic!("scenarios/{name} builds: {e}"))
}

/// Runs a model and summarises it.
pub fn run_and_summarise(model: &dacr::model::Model) -> (dacr::sim::Run, dacr::summary::Summary) {
    let run = dacr::sim::run(model, &mut |_| {});
    let summary = dacr::summary::Summary::of(model, &run);
    (run, summary)
}
