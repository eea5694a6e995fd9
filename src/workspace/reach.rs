//! (one arm's dimensions, its joint ranges) ⇒ the exact set its head centre reaches:
//! a membership test for a point, and the reachable intervals along a line parallel to
//! the rail.
//!
//! For an arm of yaw, pitch and boom (`ik::ArmGeometry`) the head centre at a point
//! has at most four joint solutions: heading towards the point or away from it (the
//! horizontal reach ρ = ±r), times boom length ±R about the pitch axis. The point is
//! reachable when one of them lies within the joint ranges, a revolute joint's angle
//! taken modulo 2π. With the rail fixed (mode 1) this is the arm's whole workspace;
//! with the rail travelling T along its axis (mode 2) the workspace is that set swept
//! by T, so along a line parallel to the rail each reachable interval [a, b] becomes
//! [a, b + T].
//!
//! Along such a line every condition (a joint value within its range) changes only
//! where the line crosses a boundary surface: a vertical half-plane of a yaw bound, a
//! sphere-like surface of a boom bound, a cone of a pitch bound. Those crossings are
//! found in closed form; between two of them membership is constant, so testing one
//! point of each piece gives the intervals exactly.

use std::f64::consts::{PI, TAU};

use rapier3d::na::Vector3;

use crate::robot::ik::{ArmGeometry, NotYawPitchBoom};
use crate::robot::{Arm, JointKind, Robot};

/// Why an arm's reachable set cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReachError {
    #[error(transparent)]
    Form(#[from] NotYawPitchBoom),
    #[error(
        "joint `{joint}` has an unbounded range [{lower}, {upper}], so the workspace has no finite volume; give it both limits in robot.joint_limits"
    )]
    Unbounded { joint: String, lower: f64, upper: f64 },
    #[error("the rail's axis {axis:?} is not horizontal; the workspace sweep needs a horizontal rail")]
    RailNotHorizontal { axis: [f64; 3] },
}

/// A closed range of one joint (rad or m); a revolute range may be unbounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRange {
    pub lower: f64,
    pub upper: f64,
}

impl JointRange {
    fn contains(&self, v: f64) -> bool {
        v >= self.lower && v <= self.upper
    }

    /// Whether `angle + 2πk` lies in the range for some integer k.
    fn contains_angle(&self, angle: f64) -> bool {
        if self.upper - self.lower >= TAU {
            return true;
        }
        let k = ((self.lower - angle) / TAU).ceil();
        angle + k * TAU <= self.upper
    }

    /// Whether the range covers every angle.
    fn full_turn(&self) -> bool {
        self.upper - self.lower >= TAU
    }
}

/// The frame the sweep is done in: `u` along the rail, `w = z × u`, and z up; both
/// horizontal unit vectors. For `urdf/dacr.urdf`, u = x and w = y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RailFrame {
    pub u: [f64; 2],
    pub w: [f64; 2],
}

impl RailFrame {
    /// The frame of a horizontal rail axis.
    pub fn of(axis: &Vector3<f64>) -> Result<RailFrame, ReachError> {
        let horizontal = axis.x.hypot(axis.y);
        if axis.z.abs() > 1e-9 || horizontal < 1e-9 {
            return Err(ReachError::RailNotHorizontal { axis: [axis.x, axis.y, axis.z] });
        }
        let u = [axis.x / horizontal, axis.y / horizontal];
        Ok(RailFrame { u, w: [-u[1], u[0]] })
    }

    /// Root-frame point of rail-frame coordinates (a, b, z).
    #[inline(always)]
    pub fn point(&self, a: f64, b: f64, z: f64) -> [f64; 3] {
        [a * self.u[0] + b * self.w[0], a * self.u[1] + b * self.w[1], z]
    }

    /// Rail-frame coordinates (a, b, z) of a root-frame point.
    #[inline(always)]
    pub fn coordinates(&self, p: [f64; 3]) -> [f64; 3] {
        [p[0] * self.u[0] + p[1] * self.u[1], p[0] * self.w[0] + p[1] * self.w[1], p[2]]
    }
}

/// One arm's reachable set with the rail at 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    pub arm: Arm,
    pub geometry: ArmGeometry,
    pub yaw: JointRange,
    pub pitch: JointRange,
    pub boom: JointRange,
    pub frame: RailFrame,
}

impl Reach {
    /// The arm's reach from the robot's dimensions and position limits.
    pub fn of(robot: &Robot, arm: Arm) -> Result<Reach, ReachError> {
        let geometry = ArmGeometry::of(robot, arm)?;
        let range = |d: usize| {
            let l = robot.dofs[d].limits;
            JointRange { lower: l.lower, upper: l.upper }
        };
        let [yaw, pitch, boom] = geometry.dofs.map(range);
        let boom_dof = &robot.dofs[geometry.dofs[2]];
        if !(boom.lower.is_finite() && boom.upper.is_finite()) {
            return Err(ReachError::Unbounded { joint: boom_dof.name.clone(), lower: boom.lower, upper: boom.upper });
        }
        debug_assert_eq!(boom_dof.kind, JointKind::Prismatic);
        let frame = RailFrame::of(&geometry.rail_axis)?;
        Ok(Reach { arm, geometry, yaw, pitch, boom, frame })
    }

    /// The largest distance of a reachable head centre from the pitch axis, m.
    pub fn longest_boom(&self) -> f64 {
        let c = self.geometry.head_offset;
        (self.boom.lower + c).abs().max((self.boom.upper + c).abs())
    }

    /// A box in rail-frame coordinates (a, b, z), rail at 0, that holds the workspace:
    /// `[lower, upper]` per coordinate.
    pub fn bounds(&self) -> [[f64; 2]; 3] {
        let g = &self.geometry;
        let reach = g.reach_to_pitch.abs() + self.longest_boom();
        let [a, b, _] = self.frame.coordinates([g.yaw_point.x, g.yaw_point.y, 0.0]);
        let l = self.longest_boom();
        [[a - reach, a + reach], [b - reach, b + reach], [g.pitch_height - l, g.pitch_height + l]]
    }

    /// Whether the head centre can be at root-frame point `p` with the rail at 0.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let g = &self.geometry;
        let (dx, dy) = (p[0] - g.yaw_point.x, p[1] - g.yaw_point.y);
        let r = dx.hypot(dy);
        let v = p[2] - g.pitch_height;
        // heading towards the point (ρ = r) or away from it (ρ = −r); boom ±R
        [r, -r].into_iter().any(|rho| {
            let hx = rho - g.reach_to_pitch;
            let length = hx.hypot(v);
            let boom = [length, -length].map(|l| self.boom.contains(l - g.head_offset));
            if !(boom[0] || boom[1]) {
                return false;
            }
            let psi = v.atan2(hx);
            let pitch_ok = (boom[0] && self.pitch.contains_angle(psi * g.pitch_sign))
                || (boom[1] && self.pitch.contains_angle((psi + PI) * g.pitch_sign));
            pitch_ok && {
                let heading = if rho >= 0.0 { dy.atan2(dx) } else { dy.atan2(dx) + PI };
                self.yaw.contains_angle((heading - g.heading_at_zero) * g.yaw_sign)
            }
        })
    }

    /// The reachable intervals of a along the line (a, b, z) of rail-frame coordinates,
    /// rail at 0: sorted, disjoint, closed.
    pub fn intervals(&self, b: f64, z: f64) -> Vec<[f64; 2]> {
        let mut cuts = self.crossings(b, z);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let mut out: Vec<[f64; 2]> = Vec::new();
        for pair in cuts.windows(2) {
            let (lo, hi) = (pair[0], pair[1]);
            if hi - lo < 1e-12 || !self.contains(self.frame.point(0.5 * (lo + hi), b, z)) {
                continue;
            }
            match out.last_mut() {
                Some(last) if last[1] == lo => last[1] = hi,
                _ => out.push([lo, hi]),
            }
        }
        out
    }

    /// Every a at which the line (a, b, z) may cross the boundary of the reachable set.
    fn crossings(&self, b: f64, z: f64) -> Vec<f64> {
        let g = &self.geometry;
        let [a0, b0, _] = self.frame.coordinates([g.yaw_point.x, g.yaw_point.y, 0.0]);
        // the line is (a0 + t) u + b w, at e = b − b0 beside the yaw axis
        let e = b - b0;
        let v = z - g.pitch_height;
        let mut t = vec![0.0];
        // half-planes of the yaw bounds (lines through the yaw axis at those headings)
        if !self.yaw.full_turn() {
            let rail_heading = self.frame.u[1].atan2(self.frame.u[0]);
            for bound in [self.yaw.lower, self.yaw.upper] {
                let gamma = g.heading_at_zero + bound * g.yaw_sign - rail_heading;
                let (s, c) = gamma.sin_cos();
                if s.abs() > 1e-15 {
                    t.push(e * c / s);
                }
            }
        }
        // horizontal reaches ρ at which the boom or pitch bounds are met at this height
        let mut rho = Vec::with_capacity(8);
        for bound in [self.boom.lower, self.boom.upper] {
            let l = bound + g.head_offset;
            let across = l * l - v * v;
            if across >= 0.0 {
                rho.push(g.reach_to_pitch + across.sqrt());
                rho.push(g.reach_to_pitch - across.sqrt());
            }
        }
        if !self.pitch.full_turn() {
            for bound in [self.pitch.lower, self.pitch.upper] {
                let (s, c) = (bound * g.pitch_sign).sin_cos();
                if s.abs() > 1e-15 {
                    rho.push(g.reach_to_pitch + v * c / s);
                }
            }
        }
        for r in rho {
            let along = r * r - e * e;
            if along >= 0.0 {
                t.push(along.sqrt());
                t.push(-along.sqrt());
            }
        }
        // beyond the farthest reach, on both sides
        let far = g.reach_to_pitch.abs() + self.longest_boom() + 1.0;
        t.push(far);
        t.push(-far);
        t.into_iter().map(|t| a0 + t).collect()
    }
}

/// Intervals swept by a travel `travel` ≥ 0 along the rail: each [a, b] becomes
/// [a, b + travel], merged where they overlap.
pub fn swept(intervals: &[[f64; 2]], travel: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(intervals.len());
    for &[a, b] in intervals {
        let b = b + travel;
        match out.last_mut() {
            Some(last) if a <= last[1] => last[1] = last[1].max(b),
            _ => out.push([a, b]),
        }
    }
    out
}

/// The union of two sorted, disjoint interval lists.
pub fn union(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut all: Vec<[f64; 2]> = a.iter().chain(b).copied().collect();
    all.sort_by(|x, y| x[0].total_cmp(&y[0]));
    swept(&all, 0.0)
}

/// The intersection of two sorted, disjoint interval lists.
pub fn intersection(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::new();
    while i < a.len() && j < b.len() {
        let lo = a[i][0].max(b[j][0]);
        let hi = a[i][1].min(b[j][1]);
        if lo <= hi {
            out.push([lo, hi]);
        }
        if a[i][1] < b[j][1] { i += 1 } else { j += 1 }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::random::Xoshiro256PlusPlus;
    use crate::robot::RobotNames;
    use std::path::Path;

    fn robot() -> Robot {
        Robot::load(Path::new("urdf/dacr.urdf"), &RobotNames::default()).unwrap()
    }

    #[test]
    fn heads_at_joint_values_inside_the_ranges_are_reachable_and_outside_are_not() {
        let robot = robot();
        let reach = Reach::of(&robot, Arm::Left).unwrap();
        let mut rng = Xoshiro256PlusPlus::from_seed(2);
        let mut q = vec![0.0; 7];
        for _ in 0..2000 {
            // left yaw in [−π/2, 0], pitch in [0, π/3], boom in [4.08, 4.88]
            q[1] = -std::f64::consts::FRAC_PI_2 * rng.next_f64();
            q[2] = std::f64::consts::FRAC_PI_3 * rng.next_f64();
            q[3] = 4.08 + 0.8 * rng.next_f64();
            let p = crate::robot::kinematics::head_poses(&robot, &q)[0].translation.vector;
            assert!(reach.contains([p.x, p.y, p.z]), "{q:?}");
        }
        // a boom of 5 m is too long, a pitch of −0.1 too low, a yaw of 0.2 too far out
        for (yaw, pitch, boom) in [(-0.5, 0.5, 5.0), (-0.5, -0.1, 4.5), (0.2, 0.5, 4.5)] {
            q[1..4].copy_from_slice(&[yaw, pitch, boom]);
            let p = crate::robot::kinematics::head_poses(&robot, &q)[0].translation.vector;
            assert!(!reach.contains([p.x, p.y, p.z]), "{q:?}");
        }
    }

    #[test]
    fn intervals_along_a_line_agree_with_pointwise_membership() {
        let robot = robot();
        for arm in Arm::BOTH {
            let reach = Reach::of(&robot, arm).unwrap();
            let mut rng = Xoshiro256PlusPlus::from_seed(9);
            for _ in 0..300 {
                let b = (rng.next_f64() - 0.5) * 14.0;
                let z = (rng.next_f64() - 0.2) * 5.0;
                let intervals = reach.intervals(b, z);
                for k in 0..400 {
                    let a = -7.0 + 14.0 * (k as f64 + 0.37) / 400.0;
                    let inside = intervals.iter().any(|&[lo, hi]| a >= lo && a <= hi);
                    let near_end = intervals.iter().any(|&[lo, hi]| (a - lo).abs() < 1e-9 || (a - hi).abs() < 1e-9);
                    if !near_end {
                        assert_eq!(inside, reach.contains(reach.frame.point(a, b, z)), "{arm:?} at ({a}, {b}, {z})");
                    }
                }
            }
        }
    }

    #[test]
    fn interval_algebra_sweeps_unites_and_intersects() {
        assert_eq!(swept(&[[0.0, 1.0], [1.5, 2.0]], 0.7), vec![[0.0, 2.7]]);
        assert_eq!(swept(&[[0.0, 1.0], [3.0, 4.0]], 0.5), vec![[0.0, 1.5], [3.0, 4.5]]);
        assert_eq!(union(&[[0.0, 1.0]], &[[0.5, 2.0], [3.0, 4.0]]), vec![[0.0, 2.0], [3.0, 4.0]]);
        assert_eq!(intersection(&[[0.0, 1.0], [2.0, 5.0]], &[[0.5, 3.0]]), vec![[0.5, 1.0], [2.0, 3.0]]);
        assert!(intersection(&[[0.0, 1.0]], &[[2.0, 3.0]]).is_empty());
    }

    #[test]
    fn angles_count_modulo_a_full_turn() {
        let range = JointRange { lower: -0.5, upper: 0.5 };
        assert!(range.contains_angle(0.2 + TAU) && range.contains_angle(0.2 - 2.0 * TAU));
        assert!(!range.contains_angle(1.0) && !range.contains_angle(1.0 - TAU));
        assert!(JointRange { lower: f64::NEG_INFINITY, upper: f64::INFINITY }.contains_angle(3.0));
    }
}
