//! The figures of the user's own identification (`avc identify --plot DIR`, `avc report
//! FRF --model MODEL -o DIR`): the measured FRF against the model's, magnitude and phase, one
//! column per output/input pair (`fit_frf`); the coherence of every pair when the FRF has it
//! (`fit_coherence`); the singular values with the chosen order (`singular_values`, when
//! given). The model's response is evaluated on the measured lines for the channels the FRF
//! and the model share by name. The magnitude axis carries the FRF's unit when every pair has
//! the same known one (`|H| (dB re 1 m/s / V)`), else the pairs' titles carry theirs
//! (`ldv / shaker (m/s / N)`) and the axis is `Magnitude (dB)`.

use super::save::{save_figures, ReportError};
use crate::figures::{
    coherence_figure, frf_figure, singular_value_figure, Curve, Dash, FigureError, FrfCurve,
    FrfPanel, Scale, Style,
};
use avc_ident::frf::Frf;
use avc_ident::lti::StateSpace;
use num_complex::Complex64;
use std::path::{Path, PathBuf};

/// What the fit figures show besides the FRF.
pub struct FitInputs<'a> {
    /// The identified (or given) model.
    pub model: Option<&'a StateSpace>,
    /// The singular values of the identification and the chosen order.
    pub singular_values: Option<(&'a [f64], usize)>,
    /// The source named in the titles (e.g. the FRF file).
    pub source: &'a str,
}

/// Write the fit figures of `frf` into `out` (PNG + SVG each); the files written.
pub fn write_fit_figures(
    frf: &Frf,
    what: &FitInputs,
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let (p, m) = (frf.noutputs(), frf.ninputs());
    let model_response = match what.model {
        Some(sys) => Some(
            sys.freqresp(frf.freqs_hz())
                .map_err(|e| ReportError::Figure {
                    stem: "fit_frf",
                    source: FigureError::BadParameter(format!("model response: {e}")),
                })?,
        ),
        None => None,
    };
    let index = |names: &[String], n: &str| names.iter().position(|x| x == n);
    let pair_units: Vec<Option<String>> = (0..p * m).map(|k| frf.pair_unit(k / m, k % m)).collect();
    let common = pair_units
        .iter()
        .all(|u| u.is_some() && *u == pair_units[0])
        .then(|| pair_units[0].clone())
        .flatten();
    let magnitude_label = match &common {
        Some(u) => format!("|H| (dB re 1 {u})"),
        None => "Magnitude (dB)".to_string(),
    };
    let mut titles = Vec::new();
    let mut measured = Vec::new();
    let mut modelled = Vec::new();
    for i in 0..p {
        for j in 0..m {
            let (y, u) = (&frf.outputs()[i], &frf.inputs()[j]);
            titles.push(match (&common, &pair_units[i * m + j]) {
                (None, Some(unit)) => format!("{y} / {u} ({unit})"),
                _ => format!("{y} / {u}"),
            });
            measured.push(
                frf.h()
                    .iter()
                    .map(|h| h[(i, j)])
                    .collect::<Vec<Complex64>>(),
            );
            let pair = what
                .model
                .zip(model_response.as_ref())
                .and_then(|(sys, resp)| {
                    let (mi, mj) = (index(sys.outputs(), y)?, index(sys.inputs(), u)?);
                    Some(resp.iter().map(|h| h[(mi, mj)]).collect::<Vec<Complex64>>())
                });
            modelled.push(pair);
        }
    }
    let freqs = frf.freqs_hz();
    let panels: Vec<FrfPanel> = (0..p * m)
        .map(|k| {
            let mut curves = vec![FrfCurve {
                name: "measured",
                style: Style {
                    dash: Dash::Solid,
                    ..Style::nth(7)
                },
                freq_hz: freqs,
                response: &measured[k],
            }];
            if let Some(model) = &modelled[k] {
                curves.push(FrfCurve {
                    name: "model",
                    style: Style::nth(1),
                    freq_hz: freqs,
                    response: model,
                });
            }
            FrfPanel {
                title: &titles[k],
                curves,
            }
        })
        .collect();
    let title = |what_: &str| format!("{what_}: {}", what.source);
    let mut figs = vec![(
        "fit_frf",
        frf_figure(&title("measured vs model FRF"), &magnitude_label, &panels),
    )];
    if let Some(coh) = frf.coherence() {
        let lines: Vec<Vec<f64>> = (0..p * m)
            .map(|k| coh.iter().map(|c| c[(k / m, k % m)]).collect())
            .collect();
        let curves: Vec<Curve> = (0..p * m)
            .map(|k| Curve {
                name: &titles[k],
                style: Style::nth(k),
                x: freqs,
                y: &lines[k],
            })
            .collect();
        figs.push((
            "fit_coherence",
            coherence_figure(&title("coherence"), &curves, Scale::Log),
        ));
    }
    if let Some((sv, order)) = what.singular_values {
        figs.push((
            "singular_values",
            singular_value_figure(&title("singular values"), sv, order),
        ));
    }
    save_figures(figs, out)
}
