//! B and D by linear least squares on the FRF, given A and C (MAL96 eq. (19); Pintelon &
//! Schoukens §10.3).
//!
//! `(B, D) = argmin sum_k w_k^2 || G_k - D - C (x_k I - A)^-1 B ||_F^2` with `x_k = z_k` or
//! `s_k = j omega_k`. Column j of `G_k` depends only on column j of B and D, with the same
//! regressor `Phi_k = [C (x_k I - A)^-1, I_p]` for every column, so one real least-squares
//! problem (rows `[Re; Im]` of every line, QR) gives all m columns at once.
//!
//! The regressor is formed in a state basis `T` where it is cheap, and `B = T B_T` after the
//! solve (`C (xI - A)^-1 B = C T (xI - T^-1 A T)^-1 T^-1 B`):
//! - the real modal basis ([`crate::modal::real_modal_basis`]: `T^-1 A T` block diagonal with
//!   blocks `[[a, b], [-b, a]]` for the pairs `a +- jb`): O(n p) per line, used when
//!   `cond(T) = ||T||_F ||T^-1||_F` is at most [`MAX_MODAL_CONDITION`];
//! - otherwise the original basis, `C (xI - A)^-1 = ((xI - A^T)^-1 C^T)^T` with A^T reduced once
//!   to Hessenberg form ([`crate::freqresp::Resolvent`]), O(n^2 p) per line.
//!
//! The regressor lives in the [`Workspace`] and is factored there (Householder QR in place,
//! `Q^T` applied to the right-hand side, back substitution on R).

use super::householder::qr_in_place;
use super::workspace::{view, Workspace};
use super::{Feedthrough, SubspaceError};
use crate::freqresp::{Resolvent, ResolventScratch};
use crate::linalg::norm_fro;
use crate::lti::{Domain, StateSpace};
use crate::modal::{real_modal_basis, Block};
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// Largest condition number of the modal basis for which it is used (the solution's relative
/// error grows with it).
pub const MAX_MODAL_CONDITION: f64 = 1e6;

/// `C (xI - A)^-1 T` at one point at a time, for a basis `T` (see the module documentation).
enum Regressor {
    Modal {
        /// `T`, `n x n`.
        t: Mat<f64>,
        /// `C T`, `p x n`.
        ct: Mat<f64>,
        /// In the order of `T`'s columns.
        blocks: Vec<Block>,
    },
    Hessenberg {
        resolvent: Resolvent,
        scratch: ResolventScratch,
        /// `(xI - A^T)^-1 C^T`, `n x p`.
        out: Mat<Complex64>,
    },
}

impl Regressor {
    fn new(a: &Mat<f64>, c: &Mat<f64>) -> Result<Self, SubspaceError> {
        match Self::modal(a, c) {
            Some(modal) => Ok(modal),
            None => Self::hessenberg(a, c),
        }
    }

    /// The original basis, through the Hessenberg form of `A^T`.
    fn hessenberg(a: &Mat<f64>, c: &Mat<f64>) -> Result<Self, SubspaceError> {
        let n = a.nrows();
        // The dual system (A^T, C^T, I, 0): its transfer function is (xI - A^T)^-1 C^T.
        let dual = StateSpace::with_default_names(
            Domain::Continuous,
            a.transpose().to_owned(),
            c.transpose().to_owned(),
            crate::linalg::eye(n),
            Mat::zeros(n, c.nrows()),
        )?;
        let resolvent = Resolvent::new(&dual);
        Ok(Self::Hessenberg {
            scratch: resolvent.scratch(),
            resolvent,
            out: Mat::zeros(n, c.nrows()),
        })
    }

    /// The real modal basis ([`real_modal_basis`]), or `None`: no modal basis, or `cond(T)`
    /// above [`MAX_MODAL_CONDITION`].
    fn modal(a: &Mat<f64>, c: &Mat<f64>) -> Option<Self> {
        let (t, blocks) = real_modal_basis(a).ok()?;
        let t_inv = t.partial_piv_lu().solve(crate::linalg::eye(a.nrows()));
        let condition = norm_fro(&t) * norm_fro(&t_inv);
        if !(condition.is_finite() && condition <= MAX_MODAL_CONDITION) {
            return None;
        }
        Some(Self::Modal {
            ct: c * &t,
            t,
            blocks,
        })
    }

    /// `C (xI - A)^-1 T` (`p x n`) into `rows`; false when `x` is a pole or the result is not
    /// finite.
    fn eval(&mut self, x: Complex64, rows: &mut Mat<Complex64>) -> bool {
        match self {
            Self::Modal { ct, blocks, .. } => {
                let mut finite = true;
                for o in 0..ct.nrows() {
                    let mut s = 0;
                    for block in blocks.iter() {
                        match *block {
                            Block::Real(l) => {
                                let v = ct[(o, s)] / (x - l);
                                finite &= v.is_finite();
                                rows[(o, s)] = v;
                            }
                            Block::Pair { re, im } => {
                                // [c1 c2] [[x - re, -im], [im, x - re]]^-1.
                                let xa = x - re;
                                let inv = 1.0 / (xa * xa + im * im);
                                let (c1, c2) = (ct[(o, s)], ct[(o, s + 1)]);
                                let r1 = (xa * c1 - c2 * im) * inv;
                                let r2 = (xa * c2 + c1 * im) * inv;
                                finite &= r1.is_finite() && r2.is_finite();
                                rows[(o, s)] = r1;
                                rows[(o, s + 1)] = r2;
                            }
                        }
                        s += block.width();
                    }
                }
                finite
            }
            Self::Hessenberg {
                resolvent,
                scratch,
                out,
            } => {
                if !resolvent.eval_into(x, scratch, out.as_mut()) {
                    return false;
                }
                for o in 0..rows.nrows() {
                    for s in 0..rows.ncols() {
                        rows[(o, s)] = out[(s, o)];
                    }
                }
                true
            }
        }
    }

    /// `B = T B_T` (nothing to do in the original basis).
    fn to_original(&self, b_t: Mat<f64>) -> Mat<f64> {
        match self {
            Self::Modal { t, .. } => t * b_t,
            Self::Hessenberg { .. } => b_t,
        }
    }
}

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
    let mut regressor = Regressor::new(a, c)?;
    let mut ct = Mat::<Complex64>::zeros(p, n);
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
        if !regressor.eval(x, &mut ct) {
            return Err(SubspaceError::Numerical(format!(
                "line {k}: the frequency coincides with a pole"
            )));
        }
        for o in 0..p {
            let row = 2 * (k * p + o);
            for s in 0..n {
                let v = ct[(o, s)] * w;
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
    let b = regressor.to_original(theta.get(..n, ..).to_owned());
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modal_regressor_is_the_resolvent_in_the_modal_basis() {
        // Two pairs and a real pole, not in modal form: C (xI - A)^-1 T from the modal form
        // equals the Hessenberg resolvent times T.
        let n = 5;
        let a = Mat::from_fn(n, n, |i, j| {
            let base = [
                [-0.3, 9.0, 0.5, 0.0, 0.2],
                [-9.0, -0.3, 0.0, 0.4, 0.0],
                [0.1, 0.0, -0.2, 25.0, 0.3],
                [0.0, 0.2, -25.0, -0.2, 0.0],
                [0.0, 0.1, 0.0, 0.2, -4.0],
            ];
            base[i][j]
        });
        let c = Mat::from_fn(2, n, |i, j| 1.0 + (i * n + j) as f64 * 0.37);
        let mut modal = Regressor::modal(&a, &c).expect("well-conditioned modal basis");
        let mut plain = Regressor::hessenberg(&a, &c).unwrap();
        let Regressor::Modal { t, .. } = &modal else {
            unreachable!()
        };
        let t = t.to_owned();
        let tc = Mat::from_fn(n, n, |i, j| Complex64::new(t[(i, j)], 0.0));
        let (mut rm, mut rp) = (Mat::zeros(2, n), Mat::zeros(2, n));
        for x in [
            Complex64::new(0.0, 3.0),
            Complex64::new(0.1, 24.0),
            Complex64::new(-1.0, 0.5),
        ] {
            assert!(modal.eval(x, &mut rm) && plain.eval(x, &mut rp));
            let expected = &rp * &tc;
            let err = (&rm - &expected).norm_max() / expected.norm_max();
            assert!(err < 1e-12, "{x}: {err:e}");
        }
        let b_t = Mat::from_fn(n, 1, |i, _| i as f64);
        assert_eq!(modal.to_original(b_t.clone()), &t * &b_t);
        assert_eq!(plain.to_original(b_t.clone()), b_t);
    }
}
