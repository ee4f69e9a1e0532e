//! Band comparisons of closed vs open loop: the band judged, the band RMS ratio and the
//! amplifying bands.

use super::error::EvalError;
use super::modes::channel;
use avc_ident::band::Band;
use avc_ident::frf::Frf;

/// The band over which [`evaluate_runs`] compares closed and open loop: the excitation band
/// clipped to the FRF band `frf_band`, or the FRF band when the excitation is unknown; an error
/// when the two share no band of positive width.
pub fn judged_band(frf_band: Band, excitation: Option<Band>) -> Result<Band, EvalError> {
    let judged = match excitation {
        Some(e) => e.intersection(frf_band),
        None => Some(frf_band),
    };
    judged.filter(|b| b.width() > 0.0).ok_or_else(|| {
        EvalError::Empty(format!(
            "the excitation band {} lies outside the FRF band {frf_band}",
            excitation.map_or_else(|| "-".to_string(), |e| e.to_string())
        ))
    })
}

/// Broadband ratio `sqrt(sum |H_closed|^2 / sum |H_open|^2)` over the lines in `band`
/// (the RMS response ratio to a flat-spectrum disturbance in that band). Both FRFs must share
/// their frequency grid in the band.
pub fn band_rms_ratio(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    band: Band,
) -> Result<f64, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let energy = |frf: &Frf, ij: (usize, usize)| {
        frf.freqs_hz()
            .iter()
            .zip(frf.h())
            .filter(|(f, _)| band.contains(**f))
            .map(|(_, h)| h[ij].norm_sqr())
            .sum::<f64>()
    };
    let (eo, ec) = (energy(open, io), energy(closed, ic));
    if eo <= 0.0 {
        return Err(EvalError::Empty(format!("no open-loop response in {band}")));
    }
    Ok((ec / eo).sqrt())
}

/// The frequency bands within `band` in which the closed loop amplifies the open loop by more
/// than `threshold_db` (e.g. the spillover of a PID above 400 Hz): each from its first to its
/// last amplifying line, with the worst amplification in dB. The DC line is left out: a Welch
/// estimate removes every segment's mean, so its ratio there is noise (a 380 x 3.5 mm beam's
/// random test read +5.6 dB "at 0-0.06 Hz").
pub fn amplification_bands(
    open: &Frf,
    closed: &Frf,
    output: &str,
    input: &str,
    threshold_db: f64,
    band: Band,
) -> Result<Vec<(Band, f64)>, EvalError> {
    let io = channel(open, "open loop", output, input)?;
    let ic = channel(closed, "closed loop", output, input)?;
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    let mut current: Option<(f64, f64, f64)> = None;
    for ((f, ho), hc) in open
        .freqs_hz()
        .iter()
        .zip(open.h())
        .zip(closed.h())
        .filter(|((f, _), _)| **f > 0.0 && band.contains(**f))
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
    // the lines lie inside `band`, increasing: every run is a valid band
    Ok(bands
        .into_iter()
        .filter_map(|(s, e, w)| Band::new(s, e).ok().map(|b| (b, w)))
        .collect())
}
