//! The front door of the identification: an [`Frf`] and what model is wanted -> the model, with
//! the algorithm chosen here, once, for `avc identify` and `avc paper` alike.
//!
//! The choice ([`Algorithm`]): a continuous model goes through the bilinear map and MAL96
//! Algorithm 2 ([`identify_continuous`]); a discrete model on the full grid `k / (2 M ts)`,
//! `k = 0..=M`, without weights, through the IDFT of Algorithm 1 ([`identify_equidistant`],
//! consistent under noise); any other discrete grid through Algorithm 2
//! ([`identify_discrete`]). The model is returned in real modal form with the FRF's channel
//! names ([`Identified::named_modal`]), with its relative FRF error on the data ([`fit_report`]).

use crate::frf::Frf;
use crate::lti::{LtiError, StateSpace};
use crate::subspace::fit::{fit_report, FitReport};
use crate::subspace::{
    identify_continuous, identify_discrete, identify_equidistant, is_full_nyquist_grid,
    ContinuousOptions, FrfData, Identified, Options, SubspaceError,
};

/// The model wanted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A continuous model; `alpha` the bilinear scaling in rad/s (`None`: omega_max / 3).
    Continuous { alpha: Option<f64> },
    /// A discrete model of sample time `ts` seconds.
    Discrete { ts: f64 },
}

/// The algorithm [`identify`] chose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    /// Bilinear map + MAL96 Algorithm 2 (continuous model).
    Bilinear,
    /// MAL96 Algorithm 1, IDFT on the full equidistant grid (discrete model).
    Equidistant,
    /// MAL96 Algorithm 2 on arbitrary frequencies (discrete model).
    ArbitraryFrequencies,
}

impl Algorithm {
    /// A one-line description, e.g. for the CLI.
    pub fn describe(self) -> &'static str {
        match self {
            Algorithm::Bilinear => "continuous via the bilinear map + arbitrary-frequency subspace",
            Algorithm::Equidistant => "discrete, equidistant grid (IDFT)",
            Algorithm::ArbitraryFrequencies => "discrete, arbitrary frequencies",
        }
    }
}

/// Why [`identify`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    #[error(transparent)]
    Subspace(#[from] SubspaceError),
    /// The identified model cannot be put in shape or evaluated on the FRF's grid.
    #[error("model: {0}")]
    Model(#[from] LtiError),
}

/// An identified model with what came with it.
#[derive(Clone, Debug)]
pub struct Identification {
    pub algorithm: Algorithm,
    /// The raw result: singular values, order, block rows, mirrored poles.
    pub id: Identified,
    /// Real modal form (as identified when there is none: `no_modal_form` says why).
    pub model: StateSpace,
    pub no_modal_form: Option<LtiError>,
    /// Relative FRF error of `model` on `frf`, per channel and overall.
    pub fit: FitReport,
}

/// Identify a model of `frf` (all its lines and channels: select them before) with `options`,
/// weighting the lines by `weights` when given (module documentation).
pub fn identify(
    frf: &Frf,
    target: Target,
    options: &Options,
    weights: Option<&[f64]>,
) -> Result<Identification, IdentifyError> {
    let data = FrfData {
        freqs_hz: frf.freqs_hz(),
        g: frf.h(),
        weights,
    };
    let (algorithm, id) = match target {
        Target::Continuous { alpha } => (
            Algorithm::Bilinear,
            identify_continuous(
                &data,
                &ContinuousOptions {
                    common: *options,
                    alpha,
                },
            )?,
        ),
        Target::Discrete { ts }
            if weights.is_none() && is_full_nyquist_grid(frf.freqs_hz(), ts) =>
        {
            (
                Algorithm::Equidistant,
                identify_equidistant(&data, ts, None, options)?,
            )
        }
        Target::Discrete { ts } => (
            Algorithm::ArbitraryFrequencies,
            identify_discrete(&data, ts, options)?,
        ),
    };
    let (model, no_modal_form) = id.named_modal(frf.inputs().to_vec(), frf.outputs().to_vec())?;
    let fit = fit_report(&model, frf.freqs_hz(), frf.h())?;
    Ok(Identification {
        algorithm,
        id,
        model,
        no_modal_form,
        fit,
    })
}

/// Per-line weights from the FRF's coherence: the mean coherence of the line's channels, NaN
/// as 0, clipped to [0, 1]; `None` when the FRF carries no coherence.
pub fn coherence_weights(frf: &Frf) -> Option<Vec<f64>> {
    Some(
        frf.coherence()?
            .iter()
            .map(|c| {
                let (mut sum, mut n) = (0.0, 0usize);
                for col in c.col_iter() {
                    for &v in col.iter() {
                        sum += if v.is_finite() {
                            v.clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        n += 1;
                    }
                }
                sum / n.max(1) as f64
            })
            .collect(),
    )
}

/// Why [`std_weights`] gives no weights.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StdWeightsError {
    /// The FRF carries no standard deviation.
    #[error("the FRF file has no .std columns (avc frf --estimator lpm or --std)")]
    NoStd,
    /// No line has a finite, positive standard deviation.
    #[error("every line has a zero or infinite std")]
    NoInformation,
}

/// Per-line weights from the FRF's standard deviation: `1 / rms(std)` over the line's channels,
/// scaled to a largest weight of 1 (a zero or `inf` std: weight 0).
pub fn std_weights(frf: &Frf) -> Result<Vec<f64>, StdWeightsError> {
    let sd = frf.std().ok_or(StdWeightsError::NoStd)?;
    let w: Vec<f64> = sd
        .iter()
        .map(|s| {
            let n = (s.nrows() * s.ncols()) as f64;
            let ms: f64 = s
                .col_iter()
                .flat_map(|c| c.iter().map(|v| v * v).collect::<Vec<_>>())
                .sum::<f64>()
                / n;
            if ms > 0.0 && ms.is_finite() {
                1.0 / ms.sqrt()
            } else {
                0.0
            }
        })
        .collect();
    let max = w.iter().copied().fold(0.0, f64::max);
    if max <= 0.0 {
        return Err(StdWeightsError::NoInformation);
    }
    Ok(w.into_iter().map(|v| v / max).collect())
}
