//! A and C from the estimated extended observability matrix (MAL96 eqs. (15)–(16)).
//!
//! With `U_s` the first n basis columns (`qp x n`) and `J1`, `J2`, `J3` selecting the first
//! `q - 1` block rows, the last `q - 1` block rows and the first block row:
//! `A = (J1 U_s)^+ (J2 U_s)` (least squares, QR), `C = J3 U_s`.
//! The zero-padded variant `A = U_s^+ [J2 U_s; 0]` (Chui & Maciejowski, "Realization of stable
//! models with subspace methods", Automatica 32(11), 1996) is stable by construction: A is then a
//! compression of a nilpotent shift, so its spectral radius is below 1.

use super::{Stability, SubspaceError};
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

/// `(A, C)` of order n from the basis (rows: q block rows of p outputs).
pub fn a_and_c(
    basis: &Mat<f64>,
    n: usize,
    p: usize,
    stability: Stability,
) -> Result<(Mat<f64>, Mat<f64>), SubspaceError> {
    let rows = basis.nrows();
    let us = basis.get(.., ..n);
    let a = match stability {
        Stability::Shift => {
            let mut rhs = Mat::<f64>::zeros(rows, n);
            rhs.get_mut(..rows - p, ..).copy_from(us.get(p.., ..));
            us.qr().solve_lstsq(&rhs)
        }
        Stability::None | Stability::Reflect => {
            us.get(..rows - p, ..).qr().solve_lstsq(us.get(p.., ..))
        }
    };
    let c = us.get(..p, ..).to_owned();
    if a.col_iter().any(|col| col.iter().any(|x| !x.is_finite())) {
        return Err(SubspaceError::Numerical(
            "the shift equation is singular (order above the data's rank?)".into(),
        ));
    }
    Ok((a, c))
}
