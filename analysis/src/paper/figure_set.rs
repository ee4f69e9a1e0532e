//! The figures of `avc paper`: file stems, captions, and what each one shows ([`FIGURES`]).
//!
//! Time figures show each event and what follows it (the first pulse with both edges and the
//! ringing after them, the whole chirp, the whole saturation event); each scenario's runs hold
//! every controller, a figure picks the ones of the paper's figure. Every voltage is in volts at
//! the actuator (the amplifier's output), Fig. 3's plant FRF included.

use super::designs::{side_by_side, Compared, DesignChoice};
use super::error::PaperError;
use super::model_figures::{
    measurement_coherence_figure, model_frf_figure, order_figure, pole_figure,
};
use super::outcome::ScenarioOutcome;
use super::stages::{Designed, IdentifiedModel};
use crate::experiments::ControllerKind::{self, Lqg, Mpc, MpcDrc, MpcPaper, Open, Pid};
use crate::experiments::Scenario;
use crate::figures::{Figure, FigureError};
use crate::report::{
    closed_loop_coherence_figure, closed_loop_frf_figure, commands_figure, controller_frf_figure,
    efforts_figure, estimation_error_figure, observer_error_figure, response_figure,
    response_panels_figure, PULSE_WINDOW, SATURATION_WINDOW,
};
use std::path::{Path, PathBuf};

/// Everything the figures are drawn from.
pub struct Study<'a> {
    pub plant: &'a IdentifiedModel,
    pub dist: &'a IdentifiedModel,
    pub designed: &'a Designed,
    pub outcomes: &'a [ScenarioOutcome],
    /// The other designs through the same scenarios ([`super::designs`]).
    pub compared: &'a [Compared],
    /// Actuator volts per DAQ volt: the plant FRF is drawn per volt at the actuator, the unit
    /// of every voltage of the report.
    pub amplifier_gain: f64,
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
pub const FIGURES: [FigureSpec; 25] = [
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
        "Fig. 6: pulse response at the tip (first pulse: rising edge 0.5 s, falling edge 3 s)",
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
        "Fig. 11: observer output estimation error y - C x_hat, chirp",
    ),
    spec(
        "fig11b_chirp_disturbance_estimate",
        "Fig. 11b: RLS disturbance estimate d_hat vs d, chirp",
    ),
    spec(
        "fig12_closed_loop_frf",
        "Fig. 12: closed-loop FRF shaker -> ldv (random 0-800 Hz)",
    ),
    spec(
        "fig13_closed_loop_coherence",
        "Fig. 13: coherence of the closed-loop FRF estimates (random 0-800 Hz)",
    ),
    spec(
        "fig14_controller_frf",
        "Fig. 14: controller FRF ldv -> actuator (H2)",
    ),
    spec(
        "fig15_saturation_response",
        "Fig. 15: saturation event, the whole 10 s (chirp 6-25 Hz, 2x the cancelling force)",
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
    spec(
        "designs_closed_loop_frf",
        "Every design: closed-loop FRF shaker -> ldv with the MPC (random 0-800 Hz)",
    ),
    spec(
        "designs_pulse_response",
        "Every design: pulse response with the MPC (first pulse)",
    ),
    spec(
        "designs_chirp_response",
        "Every design: chirp response with the MPC (1-250 Hz)",
    ),
    spec(
        "designs_saturation_response",
        "Every design: saturation event with the MPC (hand-over where it has an internal model), 10 s",
    ),
    spec(
        "tuned_saturation_remedy",
        "Tuned design with internal model: saturation event, rollout remedy vs the paper's QP vs clipped LQG",
    ),
];

/// The band of Fig. 13's zoom: the paper's 14–18 Hz subplot around the first mode, Hz.
pub const COHERENCE_ZOOM_HZ: (f64, f64) = (14.0, 18.0);
/// Upper end of the random scenario's band: the FRF figures stop there, Hz.
pub const RANDOM_FMAX_HZ: f64 = 800.0;

fn outcome<'a>(study: &'a Study, s: Scenario) -> Result<&'a ScenarioOutcome, FigureError> {
    ScenarioOutcome::find(study.outcomes, s)
        .ok_or_else(|| FigureError::NoData(format!("scenario `{s}` was not run")))
}

/// `scenario`'s open loop and MPC run of every design (rig setting first), side by side.
fn designs(
    study: &Study,
    s: Scenario,
) -> Result<
    (
        crate::runs::RunSet,
        Vec<(String, avc_ident::spectral::FrfEstimate)>,
    ),
    FigureError,
> {
    let mut all = vec![(DesignChoice::Rig, outcome(study, s)?)];
    for c in study.compared {
        let o = ScenarioOutcome::find(&c.outcomes, s).ok_or_else(|| {
            FigureError::NoData(format!(
                "scenario `{s}` was not run for {}",
                c.candidate.choice.name()
            ))
        })?;
        all.push((c.candidate.choice, o));
    }
    Ok(side_by_side(&all, Mpc))
}

/// The saturation event of the tuned design that has the repetitive internal model (the one
/// the rollout remedy is for: `tuned-repetitive`, or `tuned` when its best has the internal
/// model itself, [`super::designs::tuned`]); the best tuned design when the search found none
/// with it.
fn tuned_repetitive_saturation<'a>(study: &'a Study) -> Result<&'a ScenarioOutcome, FigureError> {
    let tuned: Vec<_> = study
        .compared
        .iter()
        .filter(|c| {
            matches!(
                c.candidate.choice,
                DesignChoice::Tuned | DesignChoice::TunedRepetitive
            )
        })
        .collect();
    let c = tuned
        .iter()
        .find(|c| !c.candidate.designed.design.aug.gamma.modes.is_empty())
        .or(tuned.first())
        .ok_or_else(|| FigureError::NoData("no tuned design was run".into()))?;
    ScenarioOutcome::find(&c.outcomes, Scenario::Saturation).ok_or_else(|| {
        FigureError::NoData(format!(
            "scenario `saturation` was not run for {}",
            c.candidate.choice.name()
        ))
    })
}

/// The run names of a side-by-side set, in its order.
fn run_names(set: &crate::runs::RunSet) -> Vec<&str> {
    set.runs.iter().map(|(n, _)| n.as_str()).collect()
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
        "fig03_plant_frf" => model_frf_figure(t, study.plant, study.amplifier_gain),
        "fig04_disturbance_frf" => model_frf_figure(t, study.dist, study.amplifier_gain),
        "fig05_disturbance_coherence" => measurement_coherence_figure(t, study.dist),
        "order_plant_singular_values" => order_figure(t, study.plant),
        "order_disturbance_singular_values" => order_figure(t, study.dist),
        "poles_mpc_vs_lqr" => pole_figure(t, study.designed),
        "fig06_pulse_response" => response_figure(
            t,
            &pulse()?.set,
            &ControllerKind::names(&[Open, Mpc, Pid]),
            pw,
        ),
        "fig07_pulse_efforts" => {
            efforts_figure(t, &pulse()?.set, &ControllerKind::names(&[Mpc, Pid]), pw)
        }
        "fig08_pulse_observer_error" => {
            observer_error_figure(t, &pulse()?.set, &ControllerKind::names(&[Mpc]), pw)
        }
        "pulse_observer_error_all" => observer_error_figure(
            t,
            &pulse()?.set,
            &ControllerKind::names(&[Mpc, MpcDrc, Lqg]),
            pw,
        ),
        "fig09_chirp_response" => response_figure(
            t,
            &chirp()?.set,
            &ControllerKind::names(&[Open, Pid, Mpc, MpcDrc]),
            None,
        ),
        "fig10_chirp_efforts" => efforts_figure(
            t,
            &chirp()?.set,
            &ControllerKind::names(&[Pid, Mpc, MpcDrc]),
            None,
        ),
        "fig11_chirp_estimation_error" => observer_error_figure(
            t,
            &chirp()?.set,
            &ControllerKind::names(&[Mpc, MpcDrc]),
            None,
        ),
        "fig11b_chirp_disturbance_estimate" => {
            estimation_error_figure(t, &chirp()?.set, &ControllerKind::names(&[MpcDrc]), None)
        }
        "fig12_closed_loop_frf" => {
            let o = random()?;
            closed_loop_frf_figure(
                t,
                &o.set,
                &o.closed,
                &ControllerKind::names(&FREQUENCY_FIGURE_CONTROLLERS),
                RANDOM_FMAX_HZ,
            )
        }
        "fig13_closed_loop_coherence" => {
            let o = random()?;
            closed_loop_coherence_figure(
                t,
                &o.set,
                &o.closed,
                &ControllerKind::names(&FREQUENCY_FIGURE_CONTROLLERS),
                RANDOM_FMAX_HZ,
                Some(COHERENCE_ZOOM_HZ),
            )
        }
        "fig14_controller_frf" => {
            let o = random()?;
            controller_frf_figure(
                t,
                &o.set,
                &o.controller,
                &ControllerKind::names(&FREQUENCY_FIGURE_CONTROLLERS[1..]),
                RANDOM_FMAX_HZ,
            )
        }
        "fig15_saturation_response" => response_figure(
            t,
            &sat()?.set,
            &ControllerKind::names(&[Open, Lqg, Mpc, MpcPaper]),
            sw,
        ),
        "fig16_saturation_efforts" => efforts_figure(
            t,
            &sat()?.set,
            &ControllerKind::names(&[Lqg, Mpc, MpcPaper]),
            sw,
        ),
        "fig16b_saturation_commands" => commands_figure(
            t,
            &sat()?.set,
            &ControllerKind::names(&[Lqg, Mpc, MpcPaper]),
            sw,
        ),
        "designs_closed_loop_frf" => {
            let (set, closed) = designs(study, Scenario::Random)?;
            closed_loop_frf_figure(t, &set, &closed, &run_names(&set), RANDOM_FMAX_HZ)
        }
        "designs_pulse_response" => {
            let (set, _) = designs(study, Scenario::Pulse)?;
            response_figure(t, &set, &run_names(&set), pw)
        }
        "designs_chirp_response" => {
            let (set, _) = designs(study, Scenario::Chirp)?;
            response_figure(t, &set, &run_names(&set), None)
        }
        "designs_saturation_response" => {
            let (set, _) = designs(study, Scenario::Saturation)?;
            response_figure(t, &set, &run_names(&set), sw)
        }
        "tuned_saturation_remedy" => response_panels_figure(
            t,
            &tuned_repetitive_saturation(study)?.set,
            &ControllerKind::names(&[Open, Lqg, Mpc, MpcPaper]),
            sw,
        ),
        other => Err(FigureError::BadParameter(format!(
            "unknown figure `{other}`"
        ))),
    }
}

/// The controllers of the paper's frequency figures, in its order.
const FREQUENCY_FIGURE_CONTROLLERS: [ControllerKind; 5] = [Open, Mpc, MpcDrc, Pid, Lqg];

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
