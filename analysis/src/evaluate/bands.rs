//! Band comparisons of closed vs open loop: the band judged, the band RMS ratio and the
//! amplifying bands.

use super::error::EvalError;
use super::modes::channel;
use avc_ident::frf::Frf;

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
