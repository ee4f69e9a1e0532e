//! Impact (hammer) testing: one record per hit cut from a continuous time record, the force and
//! exponential windows, rejection of overloaded and double hits, and the H1/H2 FRF of the rest.
//!
//! **Hits.** With the force `f`, its median `b` and the robust noise level `sigma = 1.4826
//! MAD(f)` (median absolute deviation: the hits are too short to move it), a hit starts at the
//! first sample with `|f - b| >= trigger`, `trigger = max(trigger_fraction * peak, 5 sigma)`
//! (`peak = max |f - b|`; or a level given in force units). Its record is the `record_samples` samples from `pretrigger` samples
//! before that; the search for the next hit resumes after the record's end. A force whose peak is
//! below `10 sigma` never rises above the noise: a named error.
//!
//! **Rejection** (with the reason kept for the report):
//! - *overload*: a channel (force or response) holds at least `overload_samples` samples equal to
//!   its largest magnitude in the record — a clipped ADC (the rule of pyFRF's `is_data_ok`);
//! - *double hit*: after the pulse has fallen below `trigger / 2`, the force rises above `trigger`
//!   again inside the record;
//! - *incomplete*: the record would start before the first sample or end after the last.
//!
//! **Windows** (as pyFRF's `force:` and `exponential` windows, with the exponential given by its
//! time constant): the force window keeps the first `floor(force_window * N)` samples of the
//! force record and zeroes the rest (the noise after the pulse); the exponential window
//! `w[n] = exp(-n / (fs tau))` multiplies force and responses alike. Windowing both makes the
//! windowed FRF exactly `H(s + 1/tau)`: every pole and zero moves left by the decay rate `1/tau`,
//! which adds the damping ratio `1 / (2 pi f tau)` at frequency `f`; `avc identify --exp-decay
//! 1/tau` moves the model back ([`crate::lti::StateSpace::shifted`]).
//!
//! **FRF.** The windowed records are averaged as Welch segments of `N` samples without overlap,
//! window or detrend ([`crate::spectral`] conventions): H1, H2, ordinary coherence and the H1
//! standard deviation over the accepted hits.

use crate::band::Band;
use crate::record::{RecordError, TimeRecord};
use crate::spectral::{
    estimate_frf, Detrend, Estimator, FrfEstimate, Overlap, SpectralError, WelchConfig,
};
use crate::window::Window;

/// Why an impact FRF cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImpactError {
    #[error("the time record has {len} samples, shorter than one hit record of {record_samples}")]
    RecordShorterThanHit { len: usize, record_samples: usize },
    #[error("setting `{name}`: {problem}")]
    BadSetting { name: &'static str, problem: String },
    #[error("force channel `{channel}` never rises above the noise (peak {peak:.4e}, noise rms {noise:.4e}; a hit needs 10 x the noise)")]
    ForceBelowNoise {
        channel: String,
        peak: f64,
        noise: f64,
    },
    #[error(
        "no hit found: force channel `{channel}` never reaches the trigger level {trigger:.4e}"
    )]
    NoHit { channel: String, trigger: f64 },
    #[error("none of the {hits} hit(s) is usable ({reasons})")]
    NoUsableHit { hits: usize, reasons: String },
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Spectral(#[from] SpectralError),
}

/// Impact-test settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactConfig {
    /// Samples per hit record N.
    pub record_samples: usize,
    /// Samples kept before the trigger.
    pub pretrigger: usize,
    /// Force window: the fraction of the record kept (None: no force window).
    pub force_window: Option<f64>,
    /// Exponential window time constant in seconds (None: no exponential window).
    pub exp_tau_s: Option<f64>,
    /// Trigger level as a fraction of the record's peak force.
    pub trigger_fraction: f64,
    /// Trigger level in force units (above the median), instead of the fraction.
    pub trigger_level: Option<f64>,
    /// Samples at the maximum that mark an overload.
    pub overload_samples: usize,
}

impl ImpactConfig {
    /// Defaults for `record_samples`: no pretrigger, no windows, trigger at 5 % of the peak,
    /// overload at 3 samples.
    pub fn new(record_samples: usize) -> Self {
        Self {
            record_samples,
            pretrigger: 0,
            force_window: None,
            exp_tau_s: None,
            trigger_fraction: 0.05,
            trigger_level: None,
            overload_samples: 3,
        }
    }
}

/// Why a hit was not used.
#[derive(Debug, Clone, PartialEq)]
pub enum Rejection {
    /// The channel holds `samples` samples at its largest magnitude.
    Overload { channel: String, samples: usize },
    /// The force rose above the trigger again at this time (s, from the record start).
    DoubleHit { at_s: f64 },
    /// The record would run outside the time record.
    Incomplete,
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::Overload { channel, samples } => {
                write!(
                    f,
                    "overload: `{channel}` clipped ({samples} samples at its maximum)"
                )
            }
            Rejection::DoubleHit { at_s } => write!(f, "double hit {:.4} s after the first", at_s),
            Rejection::Incomplete => write!(f, "incomplete record (runs past the time record)"),
        }
    }
}

/// One detected hit.
#[derive(Debug, Clone, PartialEq)]
pub struct Hit {
    /// Time of the trigger sample in s (from the time record's first sample).
    pub time_s: f64,
    /// Largest `|f - b|` in the record.
    pub peak: f64,
    /// `None` when used.
    pub rejected: Option<Rejection>,
}

/// The FRF of the accepted hits and what happened to every hit.
#[derive(Debug, Clone)]
pub struct ImpactEstimate {
    pub estimate: FrfEstimate,
    pub hits: Vec<Hit>,
    /// The trigger level used.
    pub trigger: f64,
    /// The decay rate `1 / tau` the exponential window added (1/s), if any.
    pub exp_decay_per_s: Option<f64>,
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Samples of `x` equal to its largest magnitude.
fn at_maximum(x: &[f64]) -> usize {
    let max = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    x.iter().filter(|v| v.abs() == max).count()
}

/// Estimate the impact FRF from `force` to `responses` of `rec` on the lines inside `band`; see
/// the module documentation.
pub fn impact_frf(
    rec: &TimeRecord,
    force: &str,
    responses: &[&str],
    config: &ImpactConfig,
    estimator: Estimator,
    band: Band,
) -> Result<ImpactEstimate, ImpactError> {
    let n = config.record_samples;
    let bad = |name, problem: String| ImpactError::BadSetting { name, problem };
    if n < 2 {
        return Err(bad(
            "record_samples",
            format!("must be at least 2, found {n}"),
        ));
    }
    if config.pretrigger >= n {
        return Err(bad(
            "pretrigger",
            format!(
                "{} must be smaller than the record ({n})",
                config.pretrigger
            ),
        ));
    }
    if let Some(fw) = config.force_window {
        if !(fw > 0.0 && fw <= 1.0) {
            return Err(bad(
                "force_window",
                format!("fraction must lie in (0, 1], found {fw}"),
            ));
        }
    }
    if let Some(tau) = config.exp_tau_s {
        if !(tau.is_finite() && tau > 0.0) {
            return Err(bad(
                "exp_window",
                format!("time constant must be > 0 s, found {tau}"),
            ));
        }
    }
    if !(config.trigger_fraction > 0.0 && config.trigger_fraction < 1.0) {
        return Err(bad(
            "trigger",
            format!(
                "fraction must lie in (0, 1), found {}",
                config.trigger_fraction
            ),
        ));
    }
    let len = rec.len();
    if len < n {
        return Err(ImpactError::RecordShorterThanHit {
            len,
            record_samples: n,
        });
    }
    let f = rec.channel(force)?;
    let ys = responses
        .iter()
        .map(|r| rec.channel(r))
        .collect::<Result<Vec<_>, _>>()?;
    let b = median(f);
    let e: Vec<f64> = f.iter().map(|v| (v - b).abs()).collect();
    let sigma = 1.4826 * median(&e);
    let peak = e.iter().copied().fold(0.0, f64::max);
    if peak <= 10.0 * sigma || peak == 0.0 {
        return Err(ImpactError::ForceBelowNoise {
            channel: force.to_string(),
            peak,
            noise: sigma,
        });
    }
    let trigger = match config.trigger_level {
        Some(level) if level.is_finite() && level > 0.0 => level,
        Some(level) => {
            return Err(bad(
                "trigger_level",
                format!("must be finite and > 0, found {level}"),
            ))
        }
        None => (config.trigger_fraction * peak).max(5.0 * sigma),
    };
    let fs = rec.fs_hz();
    let mut hits = Vec::new();
    let mut accepted: Vec<usize> = Vec::new();
    let mut t = 0;
    while t < len {
        if e[t] < trigger {
            t += 1;
            continue;
        }
        let time_s = t as f64 / fs;
        let Some(start) = t.checked_sub(config.pretrigger).filter(|s| s + n <= len) else {
            hits.push(Hit {
                time_s,
                peak: e[t..len.min(t + n)].iter().copied().fold(0.0, f64::max),
                rejected: Some(Rejection::Incomplete),
            });
            t += n;
            continue;
        };
        let seg = start..start + n;
        let rec_peak = e[seg.clone()].iter().copied().fold(0.0, f64::max);
        let mut rejected = None;
        let channels =
            std::iter::once((force, f)).chain(responses.iter().copied().zip(ys.iter().copied()));
        for (name, x) in channels {
            let k = at_maximum(&x[seg.clone()]);
            if k >= config.overload_samples {
                rejected = Some(Rejection::Overload {
                    channel: name.to_string(),
                    samples: k,
                });
                break;
            }
        }
        if rejected.is_none() {
            let end = start + n;
            if let Some(fall) = (t..end).find(|&i| e[i] < 0.5 * trigger) {
                if let Some(again) = (fall..end).find(|&i| e[i] >= trigger) {
                    rejected = Some(Rejection::DoubleHit {
                        at_s: (again - t) as f64 / fs,
                    });
                }
            }
        }
        if rejected.is_none() {
            accepted.push(start);
        }
        hits.push(Hit {
            time_s,
            peak: rec_peak,
            rejected,
        });
        t = start + n;
    }
    if hits.is_empty() {
        return Err(ImpactError::NoHit {
            channel: force.to_string(),
            trigger,
        });
    }
    if accepted.is_empty() {
        let reasons = hits
            .iter()
            .filter_map(|h| {
                h.rejected
                    .as_ref()
                    .map(|r| format!("{:.3} s: {r}", h.time_s))
            })
            .collect::<Vec<_>>()
            .join("; ");
        return Err(ImpactError::NoUsableHit {
            hits: hits.len(),
            reasons,
        });
    }
    // Windows.
    let keep = config
        .force_window
        .map_or(n, |fw| ((fw * n as f64).floor() as usize).min(n));
    let exp: Vec<f64> = (0..n)
        .map(|i| {
            config
                .exp_tau_s
                .map_or(1.0, |tau| (-(i as f64) / (fs * tau)).exp())
        })
        .collect();
    let window = |x: &[f64], is_force: bool| -> Vec<f64> {
        accepted
            .iter()
            .flat_map(|&s| {
                x[s..s + n]
                    .iter()
                    .zip(&exp)
                    .enumerate()
                    .map(move |(i, (v, w))| if is_force && i >= keep { 0.0 } else { v * w })
            })
            .collect()
    };
    let mut names = vec![force.to_string()];
    let mut data = vec![window(f, true)];
    for (r, y) in responses.iter().zip(&ys) {
        names.push(r.to_string());
        data.push(window(y, false));
    }
    let windowed = TimeRecord::new(fs, 0.0, names, data)?;
    let welch = WelchConfig {
        nperseg: n,
        overlap: Overlap::Samples(0),
        window: Window::Rectangular,
        detrend: Detrend::None,
    };
    let estimate = estimate_frf(&windowed, &[force], responses, &welch, estimator, band)?;
    Ok(ImpactEstimate {
        estimate,
        hits,
        trigger,
        exp_decay_per_s: config.exp_tau_s.map(|tau| 1.0 / tau),
    })
}
