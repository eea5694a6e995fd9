//! The kinematic model built from the URDF against the geometry page's closed form,
//! and the relative Jacobian against finite differences of the relative pose.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::{A2, L1, TABLE_2, closed_form_heads, repo_path, shipped_robot};
use dacr::na::{Rotation3, UnitQuaternion, Vector3, Vector6};
use dacr::{Arm, Kinematics, Robot, RobotNames, head_poses, link_poses};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

const TOLERANCE_M: f64 = 1e-9;

fn random_configuration(rng: &mut Xoshiro256PlusPlus) -> [f64; 7] {
    // wider than the limits: the model must hold everywhere, not only inside them
    [
        rng.random_range(-2.0..5.0),
        rng.random_range(-PI..PI),
        rng.random_range(-FRAC_PI_2..FRAC_PI_2),
        rng.random_range(3.0..6.0),
        rng.random_range(-PI..PI),
        rng.random_range(-FRAC_PI_2..FRAC_PI_2),
        rng.random_range(3.0..6.0),
    ]
}

fn assert_heads_match_closed_form(robot: &Robot, q: &[f64; 7], case: &str) {
    let expected = closed_form_heads(q, L1, A2);
    let heads = head_poses(robot, q);
    for arm in Arm::BOTH {
        let got = heads[arm.index()].translation.vector;
        let error = (got - expected[arm.index()]).norm();
        assert!(
            error < TOLERANCE_M,
            "{case}: {} head at {got:?}, closed form {:?} (off by {error:e} m)",
            arm.name(),
            expected[arm.index()]
        );
    }
}

#[test]
fn heads_equal_the_closed_form_at_the_eight_points_of_table_2() {
    let robot = shipped_robot();
    for (i, point) in TABLE_2.iter().enumerate() {
        assert_heads_match_closed_form(&robot, point, &format!("Table 2 point {}", i + 1));
    }
}

#[test]
fn heads_equal_the_closed_form_at_a_thousand_random_configurations() {
    let robot = shipped_robot();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(20240424);
    for k in 0..1000 {
        let q = random_configuration(&mut rng);
        assert_heads_match_closed_form(&robot, &q, &format!("random configuration {k}: q = {q:?}"));
    }
}

#[test]
fn every_link_pose_follows_its_parent_and_the_heads_point_along_the_boom() {
    let robot = shipped_robot();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    for _ in 0..100 {
        let q = random_configuration(&mut rng);
        let poses = link_poses(&robot, &q);
        let expected = closed_form_heads(&q, L1, A2);
        for (arm, yaw, pitch) in [(Arm::Left, q[1] + FRAC_PI_2, q[2]), (Arm::Right, q[4] - FRAC_PI_2, q[5])] {
            let tip = poses[robot.tips[arm.index()]];
            assert!((tip.translation.vector - expected[arm.index()]).norm() < TOLERANCE_M);
            // the head's x axis is the boom direction: heading yaw, raised by pitch
            let boom = Vector3::new(pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), pitch.sin());
            assert!((tip.rotation * Vector3::x() - boom).norm() < 1e-12, "{} boom axis", arm.name());
            // the pitch axis is 1 m from the yaw axis along the heading, at z = 0
            let arm_link = poses[robot.link_index(&format!("{}_arm", arm.name())).unwrap()];
            let y0 = if arm == Arm::Left { L1 } else { -L1 };
            let pitch_axis = Vector3::new(q[0] + A2 * yaw.cos(), y0 + A2 * yaw.sin(), 0.0);
            assert!((arm_link.translation.vector - pitch_axis).norm() < TOLERANCE_M);
        }
    }
}

/// Relative pose as a function of q, for finite differences.
fn relative(robot: &Robot, q: &[f64]) -> (Vector3<f64>, Rotation3<f64>) {
    let rel = Kinematics::at(robot, q).relative_pose();
    (rel.position, rel.rotation)
}

#[test]
fn relative_jacobian_equals_central_differences_of_the_relative_pose() {
    let robot = shipped_robot();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
    let h = 1e-6;
    for k in 0..200 {
        let q = random_configuration(&mut rng);
        let j_r = Kinematics::at(&robot, &q).relative_jacobian();
        for c in 0..7 {
            let mut plus = q;
            let mut minus = q;
            plus[c] += h;
            minus[c] -= h;
            let (p_plus, r_plus) = relative(&robot, &plus);
            let (p_minus, r_minus) = relative(&robot, &minus);
            // rate of ³p₆, and the relative angular velocity in the left head's frame:
            // R(q + h) ≈ exp([ω 2h]×) R(q − h)
            let linear = (p_plus - p_minus) / (2.0 * h);
            let angular =
                UnitQuaternion::from_rotation_matrix(&(r_plus * r_minus.transpose())).scaled_axis() / (2.0 * h);
            let expected = Vector6::new(linear.x, linear.y, linear.z, angular.x, angular.y, angular.z);
            let got = j_r.column(c).into_owned();
            let error = (got - expected).norm();
            assert!(
                error < 1e-6 * (1.0 + expected.norm()),
                "configuration {k}, column {c} ({}): J_R {got:?}, finite differences {expected:?}",
                robot.dofs[c].name
            );
        }
    }
}

#[test]
fn the_rail_column_of_the_relative_jacobian_is_exactly_zero() {
    let robot = shipped_robot();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    for _ in 0..1000 {
        let q = random_configuration(&mut rng);
        let j_r = Kinematics::at(&robot, &q).relative_jacobian();
        for r in 0..6 {
            assert_eq!(j_r[(r, robot.rail)], 0.0, "row {r} at q = {q:?}");
        }
    }
}

#[test]
fn each_arm_jacobian_moves_only_its_own_head() {
    let robot = shipped_robot();
    let q = [0.3, -0.7, 0.4, 4.4, 0.9, 0.8, 4.2];
    let kin = Kinematics::at(&robot, &q);
    let left = kin.arm_jacobian(Arm::Left);
    let right = kin.arm_jacobian(Arm::Right);
    for c in robot.arm_dofs(Arm::Right) {
        assert!(left.column(c).iter().all(|&v| v == 0.0), "left Jacobian column {c}");
    }
    for c in robot.arm_dofs(Arm::Left) {
        assert!(right.column(c).iter().all(|&v| v == 0.0), "right Jacobian column {c}");
    }
    // the rail moves both heads along +x and turns nothing
    for j in [&left, &right] {
        assert_eq!(j.column(robot.rail).iter().copied().collect::<Vec<_>>(), vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }
}

#[test]
fn both_arms_pointing_ahead_make_the_relative_jacobian_rank_deficient() {
    // q2 = -π/2, q5 = π/2: the two pitch axes lie on one line, so raising both booms
    // together is a rigid motion of the pair and leaves the relative pose unchanged
    let robot = shipped_robot();
    let q = TABLE_2[2];
    let j_r = Kinematics::at(&robot, &q).relative_jacobian();
    let svd = dacr::damped_pseudo_inverse(&j_r, 0.0).unwrap();
    assert!(svd.min_singular_value() < 1e-12, "singular values {:?}", svd.singular_values);
    let mut both_pitches = vec![0.0; 7];
    both_pitches[2] = 1.0;
    both_pitches[5] = 1.0;
    let rate = &j_r * dacr::na::DVector::from_vec(both_pitches);
    assert!(rate.norm() < 1e-12, "common pitch rate moves the relative pose: {rate:?}");
}

/// The closed form of `tests/fixtures/urdf/three_pitch_links.urdf`, written from its comment:
/// L1 = 1.2, yaw to pitch 0.8, pitch to elbow 2, then the boom (q) plus 0.25 m to the
/// head; the carriage 0.3 m above the rail.
fn three_pitch_closed_form(q: &[f64; 9]) -> [Vector3<f64>; 2] {
    let [s, yl, pl, el, bl, yr, pr, er, br] = *q;
    let head = |y0: f64, heading: f64, pitch: f64, elbow: f64, boom: f64| {
        let reach = boom + 0.25;
        let rho = 0.8 + 2.0 * pitch.cos() + reach * (pitch + elbow).cos();
        let z = 0.3 + 2.0 * pitch.sin() + reach * (pitch + elbow).sin();
        Vector3::new(s + rho * heading.cos(), y0 + rho * heading.sin(), z)
    };
    [head(1.2, yl + FRAC_PI_2, pl, el, bl), head(-1.2, yr - FRAC_PI_2, pr, er, br)]
}

#[test]
fn a_urdf_of_other_dimensions_with_a_third_pitch_link_works_the_same_way() {
    let robot = Robot::load(&repo_path("tests/fixtures/urdf/three_pitch_links.urdf"), &RobotNames::default()).unwrap();
    assert_eq!(
        robot.dof_names(),
        "rail,left_yaw,left_pitch,left_elbow,left_boom,right_yaw,right_pitch,right_elbow,right_boom"
    );
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for _ in 0..200 {
        let q: [f64; 9] = std::array::from_fn(|i| match i {
            0 => rng.random_range(-1.0..4.0),
            4 | 8 => rng.random_range(2.5..3.5),
            _ => rng.random_range(-1.5..1.5),
        });
        let expected = three_pitch_closed_form(&q);
        let kin = Kinematics::at(&robot, &q);
        for arm in Arm::BOTH {
            let error = (kin.heads[arm.index()].translation.vector - expected[arm.index()]).norm();
            assert!(error < TOLERANCE_M, "{} head off by {error:e} m at {q:?}", arm.name());
        }
        let j_r = kin.relative_jacobian();
        assert_eq!(j_r.ncols(), 9);
        assert!(j_r.column(robot.rail).iter().all(|&v| v == 0.0));
    }
}

#[test]
fn a_longer_boom_and_other_limits_in_the_urdf_are_taken_as_they_are() {
    // the shipped URDF with the yaw-to-pitch link 1.5 m long and the boom range moved
    let text = std::fs::read_to_string(repo_path("urdf/dacr.urdf"))
        .unwrap()
        .replace(r#"<origin xyz="1 0 0" rpy="0 0 0"/>"#, r#"<origin xyz="1.5 0 0" rpy="0 0 0"/>"#)
        .replace(r#"lower="4.08" upper="4.88""#, r#"lower="5" upper="7""#);
    let robot = Robot::from_urdf_str(&text, std::path::Path::new("long_boom.urdf"), &RobotNames::default()).unwrap();
    let boom = &robot.dofs[robot.dof_index("left_boom").unwrap()];
    assert_eq!((boom.limits.lower, boom.limits.upper), (5.0, 7.0));
    let q = [0.5, -0.4, 0.3, 6.5, 0.6, 0.2, 5.5];
    let expected = closed_form_heads(&q, L1, 1.5);
    let heads = head_poses(&robot, &q);
    for arm in Arm::BOTH {
        assert!((heads[arm.index()].translation.vector - expected[arm.index()]).norm() < TOLERANCE_M);
    }
}
