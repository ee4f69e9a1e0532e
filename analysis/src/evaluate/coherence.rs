//! The coherence of a closed-loop FRF estimate: over the whole band, and away from
//! resonances and anti-resonances per band (the acceptance measure of the measurement).

use super::error::EvalError;
use avc_ident::band::Band;
use avc_ident::spectral::FrfEstimate;

/// Summary of the ordinary coherence disturbance -> output over the FRF band.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoherenceSummary {
    pub min: f64,
    pub median: f64,
    /// Fraction of the lines with coherence above 0.9.
    pub fraction_above_0_9: f64,
}

pub(super) fn coherence_summary(est: &FrfEstimate) -> Result<CoherenceSummary, EvalError> {
    let mut c: Vec<f64> = est.multiple_coherence[0]
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    if c.is_empty() {
        return Err(EvalError::Empty("no finite coherence line".into()));
    }
    c.sort_by(f64::total_cmp);
    Ok(CoherenceSummary {
        min: c[0],
        median: c[c.len() / 2],
        fraction_above_0_9: c.iter().filter(|v| **v > 0.9).count() as f64 / c.len() as f64,
    })
}

/// The bands of [`coherence_away`], Hz: the paper's random-test band above the shaker's
/// lowest useful line, then its parts (the plant's nominal band split at the first modes, the
/// modes the plant model leaves out).
pub const AWAY_BANDS_HZ: [Band; 5] = [
    Band::constant(1.0, 800.0),
    Band::constant(1.0, 100.0),
    Band::constant(100.0, 250.0),
    Band::constant(250.0, 500.0),
    Band::constant(500.0, 800.0),
];
/// A line departing from the local level of `|H|` by more than this (dB) is near a resonance
/// (above) or an anti-resonance (below).
pub const AWAY_LEVEL_DB: f64 = 3.0;
/// Half-width of the local level's window, relative to the line's frequency ...
pub const AWAY_WINDOW: f64 = 0.05;
/// ... and at least this, Hz.
pub const AWAY_WINDOW_MIN_HZ: f64 = 1.0;
/// Lines next to a line near a resonance or anti-resonance that are excluded with it: the
/// half-width of the Hann window's main lobe, in lines.
pub const AWAY_GUARD_LINES: usize = 2;
/// The coherence a line away from resonances and anti-resonances should exceed.
pub const COHERENCE_REQUIRED: f64 = 0.9;

/// The coherence of one band away from resonances and anti-resonances.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AwayCoherence {
    pub start_hz: f64,
    pub end_hz: f64,
    /// FRF lines in the band with a finite coherence.
    pub lines: usize,
    /// Those of them away from resonances and anti-resonances ([`away_lines`]).
    pub away_lines: usize,
    /// Fraction of the away lines whose coherence exceeds [`COHERENCE_REQUIRED`].
    pub fraction_above_0_9: f64,
    pub min: f64,
    /// Frequency of the smallest away coherence.
    pub min_hz: f64,
    pub median: f64,
}

/// Which lines of an FRF magnitude `mag` (on the increasing grid `freqs_hz`) are away from
/// resonances and anti-resonances. The rule is the half-power criterion applied to the FRF's
/// local level instead of a peak: the local level at `f` is the median of `|H|` over
/// `f (1 +- AWAY_WINDOW)` (at least `+- AWAY_WINDOW_MIN_HZ`; the median is not pulled by the
/// few lines of a peak or a notch); a line whose `|H|` lies more than [`AWAY_LEVEL_DB`] above
/// that level is on a resonance, more than 3 dB below it in an anti-resonance (a notch of the
/// closed-loop FRF included), and the [`AWAY_GUARD_LINES`] lines on either side of such a line
/// share its Hann leakage and are excluded with it. The rule needs no model or mode list, so
/// recorded runs get the same treatment; it is applied to each run's own FRF.
pub fn away_lines(freqs_hz: &[f64], mag: &[f64]) -> Vec<bool> {
    let n = freqs_hz.len().min(mag.len());
    let limit = 10f64.powf(AWAY_LEVEL_DB / 20.0);
    let mut window = Vec::new();
    let near: Vec<bool> = (0..n)
        .map(|k| {
            let half = (AWAY_WINDOW * freqs_hz[k]).max(AWAY_WINDOW_MIN_HZ);
            let lo = freqs_hz[..n].partition_point(|f| *f < freqs_hz[k] - half);
            let hi = freqs_hz[..n].partition_point(|f| *f <= freqs_hz[k] + half);
            window.clear();
            window.extend_from_slice(&mag[lo..hi]);
            let mid = window.len() / 2;
            let (_, level, _) = window.select_nth_unstable_by(mid, f64::total_cmp);
            let level = *level;
            !(mag[k] <= level * limit && mag[k] >= level / limit)
        })
        .collect();
    (0..n)
        .map(|k| {
            let lo = k.saturating_sub(AWAY_GUARD_LINES);
            let hi = (k + AWAY_GUARD_LINES + 1).min(n);
            !near[lo..hi].iter().any(|x| *x)
        })
        .collect()
}

/// The coherence of the first response/excitation pair of `est` on the lines away from
/// resonances and anti-resonances ([`away_lines`] of its own `|H|`), for each band of
/// [`AWAY_BANDS_HZ`] that has such lines (the acceptance measure of the closed-loop FRF
/// measurement: > [`COHERENCE_REQUIRED`] there). In a linear loop `y = S (G_d w + G_u n_i + n_m)`,
/// `S = (I + G_u K)^-1`: the sensor noise `n_m` and the actuator input noise `n_i` reach the
/// measured output through the same sensitivity function as the disturbance's response, so
/// feedback leaves the coherence `w -> y` unchanged (the notches of `S` cancel): it measures the
/// signal-to-noise ratio of the open-loop path, not the controller.
pub fn coherence_away(est: &FrfEstimate) -> Vec<AwayCoherence> {
    let f = est.frf.freqs_hz();
    let mag: Vec<f64> = est.frf.h().iter().map(|h| h[(0, 0)].norm()).collect();
    let away = away_lines(f, &mag);
    let coh = &est.multiple_coherence[0];
    AWAY_BANDS_HZ
        .iter()
        .filter_map(|&b| {
            let band: Vec<usize> = (0..f.len())
                .filter(|&k| b.contains(f[k]) && coh[k].is_finite())
                .collect();
            let mut c: Vec<(f64, f64)> = band
                .iter()
                .filter(|&&k| away[k])
                .map(|&k| (coh[k], f[k]))
                .collect();
            if c.is_empty() {
                return None;
            }
            c.sort_by(|a, b| a.0.total_cmp(&b.0));
            Some(AwayCoherence {
                start_hz: b.lo_hz(),
                end_hz: b.hi_hz(),
                lines: band.len(),
                away_lines: c.len(),
                fraction_above_0_9: c.iter().filter(|v| v.0 > COHERENCE_REQUIRED).count() as f64
                    / c.len() as f64,
                min: c[0].0,
                min_hz: c[0].1,
                median: c[c.len() / 2].0,
            })
        })
        .collect()
}
