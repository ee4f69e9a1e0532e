//! Hildreth's quadratic programming procedure (L. Wang, *Model Predictive Control System Design
//! and Implementation Using MATLAB*, Springer 2009, section 2.4, `QPhild`).
//!
//! Problem: `min_x 1/2 x'Ex + x'F` subject to `M x <= b`, with `E` symmetric positive definite.
//! Dual: with `H = M E^-1 M'` and `K = b + M E^-1 F`, maximise `-1/2 l'Hl - l'K - 1/2 F'E^-1F`
//! over `l >= 0` by coordinate ascent (one *sweep* updates every multiplier once):
//!
//! ```text
//! l_i <- max(0, -(K_i + sum_{j != i} H_ij l_j) / H_ii),        x = -E^-1 (F + M' l).
//! ```
//!
//! Structure (after clarabel): [`HildrethSettings`] (limits, tolerance, warm start) and the
//! constant problem data `E`, `M` go to [`Hildreth::new`], which factorises and preallocates
//! everything; [`Hildreth::solve`] takes the data that change every sample (`F`, `b`) and
//! allocates nothing; the answer is a [`QpSolution`] with a [`QpStatus`].
//!
//! Differences from Wang's `QPhild`, each deliberate:
//! - **Relative stopping rule** `||l_new - l_old||_2 <= rel_tol ||l_new||_2` instead of the
//!   absolute `||dl||^2 < 1e-7`, which stops early whenever the multipliers are small
//!   (REFERENCE.md section 10 item 2: "converged" in 31 sweeps with an error of 2.3e3);
//! - an iteration limit large enough to converge (Wang's 38 sweeps leave a median error of 1.5e-5
//!   on random QPs) and a [`QpStatus::NotConverged`] flag when it is hit: this is what conflicting
//!   (infeasible) or badly scaled constraints produce, as the dual then has no finite maximiser;
//! - **warm start** from the previous call's multipliers (when that call converged), which cuts
//!   the sweeps when the active set changes little from sample to sample.
//!
//! As in `QPhild`, if the unconstrained minimiser `-E^-1 F` satisfies all constraints it is
//! returned at once (zero sweeps).

use crate::check::{self, MatrixError};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};

/// Why a QP cannot be set up or a call's data are unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QpError {
    /// A matrix or vector argument is malformed.
    #[error("qp: {0}")]
    Matrix(#[from] MatrixError),
    /// `E` is not symmetric positive definite.
    #[error("qp: the Hessian `e` is not symmetric positive definite")]
    HessianNotPositiveDefinite,
    /// A constraint row of `M` is zero (its dual diagonal `H_ii` vanishes).
    #[error("qp: constraint row {row} of `m` is zero")]
    ZeroConstraintRow { row: usize },
    /// `F` or `b` has a NaN or infinite entry.
    #[error("qp: `{field}` has a non-finite entry at [{index}]")]
    NonFiniteData { field: &'static str, index: usize },
}

/// Limits and tolerances of [`Hildreth`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HildrethSettings {
    /// Maximum number of sweeps over all multipliers.
    pub max_sweeps: usize,
    /// Relative stopping tolerance on the multiplier change of one sweep.
    pub rel_tol: f64,
    /// Start from the previous call's multipliers when that call converged.
    pub warm_start: bool,
}

impl Default for HildrethSettings {
    /// `max_sweeps = 5000`, `rel_tol = 1e-13`, warm start on: converged to ~1e-12 on the
    /// reference's random QPs (at most 553 sweeps needed there).
    fn default() -> Self {
        Self {
            max_sweeps: 5000,
            rel_tol: 1e-13,
            warm_start: true,
        }
    }
}

/// Outcome of one [`Hildreth::solve`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpStatus {
    /// The unconstrained minimiser is feasible; no multiplier is active.
    Unconstrained,
    /// The stopping rule was met: `x` is optimal to the tolerance.
    Solved,
    /// The sweep limit was reached: `x` is the current (suboptimal, possibly infeasible) iterate.
    /// Conflicting constraints end here (the dual is unbounded).
    NotConverged,
}

/// The answer of the last [`Hildreth::solve`].
#[derive(Clone, Debug)]
pub struct QpSolution {
    /// Primal solution `x` (n entries).
    pub x: Vec<f64>,
    /// Lagrange multipliers `l >= 0` (one per constraint row).
    pub multipliers: Vec<f64>,
    /// How the solve ended.
    pub status: QpStatus,
    /// Sweeps used.
    pub sweeps: usize,
    /// `max(0, max_i (M x - b)_i)`: the worst constraint violation of `x`.
    pub max_violation: f64,
}

/// Hildreth's dual coordinate-ascent QP solver for fixed `E` and `M`.
#[derive(Clone, Debug)]
pub struct Hildreth {
    settings: HildrethSettings,
    n: usize,
    nc: usize,
    /// `E^-1`, row-major n x n.
    e_inv: Vec<f64>,
    /// `M`, row-major nc x n.
    m: Vec<f64>,
    /// `E^-1 M'`, row-major n x nc.
    e_inv_mt: Vec<f64>,
    /// `H = M E^-1 M'`, row-major nc x nc.
    h: Vec<f64>,
    /// `K = b - M x_unc` of the current call.
    k: Vec<f64>,
    /// Multipliers before the current sweep.
    previous: Vec<f64>,
    /// Whether the multipliers in `solution` may seed the next call.
    warm: bool,
    solution: QpSolution,
}

impl Hildreth {
    /// Factorise `E` (n x n, symmetric positive definite) and precompute the dual Hessian for
    /// the constraint matrix `M` (nc x n; `nc` may be 0).
    pub fn new(e: &Mat<f64>, m: &Mat<f64>, settings: HildrethSettings) -> Result<Self, QpError> {
        let n = e.nrows();
        let nc = m.nrows();
        check::shape("e", e, n, n)?;
        check::shape("m", m, nc, n)?;
        check::finite("e", e)?;
        check::finite("m", m)?;
        if check::relative_asymmetry(e) > 1e-12 {
            return Err(QpError::HessianNotPositiveDefinite);
        }
        let e_inv = check::symmetrised(e)
            .llt(Side::Lower)
            .map_err(|_| QpError::HessianNotPositiveDefinite)?
            .inverse();
        let e_inv_mt = &e_inv * m.transpose();
        let h = m * &e_inv_mt;
        for row in 0..nc {
            if h[(row, row)].is_nan() || h[(row, row)] <= 0.0 {
                return Err(QpError::ZeroConstraintRow { row });
            }
        }
        let row_major = |a: &Mat<f64>| -> Vec<f64> {
            (0..a.nrows())
                .flat_map(|i| (0..a.ncols()).map(move |j| a[(i, j)]))
                .collect()
        };
        Ok(Self {
            settings,
            n,
            nc,
            e_inv: row_major(&e_inv),
            m: row_major(m),
            e_inv_mt: row_major(&e_inv_mt),
            h: row_major(&h),
            k: vec![0.0; nc],
            previous: vec![0.0; nc],
            warm: false,
            solution: QpSolution {
                x: vec![0.0; n],
                multipliers: vec![0.0; nc],
                status: QpStatus::Unconstrained,
                sweeps: 0,
                max_violation: 0.0,
            },
        })
    }

    /// Number of decision variables.
    pub fn nvars(&self) -> usize {
        self.n
    }

    /// Number of constraint rows.
    pub fn nconstraints(&self) -> usize {
        self.nc
    }

    /// The settings in use.
    pub fn settings(&self) -> &HildrethSettings {
        &self.settings
    }

    /// Change limits or tolerance (no reallocation).
    pub fn set_settings(&mut self, settings: HildrethSettings) {
        self.settings = settings;
    }

    /// Forget the warm start: the next call starts from zero multipliers.
    pub fn reset(&mut self) {
        self.warm = false;
    }

    /// The last answer.
    pub fn solution(&self) -> &QpSolution {
        &self.solution
    }

    /// Solve `min 1/2 x'Ex + x'F s.t. M x <= b` for this call's `F` (n) and `b` (nc).
    /// Allocates nothing (errors aside).
    pub fn solve(&mut self, f: &[f64], b: &[f64]) -> Result<&QpSolution, QpError> {
        check::length("f", f, self.n)?;
        check::length("b", b, self.nc)?;
        for (field, v) in [("f", f), ("b", b)] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(QpError::NonFiniteData { field, index });
            }
        }
        let n = self.n;
        let nc = self.nc;
        // x_unc = -E^-1 F.
        let x = &mut self.solution.x;
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = -dot(&self.e_inv[i * n..(i + 1) * n], f);
        }
        // K = b - M x_unc; the unconstrained minimiser is feasible iff K >= 0.
        let mut feasible = true;
        for (i, ki) in self.k.iter_mut().enumerate() {
            *ki = b[i] - dot(&self.m[i * n..(i + 1) * n], x);
            feasible &= *ki >= 0.0;
        }
        let lam = &mut self.solution.multipliers;
        if feasible {
            lam.fill(0.0);
            self.solution.status = QpStatus::Unconstrained;
            self.solution.sweeps = 0;
            self.solution.max_violation = 0.0;
            // Zero multipliers are a valid warm start.
            self.warm = true;
            return Ok(&self.solution);
        }
        if !(self.settings.warm_start && self.warm) {
            lam.fill(0.0);
        }
        let mut status = QpStatus::NotConverged;
        let mut sweeps = 0;
        while sweeps < self.settings.max_sweeps {
            sweeps += 1;
            self.previous.copy_from_slice(lam);
            for i in 0..nc {
                let row = &self.h[i * nc..(i + 1) * nc];
                let hii = row[i];
                let w = -(self.k[i] + dot(row, lam) - hii * lam[i]) / hii;
                lam[i] = w.max(0.0);
            }
            let mut change = 0.0;
            let mut size = 0.0;
            for (l, p) in lam.iter().zip(&self.previous) {
                change += (l - p) * (l - p);
                size += l * l;
            }
            if !size.is_finite() {
                break;
            }
            if change <= self.settings.rel_tol * self.settings.rel_tol * size {
                status = QpStatus::Solved;
                break;
            }
        }
        // x = x_unc - E^-1 M' l.
        for (i, xi) in x.iter_mut().enumerate() {
            *xi -= dot(&self.e_inv_mt[i * nc..(i + 1) * nc], lam);
        }
        let mut worst = 0.0f64;
        for (row, bi) in self.m.chunks_exact(n.max(1)).zip(b) {
            worst = worst.max(dot(row, x) - bi);
        }
        self.solution.status = status;
        self.solution.sweeps = sweeps;
        self.solution.max_violation = worst;
        self.warm = status == QpStatus::Solved;
        Ok(&self.solution)
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn box_constrained_diagonal_qp_has_the_clipped_answer() {
        // min 1/2 (x1^2 + x2^2) - 2 x1 + 0.5 x2 s.t. |x_i| <= 1: x = [1, -0.5].
        let e = Mat::<f64>::identity(2, 2);
        let m = mat(&[&[1.0, 0.0], &[0.0, 1.0], &[-1.0, 0.0], &[0.0, -1.0]]);
        let mut qp = Hildreth::new(&e, &m, HildrethSettings::default()).unwrap();
        let s = qp.solve(&[-2.0, 0.5], &[1.0; 4]).unwrap();
        assert_eq!(s.status, QpStatus::Solved);
        assert!((s.x[0] - 1.0).abs() < 1e-14 && (s.x[1] + 0.5).abs() < 1e-14);
        assert!((s.multipliers[0] - 1.0).abs() < 1e-14);
        let s = qp.solve(&[-0.5, 0.5], &[1.0; 4]).unwrap();
        assert_eq!(s.status, QpStatus::Unconstrained);
        assert_eq!(s.sweeps, 0);
    }

    #[test]
    fn conflicting_constraints_are_flagged_not_converged() {
        // x <= -1 and -x <= -1 (x >= 1) cannot both hold.
        let e = mat(&[&[1.0]]);
        let m = mat(&[&[1.0], &[-1.0]]);
        let mut qp = Hildreth::new(
            &e,
            &m,
            HildrethSettings {
                max_sweeps: 200,
                ..HildrethSettings::default()
            },
        )
        .unwrap();
        let s = qp.solve(&[0.0], &[-1.0, -1.0]).unwrap();
        assert_eq!(s.status, QpStatus::NotConverged);
        assert_eq!(s.sweeps, 200);
        assert!(s.max_violation > 0.5);
    }

    #[test]
    fn bad_data_are_named_errors() {
        let e = mat(&[&[1.0, 0.0], &[0.0, -1.0]]);
        let m = mat(&[&[1.0, 0.0]]);
        assert_eq!(
            Hildreth::new(&e, &m, HildrethSettings::default()).unwrap_err(),
            QpError::HessianNotPositiveDefinite
        );
        let e = Mat::<f64>::identity(2, 2);
        let z = mat(&[&[1.0, 0.0], &[0.0, 0.0]]);
        assert_eq!(
            Hildreth::new(&e, &z, HildrethSettings::default()).unwrap_err(),
            QpError::ZeroConstraintRow { row: 1 }
        );
        let mut qp = Hildreth::new(&e, &m, HildrethSettings::default()).unwrap();
        assert!(matches!(
            qp.solve(&[0.0], &[1.0]),
            Err(QpError::Matrix(MatrixError::Dimension { field: "f", .. }))
        ));
        assert_eq!(
            qp.solve(&[0.0, f64::NAN], &[1.0]).unwrap_err(),
            QpError::NonFiniteData {
                field: "f",
                index: 1
            }
        );
    }
}
