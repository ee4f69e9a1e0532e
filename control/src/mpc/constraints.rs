//! Constraints on the actual actuator input (REFERENCE §9 item 17, §10.2).
//!
//! The MPC decides the filtered input `u_f = Gamma(q^-1) u`, but the actuators saturate on `u`.
//! Over the horizon, with `g` the impulse response of `1/Gamma(q^-1)`,
//!
//! ```text
//! u(k+j) = sum_{l=0}^{j} g_{j-l} u_f(k+l) + u_free(k+j),   u_f(k+l) = beta^l Lb(l) eta,
//! ```
//!
//! where `u_free(k+j) = sum_{i=1}^{n_w} F_{j,i} u(k-i)` is the free response of the recursion
//! `u(t) = -sum_i alpha_i u(t-i)` from the past inputs. So `u(k+j) = Mu_j eta + u_free(k+j)`, and
//! `|u_i(k+j)| <= u_i0` for `j < Nc` is `[Mu; -Mu] eta <= [u0 - u_free; u0 + u_free]` (rows ordered
//! j-major, then input; the amplitude block first, the optional rate block after it).
//!
//! The default constraint horizon is `Nc = 1` (first move only): over the whole horizon the rows
//! grow like `beta^j` and Hildreth cannot solve them (REFERENCE §10.2), whereas the first-move
//! problem is always feasible and solves in a few sweeps.

use super::design::MpcDesign;
use crate::internal_model::InternalModel;
use faer::Mat;
use serde::{Deserialize, Serialize};

/// Input limits (defaults: +-200 V, first move only, no rate limit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConstraintSettings {
    /// `u_i0` per input (one value: the same for every input), volts.
    pub umax: Vec<f64>,
    /// Constraint horizon Nc (1 = first move; `0` disables the constraints).
    pub horizon: usize,
    /// Optional rate limit `|u_i(t) - u_i(t-1)| <= du_i` per sample, volts.
    pub rate: Option<Vec<f64>>,
}

impl Default for ConstraintSettings {
    fn default() -> Self {
        ConstraintSettings {
            umax: vec![200.0],
            horizon: 1,
            rate: None,
        }
    }
}

/// Why a constraint set cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConstraintError {
    /// Wrong number of per-input values, or a non-positive bound.
    #[error("constraint setting `{field}`: {problem}")]
    BadSetting {
        field: &'static str,
        problem: String,
    },
}

fn expand(field: &'static str, v: &[f64], m: usize) -> Result<Vec<f64>, ConstraintError> {
    let out = match v.len() {
        1 => vec![v[0]; m],
        l if l == m => v.to_vec(),
        l => {
            return Err(ConstraintError::BadSetting {
                field,
                problem: format!("{l} values for {m} inputs (give 1 or {m})"),
            })
        }
    };
    if out.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(ConstraintError::BadSetting {
            field,
            problem: "every bound must be finite and > 0".to_string(),
        });
    }
    Ok(out)
}

/// The linear inequality `M eta <= b(u_past, u_ff)` of one MPC step.
#[derive(Clone, Debug)]
pub struct InputConstraints {
    /// Bounds per input.
    pub umax: Vec<f64>,
    /// Rate bounds per input, if any.
    pub rate: Option<Vec<f64>>,
    /// Constraint horizon Nc.
    pub horizon: usize,
    /// `Mu` (Nc m x n_eta), j-major.
    pub mu: Mat<f64>,
    /// `F` (Nc x n_w): `u_free(k+j) = sum_i F[j][i-1] u(k-i)`.
    pub free: Mat<f64>,
    /// The full row matrix `M` (`2 Nc m` amplitude rows, then `2 Nc m` rate rows if any).
    pub m: Mat<f64>,
}

impl InputConstraints {
    /// Build the constraint rows of a design.
    pub fn new(
        design: &MpcDesign,
        gamma: &InternalModel,
        settings: &ConstraintSettings,
    ) -> Result<Self, ConstraintError> {
        let m = design.basis[0].nrows();
        let n_eta = design.decision_variables();
        let nc = settings.horizon;
        if nc > design.basis.len() {
            return Err(ConstraintError::BadSetting {
                field: "horizon",
                problem: format!(
                    "constraint horizon {nc} exceeds the prediction horizon {}",
                    design.basis.len()
                ),
            });
        }
        let umax = expand("umax", &settings.umax, m)?;
        let rate = settings
            .rate
            .as_ref()
            .map(|r| expand("rate", r, m))
            .transpose()?;
        let g = gamma.inverse_impulse_response(nc);
        let beta = design.settings.beta;
        let mut mu = Mat::<f64>::zeros(nc * m, n_eta);
        for j in 0..nc {
            for l in 0..=j {
                let w = g[j - l] * beta.powi(l as i32);
                for i in 0..m {
                    for c in 0..n_eta {
                        mu[(j * m + i, c)] += w * design.basis[l][(i, c)];
                    }
                }
            }
        }
        let nw = gamma.order();
        let mut free = Mat::<f64>::zeros(nc, nw);
        for i in 0..nw {
            // unit initial condition u(k-1-i) = 1
            let mut hist = vec![0.0; nw]; // hist[t] = u(k-1-t)
            hist[i] = 1.0;
            for j in 0..nc {
                let u: f64 = -(1..=nw).map(|t| gamma.coeffs[t] * hist[t - 1]).sum::<f64>();
                free[(j, i)] = u;
                hist.rotate_right(1);
                hist[0] = u;
            }
        }
        let rows = nc * m;
        let nblocks = if rate.is_some() { 4 } else { 2 };
        let mut mm = Mat::<f64>::zeros(nblocks * rows, n_eta);
        for r in 0..rows {
            for c in 0..n_eta {
                mm[(r, c)] = mu[(r, c)];
                mm[(rows + r, c)] = -mu[(r, c)];
                if rate.is_some() {
                    let prev = if r >= m { mu[(r - m, c)] } else { 0.0 };
                    mm[(2 * rows + r, c)] = mu[(r, c)] - prev;
                    mm[(3 * rows + r, c)] = -(mu[(r, c)] - prev);
                }
            }
        }
        Ok(InputConstraints {
            umax,
            rate,
            horizon: nc,
            mu,
            free,
            m: mm,
        })
    }

    /// Number of inequality rows.
    pub fn nrows(&self) -> usize {
        self.m.nrows()
    }

    /// Right-hand side `b` for the past inputs `u_past` (`u_past[t*m + i] = u_i(k-1-t)`,
    /// `t < n_w`) and a feed-forward `u_ff` added to the MPC input at the actuators (the bound
    /// applies to the total). Allocation-free; `b.len() == self.nrows()`.
    pub fn fill_bounds(&self, u_past: &[f64], u_ff: &[f64], b: &mut [f64]) {
        let m = self.umax.len();
        let rows = self.horizon * m;
        let nw = self.free.ncols();
        for j in 0..self.horizon {
            for i in 0..m {
                let mut free = 0.0;
                for t in 0..nw {
                    free += self.free[(j, t)] * u_past[t * m + i];
                }
                let r = j * m + i;
                b[r] = self.umax[i] - u_ff[i] - free;
                b[rows + r] = self.umax[i] + u_ff[i] + free;
                if let Some(rate) = &self.rate {
                    // u(k+j) - u(k+j-1): the free part minus the previous free part (or u(k-1))
                    let prev = if j == 0 {
                        u_past[i]
                    } else {
                        (0..nw)
                            .map(|t| self.free[(j - 1, t)] * u_past[t * m + i])
                            .sum()
                    };
                    b[2 * rows + r] = rate[i] - (free - prev);
                    b[3 * rows + r] = rate[i] + (free - prev);
                }
            }
        }
    }
}
