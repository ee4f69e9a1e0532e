//! The figures of one scenario's runs ([`RunSet`]), for `avc paper` and `avc report`: time
//! responses, control efforts, observer output error, disturbance estimation error, closed-loop
//! FRF and coherence, controller FRF.
//!
//! Each controller keeps one colour in every figure ([`controller_style`]); the time figures
//! show the window `[t0, t1]` given (the whole record when `None`), the frequency figures the
//! lines from [`FMIN_HZ`] (or the lower end of the manifest's `excitation_hz`, when higher) to
//! the `fmax_hz` given (logarithmic axis; outside the excited band an estimate is noise). Channels the runs do not have, or hold only NaN
//! (a controller without an observer), are left out of a figure.
//!
//! - [`traces`]: labels, styles, windows of the runs' channels;
//! - [`windows`]: the time windows of the paper's scenarios;
//! - [`time_figures`], [`frf_figures`]: the figures of one run set;
//! - [`results_figures`]: the bar charts of a RESULTS.json of `avc analyze`;
//! - [`fit_figures`]: the measured FRF against an identified model (`avc identify --plot`).

pub mod fit_figures;
pub mod frf_figures;
pub mod results_figures;
mod save;
#[cfg(test)]
mod tests;
pub mod time_figures;
pub mod traces;
pub mod windows;

pub use fit_figures::{write_fit_figures, FitInputs};
pub use frf_figures::{
    closed_loop_coherence_figure, closed_loop_frf_figure, controller_frf_figure,
    CONTROLLER_FRF_MIN_COHERENCE, FMIN_HZ,
};
pub use results_figures::write_results_figures;
use save::save_figures;
pub use save::ReportError;
pub use time_figures::{
    commands_figure, efforts_figure, estimation_error_figure, observer_error_figure,
    response_figure, response_panels_figure, ESTIMATE_RMS_WINDOW_S,
};
pub use traces::{controller_label, controller_style, COINCIDENT_DB, COINCIDENT_FRACTION};
pub use windows::{default_window, PULSE_WINDOW, RANDOM_WINDOW, SATURATION_WINDOW};

use crate::evaluate::{closed_loop_frfs, controller_frfs, welch_plan, AnalyzeSettings};
use crate::figures::{Figure, FigureError};
use crate::runs::{command_channel, RunSet, DISTURBANCE_ESTIMATE_CHANNEL, OBSERVER_ERROR_CHANNEL};
use std::path::{Path, PathBuf};
use time_figures::actuator_panels_figure;

/// Whether any run of `set` has a finite sample in `channel`.
fn has_channel(set: &RunSet, channel: &str) -> bool {
    set.runs.iter().any(|(_, r)| {
        r.channel(channel)
            .is_ok_and(|c| c.iter().any(|v| v.is_finite()))
    })
}

/// The figures of `avc report` for a runs directory, written into `out` as `<stem>.png/.svg`:
/// `response`, `efforts`, `commands` (when the runs hold `<actuator>_cmd`), `observer_error`
/// and `estimation_error` (when some run has `output_error` / `d_estimate`),
/// `closed_loop_frf`, `closed_loop_coherence` and, when some run is not `open`,
/// `controller_frf`. Time figures show `window` (the whole record when `None`); the FRFs use
/// the Welch plan of [`crate::evaluate::welch_plan`] with `settings`, up to `fmax_hz`. Returns
/// the files written.
pub fn write_report(
    set: &RunSet,
    settings: &AnalyzeSettings,
    window: Option<(f64, f64)>,
    fmax_hz: f64,
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let m = &set.manifest;
    let shortest = set.runs.iter().map(|(_, r)| r.len()).min().unwrap_or(0);
    let plan = welch_plan(shortest, settings)?;
    let closed = closed_loop_frfs(set, &plan)?;
    let names: Vec<&str> = set.runs.iter().map(|(n, _)| n.as_str()).collect();
    let controlled: Vec<&str> = names.iter().copied().filter(|n| *n != "open").collect();
    let what = format!("{}: ", m.scenario);
    let title = |s: &str| format!("{what}{s}");
    let mut figs: Vec<(&'static str, Result<Figure, FigureError>)> = vec![
        (
            "response",
            response_panels_figure(
                &title("output (each controller over the open loop)"),
                set,
                &names,
                window,
            ),
        ),
        (
            "efforts",
            actuator_panels_figure(
                &title("applied actuator voltage"),
                set,
                &controlled,
                window,
                str::to_string,
                "Voltage",
            ),
        ),
    ];
    let first_cmd = m
        .actuators
        .first()
        .map(|a| command_channel(a))
        .unwrap_or_default();
    if has_channel(set, &first_cmd) {
        figs.push((
            "commands",
            actuator_panels_figure(
                &title("commands before the limit"),
                set,
                &controlled,
                window,
                command_channel,
                "Command",
            ),
        ));
    }
    if has_channel(set, OBSERVER_ERROR_CHANNEL) {
        figs.push((
            "observer_error",
            observer_error_figure(&title("observer output error"), set, &controlled, window),
        ));
    }
    if has_channel(set, DISTURBANCE_ESTIMATE_CHANNEL) {
        figs.push((
            "estimation_error",
            estimation_error_figure(
                &title("disturbance estimate d_hat vs d"),
                set,
                &controlled,
                window,
            ),
        ));
    }
    figs.push((
        "closed_loop_frf",
        closed_loop_frf_figure(&title("closed-loop FRF"), set, &closed, &names, fmax_hz),
    ));
    figs.push((
        "closed_loop_coherence",
        closed_loop_coherence_figure(&title("coherence"), set, &closed, &names, fmax_hz, None),
    ));
    if !controlled.is_empty() {
        let ctl = controller_frfs(set, &plan)?;
        figs.push((
            "controller_frf",
            controller_frf_figure(
                &title("controller FRF (H2)"),
                set,
                &ctl,
                &controlled,
                fmax_hz,
            ),
        ));
    }
    save_figures(figs, out)
}
