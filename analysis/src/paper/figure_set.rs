//! The figures of `avc paper`: file stems, captions, and what each one shows ([`FIGURES`]).
//!
//! Time figures show a window where the controllers differ (the first pulse edge, the whole
//! chirp, the overload around the first mode); each scenario's runs hold every controller, a
//! figure picks the ones of the paper's figure.

use super::error::PaperError;
use super::model_figures::{
    measurement_coherence_figure, model_frf_figure, order_figure, pole_figure,
};
use super::outcome::ScenarioOutcome;
use super::stages::{Designed, IdentifiedModel};
use crate::experiments::Scenario;
use crate::figures::{Figure, FigureError};
use crate::report::{
    closed_loop_coherence_figure, closed_loop_frf_figure, commands_figure, controller_frf_figure,
    efforts_figure, estimation_error_figure, observer_error_figure, response_figure, PULSE_WINDOW,
    SATURATION_WINDOW,
};
use std::path::{Path, PathBuf};

/// Everything the figures are drawn from.
pub struct Study<'a> {
    pub plant: &'a IdentifiedModel,
    pub dist: &'a IdentifiedModel,
    pub designed: &'a Designed,
    pub outcomes: &'a [ScenarioOutcome],
}

/// One figure: its file stem (PNG and SVG) and title.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FigureSpec {
    pub stem: &'static str,
    pub title: &'static str,
}

const fn spec(stem: &'static str, title: &'static str) -> FigureSpec {
    FigureSpec { stem, title }
}

/// Every figure, in the paper's order.
pub const FIGURES: [FigureSpec; 19] = [
    spec(
        "fig03_plant_frf",
        "Fig. 3: plant FRF, measured vs identified (6 states)",
    ),
    spec(
        "fig04_disturbance_frf",
        "Fig. 4: disturbance path, measured vs identified (12 states)",
    ),
    spec(
        "fig05_disturbance_coherence",
        "Fig. 5: coherence of the disturbance-path measurement",
    ),
    spec(
        "order_plant_singular_values",
        "Plant: singular values of the subspace step (order 6)",
    ),
    spec(
        "order_disturbance_singular_values",
        "Disturbance path: singular values of the subspace step (order 12)",
    ),
    spec(
        "poles_mpc_vs_lqr",
        "Closed-loop poles: Laguerre MPC vs gamma-LQR",
    ),
    spec(
        "fig06_pulse_response",
        "Fig. 6: pulse response at the tip (first pulse edge)",
    ),
    spec("fig07_pulse_efforts", "Fig. 7: control efforts, pulse"),
    spec(
        "fig08_pulse_observer_error",
        "Fig. 8: observer output error y - C x_hat, pulse",
    ),
    spec("fig09_chirp_response", "Fig. 9: chirp response 1-250 Hz"),
    spec("fig10_chirp_efforts", "Fig. 10: control efforts, chirp"),
    spec(
        "fig11_chirp_estimation_error",
        "Fig. 11: RLS disturbance estimate d_hat vs d, chirp",
    ),
    spec(
        "fig12_closed_loop_frf",
        "Fig. 12: closed-loop FRF shaker -> ldv (random 0-800 Hz)",
    ),
    spec(
        "fig13_closed_loop_coherence",
        "Fig. 13: coherence of the closed-loop FRF estimates",
    ),
    spec(
        "fig14_controller_frf",
        "Fig. 14: controller FRF ldv -> actuator (H2)",
    ),
    spec(
        "fig15_saturation_response",
        "Fig. 15: saturation event (chirp 6-25 Hz, 2x the cancelling force)",
    ),
    spec(
        "fig16_saturation_efforts",
        "Fig. 16: constrained MPC efforts vs clipped LQG",
    ),
    spec(
        "fig16b_saturation_commands",
        "Fig. 16b: commanded voltages before the amplifier limit",
    ),
    spec(
        "pulse_observer_error_all",
        "Observer output error of every observer-based controller, pulse",
    ),
];

/// Upper end of the random scenario's band: the FRF figures stop there, Hz.
pub const RANDOM_FMAX_HZ: f64 = 800.0;

fn outcome<'a>(study: &'a Study, s: Scenario) -> Result<&'a ScenarioOutcome, FigureError> {
    ScenarioOutcome::find(study.outcomes, s)
        .ok_or_else(|| FigureError::NoData(format!("scenario `{s}` was not run")))
}

/// Draw one figure of [`FIGURES`].
fn build(study: &Study, f: &FigureSpec) -> Result<Figure, FigureError> {
    let t = f.title;
    let pulse = || outcome(study, Scenario::Pulse);
    let chirp = || outcome(study, Scenario::Chirp);
    let random = || outcome(study, Scenario::Random);
    let sat = || outcome(study, Scenario::Saturation);
    let pw = Some(PULSE_WINDOW);
    let sw = Some(SATURATION_WINDOW);
    match f.stem {
        "fig03_plant_frf" => model_frf_figure(t, study.plant),
        "fig04_disturbance_frf" => model_frf_figure(t, study.dist),
        "fig05_disturbance_coherence" => measurement_coherence_figure(t, study.dist),
        "order_plant_singular_values" => order_figure(t, study.plant),
        "order_disturbance_singular_values" => order_figure(t, study.dist),
        "poles_mpc_vs_lqr" => pole_figure(t, study.designed),
        "fig06_pulse_response" => response_figure(t, &pulse()?.set, &["open", "mpc", "pid"], pw),
        "fig07_pulse_efforts" => efforts_figure(t, &pulse()?.set, &["mpc", "pid"], pw),
        "fig08_pulse_observer_error" => observer_error_figure(t, &pulse()?.set, &["mpc"], pw),
        "pulse_observer_error_all" => {
            observer_error_figure(t, &pulse()?.set, &["mpc", "mpc-drc", "lqg"], pw)
        }
        "fig09_chirp_response" => {
            response_figure(t, &chirp()?.set, &["open", "pid", "mpc", "mpc-drc"], None)
        }
        "fig10_chirp_efforts" => efforts_figure(t, &chirp()?.set, &["pid", "mpc", "mpc-drc"], None),
        "fig11_chirp_estimation_error" => {
            estimation_error_figure(t, &chirp()?.set, &["mpc-drc"], None)
        }
        "fig12_closed_loop_frf" => {
            let o = random()?;
            closed_loop_frf_figure(t, &o.set, &o.closed, &ALL_CONTROLLERS, RANDOM_FMAX_HZ)
        }
        "fig13_closed_loop_coherence" => {
            let o = random()?;
            closed_loop_coherence_figure(t, &o.set, &o.closed, &ALL_CONTROLLERS, RANDOM_FMAX_HZ)
        }
        "fig14_controller_frf" => {
            let o = random()?;
            controller_frf_figure(
                t,
                &o.set,
                &o.controller,
                &ALL_CONTROLLERS[1..],
                RANDOM_FMAX_HZ,
            )
        }
        "fig15_saturation_response" => {
            response_figure(t, &sat()?.set, &["open", "lqg", "mpc", "mpc-paper"], sw)
        }
        "fig16_saturation_efforts" => {
            efforts_figure(t, &sat()?.set, &["lqg", "mpc", "mpc-paper"], sw)
        }
        "fig16b_saturation_commands" => {
            commands_figure(t, &sat()?.set, &["lqg", "mpc", "mpc-paper"], sw)
        }
        other => Err(FigureError::BadParameter(format!(
            "unknown figure `{other}`"
        ))),
    }
}

/// The controllers in the paper's order.
const ALL_CONTROLLERS: [&str; 5] = ["open", "mpc", "mpc-drc", "pid", "lqg"];

/// Draw and write every figure of [`FIGURES`] into `out`, appending the files to `files`.
pub fn write_all(
    study: &Study,
    out: &Path,
    files: &mut Vec<PathBuf>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<(), PaperError> {
    let total = FIGURES.len();
    progress("figures", 0, total);
    for (i, f) in FIGURES.iter().enumerate() {
        let saved = build(study, f)
            .and_then(|fig| fig.save(&out.join(f.stem)))
            .map_err(|source| PaperError::Figure {
                stem: f.stem,
                source,
            })?;
        files.push(saved.png);
        files.push(saved.svg);
        progress("figures", i + 1, total);
    }
    Ok(())
}
