//! How a run set is judged: the Welch plan of the closed-loop FRFs and the mode window.

use super::error::EvalError;
use avc_ident::spectral::{Detrend, Overlap, WelchConfig};
use avc_ident::window::Window;

/// Least number of Welch averages the automatic segment length aims for.
pub const MIN_AVERAGES: usize = 8;

/// How [`evaluate_runs`] judges a run set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyzeSettings {
    /// Welch segment length; `None` = [`auto_nperseg`] of the shortest record.
    pub nperseg: Option<usize>,
    /// Half-width of the open-loop peak search and of the coherence window around each mode,
    /// relative (0.05 = +-5 %; the closed-loop peak is searched over [`mode_basins`]).
    pub mode_window: f64,
    /// A closed loop that exceeds the open loop by more than this (dB) is reported as amplifying.
    pub amplification_db: f64,
}

impl Default for AnalyzeSettings {
    fn default() -> Self {
        AnalyzeSettings {
            nperseg: None,
            mode_window: 0.05,
            amplification_db: 1.0,
        }
    }
}

/// The largest power of two whose Welch estimate with overlap 2/3 still averages at least
/// [`MIN_AVERAGES`] segments over `len` samples (`K = 1 + (len - n) / (n - round(2n/3))`),
/// or `None` when not even 8 samples give that many.
pub fn auto_nperseg(len: usize) -> Option<usize> {
    let averages = |n: usize| {
        let step = n - (2.0 * n as f64 / 3.0).round_ties_even() as usize;
        if len < n {
            0
        } else {
            1 + (len - n) / step
        }
    };
    let mut n = 8usize;
    if averages(n) < MIN_AVERAGES {
        return None;
    }
    while averages(2 * n) >= MIN_AVERAGES {
        n *= 2;
    }
    Some(n)
}

/// The Welch plan of [`evaluate_runs`]: Hann, overlap 2/3, constant detrend, segment length
/// `settings.nperseg` or [`auto_nperseg`] of the shortest record (`shortest` samples).
pub fn welch_plan(shortest: usize, settings: &AnalyzeSettings) -> Result<WelchConfig, EvalError> {
    let nperseg = match settings.nperseg {
        Some(n) => n,
        None => auto_nperseg(shortest).ok_or_else(|| {
            EvalError::Empty(format!(
                "runs of {shortest} samples are too short for {MIN_AVERAGES} Welch averages"
            ))
        })?,
    };
    Ok(WelchConfig {
        nperseg,
        overlap: Overlap::Fraction(2.0 / 3.0),
        window: Window::Hann,
        detrend: Detrend::Constant,
    })
}
