//! The figures of `avc report` for a RESULTS.json of `avc analyze` ([`Results`]): the numbers
//! that decide a comparison, drawn as grouped bars — one colour per controller, the colours and
//! names of [`controller_style`] / [`controller_label`] as in the scenario figures.
//!
//! - `attenuation`: attenuation per mode, `20 log10(open / closed peak)` in dB (positive = a
//!   reduction), the modes on the horizontal axis; a mode the run did not excite (JSON null) has
//!   no bar and a grey cross on the zero line;
//! - `rms_ratio`: output RMS over the open loop's, in the time domain and over the judged band
//!   (`judged_band_hz`), with the open loop's level 1 as a reference line;
//! - `actuators`: per actuator, the time at the limit (percent of the record) and the largest
//!   `|u|` (V) with the limit `u_max` as a reference line.
//!
//! The first two need the open run as the reference (`versus_open`); the last needs a run other
//! than `open`. Figures without data are left out.

use super::save::{save_figures, ReportError};
use super::traces::{controller_label, controller_style};
use crate::evaluate::{Results, RunResult};
use crate::figures::{bar_figure, BarGroup, BarPanel, Figure, FigureError};
use std::path::{Path, PathBuf};

/// One group of bars per run: its legend label, its style and one value per category.
struct Bars {
    label: String,
    run: usize,
    values: Vec<Option<f64>>,
}

impl Bars {
    fn of(r: &Results, pick: impl Fn(&RunResult) -> Option<Vec<Option<f64>>>) -> Vec<Self> {
        r.runs
            .iter()
            .enumerate()
            .filter_map(|(run, rr)| {
                pick(rr).map(|values| Self {
                    label: controller_label(&rr.controller),
                    run,
                    values,
                })
            })
            .collect()
    }

    fn groups<'a>(bars: &'a [Self], r: &Results) -> Vec<BarGroup<'a>> {
        bars.iter()
            .map(|b| BarGroup {
                name: &b.label,
                style: controller_style(&r.runs[b.run].controller, b.run),
                values: &b.values,
            })
            .collect()
    }
}

/// Attenuation per mode per controlled run; `None` without a run compared with the open loop.
fn attenuation_figure(r: &Results, title: &str) -> Option<Result<Figure, FigureError>> {
    let modes: Vec<f64> = r
        .runs
        .iter()
        .find_map(|rr| rr.versus_open.as_ref())
        .map(|v| v.modes.iter().map(|m| m.freq_hz).collect())
        .filter(|m: &Vec<f64>| !m.is_empty())?;
    let bars = Bars::of(r, |rr| {
        rr.versus_open.as_ref().map(|v| {
            modes
                .iter()
                .map(|f| {
                    v.modes
                        .iter()
                        .find(|m| m.freq_hz == *f)
                        .and_then(|m| m.attenuation_db())
                })
                .collect()
        })
    });
    let categories: Vec<String> = modes.iter().map(|f| format!("{f:.1}")).collect();
    Some(bar_figure(
        title,
        &[BarPanel {
            title: None,
            xlabel: "Mode (nominal frequency, Hz)",
            categories: &categories,
            ylabel: "Attenuation (dB, > 0: reduction)",
            groups: Bars::groups(&bars, r),
            reference: Some((0.0, "open loop")),
            missing: "not excited",
        }],
    ))
}

/// Output RMS ratios to the open loop, time domain and judged band.
fn rms_ratio_figure(r: &Results, title: &str) -> Option<Result<Figure, FigureError>> {
    let bars = Bars::of(r, |rr| {
        rr.versus_open
            .as_ref()
            .map(|v| vec![Some(v.rms_ratio), Some(v.band_rms_ratio)])
    });
    if bars.is_empty() {
        return None;
    }
    let judged = r.judged_band_hz;
    let categories = [
        "time domain (whole record)".to_string(),
        format!("FRF band {:.0}–{:.0} Hz", judged.lo_hz(), judged.hi_hz()),
    ];
    Some(bar_figure(
        title,
        &[BarPanel {
            title: None,
            xlabel: "Output RMS",
            categories: &categories,
            ylabel: "RMS / open-loop RMS (-)",
            groups: Bars::groups(&bars, r),
            reference: Some((1.0, "open loop")),
            missing: "no value",
        }],
    ))
}

/// Time at the limit and largest |u| per actuator of every run but `open`.
fn actuators_figure(r: &Results, title: &str) -> Option<Result<Figure, FigureError>> {
    let actuators: Vec<String> = r
        .runs
        .iter()
        .find(|rr| rr.controller != "open" && !rr.actuators.is_empty())?
        .actuators
        .iter()
        .map(|a| a.actuator.clone())
        .collect();
    let per_actuator = |f: fn(&crate::evaluate::Saturation) -> f64| {
        Bars::of(r, |rr| {
            (rr.controller != "open").then(|| {
                actuators
                    .iter()
                    .map(|name| {
                        rr.actuators
                            .iter()
                            .find(|a| &a.actuator == name)
                            .map(|a| f(&a.saturation))
                    })
                    .collect()
            })
        })
    };
    let time = per_actuator(|s| 100.0 * s.fraction);
    let peak = per_actuator(|s| s.max_abs);
    let limit = format!("limit {:.0} V", r.u_max);
    Some(bar_figure(
        title,
        &[
            BarPanel {
                title: Some("(a) time at the limit"),
                xlabel: "Actuator",
                categories: &actuators,
                ylabel: "Time at limit (% of record)",
                groups: Bars::groups(&time, r),
                reference: None,
                missing: "no such actuator",
            },
            BarPanel {
                title: Some("(b) largest applied voltage"),
                xlabel: "Actuator",
                categories: &actuators,
                ylabel: "max |u| (V)",
                groups: Bars::groups(&peak, r),
                reference: Some((r.u_max, &limit)),
                missing: "no such actuator",
            },
        ],
    ))
}

/// Draw the figures of a [`Results`] into `out` as `<stem>.png/.svg` (see the module doc for
/// the stems and when each is drawn). Returns the files written.
pub fn write_results_figures(r: &Results, out: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let title = |s: &str| format!("{}: {s}", r.scenario);
    let figs = [
        (
            "attenuation",
            attenuation_figure(
                r,
                &title("attenuation per mode (open / closed-loop FRF peak)"),
            ),
        ),
        (
            "rms_ratio",
            rms_ratio_figure(r, &title("output RMS over the open loop")),
        ),
        ("actuators", actuators_figure(r, &title("actuator use"))),
    ];
    let drawn = figs
        .into_iter()
        .filter_map(|(stem, fig)| fig.map(|f| (stem, f)));
    save_figures(drawn, out)
}
