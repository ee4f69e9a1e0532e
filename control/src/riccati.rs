//! The discrete algebraic Riccati equation (DARE) and the discrete LQR.
//!
//! Convention (the control form, as MATLAB `dare`/`dlqr` and scipy `solve_discrete_are`):
//!
//! ```text
//! P = A' P A - A' P B (R + B' P B)^-1 B' P A + Q,      K = (R + B' P B)^-1 B' P A,
//! ```
//!
//! for `x(k+1) = A x(k) + B u(k)` with the cost `sum x'Qx + u'Ru` and the law `u = -K x`. The
//! stabilising solution makes `A - B K` Schur stable. The estimation (Kalman) form is the dual
//! `(A', C', Qf, Rf)`, see [`crate::kalman`].
//!
//! Method: the structure-preserving doubling algorithm (SDA) of Chu, Fan, Lin, Wang
//! ("Structure-preserving algorithms for periodic discrete-time algebraic Riccati equations",
//! Int. J. Control 77, 2004; E.K.-W. Chu et al., Linear Algebra Appl. 396, 2005):
//!
//! ```text
//! A_0 = A, G_0 = B R^-1 B', H_0 = Q,   W_k = I + G_k H_k,
//! A_{k+1} = A_k W_k^-1 A_k,  G_{k+1} = G_k + A_k W_k^-1 G_k A_k',  H_{k+1} = H_k + A_k' H_k W_k^-1 A_k,
//! ```
//!
//! with `H_k -> P` quadratically when a stabilising solution exists. It never forms a Hamiltonian
//! or symplectic pencil, works with unstable `A` (the gamma-scaled designs of the paper's eq. 18
//! have poles outside the unit circle), and stays accurate when `P` is very ill conditioned
//! (cond(P) ~ 1e17 for the paper's 18-state augmented model): the iterates are sums of positive
//! semidefinite terms, so no cancellation happens in `H_k`. The result is then checked: finite,
//! symmetric, the relative residual of the equation below a tolerance, and `A - B K` Schur stable;
//! anything else is a named [`RiccatiError`].

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use num_complex::Complex64;

use crate::check::{finite, relative_asymmetry, shape, symmetrised, MatrixError};

/// Why the DARE has no (acceptable) stabilising solution, or the data are invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiccatiError {
    /// A matrix argument is malformed.
    #[error("riccati: {0}")]
    Matrix(#[from] MatrixError),
    /// `Q` or `R` is not symmetric (relative asymmetry `||M - M'||_F / ||M||_F`).
    #[error("riccati: `{field}` is not symmetric (relative asymmetry {asymmetry:e})")]
    NotSymmetric { field: &'static str, asymmetry: f64 },
    /// `R` is not positive definite (its Cholesky factorisation failed).
    #[error("riccati: `r` is not positive definite")]
    RNotPositiveDefinite,
    /// The doubling iteration did not settle: typically `(A, B)` is not stabilisable or `(Q, A)`
    /// has an unobservable mode on the unit circle, so no stabilising solution exists.
    #[error(
        "riccati: no stabilising solution (doubling did not converge in {iterations} steps, \
         last relative change {last_change:e}); check that (A, B) is stabilisable and (Q, A) \
         has no unobservable mode on the unit circle"
    )]
    NoConvergence { iterations: usize, last_change: f64 },
    /// The computed `P` leaves a closed loop `A - B K` that is not Schur stable (spectral
    /// radius not below `1 - STABILITY_MARGIN`).
    #[error(
        "riccati: no stabilising solution (closed-loop spectral radius {spectral_radius} is not \
         below 1)"
    )]
    NotStabilising { spectral_radius: f64 },
    /// The computed `P` does not satisfy the equation to the requested tolerance.
    #[error("riccati: relative residual {residual:e} above the tolerance {tolerance:e}")]
    Residual { residual: f64, tolerance: f64 },
    /// The eigenvalue solver failed on the closed-loop matrix.
    #[error("riccati: eigenvalue computation of the closed loop did not converge")]
    Eigen,
}

/// A closed loop counts as Schur stable when its spectral radius is below `1 - STABILITY_MARGIN`:
/// a mode left on the unit circle (unobservable from `Q`) comes out at `1 - O(rounding)`.
pub const STABILITY_MARGIN: f64 = 1e-10;

/// Iteration limits and acceptance tolerances of [`dare_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DareSettings {
    /// Maximum number of doubling steps (each squares the convergence factor; 60 is ample
    /// unless a closed-loop pole is within ~1e-15 of the unit circle).
    pub max_doublings: usize,
    /// Stop when `||H_{k+1} - H_k||_F <= change_tol ||H_{k+1}||_F`.
    pub change_tol: f64,
    /// Accept only if [`DareSolution::residual`] is below this.
    pub residual_tol: f64,
    /// Newton defect-correction steps after the doubling (each kept only if it lowers the
    /// residual); see [`dare_with`].
    pub max_refinements: usize,
}

impl Default for DareSettings {
    fn default() -> Self {
        Self {
            max_doublings: 100,
            change_tol: 1e-15,
            residual_tol: 1e-10,
            max_refinements: 3,
        }
    }
}

/// The stabilising solution of the DARE, with its quality figures.
#[derive(Clone, Debug)]
pub struct DareSolution {
    /// The symmetric positive semidefinite solution `P`.
    pub p: Mat<f64>,
    /// Relative residual `||A'PA - A'PB(R + B'PB)^-1 B'PA + Q - P||_F / (||A'PA||_F + ||Q||_F)`.
    pub residual: f64,
    /// Doubling steps taken.
    pub iterations: usize,
}

/// A discrete LQR design `u = -K x`.
#[derive(Clone, Debug)]
pub struct Lqr {
    /// The state-feedback gain `K = (R + B'PB)^-1 B'PA` (m x n).
    pub k: Mat<f64>,
    /// The DARE solution (cost-to-go matrix: the optimal cost from `x0` is `x0' P x0`).
    pub p: Mat<f64>,
    /// Eigenvalues of `A - B K`, sorted by decreasing modulus.
    pub closed_loop_poles: Vec<Complex64>,
    /// Relative residual of the DARE at `P` (see [`DareSolution::residual`]).
    pub residual: f64,
}

/// The stabilising solution of `P = A'PA - A'PB(R + B'PB)^-1 B'PA + Q` with default settings.
pub fn dare(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
) -> Result<DareSolution, RiccatiError> {
    dare_with(a, b, q, r, &DareSettings::default())
}

/// [`dare`] with explicit settings.
///
/// After the doubling, Newton's method in defect-correction form refines `P` (Hewer 1971):
/// with `A_c = A - B K(P)` and the residual `Res(P)`, the correction `X` solves the Stein
/// equation `X = A_c' X A_c + Res(P)` (by Smith's squared iteration `X <- X + F' X F`,
/// `F <- F^2`), and `P + X` is kept if its residual is smaller. At cond(P) ~ 1e17 (the paper's
/// 18-state design) the doubling alone leaves a relative residual ~2e-9; one correction brings
/// it to rounding level.
pub fn dare_with(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
    settings: &DareSettings,
) -> Result<DareSolution, RiccatiError> {
    validate(a, b, q, r)?;
    let n = a.nrows();
    let r_llt = r
        .llt(Side::Lower)
        .map_err(|_| RiccatiError::RNotPositiveDefinite)?;
    let mut ak = a.clone();
    let mut gk = symmetrised(&(b * r_llt.solve(b.transpose())));
    let mut hk = symmetrised(q);
    let eye = Mat::<f64>::identity(n, n);
    let mut iterations = 0;
    let mut last_change = f64::INFINITY;
    let mut converged = false;
    while iterations < settings.max_doublings {
        iterations += 1;
        let w = &eye + &gk * &hk;
        let lu = w.partial_piv_lu();
        // H_k W^-1 A_k = H_k (W^-1 A_k): one LU of W_k serves all three updates.
        let winv_a = lu.solve(&ak);
        let winv_g = lu.solve(&gk);
        let a_next = &ak * &winv_a;
        let g_next = symmetrised(&(&gk + &ak * &winv_g * ak.transpose()));
        let h_next = symmetrised(&(&hk + ak.transpose() * &hk * &winv_a));
        let change = (&h_next - &hk).norm_l2();
        let scale = h_next.norm_l2();
        if !(change.is_finite() && scale.is_finite()) {
            return Err(RiccatiError::NoConvergence {
                iterations,
                last_change: change,
            });
        }
        let rel_change = if scale > 0.0 { change / scale } else { change };
        // Converged: below the tolerance, or stalled at the rounding floor (a tiny change that
        // no longer shrinks).
        let stalled = rel_change < 1e-12 && rel_change >= last_change;
        last_change = rel_change;
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if rel_change <= settings.change_tol || stalled {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(RiccatiError::NoConvergence {
            iterations,
            last_change,
        });
    }
    let (p, k, residual) = refined(a, b, q, r, hk, settings.max_refinements)?;
    if residual > settings.residual_tol {
        return Err(RiccatiError::Residual {
            residual,
            tolerance: settings.residual_tol,
        });
    }
    let rho = spectral_radius(&closed_loop(a, b, &k))?;
    if rho >= 1.0 - STABILITY_MARGIN {
        return Err(RiccatiError::NotStabilising {
            spectral_radius: rho,
        });
    }
    Ok(DareSolution {
        p,
        residual,
        iterations,
    })
}

/// The discrete LQR `u = -K x` minimising `sum_k x(k)'Q x(k) + u(k)'R u(k)` subject to
/// `x(k+1) = A x(k) + B u(k)` (MATLAB `dlqr` convention, no cross term).
pub fn dlqr(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Result<Lqr, RiccatiError> {
    let sol = dare(a, b, q, r)?;
    let (k, residual) = gain_and_residual(a, b, q, r, &sol.p)?;
    let closed_loop_poles = eigenvalues_by_modulus(&closed_loop(a, b, &k))?;
    Ok(Lqr {
        k,
        p: sol.p,
        closed_loop_poles,
        residual,
    })
}

/// Eigenvalues of a square matrix sorted by decreasing modulus (ties: by real, then imaginary
/// part), the order used for closed-loop pole lists throughout the crate.
pub fn eigenvalues_by_modulus(m: &Mat<f64>) -> Result<Vec<Complex64>, RiccatiError> {
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    let mut e = m.eigenvalues().map_err(|_| RiccatiError::Eigen)?;
    e.sort_by(|x, y| {
        (y.norm(), y.re, y.im)
            .partial_cmp(&(x.norm(), x.re, x.im))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(e)
}

/// Largest eigenvalue modulus.
pub fn spectral_radius(m: &Mat<f64>) -> Result<f64, RiccatiError> {
    Ok(eigenvalues_by_modulus(m)?
        .first()
        .map(|z| z.norm())
        .unwrap_or(0.0))
}

/// `A - B K`.
pub fn closed_loop(a: &Mat<f64>, b: &Mat<f64>, k: &Mat<f64>) -> Mat<f64> {
    a - b * k
}

/// Up to `max_steps` defect corrections of `p`, each kept only if it lowers the residual.
fn refined(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
    mut p: Mat<f64>,
    max_steps: usize,
) -> Result<(Mat<f64>, Mat<f64>, f64), RiccatiError> {
    let (mut k, mut residual) = gain_and_residual(a, b, q, r, &p)?;
    for _ in 0..max_steps {
        let ac = closed_loop(a, b, &k);
        if spectral_radius(&ac)? >= 1.0 {
            break;
        }
        let defect = residual_matrix(a, b, q, &p, &k);
        let Some(x) = stein(&ac, &defect) else { break };
        let candidate = symmetrised(&(&p + &x));
        let (k_new, res_new) = gain_and_residual(a, b, q, r, &candidate)?;
        if res_new.is_nan() || res_new >= residual {
            break;
        }
        p = candidate;
        k = k_new;
        residual = res_new;
    }
    Ok((p, k, residual))
}

/// The solution of `X = F' X F + W` for Schur-stable `F` by Smith's squared iteration
/// (`X <- X + F' X F`, `F <- F^2`); `None` if it does not settle in 64 squarings.
fn stein(f: &Mat<f64>, w: &Mat<f64>) -> Option<Mat<f64>> {
    let mut x = w.clone();
    let mut fk = f.clone();
    for _ in 0..64 {
        let term = fk.transpose() * &x * &fk;
        let size = x.norm_l2();
        x = symmetrised(&(&x + &term));
        if !size.is_finite() {
            return None;
        }
        if term.norm_l2() <= 1e-17 * size {
            return Some(x);
        }
        fk = &fk * &fk;
    }
    None
}

/// `Res(P) = A'PA - A'PB K + Q - P` for `K = (R + B'PB)^-1 B'PA`.
fn residual_matrix(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    p: &Mat<f64>,
    k: &Mat<f64>,
) -> Mat<f64> {
    let pa = p * a;
    let apa = a.transpose() * &pa;
    symmetrised(&(&apa - a.transpose() * (p * b) * k + q - p))
}

/// `K = (R + B'PB)^-1 B'PA` and the relative residual of the DARE at `P`.
fn gain_and_residual(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
    p: &Mat<f64>,
) -> Result<(Mat<f64>, f64), RiccatiError> {
    let pa = p * a;
    let pb = p * b;
    let s = symmetrised(&(r + b.transpose() * &pb));
    let s_llt = s
        .llt(Side::Lower)
        .map_err(|_| RiccatiError::RNotPositiveDefinite)?;
    let k = s_llt.solve(b.transpose() * &pa);
    let apa = a.transpose() * &pa;
    let res = residual_matrix(a, b, q, p, &k);
    let scale = apa.norm_l2() + q.norm_l2();
    let residual = if scale > 0.0 {
        res.norm_l2() / scale
    } else {
        res.norm_l2()
    };
    Ok((k, residual))
}

fn validate(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Result<(), RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    shape("a", a, n, n)?;
    shape("b", b, n, m)?;
    shape("q", q, n, n)?;
    shape("r", r, m, m)?;
    for (field, x) in [("a", a), ("b", b), ("q", q), ("r", r)] {
        finite(field, x)?;
    }
    for (field, x) in [("q", q), ("r", r)] {
        let asymmetry = relative_asymmetry(x);
        if asymmetry > 1e-12 {
            return Err(RiccatiError::NotSymmetric { field, asymmetry });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn scalar_dare_matches_closed_form() {
        // p = a^2 p - a^2 p^2 b^2 / (r + b^2 p) + q with a = 2, b = 1, q = 1, r = 1:
        // p^2 - 4p - 1 = 0 -> p = 2 + sqrt(5).
        let s = dare(
            &mat(&[&[2.0]]),
            &mat(&[&[1.0]]),
            &mat(&[&[1.0]]),
            &mat(&[&[1.0]]),
        )
        .unwrap();
        assert!((s.p[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-13);
    }

    /// `dare(a, b, q, 1)` must fail with one of the two "no stabilising solution" errors.
    fn assert_no_stabilising_solution(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>) {
        let e = dare(a, b, q, &mat(&[&[1.0]])).unwrap_err();
        assert!(
            matches!(
                e,
                RiccatiError::NoConvergence { .. } | RiccatiError::NotStabilising { .. }
            ),
            "{e}"
        );
    }

    #[test]
    fn unstabilisable_pair_is_a_named_error() {
        // The unstable mode 1.5 is not reachable from u.
        let a = mat(&[&[1.5, 0.0], &[0.0, 0.5]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let q = Mat::<f64>::identity(2, 2);
        assert_no_stabilising_solution(&a, &b, &q);
    }

    #[test]
    fn unobservable_mode_on_the_unit_circle_is_a_named_error() {
        // z = 1 is stabilisable but not seen by Q: no stabilising solution exists.
        let a = mat(&[&[1.0, 0.0], &[0.0, 0.5]]);
        let b = mat(&[&[1.0], &[1.0]]);
        let q = mat(&[&[0.0, 0.0], &[0.0, 1.0]]);
        assert_no_stabilising_solution(&a, &b, &q);
    }

    #[test]
    fn bad_inputs_are_named_errors() {
        let a = Mat::<f64>::identity(2, 2);
        let b = mat(&[&[1.0], &[0.0]]);
        let q = Mat::<f64>::identity(2, 2);
        assert!(matches!(
            dare(&a, &b, &q, &mat(&[&[-1.0]])),
            Err(RiccatiError::RNotPositiveDefinite)
        ));
        assert!(matches!(
            dare(&a, &b, &mat(&[&[1.0, 1.0], &[0.0, 1.0]]), &mat(&[&[1.0]])),
            Err(RiccatiError::NotSymmetric { field: "q", .. })
        ));
        assert!(matches!(
            dare(&a, &b, &q, &Mat::<f64>::identity(2, 2)),
            Err(RiccatiError::Matrix(MatrixError::Dimension {
                field: "r",
                ..
            }))
        ));
        let mut bad = q.clone();
        bad[(1, 0)] = f64::NAN;
        assert!(matches!(
            dare(&bad, &b, &q, &mat(&[&[1.0]])),
            Err(RiccatiError::Matrix(MatrixError::NonFinite {
                field: "a",
                row: 1,
                col: 0
            }))
        ));
    }
}
