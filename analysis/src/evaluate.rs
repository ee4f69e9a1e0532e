//! The numbers that decide a controller comparison (paper Section 4): attenuation per mode from
//! closed- vs open-loop FRFs, broadband RMS ratios, time in saturation, constraint violations and
//! observer error statistics.
//!
//! Conventions: an *attenuation* is reported in dB as `20 log10(open / closed)`, so a positive
//! number is a reduction and a negative one an amplification. RMS is the root mean square of the
//! samples (no mean removal). A sample is *in saturation* when `|u| >= (1 - SAT_TOL) u_max`, and a
//! *violation* when `|u| > (1 + SAT_TOL) u_max`.
//!
//! [`evaluate_runs`] applies all of these to a whole runs directory ([`RunSet`]): the closed-loop
//! FRF disturbance -> output of every run is a Welch H1 estimate (periodic Hann, overlap 2/3,
//! constant detrend, one-sided density spectra as in `avc frf`), and the open run is the reference.
//!
//! **Only where the disturbance excites.** A closed/open FRF ratio at a frequency the disturbance
//! does not drive is a ratio of two noise estimates (the saturation chirp, 6–25 Hz, says nothing
//! about the 77 Hz mode). So [`evaluate_runs`] reports a mode's attenuation only for an *excited*
//! mode ([`mode_excited`]: inside the manifest's `excitation_hz`, or, for runs whose manifest
//! does not state the band, with a median open-loop coherence of at least
//! [`MIN_MODE_COHERENCE`] over the mode's window) and computes the band RMS ratio and the
//! amplifying bands over the excitation band ([`judged_band`]).

use crate::runs::RunSet;
use avc_ident::frf::Frf;
use avc_ident::record::TimeRecord;
use avc_ident::spectral::{
    estimate_frf, Detrend, Estimator, FrfEstimate, Overlap, SpectralError, WelchConfig,
};
use avc_ident::window::Window;
use serde::Deserialize;

/// Relative tolerance on the actuator limit for saturation and violation counts.
pub const SAT_TOL: f64 = 1e-9;

/// Why an evaluation cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// An FRF lacks the requested channel pair.
    #[error("FRF `{which}` has no channel {output}/{input}")]
    MissingChannel {
        which: &'static str,
        output: String,
        input: String,
    },
    /// The FRF has no line inside the window around a mode.
    #[error("FRF `{which}` has no line within {lo:.3}..{hi:.3} Hz (mode at {freq_hz:.3} Hz)")]
    NoLinesNearMode {
        which: &'static str,
        freq_hz: f64,
        lo: f64,
        hi: f64,
    },
    /// An empty signal, band or window.
    #[error("{0}")]
    Empty(String),
    /// A non-positive actuator limit or sample rate.
    #[error("{0}")]
    BadSetting(String),
    /// A run lacks a channel the manifest names.
    #[error("run `{controller}` has no channel `{channel}`")]
    MissingRunChannel { controller: String, channel: String },
    /// The FRF of one run cannot be estimated (record too short for the segment, ...).
    #[error("run `{controller}`: closed-loop FRF: {source}")]
    Spectral {
        controller: String,
        #[source]
        source: SpectralError,
    },
}

/// Root mean square of `x`.
pub fn rms(x: &[f64]) -> Result<f64, EvalError> {
    if x.is_empty() {
        return Err(EvalError::Empty("RMS of an empty signal".into()));
    }
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// How an actuator signal used its limit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Saturation {
    /// Largest |u| (V).
    pub max_abs: f64,
    /// Time spent at the limit, seconds.
    pub time_s: f64,
    /// The same as a fraction of the record.
    pub fraction: f64,
    /// Samples beyond the limit (a constrained controller must have none).
    pub violations: usize,
}

/// Saturation statistics of one actuator signal sampled at `fs_hz`, limit `u_max` (> 0).
pub fn saturation(u: &[f64], u_max: f64, fs_hz: f64) -> Result<Saturation, EvalError> {
    if !(u_max > 0.0 && fs_hz > 0.0) {
        return Err(EvalError::BadSetting(format!(
            "actuator limit ({u_max}) and sample rate ({fs_hz}) must be > 0"
        )));
    }
    if u.is_empty() {
        return Err(EvalError::Empty("saturation of an empty signal".into()));
    }
    let at = u
        .iter()
        .filter(|v| v.abs() >= (1.0 - SAT_TOL) * u_max)
        .count();
    Ok(Saturation {
        max_abs: u.iter().fold(0.0, |m, v| m.max(v.abs())),
        time_s: at as f64 / fs_hz,
        fraction: at as f64 / u.len() as f64,
        violations: u
            .iter()
            .filter(|v| v.abs() > (1.0 + SAT_TOL) * u_max)
            .count(),
    })
}

/// Mean, standard deviation and largest magnitude of a signal (e.g. the observer output error).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    pub mean: f64,
    pub std: f64,
    pub max_abs: f64,
}

/// [`Stats`] of `x` (population standard deviation).
pub fn stats(x: &[f64]) -> Result<Stats, EvalError> {
    if x.is_empty() {
        return Err(EvalError::Empty("statistics of an empty signal".into()));
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    Ok(Stats {
        mean,
        std: var.sqrt(),
        max_abs: x.iter().fold(0.0, |m, v| m.max(v.abs())),
    })
}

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

fn channel(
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
        .map(|(&f, &basin)| attenuation_at(open, closed, output, input, f, rel_window, basin))
        .collect()
}

/// [`attenuation_per_mode`] of one mode with its basin.
fn attenuation_at(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    f: f64,
    rel_window: f64,
    (lo, hi): (f64, f64),
) -> Result<ModeAttenuation, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let (fo, mo) = peak(
        open,
        "open loop",
        io,
        f,
        f * (1.0 - rel_window),
        f * (1.0 + rel_window),
    )?;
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
pub fn mode_excited(freq_hz: f64, excitation_hz: Option<[f64; 2]>, open_coherence: f64) -> bool {
    match excitation_hz {
        Some([f0, f1]) => (f0..=f1).contains(&freq_hz),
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
/// it was excited ([`mode_excited`] with `excitation_hz`) and, for the excited ones, its
/// [`attenuation_per_mode`] (the basin clipped to `excitation_hz` shrunk by
/// [`BAND_EDGE_GUARD`] at each end).
pub fn judge_modes(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    modes_hz: &[f64],
    rel_window: f64,
    excitation_hz: Option<[f64; 2]>,
) -> Result<Vec<ModeResult>, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let basins = mode_basins(modes_hz, rel_window);
    modes_hz
        .iter()
        .zip(&basins)
        .map(|(&f, &basin)| {
            let open_coherence =
                median_coherence(open, io, f * (1.0 - rel_window), f * (1.0 + rel_window));
            let excited = mode_excited(f, excitation_hz, open_coherence);
            // the basin within the excitation, away from its edges (beyond them the FRF is
            // noise; at them a chirp's spectrum ripples and a noise filter rolls off)
            let basin = match excitation_hz {
                Some([f0, f1]) => (
                    basin.0.max(f0 * (1.0 + BAND_EDGE_GUARD)),
                    basin.1.min(f1 / (1.0 + BAND_EDGE_GUARD)),
                ),
                None => basin,
            };
            let attenuation = if excited {
                Some(attenuation_at(
                    open, closed, output, input, f, rel_window, basin,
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

/// The band over which [`evaluate_runs`] compares closed and open loop: the excitation band
/// clipped to the FRF band `frf_band_hz`, or the FRF band when the excitation is unknown; an
/// error when the two do not overlap.
pub fn judged_band(
    frf_band_hz: (f64, f64),
    excitation_hz: Option<[f64; 2]>,
) -> Result<(f64, f64), EvalError> {
    let (lo, hi) = match excitation_hz {
        Some([f0, f1]) => (f0.max(frf_band_hz.0), f1.min(frf_band_hz.1)),
        None => frf_band_hz,
    };
    if lo < hi {
        Ok((lo, hi))
    } else {
        Err(EvalError::Empty(format!(
            "the excitation band {excitation_hz:?} Hz lies outside the FRF band {:?} Hz",
            frf_band_hz
        )))
    }
}

/// Broadband ratio `sqrt(sum |H_closed|^2 / sum |H_open|^2)` over the lines in `[fmin, fmax]`
/// (the RMS response ratio to a flat-spectrum disturbance in that band). Both FRFs must share
/// their frequency grid in the band.
pub fn band_rms_ratio(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    fmin: f64,
    fmax: f64,
) -> Result<f64, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let energy = |frf: &Frf, ij: (usize, usize)| {
        frf.freqs_hz()
            .iter()
            .zip(frf.h())
            .filter(|(f, _)| **f >= fmin && **f <= fmax)
            .map(|(_, h)| h[ij].norm_sqr())
            .sum::<f64>()
    };
    let (eo, ec) = (energy(open, io), energy(closed, ic));
    if eo <= 0.0 {
        return Err(EvalError::Empty(format!(
            "no open-loop response in {fmin}..{fmax} Hz"
        )));
    }
    Ok((ec / eo).sqrt())
}

/// The frequency bands within `band_hz` in which the closed loop amplifies the open loop by more
/// than `threshold_db` (e.g. the spillover of a PID above 400 Hz): `(f_start, f_end, worst_db)`.
pub fn amplification_bands(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    threshold_db: f64,
    band_hz: (f64, f64),
) -> Result<Vec<(f64, f64, f64)>, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    let mut current: Option<(f64, f64, f64)> = None;
    for ((f, ho), hc) in open
        .freqs_hz()
        .iter()
        .zip(open.h())
        .zip(closed.h())
        .filter(|((f, _), _)| **f >= band_hz.0 && **f <= band_hz.1)
    {
        let (mo, mc) = (ho[io].norm(), hc[ic].norm());
        let db = if mo > 0.0 && mc > 0.0 {
            20.0 * (mc / mo).log10()
        } else {
            f64::NEG_INFINITY
        };
        current = match (current, db > threshold_db) {
            (Some((s, _, w)), true) => Some((s, *f, w.max(db))),
            (None, true) => Some((*f, *f, db)),
            (Some(b), false) => {
                bands.push(b);
                None
            }
            (None, false) => None,
        };
    }
    bands.extend(current);
    Ok(bands)
}

/// The reference run's controller name in a [`RunSet`].
pub const OPEN_LOOP: &str = "open";

/// The channel holding the observer output error `y - C x_hat` (as `avc simulate` records it).
pub const OBSERVER_ERROR_CHANNEL: &str = "output_error";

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

/// Saturation statistics of one named actuator.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatorUse {
    pub actuator: String,
    #[serde(flatten)]
    pub saturation: Saturation,
}

/// A band where the closed loop amplifies: `[start_hz, end_hz]`, worst amplification in dB.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AmplificationBand {
    pub start_hz: f64,
    pub end_hz: f64,
    pub worst_db: f64,
}

/// Summary of the ordinary coherence disturbance -> output over the FRF band.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoherenceSummary {
    pub min: f64,
    pub median: f64,
    /// Fraction of the lines with coherence above 0.9.
    pub fraction_above_0_9: f64,
}

/// The comparison of a run with the open-loop run (absent for the open run itself).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VersusOpen {
    /// Time-domain output RMS divided by the open run's.
    pub rms_ratio: f64,
    /// [`band_rms_ratio`] over [`Results::judged_band_hz`].
    pub band_rms_ratio: f64,
    /// [`judge_modes`] at the manifest's modes.
    pub modes: Vec<ModeResult>,
    /// [`amplification_bands`] above [`AnalyzeSettings::amplification_db`] within
    /// [`Results::judged_band_hz`].
    pub amplification_bands: Vec<AmplificationBand>,
}

/// The evaluation of one controller's run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    pub controller: String,
    /// Time-domain RMS of the output.
    pub output_rms: f64,
    pub actuators: Vec<ActuatorUse>,
    /// Statistics of [`OBSERVER_ERROR_CHANNEL`] when the run has it.
    pub observer_error: Option<Stats>,
    pub coherence: CoherenceSummary,
    /// [`coherence_away`]: the coherence away from resonances and anti-resonances, per band.
    pub coherence_away: Vec<AwayCoherence>,
    /// `None` for the open run and when the set has no open run.
    pub versus_open: Option<VersusOpen>,
}

/// The evaluation of a whole run set, deterministic (no timings, manifest order).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Results {
    pub scenario: String,
    pub disturbance: String,
    pub output: String,
    pub u_max: f64,
    pub fs_hz: f64,
    /// Welch settings of the closed-loop FRFs.
    pub nperseg: usize,
    pub noverlap: usize,
    pub df_hz: f64,
    /// Averages of the shortest run.
    pub averages: usize,
    /// The FRF band (first and last line), Hz.
    pub band_hz: (f64, f64),
    /// The band the disturbance excites (the manifest's `excitation_hz`), Hz.
    pub excitation_hz: Option<[f64; 2]>,
    /// The band of the RMS ratio and the amplifying bands ([`judged_band`]), Hz.
    pub judged_band_hz: (f64, f64),
    pub runs: Vec<RunResult>,
}

fn coherence_summary(est: &FrfEstimate) -> Result<CoherenceSummary, EvalError> {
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

/// Evaluate every run of `set` (paper Section 4): output RMS, actuator saturation, observer error,
/// closed-loop FRF disturbance -> output with coherence and, against the `open` run when the set
/// has one, the RMS ratio, the attenuation per excited mode, the band RMS ratio and the amplifying
/// bands within the excitation band (module docs).
pub fn evaluate_runs(set: &RunSet, settings: &AnalyzeSettings) -> Result<Results, EvalError> {
    let m = &set.manifest;
    let (first, shortest) = match (
        set.runs.first(),
        set.runs.iter().map(|(_, r)| r.len()).min(),
    ) {
        (Some((_, r)), Some(n)) => (r, n),
        _ => return Err(EvalError::Empty("the run set has no runs".into())),
    };
    let fs = first.fs_hz();
    let config = welch_plan(shortest, settings)?;
    let nperseg = config.nperseg;
    let frfs: Vec<FrfEstimate> = closed_loop_frfs(set, &config)?
        .into_iter()
        .map(|(_, e)| e)
        .collect();
    let open = set
        .runs
        .iter()
        .zip(&frfs)
        .find(|((c, _), _)| c == OPEN_LOOP)
        .map(|((c, rec), est)| Ok::<_, EvalError>((rms(channel_of(rec, c, &m.output)?)?, &est.frf)))
        .transpose()?;
    let f = frfs[0].frf.freqs_hz();
    let band_hz = (f[0], f[f.len() - 1]);
    let judged_band_hz = judged_band(band_hz, m.excitation_hz)?;
    let runs = set
        .runs
        .iter()
        .zip(&frfs)
        .map(|((c, rec), est)| {
            let output_rms = rms(channel_of(rec, c, &m.output)?)?;
            let actuators = m
                .actuators
                .iter()
                .map(|a| {
                    Ok(ActuatorUse {
                        actuator: a.clone(),
                        saturation: saturation(channel_of(rec, c, a)?, m.u_max, fs)?,
                    })
                })
                .collect::<Result<Vec<_>, EvalError>>()?;
            let observer_error = rec
                .channel(OBSERVER_ERROR_CHANNEL)
                .ok()
                .map(stats)
                .transpose()?;
            let versus_open = match open {
                Some((open_rms, open_frf)) if c != OPEN_LOOP => Some(VersusOpen {
                    rms_ratio: output_rms / open_rms,
                    band_rms_ratio: band_rms_ratio(
                        open_frf,
                        &est.frf,
                        &m.output,
                        &m.disturbance,
                        judged_band_hz.0,
                        judged_band_hz.1,
                    )?,
                    modes: judge_modes(
                        open_frf,
                        &est.frf,
                        &m.output,
                        &m.disturbance,
                        &m.modes_hz,
                        settings.mode_window,
                        m.excitation_hz,
                    )?,
                    amplification_bands: amplification_bands(
                        open_frf,
                        &est.frf,
                        &m.output,
                        &m.disturbance,
                        settings.amplification_db,
                        judged_band_hz,
                    )?
                    .into_iter()
                    .map(|(start_hz, end_hz, worst_db)| AmplificationBand {
                        start_hz,
                        end_hz,
                        worst_db,
                    })
                    .collect(),
                }),
                _ => None,
            };
            Ok(RunResult {
                controller: c.clone(),
                output_rms,
                actuators,
                observer_error,
                coherence: coherence_summary(est)?,
                coherence_away: coherence_away(est),
                versus_open,
            })
        })
        .collect::<Result<Vec<_>, EvalError>>()?;
    Ok(Results {
        scenario: m.scenario.clone(),
        disturbance: m.disturbance.clone(),
        output: m.output.clone(),
        u_max: m.u_max,
        fs_hz: fs,
        nperseg,
        noverlap: frfs[0].noverlap,
        df_hz: frfs[0].df_hz,
        averages: frfs.iter().map(|e| e.averages).min().unwrap_or(0),
        band_hz,
        excitation_hz: m.excitation_hz,
        judged_band_hz,
        runs,
    })
}

/// The closed-loop FRF disturbance -> output of every run (paper Figs 12–13): Welch H1 with
/// `config` over the whole band, with the coherence, in manifest order. [`evaluate_runs`] uses
/// it with Hann, 2/3 overlap and its segment length; the paper's plan is
/// [`crate::experiments::scenario::paper_random_welch`].
pub fn closed_loop_frfs(
    set: &RunSet,
    config: &WelchConfig,
) -> Result<Vec<(String, FrfEstimate)>, EvalError> {
    let m = &set.manifest;
    run_frfs(
        set.runs.iter(),
        &[m.disturbance.as_str()],
        &[m.output.as_str()],
        config,
        Estimator::H1,
    )
}

/// The controller's own FRF from the measured output to each actuator voltage (paper Fig 14,
/// spillover): Welch H2 (`S_uu / S_uy` per actuator: unbiased by noise on the actuator side, which
/// the actuator input noise is) with `config`,
/// one per run except [`OPEN_LOOP`], in manifest order. Excitation = the output channel,
/// responses = the manifest's actuator channels (applied volts), so recorded lab runs work too.
pub fn controller_frfs(
    set: &RunSet,
    config: &WelchConfig,
) -> Result<Vec<(String, FrfEstimate)>, EvalError> {
    let m = &set.manifest;
    let actuators: Vec<&str> = m.actuators.iter().map(String::as_str).collect();
    run_frfs(
        set.runs.iter().filter(|(c, _)| c != OPEN_LOOP),
        &[m.output.as_str()],
        &actuators,
        config,
        Estimator::H2,
    )
}

/// The Welch FRF `excitation -> responses` of each run, named by its controller.
fn run_frfs<'a>(
    runs: impl Iterator<Item = &'a (String, TimeRecord)>,
    excitation: &[&str],
    responses: &[&str],
    config: &WelchConfig,
    estimator: Estimator,
) -> Result<Vec<(String, FrfEstimate)>, EvalError> {
    runs.map(|(c, rec)| {
        estimate_frf(rec, excitation, responses, config, estimator, None, None)
            .map(|e| (c.clone(), e))
            .map_err(|source| EvalError::Spectral {
                controller: c.clone(),
                source,
            })
    })
    .collect()
}

/// A channel the manifest names (present when the set came from [`crate::runs::read_runs`]).
fn channel_of<'a>(
    rec: &'a TimeRecord,
    controller: &str,
    name: &str,
) -> Result<&'a [f64], EvalError> {
    rec.channel(name).map_err(|_| EvalError::MissingRunChannel {
        controller: controller.into(),
        channel: name.into(),
    })
}

/// The bands of [`coherence_away`], Hz: the paper's random-test band above the shaker's
/// lowest useful line, then its parts (the plant's nominal band split at the first modes, the
/// modes the plant model leaves out).
pub const AWAY_BANDS_HZ: [(f64, f64); 5] = [
    (1.0, 800.0),
    (1.0, 100.0),
    (100.0, 250.0),
    (250.0, 500.0),
    (500.0, 800.0),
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
        .filter_map(|&(start_hz, end_hz)| {
            let band: Vec<usize> = (0..f.len())
                .filter(|&k| f[k] >= start_hz && f[k] <= end_hz && coh[k].is_finite())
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
                start_hz,
                end_hz,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_coherence_survives_json_as_null() {
        let m = ModeResult {
            freq_hz: 16.1,
            open_coherence: f64::NAN,
            excited: false,
            attenuation: None,
        };
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains("\"open_coherence\":null"), "{json}");
        let back: ModeResult = serde_json::from_str(&json).unwrap();
        assert!(back.open_coherence.is_nan() && back.attenuation.is_none());
    }
    use faer::Mat;
    use num_complex::Complex64;

    /// A one-channel FRF of a sum of resonances `sum_k g_k / (1 - (f/f_k)^2 + 2 j zeta (f/f_k))`.
    fn resonances(f: &[f64], modes: &[(f64, f64, f64)]) -> Frf {
        let h = f
            .iter()
            .map(|&x| {
                let v: Complex64 = modes
                    .iter()
                    .map(|&(fk, zk, gk)| {
                        gk / Complex64::new(1.0 - (x / fk).powi(2), 2.0 * zk * x / fk)
                    })
                    .sum();
                Mat::from_fn(1, 1, |_, _| v)
            })
            .collect();
        Frf::new(f.to_vec(), vec!["y".into()], vec!["d".into()], h, None).unwrap()
    }

    #[test]
    fn attenuation_of_added_damping() {
        let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
        let open = resonances(&f, &[(16.0, 0.01, 1.0), (77.0, 0.004, 0.2)]);
        // Ten times the damping of the first mode: its peak drops by ~20 dB; the second is unchanged.
        let closed = resonances(&f, &[(16.0, 0.1, 1.0), (77.0, 0.004, 0.2)]);
        let a = attenuation_per_mode(&open, &closed, "y", "d", &[16.0, 77.0], 0.05).unwrap();
        assert!((a[0].attenuation_db - 20.0).abs() < 0.5, "{:?}", a[0]);
        assert!(a[1].attenuation_db.abs() < 0.2, "{:?}", a[1]);
        assert!((a[0].open_peak_hz - 16.0).abs() < 0.2);
        let r = band_rms_ratio(&open, &closed, "y", "d", 0.0, 500.0).unwrap();
        assert!(r < 1.0 && r > 0.05, "{r}");
        // A closed loop that halves the response everywhere halves the band RMS.
        let half = Frf::new(
            f.clone(),
            vec!["y".into()],
            vec!["d".into()],
            open.h()
                .iter()
                .map(|h| Mat::from_fn(1, 1, |_, _| h[(0, 0)] * 0.5))
                .collect(),
            None,
        )
        .unwrap();
        assert!((band_rms_ratio(&open, &half, "y", "d", 10.0, 100.0).unwrap() - 0.5).abs() < 1e-14);
        assert_eq!(
            band_rms_ratio(&open, &open, "y", "d", 0.0, 500.0).unwrap(),
            1.0
        );
        let amp = amplification_bands(&closed, &open, "y", "d", 3.0, (0.0, 500.0)).unwrap();
        assert!(
            amplification_bands(&closed, &open, "y", "d", 3.0, (30.0, 500.0))
                .unwrap()
                .is_empty()
        );
        assert_eq!(amp.len(), 1);
        assert!(amp[0].0 < 16.0 && amp[0].1 > 16.0 && amp[0].2 > 19.0);
        assert!(matches!(
            attenuation_per_mode(&open, &closed, "y", "u", &[16.0], 0.05),
            Err(EvalError::MissingChannel { .. })
        ));
        assert!(matches!(
            attenuation_per_mode(&open, &closed, "y", "d", &[900.0], 0.01),
            Err(EvalError::NoLinesNearMode { .. })
        ));
    }

    #[test]
    fn away_lines_leave_out_resonances_and_notches() {
        let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
        // two modes with residues of one sign (collocated): an anti-resonance between them
        let frf = resonances(&f, &[(50.0, 0.005, 1.0), (120.0, 0.005, 1.0)]);
        let mag: Vec<f64> = frf.h().iter().map(|h| h[(0, 0)].norm()).collect();
        let away = away_lines(&f, &mag);
        let at = |hz: f64| away[f.iter().position(|x| (*x - hz).abs() < 1e-9).unwrap()];
        let notch = (1..f.len() - 1)
            .filter(|&k| f[k] > 55.0 && f[k] < 115.0 && mag[k] < mag[k - 1] && mag[k] < mag[k + 1])
            .map(|k| f[k])
            .next()
            .expect("an anti-resonance between the modes");
        assert!(
            !at(50.0) && !at(50.25) && !at(120.0),
            "resonances are excluded"
        );
        assert!(!at(notch), "the anti-resonance at {notch} Hz is excluded");
        assert!(at(30.0) && at(200.0) && at(400.0), "flat parts are kept");
        let n_away = away.iter().filter(|a| **a).count();
        assert!(
            n_away > f.len() * 3 / 4,
            "{n_away} of {} lines away",
            f.len()
        );
    }

    #[test]
    fn a_moved_closed_loop_peak_is_found_in_its_basin() {
        let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
        let modes = [16.0, 77.0, 210.0];
        let open = resonances(
            &f,
            &[(16.0, 0.01, 1.0), (77.0, 0.004, 0.2), (210.0, 0.01, 0.1)],
        );
        // feedback stiffens mode 2 to 93 Hz without damping it
        let closed = resonances(
            &f,
            &[(16.0, 0.1, 1.0), (93.0, 0.004, 0.2), (210.0, 0.01, 0.1)],
        );
        let m = attenuation_per_mode(&open, &closed, "y", "d", &modes, 0.05).unwrap();
        assert!((m[1].closed_peak_hz - 93.0).abs() < 0.5, "{:?}", m[1]);
        assert!(m[1].attenuation_db < 3.0, "{:?}", m[1]);
        assert!(m[0].attenuation_db > 15.0, "{:?}", m[0]);
        let b = mode_basins(&modes, 0.05);
        assert!((b[1].0 - (16.0f64 * 77.0).sqrt()).abs() < 1e-12);
        assert!((b[1].1 - (77.0f64 * 210.0).sqrt()).abs() < 1e-12);
        assert!(
            (b[0].0 * b[0].1 - 16.0 * 16.0).abs() < 1e-9,
            "log-symmetric outer basin"
        );
        let single = mode_basins(&[50.0], 0.1)[0];
        assert!((single.0 - 45.0).abs() < 1e-12 && (single.1 - 55.0).abs() < 1e-12);
    }

    #[test]
    fn a_mode_outside_the_excitation_gets_no_number() {
        let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
        // Coherence 0.95 below 40 Hz (excited), 0.05 above (noise only).
        let coh: Vec<Mat<f64>> = f
            .iter()
            .map(|&x| Mat::from_fn(1, 1, |_, _| if x < 40.0 { 0.95 } else { 0.05 }))
            .collect();
        let with_coh = |frf: Frf| {
            Frf::new(
                frf.freqs_hz().to_vec(),
                vec!["y".into()],
                vec!["d".into()],
                frf.h().to_vec(),
                Some(coh.clone()),
            )
            .unwrap()
        };
        let open = with_coh(resonances(&f, &[(16.0, 0.01, 1.0), (77.0, 0.004, 0.2)]));
        let closed = with_coh(resonances(&f, &[(16.0, 0.1, 1.0), (77.0, 0.04, 0.2)]));
        let modes = [16.0, 77.0];
        // The saturation chirp's band: only the 16 Hz mode is judged.
        let band = Some([6.0, 25.0]);
        let m = judge_modes(&open, &closed, "y", "d", &modes, 0.05, band).unwrap();
        assert!(
            m[0].excited && m[0].attenuation_db().unwrap() > 15.0,
            "{:?}",
            m[0]
        );
        assert!(!m[1].excited && m[1].attenuation.is_none(), "{:?}", m[1]);
        assert!((m[1].open_coherence - 0.05).abs() < 1e-15);
        // Without a band, the open-loop coherence decides, with the same outcome.
        let m = judge_modes(&open, &closed, "y", "d", &modes, 0.05, None).unwrap();
        assert!(m[0].attenuation.is_some() && m[1].attenuation.is_none());
        // A wide band judges both; a mode beyond the FRF outside the band is no error.
        let m = judge_modes(&open, &closed, "y", "d", &modes, 0.05, Some([0.0, 400.0])).unwrap();
        assert!(m.iter().all(|r| r.attenuation.is_some()));
        assert!(judge_modes(&open, &closed, "y", "d", &[900.0], 0.05, band).is_ok());
        // The band of the ratios: the excitation within the FRF band.
        assert_eq!(judged_band((0.125, 499.0), band).unwrap(), (6.0, 25.0));
        assert_eq!(judged_band((0.125, 499.0), None).unwrap(), (0.125, 499.0));
        assert_eq!(
            judged_band((0.125, 499.0), Some([0.0, 800.0])).unwrap(),
            (0.125, 499.0)
        );
        assert!(judged_band((0.125, 499.0), Some([600.0, 800.0])).is_err());
    }

    #[test]
    fn automatic_segment_length() {
        // 40000 samples: 8192 gives 1 + 31808 / 2731 = 12 averages, 16384 only 5.
        assert_eq!(auto_nperseg(40_000), Some(8192));
        let n = auto_nperseg(40_000).unwrap();
        let welch = avc_ident::spectral::Welch::new(
            1000.0,
            &WelchConfig {
                nperseg: n,
                overlap: Overlap::Fraction(2.0 / 3.0),
                window: Window::Hann,
                detrend: Detrend::Constant,
            },
        )
        .unwrap();
        assert_eq!(welch.nsegments(40_000).unwrap(), 12);
        assert_eq!(auto_nperseg(20), None);
    }

    #[test]
    fn saturation_and_statistics() {
        let u = [0.0, 100.0, 200.0, -200.0, 200.001, 50.0];
        let s = saturation(&u, 200.0, 2000.0).unwrap();
        assert_eq!(s.violations, 1);
        assert!((s.time_s - 3.0 / 2000.0).abs() < 1e-15 && (s.fraction - 0.5).abs() < 1e-15);
        assert!(saturation(&u, 0.0, 2000.0).is_err());
        let st = stats(&[1.0, -1.0, 1.0, -1.0]).unwrap();
        assert_eq!((st.mean, st.std, st.max_abs), (0.0, 1.0, 1.0));
        assert!((rms(&[3.0, -3.0]).unwrap() - 3.0).abs() < 1e-15);
        assert!(rms(&[]).is_err());
    }
}
