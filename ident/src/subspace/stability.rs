//! Stability enforcement by reflection of unstable poles.
//!
//! With `A = V diag(lambda) V^-1`, every unstable eigenvalue is mirrored: discrete
//! `lambda -> 1 / conj(lambda)` (same frequency, `|z| -> 1/|z|`), continuous
//! `lambda -> -conj(lambda)` (same frequency, damping sign flipped); the two agree under the
//! bilinear map. Conjugate pairs stay conjugate, so `V diag(lambda') V^-1` is real. C is kept
//! and B, D are re-solved by least squares afterwards.

use super::SubspaceError;
use crate::lti::{Domain, StateSpace};
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

fn is_unstable(l: Complex64, domain: Domain) -> bool {
    match domain {
        Domain::Continuous => l.re >= 0.0,
        Domain::Discrete { .. } => l.norm() >= 1.0,
    }
}

fn mirrored(l: Complex64, domain: Domain) -> Result<Complex64, SubspaceError> {
    let on_boundary = match domain {
        Domain::Continuous => l.re == 0.0,
        Domain::Discrete { .. } => l.norm() == 1.0,
    };
    if on_boundary {
        return Err(SubspaceError::NotStabilizable {
            pole: format!("{l:.6e}"),
        });
    }
    Ok(match domain {
        Domain::Continuous => -l.conj(),
        Domain::Discrete { .. } => 1.0 / l.conj(),
    })
}

/// A with its unstable poles mirrored, and how many were mirrored (A itself if none).
pub fn reflect(a: &Mat<f64>, domain: Domain) -> Result<(Mat<f64>, usize), SubspaceError> {
    let n = a.nrows();
    let evd = a
        .eigen()
        .map_err(|_| SubspaceError::Numerical("eigendecomposition did not converge".into()))?;
    let (v, s) = (evd.U(), evd.S());
    let lambdas: Vec<Complex64> = (0..n).map(|i| s[i]).collect();
    let count = lambdas.iter().filter(|&&l| is_unstable(l, domain)).count();
    if count == 0 {
        return Ok((a.clone(), 0));
    }
    let mut new = Vec::with_capacity(n);
    for &l in &lambdas {
        new.push(if is_unstable(l, domain) {
            mirrored(l, domain)?
        } else {
            l
        });
    }
    // A' = V diag(new) V^-1 = (V^-T (V diag(new))^T)^T.
    let v = v.to_owned();
    let vl = Mat::<Complex64>::from_fn(n, n, |i, j| v[(i, j)] * new[j]);
    let at = v.transpose().partial_piv_lu().solve(vl.transpose());
    let out = Mat::<f64>::from_fn(n, n, |i, j| at[(j, i)].re);
    if out.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
        return Err(SubspaceError::Numerical(
            "A has no basis of eigenvectors; poles cannot be mirrored".into(),
        ));
    }
    Ok((out, count))
}

/// `Ok` if the model is stable, else the first unstable pole as a named error.
pub fn check_stable(sys: &StateSpace) -> Result<(), SubspaceError> {
    for l in sys.poles()? {
        if is_unstable(l, sys.domain()) {
            return Err(SubspaceError::NotStabilizable {
                pole: format!("{l:.6e}"),
            });
        }
    }
    Ok(())
}
