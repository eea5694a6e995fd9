//! (&Robot, configurations in groups of `LANES`) ⇒ both cutter-head centres, a group at a time.
//!
//! The forward kinematics of the robot's compiled chains (`chain::Chains`: the same
//! steps, origins, coordinate axes, angle offsets and tip offsets that `head_poses`
//! walks), specialised for sampling: only the head centre is wanted, so each arm's
//! chain is applied to the tip point from the tip back to the root (a rotation of a
//! point about a coordinate axis is two multiply-adds a coordinate, where moving a
//! frame costs six), with eight configurations in the lanes of [`Lanes`] (eight
//! rather than four: twice the independent work measured 36 % faster on our machine).
//!
//! Two choices serve speed without giving up reproducibility:
//! - `wide::f64x4::sin_cos` costs 33 ns a call in SSE2 code (its range reduction uses
//!   64-bit integer compares SSE2 does not have), more than the whole budget of one
//!   configuration. [`sin_cos`] uses the same Cephes polynomials with the quadrant
//!   taken from the bits of the rounded argument: 18 ns in SSE2 code.
//! - [`vectorised`] runs a [`Kernel`] compiled for AVX-512 or AVX2 where the processor
//!   has it (AVX-512 holds a group in one register: 55 % faster than AVX2 on our
//!   machine). Only IEEE additions, multiplications and bit operations are used (no
//!   fused multiply-add), so all code paths give the same bits, on any machine.

use std::ops::{Add, Mul, Neg, Sub};

use crate::robot::chain::{Lane, Step};
use crate::robot::{JointKind, Robot};

/// Configurations evaluated together: a value in one AVX-512 register (two AVX2 ones,
/// four SSE2 ones),
/// which gives the processor independent work to overlap.
pub const LANES: usize = 8;

/// `LANES` f64: plain arrays, which the compiler turns into the vector instructions of
/// the function they are inlined into.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Lanes(pub [f64; LANES]);

// Hot code below builds arrays in plain loops: `std::array::from_fn` and
// `<[T; N]>::map` are not always inlined, and code that is not inlined into the
// kernel is not compiled for AVX-512 or AVX2.
impl Lanes {
    #[inline(always)]
    fn of(f: impl Fn(usize) -> f64) -> Lanes {
        let mut out = [0.0; LANES];
        for (i, v) in out.iter_mut().enumerate() {
            *v = f(i);
        }
        Lanes(out)
    }

    #[inline(always)]
    fn map2(self, other: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
        Lanes::of(|i| f(self.0[i], other.0[i]))
    }

    #[inline(always)]
    fn bits(self, f: impl Fn(u64) -> u64) -> [u64; LANES] {
        let mut out = [0u64; LANES];
        for (i, v) in out.iter_mut().enumerate() {
            *v = f(self.0[i].to_bits());
        }
        out
    }
}

impl Add for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn add(self, other: Lanes) -> Lanes {
        self.map2(other, |a, b| a + b)
    }
}

impl Sub for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn sub(self, other: Lanes) -> Lanes {
        self.map2(other, |a, b| a - b)
    }
}

impl Mul for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn mul(self, other: Lanes) -> Lanes {
        self.map2(other, |a, b| a * b)
    }
}

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        Lanes::of(|i| -self.0[i])
    }
}

impl Lane for Lanes {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; LANES])
    }
}

/// Sine and cosine of `LANES` angles (rad), to within 2 ulp for |x| < 10⁶.
///
/// x = y·π/2 + r with y = round(2x/π) (by adding 1.5·2⁵², whose low mantissa bits
/// then hold y mod 4) and |r| ≤ π/4 (three-part Cody–Waite); the Cephes minimax
/// polynomials give sin r and cos r; the quadrant y mod 4 swaps them (by bit masks, so
/// exactly) and sets their signs.
#[inline(always)]
#[allow(clippy::excessive_precision)] // the Cephes constants as published
pub fn sin_cos(x: Lanes) -> (Lanes, Lanes) {
    const ROUNDER: f64 = 6755399441055744.0; // 1.5 * 2^52
    const PI_2_A: f64 = 7.853981554508209228515625E-1 * 2.0;
    const PI_2_B: f64 = 7.94662735614792836714E-9 * 2.0;
    const PI_2_C: f64 = 3.06161699786838294307E-17 * 2.0;
    const SIN: [f64; 6] = [
        -1.66666666666666307295E-1,
        8.33333333332211858878E-3,
        -1.98412698295895385996E-4,
        2.75573136213857245213E-6,
        -2.50507477628578072866E-8,
        1.58962301576546568060E-10,
    ];
    const COS: [f64; 6] = [
        4.16666666666665929218E-2,
        -1.38888888888730564116E-3,
        2.48015872888517045348E-5,
        -2.75573141792967388112E-7,
        2.08757008419747316778E-9,
        -1.13585365213876817300E-11,
    ];
    let splat = Lanes::splat;
    let shifted = x * splat(std::f64::consts::FRAC_2_PI) + splat(ROUNDER);
    let y = shifted - splat(ROUNDER);
    let r = x - y * splat(PI_2_A) - y * splat(PI_2_B) - y * splat(PI_2_C);
    let r2 = r * r;
    let horner = |c: &[f64; 6]| {
        let mut p = splat(c[5]);
        for &k in c[..5].iter().rev() {
            p = p * r2 + splat(k);
        }
        p
    };
    let s = r + r * r2 * horner(&SIN);
    let c = splat(1.0) - splat(0.5) * r2 + r2 * r2 * horner(&COS);
    // odd quadrants swap sine and cosine (a mask of ones there); quadrants 2, 3 negate
    // the sine, 1, 2 the cosine
    let swap = shifted.bits(|q| 0u64.wrapping_sub(q & 1));
    let (sb, cb) = (s.bits(|b| b), c.bits(|b| b));
    let sin_sign = shifted.bits(|q| (q & 2) << 62);
    let cos_sign = shifted.bits(|q| (q.wrapping_add(1) & 2) << 62);
    let sin = Lanes::of(|i| f64::from_bits(((sb[i] & !swap[i]) | (cb[i] & swap[i])) ^ sin_sign[i]));
    let cos = Lanes::of(|i| f64::from_bits(((cb[i] & !swap[i]) | (sb[i] & swap[i])) ^ cos_sign[i]));
    (sin, cos)
}

/// A block of work that [`vectorised`] compiles three times: for AVX-512, for AVX2
/// and as baseline code. Its `run` must be `#[inline(always)]`, and so must the hot
/// functions it calls, so that all of it is compiled into each of the three.
pub trait Kernel {
    type Output;
    fn run(self) -> Self::Output;
}

/// Runs `kernel` compiled for the widest vectors the processor has (AVX-512: the eight
/// lanes in one register; AVX2: in two), as baseline code otherwise; all give the
/// same bits (see the module doc).
#[inline]
pub fn vectorised<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F.
            return unsafe { with_avx512(kernel) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2.
            return unsafe { with_avx2(kernel) };
        }
    }
    kernel.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn with_avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// How a joint moves the point carried after it.
#[derive(Clone, Copy, Debug)]
enum Motion {
    /// About coordinate axis `k` by `offset + sign·q`.
    RotateCoordinate { k: usize, sign: f64, offset: f64 },
    /// About a unit axis by q (Rodrigues).
    RotateAxis { axis: [f64; 3] },
    /// Along coordinate axis `k` by `sign·q`.
    TranslateCoordinate { k: usize, sign: f64 },
    /// Along a unit axis by q.
    TranslateAxis { axis: [f64; 3] },
}

/// One movable joint: its motion, then its fixed origin (rotation, translation).
#[derive(Clone, Copy, Debug)]
struct PointStep {
    motion: Motion,
    dof: usize,
    /// Rows of the origin's rotation; `None`: identity.
    rotation: Option<[[f64; 3]; 3]>,
    translation: [f64; 3],
}

impl PointStep {
    fn of(step: &Step) -> PointStep {
        let axis = step.axis.as_ref();
        let axis = [axis.x, axis.y, axis.z];
        let motion = match (step.kind, step.coordinate_axis) {
            (JointKind::Revolute, Some((k, sign))) => Motion::RotateCoordinate { k, sign, offset: step.angle_offset },
            (JointKind::Revolute, None) => Motion::RotateAxis { axis },
            (JointKind::Prismatic, Some((k, sign))) => Motion::TranslateCoordinate { k, sign },
            (JointKind::Prismatic, None) => Motion::TranslateAxis { axis },
            (JointKind::Fixed, _) => unreachable!("compiled chains hold movable joints only"),
        };
        let m = step.origin.rotation.matrix();
        let t = step.origin.translation.vector;
        PointStep {
            motion,
            dof: step.dof,
            rotation: step.origin_rotates.then(|| std::array::from_fn(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])),
            translation: [t.x, t.y, t.z],
        }
    }

    #[inline(always)]
    fn revolute(&self) -> bool {
        matches!(self.motion, Motion::RotateCoordinate { .. } | Motion::RotateAxis { .. })
    }

    /// The angle a revolute step turns by at coordinate `q`, if it is revolute.
    #[inline(always)]
    fn angle(&self, q: Lanes) -> Option<Lanes> {
        match self.motion {
            Motion::RotateCoordinate { sign, offset, .. } => Some(Lanes::splat(offset) + Lanes::splat(sign) * q),
            Motion::RotateAxis { .. } => Some(q),
            _ => None,
        }
    }

    /// v ← origin · motion(q) · v, with the sine and cosine of a revolute step's angle.
    #[inline(always)]
    fn apply(&self, v: &mut [Lanes; 3], q: Lanes, (s, c): (Lanes, Lanes)) {
        let splat = Lanes::splat;
        match self.motion {
            // constant indices in each arm, so that v stays in registers
            Motion::RotateCoordinate { k: 0, .. } => rotate::<1, 2>(v, s, c),
            Motion::RotateCoordinate { k: 1, .. } => rotate::<2, 0>(v, s, c),
            Motion::RotateCoordinate { .. } => rotate::<0, 1>(v, s, c),
            Motion::RotateAxis { axis } => {
                let a = [splat(axis[0]), splat(axis[1]), splat(axis[2])];
                let dot = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
                let cross = [a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2], a[0] * v[1] - a[1] * v[0]];
                let k = dot * (splat(1.0) - c);
                for m in 0..3 {
                    v[m] = v[m] * c + cross[m] * s + a[m] * k;
                }
            }
            Motion::TranslateCoordinate { k: 0, sign } => v[0] = v[0] + splat(sign) * q,
            Motion::TranslateCoordinate { k: 1, sign } => v[1] = v[1] + splat(sign) * q,
            Motion::TranslateCoordinate { sign, .. } => v[2] = v[2] + splat(sign) * q,
            Motion::TranslateAxis { axis } => {
                for m in 0..3 {
                    v[m] = v[m] + splat(axis[m]) * q;
                }
            }
        }
        if let Some(r) = &self.rotation {
            let w = *v;
            for m in 0..3 {
                v[m] = splat(r[m][0]) * w[0] + splat(r[m][1]) * w[1] + splat(r[m][2]) * w[2];
            }
        }
        let t = self.translation;
        if t[0] != 0.0 {
            v[0] = v[0] + splat(t[0]);
        }
        if t[1] != 0.0 {
            v[1] = v[1] + splat(t[1]);
        }
        if t[2] != 0.0 {
            v[2] = v[2] + splat(t[2]);
        }
    }
}

/// v ← Rot_k(θ) v about the coordinate axis k whose other two axes are (I, J) in
/// cyclic order, given sin θ and cos θ.
#[inline(always)]
fn rotate<const I: usize, const J: usize>(v: &mut [Lanes; 3], s: Lanes, c: Lanes) {
    let (a, b) = (v[I], v[J]);
    v[I] = c * a - s * b;
    v[J] = s * a + c * b;
}

/// Both arms' chains (rail included), compiled for `LANES` configurations at a time.
#[derive(Clone, Debug)]
pub struct HeadBatch {
    /// Each arm's movable joints, root to tip.
    arms: [Vec<PointStep>; 2],
    /// Each head centre in the frame of its arm's last movable joint.
    tips: [[f64; 3]; 2],
    /// Revolute steps of each arm.
    revolute: [usize; 2],
    ndofs: usize,
}

impl HeadBatch {
    /// Compiles the robot's chains.
    pub fn new(robot: &Robot) -> HeadBatch {
        let chains = &robot.chains;
        let arms = [0, 1].map(|a| chains.prefix.iter().chain(&chains.branches[a]).map(PointStep::of).collect());
        let tips = [0, 1].map(|a| {
            chains.tip_offsets[a].map_or([0.0; 3], |pose| {
                let t = pose.translation.vector;
                [t.x, t.y, t.z]
            })
        });
        let revolute = arms.each_ref().map(|steps: &Vec<PointStep>| {
            steps
                .iter()
                .filter(|s| matches!(s.motion, Motion::RotateCoordinate { .. } | Motion::RotateAxis { .. }))
                .count()
        });
        HeadBatch { arms, tips, revolute, ndofs: robot.ndofs() }
    }

    /// Number of columns a configuration has.
    pub fn ndofs(&self) -> usize {
        self.ndofs
    }

    /// Both head centres (root frame, m) of `LANES` configurations: `q[d]` holds column
    /// d of each. Returns `[arm][axis]`, left first.
    #[inline(always)]
    pub fn heads(&self, q: &[Lanes]) -> [[Lanes; 3]; 2] {
        // every sine and cosine first (revolute steps in order), so that they overlap
        const MOST: usize = 4;
        if self.revolute.iter().any(|&n| n > MOST) {
            return [self.head(0, q, None), self.head(1, q, None)];
        }
        let none = (Lanes::splat(0.0), Lanes::splat(1.0));
        let mut trig = [[none; MOST]; 2];
        for (arm, steps) in self.arms.iter().enumerate() {
            let mut n = 0;
            for step in steps {
                if let Some(angle) = step.angle(q[step.dof]) {
                    trig[arm][n] = sin_cos(angle);
                    n += 1;
                }
            }
        }
        [self.head(0, q, Some(&trig[0])), self.head(1, q, Some(&trig[1]))]
    }

    /// One arm's head centre; its revolute steps' sines and cosines given in step
    /// order, or taken as they come.
    #[inline(always)]
    fn head(&self, arm: usize, q: &[Lanes], trig: Option<&[(Lanes, Lanes)]>) -> [Lanes; 3] {
        let tip = self.tips[arm];
        let mut v = [Lanes::splat(tip[0]), Lanes::splat(tip[1]), Lanes::splat(tip[2])];
        let mut n = self.revolute[arm];
        for step in self.arms[arm].iter().rev() {
            let q = q[step.dof];
            let sc = match trig {
                Some(t) if step.revolute() => {
                    n -= 1;
                    t[n]
                }
                None if step.revolute() => sin_cos(step.angle(q).expect("a revolute step")),
                _ => (Lanes::splat(0.0), Lanes::splat(1.0)),
            };
            step.apply(&mut v, q, sc);
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::random::Xoshiro256PlusPlus;
    use crate::robot::RobotNames;
    use std::path::Path;

    /// Both heads of one group, as a kernel.
    struct Heads<'a>(&'a HeadBatch, &'a [Lanes]);

    impl Kernel for Heads<'_> {
        type Output = [[Lanes; 3]; 2];
        #[inline(always)]
        fn run(self) -> Self::Output {
            self.0.heads(self.1)
        }
    }

    #[test]
    fn sin_cos_agrees_with_the_standard_library_over_many_turns() {
        let mut rng = Xoshiro256PlusPlus::from_seed(5);
        let mut worst: f64 = 0.0;
        for _ in 0..20_000 {
            let x = Lanes(std::array::from_fn(|_| (rng.next_f64() - 0.5) * 200.0));
            let (s, c) = sin_cos(x);
            for i in 0..LANES {
                worst = worst.max((s.0[i] - x.0[i].sin()).abs()).max((c.0[i] - x.0[i].cos()).abs());
            }
        }
        assert!(worst < 4e-16, "largest difference {worst:e}");
        // exact quadrant points
        let quarter = [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI, -std::f64::consts::FRAC_PI_2];
        let (s, c) = sin_cos(Lanes(std::array::from_fn(|i| quarter[i % 4])));
        let expected_s = [0.0, 1.0, 0.0, -1.0];
        let expected_c = [1.0, 0.0, -1.0, 0.0];
        for i in 0..LANES {
            let (es, ec) = (expected_s[i % 4], expected_c[i % 4]);
            assert!((s.0[i] - es).abs() < 1e-15 && (c.0[i] - ec).abs() < 1e-15, "lane {i}");
        }
    }

    #[test]
    fn batched_heads_equal_head_poses_at_random_configurations() {
        for urdf in ["urdf/dacr.urdf", "tests/fixtures/urdf/three_pitch_links.urdf"] {
            let robot = Robot::load(Path::new(urdf), &RobotNames::default()).unwrap();
            let batch = HeadBatch::new(&robot);
            let mut rng = Xoshiro256PlusPlus::from_seed(11);
            for _ in 0..500 {
                let configs: [Vec<f64>; LANES] =
                    std::array::from_fn(|_| (0..robot.ndofs()).map(|_| (rng.next_f64() - 0.5) * 8.0).collect());
                let q: Vec<Lanes> = (0..robot.ndofs()).map(|d| Lanes(std::array::from_fn(|l| configs[l][d]))).collect();
                let heads = vectorised(Heads(&batch, &q));
                for (lane, config) in configs.iter().enumerate() {
                    let expected = crate::robot::kinematics::head_poses(&robot, config);
                    for arm in 0..2 {
                        let p = expected[arm].translation.vector;
                        for axis in 0..3 {
                            let got = heads[arm][axis].0[lane];
                            assert!(
                                (got - p[axis]).abs() < 1e-12,
                                "{urdf}: arm {arm} axis {axis} at {config:?}: {got} vs {}",
                                p[axis]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_vectorised_and_baseline_code_give_the_same_bits() {
        let robot = Robot::load(Path::new("urdf/dacr.urdf"), &RobotNames::default()).unwrap();
        let batch = HeadBatch::new(&robot);
        let mut rng = Xoshiro256PlusPlus::from_seed(3);
        for _ in 0..200 {
            let q: Vec<Lanes> = (0..7).map(|_| Lanes(std::array::from_fn(|_| rng.next_f64() * 5.0 - 1.0))).collect();
            let baseline = batch.heads(&q);
            assert_eq!(vectorised(Heads(&batch, &q)), baseline);
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor has AVX-512F.
                    assert_eq!(unsafe { super::with_avx512(Heads(&batch, &q)) }, baseline);
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2.
                    assert_eq!(unsafe { super::with_avx2(Heads(&batch, &q)) }, baseline);
                }
            }
        }
    }
}
