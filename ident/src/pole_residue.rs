//! Allocation-free evaluation of `G(x) = D + C (xI - A)^-1 B` at many points, for loops that
//! evaluate one model at thousands of frequencies many times (closed-loop prediction, tuning).
//!
//! With the eigendecomposition `A = V diag(lambda) V^-1` computed once, the transfer matrix is
//! the pole–residue sum `G(x) = D + sum_i R_i / (x - lambda_i)` with the rank-one residues
//! `R_i = (C v_i)(w_i^T B)` (`v_i` the columns of `V`, `w_i^T` the rows of `V^-1`): one complex
//! division and `p m` multiply-adds per pole and point, against the O(n^2) Hessenberg solve of
//! [`crate::freqresp::Resolvent`]. The eigenvector basis can be ill-conditioned (nearly
//! defective `A`); when its condition number `||V||_F ||V^-1||_F` exceeds
//! [`MAX_CONDITION`] the evaluator falls back to the Hessenberg form (allocating per point),
//! so the result is always accurate to about `cond * eps` relative, at most `1e-8`.

use crate::freqresp::Resolvent;
use crate::lti::{LtiError, StateSpace};
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// Largest eigenvector condition number for which the pole–residue form is used.
pub const MAX_CONDITION: f64 = 1e8;

enum Form {
    /// Poles and the residues, `p m` entries per pole, row-major.
    Modal { residues: Vec<Complex64> },
    /// The Hessenberg fallback.
    Hessenberg(Resolvent),
}

/// A model prepared for fast evaluation at complex points (see the module documentation).
pub struct PoleResidue {
    poles: Vec<Complex64>,
    d: Vec<f64>,
    p: usize,
    m: usize,
    form: Form,
}

impl PoleResidue {
    /// Prepare `sys` (continuous or discrete: the point `x` is `s` or `z`). Fails when the
    /// eigenvalue solver does.
    pub fn new(sys: &StateSpace) -> Result<Self, LtiError> {
        let (n, p, m) = (sys.nstates(), sys.noutputs(), sys.ninputs());
        let d: Vec<f64> = (0..p)
            .flat_map(|i| (0..m).map(move |j| (i, j)))
            .map(|(i, j)| sys.d()[(i, j)])
            .collect();
        if n == 0 {
            return Ok(Self {
                poles: Vec::new(),
                d,
                p,
                m,
                form: Form::Modal {
                    residues: Vec::new(),
                },
            });
        }
        let eig = sys.a().eigen().map_err(|_| LtiError::Eigen)?;
        let v: Mat<Complex64> = eig.U().to_owned();
        let poles: Vec<Complex64> = (0..n).map(|i| eig.S()[i]).collect();
        let lu = v.partial_piv_lu();
        let v_inv = lu.solve(Mat::<Complex64>::identity(n, n));
        let norm = |x: &Mat<Complex64>| {
            x.col_iter()
                .flat_map(|c| c.iter().map(|z| z.norm_sqr()).collect::<Vec<_>>())
                .sum::<f64>()
                .sqrt()
        };
        let condition = norm(&v) * norm(&v_inv);
        if !(condition.is_finite() && condition <= MAX_CONDITION) {
            return Ok(Self {
                poles,
                d,
                p,
                m,
                form: Form::Hessenberg(Resolvent::new(sys)),
            });
        }
        let cplx =
            |x: &Mat<f64>| Mat::<Complex64>::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)].into());
        let cv = cplx(sys.c()) * &v;
        let wb = &v_inv * cplx(sys.b());
        let mut residues = Vec::with_capacity(n * p * m);
        for k in 0..n {
            for i in 0..p {
                for j in 0..m {
                    residues.push(cv[(i, k)] * wb[(k, j)]);
                }
            }
        }
        Ok(Self {
            poles,
            d,
            p,
            m,
            form: Form::Modal { residues },
        })
    }

    /// The same residues and feedthrough with other poles (`poles[i]` replacing
    /// [`PoleResidue::poles`]`[i]`): a model whose modes moved while their shapes stayed, for
    /// instance frequencies and damping perturbed. `None` in the Hessenberg fallback (no
    /// residues) or when the count differs.
    pub fn with_poles(&self, poles: &[Complex64]) -> Option<PoleResidue> {
        match &self.form {
            Form::Modal { residues } if poles.len() == self.poles.len() => Some(PoleResidue {
                poles: poles.to_vec(),
                d: self.d.clone(),
                p: self.p,
                m: self.m,
                form: Form::Modal {
                    residues: residues.clone(),
                },
            }),
            _ => None,
        }
    }

    /// The eigenvalues of `A` (unsorted).
    pub fn poles(&self) -> &[Complex64] {
        &self.poles
    }

    /// Number of outputs `p` and inputs `m`.
    pub fn shape(&self) -> (usize, usize) {
        (self.p, self.m)
    }

    /// Whether the pole–residue form is used (false: the Hessenberg fallback).
    pub fn is_modal(&self) -> bool {
        matches!(self.form, Form::Modal { .. })
    }

    /// `G(x)` into `out` (row-major `p x m`, `out[i m + j]` = output `i`, input `j`); false
    /// (and `out` unspecified) when `x` is a pole. Allocation-free in the pole–residue form.
    pub fn eval_into(&self, x: Complex64, out: &mut [Complex64]) -> bool {
        let pm = self.p * self.m;
        debug_assert_eq!(out.len(), pm);
        match &self.form {
            Form::Modal { residues } => {
                for (o, &d) in out.iter_mut().zip(&self.d) {
                    *o = d.into();
                }
                for (k, &pole) in self.poles.iter().enumerate() {
                    let diff = x - pole;
                    if diff.norm_sqr() == 0.0 {
                        return false;
                    }
                    let w = diff.inv();
                    for (o, r) in out.iter_mut().zip(&residues[k * pm..(k + 1) * pm]) {
                        *o += r * w;
                    }
                }
                out.iter().all(|z| z.is_finite())
            }
            Form::Hessenberg(r) => match r.eval(x) {
                Some(g) => {
                    for i in 0..self.p {
                        for j in 0..self.m {
                            out[i * self.m + j] = g[(i, j)];
                        }
                    }
                    true
                }
                None => false,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Domain;
    use std::f64::consts::PI;

    fn sys(a: Mat<f64>) -> StateSpace {
        let n = a.nrows();
        let b = Mat::from_fn(n, 2, |i, j| ((i + 2 * j) as f64 * 0.7).sin() + 0.1);
        let c = Mat::from_fn(3, n, |i, j| ((3 * i + j) as f64 * 1.3).cos());
        let d = Mat::from_fn(3, 2, |i, j| 0.01 * (i + j) as f64);
        StateSpace::with_default_names(Domain::Discrete { ts: 1e-3 }, a, b, c, d).unwrap()
    }

    fn check(s: &StateSpace, modal: bool) {
        let pr = PoleResidue::new(s).unwrap();
        assert_eq!(pr.is_modal(), modal);
        let freqs: Vec<f64> = (1..50).map(|k| k as f64 * 9.7).collect();
        let want = s.freqresp(&freqs).unwrap();
        let mut out = vec![Complex64::default(); 6];
        for (f, w) in freqs.iter().zip(&want) {
            let z = Complex64::from_polar(1.0, 2.0 * PI * f * 1e-3);
            assert!(pr.eval_into(z, &mut out));
            for i in 0..3 {
                for j in 0..2 {
                    let e = (out[i * 2 + j] - w[(i, j)]).norm();
                    assert!(e <= 1e-10 * w[(i, j)].norm().max(1.0), "{f} Hz: {e}");
                }
            }
        }
    }

    /// Against the Hessenberg evaluation of `freqresp`: a lightly damped modal model (distinct
    /// poles, the pole–residue form) and a Jordan block (defective: the fallback).
    #[test]
    fn matches_the_hessenberg_response() {
        let n = 6;
        let a = Mat::from_fn(n, n, |i, j| {
            let (k, r) = (i / 2, 0.99 - 0.02 * (i / 2) as f64);
            let th = 0.2 + 0.5 * k as f64;
            match (i % 2, j) {
                (0, j) if j == i => r * th.cos(),
                (0, j) if j == i + 1 => r * th.sin(),
                (1, j) if j + 1 == i => -r * th.sin(),
                (1, j) if j == i => r * th.cos(),
                _ => 0.0,
            }
        });
        check(&sys(a), true);
        let jordan = Mat::from_fn(4, 4, |i, j| {
            if i == j {
                0.5
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        check(&sys(jordan), false);
    }

    #[test]
    fn a_pole_is_refused_and_a_static_gain_is_its_d() {
        let a = Mat::from_fn(1, 1, |_, _| 0.5);
        let s = sys(a);
        let pr = PoleResidue::new(&s).unwrap();
        let mut out = vec![Complex64::default(); 6];
        assert!(!pr.eval_into(Complex64::new(0.5, 0.0), &mut out));
        let gain = StateSpace::with_default_names(
            Domain::Discrete { ts: 1.0 },
            Mat::zeros(0, 0),
            Mat::zeros(0, 1),
            Mat::zeros(1, 0),
            Mat::from_fn(1, 1, |_, _| 2.5),
        )
        .unwrap();
        let pr = PoleResidue::new(&gain).unwrap();
        let mut out = [Complex64::default()];
        assert!(pr.eval_into(Complex64::new(0.3, 0.1), &mut out));
        assert_eq!(out[0], Complex64::new(2.5, 0.0));
    }
}
