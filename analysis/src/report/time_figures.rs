//! The time figures of a run set: measured output, applied voltages and commands, observer
//! output error, disturbance estimate.

use super::traces::{
    controller_label, controller_style, curves, selected, unit_label, windowed, Owned, Traces,
};
use super::windows::{estimate_zoom, sweep_of};
use crate::figures::{
    time_figure, xy_figure, Dash, Figure, FigureError, Scale, Style, TimePanel, XyPanel,
};
use crate::runs::{
    command_channel, RunSet, DISTURBANCE_ESTIMATE_CHANNEL, OBSERVER_ERROR_CHANNEL, OPEN_LOOP,
};
use avc_ident::record::TimeRecord;

/// The measured output of each selected run (paper Figs. 6, 9, 15).
pub fn response_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    let out = &set.manifest.output;
    let traces = Traces::collect(set, controllers, |r| windowed(r, out, window));
    let label = unit_label(out, "Output");
    time_figure(
        title,
        &[TimePanel {
            ylabel: &label,
            curves: traces.curves(),
            limit: None,
        }],
    )
}

/// The measured output of each selected run in its own panel, over the open loop's (when the
/// set has an `open` run): legible with many controllers, whose curves would hide each other
/// in one panel (`avc report`).
pub fn response_panels_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    let out = &set.manifest.output;
    let label = unit_label(out, "Output");
    let traces: Vec<Traces> = controllers
        .iter()
        .filter(|c| **c != OPEN_LOOP)
        .map(|c| Traces::collect(set, &[OPEN_LOOP, c], |r| windowed(r, out, window)))
        .filter(|t| !t.data.is_empty())
        .collect();
    let panels: Vec<TimePanel> = traces
        .iter()
        .map(|t| TimePanel {
            ylabel: &label,
            curves: t.curves(),
            limit: None,
        })
        .collect();
    time_figure(title, &panels)
}

/// One panel per actuator of the channel `channel(actuator)`, with the `+-u_max` limit.
pub(super) fn actuator_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
    channel: impl Fn(&str) -> String,
    what: &str,
) -> Result<Figure, FigureError> {
    let m = &set.manifest;
    let traces: Vec<Traces> = m
        .actuators
        .iter()
        .map(|a| Traces::collect(set, controllers, |r| windowed(r, &channel(a), window)))
        .collect();
    let labels: Vec<String> = m.actuators.iter().map(|a| unit_label(a, what)).collect();
    let limit = format!("±{} V limit", m.u_max);
    let panels: Vec<TimePanel> = traces
        .iter()
        .zip(&labels)
        .map(|(t, l)| TimePanel {
            ylabel: l,
            curves: t.curves(),
            limit: Some((m.u_max, &limit)),
        })
        .collect();
    time_figure(title, &panels)
}

/// One panel per selected run with every actuator's `channel(actuator)` and the `+-u_max`
/// limit, the first actuator in the controller's colour, the others grey (`avc report`: the
/// full-voltage chatter of one controller would hide the others in a shared panel).
pub(super) fn actuator_panels_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
    channel: impl Fn(&str) -> String,
    what: &str,
) -> Result<Figure, FigureError> {
    let m = &set.manifest;
    let grey = [(90, 90, 90), (170, 170, 170)];
    let traces: Vec<Traces> = selected(set, controllers)
        .into_iter()
        .filter_map(|(i, name, rec)| {
            let mut t = Traces {
                labels: Vec::new(),
                styles: Vec::new(),
                data: Vec::new(),
            };
            for (k, a) in m.actuators.iter().enumerate() {
                if let Some(d) = windowed(rec, &channel(a), window) {
                    let base = controller_style(name, i);
                    t.labels.push(format!("{}: {a}", controller_label(name)));
                    t.styles.push(match k {
                        0 => base,
                        k => Style {
                            rgb: grey[(k - 1) % grey.len()],
                            ..base
                        },
                    });
                    t.data.push(d);
                }
            }
            (!t.data.is_empty()).then_some(t)
        })
        .collect();
    let label = format!("{what} (V)");
    let limit = format!("±{} V limit", m.u_max);
    let panels: Vec<TimePanel> = traces
        .iter()
        .map(|t| TimePanel {
            ylabel: &label,
            curves: t.curves(),
            limit: Some((m.u_max, &limit)),
        })
        .collect();
    time_figure(title, &panels)
}

/// The voltage applied to each actuator (one panel each) with the `+-u_max` limit (paper
/// Figs. 7, 10, 16).
pub fn efforts_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    actuator_figure(title, set, controllers, window, str::to_string, "Voltage")
}

/// The controllers' commands `<actuator>_cmd` before the amplifier limit (one panel per
/// actuator): a constrained controller stays inside the limit, a clipped one does not.
pub fn commands_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    actuator_figure(title, set, controllers, window, command_channel, "Command")
}

/// The observer output error `y - C x_hat` of the observer-based runs (paper Fig. 8).
pub fn observer_error_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    window: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    let traces = Traces::collect(set, controllers, |r| {
        windowed(r, OBSERVER_ERROR_CHANNEL, window)
    });
    let label = unit_label(&set.manifest.output, "Observer error");
    time_figure(
        title,
        &[TimePanel {
            ylabel: &label,
            curves: traces.curves(),
            limit: None,
        }],
    )
}

/// Length of the windows of the estimation figure's RMS panel, s.
pub const ESTIMATE_RMS_WINDOW_S: f64 = 0.2;

/// RMS of `x` over consecutive windows of `n` samples (a shorter tail dropped): the window
/// centres' times and the values.
pub(super) fn windowed_rms(rec: &TimeRecord, x: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    x.chunks_exact(n.max(1))
        .enumerate()
        .map(|(i, w)| {
            let t = rec.t0_s() + (i as f64 + 0.5) * n as f64 / rec.fs_hz();
            (t, (w.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt())
        })
        .unzip()
}

/// How well the disturbance estimate `d_hat` of the runs that record one follows the
/// disturbance `d` (paper Fig. 11): (a) `d` and each `d_hat` over a short `zoom` window
/// (default [`estimate_zoom`]: around the first mode crossing of a chirp); (b) the RMS of `d`,
/// of each estimation error `d - d_hat` and of each `d_hat` over windows of
/// [`ESTIMATE_RMS_WINDOW_S`], against the sweep's instantaneous frequency (logarithmic) for a
/// chirp of `avc simulate` ([`sweep_of`]), against time otherwise. An estimator that follows
/// `d` keeps the error well below `d`; an error as large as `d` means `d_hat` removes nothing.
pub fn estimation_error_figure(
    title: &str,
    set: &RunSet,
    controllers: &[&str],
    zoom: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    let dname = &set.manifest.disturbance;
    let runs: Vec<(usize, &str, &TimeRecord)> = selected(set, controllers)
        .into_iter()
        .filter(|(_, _, r)| windowed(r, DISTURBANCE_ESTIMATE_CHANNEL, None).is_some())
        .collect();
    let no_data = || {
        FigureError::NoData(format!(
            "{title}: no run with `{DISTURBANCE_ESTIMATE_CHANNEL}`"
        ))
    };
    let (_, _, first) = runs.first().copied().ok_or_else(no_data)?;
    let d = first
        .channel(dname)
        .map_err(|_| FigureError::NoData(format!("{title}: no channel `{dname}`")))?;
    let zoom = zoom.or_else(|| estimate_zoom(set, first));
    let reference = |width| Style {
        rgb: (150, 150, 150),
        dash: Dash::Solid,
        width,
    };
    let style = |i: usize, name: &str, dash: Dash| Style {
        dash,
        width: 2,
        ..controller_style(name, i)
    };
    // (a) d and d_hat in the zoom window
    let (tz, dz) = windowed(first, dname, zoom).ok_or_else(no_data)?;
    let mut zoomed: Vec<Owned> = vec![(format!("d ({dname})"), reference(3), (tz, dz))];
    for &(i, name, rec) in &runs {
        if let Some(w) = windowed(rec, DISTURBANCE_ESTIMATE_CHANNEL, zoom) {
            zoomed.push((
                format!("d_hat, {}", controller_label(name)),
                style(i, name, Dash::Solid),
                w,
            ));
        }
    }
    // (b) RMS per window
    let n = (ESTIMATE_RMS_WINDOW_S * first.fs_hz()).round() as usize;
    let sweep = sweep_of(set);
    let record_s = first.len() as f64 / first.fs_hz();
    let abscissa = |t: Vec<f64>| match sweep {
        Some(c) => t
            .iter()
            .map(|t| c.frequency(t - first.t0_s(), record_s))
            .collect(),
        None => t,
    };
    let (t, rd) = windowed_rms(first, d, n);
    let mut rms: Vec<Owned> = vec![(format!("d ({dname})"), reference(6), (abscissa(t), rd))];
    for &(i, name, rec) in &runs {
        let (Ok(dd), Ok(dh)) = (
            rec.channel(dname),
            rec.channel(DISTURBANCE_ESTIMATE_CHANNEL),
        ) else {
            continue;
        };
        let err: Vec<f64> = dd.iter().zip(dh).map(|(a, b)| a - b).collect();
        let label = controller_label(name);
        let (t, re) = windowed_rms(rec, &err, n);
        rms.push((
            format!("d - d_hat, {label}"),
            style(i, name, Dash::Solid),
            (abscissa(t), re),
        ));
        let (t, rh) = windowed_rms(rec, dh, n);
        rms.push((
            format!("d_hat, {label}"),
            style(i, name, Dash::Long),
            (abscissa(t), rh),
        ));
    }
    let (za, zb) = zoom.unwrap_or((first.t0_s(), first.t0_s() + record_s));
    let title_a = match sweep {
        Some(c) => format!(
            "(a) d and d_hat, {za:.2}–{zb:.2} s: the sweep at {:.1}–{:.1} Hz",
            c.frequency(za - first.t0_s(), record_s),
            c.frequency(zb - first.t0_s(), record_s)
        ),
        None => format!("(a) d and d_hat, {za:.2}–{zb:.2} s"),
    };
    let modes: Vec<f64> = match sweep {
        Some(c) => set
            .manifest
            .modes_hz
            .iter()
            .copied()
            .filter(|f| (c.f0..=c.f1).contains(f))
            .collect(),
        None => Vec::new(),
    };
    let title_b = if sweep.is_none() {
        format!("(b) RMS over {ESTIMATE_RMS_WINDOW_S} s windows")
    } else {
        format!(
            "(b) RMS over {ESTIMATE_RMS_WINDOW_S} s windows against the sweep's frequency \
             (dashed lines: the modes, {} Hz)",
            modes
                .iter()
                .map(|f| format!("{f:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let ylabel_a = unit_label(dname, "Force");
    let ylabel_b = unit_label(dname, "RMS");
    xy_figure(
        title,
        &[
            XyPanel {
                title: Some(&title_a),
                xlabel: "Time (s)",
                xscale: Scale::Linear,
                ylabel: &ylabel_a,
                yscale: Scale::Linear,
                curves: curves(&zoomed),
                vlines: Vec::new(),
            },
            XyPanel {
                title: Some(&title_b),
                xlabel: if sweep.is_some() {
                    "Instantaneous frequency of the chirp (Hz)"
                } else {
                    "Time (s)"
                },
                xscale: if sweep.is_some() {
                    Scale::Log
                } else {
                    Scale::Linear
                },
                ylabel: &ylabel_b,
                yscale: Scale::Log,
                curves: curves(&rms),
                vlines: modes,
            },
        ],
    )
}
