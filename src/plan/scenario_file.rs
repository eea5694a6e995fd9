//! (plan, base scenario) ⇒ the scenario file's text: robot, limit lifts, joint points,
//! timing, laneway and face, with the plan's figures as comments.

use std::fmt::Write as _;
use std::path::Path;

use crate::plan::{Lift, PlanSpec};
use crate::robot::Robot;
use crate::scenario::rock::{RockSpec, SectionSpec};
use crate::scenario::{ScenarioFile, SumpSpec};

/// The scenario file of a plan.
#[allow(clippy::too_many_arguments)]
pub(super) fn scenario_text(
    base: &ScenarioFile,
    robot: &Robot,
    spec: &PlanSpec,
    target: &Path,
    (points, segment_steps, stops): (&[Vec<f64>], &[u32], &[usize]),
    lifts: &[Lift],
    (start_offset, sump): (f64, Option<SumpSpec>),
    floor: f64,
    face: f64,
    underbreak_tolerance: f64,
) -> String {
    let s = &base.scenario;
    let name = target.file_stem().map_or("plan".into(), |n| n.to_string_lossy().into_owned());
    let mut out = String::new();
    let _ = writeln!(
        out,
        "// The cutting cycle `dacr plan` made for a {} x {} m {} section (net width x height, m){}.",
        spec.width,
        spec.height,
        if spec.arch_rise > 0.0 { "arched" } else { "rectangular" },
        if spec.arch_rise > 0.0 { format!(", arch rise {} m", spec.arch_rise) } else { String::new() }
    );
    let _ = writeln!(
        out,
        "// Centred on the machine's centre line, floor at z = {floor:.3} m in the base frame B; overlap strip {} m.",
        spec.overlap
    );
    let _ = writeln!(
        out,
        "// Regenerate with: dacr plan --section {}x{}{} --overlap {}{}",
        spec.width,
        spec.height,
        if spec.arch_rise > 0.0 { format!(" --arch {}", spec.arch_rise) } else { String::new() },
        spec.overlap,
        if !spec.loads {
            " --no-loads"
        } else if !spec.governed {
            " --fixed-timing"
        } else {
            ""
        }
    );
    if spec.loads && spec.governed {
        let _ = writeln!(
            out,
            "// Governed: the path at the arms' fastest timing, the feed governor setting the drums' feed in the run (docs/supervision.md)."
        );
    }
    if spec.slowdown != 1.0 || spec.pass_margin != PlanSpec::section(1.0, 1.0).pass_margin {
        let _ = writeln!(
            out,
            "// Its check run made it: slowed {}x (the rail too), pass margin {} (docs/plan.md, \"Checked by running\").",
            spec.slowdown, spec.pass_margin
        );
    }
    out.push_str("(\n");
    let _ = writeln!(out, "    name: {name:?},");
    out.push_str("    robot: (\n");
    if let Some(urdf) = &s.robot.urdf {
        let _ = writeln!(out, "        urdf: {:?},", relative_to(urdf, target).display().to_string());
    }
    let _ = writeln!(
        out,
        "        rail: {:?},\n        left_tip: {:?},\n        right_tip: {:?},",
        s.robot.rail, s.robot.left_tip, s.robot.right_tip
    );
    // the scenario's own overrides, then the plan's (which include them)
    let mut limits: std::collections::BTreeMap<String, (f64, f64)> = std::collections::BTreeMap::new();
    for (joint, range) in &s.robot.joint_limits {
        let d = robot.dof_index(joint).expect("checked by the robot");
        limits.insert(
            joint.clone(),
            (range.lower.unwrap_or(robot.dofs[d].limits.lower), range.upper.unwrap_or(robot.dofs[d].limits.upper)),
        );
    }
    for lift in lifts {
        let d = robot.dof_index(&lift.joint).expect("a joint of the robot");
        let entry =
            limits.entry(lift.joint.clone()).or_insert((robot.dofs[d].limits.lower, robot.dofs[d].limits.upper));
        if lift.bound == "lower" { entry.0 = lift.to } else { entry.1 = lift.to }
    }
    if !limits.is_empty() {
        out.push_str(
            "        // limits the section needs lifted (the URDF's in the comments)\n        joint_limits: {\n",
        );
        for (joint, (lo, hi)) in &limits {
            let d = robot.dof_index(joint).expect("a joint");
            let l = robot.dofs[d].limits;
            let _ = writeln!(
                out,
                "            {joint:?}: (lower: {lo:?}, upper: {hi:?}), // URDF [{}, {}]",
                l.lower, l.upper
            );
        }
        out.push_str("        },\n");
    }
    out.push_str("    ),\n");
    let _ = writeln!(out, "    mode: Mode2,\n    rail_speed: {:?}, // m/s", s.rail_speed);
    if let Some(SumpSpec { depth, speed }) = sump {
        let _ = writeln!(
            out,
            "    // the drums start clear of the face; the rail first sumps them in, the arms at their first points\n    sump: Some((depth: {depth:?}, speed: {speed:?})), // m, m/s"
        );
    }
    let arm_names: Vec<&str> = robot.dofs.iter().filter(|d| d.arm.is_some()).map(|d| d.name.as_str()).collect();
    let _ = writeln!(
        out,
        "    // joint points ({}) in rad and m: each arm's S path on the face, turning points and the points between",
        arm_names.join(", ")
    );
    out.push_str("    trajectory: JointPoints(\n        points: [\n");
    for p in points {
        let values: Vec<String> = p.iter().map(|v| format!("{v:?}")).collect();
        let _ = writeln!(out, "            [{}],", values.join(", "));
    }
    out.push_str("        ],\n");
    let steps: Vec<String> = segment_steps.iter().map(|n| n.to_string()).collect();
    let _ = writeln!(out, "        segment_steps: [{}],", steps.join(", "));
    // (at rest at every point, the default, the file does not say so)
    if stops.len() < points.len() {
        let stops: Vec<String> = stops.iter().map(|n| n.to_string()).collect();
        let _ = writeln!(out, "        // the arms rest at the turning points and pass the points between");
        let _ = writeln!(out, "        stops: Some([{}]),", stops.join(", "));
    }
    out.push_str("    ),\n");
    let _ = writeln!(
        out,
        "    // the right arm starts late so that only one head is in the overlap strip at a time\n    start_offsets: (left: 0.0, right: {start_offset:?}), // s"
    );
    out.push_str("    initial: (rail: 0.0, joints: None), // on the paths' first points\n");
    let c = &s.controller;
    let gains: Vec<String> = c.gains.iter().map(|g| format!("{g:?}")).collect();
    let _ = writeln!(
        out,
        "    controller: (\n        gains: [{}],\n        null_space: {:?},\n        null_space_gain: {:?},\n        damping: {:?},\n        jacobian_at: {:?},\n    ),",
        gains.join(", "),
        c.null_space,
        c.null_space_gain,
        c.damping,
        c.jacobian_at
    );
    let check = super::check_physics_step(spec.slowdown, 1.0 / s.control_rate);
    let _ = writeln!(
        out,
        "    control_rate: {:?}, // Hz\n    physics_step: {:?}, // s; the plan was checked at {check:?} s (docs/performance.md)",
        s.control_rate, s.physics_step
    );
    // the laneway: the section's walls and roof or arch, its floor under the machine's
    // body (which stands below the heads' lowest reach); the rock ahead of the face, cut
    // to the section itself
    let body = lowest_body_point(robot);
    let laneway_floor = floor.min(body - s.clearance.arm_wall - 0.01);
    let wall_top = floor + spec.height - spec.arch_rise;
    let shape = if spec.arch_rise > 0.0 { "Arched" } else { "Rectangular" };
    let _ = writeln!(
        out,
        "    // the section's walls and {}, its floor under the machine\n    laneway: (\n        shape: {shape},\n        width: {:?},\n        wall_height: {:?},\n        arch_rise: {:?},\n        floor: {:?},\n        center_y: 0.0,\n    ),",
        if spec.arch_rise > 0.0 { "arch" } else { "roof" },
        spec.width,
        wall_top - laneway_floor,
        spec.arch_rise,
        laneway_floor
    );
    let sumped = face + sump.map_or(0.0, |s| s.depth);
    let _ = write!(out, "{}", rock_text(s.rock.as_ref(), sumped, spec, floor, sump.is_some(), underbreak_tolerance));
    let _ = write!(out, "{}", cutter_text(base, spec.loads));
    let _ = writeln!(out, "    clearance: (arm_arm: {:?}, arm_wall: {:?}),", s.clearance.arm_arm, s.clearance.arm_wall);
    out.push_str(")\n");
    out
}

/// The scenario's `rock:` section: the base scenario's rock (coal by default) with its
/// face on the plan's face plane, the planned section as its design section, and the
/// underbreak its passes may leave as its tolerance.
fn rock_text(
    base: Option<&RockSpec>,
    face: f64,
    spec: &PlanSpec,
    floor: f64,
    sumped: bool,
    underbreak_tolerance: f64,
) -> String {
    let mut rock = base.cloned().unwrap_or_default();
    rock.face = Some(face);
    rock.underbreak_tolerance = Some(underbreak_tolerance);
    rock.section = Some(SectionSpec {
        center_y: 0.0,
        width: spec.width,
        floor,
        wall_height: spec.height - spec.arch_rise,
        arch_rise: spec.arch_rise,
    });
    let text = ron::ser::to_string_pretty(&rock, ron::ser::PrettyConfig::new().indentor("    ".to_string()))
        .unwrap_or_else(|_| "()".into());
    let indented = text.lines().collect::<Vec<_>>().join("\n    ");
    let start = if sumped { "the drums start clear of it" } else { "the heads start on its first plane" };
    format!("    // the rock ahead of the face, fixed in the world: {start}\n    rock: {indented},\n")
}

/// The cutter heads (the base scenario's) and whether their loads act in the physics.
fn cutter_text(base: &ScenarioFile, loads: bool) -> String {
    let pretty = |value: &crate::scenario::CutterSpec| {
        let text = ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::new().indentor("    ".to_string()))
            .unwrap_or_else(|_| "()".into());
        text.lines().collect::<Vec<_>>().join("\n    ")
    };
    let s = &base.scenario;
    let mut out = format!("    // the cutter heads (docs/cutting.md)\n    cutter: {},\n", pretty(&s.cutter));
    if let Some(right) = &s.right_cutter {
        out.push_str(&format!("    right_cutter: {},\n", pretty(right)));
    }
    if loads {
        out.push_str(
            "    // the picks' forces act on the heads: the plan is timed so that its drives and joints carry them\n    loads: true,\n",
        );
    } else {
        out.push_str("    loads: false, // planned without the cutting loads (dacr plan --no-loads)\n");
    }
    out
}

/// The lowest point of the robot's collision shapes at the zero configuration (the
/// parts that do not move up or down: rail, platform), m.
pub(super) fn lowest_body_point(robot: &Robot) -> f64 {
    let poses = crate::robot::kinematics::link_poses(robot, &vec![0.0; robot.ndofs()]);
    let mut low = f64::INFINITY;
    for (link, pose) in robot.links.iter().zip(&poses) {
        if link.arm.is_some() {
            continue;
        }
        for shape in &link.collisions {
            let at = pose * shape.origin;
            let extent = match shape.geometry {
                crate::robot::Geometry::Box { size } => {
                    let m = at.rotation.matrix();
                    0.5 * (m[(2, 0)].abs() * size.x + m[(2, 1)].abs() * size.y + m[(2, 2)].abs() * size.z)
                }
                crate::robot::Geometry::Cylinder { radius, length }
                | crate::robot::Geometry::Capsule { radius, length } => radius + 0.5 * length,
                crate::robot::Geometry::Sphere { radius } => radius,
            };
            low = low.min(at.translation.vector.z - extent);
        }
    }
    if low.is_finite() { low } else { 0.0 }
}

/// `path` relative to the folder of `target` where both are relative (or both absolute).
pub(super) fn relative_to(path: &Path, target: &Path) -> std::path::PathBuf {
    let folder = target.parent().unwrap_or(Path::new(""));
    let (Ok(path), Ok(folder)) = (std::path::absolute(path), std::path::absolute(folder)) else {
        return path.to_path_buf();
    };
    let (p, f): (Vec<_>, Vec<_>) = (path.components().collect(), folder.components().collect());
    let common = p.iter().zip(&f).take_while(|(a, b)| a == b).count();
    let mut out = std::path::PathBuf::new();
    for _ in common..f.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c);
    }
    out
}
