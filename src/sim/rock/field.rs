//! (`FieldSpec`, the rock block) ⇒ `StrengthField`: a seeded, correlated lognormal strength multiplier.
//!
//! The multiplier has mean 1 everywhere in the block and scales UCS and tensile
//! strength alike. How it is made, with ℓ the correlation length of an axis (`correlation_along` for x
//! and y, `correlation_across` for z):
//! 1. A lattice over the block with spacing ℓ/3 per axis, its node 0 at the block's
//!    least corner, padded on every side by the kernel radius R (below), so that the
//!    nodes at the block's edges are as random as those in the middle.
//! 2. A standard normal at every node of the padded lattice, by Box–Muller from the
//!    project's stream: each line of nodes along z is chunk (ix << 32 | iy) of
//!    `Xoshiro256PlusPlus::for_chunk(seed, ROCK_STREAM, chunk)` (eight lines drawn at
//!    once, in the lanes of `Xoshiro256PlusPlusX8`). A node's number thus
//!    depends on the seed, the spacings and its place from the least corner only: a
//!    block grown at its far ends (a finer cell, a larger depth) keeps the field it had.
//! 3. Smoothing by a separable Gaussian kernel of σ = ℓ/2 per axis (1.5 lattice
//!    spacings), truncated at 3σ (R = 4 spacings), divided by its L2 norm: every node of
//!    the result g is a standard normal exactly, and the covariance of g is close to
//!    exp(−d²/ℓ²) along an axis (white noise smoothed by a Gaussian of σ has a Gaussian
//!    covariance of variance 2σ², so the correlation falls to 1/e at d = ℓ).
//! 4. The multiplier m = exp(s·g − s²/2), s = sqrt(ln(1 + cov²)): lognormal with mean 1
//!    and coefficient of variation `cov` at every node; cov = 0 gives exactly 1.
//! 5. [`StrengthField::multiplier`] interpolates the nodes' multipliers trilinearly
//!    (outside the block: clamped to its edge). A mean of nodes keeps the mean 1
//!    everywhere; between nodes it lowers the CoV, to 0.92·cov at the centre of a
//!    lattice cell and 0.95·cov on average over the block (from the correlation
//!    e^(−1/9) of neighbouring nodes).
//!
//! Box–Muller, ln, sin, cos and exp are written out here (Taylor series on reduced
//! arguments, IEEE additions, multiplications and divisions only), so the numbers a seed
//! gives do not change with a library version or a platform's maths library, whose
//! `ln`, `cos` and `exp` Rust does not promise to be the same everywhere. They agree
//! with the standard library's to about 1e-15.
//!
//! Cost: a 12 m × 6 m × 4 m block (y, z, x) with the default correlation lengths has
//! 25 × 73 × 181 nodes, 505,000 normals with the padding: 4.0 ms in a release build
//! on this project's machine (a Xeon with AVX-512; best of 30, the median 8 ms while
//! other builds shared its two cores), about half of it Box–Muller.

use crate::io::random::{Xoshiro256PlusPlus, Xoshiro256PlusPlusX8};

use super::lanes::{Kernel, LANES, vectorised};
use crate::scenario::rock::FieldSpec;

/// The random stream of the strength field ("ROCK" in ASCII), apart from the streams of
/// the run seeds (0), the sweep draws and the workspace samples (1 to 3).
pub const ROCK_STREAM: u64 = 0x524F_434B;

/// The smoothing kernel's σ in lattice spacings (σ = ℓ/2, spacing ℓ/3).
const SIGMA_NODES: f64 = 1.5;

/// The kernel's radius in lattice spacings: 3σ, truncated.
const RADIUS: usize = 4;

/// The most nodes of the padded lattice (64 MiB of normals).
pub const MAX_NODES: usize = 1 << 23;

/// A lognormal multiplier of strength over the rock block (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct StrengthField {
    /// Node (0, 0, 0) in W, m.
    origin: [f64; 3],
    /// Lattice spacing per axis, m.
    spacing: [f64; 3],
    /// Nodes per axis (at least 2).
    nodes: [usize; 3],
    /// The multiplier at node (ix, iy, iz), at (ix·n_y + iy)·n_z + iz.
    values: Vec<f64>,
}

impl StrengthField {
    /// The field of `spec` over the box [`min`, `max`] (m, in W). Refuses a box that is
    /// not finite or inside out, a spec that `RockSpec::validate` would refuse, and a
    /// lattice of more than [`MAX_NODES`] nodes.
    pub fn generate(spec: &FieldSpec, min: [f64; 3], max: [f64; 3]) -> Result<StrengthField, String> {
        let finite_box = (0..3).all(|a| min[a].is_finite() && max[a].is_finite() && min[a] <= max[a]);
        if !finite_box {
            return Err(format!("the strength field's block {min:?}..{max:?} is not a finite box"));
        }
        let lengths = [spec.correlation_along, spec.correlation_along, spec.correlation_across];
        if !(spec.cov >= 0.0 && spec.cov < 2.0 && lengths.iter().all(|l| l.is_finite() && *l > 0.0)) {
            return Err(format!("the strength field {spec:?} has a cov outside [0, 2) or a length not > 0"));
        }

        // the lattice: spacing ℓ/3, enough nodes to cover the block, at least two
        let spacing = lengths.map(|l| l / 3.0);
        let counts: [f64; 3] = std::array::from_fn(|a| ((max[a] - min[a]) / spacing[a]).ceil().max(1.0) + 1.0);
        let padded = counts.iter().map(|n| n + 2.0 * RADIUS as f64).product::<f64>();
        if padded.is_nan() || padded > MAX_NODES as f64 {
            return Err(format!(
                "the strength field's lattice over the {:.1} m × {:.1} m × {:.1} m rock block would have {padded:.0} \
                 nodes (at most {MAX_NODES}): lengthen `strength_field.correlation_along` or \
                 `strength_field.correlation_across`, or model a smaller block",
                max[0] - min[0],
                max[1] - min[1],
                max[2] - min[2]
            ));
        }
        let nodes = counts.map(|n| n as usize);
        let mut field = StrengthField { origin: min, spacing, nodes, values: Vec::new() };
        let s2 = ln(1.0 + spec.cov * spec.cov);
        if s2 == 0.0 {
            field.values = vec![1.0; nodes.iter().product()];
            return Ok(field);
        }

        field.values = vectorised(Lognormal { seed: spec.seed, nodes, s2 });
        Ok(field)
    }

    /// The multiplier at `p` (m, in W): trilinear between the lattice's nodes, the
    /// nearest point of the block outside it (a NaN coordinate gives NaN).
    pub fn multiplier(&self, p: [f64; 3]) -> f64 {
        let mut base = [0usize; 3];
        let mut t = [0.0; 3];
        for a in 0..3 {
            let last = (self.nodes[a] - 1) as f64;
            let f = ((p[a] - self.origin[a]) / self.spacing[a]).clamp(0.0, last);
            let k = (f as usize).min(self.nodes[a] - 2);
            base[a] = k;
            t[a] = f - k as f64;
        }
        let (sx, sy) = (self.nodes[1] * self.nodes[2], self.nodes[2]);
        let v = &self.values;
        let at = base[0] * sx + base[1] * sy + base[2];
        let lerp = |a: f64, b: f64, t: f64| a + t * (b - a);
        let along_z = |k: usize| lerp(v[k], v[k + 1], t[2]);
        let x0 = lerp(along_z(at), along_z(at + sy), t[1]);
        let x1 = lerp(along_z(at + sx), along_z(at + sx + sy), t[1]);
        lerp(x0, x1, t[0])
    }

    /// Node (0, 0, 0) in W, m.
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// Lattice spacing per axis, m.
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }

    /// Nodes per axis.
    pub fn nodes(&self) -> [usize; 3] {
        self.nodes
    }
}

/// The multipliers of the lattice's nodes (steps 2 to 4 of the module doc).
struct Lognormal {
    seed: u64,
    nodes: [usize; 3],
    /// s² = ln(1 + cov²).
    s2: f64,
}

impl Kernel for Lognormal {
    type Output = Vec<f64>;

    #[inline(always)]
    fn run(self) -> Vec<f64> {
        let Lognormal { seed, nodes, s2 } = self;

        // white standard normals on the padded lattice, a chunk of the stream per line along z
        let r = RADIUS;
        let m = [nodes[0] + 2 * r, nodes[1] + 2 * r, nodes[2] + 2 * r];
        let mut noise = vec![0.0; m[0] * m[1] * m[2]];
        for (group, lines) in noise.chunks_mut(LANES * m[2]).enumerate() {
            let rng = std::array::from_fn(|k| {
                let line = group * LANES + k;
                Xoshiro256PlusPlus::for_chunk(seed, ROCK_STREAM, ((line / m[1]) as u64) << 32 | (line % m[1]) as u64)
            });
            fill_normals(&mut Xoshiro256PlusPlusX8::new(rng), lines, m[2]);
        }

        // smooth along x, then y, then z, each pass dropping that axis' padding
        let w = kernel();
        let mut smooth = vec![0.0; nodes[0] * m[1] * m[2]];
        convolve_planes(&noise, &mut smooth, m[1] * m[2], &w);
        noise.truncate(nodes[0] * nodes[1] * m[2]);
        for ix in 0..nodes[0] {
            let (src, dst) = (&smooth[ix * m[1] * m[2]..][..m[1] * m[2]], &mut noise[ix * nodes[1] * m[2]..]);
            convolve_planes(src, &mut dst[..nodes[1] * m[2]], m[2], &w);
        }
        smooth.truncate(nodes[0] * nodes[1] * nodes[2]);
        for (src, dst) in noise.chunks_exact(m[2]).zip(smooth.chunks_exact_mut(nodes[2])) {
            convolve_line(src, dst, &w);
        }

        // the lognormal multiplier
        let s = s2.sqrt();
        for g in &mut smooth {
            *g = exp(s * *g - 0.5 * s2);
        }
        smooth
    }
}

/// The half kernel w_0..=w_R: exp(−k²/2σ²), scaled so that w_0² + 2Σ w_k² = 1.
fn kernel() -> [f64; RADIUS + 1] {
    let mut w: [f64; RADIUS + 1] = std::array::from_fn(|k| exp(-((k * k) as f64) / (2.0 * SIGMA_NODES * SIGMA_NODES)));
    let norm = (w[0] * w[0] + 2.0 * w[1..].iter().map(|x| x * x).sum::<f64>()).sqrt();
    for x in &mut w {
        *x /= norm;
    }
    w
}

/// `dst` block b = Σ_k w_|k| · `src` block (b + R + k), blocks of `size` numbers: the
/// smoothing along the slowest axis of `src` (whole planes or rows at once), in tiles of
/// the blocks so that the 2R + 1 inputs of a tile stay in the cache.
#[inline(always)]
fn convolve_planes(src: &[f64], dst: &mut [f64], size: usize, w: &[f64; RADIUS + 1]) {
    const TILE: usize = 1024;
    let blocks = dst.len() / size;
    for start in (0..size).step_by(TILE) {
        let len = TILE.min(size - start);
        for b in 0..blocks {
            let input = |k: usize| &src[(b + k) * size + start..][..len];
            let taps: [&[f64]; 2 * RADIUS + 1] = std::array::from_fn(input);
            convolve_taps(&taps, &mut dst[b * size + start..][..len], w);
        }
    }
}

/// `dst`[i] = Σ_k w_|k| · `src`[i + R + k]: the smoothing along a line.
#[inline(always)]
fn convolve_line(src: &[f64], dst: &mut [f64], w: &[f64; RADIUS + 1]) {
    let n = dst.len();
    let taps: [&[f64]; 2 * RADIUS + 1] = std::array::from_fn(|k| &src[k..][..n]);
    convolve_taps(&taps, dst, w);
}

/// `out`[i] = w_0·taps[R][i] + Σ_k w_k·(taps[R − k][i] + taps[R + k][i]), in this order.
#[inline(always)]
fn convolve_taps(taps: &[&[f64]; 2 * RADIUS + 1], out: &mut [f64], w: &[f64; RADIUS + 1]) {
    let n = out.len();
    let taps: [&[f64]; 2 * RADIUS + 1] = std::array::from_fn(|k| &taps[k][..n]);
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = w[0] * taps[RADIUS][i];
        for k in 1..=RADIUS {
            acc += w[k] * (taps[RADIUS - k][i] + taps[RADIUS + k][i]);
        }
        *o = acc;
    }
}

/// Standard normals into up to [`LANES`] lines of `length` one after another in
/// `lines`, line k from lane k of `rng`, two from each pair of draws (Box–Muller); the
/// second of a line's last pair is dropped when `length` is odd.
#[inline(always)]
fn fill_normals(rng: &mut Xoshiro256PlusPlusX8, lines: &mut [f64], length: usize) {
    let count = lines.len() / length;
    for pair in 0..length.div_ceil(2) {
        let (a, b) = (rng.next_u64(), rng.next_u64());
        let (mut z0, mut z1) = ([0.0; LANES], [0.0; LANES]);
        for k in 0..LANES {
            (z0[k], z1[k]) = normal_pair(a[k], b[k]);
        }
        for k in 0..count {
            let line = &mut lines[k * length..][..length];
            line[2 * pair] = z0[k];
            if 2 * pair + 1 < length {
                line[2 * pair + 1] = z1[k];
            }
        }
    }
}

// eight lines of normals at once, one per lane of `Xoshiro256PlusPlusX8`
const _: () = assert!(LANES == 8);

/// 1.0 as bits.
const ONE: u64 = 0x3FF0_0000_0000_0000;

/// 2^52 as bits: an integer n < 2^52 or'ed into its mantissa reads 2^52 + n, exactly.
const TWO_52: u64 = 0x4330_0000_0000_0000;

/// Box–Muller from two 64-bit draws, branch-free: radius sqrt(−2 ln u1) with
/// u1 = 1 − (top 52 bits of `a`)·2⁻⁵² in (0, 1]; angle 2π·k·2⁻⁵², k the top 52 bits of
/// `b`, taken as the nearest quarter turn plus a rest in [−π/4, π/4] (both exact);
/// (r cos, r sin).
#[inline(always)]
fn normal_pair(a: u64, b: u64) -> (f64, f64) {
    let u1 = 2.0 - f64::from_bits(ONE | (a >> 12));
    let radius = (-2.0 * ln(u1)).sqrt();
    let turn = b >> 12;
    let quarter = (turn + (1 << 49)) >> 50;
    let rest = turn.wrapping_sub(quarter << 50).wrapping_add(1 << 50);
    let rest = f64::from_bits(TWO_52 | rest) - (f64::from_bits(TWO_52) + (1u64 << 50) as f64);
    let (s, c) = sin_cos(rest * (std::f64::consts::FRAC_PI_2 / (1u64 << 50) as f64));
    // quarter 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c); 4: as 0
    let (x, y) = if quarter & 1 == 0 { (c, s) } else { (s, c) };
    let flip_x = ((quarter ^ (quarter >> 1)) & 1) << 63;
    let flip_y = ((quarter >> 1) & 1) << 63;
    (radius * f64::from_bits(x.to_bits() ^ flip_x), radius * f64::from_bits(y.to_bits() ^ flip_y))
}

/// ln x for a positive normal x, branch-free: x = m·2^e with m in [√½, √2),
/// ln m = 2 atanh((m − 1)/(m + 1)) by its series to the 23rd power (truncation below 1e-19).
#[inline(always)]
fn ln(x: f64) -> f64 {
    const INV_ODD: [f64; 12] = {
        let mut c = [0.0; 12];
        let mut k = 0;
        while k < 12 {
            c[k] = 1.0 / (2 * k + 1) as f64;
            k += 1;
        }
        c
    };
    let bits = x.to_bits();
    let e = f64::from_bits(TWO_52 | (bits >> 52)) - (f64::from_bits(TWO_52) + 1023.0);
    let m = f64::from_bits((bits & 0x000F_FFFF_FFFF_FFFF) | ONE);
    let high = m > std::f64::consts::SQRT_2;
    let (m, e) = if high { (0.5 * m, e + 1.0) } else { (m, e) };
    let f = (m - 1.0) / (m + 1.0);
    let f2 = f * f;
    let mut p = INV_ODD[11];
    for c in INV_ODD[..11].iter().rev() {
        p = c + f2 * p;
    }
    e * std::f64::consts::LN_2 + 2.0 * f * p
}

/// (sin x, cos x) for |x| ≤ π/4, Taylor to x¹⁷ and x¹⁶ (truncation below 1e-17).
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    const S: [f64; 8] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362880.0,
        -1.0 / 39916800.0,
        1.0 / 6227020800.0,
        -1.0 / 1307674368000.0,
        1.0 / 355687428096000.0,
    ];
    const C: [f64; 8] = [
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40320.0,
        -1.0 / 3628800.0,
        1.0 / 479001600.0,
        -1.0 / 87178291200.0,
        1.0 / 20922789888000.0,
    ];
    let x2 = x * x;
    let (mut s, mut c) = (S[7], C[7]);
    for k in (0..7).rev() {
        s = S[k] + x2 * s;
        c = C[k] + x2 * c;
    }
    (x + x * x2 * s, 1.0 + x2 * c)
}

/// e^y, branch-free: y = k·ln 2 + r with |r| ≤ ln 2 / 2 (Cody–Waite, fdlibm's split of
/// ln 2), e^r by Taylor to r¹³ (truncation below 1e-17), times 2^k from its bits. y is
/// clamped to [−708, 709], where 2^k stays a normal number; NaN stays NaN.
#[inline(always)]
fn exp(y: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const ROUND: f64 = 6_755_399_441_055_744.0; // 1.5·2^52: adding it rounds to an integer
    const INV_FACTORIAL: [f64; 14] = {
        let mut c = [1.0; 14];
        let mut n = 1;
        while n < 14 {
            c[n] = c[n - 1] / n as f64;
            n += 1;
        }
        c
    };
    let y = y.clamp(-708.0, 709.0);
    let t = y * std::f64::consts::LOG2_E + ROUND;
    let k = t - ROUND;
    let r = (y - k * LN2_HI) - k * LN2_LO;
    let mut p = INV_FACTORIAL[13];
    for c in INV_FACTORIAL[..13].iter().rev() {
        p = c + r * p;
    }
    // t's mantissa holds k over ROUND's
    let k_bits = t.to_bits().wrapping_sub(ROUND.to_bits()).wrapping_add(1023);
    p * f64::from_bits(k_bits << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(seed: u64, cov: f64) -> FieldSpec {
        FieldSpec { seed, cov, ..FieldSpec::default() }
    }

    #[test]
    fn our_ln_sin_cos_and_exp_agree_with_the_standard_library() {
        let mut rng = Xoshiro256PlusPlus::for_chunk(5, 0, 0);
        for _ in 0..100_000 {
            let u = 1.0 - rng.next_f64();
            let (ours, std) = (ln(u), u.ln());
            assert!((ours - std).abs() <= 1e-15 * std.abs() + 1e-17, "ln {u}: {ours} vs {std}");
            let x = (rng.next_f64() - 0.5) * std::f64::consts::FRAC_PI_2;
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() < 3e-16 && (c - x.cos()).abs() < 3e-16, "sin, cos {x}: {s}, {c}");
            let y = (rng.next_f64() - 0.5) * 40.0;
            assert!((exp(y) / y.exp() - 1.0).abs() < 1e-15, "exp {y}: {} vs {}", exp(y), y.exp());
        }
        for u in [f64::MIN_POSITIVE, 2f64.powi(-53), 0.5, 1.0] {
            assert!((ln(u) - u.ln()).abs() <= 1e-15 * u.ln().abs().max(1.0), "ln at {u}");
        }
        assert_eq!(exp(0.0), 1.0, "e^0 exactly");
        assert_eq!(exp(-0.0), 1.0, "e^-0 exactly");
        assert!(exp(f64::NAN).is_nan(), "e^NaN");
        assert!(exp(-1e9) > 0.0 && exp(1e9).is_finite(), "clamped at both ends");
    }

    #[test]
    fn box_muller_is_the_textbook_formula() {
        let mut rng = Xoshiro256PlusPlus::for_chunk(9, 0, 0);
        for _ in 0..100_000 {
            let (a, b) = (rng.next_u64(), rng.next_u64());
            let u1 = 1.0 - (a >> 12) as f64 / 2f64.powi(52);
            let u2 = (b >> 12) as f64 / 2f64.powi(52);
            let r = (-2.0 * u1.ln()).sqrt();
            let angle = 2.0 * std::f64::consts::PI * u2;
            let (z0, z1) = normal_pair(a, b);
            assert!((z0 - r * angle.cos()).abs() < 1e-13, "cos part at u = ({u1}, {u2}): {z0}");
            assert!((z1 - r * angle.sin()).abs() < 1e-13, "sin part at u = ({u1}, {u2}): {z1}");
        }
    }

    #[test]
    fn the_kernel_has_unit_norm_and_the_gaussian_shape() {
        let w = kernel();
        let norm2 = w[0] * w[0] + 2.0 * w[1..].iter().map(|x| x * x).sum::<f64>();
        assert!((norm2 - 1.0).abs() < 1e-15, "L2 norm² {norm2}");
        for (k, wk) in w.iter().enumerate() {
            let shape = (-((k * k) as f64) / 4.5).exp();
            assert!((wk / w[0] - shape).abs() < 1e-15, "tap {k}: {} vs {shape}", wk / w[0]);
        }
    }

    #[test]
    fn a_seed_gives_one_field_and_another_seed_another() {
        let (min, max) = ([0.0, -3.0, 0.0], [2.0, 3.0, 2.0]);
        let a = StrengthField::generate(&spec(7, 0.2), min, max).unwrap();
        let b = StrengthField::generate(&spec(7, 0.2), min, max).unwrap();
        let c = StrengthField::generate(&spec(8, 0.2), min, max).unwrap();
        assert_eq!(a, b, "same seed, same field");
        let p = [1.1, 0.3, 0.77];
        assert_eq!(a.multiplier(p).to_bits(), b.multiplier(p).to_bits(), "same seed, same bits at a point");
        let differ = a.values.iter().zip(&c.values).filter(|(x, y)| x != y).count();
        assert_eq!(differ, a.values.len(), "another seed changes every node ({differ} of {})", a.values.len());
    }

    #[test]
    fn the_vector_code_gives_the_baseline_codes_bits() {
        let lattice = || Lognormal { seed: 5, nodes: [9, 14, 23], s2: (1.0f64 + 0.09).ln() };
        let (fast, plain) = (vectorised(lattice()), crate::sim::rock::lanes::baseline(lattice()));
        let same = fast.iter().zip(&plain).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same && fast.len() == 9 * 14 * 23, "vectorised and baseline multipliers agree bit for bit");
    }

    #[test]
    fn a_block_grown_at_its_far_ends_keeps_its_field() {
        let small = StrengthField::generate(&spec(3, 0.3), [0.0, 0.0, 0.0], [1.0, 2.0, 1.0]).unwrap();
        let large = StrengthField::generate(&spec(3, 0.3), [0.0, 0.0, 0.0], [3.0, 2.5, 1.7]).unwrap();
        let ([nx, ny, nz], [_, my, mz]) = (small.nodes, large.nodes);
        assert!(large.nodes.iter().zip(&small.nodes).all(|(l, s)| l > s), "the large block has more nodes");
        for ix in 0..nx {
            for iy in 0..ny {
                for iz in 0..nz {
                    let (a, b) = (small.values[(ix * ny + iy) * nz + iz], large.values[(ix * my + iy) * mz + iz]);
                    assert_eq!(a, b, "node ({ix}, {iy}, {iz})");
                }
            }
        }
    }

    #[test]
    fn no_scatter_is_exactly_one_everywhere() {
        let f = StrengthField::generate(&spec(1, 0.0), [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]).unwrap();
        for p in [[0.0, 0.0, 0.0], [0.31, 0.77, 0.123], [-5.0, 9.0, 0.5], [1.0, 1.0, 1.0]] {
            assert_eq!(f.multiplier(p), 1.0, "cov 0 at {p:?}");
        }
        assert!(f.values.iter().all(|&v| v == 1.0), "every node");
    }

    #[test]
    fn bad_blocks_and_oversized_lattices_are_refused_not_panicked_on() {
        let ok = spec(1, 0.2);
        assert!(StrengthField::generate(&ok, [0.0; 3], [f64::NAN, 1.0, 1.0]).is_err(), "NaN corner");
        assert!(StrengthField::generate(&ok, [1.0, 0.0, 0.0], [0.0, 1.0, 1.0]).is_err(), "inside out");
        let fine = FieldSpec { correlation_across: 1e-5, ..ok };
        let err = StrengthField::generate(&fine, [0.0; 3], [4.0, 10.0, 5.0]).unwrap_err();
        assert!(err.contains("correlation_across"), "the fix is named: {err}");
        let point = StrengthField::generate(&ok, [1.0; 3], [1.0; 3]).unwrap();
        assert!(point.multiplier([1.0; 3]).is_finite(), "a block of one point still has a field");
        assert!(point.multiplier([f64::NAN; 3]).is_nan(), "NaN in, NaN out");
    }

    /// A 20 m × 20 m × 4 m block: about V / θ³ = 11,500 independent samples for
    /// θ = √π ℓ (the scale of fluctuation of exp(−d²/ℓ²)), so the sample mean of the
    /// multiplier has a standard error of 0.2/√11,500 = 0.0019 and the sample CoV one
    /// of about 0.2/√(2·11,500) = 0.0013: we allow four of each.
    #[test]
    fn the_multiplier_has_mean_one_the_cov_asked_for_and_a_gaussian_correlation() {
        let cov = 0.2;
        let f = StrengthField::generate(&spec(11, cov), [0.0, 0.0, 0.0], [20.0, 20.0, 4.0]).unwrap();
        let n = f.values.len() as f64;
        let mean = f.values.iter().sum::<f64>() / n;
        let var = f.values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!((mean - 1.0).abs() < 4.0 * 0.0019, "mean over {n} nodes: {mean}");
        assert!((var.sqrt() / mean - cov).abs() < 4.0 * 0.0013, "CoV at the nodes: {}", var.sqrt() / mean);

        // correlation at one correlation length: three spacings along each axis. The
        // multiplier's correlation for a Gaussian one ρ = e^-1 is (e^(s²ρ) − 1)/(e^(s²) − 1);
        // the lattice, the truncation and sampling move it by ~0.02: we allow 0.05.
        let s2 = (1.0 + cov * cov).ln();
        let expected = ((s2 * (-1f64).exp()).exp() - 1.0) / (s2.exp() - 1.0);
        let [nx, ny, nz] = f.nodes;
        let at = |ix: usize, iy: usize, iz: usize| f.values[(ix * ny + iy) * nz + iz];
        for (axis, step) in [("x", [3, 0, 0]), ("y", [0, 3, 0]), ("z", [0, 0, 3])] {
            let (mut sum, mut count) = (0.0, 0.0);
            for ix in 0..nx - step[0] {
                for iy in 0..ny - step[1] {
                    for iz in 0..nz - step[2] {
                        sum += (at(ix, iy, iz) - mean) * (at(ix + step[0], iy + step[1], iz + step[2]) - mean);
                        count += 1.0;
                    }
                }
            }
            let rho = sum / count / var;
            assert!((rho - expected).abs() < 0.05, "correlation at one length along {axis}: {rho} vs {expected:.3}");
        }

        // between nodes: the mean stays 1, the CoV falls to about 0.95·cov (module doc);
        // 40,000 random points, correlated, are worth fewer: we allow 3 %
        let mut rng = Xoshiro256PlusPlus::for_chunk(2, 0, 0);
        let samples: Vec<f64> = (0..40_000)
            .map(|_| f.multiplier([rng.next_f64() * 20.0, rng.next_f64() * 20.0, rng.next_f64() * 4.0]))
            .collect();
        let m = samples.iter().sum::<f64>() / samples.len() as f64;
        let sd = (samples.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (samples.len() as f64 - 1.0)).sqrt();
        let rho1 = (-1.0f64 / 9.0).exp();
        let expected_cov = cov * ((2.0 + rho1) / 3.0f64).powf(1.5);
        assert!((m - 1.0).abs() < 0.01, "mean between nodes: {m}");
        assert!((sd / m / expected_cov - 1.0).abs() < 0.03, "CoV between nodes: {} vs {expected_cov:.4}", sd / m);
    }
}
