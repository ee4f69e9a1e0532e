//! The figures of the identification and design stages: the paper's Figs. 3–5, the singular
//! values behind the order choice and the MPC-vs-LQR pole map.

use super::stages::{Designed, IdentifiedModel};
use crate::figures::{
    coherence_figure, frf_figure, pole_map_figure, singular_value_figure, Curve, Dash, Figure,
    FigureError, FrfCurve, FrfPanel, PoleSet, Scale, Style,
};
use crate::rig::truth::SHAKER;
use num_complex::Complex64;

/// Magnitude axis label of the `ldv` FRFs: the piezo inputs in volts at the actuator (the
/// amplifier's output, the unit of every voltage of the report), the shaker in newtons.
const LDV_DB: &str = "Magnitude (dB re 1 m/s per V at the actuator, or per N)";

/// Measured data: a wide light grey line under the model.
const MEASURED: Style = Style {
    rgb: (150, 150, 150),
    dash: Dash::Solid,
    width: 4,
};

/// A model drawn over measured data.
const MODEL: Style = Style {
    rgb: (213, 94, 0),
    dash: Dash::Long,
    width: 2,
};

/// One response per input along the frequency grid.
type Columns = Vec<Vec<Complex64>>;

/// The measured and the identified response of every input of `m` on the measured grid, the
/// actuator inputs (all but the shaker) per volt at the actuator: the identification's DAQ volts
/// divided by `amplifier_gain`.
fn measured_and_model(
    m: &IdentifiedModel,
    amplifier_gain: f64,
) -> Result<(Columns, Columns), FigureError> {
    let f = m.frf.freqs_hz();
    let model = m
        .model
        .freqresp(f)
        .map_err(|e| FigureError::BadParameter(format!("{}: {e}", m.spec.which)))?;
    let scale = |j: usize| {
        if m.frf.inputs()[j] == SHAKER {
            1.0
        } else {
            1.0 / amplifier_gain
        }
    };
    let column =
        |h: &[faer::Mat<Complex64>], j: usize| h.iter().map(|h| h[(0, j)] * scale(j)).collect();
    let measured = (0..m.frf.ninputs()).map(|j| column(m.frf.h(), j)).collect();
    let fitted = (0..m.frf.ninputs()).map(|j| column(&model, j)).collect();
    Ok((measured, fitted))
}

/// Measured vs identified FRF, one column per input (Fig. 3 for the plant, Fig. 4 for the
/// disturbance path), actuator inputs per volt at the actuator ([`measured_and_model`]).
pub fn model_frf_figure(
    title: &str,
    m: &IdentifiedModel,
    amplifier_gain: f64,
) -> Result<Figure, FigureError> {
    let (measured, fitted) = measured_and_model(m, amplifier_gain)?;
    let f = m.frf.freqs_hz();
    let titles: Vec<String> = m
        .frf
        .inputs()
        .iter()
        .map(|u| format!("{} / {u}", m.frf.outputs()[0]))
        .collect();
    let model_name = format!("identified, {} states", m.id.order);
    let panels: Vec<FrfPanel> = titles
        .iter()
        .enumerate()
        .map(|(j, t)| FrfPanel {
            title: t,
            curves: vec![
                FrfCurve {
                    name: "measured (H1)",
                    style: MEASURED,
                    freq_hz: f,
                    response: &measured[j],
                },
                FrfCurve {
                    name: &model_name,
                    style: MODEL,
                    freq_hz: f,
                    response: &fitted[j],
                },
            ],
        })
        .collect();
    frf_figure(title, LDV_DB, &panels)
}

/// Ordinary coherence of every input of a measured FRF (Fig. 5).
pub fn measurement_coherence_figure(
    title: &str,
    m: &IdentifiedModel,
) -> Result<Figure, FigureError> {
    let coh = m
        .frf
        .coherence()
        .ok_or_else(|| FigureError::NoData(format!("{title}: the FRF has no coherence")))?;
    let cols: Vec<Vec<f64>> = (0..m.frf.ninputs())
        .map(|j| coh.iter().map(|c| c[(0, j)]).collect())
        .collect();
    let names: Vec<String> = m
        .frf
        .inputs()
        .iter()
        .map(|u| format!("{} / {u}", m.frf.outputs()[0]))
        .collect();
    let curves: Vec<Curve> = cols
        .iter()
        .zip(&names)
        .enumerate()
        .map(|(j, (y, n))| Curve {
            name: n,
            style: Style {
                dash: Dash::Solid,
                width: 1,
                ..Style::nth(j + 1)
            },
            x: m.frf.freqs_hz(),
            y,
        })
        .collect();
    coherence_figure(title, &curves, Scale::Log)
}

/// The leading singular values of the subspace step with the chosen order (three times the
/// order shown, or all of them).
pub fn order_figure(title: &str, m: &IdentifiedModel) -> Result<Figure, FigureError> {
    let sv = &m.id.singular_values;
    let shown = sv.len().min(3 * m.id.order);
    let s1 = sv[0];
    let rel: Vec<f64> = sv[..shown].iter().map(|s| s / s1).collect();
    singular_value_figure(title, &rel, m.id.order)
}

/// Closed-loop poles of the unconstrained Laguerre MPC and of the gamma-LQR (they should
/// coincide).
pub fn pole_figure(title: &str, d: &Designed) -> Result<Figure, FigureError> {
    let mpc = &d.design.mpc;
    let sets = [
        PoleSet {
            name: "Laguerre MPC (A_aug - B_aug K)",
            style: Style::nth(1),
            poles: &mpc.eigenvalues,
        },
        PoleSet {
            name: "gamma-LQR",
            style: Style::nth(2),
            poles: &mpc.lqr_eigenvalues,
        },
    ];
    pole_map_figure(title, &sets, None)
}
