//! Planned path ⇒ `Reference`: the desired joints q_d(t) and their rates q̇_d(t), rail
//! included, from which the desired relative pose X_Rd(t) follows by kinematics.
//!
//! Joint-space paths are quintic per joint between points, with zero velocity and
//! acceleration at every point (Sec. 5.2), or at the points named as stops only: between
//! two stops the joints pass the points along one curve, timed as [`Passing`] says.
//! Cartesian paths (Sec. 5.1) are closed curves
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

/// The time of each joint point, s: 0 at the first, then each segment's control steps
/// of `period` s after the last.
pub fn point_times(segment_steps: &[u32], period: f64) -> Vec<f64> {
    let mut times = Vec::with_capacity(segment_steps.len() + 1);
    times.push(0.0);
    for &n in segment_steps {
        times.push(times.last().expect("non-empty") + n as f64 * period);
    }
    times
}

/// The quintic Hermite pieces that carry a rate at a segment's start (`h1`) and at its
/// end (`h4`), with zero acceleration at both: (h1, dh1/du, h4, dh4/du) at u in [0, 1].
fn hermite_rates(u: f64) -> (f64, f64, f64, f64) {
    let u = u.clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    let h1 = u + u3 * (-6.0 + u * (8.0 - 3.0 * u));
    let dh1 = 1.0 + u2 * (-18.0 + u * (32.0 - 15.0 * u));
    let h4 = u3 * (-4.0 + u * (7.0 - 3.0 * u));
    let dh4 = u2 * (-12.0 + u * (28.0 - 15.0 * u));
    (h1, dh1, h4, dh4)
}

/// The cubic Hermite basis at w in [0, 1] that carries the tangents, and the one that
/// carries the end point, with their derivatives: (h10, h10', h01, h01', h11, h11').
fn cubic_hermite(w: f64) -> (f64, f64, f64, f64, f64, f64) {
    let (w2, w3) = (w * w, w * w * w);
    (w3 - 2.0 * w2 + w, 3.0 * w2 - 4.0 * w + 1.0, 3.0 * w2 - 2.0 * w3, 6.0 * (w - w2), w3 - w2, 3.0 * w2 - 2.0 * w)
}

/// The monotone mean of two slopes (Fritsch and Butland, SIAM J. Sci. Stat. Comput. 5,
/// 1984): (w₀ + w₁) / (w₀/d₀ + w₁/d₁), or 0 where they differ in sign or one is 0.
fn monotone_mean(d0: f64, d1: f64, w0: f64, w1: f64) -> f64 {
    if d0 * d1 > 0.0 { (w0 + w1) / (w0 / d0 + w1 / d1) } else { 0.0 }
}

/// How an arm passes the points between its stops: all its joints along one curve
/// through the points, q = G(σ) with σ = k at point k, and σ timed on its own, so that
/// the timing of the segments does not bend the path.
///
/// - The curve: on each segment a cubic Hermite piece per joint; at a point the arm
///   passes, its tangent dq/dσ is the monotone mean (equal weights) of the joint's moves
///   on the segments either side (0 where it turns or holds: no joint passes beyond a
///   point); at a stop, each segment's own move (between two stops the piece is the
///   straight line).
/// - The timing: σ on each segment a quintic Hermite piece (zero dσ²/dt² at every point)
///   whose rate dσ/dt at a point it passes is the monotone mean of 1/h₀ and 1/h₁ (hₖ the
///   segments' durations; w₀ = 2h₁ + h₀, w₁ = h₁ + 2h₀), at most 2/h on either side (so
///   that σ never runs back); 0 at a stop. Evenly timed points are passed at the
///   segments' one rate; a segment between two stops is the quintic of Sec. 5.2.
#[derive(Clone, Debug)]
pub struct Passing {
    /// dσ/dt at each point, 1/s (0 at a stop).
    pace: Vec<f64>,
    /// dq/dσ leaving each point (for the segment after it), per joint.
    leaving: Vec<Vec<f64>>,
    /// dq/dσ arriving at each point (for the segment before it), per joint.
    arriving: Vec<Vec<f64>>,
}

impl Passing {
    /// The curve and timing through `points` at `times` resting at `stops` (indices,
    /// increasing, the first and the last among them).
    fn new(times: &[f64], points: &[Vec<f64>], stops: &[usize]) -> Passing {
        let n = points.len();
        let moves: Vec<Vec<f64>> =
            points.windows(2).map(|w| w[1].iter().zip(&w[0]).map(|(b, a)| b - a).collect()).collect();
        let (mut pace, mut leaving, mut arriving) = (vec![0.0; n], Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let stop = k == 0 || k == n - 1 || stops.binary_search(&k).is_ok();
            let zeros = || vec![0.0; points[k].len()];
            if stop {
                leaving.push(if k + 1 < n { moves[k].clone() } else { zeros() });
                arriving.push(if k > 0 { moves[k - 1].clone() } else { zeros() });
                continue;
            }
            let tangent: Vec<f64> =
                moves[k - 1].iter().zip(&moves[k]).map(|(&d0, &d1)| monotone_mean(d0, d1, 1.0, 1.0)).collect();
            leaving.push(tangent.clone());
            arriving.push(tangent);
            let (h0, h1) = (times[k] - times[k - 1], times[k + 1] - times[k]);
            let mean = monotone_mean(1.0 / h0, 1.0 / h1, 2.0 * h1 + h0, h1 + 2.0 * h0);
            pace[k] = mean.min(2.0 / h0).min(2.0 / h1);
        }
        Passing { pace, leaving, arriving }
    }

    /// The arm on segment k at u in [0, 1] of its `span` s: (σ − k, dσ/dt), and whether the
    /// segment rests at both ends.
    fn timing(&self, k: usize, u: f64, span: f64) -> (f64, f64, bool) {
        let (v0, v1) = (self.pace[k], self.pace[k + 1]);
        let (s, ds) = quintic(u);
        if v0 == 0.0 && v1 == 0.0 {
            return (s, ds / span, true);
        }
        let (h1, dh1, h4, dh4) = hermite_rates(u);
        (s + span * (v0 * h1 + v1 * h4), (ds + span * (v0 * dh1 + v1 * dh4)) / span, false)
    }
}

/// One arm's path in joint space, for its own joints.
#[derive(Clone, Debug)]
pub enum ArmPath {
    /// Quintic segments through points (arm values) at the given times, at rest at every
    /// point, or passing the points between stops as `passing` says.
    Quintic { times: Vec<f64>, points: Vec<Vec<f64>>, passing: Option<Passing> },
    /// A closed Cartesian curve, repeated, through closed-form inverse kinematics.
    Cartesian { curve: Curve, geometry: ArmGeometry, yaw_near: f64 },
}

impl ArmPath {
    /// Quintic segments through `points` at `times`, at rest at every point, or at the
    /// `stops` only (see [`Passing`]).
    pub fn joint_points(times: Vec<f64>, points: Vec<Vec<f64>>, stops: Option<&[usize]>) -> ArmPath {
        let passing = stops.filter(|s| s.len() < points.len()).map(|stops| Passing::new(&times, &points, stops));
        ArmPath::Quintic { times, points, passing }
    }

    /// The largest |rate| of each joint on each segment of a joint-point path, `[segment]
    /// [joint]`: at its ends and 127 points between (none for a Cartesian path).
    pub fn peak_rates(&self) -> Vec<Vec<f64>> {
        const SAMPLES: usize = 128;
        let ArmPath::Quintic { points, .. } = self else { return Vec::new() };
        let joints: Vec<usize> = (0..points.first().map_or(0, |p| p.len())).collect();
        let (mut q, mut q_dot) = (vec![0.0; joints.len()], vec![0.0; joints.len()]);
        let mut peaks = vec![vec![0.0f64; joints.len()]; points.len().saturating_sub(1)];
        for (k, peak) in peaks.iter_mut().enumerate() {
            for i in 0..=SAMPLES {
                let u = i as f64 / SAMPLES as f64;
                self.write_on(k, u, true, &joints, &mut q, &mut q_dot);
                for (p, v) in peak.iter_mut().zip(&q_dot) {
                    *p = p.max(v.abs());
                }
            }
        }
        peaks
    }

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
            ArmPath::Quintic { times, points, .. } => {
                let last = times.len() - 1;
                if tau >= times[last] {
                    for (&d, &v) in dofs.iter().zip(&points[last]) {
                        q[d] = v;
                        q_dot[d] = 0.0;
                    }
                    return;
                }
                let k = times.partition_point(|&t| t <= tau).clamp(1, last) - 1;
                let u = (tau - times[k]) / (times[k + 1] - times[k]);
                self.write_on(k, u, moving, dofs, q, q_dot);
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

impl ArmPath {
    /// A joint-point path on its segment k at u in [0, 1], written as [`ArmPath::write`]
    /// does (nothing for a Cartesian path).
    fn write_on(&self, k: usize, u: f64, moving: bool, dofs: &[usize], q: &mut [f64], q_dot: &mut [f64]) {
        let ArmPath::Quintic { times, points, passing } = self else { return };
        let rate = |r: f64| if moving { r } else { 0.0 };
        let span = times[k + 1] - times[k];
        let ends = dofs.iter().zip(points[k].iter().zip(&points[k + 1]));
        match passing.as_ref().map(|p| (p, p.timing(k, u, span))) {
            Some((passing, (w, dw, false))) => {
                // along the curve G(σ) at σ = k + w
                let (h10, dh10, h01, dh01, h11, dh11) = cubic_hermite(w);
                let tangents = passing.leaving[k].iter().zip(&passing.arriving[k + 1]);
                for ((&d, (a, b)), (t0, t1)) in ends.zip(tangents) {
                    q[d] = a + (b - a) * h01 + h10 * t0 + h11 * t1;
                    q_dot[d] = rate(((b - a) * dh01 + dh10 * t0 + dh11 * t1) * dw);
                }
            }
            _ => {
                // at rest at both ends: the quintic blend of Sec. 5.2
                let (s, ds) = quintic(u);
                for (&d, (a, b)) in ends {
                    q[d] = a + (b - a) * s;
                    q_dot[d] = rate((b - a) * ds / span);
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
    /// The rail's sump before the cycle, (depth m, speed m/s): the arms hold their first
    /// points while the rail advances the depth, then start (their offsets after it).
    pub sump: Option<(f64, f64)>,
    pub arms: [ArmPlan; 2],
    pub virtual_link: Option<VirtualLinkTurn>,
}

impl Reference {
    /// Time until both arms have finished their paths, the sump and start offsets included, s.
    pub fn duration(&self) -> f64 {
        self.sump_time() + self.arms.iter().map(|a| a.start_offset + a.path.duration()).fold(0.0, f64::max)
    }

    /// How long the sump takes, s (0 without one).
    pub fn sump_time(&self) -> f64 {
        self.sump.map_or(0.0, |(depth, speed)| depth / speed)
    }

    /// The rail's planned position (m) and speed (m/s) at time `t` (s): the sump at its
    /// speed, then the feed at the rail speed.
    pub fn rail_at(&self, t: f64) -> (f64, f64) {
        match self.sump {
            Some((depth, speed)) if t < depth / speed => (self.rail_start + speed * t, speed),
            Some((depth, speed)) => (self.rail_start + depth + self.rail_speed * (t - depth / speed), self.rail_speed),
            None => (self.rail_start + self.rail_speed * t, self.rail_speed),
        }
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
        self.at_times_into(&PlanTimes::at(t), target);
    }

    /// The desired joints and rates with the rail and each arm at its own plan time,
    /// each rate scaled by its clock's rate (a governed or held run): no allocation.
    pub fn at_times_into(&self, times: &PlanTimes, target: &mut JointTarget) {
        let JointTarget { q, q_dot } = target;
        assert_eq!((q.len(), q_dot.len()), (self.ndofs, self.ndofs), "one value per column");
        q.fill(0.0);
        q_dot.fill(0.0);
        let (rail, rail_rate) = self.rail_at(times.rail);
        q[self.rail] = rail;
        q_dot[self.rail] = rail_rate * times.rail_rate;
        let held = self.sump_time();
        for arm in Arm::BOTH {
            let plan = &self.arms[arm.index()];
            let tau = times.arms[arm.index()] - held - plan.start_offset;
            plan.path.write(tau.max(0.0), tau > 0.0, &plan.dofs, q, q_dot);
            if times.arm_rates[arm.index()] != 1.0 {
                for &d in &plan.dofs {
                    q_dot[d] *= times.arm_rates[arm.index()];
                }
            }
        }
        if let Some(turn) = &self.virtual_link {
            let (angle, rate) = turn.at(rail - self.rail_start, self.rail_speed * times.rail_rate);
            for (d, sign) in turn.yaw_dofs.into_iter().zip(turn.signs) {
                q[d] += sign * angle;
                q_dot[d] += sign * rate;
            }
        }
    }
}

/// Where each part of the plan is: the rail's and each arm's plan time, s, and the rate
/// at which each clock runs (1: the plan's own timing, 0: held).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanTimes {
    pub rail: f64,
    /// Left, right.
    pub arms: [f64; 2],
    pub rail_rate: f64,
    pub arm_rates: [f64; 2],
}

impl PlanTimes {
    /// Every part at time `t` of its plan, on the plan's timing.
    pub fn at(t: f64) -> PlanTimes {
        PlanTimes { rail: t, arms: [t, t], rail_rate: 1.0, arm_rates: [1.0, 1.0] }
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
        let points = vec![vec![0.0, 1.0, 4.0], vec![1.0, 1.0, 5.0]];
        let path = ArmPath::joint_points(vec![0.0, 10.0], points, None);
        Reference {
            ndofs: 7,
            rail: 0,
            rail_start: 0.5,
            rail_speed: 0.02,
            sump: None,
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

    /// A path of one arm (three joints) through five points, resting at the first, the
    /// middle and the last: the first joint evenly along a straight run, the second
    /// turning at point 1, the third holding from point 3 on.
    fn through_path(times: Vec<f64>) -> ArmPath {
        let points = vec![
            vec![0.0, 0.0, 1.0],
            vec![0.5, 0.4, 1.2],
            vec![1.0, 0.1, 1.3],
            vec![1.5, 0.3, 1.6],
            vec![2.0, 0.6, 1.6],
        ];
        ArmPath::joint_points(times, points, Some(&[0, 2, 4]))
    }

    fn passing(path: &ArmPath) -> &Passing {
        let ArmPath::Quintic { passing: Some(p), .. } = path else { panic!("a path passing its points") };
        p
    }

    fn at(path: &ArmPath, t: f64) -> (Vec<f64>, Vec<f64>) {
        let (mut q, mut q_dot) = (vec![0.0; 3], vec![0.0; 3]);
        path.write(t, true, &[0, 1, 2], &mut q, &mut q_dot);
        (q, q_dot)
    }

    #[test]
    fn a_point_is_passed_along_the_monotone_mean_of_the_moves_beside_it_at_the_segments_pace() {
        let even = through_path(vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        let p = passing(&even);
        // at rest at the stops, the segments' one pace (1/s) between evenly timed ones
        assert_eq!(p.pace, vec![0.0, 1.0, 0.0, 1.0, 0.0]);
        // the tangents: an even run its move (0.5), a turn (0.4 then −0.3) and a hold
        // (0.3 then 0) none, the same sign either side the harmonic mean 2/(1/d0 + 1/d1)
        assert_eq!(p.leaving[1][0], 0.5);
        assert_eq!(p.leaving[1][1], 0.0);
        assert_eq!(p.leaving[3][2], 0.0);
        assert!((p.leaving[1][2] - 2.0 / (1.0 / 0.2 + 1.0 / 0.1)).abs() < 1e-15);
        assert!((p.leaving[3][1] - 2.0 / (1.0 / 0.2 + 1.0 / 0.3)).abs() < 1e-15);
        // at a stop each segment's own move
        let near = |a: &[f64], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15);
        assert!(near(&p.arriving[2], [0.5, -0.3, 0.1]), "{:?}", p.arriving[2]);
        assert!(near(&p.leaving[2], [0.5, 0.2, 0.3]), "{:?}", p.leaving[2]);
        // uneven segments: (w0 + w1) / (w0 h0 + w1 h1), w0 = 2 h1 + h0, w1 = h1 + 2 h0
        let uneven = through_path(vec![0.0, 1.0, 2.0, 3.0, 6.0]);
        let (h0, h1) = (1.0, 3.0);
        let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
        assert!((passing(&uneven).pace[3] - (w0 + w1) / (w0 * h0 + w1 * h1)).abs() < 1e-15);
        // and never more than twice either segment's own pace
        let lopsided = through_path(vec![0.0, 1.0, 2.0, 2.1, 12.0]);
        assert!((passing(&lopsided).pace[3] - 2.0 / 9.9).abs() < 1e-15);
    }

    #[test]
    fn a_path_through_its_points_passes_each_at_its_rate_without_a_jolt() {
        let times = vec![0.0, 1.0, 2.0, 3.5, 4.0];
        let path = through_path(times.clone());
        let ArmPath::Quintic { points, .. } = &path else { unreachable!() };
        let p = passing(&path);
        let h = 1e-6;
        for (k, &t) in times.iter().enumerate() {
            let (q, q_dot) = at(&path, t);
            for j in 0..3 {
                assert!((q[j] - points[k][j]).abs() < 1e-12, "point {k}, joint {j}: {} against {}", q[j], points[k][j]);
                // dq/dt = dq/dσ · dσ/dt
                let rate = p.leaving[k][j] * p.pace[k];
                assert!((q_dot[j] - rate).abs() < 1e-12, "rate at point {k}, joint {j}: {} against {rate}", q_dot[j]);
                if k > 0 && k < 4 {
                    // the rate is continuous across the point
                    let (before, after) = (at(&path, t - h).1[j], at(&path, t + h).1[j]);
                    assert!(
                        (before - q_dot[j]).abs() < 1e-5 && (after - q_dot[j]).abs() < 1e-5,
                        "point {k}, joint {j}"
                    );
                }
            }
        }
        // between points 3 and 4 the third joint holds still: no creep past its hold
        for t in [3.6, 3.8, 3.95] {
            assert!((at(&path, t).0[2] - 1.6).abs() < 1e-15 && at(&path, t).1[2] == 0.0, "t = {t}");
        }
        // no joint passes beyond a point on either side of it, and σ never runs back
        for i in 0..=4000 {
            let t = 4.0 * i as f64 / 4000.0;
            let (q, _) = at(&path, t);
            let k = times.partition_point(|&x| x <= t).clamp(1, 4) - 1;
            for j in 0..3 {
                let (lo, hi) = (points[k][j].min(points[k + 1][j]), points[k][j].max(points[k + 1][j]));
                assert!(q[j] >= lo - 1e-12 && q[j] <= hi + 1e-12, "t = {t}, joint {j}: {} outside [{lo}, {hi}]", q[j]);
            }
            let u = (t - times[k]) / (times[k + 1] - times[k]);
            assert!(p.timing(k, u, times[k + 1] - times[k]).1 >= -1e-12, "σ runs back at t = {t}");
        }
        // rates are the derivative of the joints everywhere
        for t in [0.3, 0.9, 1.4, 2.2, 2.7, 3.6] {
            let ((a, _), (b, _), (_, rate)) = (at(&path, t - h), at(&path, t + h), at(&path, t));
            for j in 0..3 {
                assert!(((b[j] - a[j]) / (2.0 * h) - rate[j]).abs() < 1e-7, "t = {t}, joint {j}");
            }
        }
    }

    #[test]
    fn the_timing_does_not_bend_the_path() {
        // the same points timed evenly and unevenly trace the same curve: on each segment
        // the point reached at σ − k = w is the same whatever the times
        let (even, uneven) = (through_path(vec![0.0, 1.0, 2.0, 3.0, 4.0]), through_path(vec![0.0, 0.4, 2.0, 2.3, 5.0]));
        let spans = |path: &ArmPath| {
            let ArmPath::Quintic { times, .. } = path else { unreachable!() };
            times.windows(2).map(|w| w[1] - w[0]).collect::<Vec<f64>>()
        };
        let (se, su) = (spans(&even), spans(&uneven));
        for k in 0..4 {
            for i in 1..10 {
                let u = i as f64 / 10.0;
                let w = passing(&even).timing(k, u, se[k]).0;
                // the uneven path's u at the same w, by bisection (σ never runs back)
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if passing(&uneven).timing(k, mid, su[k]).0 < w { lo = mid } else { hi = mid }
                }
                let (mut a, mut b, mut r) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
                even.write_on(k, u, true, &[0, 1, 2], &mut a, &mut r);
                uneven.write_on(k, 0.5 * (lo + hi), true, &[0, 1, 2], &mut b, &mut r);
                for j in 0..3 {
                    assert!((a[j] - b[j]).abs() < 1e-9, "segment {k}, w = {w}, joint {j}: {} against {}", a[j], b[j]);
                }
            }
        }
    }

    #[test]
    fn evenly_timed_points_on_a_straight_run_are_passed_at_constant_speed() {
        let times: Vec<f64> = (0..6).map(|k| k as f64).collect();
        let points: Vec<Vec<f64>> = (0..6).map(|k| vec![0.2 * k as f64]).collect();
        let path = ArmPath::joint_points(times, points, Some(&[0, 5]));
        let (mut q, mut q_dot) = (vec![0.0], vec![0.0]);
        for t in [1.0, 1.3, 2.5, 3.7, 4.0] {
            path.write(t, true, &[0], &mut q, &mut q_dot);
            assert!((q_dot[0] - 0.2).abs() < 1e-14 && (q[0] - 0.2 * t).abs() < 1e-14, "t = {t}: {q:?} {q_dot:?}");
        }
        // from rest to the run's rate the quintic Hermite peaks at 1.512 times it, at u = 0.6
        // (the samples find it within their spacing)
        let peak = path.peak_rates()[0][0];
        let at_06 = 0.2 * (18.0 * 0.36 - 32.0 * 0.216 + 15.0 * 0.1296);
        assert!(peak <= at_06 + 1e-12 && peak > at_06 * (1.0 - 1e-4), "{peak} against {at_06}");
        // at rest at every point, the quintic's 1.875 times the mean
        let rests = ArmPath::joint_points(vec![0.0, 1.0], vec![vec![0.0], vec![0.2]], None);
        assert!((rests.peak_rates()[0][0] - 1.875 * 0.2).abs() < 1e-12);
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
