//! Planned path ⇒ `Reference`: the desired joints q_d(t) and their rates q̇_d(t), rail
//! included, from which the desired relative pose X_Rd(t) follows by kinematics.
//!
//! Joint-space paths are quintic per joint between points, with zero velocity and
//! acceleration at every point (Sec. 5.2). Cartesian paths (Sec. 5.1) are closed curves
//! for each head, turned into joints by the arm's closed-form inverse kinematics. Each
//! arm may start late (a start offset) and holds its first point until then; after its
//! path ends it holds the last point. In mode 2 the rail advances at constant speed.

use std::f64::consts::PI;

use crate::robot::Arm;
use crate::robot::ik::ArmGeometry;
use crate::scenario::Curve;

/// The desired joints and rates at one instant, in column order.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTarget {
    pub q: Vec<f64>,
    pub q_dot: Vec<f64>,
}

impl JointTarget {
    /// Zero joints and rates for `ndofs` columns (room for [`Reference::at_into`]).
    pub fn zeros(ndofs: usize) -> JointTarget {
        JointTarget { q: vec![0.0; ndofs], q_dot: vec![0.0; ndofs] }
    }
}

/// Quintic blend s(u) = 10u³ − 15u⁴ + 6u⁵ and its derivative ds/du, for u in [0, 1].
pub fn quintic(u: f64) -> (f64, f64) {
    let u = u.clamp(0.0, 1.0);
    let u2 = u * u;
    (u2 * u * (10.0 + u * (-15.0 + 6.0 * u)), 30.0 * u2 * (1.0 - u) * (1.0 - u))
}

/// One arm's path in joint space, for its own joints.
#[derive(Clone, Debug)]
pub enum ArmPath {
    /// Quintic segments through points (arm values) at the given times.
    Quintic { times: Vec<f64>, points: Vec<Vec<f64>> },
    /// A closed Cartesian curve, repeated, through closed-form inverse kinematics.
    Cartesian { curve: Curve, geometry: ArmGeometry, yaw_near: f64 },
}

impl ArmPath {
    /// How long the path takes once, s.
    pub fn duration(&self) -> f64 {
        match self {
            ArmPath::Quintic { times, .. } => times.last().copied().unwrap_or(0.0),
            ArmPath::Cartesian { curve, .. } => curve_period(curve),
        }
    }

    /// Joint values and rates at path time `tau` (≥ 0), written into the columns `dofs`
    /// of `q` and `q_dot` (the rates only where `moving`, else 0): no allocation.
    fn write(&self, tau: f64, moving: bool, dofs: &[usize], q: &mut [f64], q_dot: &mut [f64]) {
        let rate = |r: f64| if moving { r } else { 0.0 };
        match self {
            ArmPath::Quintic { times, points } => {
                let last = times.len() - 1;
                if tau >= times[last] {
                    for (&d, &v) in dofs.iter().zip(&points[last]) {
                        q[d] = v;
                        q_dot[d] = 0.0;
                    }
                    return;
                }
                let k = times.partition_point(|&t| t <= tau).clamp(1, last) - 1;
                let span = times[k + 1] - times[k];
                let (s, ds) = quintic((tau - times[k]) / span);
                for ((&d, a), b) in dofs.iter().zip(&points[k]).zip(&points[k + 1]) {
                    q[d] = a + (b - a) * s;
                    q_dot[d] = rate((b - a) * ds / span);
                }
            }
            ArmPath::Cartesian { curve, geometry, yaw_near } => {
                // rates by central differences of the closed form (the curve is smooth
                // on each side and its corners are crossed at constant speed)
                let h = 1e-5;
                // the curve is in the base frame B, which moves with the rail
                let solve = |t: f64| {
                    let p = curve_point(curve, t);
                    geometry.solve(&rapier3d::na::Vector3::new(p[0], p[1], p[2]), 0.0, *yaw_near)
                };
                let at = solve(tau);
                let (plus, minus) = (solve(tau + h), solve(tau - h));
                for (i, &d) in dofs.iter().enumerate().take(3) {
                    q[d] = at[i];
                    q_dot[d] = rate((plus[i] - minus[i]) / (2.0 * h));
                }
            }
        }
    }
}

/// The period of a closed curve, s.
pub fn curve_period(curve: &Curve) -> f64 {
    match curve {
        Curve::Circle { period, .. } | Curve::Rectangle { period, .. } => *period,
    }
}

/// A point of a closed curve at time `t` (repeating with its period), base frame B.
pub fn curve_point(curve: &Curve, t: f64) -> [f64; 3] {
    let period = curve_period(curve);
    let phase = (t / period).rem_euclid(1.0);
    match curve {
        Curve::Circle { x, center, radius, .. } => {
            let angle = 2.0 * PI * phase;
            [*x, center.0 + radius * angle.cos(), center.1 + radius * angle.sin()]
        }
        Curve::Rectangle { x, y, z, .. } => {
            // (y0, z1) → (y1, z1) → (y1, z0) → (y0, z0) → (y0, z1), a quarter period each
            let side = (phase * 4.0).floor().min(3.0);
            let u = phase * 4.0 - side;
            let (y0, y1, z0, z1) = (y.0, y.1, z.0, z.1);
            let (py, pz) = match side as u8 {
                0 => (y0 + (y1 - y0) * u, z1),
                1 => (y1, z1 + (z0 - z1) * u),
                2 => (y1 + (y0 - y1) * u, z0),
                _ => (y0, z0 + (z1 - z0) * u),
            };
            [*x, py, pz]
        }
    }
}

/// One arm's part of the plan.
#[derive(Clone, Debug)]
pub struct ArmPlan {
    /// The arm's own columns, in order.
    pub dofs: Vec<usize>,
    /// The arm holds its first point this long, s.
    pub start_offset: f64,
    pub path: ArmPath,
}

/// The paper's virtual rail link (its mode-2 model): a1(t) = √((Vt)² + L1²) at
/// q1(t) = atan2(L1, Vt), with q4 = −q1 on the mirrored right arm. Its yaw joint lands
/// where the rail puts it, but its yaw reference turns: each arm's heading turns towards
/// the other arm by atan(s / L1) as the rail advances by s (−atan on the left arm's q2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualLinkTurn {
    /// Columns of the two yaw joints.
    pub yaw_dofs: [usize; 2],
    /// Change of each yaw coordinate per radian of inward turn (−1 for the shipped left
    /// arm, +1 for the right).
    pub signs: [f64; 2],
    /// Distance of the yaw axes from the machine's centre line, m.
    pub l1: f64,
}

impl VirtualLinkTurn {
    /// The inward turn atan(s / L1) and its rate after the rail has advanced by
    /// `advance` at `speed`.
    pub fn at(&self, advance: f64, speed: f64) -> (f64, f64) {
        let r = advance / self.l1;
        (r.atan(), (speed / self.l1) / (1.0 + r * r))
    }
}

/// The whole plan: both arms and the rail.
#[derive(Clone, Debug)]
pub struct Reference {
    pub ndofs: usize,
    /// The rail's column.
    pub rail: usize,
    /// Rail position at t = 0, m.
    pub rail_start: f64,
    /// Rail speed, m/s (0 when the rail is locked).
    pub rail_speed: f64,
    pub arms: [ArmPlan; 2],
    pub virtual_link: Option<VirtualLinkTurn>,
}

impl Reference {
    /// Time until both arms have finished their paths, start offsets included, s.
    pub fn duration(&self) -> f64 {
        self.arms.iter().map(|a| a.start_offset + a.path.duration()).fold(0.0, f64::max)
    }

    /// The desired joints and rates at time `t` (s, ≥ 0).
    pub fn at(&self, t: f64) -> JointTarget {
        let mut target = JointTarget::zeros(self.ndofs);
        self.at_into(t, &mut target);
        target
    }

    /// [`Reference::at`] into `target` (one entry a column, every entry written): no
    /// allocation.
    pub fn at_into(&self, t: f64, target: &mut JointTarget) {
        let JointTarget { q, q_dot } = target;
        assert_eq!((q.len(), q_dot.len()), (self.ndofs, self.ndofs), "one value per column");
        q.fill(0.0);
        q_dot.fill(0.0);
        let rail = self.rail_start + self.rail_speed * t;
        q[self.rail] = rail;
        q_dot[self.rail] = self.rail_speed;
        for arm in Arm::BOTH {
            let plan = &self.arms[arm.index()];
            let tau = t - plan.start_offset;
            plan.path.write(tau.max(0.0), tau > 0.0, &plan.dofs, q, q_dot);
        }
        if let Some(turn) = &self.virtual_link {
            let (angle, rate) = turn.at(rail - self.rail_start, self.rail_speed);
            for (d, sign) in turn.yaw_dofs.into_iter().zip(turn.signs) {
                q[d] += sign * angle;
                q_dot[d] += sign * rate;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_starts_and_ends_at_rest() {
        assert_eq!(quintic(0.0), (0.0, 0.0));
        assert_eq!(quintic(1.0), (1.0, 0.0));
        let (s, ds) = quintic(0.5);
        assert!((s - 0.5).abs() < 1e-15 && (ds - 1.875).abs() < 1e-15);
        // second derivative 60u − 180u² + 120u³ vanishes at both ends: check by differences
        let h = 1e-5;
        for u in [h, 1.0 - h] {
            let acc = (quintic(u + h).1 - quintic(u - h).1) / (2.0 * h);
            assert!(acc.abs() < 1e-3, "acceleration {acc} at u = {u}");
        }
    }

    fn two_point_plan(offset: f64) -> Reference {
        let path = ArmPath::Quintic { times: vec![0.0, 10.0], points: vec![vec![0.0, 1.0, 4.0], vec![1.0, 1.0, 5.0]] };
        Reference {
            ndofs: 7,
            rail: 0,
            rail_start: 0.5,
            rail_speed: 0.02,
            arms: [
                ArmPlan { dofs: vec![1, 2, 3], start_offset: 0.0, path: path.clone() },
                ArmPlan { dofs: vec![4, 5, 6], start_offset: offset, path },
            ],
            virtual_link: None,
        }
    }

    #[test]
    fn a_start_offset_holds_the_first_point_then_shifts_the_path() {
        let plan = two_point_plan(3.0);
        assert_eq!(plan.duration(), 13.0);
        let early = plan.at(2.0);
        assert_eq!(&early.q[4..7], &[0.0, 1.0, 4.0]);
        assert_eq!(&early.q_dot[4..7], &[0.0, 0.0, 0.0]);
        let left = plan.at(5.0);
        let right = plan.at(8.0);
        assert_eq!(&left.q[1..4], &right.q[4..7]);
        assert_eq!(&left.q_dot[1..4], &right.q_dot[4..7]);
        // the rail advances regardless
        assert!((plan.at(10.0).q[0] - 0.7).abs() < 1e-15);
        // after the end, the last point is held at rest
        let after = plan.at(20.0);
        assert_eq!(&after.q[1..4], &[1.0, 1.0, 5.0]);
        assert!(after.q_dot[1..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn rates_are_the_derivative_of_the_joints() {
        let plan = two_point_plan(1.5);
        let h = 1e-6;
        for t in [0.7, 2.0, 4.9, 8.3, 11.0] {
            let (a, b, mid) = (plan.at(t - h), plan.at(t + h), plan.at(t));
            for d in 0..7 {
                let numeric = (b.q[d] - a.q[d]) / (2.0 * h);
                assert!((numeric - mid.q_dot[d]).abs() < 1e-7, "t = {t}, column {d}");
            }
        }
    }

    #[test]
    fn the_papers_rectangle_visits_its_corners_in_order() {
        let curve = Curve::Rectangle { x: 5.222, y: (1.0, 3.0), z: (0.739, 2.739), period: 20.0 };
        let corners = [[5.222, 1.0, 2.739], [5.222, 3.0, 2.739], [5.222, 3.0, 0.739], [5.222, 1.0, 0.739]];
        for (k, corner) in corners.iter().enumerate() {
            let p = curve_point(&curve, 5.0 * k as f64);
            assert!(p.iter().zip(corner).all(|(a, b)| (a - b).abs() < 1e-12), "corner {k}: {p:?}");
        }
        let circle = Curve::Circle { x: 5.222, center: (-2.0, 1.739), radius: 1.0, period: 10.0 };
        let quarter = curve_point(&circle, 2.5);
        assert!((quarter[1] + 2.0).abs() < 1e-12 && (quarter[2] - 2.739).abs() < 1e-12);
    }

    #[test]
    fn the_virtual_link_turns_the_yaws_inwards_by_atan_of_the_advance_over_l1() {
        let turn = VirtualLinkTurn { yaw_dofs: [1, 4], signs: [-1.0, 1.0], l1: 1.0 };
        let (angle, rate) = turn.at(1.0, 0.02);
        assert!((angle - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert!((rate - 0.01).abs() < 1e-15);
        let mut plan = two_point_plan(0.0);
        plan.virtual_link = Some(turn);
        let plain = two_point_plan(0.0).at(25.0);
        let turned = plan.at(25.0);
        let expected = (0.02f64 * 25.0).atan();
        assert!((turned.q[1] - (plain.q[1] - expected)).abs() < 1e-15);
        assert!((turned.q[4] - (plain.q[4] + expected)).abs() < 1e-15);
    }
}
