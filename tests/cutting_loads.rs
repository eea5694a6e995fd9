//! Cutting loads in the physics: each pick's force from its chip and the rock it is in,
//! the loads on the cutter heads as external forces in rapier, the joint efforts they
//! call for against the URDF's limits, and what the runs report. Values are worked out
//! here independently of the code under test.

mod common;

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::Path;

use common::{run_and_summarise, scenario_model};
use dacr::na::{Rotation3, Translation3, Vector6};
use dacr::scenario::Scenario;
use dacr::scenario::cutter::{CutterSpec, PickSpec};
use dacr::sim::Outcome;
use dacr::sim::cutter::{Cutter, drum_load};
use dacr::sim::loads::RockSurface;
use dacr::sim::model::Model;
use dacr::sim::plant::{Command, Plant};
use dacr::sim::rock::Face;
use dacr::{Arm, Kinematics, Pose};

/// A model from inline RON.
fn inline(text: &str) -> Model {
    let file = Scenario::from_ron_str(text, Path::new("inline.ron"), &[]).expect("the inline scenario reads");
    Model::build(&file).expect("the inline scenario builds")
}

#[test]
fn one_pick_takes_the_calibrated_force_of_its_chip_in_the_stratum_it_is_in() {
    // a coal face at x = 5 with a hard band (60 MPa, 5.8 MPa) for z in [1, 2]
    let model = inline(
        "(laneway: (shape: Rectangular, width: 16.0, wall_height: 8.0, floor: -1.9, face: 5.0),
          rock: (layers: [(z: (1.0, 2.0), material: HardBand)]))",
    );
    let rock = model.rock.as_ref().expect("a rock");
    let face = Face::new(&rock.model);
    let surface = RockSurface::new(&rock.model, &face);
    let one = CutterSpec {
        picks: PickSpec { lateral: 1, starts: 1, end: 0, ..PickSpec::default() },
        ..CutterSpec::default()
    };
    let cutter = Cutter::new(&one, 1.0).unwrap();
    // the drum's axis along +x, its front 0.5 m into the face; the pick turned to face the swing (+y)
    let spin = FRAC_PI_2 - cutter.layout().picks()[0].phase;
    let (omega, radius, swing) = (46.0 * TAU / 60.0, 0.5, 0.02);
    for (rock_name, z, (ucs, tensile)) in [("coal", 0.5, (15e6, 1.3e6)), ("hard band", 1.5, (60e6, 5.8e6))] {
        let pose = Pose::from_parts(Translation3::new(5.0, 0.0, z), Rotation3::from_euler_angles(0.0, FRAC_PI_2, 0.0));
        let load = drum_load(&cutter, &pose, [0.0, swing, 0.0], [0.0; 3], spin, &surface);
        // alone on its line the pick takes a whole turn's feed: d = v · 60 / 46 (26 mm, well within the 160 kW drive)
        let depth = swing * 60.0 / 46.0;
        // the calibrated model (docs/cutting.md): (σc d 0.026 + ½ · 4π sin²(θ/2 + ψ) / cos(θ/2 + ψ) · σt d²),
        // θ/2 + ψ = 50°, times min(1, s / 6d) with s the 0.07 m line spacing; FN = FC
        let chip = 0.5 * 4.0 * PI * 50f64.to_radians().sin().powi(2) / 50f64.to_radians().cos();
        let fc = (ucs * depth * 0.026 + chip * tensile * depth * depth) * (0.07 / (6.0 * depth)).min(1.0);
        let speed = swing.hypot(omega * radius);
        let expected = [0.0, -fc * swing / speed - fc, -fc * omega * radius / speed];
        assert_eq!(load.picks_cutting, 1, "{rock_name}: the pick cuts");
        assert!((load.mean_depth - depth).abs() < 1e-12, "{rock_name}: chip {} m ≠ {depth} m", load.mean_depth);
        for (k, (got, want)) in load.force.iter().zip(expected).enumerate() {
            assert!((got - want).abs() < 1e-9 * fc, "{rock_name}: force[{k}] = {got} N, the model gives {want} N");
        }
    }
}

#[test]
fn a_constant_force_on_a_head_held_still_gives_joint_efforts_of_minus_j_transpose_f() {
    // the rail held by its servo at 0.5 m, the arms held still by their velocity servos
    let model = inline(
        "(mode: Mode2, rail_speed: 0.0, duration: 3.0, loads: true,
          initial: (rail: 0.5, joints: [-0.8, 0.5, 4.4, 0.8, 0.4, 4.5]))",
    );
    let mut plant = Plant::new(&model).unwrap();
    let hold = Command { q_dot: vec![0.0; 7], rail_position: 0.5 };
    plant.apply(&hold);
    let settle = |plant: &mut Plant| {
        for _ in 0..100 {
            plant.drive_rail(0.5, 0.0);
            plant.step().unwrap();
        }
        plant.efforts().to_vec()
    };
    let unloaded = settle(&mut plant);

    // a known wrench at the left head's centre
    let q = plant.read().q;
    let kin = Kinematics::at(&model.robot, &q);
    let centre = kin.heads[0].translation.vector;
    let (force, torque) = ([-20e3, 8e3, 15e3], [2e3, -3e3, 1e3]);
    plant.set_link_load(model.robot.tips[0], force, torque, centre.into());
    let loaded = settle(&mut plant);

    // held still, the drives balance it: τ = −Jᵀ [F; M], J the left arm's Jacobian at its head
    let wrench = Vector6::new(force[0], force[1], force[2], torque[0], torque[1], torque[2]);
    let expected = -(kin.arm_jacobian(Arm::Left).transpose() * wrench);
    let largest = expected.amax();
    for (d, dof) in model.robot.dofs.iter().enumerate() {
        let got = loaded[d] - unloaded[d];
        let tolerance = 0.01 * expected[d].abs().max(0.01 * largest);
        assert!(
            (got - expected[d]).abs() <= tolerance,
            "{}: the drive took {got:.1} more, −JᵀF is {:.1} (1 %: {tolerance:.1})",
            dof.name,
            expected[d]
        );
    }
    // the right arm's drives do not feel a load on the left head
    assert!(
        expected[4].abs() < 1e-9 && expected[5].abs() < 1e-9 && expected[6].abs() < 1e-9,
        "J_L has no right columns"
    );
}

/// A joint held on its range stop read its drive's full force (the momentum balance takes
/// the stop's reaction in with the motor's) and was counted at its effort limit.
#[test]
fn a_joint_held_on_its_range_stop_is_not_at_its_effort_limit_and_an_overpowered_drive_still_is() {
    use common::closed_form_heads;
    use dacr::sim::loads::{Loads, Overload};
    use dacr::sim::plant::RESTING_TOLERANCE;
    // the rail held at 0.5 m; the left arm 0.02 rad above its pitch stop (0, level), the
    // right arm turned out to q5 = 0.8 rad
    let model = inline(
        "(mode: Mode2, rail_speed: 0.0, duration: 3.0, loads: true,
          initial: (rail: 0.5, joints: [-0.8, 0.02, 4.4, 0.8, 0.4, 4.5]))",
    );
    let dof = |name: &str| model.robot.dofs.iter().position(|d| d.name == name).unwrap();
    let (pitch, yaw) = (dof("left_pitch"), dof("right_yaw"));
    let limit = |d: usize| model.robot.dofs[d].limits.effort;
    assert_eq!((limit(pitch), limit(yaw)), (450e3, 300e3), "urdf/dacr.urdf's effort limits");
    let (tip_left, tip_right) = (model.robot.tips[0], model.robot.tips[1]);

    // the left pitch driven down at 0.1 rad/s: onto its stop in 0.2 s, and held against it
    let mut plant = Plant::new(&model).unwrap();
    let mut q_dot = vec![0.0; 7];
    q_dot[pitch] = -0.1;
    plant.apply(&Command { q_dot, rail_position: 0.5 });
    let mut loads = Loads::new(&model);
    let dt = model.physics_step;
    let step = |plant: &mut Plant, loads: &mut Loads, k: usize| {
        plant.drive_rail(0.5, 0.0);
        plant.step().unwrap();
        loads.record((k + 1) as f64 * dt, dt, plant.efforts(), plant.resting());
        if (k + 1).is_multiple_of(model.substeps) {
            loads.end_control_step();
        }
    };
    for k in 0..30 {
        step(&mut plant, &mut loads, k);
    }
    let q = plant.read().q;
    assert!(q[pitch].abs() <= RESTING_TOLERANCE, "the left pitch on its stop at 0.3 s: {} rad", q[pitch]);

    // then, for 0.3 s, 120 kN down on the left head: with the boom level its lever about the
    // pitch axis is a3 = 4.4 m, 528 kN·m (and the arm's weight) against a 450 kN·m drive,
    // which alone could not hold it; and 100 kN across the right boom, along the yaw's
    // turn: its lever ρ = a2 + a6 cos q6, 1 + 4.5 cos 0.4 = 5.14 m, 514 kN·m against 300
    let heads = closed_form_heads(&q.clone().try_into().unwrap(), 1.0, 1.0);
    let (down, across) = (120e3, 100e3);
    assert!(down * q[3] > limit(pitch), "the stop must carry part of it");
    let rho = 1.0 + q[6] * q[5].cos();
    assert!(across * rho > 1.5 * limit(yaw), "the yaw drive is overpowered");
    let theta = q[yaw] - std::f64::consts::FRAC_PI_2;
    let turn = [-theta.sin() * across, theta.cos() * across, 0.0];
    plant.set_link_load(tip_left, [0.0, 0.0, -down], [0.0; 3], heads[0].into());
    plant.set_link_load(tip_right, turn, [0.0; 3], heads[1].into());
    let (mut clamped, mut resting) = (0, 0);
    for k in 30..60 {
        step(&mut plant, &mut loads, k);
        let (q, effort) = (plant.read().q, plant.efforts()[pitch]);
        // the limit is soft: the load presses the joint past it by about half a milliradian
        let on_stop = q[pitch] <= RESTING_TOLERANCE && q[pitch] > -1e-3;
        assert!(on_stop, "step {k}: the left pitch stays on its stop, {} rad", q[pitch]);
        // what the drive and the stop hold together reads the drive's clamp: counted as at the
        // limit before resting joints were told apart
        clamped += usize::from(effort.abs() >= 0.999 * limit(pitch));
        resting += usize::from(plant.resting()[pitch]);
        assert!(!plant.resting()[yaw], "step {k}: the right yaw is nowhere near a stop");
    }
    assert_eq!(clamped, 30, "the left pitch reads its drive's clamp at every loaded step");
    assert_eq!(resting, 30, "the left pitch rests on its stop at every loaded step");

    let report = loads.finish();
    let at_limit = |d: usize| report.events.iter().filter(|e| e.what == Overload::Effort { dof: d }).count();
    assert_eq!(at_limit(pitch), 0, "no effort_limit episode for the left pitch: {:?}", report.events);
    assert_eq!(report.joints[pitch].steps_at_limit, 0);
    assert!(report.joints[pitch].steps_resting >= 30, "{:?}", report.joints[pitch]);
    assert!(
        report.joints[pitch].peak_effort < limit(pitch),
        "its peak is the unloaded steps': {:?}",
        report.joints[pitch]
    );
    assert_eq!(at_limit(yaw), 1, "the right yaw at its limit is one episode: {:?}", report.events);
    assert!(report.joints[yaw].steps_at_limit > 20, "{:?}", report.joints[yaw]);
}

/// A pitch planned to hold on its stop was commanded a few µrad/s either way by the
/// solver's noise, and its load counted at every other control step (the shipped plan's
/// right pitch near 1241 s): a command is read over the control period it holds for.
#[test]
fn a_joint_on_its_stop_rests_under_a_hold_commanded_in_noise_and_leaves_it_when_asked() {
    use dacr::sim::plant::RESTING_TOLERANCE;
    let model = inline(
        "(mode: Mode2, rail_speed: 0.0, duration: 3.0, loads: true,
          initial: (rail: 0.5, joints: [-0.8, 0.02, 4.4, 0.8, 0.4, 4.5]))",
    );
    let pitch = model.robot.dofs.iter().position(|d| d.name == "left_pitch").unwrap();
    let period = model.control_period;
    let mut plant = Plant::new(&model).unwrap();
    let drive = |plant: &mut Plant, rate: f64, steps: usize| {
        let mut q_dot = vec![0.0; 7];
        q_dot[pitch] = rate;
        plant.apply(&Command { q_dot, rail_position: 0.5 });
        (0..steps)
            .map(|_| {
                plant.drive_rail(0.5, 0.0);
                plant.step().unwrap();
                plant.resting()[pitch]
            })
            .collect::<Vec<bool>>()
    };
    // onto the stop at 0.1 rad/s (in 0.2 s; driven so for 0.3 s), the arm's weight then
    // pressing it down
    drive(&mut plant, -0.1, 3 * model.substeps);
    assert!(plant.read().q[pitch].abs() <= RESTING_TOLERANCE, "on the stop: {}", plant.read().q[pitch]);
    // a hold in noise: 3 µrad/s into the range aims 0.3 µrad off the stop over the period,
    // far inside the tolerance (0.1 mrad)
    assert!(3e-6 * period < RESTING_TOLERANCE);
    assert!(drive(&mut plant, 3e-6, model.substeps).iter().all(|&r| r), "a hold rests on the stop");
    // asked off it at 5 mrad/s, 0.5 mrad over the period: the drive lifts the arm itself
    assert!(5e-3 * period > 2.0 * RESTING_TOLERANCE);
    let leaving = drive(&mut plant, 5e-3, model.substeps);
    assert!(leaving.iter().all(|&r| !r), "asked to leave, the drive carries its load: {leaving:?}");
}

#[test]
fn in_air_no_load_acts_and_mode2_moves_as_it_does_without_loads() {
    // mode2.ron: the face out of the drums' reach; loads on, and as shipped (off)
    let with = scenario_model("mode2.ron", &["loads=true"]);
    let without = scenario_model("mode2.ron", &[]);
    let (run, summary) = run_and_summarise(&with);
    let (bare, bare_summary) = run_and_summarise(&without);
    let loads = run.loads.as_ref().expect("mode2.ron has a rock, and loads are on");
    for (arm, h) in loads.heads.iter().enumerate() {
        assert_eq!((h.drive_energy, h.peak_force, h.cutting_steps), (0.0, 0.0, 0), "head {arm}: in air, no load");
    }
    assert!(loads.samples.iter().all(|s| s.heads.iter().all(|h| h.force == [0.0; 3] && h.picks_in_contact == 0)));
    assert!(bare.loads.is_none(), "loads off: no loads stage");

    // the same motion, the same monitor, the same summary but for the loads block
    assert_eq!(run.samples, bare.samples, "every control sample is the same");
    assert_eq!(run.monitor.events, bare.monitor.events, "the same events");
    let mut json = serde_json::to_value(&summary).unwrap();
    json.as_object_mut().unwrap().remove("loads");
    let mut bare_json = serde_json::to_value(&bare_summary).unwrap();
    assert_eq!(bare_json.as_object_mut().unwrap().remove("loads"), None, "no loads block when off");
    // the rates are judged against the drives only where the loads ran
    let within = |json: &mut serde_json::Value| json["cutting"].as_object_mut().unwrap().remove("rates_within_limits");
    assert_eq!(within(&mut json), Some(serde_json::Value::Bool(true)), "loads on, nothing overloaded");
    assert_eq!(within(&mut bare_json), Some(serde_json::Value::Null), "loads off: not judged");
    assert_eq!(json, bare_json, "summary.json but the loads block");
    let (a, b) =
        (dacr::output::files::timeseries_csv(&with, &run), dacr::output::files::timeseries_csv(&without, &bare));
    for (k, (line, bare_line)) in a.lines().zip(b.lines()).enumerate() {
        assert!(line.starts_with(bare_line), "timeseries.csv line {k}: the existing columns are unchanged");
    }
}

#[test]
fn the_same_seed_gives_byte_identical_outputs_with_loads() {
    let model = scenario_model("mode2_cutting.ron", &[]);
    let outputs = || {
        let (run, summary) = run_and_summarise(&model);
        (
            dacr::output::files::timeseries_csv(&model, &run),
            dacr::output::files::events_csv(&model, &run),
            serde_json::to_string_pretty(&summary).unwrap(),
        )
    };
    let (first, second) = (outputs(), outputs());
    assert!(first.0.contains("left.power_w"), "the load columns are written");
    assert_eq!(first, second, "two runs of mode2_cutting.ron");
}

#[test]
fn the_paper_speed_into_coal_overloads_the_drives() {
    // Table 2 at the paper's speed: the heads swing at up to about 0.8 m/s, several times
    // the 0.1 m/s a 160 kW drum takes in coal sumped 0.5 m (feed_speed_for_power)
    let model = scenario_model("mode2_cutting.ron", &[]);
    let rock = model.rock.as_ref().unwrap();
    let cutter = &rock.drums[0].as_ref().unwrap().cutter;
    let coal = dacr::sim::cutter::feed_speed_for_power(cutter, (15e6, 1.3e6), 0.5).unwrap();
    assert!((0.08..0.15).contains(&coal), "coal, 0.5 m sump: {coal} m/s at 160 kW");
    let (run, summary) = run_and_summarise(&model);
    let loads = summary.loads.as_ref().unwrap();
    for (arm, h) in loads.heads.iter().enumerate() {
        assert!(h.mean_feed_speed_m_s > 2.0 * coal, "head {arm}: it cut at {} m/s", h.mean_feed_speed_m_s);
        assert!(h.peak_demanded_power_w > h.drive_power_w, "head {arm}: the picks demand more than the drive");
        assert!(h.overload_steps > 0 && loads.drive_overload_count > 0, "head {arm}: drive overloads are events");
        assert!((h.peak_power_w - h.drive_power_w).abs() < 1e-6 * h.drive_power_w, "head {arm}: capped at 160 kW");
    }
    let events = dacr::output::files::events_csv(&model, &run);
    assert!(events.lines().any(|l| l.contains(",drive_overload,load,left_cutter,")), "events.csv lists them");
    assert_eq!(loads.overload_count, loads.drive_overload_count + loads.effort_limit_count);
}

/// The hard band: (relative run, joint-space run) with their summaries.
fn hard_band() -> [(Model, dacr::sim::Run, dacr::output::summary::Summary); 2] {
    ["controller.law=Relative", "controller.law=JointSpace"].map(|law| {
        let model = scenario_model("hard_band.ron", &[law]);
        let (run, summary) = run_and_summarise(&model);
        (model, run, summary)
    })
}

#[test]
fn the_hard_band_overloads_both_arms_and_only_the_relative_law_keeps_the_heads_apart() {
    let [(model, relative, rel), (_, joint, js)] = hard_band();
    let (rl, jl) = (rel.loads.as_ref().unwrap(), js.loads.as_ref().unwrap());
    assert_eq!((rl.controller.as_str(), jl.controller.as_str()), ("relative", "joint_space"));
    // the right arm stands at its first point through the sump and its start offset
    let right_starts = model.reference.sump_time() + model.reference.arms[1].start_offset;

    // at a sixth of the arms' fastest speed the band's picks demand several times the
    // drives' power, and the yaws reach their effort limits
    for (law, l) in [("relative", rl), ("joint space", jl)] {
        for (side, head) in ["left", "right"].iter().zip(&l.heads) {
            assert!(head.overload_steps > 0, "{law}: the {side} drive overloads");
            let [weakest, strongest] = head.ucs_range_mpa.expect("it cut");
            assert_eq!((weakest, strongest), (15.0, 60.0), "{law}: the {side} head cut coal and the band");
        }
        let left = &l.heads[0];
        assert!(left.peak_demanded_power_w > 3.0 * left.drive_power_w, "{law}: {} W", left.peak_demanded_power_w);
        for yaw in ["left_yaw", "right_yaw"] {
            assert!(l.joints[yaw].steps_at_limit > 0, "{law}: {yaw} reaches its effort limit");
        }
        assert!(l.overload_count > 0, "{law}: overloads are events");
    }

    // before the right arm starts its plan stands still. The joint-space law holds it there
    // (no relative feedback); the relative law moves it, to hold the relative pose the left
    // arm loses under its load
    let before = |run: &dacr::sim::Run| {
        let samples: Vec<_> = run.samples.iter().filter(|s| s.t < right_starts).collect();
        let off = |d: usize| samples.iter().map(|s| (s.q[d] - s.q_desired[d]).abs()).fold(0.0, f64::max);
        (off(4), off(5))
    };
    let ((rel_yaw, rel_pitch), (js_yaw, js_pitch)) = (before(&relative), before(&joint));
    assert!(rel_yaw > 1e-4 && rel_pitch > 1e-4, "relative: the standing right arm strays {rel_yaw}, {rel_pitch} rad");
    assert!(js_yaw < 1e-4 && js_pitch < 1e-4, "joint space: the right arm holds its plan to {js_yaw}, {js_pitch} rad");

    // both run to the end with the heads metres behind their plans; the joint-space heads
    // meet once the right one comes up through the overlap, the relative law keeps them
    // apart, within the arm–arm clearance
    for (law, run, s) in [("relative", &relative, &rel), ("joint space", &joint, &js)] {
        assert!(matches!(run.outcome, Outcome::Completed), "{law}: {:?}", run.outcome);
        let deviation = s.loads.as_ref().unwrap().max_head_deviation_m;
        assert!(
            deviation.iter().all(|&d| d > 0.5) && deviation[0] > 1.0,
            "{law}: heads {deviation:?} m off their plans"
        );
    }
    let first = js.first_collision.as_ref().expect("joint space: the heads meet");
    assert_eq!((first.link.as_str(), first.other.as_str()), ("left_cutter", "right_cutter"));
    assert!(first.time_s > right_starts, "joint space: after the right arm has started, at {} s", first.time_s);
    assert_eq!(rel.collision_count, 0, "relative: {:?}", rel.first_collision);
    let closest = rel.min_arm_arm_distance_m.unwrap();
    assert!(closest < rel.clearance_arm_arm_m && rel.proximity_count > 0, "relative: {closest} m at the closest");

    // without the loads the same cycle keeps the heads apart under either law
    for law in ["controller.law=Relative", "controller.law=JointSpace"] {
        let model = scenario_model("hard_band.ron", &[law, "loads=false"]);
        let (_, summary) = run_and_summarise(&model);
        assert_eq!(summary.collision_count, 0, "{law} without loads: {:?}", summary.first_collision);
        assert!(summary.max_relative_error_after_step_100_m.is_some_and(|e| e < 0.01), "{law} without loads");
    }
}

#[test]
fn the_joint_space_law_commands_the_plans_rate_plus_its_position_loop() {
    let file = Scenario::from_ron_str(
        "(initial: (joints: None), controller: (law: JointSpace, joint_gain: 2.0))",
        Path::new("inline.ron"),
        &[],
    )
    .unwrap();
    let model = Model::build(&file).unwrap();
    let (t, dt) = (5.0, model.control_period);
    let (now, next) = (model.reference.at(t), model.reference.at(t + dt));
    // 10 mrad behind the plan on the left pitch
    let mut q = now.q.clone();
    q[2] -= 0.01;
    let state = dacr::sim::plant::JointState { t, q, q_dot: now.q_dot.clone() };
    let step = dacr::sim::controller::command(&model, &state, t).unwrap();
    for d in 1..7 {
        let behind = if d == 2 { 0.01 } else { 0.0 };
        let expected = (next.q[d] - now.q[d]) / dt + 2.0 * behind;
        let got = step.command.q_dot[d] / step.rate_scale;
        assert!((got - expected).abs() < 1e-9, "joint {d}: {got} rad/s, the law gives {expected}");
    }
}

#[test]
fn a_joint_gain_out_of_range_is_refused_with_its_file_and_field() {
    for gain in ["-1.0", "11.0"] {
        let text = format!("(controller: (law: JointSpace, joint_gain: {gain}))");
        let file = Scenario::from_ron_str(&text, Path::new("bad.ron"), &[]).unwrap();
        let message = Model::build(&file).unwrap_err().to_string();
        assert!(message.contains("bad.ron") && message.contains("controller.joint_gain"), "gain {gain}: {message}");
    }
}
