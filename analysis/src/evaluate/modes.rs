//! Attenuation per mode: the open-loop peak near each mode against the closed-loop peak in the
//! mode's basin, and whether the disturbance excited the mode at all.

use super::error::EvalError;
use avc_ident::band::Band;
use avc_ident::frf::Frf;
use serde::Deserialize;

/// The FRF peak near one mode, open and closed loop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeAttenuation {
    /// The mode's nominal frequency (Hz).
    pub freq_hz: f64,
    /// Frequency and magnitude of the open-loop peak in the window.
    pub open_peak_hz: f64,
    pub open_peak: f64,
    /// Frequency and magnitude of the closed-loop peak in the mode's basin (it may have moved).
    pub closed_peak_hz: f64,
    pub closed_peak: f64,
    /// `20 log10(open_peak / closed_peak)`: positive = attenuation.
    pub attenuation_db: f64,
}

pub(super) fn channel(
    frf: &Frf,
    which: &'static str,
    output: &str,
    input: &str,
) -> Result<(usize, usize), EvalError> {
    let i = frf.outputs().iter().position(|n| n == output);
    let j = frf.inputs().iter().position(|n| n == input);
    match (i, j) {
        (Some(i), Some(j)) => Ok((i, j)),
        _ => Err(EvalError::MissingChannel {
            which,
            output: output.into(),
            input: input.into(),
        }),
    }
}

/// The (frequency, magnitude) pair of largest magnitude (the first of equal ones).
fn largest(lines: impl Iterator<Item = (f64, f64)>) -> Option<(f64, f64)> {
    lines.fold(None, |best: Option<(f64, f64)>, (f, m)| match best {
        Some((_, bm)) if bm >= m => best,
        _ => Some((f, m)),
    })
}

/// Largest |H_ij| over the lines in `[lo, hi]`: (frequency, magnitude).
fn peak(
    frf: &Frf,
    which: &'static str,
    ij: (usize, usize),
    freq_hz: f64,
    lo: f64,
    hi: f64,
) -> Result<(f64, f64), EvalError> {
    largest(
        frf.freqs_hz()
            .iter()
            .zip(frf.h())
            .filter(|(f, _)| **f >= lo && **f <= hi)
            .map(|(f, h)| (*f, h[ij].norm())),
    )
    .ok_or(EvalError::NoLinesNearMode {
        which,
        freq_hz,
        lo,
        hi,
    })
}

/// Largest closed-loop |H_ij| over the lines in `[lo, hi]` whose coherence is at least
/// [`MIN_MODE_COHERENCE`] (an estimate there is a response, not the noise over a vanishing
/// excitation, as at the end of a chirp's band); all lines of the range when none is (or the
/// FRF carries no coherence).
fn coherent_peak(
    frf: &Frf,
    ij: (usize, usize),
    freq_hz: f64,
    lo: f64,
    hi: f64,
) -> Result<(f64, f64), EvalError> {
    if let Some(coh) = frf.coherence() {
        let best = largest(
            frf.freqs_hz()
                .iter()
                .zip(frf.h())
                .zip(coh)
                .filter(|((f, _), g)| **f >= lo && **f <= hi && g[ij] >= MIN_MODE_COHERENCE)
                .map(|((f, h), _)| (*f, h[ij].norm())),
        );
        if let Some(b) = best {
            return Ok(b);
        }
    }
    peak(frf, "closed loop", ij, freq_hz, lo, hi)
}

/// The search range of each mode's closed-loop peak, its *basin*: from the geometric mean with
/// the mode below to the geometric mean with the mode above (`modes_hz` ascending; the outer
/// modes mirror their inner neighbour in log frequency; a single mode keeps
/// `freq * (1 +- rel_window)`). Feedback moves peaks further than any fixed window: the PID's
/// integral of velocity stiffens the rig's second mode from 77 to 93 Hz (+21 %).
pub fn mode_basins(modes_hz: &[f64], rel_window: f64) -> Vec<(f64, f64)> {
    let n = modes_hz.len();
    (0..n)
        .map(|i| {
            let f = modes_hz[i];
            if n == 1 {
                return (f * (1.0 - rel_window), f * (1.0 + rel_window));
            }
            let below = if i > 0 {
                modes_hz[i - 1]
            } else {
                f * f / modes_hz[1]
            };
            let above = if i + 1 < n {
                modes_hz[i + 1]
            } else {
                f * f / modes_hz[n - 2]
            };
            ((f * below).sqrt(), (f * above).sqrt())
        })
        .collect()
}

/// Attenuation of each mode: the open-loop peak of `|H_output/input|` within
/// `freq * (1 +- rel_window)` (the mode) against the closed-loop peak over the mode's
/// [`mode_basins`] (where feedback may have moved it; coherent lines only, [`coherent_peak`]).
pub fn attenuation_per_mode(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    modes_hz: &[f64],
    rel_window: f64,
) -> Result<Vec<ModeAttenuation>, EvalError> {
    let basins = mode_basins(modes_hz, rel_window);
    modes_hz
        .iter()
        .zip(&basins)
        .map(|(&f, &basin)| {
            let window = (f * (1.0 - rel_window), f * (1.0 + rel_window));
            attenuation_at(open, closed, output, input, f, window, basin)
        })
        .collect()
}

/// [`attenuation_per_mode`] of one mode: the open-loop peak over `window`, the closed-loop one
/// over its basin.
fn attenuation_at(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    f: f64,
    window: (f64, f64),
    (lo, hi): (f64, f64),
) -> Result<ModeAttenuation, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let (fo, mo) = peak(open, "open loop", io, f, window.0, window.1)?;
    let (fc, mc) = coherent_peak(closed, ic, f, lo, hi)?;
    Ok(ModeAttenuation {
        freq_hz: f,
        open_peak_hz: fo,
        open_peak: mo,
        closed_peak_hz: fc,
        closed_peak: mc,
        attenuation_db: 20.0 * (mo / mc).log10(),
    })
}

/// Least median open-loop coherence over a mode's window for the mode to count as excited when
/// the manifest states no excitation band. Uncorrelated signals give a coherence of about `1/K`
/// with `K` averages (0.08 for 12); measured on the rig's open loop (window +-5 %), excited modes
/// lie at 0.47–0.99 (the transient pulse and the 6–25 Hz sweep lowest: leakage of the 16 Hz mode)
/// and modes outside a chirp's band at 0.05–0.08, so 0.25 separates the two with margin.
pub const MIN_MODE_COHERENCE: f64 = 0.25;

/// Relative guard at the ends of an excitation band in the closed-loop peak search: the rig's
/// 1–250 Hz chirp gives a coherent |H| of 10.8 at 248.3 Hz (the open-loop mode-3 peak is 0.70),
/// the end of the sweep, which 5 % (237.5 Hz) leaves out.
pub const BAND_EDGE_GUARD: f64 = 0.05;

/// One manifest mode of a run, judged against what the disturbance excites.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeResult {
    /// The mode's nominal frequency (Hz).
    pub freq_hz: f64,
    /// Median open-loop coherence disturbance -> output over the mode's search window (NaN when
    /// the open-loop FRF carries no coherence; JSON null, read back as NaN).
    #[serde(deserialize_with = "null_as_nan")]
    pub open_coherence: f64,
    /// Whether the run excited the mode ([`mode_excited`]).
    pub excited: bool,
    /// [`attenuation_per_mode`] at the mode when excited; `None` (JSON null) otherwise.
    pub attenuation: Option<ModeAttenuation>,
}

/// A number that JSON holds as null when it was NaN (serde_json writes non-finite numbers so).
fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Option::<f64>::deserialize(d).map(|v| v.unwrap_or(f64::NAN))
}

impl ModeResult {
    /// The attenuation in dB of an excited mode.
    pub fn attenuation_db(&self) -> Option<f64> {
        self.attenuation.map(|a| a.attenuation_db)
    }
}

/// Whether a mode at `freq_hz` was excited: inside `excitation_hz` (inclusive) when the band is
/// known, else when `open_coherence >= MIN_MODE_COHERENCE`.
pub fn mode_excited(freq_hz: f64, excitation_hz: Option<Band>, open_coherence: f64) -> bool {
    match excitation_hz {
        Some(band) => band.contains(freq_hz),
        None => open_coherence >= MIN_MODE_COHERENCE,
    }
}

/// Median ordinary coherence of pair `ij` over the lines in `[lo, hi]` (NaN without any).
fn median_coherence(frf: &Frf, ij: (usize, usize), lo: f64, hi: f64) -> f64 {
    let Some(coh) = frf.coherence() else {
        return f64::NAN;
    };
    let mut c: Vec<f64> = frf
        .freqs_hz()
        .iter()
        .zip(coh)
        .filter(|(f, g)| **f >= lo && **f <= hi && g[ij].is_finite())
        .map(|(_, g)| g[ij])
        .collect();
    if c.is_empty() {
        return f64::NAN;
    }
    c.sort_by(f64::total_cmp);
    c[c.len() / 2]
}

/// Every mode of `modes_hz` with its open-loop coherence over `freq * (1 +- rel_window)`, whether
/// it was excited ([`mode_excited`] with `excitation_hz`, and inside that band shrunk by
/// [`BAND_EDGE_GUARD`] at each end) and, for the excited ones, its [`attenuation_per_mode`]
/// (the open-loop window and the basin clipped to the shrunk band).
pub fn judge_modes(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    modes_hz: &[f64],
    rel_window: f64,
    excitation_hz: Option<Band>,
) -> Result<Vec<ModeResult>, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let basins = mode_basins(modes_hz, rel_window);
    modes_hz
        .iter()
        .zip(&basins)
        .map(|(&f, &basin)| {
            let open_coherence =
                median_coherence(open, io, f * (1.0 - rel_window), f * (1.0 + rel_window));
            // the windows within the excitation, away from its edges (beyond them the FRF is
            // noise; at them a chirp's spectrum ripples and a noise filter rolls off); a mode
            // beyond the guarded edges is not judged (the 790.7 Hz mode of a steel beam under a
            // 0-800 Hz excitation: its open-loop window reached a 825.9 Hz line of noise)
            let (lo, hi) = match excitation_hz {
                Some(band) => (
                    band.lo_hz() * (1.0 + BAND_EDGE_GUARD),
                    band.hi_hz() / (1.0 + BAND_EDGE_GUARD),
                ),
                None => (0.0, f64::INFINITY),
            };
            let excited = mode_excited(f, excitation_hz, open_coherence) && f >= lo && f <= hi;
            let window = (
                (f * (1.0 - rel_window)).max(lo),
                (f * (1.0 + rel_window)).min(hi),
            );
            let basin = (basin.0.max(lo), basin.1.min(hi));
            let attenuation = if excited {
                Some(attenuation_at(
                    open, closed, output, input, f, window, basin,
                )?)
            } else {
                None
            };
            Ok(ModeResult {
                freq_hz: f,
                open_coherence,
                excited,
                attenuation,
            })
        })
        .collect()
}
