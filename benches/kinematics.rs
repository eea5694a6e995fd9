//! Per-call cost of the kinematic model: both heads' forward kinematics, the relative
//! Jacobian J_R, and J_R with its damped pseudo-inverse.
//!
//! `cargo bench --bench kinematics`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dacr::{Kinematics, Robot, RobotNames, damped_pseudo_inverse, head_poses};

fn robot() -> Robot {
    Robot::load(Path::new("urdf/dacr.urdf"), &RobotNames::default()).expect("urdf/dacr.urdf loads")
}

fn kinematics(c: &mut Criterion) {
    let robot = robot();
    let q = [0.3, -0.7, 0.4, 4.4, 0.9, 0.8, 4.2];
    c.bench_function("head_poses (both heads)", |b| b.iter(|| head_poses(&robot, black_box(&q))));
    c.bench_function("relative_jacobian", |b| b.iter(|| Kinematics::at(&robot, black_box(&q)).relative_jacobian()));
    c.bench_function("relative_jacobian + damped_pseudo_inverse", |b| {
        b.iter(|| {
            let j_r = Kinematics::at(&robot, black_box(&q)).relative_jacobian();
            damped_pseudo_inverse(&j_r, 1e-3).expect("finite")
        })
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
