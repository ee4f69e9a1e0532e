//! The observability Gramian of a stable discrete system, `W = sum_{k>=0} (A^k)' C' C A^k`, the
//! solution of the Stein (discrete Lyapunov) equation `A' W A - W + C' C = 0`.
//!
//! `x' W x` is the output energy `sum_k |y(k)|^2` of the free response from `x(0) = x`: a metric on
//! the state space that does not depend on its coordinates (under `x = T z` the Gramian becomes
//! `T' W T`, and `z' T' W T z = x' W x`). Computed by Smith's doubling, `W_{j+1} = W_j + A_j' W_j
//! A_j`, `A_{j+1} = A_j^2`, from `W_0 = C' C`, `A_0 = A`: after `j` steps `W_j` holds the first `2^j`
//! terms; the iteration stops when the update is below `1e-14` of `W` (relative, Frobenius), which
//! lightly damped modes reach in about `log2(40 / (1 - rho(A)))` steps (`rho = 0.9996`: 17).

use crate::check::{self, MatrixError};
use faer::Mat;

/// Doubling steps before giving up (`2^64` terms: only a pole on the unit circle gets here).
const MAX_STEPS: usize = 64;

/// Why the Gramian cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GramianError {
    #[error("gramian: {0}")]
    Matrix(#[from] MatrixError),
    /// The sum diverges or does not settle: `A` has a pole on or outside the unit circle.
    #[error("gramian: the system is not stable (the observability Gramian does not converge)")]
    Unstable,
}

/// The observability Gramian of `(A, C)` (module documentation).
pub fn observability_gramian(a: &Mat<f64>, c: &Mat<f64>) -> Result<Mat<f64>, GramianError> {
    let n = a.nrows();
    check::shape("a", a, n, n)?;
    check::shape("c", c, c.nrows(), n)?;
    check::finite("a", a)?;
    check::finite("c", c)?;
    let mut w = c.transpose() * c;
    let mut ak = a.clone();
    for _ in 0..MAX_STEPS {
        let update = ak.transpose() * &w * &ak;
        let (du, nw) = (update.norm_l2(), w.norm_l2());
        w += &update;
        if !du.is_finite() || !nw.is_finite() {
            return Err(GramianError::Unstable);
        }
        if du <= 1e-14 * nw.max(f64::MIN_POSITIVE) {
            return Ok(w);
        }
        ak = &ak * &ak;
    }
    Err(GramianError::Unstable)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lightly damped discrete oscillator: the Gramian solves the Stein equation, and it is the
    /// metric of the output energy whatever the coordinates (`T' W T` for `x = T z`).
    #[test]
    fn solves_the_stein_equation_in_any_coordinates() {
        let (r, th): (f64, f64) = (0.9996, 0.05);
        let a = Mat::from_fn(2, 2, |i, j| {
            r * [[th.cos(), -th.sin()], [th.sin(), th.cos()]][i][j]
        });
        let c = Mat::from_fn(1, 2, |_, j| [1.0, 0.3][j]);
        let w = observability_gramian(&a, &c).unwrap();
        let residual = a.transpose() * &w * &a - &w + c.transpose() * &c;
        assert!(residual.norm_l2() < 1e-9 * w.norm_l2(), "{residual:?}");
        let t = Mat::from_fn(2, 2, |i, j| [[2.0, 0.5], [-1.0, 3.0]][i][j]);
        let t_inv = Mat::from_fn(2, 2, |i, j| [[3.0, -0.5], [1.0, 2.0]][i][j] / 6.5);
        let wz = observability_gramian(&(&t_inv * &a * &t), &(&c * &t)).unwrap();
        let want = t.transpose() * &w * &t;
        assert!((&wz - &want).norm_l2() < 1e-8 * want.norm_l2());
    }

    #[test]
    fn an_unstable_system_is_a_named_error() {
        let a = Mat::from_fn(1, 1, |_, _| 1.01);
        let c = Mat::from_fn(1, 1, |_, _| 1.0);
        assert_eq!(
            observability_gramian(&a, &c).unwrap_err(),
            GramianError::Unstable
        );
    }
}
