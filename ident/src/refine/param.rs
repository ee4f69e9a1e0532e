//! The modal parameterisation of a continuous model for the refinement: real modal blocks, stable
//! by construction, with the similarity freedom of every block removed.
//!
//! A complex mode `sigma +- j omega` is the block `A_b = [[sigma, omega], [-omega, sigma]]`
//! ([`crate::modal`]'s layout) with `sigma = -exp(a)` (so every model the search visits is stable)
//! and `omega > 0`; a real mode `lambda = -exp(a)`. The matrices that commute with `A_b` are
//! `[[x, y], [-y, x]]`, so `(B_b, C_b) -> (T^-1 B_b, C_b T)` leaves the model unchanged: that
//! freedom is removed by fixing the block's columns of C in one output row `r_b` (the row where
//! they are largest) to `[1, 0]` (a real mode: to `1`). The free parameters, in this order per
//! block: `a`, `omega` (complex only), the block's rows of B (row-major), its columns of C except
//! row `r_b` (row-major); then D (row-major) when it is estimated.
//!
//! **Response and derivatives.** With `e = s - sigma`, `Delta = e^2 + omega^2`, the resolvent is
//! `R = (sI - A_b)^-1 = [[e, omega], [-omega, e]] / Delta`, a matrix of the same commuting form
//! (written `(alpha, beta)` for `[[alpha, beta], [-beta, alpha]]`). `dG/dsigma = C_b R^2 B_b`
//! (`dA/dsigma = I`) and `dG/domega = C_b R^2 J B_b` with `J = (0, 1)` (`dA/domega = J`, which
//! commutes with R); `dsigma/da = sigma`.

use crate::lti::{Domain, LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64;

/// One block of the modal form.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Block {
    /// A complex pair `sigma +- j omega`, states `start, start + 1`.
    Pair { start: usize, fixed_row: usize },
    /// A real pole, state `start`.
    Real { start: usize, fixed_row: usize },
}

/// A model in the modal parameterisation (module documentation).
#[derive(Clone, Debug)]
pub(crate) struct ModalModel {
    pub blocks: Vec<Block>,
    pub n: usize,
    pub p: usize,
    pub m: usize,
    pub estimate_d: bool,
}

/// A commuting 2 x 2 matrix `[[alpha, beta], [-beta, alpha]]` (complex entries).
#[derive(Clone, Copy)]
struct Rot(Complex64, Complex64);

impl Rot {
    fn mul(self, o: Rot) -> Rot {
        Rot(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    /// `self * J` with `J = (0, 1)`.
    fn times_j(self) -> Rot {
        Rot(-self.1, self.0)
    }
    /// `(row 0, row 1)` of `self * [b0; b1]`.
    fn apply(self, b0: f64, b1: f64) -> (Complex64, Complex64) {
        (self.0 * b0 + self.1 * b1, -self.1 * b0 + self.0 * b1)
    }
}

impl ModalModel {
    /// Number of free parameters.
    pub fn nparams(&self) -> usize {
        let mut k = 0;
        for b in &self.blocks {
            k += match b {
                Block::Pair { .. } => 2 + 2 * self.m + 2 * (self.p - 1),
                Block::Real { .. } => 1 + self.m + (self.p - 1),
            };
        }
        k + if self.estimate_d { self.p * self.m } else { 0 }
    }

    /// The parameterisation of a continuous model already in real modal form ([`crate::modal`]);
    /// `None` when a pole is not in the open left half plane, the form is not block-diagonal, or a
    /// block is not observable at all.
    pub fn from_modal(sys: &StateSpace, estimate_d: bool) -> Option<(ModalModel, Vec<f64>)> {
        let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
        let (n, p, m) = (sys.nstates(), sys.noutputs(), sys.ninputs());
        let mut blocks = Vec::new();
        let mut theta = Vec::new();
        let mut i = 0;
        let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max).max(1.0);
        while i < n {
            let pair = i + 1 < n && a[(i, i + 1)].abs() > 1e-12 * scale;
            // Off-block entries must vanish (block-diagonal form).
            let w = if pair { 2 } else { 1 };
            for r in i..i + w {
                for col in 0..n {
                    if (col < i || col >= i + w) && a[(r, col)].abs() > 1e-9 * scale {
                        return None;
                    }
                }
            }
            let row = (0..p)
                .max_by(|&x, &y| {
                    let nx: f64 = (i..i + w).map(|s| c[(x, s)].powi(2)).sum();
                    let ny: f64 = (i..i + w).map(|s| c[(y, s)].powi(2)).sum();
                    nx.total_cmp(&ny)
                })
                .unwrap_or(0);
            if pair {
                let (sigma, mut omega) = (a[(i, i)], a[(i, i + 1)]);
                if sigma.is_nan() || sigma >= 0.0 {
                    return None;
                }
                // Orientation: the block [[s, w], [-w, s]] with w < 0 is the same pair with the
                // second state negated.
                let flip = if omega < 0.0 { -1.0 } else { 1.0 };
                omega *= flip;
                let (c1, c2) = (c[(row, i)], flip * c[(row, i + 1)]);
                let den = c1 * c1 + c2 * c2;
                if den == 0.0 {
                    return None;
                }
                // T = [[x, y], [-y, x]] with [c1, c2] T = [1, 0].
                let (x, y) = (c1 / den, -c2 / den);
                // T^-1 = [[x, -y], [y, x]] / (x^2 + y^2).
                let det = x * x + y * y;
                theta.push((-sigma).ln());
                theta.push(omega);
                for j in 0..m {
                    let (b0, b1) = (b[(i, j)], flip * b[(i + 1, j)]);
                    theta.push((x * b0 - y * b1) / det);
                    theta.push((y * b0 + x * b1) / det);
                }
                for o in (0..p).filter(|&o| o != row) {
                    let (u, v) = (c[(o, i)], flip * c[(o, i + 1)]);
                    theta.push(u * x - v * y);
                    theta.push(u * y + v * x);
                }
                blocks.push(Block::Pair {
                    start: i,
                    fixed_row: row,
                });
            } else {
                let lambda = a[(i, i)];
                let cr = c[(row, i)];
                if lambda.is_nan() || lambda >= 0.0 || cr == 0.0 {
                    return None;
                }
                theta.push((-lambda).ln());
                for j in 0..m {
                    theta.push(b[(i, j)] * cr);
                }
                for o in (0..p).filter(|&o| o != row) {
                    theta.push(c[(o, i)] / cr);
                }
                blocks.push(Block::Real {
                    start: i,
                    fixed_row: row,
                });
            }
            i += w;
        }
        if estimate_d {
            for o in 0..p {
                for j in 0..m {
                    theta.push(d[(o, j)]);
                }
            }
        }
        Some((
            ModalModel {
                blocks,
                n,
                p,
                m,
                estimate_d,
            },
            theta,
        ))
    }

    /// The state-space model of `theta`, with the given channel names.
    pub fn to_state_space(
        &self,
        theta: &[f64],
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Result<StateSpace, LtiError> {
        let (n, p, m) = (self.n, self.p, self.m);
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, m);
        let mut c = Mat::<f64>::zeros(p, n);
        let mut d = Mat::<f64>::zeros(p, m);
        let mut k = 0;
        for blk in &self.blocks {
            match *blk {
                Block::Pair {
                    start: i,
                    fixed_row,
                } => {
                    let sigma = -theta[k].exp();
                    let omega = theta[k + 1];
                    a[(i, i)] = sigma;
                    a[(i + 1, i + 1)] = sigma;
                    a[(i, i + 1)] = omega;
                    a[(i + 1, i)] = -omega;
                    k += 2;
                    for j in 0..m {
                        b[(i, j)] = theta[k];
                        b[(i + 1, j)] = theta[k + 1];
                        k += 2;
                    }
                    c[(fixed_row, i)] = 1.0;
                    for o in (0..p).filter(|&o| o != fixed_row) {
                        c[(o, i)] = theta[k];
                        c[(o, i + 1)] = theta[k + 1];
                        k += 2;
                    }
                }
                Block::Real {
                    start: i,
                    fixed_row,
                } => {
                    a[(i, i)] = -theta[k].exp();
                    k += 1;
                    for j in 0..m {
                        b[(i, j)] = theta[k];
                        k += 1;
                    }
                    c[(fixed_row, i)] = 1.0;
                    for o in (0..p).filter(|&o| o != fixed_row) {
                        c[(o, i)] = theta[k];
                        k += 1;
                    }
                }
            }
        }
        if self.estimate_d {
            for o in 0..p {
                for j in 0..m {
                    d[(o, j)] = theta[k];
                    k += 1;
                }
            }
        }
        StateSpace::new(Domain::Continuous, a, b, c, d, inputs, outputs)
    }

    /// `G(s)` (row-major `p x m` in `g`) and, when `jac` is given, `dG/dtheta` (`jac[t][i m + j]`,
    /// one slice of `p m` per parameter).
    pub fn response(
        &self,
        theta: &[f64],
        s: Complex64,
        g: &mut [Complex64],
        mut jac: Option<&mut [Vec<Complex64>]>,
    ) {
        let (p, m) = (self.p, self.m);
        g.iter_mut().for_each(|v| *v = Complex64::ZERO);
        if let Some(j) = jac.as_deref_mut() {
            j.iter_mut()
                .for_each(|col| col.iter_mut().for_each(|v| *v = Complex64::ZERO));
        }
        let mut k = 0;
        // C entries of one block column: the fixed row is 1 (or [1, 0]).
        for blk in &self.blocks {
            match *blk {
                Block::Pair { fixed_row, .. } => {
                    let sigma = -theta[k].exp();
                    let omega = theta[k + 1];
                    let (ka, kw) = (k, k + 1);
                    let kb = k + 2;
                    let kc = kb + 2 * m;
                    k = kc + 2 * (p - 1);
                    let e = s - sigma;
                    let delta = e * e + omega * omega;
                    let r = Rot(e / delta, Complex64::new(omega, 0.0) / delta);
                    let r2 = r.mul(r);
                    let r2j = r2.times_j();
                    let crow = |o: usize| -> (f64, f64, Option<usize>) {
                        if o == fixed_row {
                            (1.0, 0.0, None)
                        } else {
                            let idx = kc + 2 * (if o < fixed_row { o } else { o - 1 });
                            (theta[idx], theta[idx + 1], Some(idx))
                        }
                    };
                    for j in 0..m {
                        let (b0, b1) = (theta[kb + 2 * j], theta[kb + 2 * j + 1]);
                        let (x0, x1) = r.apply(b0, b1);
                        let (y0, y1) = r2.apply(b0, b1);
                        let (z0, z1) = r2j.apply(b0, b1);
                        for o in 0..p {
                            let (c0, c1, idx) = crow(o);
                            let at = o * m + j;
                            g[at] += x0 * c0 + x1 * c1;
                            if let Some(jac) = jac.as_deref_mut() {
                                jac[ka][at] += (y0 * c0 + y1 * c1) * sigma;
                                jac[kw][at] += z0 * c0 + z1 * c1;
                                // d/d b0: C R e_0 = c0 R00 + c1 R10 = c0 alpha - c1 beta.
                                jac[kb + 2 * j][at] += r.0 * c0 - r.1 * c1;
                                jac[kb + 2 * j + 1][at] += r.1 * c0 + r.0 * c1;
                                if let Some(idx) = idx {
                                    jac[idx][at] += x0;
                                    jac[idx + 1][at] += x1;
                                }
                            }
                        }
                    }
                }
                Block::Real { fixed_row, .. } => {
                    let lambda = -theta[k].exp();
                    let ka = k;
                    let kb = k + 1;
                    let kc = kb + m;
                    k = kc + (p - 1);
                    let r = Complex64::ONE / (s - lambda);
                    for j in 0..m {
                        let bj = theta[kb + j];
                        for o in 0..p {
                            let (co, idx) = if o == fixed_row {
                                (1.0, None)
                            } else {
                                let idx = kc + if o < fixed_row { o } else { o - 1 };
                                (theta[idx], Some(idx))
                            };
                            let at = o * m + j;
                            g[at] += r * (co * bj);
                            if let Some(jac) = jac.as_deref_mut() {
                                jac[ka][at] += r * r * (co * bj * lambda);
                                jac[kb + j][at] += r * co;
                                if let Some(idx) = idx {
                                    jac[idx][at] += r * bj;
                                }
                            }
                        }
                    }
                }
            }
        }
        if self.estimate_d {
            for at in 0..p * m {
                g[at] += theta[k + at];
                if let Some(jac) = jac.as_deref_mut() {
                    jac[k + at][at] += Complex64::ONE;
                }
            }
        }
    }

    /// `(index of a, index of omega)` of every complex block and `(index of a, None)` of every
    /// real one, in block order.
    pub fn pole_params(&self) -> Vec<(usize, Option<usize>)> {
        let (p, m) = (self.p, self.m);
        let mut k = 0;
        self.blocks
            .iter()
            .map(|b| match b {
                Block::Pair { .. } => {
                    let out = (k, Some(k + 1));
                    k += 2 + 2 * m + 2 * (p - 1);
                    out
                }
                Block::Real { .. } => {
                    let out = (k, None);
                    k += 1 + m + (p - 1);
                    out
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> StateSpace {
        let a = Mat::from_fn(5, 5, |i, j| match (i, j) {
            (0, 0) | (1, 1) => -0.5,
            (0, 1) => 10.0,
            (1, 0) => -10.0,
            (2, 2) | (3, 3) => -1.0,
            (2, 3) => -30.0,
            (3, 2) => 30.0,
            (4, 4) => -3.0,
            _ => 0.0,
        });
        let b = Mat::from_fn(5, 2, |i, j| 0.3 + i as f64 * 0.7 - j as f64 * 1.1);
        let c = Mat::from_fn(2, 5, |i, j| {
            1.0 - 0.4 * i as f64 + 0.25 * j as f64 * (i as f64 - 0.5)
        });
        let d = Mat::from_fn(2, 2, |i, j| 0.01 * (i + 2 * j) as f64);
        StateSpace::with_default_names(Domain::Continuous, a, b, c, d).unwrap()
    }

    #[test]
    fn round_trip_keeps_the_response_and_the_jacobian_matches_differences() {
        let sys = model();
        let (mm, theta) = ModalModel::from_modal(&sys, true).unwrap();
        assert_eq!(mm.nparams(), theta.len());
        assert_eq!(theta.len(), 2 * (2 + 4 + 2) + (1 + 2 + 1) + 4);
        let back = mm
            .to_state_space(&theta, sys.inputs().to_vec(), sys.outputs().to_vec())
            .unwrap();
        let f = [0.3, 1.6, 4.8, 7.0];
        let (g0, g1) = (sys.freqresp(&f).unwrap(), back.freqresp(&f).unwrap());
        for (x, y) in g0.iter().zip(&g1) {
            for i in 0..2 {
                for j in 0..2 {
                    assert!((x[(i, j)] - y[(i, j)]).norm() < 1e-12 * (1.0 + x[(i, j)].norm()));
                }
            }
        }
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * 1.7);
        let mut g = vec![Complex64::ZERO; 4];
        let mut jac = vec![vec![Complex64::ZERO; 4]; theta.len()];
        mm.response(&theta, s, &mut g, Some(&mut jac));
        assert!((g[1] - back.freqresp(&[1.7]).unwrap()[0][(0, 1)]).norm() < 1e-12);
        for t in 0..theta.len() {
            let h = 1e-6 * theta[t].abs().max(1.0);
            let (mut up, mut dn) = (theta.clone(), theta.clone());
            up[t] += h;
            dn[t] -= h;
            let (mut gu, mut gd) = (vec![Complex64::ZERO; 4], vec![Complex64::ZERO; 4]);
            mm.response(&up, s, &mut gu, None);
            mm.response(&dn, s, &mut gd, None);
            for at in 0..4 {
                let fd = (gu[at] - gd[at]) / (2.0 * h);
                assert!(
                    (fd - jac[t][at]).norm() < 1e-6 * (1.0 + fd.norm()),
                    "param {t}, entry {at}: {fd} vs {}",
                    jac[t][at]
                );
            }
        }
    }

    #[test]
    fn unstable_models_have_no_parameterisation() {
        let sys = model();
        let mut a = sys.a().clone();
        a[(4, 4)] = 2.0;
        let bad = StateSpace::with_default_names(
            Domain::Continuous,
            a,
            sys.b().clone(),
            sys.c().clone(),
            sys.d().clone(),
        )
        .unwrap();
        assert!(ModalModel::from_modal(&bad, false).is_none());
    }
}
