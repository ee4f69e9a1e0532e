//! B and D by linear least squares on the FRF, given A and C (MAL96 eq. (19); Pintelon &
//! Schoukens §10.3).
//!
//! `(B, D) = argmin sum_k w_k^2 || G_k - D - C (x_k I - A)^-1 B ||_F^2` with `x_k = z_k` or
//! `s_k = j omega_k`. Column j of `G_k` depends only on column j of B and D, with the same
//! regressor `Phi_k = [C (x_k I - A)^-1, I_p]` for every column, so one real least-squares
//! problem (rows `[Re; Im]` of every line, QR) gives all m columns at once. `C (xI - A)^-1` is
//! evaluated as `((xI - A^T)^-1 C^T)^T` with A^T reduced once to Hessenberg form
//! ([`crate::freqresp::Resolvent`]), O(n^2 p) per line. The regressor lives in the
//! [`Workspace`] and is factored there (Householder QR in place, `Q^T` applied to the right-hand
//! side, back substitution on R).

use super::householder::qr_in_place;
use super::workspace::{view, Workspace};
use super::{Feedthrough, SubspaceError};
use crate::freqresp::Resolvent;
use crate::lti::{Domain, StateSpace};
use faer::Mat;
use num_complex::Complex64;

/// `(B, D)`; D is zero with [`Feedthrough::Zero`].
pub fn solve_bd(
    a: &Mat<f64>,
    c: &Mat<f64>,
    points: &[Complex64],
    g: &[Mat<Complex64>],
    weights: &[f64],
    feedthrough: Feedthrough,
    ws: &mut Workspace,
) -> Result<(Mat<f64>, Mat<f64>), SubspaceError> {
    let n = a.nrows();
    let (p, m) = (g[0].nrows(), g[0].ncols());
    let nd = match feedthrough {
        Feedthrough::Estimate => p,
        Feedthrough::Zero => 0,
    };
    // The dual system (A^T, C^T, I, 0): its transfer function is (xI - A^T)^-1 C^T.
    let dual = StateSpace::with_default_names(
        Domain::Continuous,
        a.transpose().to_owned(),
        c.transpose().to_owned(),
        crate::linalg::eye(n),
        Mat::zeros(n, p),
    )?;
    let resolvent = Resolvent::new(&dual);
    let mut scratch = resolvent.scratch();
    let mut ct = Mat::<Complex64>::zeros(n, p);
    let rows = 2 * points.len() * p;
    if rows < n + nd {
        return Err(SubspaceError::Numerical(format!(
            "least squares for B, D has {rows} equations for {} unknowns per input",
            n + nd
        )));
    }
    let mut phi = view(&mut ws.regressor, rows, n + nd);
    phi.fill(0.0);
    let mut y = view(&mut ws.rhs, rows, m);
    for (k, (&x, gk)) in points.iter().zip(g).enumerate() {
        let w = weights[k];
        if !resolvent.eval_into(x, &mut scratch, ct.as_mut()) {
            return Err(SubspaceError::Numerical(format!(
                "line {k}: the frequency coincides with a pole"
            )));
        }
        for o in 0..p {
            let row = 2 * (k * p + o);
            for s in 0..n {
                let v = ct[(s, o)] * w;
                phi[(row, s)] = v.re;
                phi[(row + 1, s)] = v.im;
            }
            if nd > 0 {
                phi[(row, n + o)] = w;
            }
            for j in 0..m {
                let v = gk[(o, j)] * w;
                y[(row, j)] = v.re;
                y[(row + 1, j)] = v.im;
            }
        }
    }
    let theta = solve_lstsq_in_place(phi, y);
    if theta
        .col_iter()
        .any(|col| col.iter().any(|v| !v.is_finite()))
    {
        return Err(SubspaceError::Numerical(
            "least squares for B, D is singular".into(),
        ));
    }
    let b = theta.get(..n, ..).to_owned();
    let d = if nd > 0 {
        theta.get(n.., ..).to_owned()
    } else {
        Mat::zeros(p, m)
    };
    Ok((b, d))
}

/// The least-squares solution of `phi theta = y` (`phi` tall, full column rank), both
/// overwritten: Householder QR of `phi` in place, `Q^T y`, back substitution on the top rows.
fn solve_lstsq_in_place(mut phi: faer::MatMut<'_, f64>, mut y: faer::MatMut<'_, f64>) -> Mat<f64> {
    use faer::linalg::triangular_solve;
    let cols = phi.ncols();
    qr_in_place(phi.as_mut()).apply_transpose(phi.as_ref(), y.as_mut());
    let mut theta = y.get(..cols, ..).to_owned();
    triangular_solve::solve_upper_triangular_in_place(
        phi.get(..cols, ..),
        theta.as_mut(),
        faer::Par::Seq,
    );
    theta
}
