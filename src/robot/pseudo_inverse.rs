//! A ⇒ A⁺: the damped pseudo-inverse by singular value decomposition.
//!
//! A⁺ = V diag(σᵢ / (σᵢ² + λ²)) Uᵀ (damped least squares). With λ = 0 directions with
//! σᵢ = 0 are dropped, as in the Moore–Penrose inverse. The singular values are kept,
//! because the relative Jacobian J_R is rank-deficient along much of the paper's path
//! and the smallest of them says how close a configuration is to that.

use rapier3d::na::{Const, DMatrix, Dyn, Matrix6xX, SVD};

/// A pseudo-inverse and the singular values it was made from.
#[derive(Clone, Debug)]
pub struct PseudoInverse {
    /// A⁺, n × m for an m × n matrix A.
    pub matrix: DMatrix<f64>,
    /// Singular values of A, largest first (min(m, n) of them).
    pub singular_values: Vec<f64>,
}

impl PseudoInverse {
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
    if a.iter().any(|v| !v.is_finite()) {
        return Err(PseudoInverseError::NonFinite);
    }
    let svd: SVD<f64, Const<6>, Dyn> =
        SVD::try_new_unordered(a.clone(), true, true, f64::EPSILON, 200).ok_or(PseudoInverseError::NoConvergence)?;
    let u = svd.u.as_ref().expect("U was requested");
    let v_t = svd.v_t.as_ref().expect("Vᵀ was requested");
    let n = v_t.ncols();
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let largest = order.first().map_or(0.0, |&i| svd.singular_values[i]);
    let cutoff = largest * f64::EPSILON * 8.0;
    let lambda2 = lambda * lambda;
    let mut matrix = DMatrix::zeros(n, 6);
    for &i in &order {
        let sigma = svd.singular_values[i];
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
    Ok(PseudoInverse { matrix, singular_values: order.iter().map(|&i| svd.singular_values[i]).collect() })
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
    fn non_finite_input_is_an_error_not_a_panic() {
        let mut a = sample(7);
        a[(2, 3)] = f64::NAN;
        assert_eq!(damped_pseudo_inverse(&a, 0.01).unwrap_err(), PseudoInverseError::NonFinite);
    }
}
