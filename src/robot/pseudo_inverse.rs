//! A ⇒ A⁺: the damped pseudo-inverse by singular value decomposition.
//!
//! A⁺ = V diag(σᵢ / (σᵢ² + λ²)) Uᵀ (damped least squares). With λ = 0 directions with
//! σᵢ = 0 are dropped, as in the Moore–Penrose inverse. The singular values are kept,
//! because the relative Jacobian J_R is rank-deficient along much of the paper's path
//! and the smallest of them says how close a configuration is to that.
//!
//! nalgebra's SVD of a 6 × n matrix allocates its factors when n is a run-time size, so
//! for n up to [`INLINE_JOINTS`] the matrix is copied into a fixed-size one of exactly
//! its width and decomposed on the stack: the same algorithm, operation for operation,
//! so the same bits. A wider matrix takes the dynamic SVD, to the same result.

use rapier3d::na::allocator::Allocator;
use rapier3d::na::{
    Const, DMatrix, DefaultAllocator, Dim, DimDiff, DimMin, DimMinimum, DimSub, Dyn, Matrix6xX, OMatrix, SVD, U1,
};

use crate::robot::INLINE_JOINTS;

// `by_width` in `damped_pseudo_inverse_into` lists every width from 1 to INLINE_JOINTS
const _: () = assert!(INLINE_JOINTS == 8);

/// A pseudo-inverse and the singular values it was made from.
#[derive(Clone, Debug)]
pub struct PseudoInverse {
    /// A⁺, n × m for an m × n matrix A.
    pub matrix: DMatrix<f64>,
    /// Singular values of A, largest first (min(m, n) of them).
    pub singular_values: Vec<f64>,
}

impl PseudoInverse {
    /// Room for the pseudo-inverse of a 6 × `ncols` matrix, zero until filled by
    /// [`damped_pseudo_inverse_into`].
    pub fn zeros(ncols: usize) -> PseudoInverse {
        PseudoInverse { matrix: DMatrix::zeros(ncols, 6), singular_values: Vec::with_capacity(6) }
    }

    /// The smallest singular value (0 for an empty matrix).
    pub fn min_singular_value(&self) -> f64 {
        self.singular_values.last().copied().unwrap_or(0.0)
    }
}

/// Why a pseudo-inverse could not be formed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PseudoInverseError {
    /// The matrix holds NaN or an infinity.
    #[error("the matrix has a non-finite entry")]
    NonFinite,
    /// The SVD iteration did not converge.
    #[error("the singular value decomposition did not converge")]
    NoConvergence,
}

/// The damped pseudo-inverse of `a` with damping `lambda` (≥ 0; 0 gives the
/// Moore–Penrose inverse).
pub fn damped_pseudo_inverse(a: &Matrix6xX<f64>, lambda: f64) -> Result<PseudoInverse, PseudoInverseError> {
    let mut out = PseudoInverse::zeros(a.ncols());
    damped_pseudo_inverse_into(a, lambda, &mut out)?;
    Ok(out)
}

/// [`damped_pseudo_inverse`] into `out`, reusing its storage: no allocation when `out`
/// was made by `PseudoInverse::zeros(a.ncols())` and `a` has at most
/// [`INLINE_JOINTS`] columns. On an error `out` is left as it was or partly written.
pub fn damped_pseudo_inverse_into(
    a: &Matrix6xX<f64>,
    lambda: f64,
    out: &mut PseudoInverse,
) -> Result<(), PseudoInverseError> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(PseudoInverseError::NonFinite);
    }
    // one fixed width per column count up to INLINE_JOINTS, dynamic beyond
    macro_rules! by_width {
        ($($n:literal)*) => {
            match a.ncols() {
                $($n => decompose::<Const<$n>>(a, lambda, out),)*
                _ => decompose::<Dyn>(a, lambda, out),
            }
        };
    }
    by_width!(1 2 3 4 5 6 7 8)
}

/// The SVD of `a` held at column dimension `C`, and A⁺ assembled from it into `out`.
fn decompose<C: Dim>(a: &Matrix6xX<f64>, lambda: f64, out: &mut PseudoInverse) -> Result<(), PseudoInverseError>
where
    Const<6>: DimMin<C>,
    DimMinimum<Const<6>, C>: DimSub<U1>,
    DefaultAllocator: Allocator<Const<6>, C>
        + Allocator<C>
        + Allocator<Const<6>>
        + Allocator<DimDiff<DimMinimum<Const<6>, C>, U1>>
        + Allocator<DimMinimum<Const<6>, C>, C>
        + Allocator<Const<6>, DimMinimum<Const<6>, C>>
        + Allocator<DimMinimum<Const<6>, C>>,
{
    let n = a.ncols();
    let held = OMatrix::<f64, Const<6>, C>::from_fn_generic(Const::<6>, C::from_usize(n), |r, c| a[(r, c)]);
    let svd = SVD::try_new_unordered(held, true, true, f64::EPSILON, 200).ok_or(PseudoInverseError::NoConvergence)?;
    let u = svd.u.as_ref().expect("U was requested");
    let v_t = svd.v_t.as_ref().expect("Vᵀ was requested");
    let sigma_of = |i: usize| svd.singular_values[i];

    // the singular values largest first (a stable sort: ties keep their order)
    let count = svd.singular_values.len();
    let mut order = [0, 1, 2, 3, 4, 5];
    let order = &mut order[..count];
    order.sort_by(|&i, &j| sigma_of(j).total_cmp(&sigma_of(i)));
    let largest = order.first().map_or(0.0, |&i| sigma_of(i));
    let cutoff = largest * f64::EPSILON * 8.0;
    let lambda2 = lambda * lambda;
    if out.matrix.shape() == (n, 6) {
        out.matrix.fill(0.0);
    } else {
        out.matrix = DMatrix::zeros(n, 6);
    }
    let matrix = &mut out.matrix;
    for &i in order.iter() {
        let sigma = sigma_of(i);
        let gain = if lambda2 > 0.0 {
            sigma / (sigma * sigma + lambda2)
        } else if sigma > cutoff {
            1.0 / sigma
        } else {
            0.0
        };
        if gain == 0.0 {
            continue;
        }
        // A⁺ += gain · vᵢ uᵢᵀ
        let u_i = u.column(i);
        let v_i = v_t.row(i);
        for r in 0..n {
            let vr = v_i[r] * gain;
            for c in 0..6 {
                matrix[(r, c)] += vr * u_i[c];
            }
        }
    }
    out.singular_values.clear();
    out.singular_values.extend(order.iter().map(|&i| sigma_of(i)));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::na::DVector;

    fn sample(n: usize) -> Matrix6xX<f64> {
        Matrix6xX::from_fn(n, |r, c| ((r * 7 + c * 3) as f64 * 0.37).sin() + if r == c { 2.0 } else { 0.0 })
    }

    #[test]
    fn full_rank_pseudo_inverse_is_a_right_inverse() {
        let a = sample(7);
        let p = damped_pseudo_inverse(&a, 0.0).unwrap();
        let product = &a * &p.matrix;
        assert!((product - DMatrix::<f64>::identity(6, 6)).norm() < 1e-12);
        // the Moore–Penrose conditions: A A⁺ A = A and A⁺ A A⁺ = A⁺
        let a_dyn = DMatrix::from_iterator(6, 7, a.iter().copied());
        assert!((&a_dyn * &p.matrix * &a_dyn - &a_dyn).norm() < 1e-12);
        assert!((&p.matrix * &a_dyn * &p.matrix - &p.matrix).norm() < 1e-12);
    }

    #[test]
    fn singular_values_are_sorted_and_match_a_diagonal_matrix() {
        let mut a = Matrix6xX::zeros(7);
        for (i, s) in [3.0, 0.5, 2.0, 0.0, 1.0, 4.0].iter().enumerate() {
            a[(i, i)] = *s;
        }
        let p = damped_pseudo_inverse(&a, 0.0).unwrap();
        assert_eq!(p.singular_values.len(), 6);
        let expected = [4.0, 3.0, 2.0, 1.0, 0.5, 0.0];
        for (got, want) in p.singular_values.iter().zip(expected) {
            assert!((got - want).abs() < 1e-14, "{:?}", p.singular_values);
        }
        assert_eq!(p.min_singular_value(), 0.0);
        // the zero direction is dropped, not inverted
        assert_eq!(p.matrix[(3, 3)], 0.0);
        assert!((p.matrix[(1, 1)] - 2.0).abs() < 1e-14);
    }

    #[test]
    fn damping_bounds_the_gain_of_small_singular_values() {
        let mut a = Matrix6xX::zeros(6);
        for i in 0..6 {
            a[(i, i)] = 1e-6;
        }
        let lambda = 0.1;
        let p = damped_pseudo_inverse(&a, lambda).unwrap();
        let x = &p.matrix * DVector::from_element(6, 1.0);
        // σ / (σ² + λ²) ≤ 1 / (2λ)
        assert!(x.amax() <= 1.0 / (2.0 * lambda));
        assert!((x[0] - 1e-6 / (1e-12 + 0.01)).abs() < 1e-15);
    }

    #[test]
    fn the_fixed_size_svd_gives_the_dynamic_ones_bits() {
        for (n, lambda) in [(7, 0.0), (7, 0.05), (6, 0.0), (4, 0.01), (9, 0.0)] {
            let mut a = sample(n);
            // a rank-deficient one too: a zero column, as the rail's in J_R
            a.column_mut(0).fill(0.0);
            let mut fixed = PseudoInverse::zeros(n);
            damped_pseudo_inverse_into(&a, lambda, &mut fixed).unwrap();
            let mut dynamic = PseudoInverse::zeros(n);
            decompose::<Dyn>(&a, lambda, &mut dynamic).unwrap();
            assert_eq!(fixed.singular_values, dynamic.singular_values, "n = {n}, λ = {lambda}");
            assert_eq!(fixed.matrix, dynamic.matrix, "n = {n}, λ = {lambda}");
        }
    }

    #[test]
    fn non_finite_input_is_an_error_not_a_panic() {
        let mut a = sample(7);
        a[(2, 3)] = f64::NAN;
        assert_eq!(damped_pseudo_inverse(&a, 0.01).unwrap_err(), PseudoInverseError::NonFinite);
    }
}
