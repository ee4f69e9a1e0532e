//! How well a model reproduces an FRF: relative Frobenius errors over the frequency grid.
//!
//! Per channel `e_ij = sqrt(sum_k |G_ij(k) - Ĝ_ij(k)|^2 / sum_k |G_ij(k)|^2)`, overall the same
//! with the sums also over all channels; in dB, `20 log10(e)`.

use crate::lti::{LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64;

/// Relative errors of one model against data.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    /// `p x m`, output i, input j.
    pub per_channel: Mat<f64>,
    pub overall: f64,
}

/// `20 log10(e)`.
pub fn to_db(e: f64) -> f64 {
    20.0 * e.log10()
}

/// Relative FRF errors of `model` against `g` at `freqs_hz`.
pub fn fit_report(
    model: &StateSpace,
    freqs_hz: &[f64],
    g: &[Mat<Complex64>],
) -> Result<FitReport, LtiError> {
    let gh = model.freqresp(freqs_hz)?;
    Ok(relative_errors(g, &gh))
}

/// Relative errors of `g_hat` against `g` (same shapes).
pub fn relative_errors(g: &[Mat<Complex64>], g_hat: &[Mat<Complex64>]) -> FitReport {
    let (p, m) = (g[0].nrows(), g[0].ncols());
    let mut num = Mat::<f64>::zeros(p, m);
    let mut den = Mat::<f64>::zeros(p, m);
    for (a, b) in g.iter().zip(g_hat) {
        for j in 0..m {
            for i in 0..p {
                num[(i, j)] += (a[(i, j)] - b[(i, j)]).norm_sqr();
                den[(i, j)] += a[(i, j)].norm_sqr();
            }
        }
    }
    let total_num: f64 = num.col_iter().map(|c| c.iter().sum::<f64>()).sum();
    let total_den: f64 = den.col_iter().map(|c| c.iter().sum::<f64>()).sum();
    FitReport {
        per_channel: Mat::from_fn(p, m, |i, j| (num[(i, j)] / den[(i, j)]).sqrt()),
        overall: (total_num / total_den).sqrt(),
    }
}
