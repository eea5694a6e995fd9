//! (robot, way points, face) ⇒ joint points by closed-form IK, the face that lifts the
//! limits least, and the limits lifted to hold every point.

use std::f64::consts::FRAC_PI_2;

use rapier3d::na::Vector3;

use crate::plan::path::Waypoint;
use crate::plan::{Lift, PlanError, PlanSpec};
use crate::robot::ik::ArmGeometry;
use crate::robot::{JointKind, Robot};

/// The lowest z the arm's head centre reaches within its URDF limits.
pub(super) fn lowest_reach(robot: &Robot, g: &ArmGeometry) -> f64 {
    let (pitch, boom) = (robot.dofs[g.dofs[1]].limits, robot.dofs[g.dofs[2]].limits);
    let mut low = f64::INFINITY;
    for p in [pitch.lower, pitch.upper] {
        for l in [boom.lower, boom.upper] {
            low = low.min(g.pitch_height + (l + g.head_offset) * (p * g.pitch_sign).sin());
        }
    }
    if pitch.contains(-FRAC_PI_2 * g.pitch_sign) {
        low = low.min(g.pitch_height - (boom.upper + g.head_offset));
    }
    low
}

/// The full joint vector (rail at 0) at each joint point, both arms solved at `face`.
pub(super) fn solve_all(
    robot: &Robot,
    geometry: &[ArmGeometry; 2],
    way: &[Vec<Waypoint>; 2],
    face: f64,
) -> Vec<Vec<f64>> {
    let mut yaw_near = geometry.each_ref().map(|g| {
        let l = robot.dofs[g.dofs[0]].limits;
        if l.lower.is_finite() && l.upper.is_finite() { 0.5 * (l.lower + l.upper) } else { 0.0 }
    });
    (0..way[0].len())
        .map(|i| {
            let mut q = vec![0.0; robot.ndofs()];
            for a in 0..2 {
                let w = &way[a][i];
                let frame = crate::workspace::reach::RailFrame::of(&geometry[a].rail_axis).expect("a horizontal rail");
                let p = frame.point(face, w.b, w.z);
                let joints = geometry[a].solve(&Vector3::new(p[0], p[1], p[2]), 0.0, yaw_near[a]);
                yaw_near[a] = joints[0];
                for (k, &d) in geometry[a].dofs.iter().enumerate() {
                    q[d] = joints[k];
                }
            }
            q
        })
        .collect()
}

/// A joint value beyond the most the plan may lift its limit to.
pub(super) struct Excess {
    pub(super) arm: usize,
    pub(super) point: usize,
    pub(super) dof: usize,
    pub(super) value: f64,
    pub(super) limit: f64,
    pub(super) beyond: f64,
}

/// Every joint value of every point beyond the most the plan may lift its limits to:
/// a prismatic joint's range by `max_lift_length`, a revolute joint's by
/// `max_lift_angle`, and a pitch never past ±90°. In path order, left arm first.
pub(super) fn excesses(
    robot: &Robot,
    geometry: &[ArmGeometry; 2],
    solved: &[Vec<f64>],
    spec: &PlanSpec,
) -> Vec<Excess> {
    let mut out = Vec::new();
    for (arm, g) in geometry.iter().enumerate() {
        for (point, q) in solved.iter().enumerate() {
            for (k, &dof) in g.dofs.iter().enumerate() {
                let d = &robot.dofs[dof];
                let lift = if d.kind == JointKind::Prismatic { spec.max_lift_length } else { spec.max_lift_angle };
                let (mut lo, mut hi) = (d.limits.lower - lift, d.limits.upper + lift);
                if k == 1 {
                    (lo, hi) = (lo.max(-FRAC_PI_2), hi.min(FRAC_PI_2));
                }
                let value = q[dof];
                let (limit, beyond) = if value < lo {
                    (lo, lo - value)
                } else if value > hi {
                    (hi, value - hi)
                } else {
                    continue;
                };
                out.push(Excess { arm, point, dof, value, limit, beyond });
            }
        }
    }
    out
}

/// The lifting a set of points needs: Σ over arm joints of the widening over the URDF
/// range, relative to that range's width.
pub(super) fn lift_cost(robot: &Robot, solved: &[Vec<f64>]) -> f64 {
    (0..robot.ndofs())
        .filter(|&d| robot.dofs[d].arm.is_some())
        .map(|d| {
            let l = robot.dofs[d].limits;
            let (lo, hi) =
                solved.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q[d]), b.max(q[d])));
            let width = (l.upper - l.lower).max(1e-9);
            ((l.lower - lo).max(0.0) + (hi - l.upper).max(0.0)) / width
        })
        .sum()
}

/// The face x that needs the least lifting among those within reach, else the one that
/// comes closest to reach; on a 5 mm grid out to the arms' longest reach.
pub(super) fn best_face(robot: &Robot, geometry: &[ArmGeometry; 2], way: &[Vec<Waypoint>; 2], spec: &PlanSpec) -> f64 {
    let reach = geometry
        .iter()
        .map(|g| g.reach_to_pitch.abs() + robot.dofs[g.dofs[2]].limits.upper.abs() + g.head_offset.abs())
        .fold(0.0, f64::max)
        + spec.max_lift_length;
    let mut best: Option<((f64, f64), f64)> = None;
    let steps = (reach / 0.005).ceil() as usize;
    for i in 1..=steps {
        let x = i as f64 * 0.005;
        let solved = solve_all(robot, geometry, way, x);
        let worst = excesses(robot, geometry, &solved, spec).iter().map(|e| e.beyond).fold(0.0, f64::max);
        let key = (worst, lift_cost(robot, &solved));
        if best.is_none_or(|(k, _)| key < k) {
            best = Some((key, x));
        }
    }
    best.map(|(_, x)| x).expect("at least one candidate")
}

pub(super) fn out_of_reach(
    robot: &Robot,
    geometry: &[ArmGeometry; 2],
    way: &[Vec<Waypoint>; 2],
    solved: &[Vec<f64>],
    spec: &PlanSpec,
    face: f64,
) -> Option<PlanError> {
    excesses(robot, geometry, solved, spec).into_iter().next().map(|e| {
        let w = &way[e.arm][e.point];
        PlanError::Unreachable {
            point: format!("{} (y {:.3}, z {:.3}) m", w.label, w.b, w.z),
            joint: robot.dofs[e.dof].name.clone(),
            value: e.value,
            limit: e.limit,
            beyond: e.beyond,
            face,
        }
    })
}

/// The arm joints' ranges widened to hold every point, rounded outwards to 1e-4.
pub(super) fn lifts(robot: &Robot, arm_dofs: &[usize], points: &[Vec<f64>]) -> Vec<Lift> {
    let mut out = Vec::new();
    for (i, &d) in arm_dofs.iter().enumerate() {
        let dof = &robot.dofs[d];
        let lo = points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max);
        if lo < dof.limits.lower {
            out.push(Lift { joint: dof.name.clone(), bound: "lower", from: dof.limits.lower, to: outwards(lo, -1.0) });
        }
        if hi > dof.limits.upper {
            out.push(Lift { joint: dof.name.clone(), bound: "upper", from: dof.limits.upper, to: outwards(hi, 1.0) });
        }
    }
    out
}

/// `value` rounded outwards (`direction` −1 down, +1 up) to a multiple of 1e-4 that
/// still holds it: `(value · 1e4).floor() / 1e4` alone can round back past it
/// (3.6799999999999997 · 1e4 is 36800.0 in floating point).
pub(super) fn outwards(value: f64, direction: f64) -> f64 {
    let mut k = if direction < 0.0 { (value * 1e4).floor() } else { (value * 1e4).ceil() };
    while (k / 1e4 - value) * direction < 0.0 {
        k += direction;
    }
    k / 1e4
}
