//! The figure of `avc predict`: the measured open loop against the predicted closed loop (and
//! the truth's, with `--rig`) for the first output/disturbance pair, and the return-difference
//! margin `sigma_min(I - L)` over the lines.

use super::{Prediction, TruthLoop};
use crate::figures::{xy_figure, Curve, Figure, FigureError, Scale, Style, XyPanel};
use avc_ident::frf::Frf;

fn db(frf: &Frf) -> Vec<f64> {
    frf.h()
        .iter()
        .map(|h| 20.0 * h[(0, 0)].norm().log10())
        .collect()
}

/// Magnitudes (dB) of `open` (the measured `G_d`), the prediction's `T` and the truth's closed
/// loop, and the margin panel; the modes as guide lines.
pub fn prediction_figure(
    prediction: &Prediction,
    open: &Frf,
    truth: Option<&TruthLoop>,
    modes_hz: &[f64],
) -> Result<Figure, FigureError> {
    let f = prediction.closed.freqs_hz();
    let (out, dist) = (&open.outputs()[0], &open.inputs()[0]);
    let open_db = db(open);
    let closed_db = db(&prediction.closed);
    let truth_db = truth.map(|t| db(&t.closed));
    let mut curves = vec![
        Curve {
            name: "measured open loop",
            style: Style::nth(0),
            x: f,
            y: &open_db,
        },
        Curve {
            name: "predicted closed loop",
            style: Style::nth(1),
            x: f,
            y: &closed_db,
        },
    ];
    if let (Some(t), Some(y)) = (truth, truth_db.as_ref()) {
        curves.push(Curve {
            name: "truth model closed loop",
            style: Style::nth(2),
            x: t.closed.freqs_hz(),
            y,
        });
    }
    let magnitude = format!("|{out}/{dist}| (dB)");
    let title_a = format!(
        "(a) disturbance -> output, {}",
        if prediction.stable {
            "stable by the measured loop"
        } else {
            "UNSTABLE by the measured loop"
        }
    );
    let title_b = format!(
        "(b) return difference: smallest {:.3} at {:.1} Hz",
        prediction.margin.sigma_min, prediction.margin.freq_hz
    );
    let panels = [
        XyPanel {
            title: Some(&title_a),
            xlabel: "Frequency (Hz)",
            xscale: Scale::Log,
            ylabel: &magnitude,
            yscale: Scale::Linear,
            curves,
            vlines: modes_hz.to_vec(),
        },
        XyPanel {
            title: Some(&title_b),
            xlabel: "Frequency (Hz)",
            xscale: Scale::Log,
            ylabel: "sigma_min(I - L) (-)",
            yscale: Scale::Log,
            curves: vec![Curve {
                name: "sigma_min(I - L), measured loop",
                style: Style::nth(1),
                x: f,
                y: &prediction.sigma_min,
            }],
            vlines: modes_hz.to_vec(),
        },
    ];
    xy_figure("Closed loop predicted from the measured FRFs", &panels)
}
