//! Frequency-domain maximum-likelihood refinement of a continuous model: weighted nonlinear least
//! squares on the FRF by Levenberg–Marquardt, with the uncertainty of every mode.
//!
//! **Cost** (Pintelon & Schoukens, *System Identification*, 2nd ed. 2012, §9.2–9.3 and §7.2 for
//! FRF data): `V(theta) = sum_k sum_ij w_ij(k)^2 |G^_ij(j omega_k; theta) - G_ij(k)|^2`, with
//! `w_ij(k) = 1 / sigma_ij(k)` from the FRF's standard deviation (the ML cost for independent
//! circular complex Gaussian FRF errors; `sigma = inf` gives weight 0), or `w = 1` (unweighted
//! least squares) when no standard deviation is known. Written as a real vector of residuals
//! `[Re; Im]` per line and pair.
//!
//! **Parameterisation**: the real modal form with `sigma = -exp(a)`, stable by construction, and
//! the similarity freedom removed ([`param`]). **Search**: Levenberg–Marquardt (Marquardt 1963;
//! Madsen, Nielsen & Tingleff 2004, §3.2): `(J^T J + lambda diag(J^T J)) delta = -J^T r`, `lambda`
//! divided by 3 after a step that lowers `V` and multiplied by 4 otherwise; it stops when `V`
//! falls by less than `1e-10` relatively over an accepted step, the step is below `1e-10` of the
//! parameters in the scaled norm, or after the iteration limit.
//!
//! **Uncertainty** (Pintelon & Schoukens §9.4 / §17.3; Ljung 1999 §9.3): `Cov(theta) = s^2 (J^T
//! J)^-1` at the minimum, with `s^2 = V / (N_r - n_theta)` (`N_r` real residuals with nonzero
//! weight): this is the ML covariance when the weights are the true `1/sigma` (then `s^2` is about
//! 1/2, each of Re and Im carries half of `sigma^2`) and stays honest when they are only
//! relative. Each mode's natural frequency `f = |s| / 2 pi` and damping `zeta = -Re(s) / |s|`
//! then get `var = g^T Cov g` with their gradients `g` in `(a, omega)` (first-order propagation).

pub mod param;

use crate::lti::{Domain, LtiError, StateSpace};
use crate::modal::modal_form;
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;
use param::ModalModel;
use std::f64::consts::PI;

/// Why a refinement cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RefineError {
    #[error("refinement needs a continuous model (found a discrete one)")]
    NotContinuous,
    #[error("the initial model has no stable real modal form ({0}); refine a stable model (--stable reflect)")]
    NoModalForm(String),
    #[error("the FRF has {freq} line(s) of shape {found}, the model is {expected}")]
    Shape {
        freq: usize,
        expected: String,
        found: String,
    },
    #[error("{residuals} weighted residuals for {params} parameters: the refinement needs more data than parameters")]
    TooFewData { residuals: usize, params: usize },
    #[error("{params} parameters is more than the refinement handles ({max}); select fewer channels or a lower order")]
    TooManyParams { params: usize, max: usize },
    #[error("the Jacobian is rank-deficient at the minimum: the mode uncertainties are not defined (is a mode not excited or not observed?)")]
    Singular,
    #[error(transparent)]
    Model(#[from] LtiError),
}

/// Settings of the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions {
    /// Estimate D (otherwise D = 0).
    pub estimate_d: bool,
    /// Largest number of Levenberg–Marquardt iterations.
    pub max_iterations: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            estimate_d: false,
            max_iterations: 200,
        }
    }
}

/// Largest number of free parameters (the normal equations are dense).
pub const MAX_PARAMS: usize = 400;

/// A mode of the refined model with its standard deviations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeEstimate {
    pub freq_hz: f64,
    pub zeta: f64,
    pub freq_std_hz: f64,
    pub zeta_std: f64,
    /// True for a real pole (`zeta = 1`, its std is 0).
    pub real: bool,
}

/// The refined model and what the refinement did.
#[derive(Clone, Debug)]
pub struct Refined {
    /// Continuous, in real modal form, the channel names of the initial model.
    pub model: StateSpace,
    /// `V` of the initial model.
    pub cost_before: f64,
    /// `V` of the refined model.
    pub cost_after: f64,
    /// Real residuals with nonzero weight, `N_r`.
    pub residuals: usize,
    /// Free parameters `n_theta`.
    pub params: usize,
    pub iterations: usize,
    /// The modes, by increasing frequency, with their standard deviations.
    pub modes: Vec<ModeEstimate>,
}

/// The data of the cost: `s_k = j omega_k`, `G_k`, the weights `w_ij(k)` (row-major `p m` per line).
struct Problem<'a> {
    model: ModalModel,
    s: Vec<Complex64>,
    g: &'a [Mat<Complex64>],
    w: Vec<f64>,
}

impl Problem<'_> {
    fn pm(&self) -> usize {
        self.model.p * self.model.m
    }

    fn cost(&self, theta: &[f64]) -> f64 {
        let pm = self.pm();
        let mut gm = vec![Complex64::ZERO; pm];
        let mut v = 0.0;
        for (k, &s) in self.s.iter().enumerate() {
            self.model.response(theta, s, &mut gm, None);
            for (at, gma) in gm.iter().enumerate() {
                let w = self.w[k * pm + at];
                if w > 0.0 {
                    let (o, j) = (at / self.model.m, at % self.model.m);
                    v += (w * (gma - self.g[k][(o, j)])).norm_sqr();
                }
            }
        }
        v
    }

    /// `(J^T J, J^T r, V)`.
    fn normal_equations(&self, theta: &[f64]) -> (Mat<f64>, Vec<f64>, f64) {
        let (pm, np) = (self.pm(), theta.len());
        let mut gm = vec![Complex64::ZERO; pm];
        let mut jac = vec![vec![Complex64::ZERO; pm]; np];
        let mut h = Mat::<f64>::zeros(np, np);
        let mut grad = vec![0.0; np];
        let mut v = 0.0;
        let mut row = vec![0.0; np];
        for (k, &s) in self.s.iter().enumerate() {
            self.model.response(theta, s, &mut gm, Some(&mut jac));
            for at in 0..pm {
                let w = self.w[k * pm + at];
                if w <= 0.0 {
                    continue;
                }
                let (o, j) = (at / self.model.m, at % self.model.m);
                let r = w * (gm[at] - self.g[k][(o, j)]);
                v += r.norm_sqr();
                for part in 0..2 {
                    let pick = |z: Complex64| if part == 0 { z.re } else { z.im };
                    let rr = pick(r);
                    for (t, x) in row.iter_mut().enumerate() {
                        *x = w * pick(jac[t][at]);
                    }
                    for a in 0..np {
                        let ra = row[a];
                        if ra == 0.0 {
                            continue;
                        }
                        grad[a] += ra * rr;
                        for b in 0..=a {
                            h[(a, b)] += ra * row[b];
                        }
                    }
                }
            }
        }
        for a in 0..np {
            for b in 0..a {
                h[(b, a)] = h[(a, b)];
            }
        }
        (h, grad, v)
    }
}

/// Solve `(D^-1/2 H D^-1/2 + lambda I) y = -D^-1/2 g`, `delta = D^-1/2 y` (Marquardt's scaling,
/// `D = diag(H)`); `None` when not positive definite.
fn lm_step(h: &Mat<f64>, g: &[f64], lambda: f64) -> Option<Vec<f64>> {
    let np = g.len();
    let d: Vec<f64> = (0..np)
        .map(|i| {
            let v = h[(i, i)];
            if v > 0.0 {
                1.0 / v.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let a = Mat::from_fn(np, np, |i, j| {
        h[(i, j)] * d[i] * d[j] + if i == j { lambda } else { 0.0 }
    });
    let rhs = Mat::from_fn(np, 1, |i, _| -g[i] * d[i]);
    let llt = a.llt(faer::Side::Lower).ok()?;
    let y = llt.solve(&rhs);
    let delta: Vec<f64> = (0..np).map(|i| y[(i, 0)] * d[i]).collect();
    delta.iter().all(|v| v.is_finite()).then_some(delta)
}

/// Refine the continuous `initial` model on the FRF `g` at `freqs_hz` (the model's channels, in
/// order), weighted by `1 / std` when `std` is given; see the module documentation.
pub fn refine(
    initial: &StateSpace,
    freqs_hz: &[f64],
    g: &[Mat<Complex64>],
    std: Option<&[Mat<f64>]>,
    options: &RefineOptions,
) -> Result<Refined, RefineError> {
    if initial.domain() != Domain::Continuous {
        return Err(RefineError::NotContinuous);
    }
    let (p, m) = (initial.noutputs(), initial.ninputs());
    let shape_ok = |x: &Mat<Complex64>| x.nrows() == p && x.ncols() == m;
    if g.len() != freqs_hz.len() || !g.iter().all(shape_ok) {
        return Err(RefineError::Shape {
            freq: freqs_hz.len(),
            expected: format!("{p} x {m}"),
            found: g
                .iter()
                .find(|x| !shape_ok(x))
                .map_or(format!("{} matrices", g.len()), |x| {
                    format!("{} x {}", x.nrows(), x.ncols())
                }),
        });
    }
    let modal = modal_form(initial).map_err(|e| RefineError::NoModalForm(e.to_string()))?;
    let (model, mut theta) =
        ModalModel::from_modal(&modal.sys, options.estimate_d).ok_or_else(|| {
            RefineError::NoModalForm(
                "a pole is not in the open left half plane or a mode is not observed".into(),
            )
        })?;
    let np = model.nparams();
    if np > MAX_PARAMS {
        return Err(RefineError::TooManyParams {
            params: np,
            max: MAX_PARAMS,
        });
    }
    let pm = p * m;
    let mut w = vec![1.0; freqs_hz.len() * pm];
    if let Some(sd) = std {
        for (k, sk) in sd.iter().enumerate().take(freqs_hz.len()) {
            for at in 0..pm {
                let v = sk[(at / m, at % m)];
                w[k * pm + at] = if v > 0.0 && v.is_finite() {
                    1.0 / v
                } else {
                    0.0
                };
            }
        }
    }
    let residuals = 2 * w.iter().filter(|&&x| x > 0.0).count();
    if residuals <= np {
        return Err(RefineError::TooFewData {
            residuals,
            params: np,
        });
    }
    let problem = Problem {
        model,
        s: freqs_hz
            .iter()
            .map(|f| Complex64::new(0.0, 2.0 * PI * f))
            .collect(),
        g,
        w,
    };
    let (mut h, mut grad, mut v) = problem.normal_equations(&theta);
    let cost_before = v;
    let mut lambda = 1e-3;
    let mut iterations = 0;
    while iterations < options.max_iterations {
        iterations += 1;
        let mut accepted = false;
        while lambda < 1e16 {
            let Some(delta) = lm_step(&h, &grad, lambda) else {
                lambda *= 4.0;
                continue;
            };
            let trial: Vec<f64> = theta.iter().zip(&delta).map(|(t, d)| t + d).collect();
            let vt = problem.cost(&trial);
            if vt.is_finite() && vt < v {
                let scaled: f64 = (0..np)
                    .map(|i| delta[i] * delta[i] * h[(i, i)])
                    .sum::<f64>()
                    .sqrt();
                let size: f64 = (0..np)
                    .map(|i| theta[i] * theta[i] * h[(i, i)])
                    .sum::<f64>()
                    .sqrt();
                let small = (v - vt) <= 1e-10 * v || scaled <= 1e-10 * size;
                theta = trial;
                (h, grad, v) = problem.normal_equations(&theta);
                lambda = (lambda / 3.0).max(1e-12);
                accepted = !small;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            break;
        }
    }
    let model = problem.model.to_state_space(
        &theta,
        initial.inputs().to_vec(),
        initial.outputs().to_vec(),
    )?;
    let s2 = v / (residuals - np) as f64;
    let cov = covariance(&h, s2).ok_or(RefineError::Singular)?;
    let mut modes: Vec<ModeEstimate> = problem
        .model
        .pole_params()
        .into_iter()
        .map(|(ia, iw)| mode_estimate(&theta, &cov, ia, iw))
        .collect();
    modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Ok(Refined {
        model,
        cost_before,
        cost_after: v,
        residuals,
        params: np,
        iterations,
        modes,
    })
}

/// `s^2 H^-1` (Cholesky); `None` when H is not positive definite.
fn covariance(h: &Mat<f64>, s2: f64) -> Option<Mat<f64>> {
    let np = h.nrows();
    let d: Vec<f64> = (0..np)
        .map(|i| h[(i, i)].max(f64::MIN_POSITIVE).sqrt())
        .collect();
    let scaled = Mat::from_fn(np, np, |i, j| h[(i, j)] / (d[i] * d[j]));
    let llt = scaled.llt(faer::Side::Lower).ok()?;
    let inv = llt.solve(crate::linalg::eye(np));
    let cov = Mat::from_fn(np, np, |i, j| s2 * inv[(i, j)] / (d[i] * d[j]));
    (0..np)
        .all(|i| cov[(i, i)].is_finite() && cov[(i, i)] >= 0.0)
        .then_some(cov)
}

/// Frequency and damping of a block and their standard deviations (first-order propagation).
fn mode_estimate(theta: &[f64], cov: &Mat<f64>, ia: usize, iw: Option<usize>) -> ModeEstimate {
    let sigma = -theta[ia].exp();
    match iw {
        None => ModeEstimate {
            freq_hz: -sigma / (2.0 * PI),
            zeta: 1.0,
            // d|sigma|/da = |sigma|.
            freq_std_hz: (-sigma) * cov[(ia, ia)].sqrt() / (2.0 * PI),
            zeta_std: 0.0,
            real: true,
        },
        Some(iw) => {
            let omega = theta[iw];
            let wn = sigma.hypot(omega);
            // Gradients in (a, omega): d sigma / da = sigma.
            let df = [sigma * sigma / wn / (2.0 * PI), omega / wn / (2.0 * PI)];
            let dz = [
                -omega * omega / wn.powi(3) * sigma,
                sigma * omega / wn.powi(3),
            ];
            let idx = [ia, iw];
            let quad = |g: [f64; 2]| -> f64 {
                let mut s = 0.0;
                for a in 0..2 {
                    for b in 0..2 {
                        s += g[a] * cov[(idx[a], idx[b])] * g[b];
                    }
                }
                s.max(0.0).sqrt()
            };
            ModeEstimate {
                freq_hz: wn / (2.0 * PI),
                zeta: -sigma / wn,
                freq_std_hz: quad(df),
                zeta_std: quad(dz),
                real: false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    /// Two modes (8 Hz, 2 %; 23 Hz, 1 %), one output, two inputs, D = 0, in real modal form.
    fn truth() -> StateSpace {
        let block = |f: f64, z: f64| {
            let wn = 2.0 * PI * f;
            (-z * wn, wn * (1.0 - z * z).sqrt())
        };
        let (s1, w1) = block(8.0, 0.02);
        let (s2, w2) = block(23.0, 0.01);
        let a = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 0) | (1, 1) => s1,
            (0, 1) => w1,
            (1, 0) => -w1,
            (2, 2) | (3, 3) => s2,
            (2, 3) => w2,
            (3, 2) => -w2,
            _ => 0.0,
        });
        let b = Mat::from_fn(4, 2, |i, j| {
            [[1.0, 0.4], [0.3, -0.8], [0.6, 1.2], [-0.5, 0.2]][i][j]
        });
        let c = Mat::from_fn(1, 4, |_, j| [30.0, 10.0, 40.0, -20.0][j]);
        StateSpace::with_default_names(Domain::Continuous, a, b, c, Mat::zeros(1, 2)).unwrap()
    }

    fn grid() -> Vec<f64> {
        (0..240).map(|k| 2.0 + 0.125 * k as f64).collect()
    }

    #[test]
    fn recovers_an_exact_model_from_a_perturbed_start() {
        let sys = truth();
        let f = grid();
        let g = sys.freqresp(&f).unwrap();
        let mut a = sys.a().clone();
        a[(0, 0)] *= 1.5;
        a[(2, 3)] *= 1.01;
        a[(3, 2)] *= 1.01;
        let start = StateSpace::with_default_names(
            Domain::Continuous,
            a,
            sys.b().clone(),
            sys.c().clone(),
            sys.d().clone(),
        )
        .unwrap();
        let r = refine(&start, &f, &g, None, &RefineOptions::default()).unwrap();
        assert!(
            r.cost_after < 1e-12 * r.cost_before,
            "{} -> {}",
            r.cost_before,
            r.cost_after
        );
        let want = sys.modes().unwrap();
        for (m, w) in r.modes.iter().zip(&want) {
            assert!(
                (m.freq_hz - w.freq_hz).abs() < 1e-8 && (m.zeta - w.zeta).abs() < 1e-8,
                "{m:?} vs {w:?}"
            );
        }
        assert!(r.model.is_stable().unwrap());
    }

    /// Seeded Monte Carlo: FRF = truth + circular complex Gaussian noise of known std, refined with
    /// 1/std weights; the reported 2-sigma intervals of both modes' frequency and damping must hold
    /// the truth in about 95 % of the cases (400 intervals: 92 % to 98.5 % accepted).
    #[test]
    fn reported_standard_deviations_cover_the_truth() {
        let sys = truth();
        let f = grid();
        let g0 = sys.freqresp(&f).unwrap();
        let want = sys.modes().unwrap();
        let sigma = 0.05;
        let sd = vec![Mat::from_fn(1, 2, |_, _| sigma); f.len()];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let (mut inside, mut total) = (0, 0);
        for _ in 0..100 {
            let g: Vec<Mat<Complex64>> = g0
                .iter()
                .map(|gk| {
                    Mat::from_fn(1, 2, |i, j| {
                        let re: f64 = rng.sample(StandardNormal);
                        let im: f64 = rng.sample(StandardNormal);
                        gk[(i, j)] + Complex64::new(re, im) * (sigma / 2f64.sqrt())
                    })
                })
                .collect();
            let r = refine(&sys, &f, &g, Some(&sd), &RefineOptions::default()).unwrap();
            for (m, w) in r.modes.iter().zip(&want) {
                inside += usize::from((m.freq_hz - w.freq_hz).abs() <= 2.0 * m.freq_std_hz);
                inside += usize::from((m.zeta - w.zeta).abs() <= 2.0 * m.zeta_std);
                total += 2;
            }
        }
        let coverage = inside as f64 / total as f64;
        assert!((0.92..=0.985).contains(&coverage), "coverage {coverage}");
    }

    #[test]
    fn bad_settings_are_named_errors() {
        let sys = truth();
        let f = grid();
        let g = sys.freqresp(&f).unwrap();
        let e = refine(&sys, &f[..3], &g[..3], None, &RefineOptions::default()).unwrap_err();
        assert!(matches!(e, RefineError::TooFewData { .. }), "{e}");
        let e = refine(&sys, &f, &g[..10], None, &RefineOptions::default()).unwrap_err();
        assert!(matches!(e, RefineError::Shape { .. }), "{e}");
        let mut a = sys.a().clone();
        a[(0, 0)] = 1.0;
        a[(1, 1)] = 1.0;
        let unstable = StateSpace::with_default_names(
            Domain::Continuous,
            a,
            sys.b().clone(),
            sys.c().clone(),
            sys.d().clone(),
        )
        .unwrap();
        let e = refine(&unstable, &f, &g, None, &RefineOptions::default()).unwrap_err();
        assert!(matches!(e, RefineError::NoModalForm(_)), "{e}");
    }
}
