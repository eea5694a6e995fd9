//! The relative controller driving the physics through the paper's S-shaped cycle:
//! the targets of the paper's Sec. 5.3, held against the physics.

mod common;

use common::{run_and_summarise, scenario_model};
use dacr::sim::Outcome;

/// The paper's Table 3: joint RMSE after the tracking stabilises (rad, m).
const TABLE_3: [(&str, f64); 6] =
    [("q2", 0.0032), ("q3", 0.0149), ("a3", 0.0136), ("q5", 0.0053), ("q6", 0.0127), ("a6", 0.0125)];

#[test]
fn mode2_converges_within_100_steps_and_stays_within_2_cm() {
    let model = scenario_model("mode2.ron", &[]);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(summary.control_steps, 460);
    // one physics step a control step: the file's 0.1 s, its converged step (below)
    assert_eq!(summary.physics_steps, 460);
    let k = summary.convergence_step.expect("mode 2 converges");
    assert!(k <= 100, "converged only at control step {k}");
    for s in &run.samples[100..] {
        assert!(s.position_error < 0.02, "step {}: |e_p| = {:.4} m", s.step, s.position_error);
    }
    // the start is 5.78 m of relative-position error away, as documented
    assert!((run.samples[0].position_error - 5.78).abs() < 0.01, "{}", run.samples[0].position_error);
}

#[test]
fn with_the_null_space_term_every_joint_rmse_is_below_table_3() {
    let model = scenario_model("mode2.ron", &[]);
    let (_, summary) = run_and_summarise(&model);
    assert_eq!(summary.null_space, "track_plan");
    for (joint, paper) in TABLE_3 {
        let ours = summary.joint_rmse[joint];
        assert!(ours < paper, "{joint}: RMSE {ours:.5} is not below the paper's {paper}");
    }
}

#[test]
fn the_pure_minimum_norm_run_completes_without_nan_and_reports_worse_figures() {
    let tracked = run_and_summarise(&scenario_model("mode2.ron", &[])).1;
    let model = scenario_model("mode2.ron", &["controller.null_space=MinimumNorm"]);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(summary.null_space, "minimum_norm");
    for s in &run.samples {
        assert!(s.q.iter().chain(&s.q_dot_command).all(|v| v.is_finite()), "non-finite value at step {}", s.step);
    }
    // without the null-space term the joints drift along the directions J_R cannot see
    let worse = TABLE_3.iter().filter(|(j, _)| summary.joint_rmse[*j] > tracked.joint_rmse[*j]).count();
    assert_eq!(worse, 6, "minimum norm {:?} vs tracked {:?}", summary.joint_rmse, tracked.joint_rmse);
}

#[test]
fn mode1_holds_the_rail_and_converges_likewise() {
    let model = scenario_model("mode1.ron", &[]);
    let (run, summary) = run_and_summarise(&model);
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(summary.mode, "mode1");
    assert!(summary.convergence_step.is_some_and(|k| k <= 100), "{:?}", summary.convergence_step);
    assert!(summary.max_relative_error_after_step_100_m.unwrap() < 0.02);
    let rail = model.robot.rail;
    for s in &run.samples {
        assert!(s.q[rail].abs() < 1e-3, "step {}: the locked rail is at {} m", s.step, s.q[rail]);
    }
}

#[test]
fn the_rail_advances_at_v_in_mode2() {
    let model = scenario_model("mode2.ron", &[]);
    let (run, _) = run_and_summarise(&model);
    let rail = model.robot.rail;
    for s in run.samples.iter().step_by(50) {
        let planned = 0.02 * s.t;
        assert!((s.q[rail] - planned).abs() < 5e-4, "t = {}: rail at {} m, planned {planned} m", s.t, s.q[rail]);
    }
}

fn relative_change(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

#[test]
fn halving_the_physics_step_changes_convergence_by_at_most_2_steps_and_rmse_by_under_10_percent() {
    let coarse = run_and_summarise(&scenario_model("mode2.ron", &[])).1;
    let fine = run_and_summarise(&scenario_model("mode2.ron", &["physics_step=0.05"])).1;
    let (a, b) = (coarse.convergence_step.unwrap(), fine.convergence_step.unwrap());
    assert!(a.abs_diff(b) <= 2, "convergence at step {a} with 100 ms, {b} with 50 ms");
    for (joint, _) in TABLE_3 {
        let change = relative_change(coarse.joint_rmse[joint], fine.joint_rmse[joint]);
        assert!(change < 0.10, "{joint}: RMSE changes by {:.1} % when the step is halved", change * 100.0);
    }
}

/// The convergence criterion for a scenario's physics step: every figure within 2 % of
/// the 1 ms run's, or within 1 mm (lengths) / 1 mrad (angles).
#[test]
fn the_shipped_physics_step_agrees_with_a_1_ms_step_within_2_percent_or_1_mm_and_1_mrad() {
    let coarse = run_and_summarise(&scenario_model("mode2.ron", &[])).1;
    let fine = run_and_summarise(&scenario_model("mode2.ron", &["physics_step=0.001"])).1;
    assert_eq!((coarse.physics_step_s, fine.physics_steps), (0.1, 46_000));
    let (a, b) = (coarse.convergence_step.unwrap(), fine.convergence_step.unwrap());
    assert!(a.abs_diff(b) <= 1, "convergence at step {a} with 100 ms, {b} with 1 ms");
    let figures = |s: &dacr::output::summary::Summary| {
        let mut m: Vec<(String, f64)> = s.joint_rmse.iter().map(|(k, v)| (k.clone(), *v)).collect();
        m.push(("max |e_p| after step 100".into(), s.max_relative_error_after_step_100_m.unwrap()));
        m.push(("max rotation error after step 100".into(), s.max_rotation_error_after_step_100_rad.unwrap()));
        m.push(("min arm-arm".into(), s.min_arm_arm_distance_m.unwrap()));
        m.push(("min arm-wall".into(), s.min_arm_wall_distance_m.unwrap()));
        m.push(("min arm-platform".into(), s.min_arm_platform_distance_m.unwrap()));
        m
    };
    for ((name, a), (_, b)) in figures(&coarse).into_iter().zip(figures(&fine)) {
        let change = relative_change(a, b);
        assert!(
            change < 0.02 || (a - b).abs() < 1e-3,
            "{name}: {a:.6} at 100 ms vs {b:.6} at 1 ms ({:.2} %)",
            change * 100.0
        );
    }
}

#[test]
fn the_plain_euler_form_of_eq_10_tracks_worse_than_the_midpoint_form() {
    let midpoint = run_and_summarise(&scenario_model("mode2.ron", &[])).1;
    let euler = run_and_summarise(&scenario_model("mode2.ron", &["controller.jacobian_at=Start"])).1;
    assert_eq!(euler.jacobian_at, "start");
    let (m, e) =
        (midpoint.max_relative_error_after_step_100_m.unwrap(), euler.max_relative_error_after_step_100_m.unwrap());
    assert!(e > 2.0 * m, "Euler {e:.4} m vs midpoint {m:.4} m");
}
