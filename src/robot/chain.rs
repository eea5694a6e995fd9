//! The two chains' joints ⇒ straight-line forward kinematics, one configuration at a
//! time or several in SIMD lanes.
//!
//! `Chains::compile` folds every fixed joint into the movable joint after it and
//! recognises coordinate axes, so a step is a translation, an optional rotation and a
//! rotation about (or translation along) ±x, ±y or ±z that mixes two columns. When
//! both arms have the same structure (the DACR's do: yaw, pitch, boom), their steps
//! are paired and evaluated together, one arm a lane. `Frame` is generic over the lane
//! type: `f64`, or `wide::f64x2` / `f64x4` for two or four at once.

use std::ops::{Add, Mul, Neg, Sub};

use rapier3d::na::{Matrix3, Rotation3, Translation3, Unit, Vector3};
use wide::{f64x2, f64x4};

use crate::robot::{Joint, JointKind, Pose};

/// A number type of one or several lanes.
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn splat(v: f64) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
}

impl Lane for f64x2 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x2::splat(v)
    }
}

impl Lane for f64x4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x4::splat(v)
    }
}

/// A movable joint on a chain, with the fixed transforms before it folded in.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// Joint frame in the frame of the previous step's moved frame.
    pub origin: Pose,
    /// Whether `origin` rotates (false: a pure translation).
    pub origin_rotates: bool,
    pub kind: JointKind,
    pub axis: Unit<Vector3<f64>>,
    /// The axis as (coordinate index, sign) when it is ±x, ±y or ±z.
    pub coordinate_axis: Option<(usize, f64)>,
    /// For a revolute joint about a coordinate axis whose origin rotation turns about that
    /// same axis: the origin's angle, folded into the motion (rad); otherwise 0.
    pub angle_offset: f64,
    pub dof: usize,
}

impl Step {
    /// The angle a revolute step turns its frame by about its axis: q (general axis), or
    /// φ + sign·q about a coordinate axis.
    #[inline(always)]
    pub fn motion_angle(&self, q: f64) -> f64 {
        match self.coordinate_axis {
            Some((_, sign)) => self.angle_offset + sign * q,
            None => q,
        }
    }
}

/// The two arms' steps evaluated together: the same kinds and coordinate axes, each
/// arm's constants in its own lane (left in lane 0).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairedStep {
    /// `None` when neither arm's origin translates.
    pub translation: Option<[f64x2; 3]>,
    pub rotation: Option<[[f64x2; 3]; 3]>,
    pub kind: JointKind,
    pub coordinate: usize,
    pub sign: f64x2,
    pub angle_offset: f64x2,
    pub dofs: [usize; 2],
}

/// Both chains, compiled.
#[derive(Clone, Debug)]
pub(crate) struct Chains {
    /// Steps shared by both chains (the rail).
    pub prefix: Vec<Step>,
    /// Each arm's own steps after the shared prefix.
    pub branches: [Vec<Step>; 2],
    /// Fixed transform from each arm's last movable joint to its tip (`None`: identity).
    pub tip_offsets: [Option<Pose>; 2],
    /// The branches paired step by step, when their structures match.
    pub paired: Option<Vec<PairedStep>>,
}

impl Chains {
    /// Compiles the two chains (joints root to tip); the first `shared` joints are common.
    pub fn compile(chains: [&[&Joint]; 2], shared: usize) -> Chains {
        let compiled = chains.map(|c| steps_of(c.iter().copied()));
        let shared_steps = chains[0][..shared].iter().filter(|j| j.dof.is_some()).count();
        let prefix = compiled[0].0[..shared_steps].to_vec();
        let branches = [compiled[0].0[shared_steps..].to_vec(), compiled[1].0[shared_steps..].to_vec()];
        let offset = |pose: Pose| (pose != Pose::identity()).then_some(pose);
        let tip_offsets = [offset(compiled[0].1), offset(compiled[1].1)];
        let paired = pair(&branches);
        Chains { prefix, branches, tip_offsets, paired }
    }
}

/// Folds the fixed joints of a chain into the movable ones after them.
fn steps_of<'a>(chain: impl Iterator<Item = &'a Joint>) -> (Vec<Step>, Pose) {
    let mut steps = Vec::new();
    let mut pending = Pose::identity();
    for joint in chain {
        pending *= joint.origin;
        let Some(dof) = joint.dof else { continue };
        let a = joint.axis.as_ref();
        let coordinate_axis = (0..3).find_map(|k| {
            let others_zero = (0..3).all(|i| i == k || a[i] == 0.0);
            (others_zero && a[k].abs() == 1.0).then_some((k, a[k]))
        });
        let mut origin = pending;
        let mut angle_offset = 0.0;
        if let (JointKind::Revolute, Some((k, _))) = (joint.kind, coordinate_axis) {
            // R_o·Rot_k(θ) = Rot_k(φ + θ) when R_o itself turns about axis k by φ
            let r = origin.rotation.matrix();
            let (i, j) = other_axes(k);
            let unit = |m: usize| if m == k { 1.0 } else { 0.0 };
            if (0..3).all(|m| r[(m, k)] == unit(m) && r[(k, m)] == unit(m)) {
                angle_offset = r[(j, i)].atan2(r[(i, i)]);
                origin.rotation = Rotation3::identity();
            }
        }
        steps.push(Step {
            origin,
            origin_rotates: origin.rotation != Rotation3::identity(),
            kind: joint.kind,
            axis: joint.axis,
            coordinate_axis,
            angle_offset,
            dof,
        });
        pending = Pose::identity();
    }
    (steps, pending)
}

/// Pairs the two branches when every step has the same kind and coordinate axis.
fn pair(branches: &[Vec<Step>; 2]) -> Option<Vec<PairedStep>> {
    let [left, right] = branches;
    if left.len() != right.len() {
        return None;
    }
    let lanes = |a: f64, b: f64| f64x2::new([a, b]);
    left.iter()
        .zip(right)
        .map(|(l, r)| {
            let ((kl, sl), (kr, sr)) = (l.coordinate_axis?, r.coordinate_axis?);
            if l.kind != r.kind || kl != kr {
                return None;
            }
            let (tl, tr) = (l.origin.translation.vector, r.origin.translation.vector);
            let rotation = (l.origin_rotates || r.origin_rotates).then(|| {
                let (ml, mr) = (l.origin.rotation.matrix(), r.origin.rotation.matrix());
                std::array::from_fn(|c| std::array::from_fn(|m| lanes(ml[(m, c)], mr[(m, c)])))
            });
            Some(PairedStep {
                translation: (tl != Vector3::zeros() || tr != Vector3::zeros())
                    .then(|| std::array::from_fn(|i| lanes(tl[i], tr[i]))),
                rotation,
                kind: l.kind,
                coordinate: kl,
                sign: lanes(sl, sr),
                angle_offset: lanes(l.angle_offset, r.angle_offset),
                dofs: [l.dof, r.dof],
            })
        })
        .collect()
}

/// The two coordinate axes other than `k`, in cyclic order.
#[inline(always)]
pub(crate) fn other_axes(k: usize) -> (usize, usize) {
    match k {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    }
}

/// A frame being moved along a chain: rotation matrix (as columns) and origin in the
/// root frame, lane-wise.
#[derive(Clone, Copy)]
pub(crate) struct Frame<L> {
    /// Columns of the rotation matrix.
    pub r: [[L; 3]; 3],
    pub p: [L; 3],
}

#[inline(always)]
fn mul_vec<L: Lane>(r: &[[L; 3]; 3], v: &[L; 3]) -> [L; 3] {
    std::array::from_fn(|i| r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2])
}

impl<L: Lane> Frame<L> {
    #[inline(always)]
    pub fn identity() -> Frame<L> {
        let (o, z) = (L::splat(1.0), L::splat(0.0));
        Frame { r: [[o, z, z], [z, o, z], [z, z, o]], p: [z; 3] }
    }

    /// Moves by a fixed translation, then a fixed rotation, both in the current frame.
    #[inline(always)]
    pub fn fixed(&mut self, translation: Option<&[L; 3]>, rotation: Option<&[[L; 3]; 3]>) {
        if let Some(t) = translation {
            let dp = mul_vec(&self.r, t);
            self.p = std::array::from_fn(|i| self.p[i] + dp[i]);
        }
        if let Some(m) = rotation {
            self.r = std::array::from_fn(|c| mul_vec(&self.r, &m[c]));
        }
    }

    /// Turns about coordinate axis `k` by the angle of sine `s` and cosine `c`.
    #[inline(always)]
    pub fn rotate_coordinate(&mut self, k: usize, s: L, c: L) {
        // R·Rot_k(θ) mixes the two other columns of R
        let (i, j) = other_axes(k);
        let (ci, cj) = (self.r[i], self.r[j]);
        self.r[i] = std::array::from_fn(|m| ci[m] * c + cj[m] * s);
        self.r[j] = std::array::from_fn(|m| cj[m] * c - ci[m] * s);
    }

    /// Moves by `d` along coordinate axis `k` of the current frame.
    #[inline(always)]
    pub fn translate_coordinate(&mut self, k: usize, d: L) {
        self.p = std::array::from_fn(|i| self.p[i] + self.r[k][i] * d);
    }
}

impl Frame<f64> {
    /// Moves to the step's joint frame (its fixed origin).
    #[inline(always)]
    pub fn enter_joint(&mut self, step: &Step) {
        let t = step.origin.translation.vector;
        let t = (t != Vector3::zeros()).then_some([t.x, t.y, t.z]);
        if step.origin_rotates {
            let m = step.origin.rotation.matrix();
            let cols: [[f64; 3]; 3] = std::array::from_fn(|c| [m[(0, c)], m[(1, c)], m[(2, c)]]);
            self.fixed(t.as_ref(), Some(&cols));
        } else {
            self.fixed(t.as_ref(), None);
        }
    }

    /// The joint's axis in the root frame (the frame must be at the joint).
    #[inline(always)]
    pub fn axis(&self, step: &Step) -> [f64; 3] {
        match step.coordinate_axis {
            Some((k, sign)) => self.r[k].map(|v| v * sign),
            None => {
                let a = step.axis.as_ref();
                mul_vec(&self.r, &[a.x, a.y, a.z])
            }
        }
    }

    /// Applies the joint's motion by coordinate `q` (the frame must be at the joint).
    #[inline(always)]
    pub fn apply_motion(&mut self, step: &Step, q: f64) {
        match (step.kind, step.coordinate_axis) {
            (JointKind::Prismatic, Some((k, sign))) => self.translate_coordinate(k, sign * q),
            (JointKind::Prismatic, None) => {
                let a = self.axis(step);
                self.p = std::array::from_fn(|i| self.p[i] + a[i] * q);
            }
            (JointKind::Revolute, Some((k, _))) => {
                let (s, c) = step.motion_angle(q).sin_cos();
                self.rotate_coordinate(k, s, c);
            }
            (JointKind::Revolute, None) => {
                let m = rotation_about(&step.axis, q);
                let m = m.matrix();
                let cols: [[f64; 3]; 3] = std::array::from_fn(|c| [m[(0, c)], m[(1, c)], m[(2, c)]]);
                self.r = std::array::from_fn(|c| mul_vec(&self.r, &cols[c]));
            }
            (JointKind::Fixed, _) => {}
        }
    }

    /// Moves through a whole step.
    #[inline(always)]
    pub fn advance(&mut self, step: &Step, q: &[f64]) {
        self.enter_joint(step);
        self.apply_motion(step, q[step.dof]);
    }

    /// The frame as a pose, then moved by a fixed offset.
    #[inline]
    pub fn pose(&self, offset: &Option<Pose>) -> Pose {
        let r = &self.r;
        let m = Matrix3::new(r[0][0], r[1][0], r[2][0], r[0][1], r[1][1], r[2][1], r[0][2], r[1][2], r[2][2]);
        let pose =
            Pose::from_parts(Translation3::new(self.p[0], self.p[1], self.p[2]), Rotation3::from_matrix_unchecked(m));
        match offset {
            Some(offset) => pose * offset,
            None => pose,
        }
    }
}

impl Frame<f64x2> {
    /// Both lanes starting from the same frame.
    #[inline(always)]
    pub fn splat(frame: &Frame<f64>) -> Frame<f64x2> {
        Frame { r: frame.r.map(|c| c.map(f64x2::splat)), p: frame.p.map(f64x2::splat) }
    }

    /// Moves both lanes through paired steps, all sines and cosines taken four at a time.
    #[inline(always)]
    pub fn advance_paired(&mut self, steps: &[PairedStep], q: &[f64]) {
        const MAX: usize = 8;
        let mut angles = [0.0; 2 * MAX];
        let mut n = 0;
        for step in steps.iter().filter(|s| s.kind == JointKind::Revolute) {
            if n == MAX {
                return self.advance_paired_unbatched(steps, q);
            }
            let value = f64x2::new([q[step.dofs[0]], q[step.dofs[1]]]);
            let [a, b] = (step.angle_offset + step.sign * value).to_array();
            angles[2 * n] = a;
            angles[2 * n + 1] = b;
            n += 1;
        }
        let mut sin = [0.0; 2 * MAX];
        let mut cos = [0.0; 2 * MAX];
        for k in (0..2 * n).step_by(4) {
            let chunk: [f64; 4] = angles[k..k + 4].try_into().expect("2 * MAX is a multiple of 4");
            let (s, c) = f64x4::from(chunk).sin_cos();
            sin[k..k + 4].copy_from_slice(&s.to_array());
            cos[k..k + 4].copy_from_slice(&c.to_array());
        }
        let mut slot = 0;
        for step in steps {
            self.fixed(step.translation.as_ref(), step.rotation.as_ref());
            match step.kind {
                JointKind::Prismatic => {
                    let value = f64x2::new([q[step.dofs[0]], q[step.dofs[1]]]);
                    self.translate_coordinate(step.coordinate, step.sign * value)
                }
                JointKind::Revolute => {
                    let s = f64x2::new([sin[2 * slot], sin[2 * slot + 1]]);
                    let c = f64x2::new([cos[2 * slot], cos[2 * slot + 1]]);
                    slot += 1;
                    self.rotate_coordinate(step.coordinate, s, c);
                }
                JointKind::Fixed => {}
            }
        }
    }

    /// As `advance_paired`, one `sin_cos` a step (for chains of many revolute joints).
    fn advance_paired_unbatched(&mut self, steps: &[PairedStep], q: &[f64]) {
        for step in steps {
            self.fixed(step.translation.as_ref(), step.rotation.as_ref());
            let value = f64x2::new([q[step.dofs[0]], q[step.dofs[1]]]);
            match step.kind {
                JointKind::Prismatic => self.translate_coordinate(step.coordinate, step.sign * value),
                JointKind::Revolute => {
                    let (s, c) = (step.angle_offset + step.sign * value).sin_cos();
                    self.rotate_coordinate(step.coordinate, s, c);
                }
                JointKind::Fixed => {}
            }
        }
    }

    /// The two lanes as scalar frames.
    #[inline(always)]
    pub fn lanes(&self) -> [Frame<f64>; 2] {
        let mut out = [Frame::<f64>::identity(); 2];
        for c in 0..3 {
            for m in 0..3 {
                let [a, b] = self.r[c][m].to_array();
                out[0].r[c][m] = a;
                out[1].r[c][m] = b;
            }
            let [a, b] = self.p[c].to_array();
            out[0].p[c] = a;
            out[1].p[c] = b;
        }
        out
    }
}

/// Rotation by `angle` about a unit axis (Rodrigues' formula).
pub(crate) fn rotation_about(axis: &Unit<Vector3<f64>>, angle: f64) -> Rotation3<f64> {
    let (s, c) = angle.sin_cos();
    let a = axis.as_ref();
    let t = 1.0 - c;
    Rotation3::from_matrix_unchecked(Matrix3::new(
        c + t * a.x * a.x,
        t * a.x * a.y - s * a.z,
        t * a.x * a.z + s * a.y,
        t * a.x * a.y + s * a.z,
        c + t * a.y * a.y,
        t * a.y * a.z - s * a.x,
        t * a.x * a.z - s * a.y,
        t * a.y * a.z + s * a.x,
        c + t * a.z * a.z,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rodrigues_agrees_with_nalgebra() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for angle in [-2.0, 0.0, 0.4, 3.0] {
            let ours = rotation_about(&axis, angle);
            let theirs = Rotation3::from_axis_angle(&axis, angle);
            assert!((ours.matrix() - theirs.matrix()).norm() < 1e-15);
        }
    }

    #[test]
    fn coordinate_rotation_of_a_frame_equals_multiplying_by_the_rotation() {
        let start = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        for (k, axis) in [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()].iter().enumerate() {
            let mut frame = Frame::<f64>::identity();
            let m = start.matrix();
            frame.r = std::array::from_fn(|c| [m[(0, c)], m[(1, c)], m[(2, c)]]);
            let angle: f64 = 0.7;
            frame.rotate_coordinate(k, angle.sin(), angle.cos());
            let expected = start * Rotation3::from_axis_angle(axis, angle);
            let got = frame.pose(&None).rotation;
            assert!((got.matrix() - expected.matrix()).norm() < 1e-15, "axis {k}");
        }
    }

    #[test]
    fn two_lanes_move_like_two_scalar_frames() {
        let mut scalar = [Frame::<f64>::identity(), Frame::<f64>::identity()];
        let mut paired = Frame::<f64x2>::splat(&Frame::identity());
        let step = PairedStep {
            translation: Some([f64x2::new([0.0, 1.0]), f64x2::new([2.0, -1.0]), f64x2::splat(0.5)]),
            rotation: None,
            kind: JointKind::Revolute,
            coordinate: 2,
            sign: f64x2::new([1.0, -1.0]),
            angle_offset: f64x2::new([0.25, -0.5]),
            dofs: [0, 1],
        };
        let q = [0.3, 0.9];
        paired.advance_paired(&[step], &q);
        for (lane, frame) in scalar.iter_mut().enumerate() {
            let t = step.translation.unwrap().map(|v| v.to_array()[lane]);
            frame.fixed(Some(&t), None);
            let angle = step.angle_offset.to_array()[lane] + step.sign.to_array()[lane] * q[lane];
            frame.rotate_coordinate(2, angle.sin(), angle.cos());
            let other = paired.lanes()[lane];
            for c in 0..3 {
                for m in 0..3 {
                    assert!((frame.r[c][m] - other.r[c][m]).abs() < 1e-15);
                }
                assert!((frame.p[c] - other.p[c]).abs() < 1e-15);
            }
        }
    }
}
