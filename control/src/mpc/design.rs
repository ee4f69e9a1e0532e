//! Offline synthesis of the repetitive Laguerre MPC (paper eq. 7, 11-12, 16-18; Wang 2009 ch. 3).
//!
//! Conventions (REFERENCE §9 items 1-8, 15-16):
//! - cost (7) with the exponential weight beta, written in the scaled variables of Theorem 1:
//!   `X_beta(k+j) = beta^-j X(k+j)`, `u_f^beta(k+j) = beta^-j u_f(k+j)`, scaled dynamics
//!   `(A_aug / beta, B_aug / beta)`, initial state `X_beta(k|k) = X_hat(k)` (eq. 12 at j = 0;
//!   the printed `beta^-1 X_hat(k)` would scale the gain by 1/beta);
//! - eq. (18) read as `Q = g Qbar + (1 - g) P_inf`, `R = g Rbar`, `g = gamma^2 / beta^2`, with
//!   `P_inf` the stabilising DARE solution of `(A_aug / gamma, B_aug / gamma, Qbar, Rbar)` (the
//!   printed `1/beta^2` prefactor and `B^T P B` are not consistent); then the infinite-horizon
//!   beta-scaled problem is exactly the gamma-LQR `dlqr(A_aug / gamma, B_aug / gamma, Qbar, Rbar)`;
//! - `Qbar = q_weight C_aug^T C_aug`, `Rbar = r_weight I_m` (the paper's Section 4 "Q, R"), plus
//!   the optional mode-dependent output weights of [`crate::modal_weights`] (section 4's
//!   "mode-dependent weighting matrices");
//! - Laguerre parameterisation (16): `u_f^beta(k+p) = Lb(p) eta` with `Lb(p) = diag(L_i(p)^T)`
//!   ([`LaguerreBasis::Scaled`], the paper as printed) or `u_f(k+p) = diag(L_i(p)^T) eta`, i.e.
//!   `Lb(p) = beta^-p diag(L_i(p)^T)` ([`LaguerreBasis::Unscaled`]);
//! - `R_L` of eq. (17): the finite sum `sum_{p<N} Lb(p)^T R Lb(p)` ([`RlForm::FiniteSum`]) or
//!   Wang's `dmpc` identity `blockdiag(r_i I_{N_i})` ([`RlForm::WangIdentity`]);
//! - `J = eta^T Omega eta + 2 eta^T Psi X_hat + const` with `Omega = R_L + sum_j Phi_j^T Q Phi_j`,
//!   `Psi = sum_j Phi_j^T Q (A_aug/beta)^j`, `Phi_j = sum_{p<j} (A_aug/beta)^{j-1-p} (B_aug/beta)
//!   Lb(p)`; unconstrained `eta = -Omega^-1 Psi X_hat`, first move `u_f(k) = -K X_hat(k)` with
//!   `K = Lb(0) Omega^-1 Psi`.

use crate::internal_model::AugmentedSystem;
use crate::laguerre::{Laguerre, LaguerreError};
use crate::modal_weights::{mode_projectors, output_weight, ModalWeightError};
use crate::riccati::{dlqr, eigenvalues_by_modulus, Lqr, RiccatiError};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Which input the Laguerre functions parameterise (eq. 16).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LaguerreBasis {
    /// The beta-scaled input `u_f^beta`, as the paper prints eq. (16).
    Scaled,
    /// The unscaled filtered input `u_f` (under which N = 20, N_i = 5, a = 0.76 approaches the LQR).
    Unscaled,
}

/// How `R_L` of eq. (17) is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RlForm {
    /// The paper's finite sum `sum_{j=1}^{N} L(j-1) R L(j-1)^T`.
    FiniteSum,
    /// Wang's `dmpc.m`: `blockdiag(r_i I)` (orthonormality over an infinite sum, eq. 15).
    WangIdentity,
}

/// Tuning of the MPC (defaults: the paper's Section 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcSettings {
    /// Prediction horizon N.
    pub horizon: usize,
    /// Exponential data weighting beta > 1 (eq. 7).
    pub beta: f64,
    /// Prescribed degree of stability gamma in (0, 1) (eq. 18).
    pub gamma: f64,
    /// `Qbar = q_weight C_aug^T C_aug`.
    pub q_weight: f64,
    /// `Rbar = r_weight I_m`.
    pub r_weight: f64,
    /// Laguerre pole a_i per input (one value: the same for every input).
    pub laguerre_pole: Vec<f64>,
    /// Laguerre terms N_i per input (one value: the same for every input).
    pub laguerre_terms: Vec<usize>,
    /// Reading of eq. (16).
    pub basis: LaguerreBasis,
    /// Form of `R_L` (eq. 17).
    pub r_form: RlForm,
    /// Extra output weight per oscillatory mode of the plant, by increasing frequency
    /// ([`crate::modal_weights::output_weight`]): `Qbar = q_weight (C_aug^T C_aug + sum_i w_i
    /// E_i^T E_i)`; empty (default) or zeros: the paper's `Qbar`.
    #[serde(default)]
    pub mode_weights: Vec<f64>,
}

impl Default for MpcSettings {
    /// The paper's Section 4 values; basis `unscaled` and the finite-sum `R_L` (see
    /// `control/INTERPRETATION.md`).
    fn default() -> Self {
        MpcSettings {
            horizon: 20,
            beta: 2.1,
            gamma: 0.95,
            q_weight: 10.0,
            r_weight: 3e-3,
            laguerre_pole: vec![0.76],
            laguerre_terms: vec![5],
            basis: LaguerreBasis::Unscaled,
            r_form: RlForm::FiniteSum,
            mode_weights: Vec::new(),
        }
    }
}

impl MpcSettings {
    /// The paper's formulation as printed: Laguerre on the beta-scaled input, finite-sum `R_L`.
    pub fn paper_literal() -> Self {
        MpcSettings {
            basis: LaguerreBasis::Scaled,
            ..MpcSettings::default()
        }
    }
}

/// Why the MPC cannot be designed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MpcDesignError {
    /// A setting is out of range.
    #[error("mpc setting `{field}`: {problem}")]
    BadSetting {
        field: &'static str,
        problem: String,
    },
    /// The gamma-scaled DARE of eq. (18) failed.
    #[error("eq. (18) Riccati equation: {0}")]
    Riccati(#[from] RiccatiError),
    /// A Laguerre network is invalid.
    #[error("laguerre: {0}")]
    Laguerre(#[from] LaguerreError),
    /// The Hessian `Omega` is not positive definite.
    #[error("the MPC Hessian Omega is not positive definite")]
    HessianNotPositiveDefinite,
    /// The mode-dependent weights cannot be formed.
    #[error("{0}")]
    ModeWeights(#[from] ModalWeightError),
}

/// The offline repetitive-MPC design.
#[derive(Clone, Debug)]
pub struct MpcDesign {
    /// The settings used.
    pub settings: MpcSettings,
    /// One Laguerre network per input.
    pub networks: Vec<Laguerre>,
    /// `Qbar`, `Rbar`.
    pub qbar: Mat<f64>,
    /// See `qbar`.
    pub rbar: Mat<f64>,
    /// `Q`, `R` of eq. (18).
    pub q: Mat<f64>,
    /// See `q`.
    pub r: Mat<f64>,
    /// The gamma-LQR `dlqr(A_aug/gamma, B_aug/gamma, Qbar, Rbar)` (its `p` is `P_inf`).
    pub gamma_lqr: Lqr,
    /// Eigenvalues of `A_aug - B_aug K_gamma_lqr` (decreasing modulus).
    pub lqr_eigenvalues: Vec<Complex64>,
    /// `Lb(p)`, `p = 0..N-1`: `u_f^beta(k+p) = Lb(p) eta` (m x n_eta each).
    pub basis: Vec<Mat<f64>>,
    /// Hessian `Omega` (n_eta x n_eta).
    pub omega: Mat<f64>,
    /// `Psi` (n_eta x n_aug).
    pub psi: Mat<f64>,
    /// Unconstrained gain: `u_f(k) = -K X_hat(k)`.
    pub k: Mat<f64>,
    /// Eigenvalues of `A_aug - B_aug K` (decreasing modulus).
    pub eigenvalues: Vec<Complex64>,
}

fn per_input<T: Copy>(field: &'static str, v: &[T], m: usize) -> Result<Vec<T>, MpcDesignError> {
    match v.len() {
        1 => Ok(vec![v[0]; m]),
        l if l == m => Ok(v.to_vec()),
        l => Err(MpcDesignError::BadSetting {
            field,
            problem: format!("{l} values for {m} inputs (give 1 or {m})"),
        }),
    }
}

fn check_settings(s: &MpcSettings) -> Result<(), MpcDesignError> {
    let bad = |field, problem: &str| {
        Err(MpcDesignError::BadSetting {
            field,
            problem: problem.to_string(),
        })
    };
    if s.horizon == 0 {
        return bad("horizon", "must be >= 1");
    }
    if !(s.beta.is_finite() && s.beta >= 1.0) {
        return bad("beta", "must be finite and >= 1");
    }
    if !(s.gamma > 0.0 && s.gamma < 1.0) {
        return bad("gamma", "must lie in (0, 1)");
    }
    if !(s.q_weight.is_finite() && s.q_weight >= 0.0) {
        return bad("q_weight", "must be finite and >= 0");
    }
    if !(s.r_weight.is_finite() && s.r_weight > 0.0) {
        return bad("r_weight", "must be finite and > 0");
    }
    Ok(())
}

/// Symmetric part `(M + M^T) / 2`.
fn sym(m: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

impl MpcDesign {
    /// Design the MPC for an augmented system (eq. 6).
    pub fn new(aug: &AugmentedSystem, settings: &MpcSettings) -> Result<Self, MpcDesignError> {
        check_settings(settings)?;
        let (na, m) = (aug.nstates(), aug.ninputs());
        let poles = per_input("laguerre_pole", &settings.laguerre_pole, m)?;
        let terms = per_input("laguerre_terms", &settings.laguerre_terms, m)?;
        let networks = poles
            .iter()
            .zip(&terms)
            .map(|(&a, &t)| Laguerre::new(a, t))
            .collect::<Result<Vec<_>, _>>()?;
        let n_eta: usize = terms.iter().sum();
        let (beta, gamma, n) = (settings.beta, settings.gamma, settings.horizon);

        let mut qbar = aug.c.transpose() * &aug.c;
        if settings.mode_weights.iter().any(|w| *w != 0.0) {
            let np = aug.n_plant;
            let a_plant = Mat::from_fn(np, np, |i, j| aug.a[(i, j)]);
            let c_plant = Mat::from_fn(aug.noutputs(), np, |i, j| aug.c[(i, j)]);
            let modes = mode_projectors(&a_plant)?;
            qbar += output_weight(&c_plant, &modes, &settings.mode_weights, na)?;
        }
        let qbar = sym(&(qbar * faer::Scale(settings.q_weight)));
        let rbar = Mat::from_fn(m, m, |i, j| if i == j { settings.r_weight } else { 0.0 });
        let gamma_lqr = dlqr(
            &(&aug.a * faer::Scale(1.0 / gamma)),
            &(&aug.b * faer::Scale(1.0 / gamma)),
            &qbar,
            &rbar,
        )?;
        let lqr_eigenvalues = eigenvalues_by_modulus(&(&aug.a - &aug.b * &gamma_lqr.k))?;
        let g = gamma * gamma / (beta * beta);
        let q = sym(&(&qbar * faer::Scale(g) + &gamma_lqr.p * faer::Scale(1.0 - g)));
        let r = &rbar * faer::Scale(g);

        // Lb(p), p = 0..N-1
        let seqs: Vec<Vec<Vec<f64>>> = networks.iter().map(|l| l.sequence(n)).collect();
        let basis: Vec<Mat<f64>> = (0..n)
            .map(|p| {
                let scale = match settings.basis {
                    LaguerreBasis::Scaled => 1.0,
                    LaguerreBasis::Unscaled => beta.powi(-(p as i32)),
                };
                let mut lb = Mat::<f64>::zeros(m, n_eta);
                let mut off = 0;
                for (i, s) in seqs.iter().enumerate() {
                    for (t, v) in s[p].iter().enumerate() {
                        lb[(i, off + t)] = scale * v;
                    }
                    off += s[p].len();
                }
                lb
            })
            .collect();

        let ab = &aug.a * faer::Scale(1.0 / beta);
        let bb = &aug.b * faer::Scale(1.0 / beta);
        let mut phi = Mat::<f64>::zeros(na, n_eta);
        let mut apow = Mat::<f64>::identity(na, na);
        let mut omega = Mat::<f64>::zeros(n_eta, n_eta);
        let mut psi = Mat::<f64>::zeros(n_eta, na);
        for lb in &basis {
            phi = &ab * &phi + &bb * lb;
            apow = &ab * &apow;
            let qphi = &q * &phi;
            omega += phi.transpose() * &qphi;
            psi += qphi.transpose() * &apow;
        }
        match settings.r_form {
            RlForm::FiniteSum => {
                for lb in &basis {
                    omega += lb.transpose() * &r * lb;
                }
            }
            RlForm::WangIdentity => {
                let mut off = 0;
                for (i, &t) in terms.iter().enumerate() {
                    for d in 0..t {
                        omega[(off + d, off + d)] += r[(i, i)];
                    }
                    off += t;
                }
            }
        }
        let omega = sym(&omega);
        let llt = omega
            .llt(Side::Lower)
            .map_err(|_| MpcDesignError::HessianNotPositiveDefinite)?;
        let k = &basis[0] * llt.solve(&psi);
        let eigenvalues = eigenvalues_by_modulus(&(&aug.a - &aug.b * &k))?;
        Ok(MpcDesign {
            settings: settings.clone(),
            networks,
            qbar,
            rbar,
            q,
            r,
            gamma_lqr,
            lqr_eigenvalues,
            basis,
            omega,
            psi,
            k,
            eigenvalues,
        })
    }

    /// Number of decision variables `sum N_i`.
    pub fn decision_variables(&self) -> usize {
        self.omega.nrows()
    }

    /// Relative gain distance `||K - K_lqr||_F / ||K_lqr||_F` to the gamma-LQR.
    pub fn gain_error_vs_lqr(&self) -> f64 {
        (&self.k - &self.gamma_lqr.k).norm_l2() / self.gamma_lqr.k.norm_l2()
    }

    /// Largest distance between matched closed-loop eigenvalues of the MPC and the gamma-LQR
    /// (each MPC eigenvalue matched greedily to the nearest unused LQR eigenvalue).
    pub fn eigenvalue_distance_vs_lqr(&self) -> f64 {
        max_matched_distance(&self.eigenvalues, &self.lqr_eigenvalues)
    }
}

/// Greedy nearest matching of two equally long eigenvalue lists; the largest matched distance.
pub fn max_matched_distance(a: &[Complex64], b: &[Complex64]) -> f64 {
    let mut used = vec![false; b.len()];
    let mut worst: f64 = 0.0;
    for x in a {
        let best = (0..b.len()).filter(|&j| !used[j]).min_by(|&i, &j| {
            (b[i] - x)
                .norm()
                .partial_cmp(&(b[j] - x).norm())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        if let Some(j) = best {
            used[j] = true;
            worst = worst.max((b[j] - x).norm());
        }
    }
    worst
}
