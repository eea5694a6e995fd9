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
fn one_pick_takes_the_evans_force_of_its_chip_in_the_stratum_it_is_in() {
    // a coal face at x = 5 with a hard band (60 MPa, 5.8 MPa) for z in [1, 2]
    let model = inline(
        "(laneway: (shape: Rectangular, width: 16.0, wall_height: 8.0, floor: -1.9, face: 5.0),
          rock: (layers: [(z: (1.0, 2.0), material: HardBand)]))",
    );
    let rock = model.rock.as_ref().expect("a rock");
    let face = Face::new(&rock.model);
    let surface = RockSurface { model: &rock.model, face: &face };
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
        // Evans (1984): FC = 16 π σt² d² / (σc cos²(θ/2)), θ = 80°; the mean is half the peak; FN = FC
        let fc = 0.5 * 16.0 * PI * tensile * tensile * depth * depth / (ucs * 40f64.to_radians().cos().powi(2));
        let speed = swing.hypot(omega * radius);
        let expected = [0.0, -fc * swing / speed - fc, -fc * omega * radius / speed];
        assert_eq!(load.picks_cutting, 1, "{rock_name}: the pick cuts");
        assert!((load.mean_depth - depth).abs() < 1e-12, "{rock_name}: chip {} m ≠ {depth} m", load.mean_depth);
        for (k, (got, want)) in load.force.iter().zip(expected).enumerate() {
            assert!((got - want).abs() < 1e-9 * fc, "{rock_name}: force[{k}] = {got} N, Evans gives {want} N");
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
    assert_eq!(json, bare_json, "summary.json but the loads block");
    let (a, b) = (dacr::sim::outputs::timeseries_csv(&with, &run), dacr::sim::outputs::timeseries_csv(&without, &bare));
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
            dacr::sim::outputs::timeseries_csv(&model, &run),
            dacr::sim::outputs::events_csv(&model, &run),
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
    let events = dacr::sim::outputs::events_csv(&model, &run);
    assert!(events.lines().any(|l| l.contains(",drive_overload,load,left_cutter,")), "events.csv lists them");
    assert_eq!(loads.overload_count, loads.drive_overload_count + loads.effort_limit_count);
}

#[test]
fn the_model_specific_energy_scales_with_rock_strength_as_evans_predicts() {
    // Evans: SE ∝ C ∝ σt² / σc at the same feed: hard band over coal = (5.8² / 60) / (1.3² / 15)
    let model = scenario_model("hard_band.ron", &[]);
    let (_, summary) = run_and_summarise(&model);
    let left = &summary.loads.as_ref().unwrap().heads[0];
    let (band, coal) = (left.model_specific_energy_mj_m3["hard band"], left.model_specific_energy_mj_m3["coal"]);
    let evans = (5.8f64.powi(2) / 60.0) / (1.3f64.powi(2) / 15.0);
    assert!((band / coal - evans).abs() < 1e-9 * evans, "hard band / coal SE = {}, Evans {evans}", band / coal);
}

/// The hard band: (relative run, joint-space run) with their summaries.
fn hard_band() -> [(Model, dacr::sim::Run, dacr::sim::summary::Summary); 2] {
    ["controller.law=Relative", "controller.law=JointSpace"].map(|law| {
        let model = scenario_model("hard_band.ron", &[law]);
        let (run, summary) = run_and_summarise(&model);
        (model, run, summary)
    })
}

#[test]
fn over_a_pass_the_drive_and_the_arms_do_the_picks_work() {
    // the work of every pick force along its tip's path is the drive's (the spin) plus the
    // arms' (the feed): −Σ F_i·u_i = P + (−F·v − M·ω), the rapier body's v and ω
    for (model, _, summary) in hard_band() {
        let loads = summary.loads.as_ref().unwrap();
        for (arm, h) in loads.heads.iter().enumerate() {
            assert!(h.pick_work_j > 1e5, "{}: head {arm} cut ({} J)", model.name, h.pick_work_j);
            let balance = h.drive_energy_j + h.feed_work_j;
            assert!(
                (balance - h.pick_work_j).abs() < 0.02 * h.pick_work_j,
                "{} {}: head {arm}: drive {} J + feed {} J ≠ picks' work {} J",
                model.name,
                loads.controller,
                h.drive_energy_j,
                h.feed_work_j,
                h.pick_work_j
            );
            // the spin does the most of it: the tips move at 2.4 m/s, the drum at under 0.5 m/s
            assert!(h.drive_energy_j > 0.75 * h.pick_work_j, "{}: head {arm}: the drive's share", model.name);
        }
    }
}

#[test]
fn the_hard_band_overloads_the_arm_that_meets_it_and_under_load_neither_law_keeps_the_heads_apart() {
    let [(_, relative, rel), (_, joint, js)] = hard_band();
    let (rl, jl) = (rel.loads.as_ref().unwrap(), js.loads.as_ref().unwrap());
    assert_eq!((rl.controller, jl.controller), ("relative", "joint_space"));

    // only the left head meets the band: it overloads more, and its picks demand more
    for (law, l) in [("relative", rl), ("joint space", jl)] {
        let (left, right) = (&l.heads[0], &l.heads[1]);
        assert!(
            left.overload_steps > right.overload_steps,
            "{law}: left {} vs right {} overloaded steps",
            left.overload_steps,
            right.overload_steps
        );
        assert!(left.peak_demanded_power_w > right.peak_demanded_power_w, "{law}: the band demands more");
        assert!(
            left.peak_demanded_power_w > 3.0 * left.drive_power_w,
            "{law}: in the band the left picks demand {} W",
            left.peak_demanded_power_w
        );
        assert!(l.joints["left_yaw"].steps_at_limit > 0, "{law}: the left yaw drive reaches its effort limit");
        assert!(l.overload_count > 0, "{law}: overloads are events");
    }

    // before 27 s the right arm's plan stands still. The joint-space law holds it there (no
    // relative feedback); the relative law moves it, to hold the relative pose the left arm
    // loses in the band
    let before = |run: &dacr::sim::Run| {
        let samples: Vec<_> = run.samples.iter().filter(|s| s.t < 27.0).collect();
        let pitch = samples.iter().map(|s| (s.q[5] - s.q_desired[5]).abs()).fold(0.0, f64::max);
        let boom = samples.iter().map(|s| (s.q[6] - s.q_desired[6]).abs()).fold(0.0, f64::max);
        (pitch, boom)
    };
    let (rel_pitch, rel_boom) = before(&relative);
    let (js_pitch, js_boom) = before(&joint);
    assert!(
        rel_pitch > 0.01 && rel_boom > 0.01,
        "relative: the standing right arm strays {rel_pitch} rad, {rel_boom} m"
    );
    assert!(
        js_pitch < 1e-3 && js_boom < 1e-3,
        "joint space: the right arm holds its plan to {js_pitch} rad, {js_boom} m"
    );

    // both run to the end; with the yaw drives at their limits the heads fall metres behind
    // their plans, and the two cutter heads meet when the right one comes through the overlap
    for (law, run, s) in [("relative", &relative, &rel), ("joint space", &joint, &js)] {
        assert!(matches!(run.outcome, Outcome::Completed), "{law}: {:?}", run.outcome);
        let deviation = s.loads.as_ref().unwrap().max_head_deviation_m;
        assert!(deviation.iter().all(|&d| d > 1.0), "{law}: heads {deviation:?} m off their plans");
        let first = s.first_collision.as_ref().unwrap_or_else(|| panic!("{law}: the heads meet"));
        assert_eq!((first.link.as_str(), first.other.as_str()), ("left_cutter", "right_cutter"), "{law}");
        assert!(first.time_s > 45.0, "{law}: after the right arm has started its pass, at {} s", first.time_s);
    }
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
