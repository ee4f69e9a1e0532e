//! The metrics of a predicted (or truth) closed loop against its open loop, per
//! output/disturbance pair: the [`crate::evaluate`] functions on the two FRFs, plus where each
//! amplification band peaks.

use super::{PredictError, PredictSettings};
use crate::evaluate::{amplification_bands, attenuation_per_mode, band_rms_ratio, ModeAttenuation};
use avc_ident::band::Band;
use avc_ident::frf::Frf;
use serde::Serialize;

/// A band where `|T| / |G_d|` exceeds the threshold, with its worst line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PredictedBand {
    pub start_hz: f64,
    pub end_hz: f64,
    pub worst_db: f64,
    pub worst_hz: f64,
}

/// The largest `20 log10(|T| / |G_d|)` over the band and its line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Worst {
    pub db: f64,
    pub freq_hz: f64,
}

/// The metrics of one output/disturbance pair.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairMetrics {
    pub output: String,
    pub disturbance: String,
    /// Attenuation per mode ([`attenuation_per_mode`]; positive = reduced).
    pub modes: Vec<ModeAttenuation>,
    /// Bands over [`PredictSettings::amplification_db`] within the judged band.
    pub amplification_bands: Vec<PredictedBand>,
    /// The largest amplification over the judged band (negative: attenuation everywhere).
    pub worst: Worst,
    /// `sqrt(sum |T|^2 / sum |G_d|^2)` over the judged band ([`band_rms_ratio`]).
    pub band_rms_ratio: f64,
    /// The judged band: [`PredictSettings::band_hz`] clipped to the lines.
    pub band_hz: Band,
}

/// `20 log10(|closed| / |open|)` of pair `(i, j)` at each line (NaN where open is 0).
fn ratio_db(open: &Frf, closed: &Frf, i: usize, j: usize) -> Vec<f64> {
    open.h()
        .iter()
        .zip(closed.h())
        .map(|(o, c)| 20.0 * (c[(i, j)].norm() / o[(i, j)].norm()).log10())
        .collect()
}

/// The metrics of every pair of `closed` against `open` (same channels and lines).
pub(super) fn pair_metrics(
    open: &Frf,
    closed: &Frf,
    settings: &PredictSettings,
) -> Result<Vec<PairMetrics>, PredictError> {
    let freqs = open.freqs_hz();
    let (first, last) = (freqs[0], freqs[freqs.len() - 1]);
    let band = Band::new(first, last)
        .ok()
        .and_then(|lines| settings.band_hz.intersection(lines))
        .ok_or_else(|| PredictError::BadSetting {
            field: "band_hz",
            problem: format!(
                "{} holds no line (the lines span {first}..{last} Hz)",
                settings.band_hz
            ),
        })?;
    let mut out = Vec::new();
    for (i, output) in open.outputs().iter().enumerate() {
        for (j, dist) in open.inputs().iter().enumerate() {
            let modes = attenuation_per_mode(
                open,
                closed,
                output,
                dist,
                &settings.modes_hz,
                settings.mode_window,
            )?;
            let db = ratio_db(open, closed, i, j);
            let worst_in = |band: Band| {
                let std::ops::Range { start: a, end: b } = band.lines(freqs);
                freqs[a..b]
                    .iter()
                    .zip(&db[a..b])
                    .filter(|(_, d)| d.is_finite())
                    .fold(
                        Worst {
                            db: f64::NEG_INFINITY,
                            freq_hz: f64::NAN,
                        },
                        |w, (&f, &d)| {
                            if d > w.db {
                                Worst { db: d, freq_hz: f }
                            } else {
                                w
                            }
                        },
                    )
            };
            let amplification_bands =
                amplification_bands(open, closed, output, dist, settings.amplification_db, band)?
                    .into_iter()
                    .map(|(b, worst_db)| PredictedBand {
                        start_hz: b.lo_hz(),
                        end_hz: b.hi_hz(),
                        worst_db,
                        worst_hz: worst_in(b).freq_hz,
                    })
                    .collect();
            let band_rms_ratio = band_rms_ratio(open, closed, output, dist, band)?;
            out.push(PairMetrics {
                output: output.clone(),
                disturbance: dist.clone(),
                modes,
                amplification_bands,
                worst: worst_in(band),
                band_rms_ratio,
                band_hz: band,
            });
        }
    }
    Ok(out)
}
