//! The numbers that decide a controller comparison (paper Section 4): attenuation per mode from
//! closed- vs open-loop FRFs, broadband RMS ratios, time in saturation, constraint violations and
//! observer error statistics.
//!
//! Conventions: an *attenuation* is reported in dB as `20 log10(open / closed)`, so a positive
//! number is a reduction and a negative one an amplification. RMS is the root mean square of the
//! samples (no mean removal). A sample is *in saturation* when `|u| >= (1 - SAT_TOL) u_max`, and a
//! *violation* when `|u| > (1 + SAT_TOL) u_max`.

use avc_ident::frf::Frf;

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
}

/// Root mean square of `x`.
pub fn rms(x: &[f64]) -> Result<f64, EvalError> {
    if x.is_empty() {
        return Err(EvalError::Empty("RMS of an empty signal".into()));
    }
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// How an actuator signal used its limit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ModeAttenuation {
    /// The mode's nominal frequency (Hz).
    pub freq_hz: f64,
    /// Frequency and magnitude of the open-loop peak in the window.
    pub open_peak_hz: f64,
    pub open_peak: f64,
    /// Frequency and magnitude of the closed-loop peak in the window (it may have moved).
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

/// Largest |H_ij| over the lines in `[lo, hi]`: (frequency, magnitude).
fn peak(
    frf: &Frf,
    which: &'static str,
    ij: (usize, usize),
    freq_hz: f64,
    lo: f64,
    hi: f64,
) -> Result<(f64, f64), EvalError> {
    frf.freqs_hz()
        .iter()
        .zip(frf.h())
        .filter(|(f, _)| **f >= lo && **f <= hi)
        .map(|(f, h)| (*f, h[ij].norm()))
        .fold(None, |best: Option<(f64, f64)>, (f, m)| match best {
            Some((_, bm)) if bm >= m => best,
            _ => Some((f, m)),
        })
        .ok_or(EvalError::NoLinesNearMode {
            which,
            freq_hz,
            lo,
            hi,
        })
}

/// Attenuation of each mode: the peak of `|H_output/input|` within `freq * (1 +- rel_window)`
/// in the open- and the closed-loop FRF (each searched separately: feedback moves peaks).
pub fn attenuation_per_mode(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    modes_hz: &[f64],
    rel_window: f64,
) -> Result<Vec<ModeAttenuation>, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    modes_hz
        .iter()
        .map(|&f| {
            let (lo, hi) = (f * (1.0 - rel_window), f * (1.0 + rel_window));
            let (fo, mo) = peak(open, "open loop", io, f, lo, hi)?;
            let (fc, mc) = peak(closed, "closed loop", ic, f, lo, hi)?;
            Ok(ModeAttenuation {
                freq_hz: f,
                open_peak_hz: fo,
                open_peak: mo,
                closed_peak_hz: fc,
                closed_peak: mc,
                attenuation_db: 20.0 * (mo / mc).log10(),
            })
        })
        .collect()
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

/// The frequency bands in which the closed loop amplifies the open loop by more than
/// `threshold_db` (e.g. the spillover of a PID above 400 Hz): `(f_start, f_end, worst_db)`.
pub fn amplification_bands(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    threshold_db: f64,
) -> Result<Vec<(f64, f64, f64)>, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    let mut current: Option<(f64, f64, f64)> = None;
    for ((f, ho), hc) in open.freqs_hz().iter().zip(open.h()).zip(closed.h()) {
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

#[cfg(test)]
mod tests {
    use super::*;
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
        let amp = amplification_bands(&closed, &open, "y", "d", 3.0).unwrap();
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
