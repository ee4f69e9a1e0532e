//! The bilinear map between continuous and discrete time, `s = alpha (z - 1)/(z + 1)`
//! (MAL96 §V; Pintelon & Schoukens §10.2).
//!
//! On the imaginary axis, `s = j omega` maps to `z = exp(j omega_d)` with
//! `omega_d = 2 atan(omega / alpha)`, and `G_d(exp(j omega_d)) = G(j omega)` exactly, where
//! `G_d` has the order of G. The state-space relations are
//! `A = alpha (A_d + I)^-1 (A_d - I)`, `B = sqrt(2 alpha) (A_d + I)^-1 B_d`,
//! `C = sqrt(2 alpha) C_d (A_d + I)^-1`, `D = D_d - C_d (A_d + I)^-1 B_d`.
//! `alpha` (rad/s) sets which frequency lands at `z = j` (`omega = alpha`); `alpha = 2 / T` is
//! Tustin's rule. A continuous D = 0 gives `D_d = C (alpha I - A)^-1 B != 0`.

use super::SubspaceError;
use crate::linalg::eye;
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// `z = exp(j 2 atan(omega / alpha))`, the image of `s = j omega`.
pub fn z_of_omega(omega: f64, alpha: f64) -> Complex64 {
    Complex64::from_polar(1.0, 2.0 * (omega / alpha).atan())
}

/// Continuous `(A, C)` from discrete `(A_d, C_d)`; B and D are re-solved afterwards on the
/// continuous data, so only these two are mapped.
pub fn to_continuous(
    ad: &Mat<f64>,
    cd: &Mat<f64>,
    alpha: f64,
) -> Result<(Mat<f64>, Mat<f64>), SubspaceError> {
    let n = ad.nrows();
    let i = eye(n);
    let plus = ad + &i;
    let lu = plus.partial_piv_lu();
    let a = faer::Scale(alpha) * lu.solve(ad - &i);
    // C_d (A_d + I)^-1 = ((A_d + I)^-T C_d^T)^T.
    let c_t = plus.transpose().partial_piv_lu().solve(cd.transpose());
    let c = faer::Scale((2.0 * alpha).sqrt()) * c_t.transpose();
    let finite = |m: &Mat<f64>| m.col_iter().all(|col| col.iter().all(|x| x.is_finite()));
    if !finite(&a) || !finite(&c) {
        return Err(SubspaceError::PoleAtMinusOne);
    }
    Ok((a, c))
}
