//! The figures of one scenario's runs ([`RunSet`]), for `avc paper` and `avc report`: time
//! responses, control efforts, observer output error, disturbance estimation error, closed-loop
//! FRF and coherence, controller FRF.
//!
//! Each controller keeps one colour in every figure ([`controller_style`]); the time figures
//! show the window `[t0, t1]` given (the whole record when `None`), the frequency figures the
//! lines from [`FMIN_HZ`] (or the lower end of the manifest's `excitation_hz`, when higher) to
//! the `fmax_hz` given (logarithmic axis; outside the excited band an estimate is noise). Channels the runs do not have, or hold only NaN
//! (a controller without an observer), are left out of a figure.

use crate::evaluate::{OBSERVER_ERROR_CHANNEL, OPEN_LOOP};
use crate::experiments::Scenario;
use crate::figures::{
    coherence_figure, frf_figure, time_figure, xy_figure, Curve, Dash, Figure, FigureError,
    FrfCurve, FrfPanel, Scale, Style, TimePanel, XyPanel,
};
use crate::runs::RunSet;
use crate::signals::Chirp;
use avc_ident::record::TimeRecord;
use avc_ident::spectral::FrfEstimate;
use num_complex::Complex64;

/// Lowest frequency of the FRF figures, Hz.
pub const FMIN_HZ: f64 = 1.0;

/// The disturbance-estimate channel of an observer-based run (as `avc simulate` records it).
pub const DISTURBANCE_ESTIMATE_CHANNEL: &str = "d_estimate";

/// Suffix of a command channel: `<actuator>_cmd` (as `avc simulate` records it).
pub const COMMAND_SUFFIX: &str = "_cmd";

/// The name of a controller in legends: `open loop`, `MPC`, `MPC+DRC`, `PID`, `LQG (clipped)`,
/// `MPC (paper's saturation handling)`, or the run name.
pub fn controller_label(name: &str) -> String {
    match name {
        "open" => "open loop".into(),
        "mpc" => "MPC".into(),
        "mpc-drc" => "MPC+DRC".into(),
        "pid" => "PID".into(),
        "lqg" => "LQG (clipped)".into(),
        "mpc-paper" => "MPC (paper's saturation handling)".into(),
        other => other.into(),
    }
}

/// The fixed style of a controller: the palette entry of its place in
/// `open, mpc, mpc-drc, pid, lqg, mpc-paper`, other names after these (`position` in the run set).
pub fn controller_style(name: &str, position: usize) -> Style {
    let known = ["open", "mpc", "mpc-drc", "pid", "lqg", "mpc-paper"];
    Style::nth(
        known
            .iter()
            .position(|k| *k == name)
            .unwrap_or(known.len() + position),
    )
}

/// Vertical axis label of a channel: the rig's units for its channel names, the bare name
/// otherwise.
fn unit_label(channel: &str, what: &str) -> String {
    match channel {
        "ldv" => format!("{what} ldv (m/s)"),
        "shaker" => format!("{what} shaker (N)"),
        c if c.starts_with("piezo") => format!("{what} {c} (V)"),
        c => format!("{what} {c}"),
    }
}

/// `(time, values)` of a channel inside the window, `None` when absent or all NaN.
fn windowed(
    rec: &TimeRecord,
    channel: &str,
    window: Option<(f64, f64)>,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let data = rec.channel(channel).ok()?;
    let (t, y): (Vec<f64>, Vec<f64>) = (0..rec.len())
        .map(|k| (rec.t0_s() + k as f64 / rec.fs_hz(), data[k]))
        .filter(|(t, _)| window.is_none_or(|(a, b)| *t >= a && *t <= b))
        .unzip();
    y.iter().any(|v| v.is_finite()).then_some((t, y))
}

/// The selected runs in the order given, with their labels and styles (unknown names skipped).
fn selected<'a>(set: &'a RunSet, controllers: &[&str]) -> Vec<(usize, &'a str, &'a TimeRecord)> {
    controllers
        .iter()
        .filter_map(|c| {
            set.runs
                .iter()
                .position(|(n, _)| n == c)
                .map(|i| (i, set.runs[i].0.as_str(), &set.runs[i].1))
        })
        .collect()
}

/// Two time curves closer than this fraction of the largest |value| (two FRF magnitudes closer
/// than [`COINCIDENT_DB`]) everywhere are drawn on top of each other, less than a pixel apart.
pub const COINCIDENT_FRACTION: f64 = 0.005;
/// See [`COINCIDENT_FRACTION`], dB.
pub const COINCIDENT_DB: f64 = 0.5;

/// Name in the legend the curves hidden under a later one: curve `j` whose samples all lie
/// within `tol` of an earlier curve `i` (same length, finite samples compared) gets
/// ` (= <label i> here)`, so that a reader knows the earlier curve lies underneath (e.g. the MPC
/// and the MPC with the paper's saturation handling, identical in the linear range).
fn mark_coincident(labels: &mut [String], values: &[&[f64]], tol: f64) {
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .all(|(x, y)| (x - y).abs() <= tol)
    };
    for j in 1..values.len() {
        if let Some(i) = (0..j).find(|&i| same(values[i], values[j])) {
            let under = labels[i].clone();
            labels[j].push_str(&format!(" (= {under} here)"));
        }
    }
}

/// One signal of several runs against time.
struct Traces {
    labels: Vec<String>,
    styles: Vec<Style>,
    data: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Traces {
    fn collect(
        set: &RunSet,
        controllers: &[&str],
        signal: impl Fn(&TimeRecord) -> Option<(Vec<f64>, Vec<f64>)>,
    ) -> Self {
        let mut t = Traces {
            labels: Vec::new(),
            styles: Vec::new(),
            data: Vec::new(),
        };
        for (i, name, rec) in selected(set, controllers) {
            if let Some(d) = signal(rec) {
                t.labels.push(controller_label(name));
                t.styles.push(controller_style(name, i));
                t.data.push(d);
            }
        }
        let ys: Vec<&[f64]> = t.data.iter().map(|(_, y)| y.as_slice()).collect();
        let peak = ys
            .iter()
            .flat_map(|y| y.iter())
            .filter(|v| v.is_finite())
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        mark_coincident(&mut t.labels, &ys, COINCIDENT_FRACTION * peak);
        t
    }

    fn curves(&self) -> Vec<Curve<'_>> {
        self.labels
            .iter()
            .zip(&self.styles)
            .zip(&self.data)
            .map(|((name, style), (x, y))| Curve {
                name,
                style: *style,
                x,
                y,
            })
            .collect()
    }
}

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
fn actuator_figure(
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
fn actuator_panels_figure(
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
    actuator_figure(
        title,
        set,
        controllers,
        window,
        |a| format!("{a}{COMMAND_SUFFIX}"),
        "Command",
    )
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

/// The scenario of `avc simulate` behind `set`: its manifest names one and states that
/// scenario's band as `excitation_hz` (so a user's recorded runs that only share a name are not
/// taken for it).
fn simulated_scenario(set: &RunSet) -> Option<Scenario> {
    let fs = set.runs.first()?.1.fs_hz();
    let scenario: Scenario = set.manifest.scenario.parse().ok()?;
    (set.manifest.excitation_hz == Some(scenario.band_hz(fs).into())).then_some(scenario)
}

/// The linear sweep behind `set` when it holds a swept scenario of `avc simulate` (`chirp`,
/// `saturation`; [`simulated_scenario`]).
fn sweep_of(set: &RunSet) -> Option<Chirp> {
    let fs = set.runs.first()?.1.fs_hz();
    simulated_scenario(set)?.chirp(fs, 1.0)
}

/// Window of the random scenario's time figures in `avc report`: one second, s.
pub const RANDOM_WINDOW: (f64, f64) = (10.0, 11.0);

/// The time window `avc report` shows when none is given: for the runs of an `avc simulate`
/// scenario the paper figures' window (pulse [`super::figure_set::PULSE_WINDOW`], saturation
/// [`super::figure_set::SATURATION_WINDOW`]), one second of the random test
/// ([`RANDOM_WINDOW`]) and the whole chirp; the whole record for other runs.
pub fn default_window(set: &RunSet) -> Option<(f64, f64)> {
    use super::figure_set::{PULSE_WINDOW, SATURATION_WINDOW};
    match simulated_scenario(set)? {
        Scenario::Pulse => Some(PULSE_WINDOW),
        Scenario::Saturation => Some(SATURATION_WINDOW),
        Scenario::Random => Some(RANDOM_WINDOW),
        Scenario::Chirp => None,
    }
}

/// The zoom window of [`estimation_error_figure`] when none is given: four periods either side
/// of the moment a sweep crosses the first manifest mode inside its band (its centre without
/// one); without a sweep, 1 s from 0.1 s before the disturbance first reaches 1 % of its peak.
fn estimate_zoom(set: &RunSet, rec: &TimeRecord) -> Option<(f64, f64)> {
    let t_end = rec.t0_s() + rec.len() as f64 / rec.fs_hz();
    let (a, b) = match sweep_of(set) {
        Some(c) => {
            let f = set
                .manifest
                .modes_hz
                .iter()
                .copied()
                .find(|f| (c.f0..=c.f1).contains(f))
                .unwrap_or(0.5 * (c.f0 + c.f1));
            let t = rec.t0_s() + (f - c.f0) / (c.f1 - c.f0) * (t_end - rec.t0_s());
            (t - 4.0 / f, t + 4.0 / f)
        }
        None => {
            let d = rec.channel(&set.manifest.disturbance).ok()?;
            let peak = d.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let k = d.iter().position(|v| v.abs() >= 0.01 * peak)?;
            let t = rec.t0_s() + k as f64 / rec.fs_hz() - 0.1;
            (t, t + 1.0)
        }
    };
    Some((a.max(rec.t0_s()), b.min(t_end)))
}

/// A named, styled curve `(x, y)` of a figure being built.
type Owned = (String, Style, (Vec<f64>, Vec<f64>));

fn curves(v: &[Owned]) -> Vec<Curve<'_>> {
    v.iter()
        .map(|(name, style, (x, y))| Curve {
            name,
            style: *style,
            x,
            y,
        })
        .collect()
}

/// RMS of `x` over consecutive windows of `n` samples (a shorter tail dropped): the window
/// centres' times and the values.
fn windowed_rms(rec: &TimeRecord, x: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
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

/// Responses of one channel pair of several estimates, from [`FMIN_HZ`] (or the excitation
/// band's lower end) on.
struct Responses {
    labels: Vec<String>,
    styles: Vec<Style>,
    freqs: Vec<Vec<f64>>,
    h: Vec<Vec<Complex64>>,
    coh: Vec<Vec<f64>>,
}

impl Responses {
    fn collect(
        set: &RunSet,
        estimates: &[(String, FrfEstimate)],
        controllers: &[&str],
        output: usize,
        fmax_hz: f64,
        min_coherence: f64,
    ) -> Self {
        // below the excitation band the estimates are noise
        let fmin_hz = set
            .manifest
            .excitation_hz
            .map_or(FMIN_HZ, |[f0, _]| f0.max(FMIN_HZ));
        let mut r = Responses {
            labels: Vec::new(),
            styles: Vec::new(),
            freqs: Vec::new(),
            h: Vec::new(),
            coh: Vec::new(),
        };
        for (i, name, _) in selected(set, controllers) {
            let Some((_, est)) = estimates.iter().find(|(n, _)| n == name) else {
                continue;
            };
            let f = est.frf.freqs_hz();
            let keep: Vec<usize> = (0..f.len())
                .filter(|&k| f[k] >= fmin_hz && f[k] <= fmax_hz)
                .collect();
            r.labels.push(controller_label(name));
            r.styles.push(Style {
                dash: Dash::Solid,
                ..controller_style(name, i)
            });
            r.freqs.push(keep.iter().map(|&k| f[k]).collect());
            let coh: Vec<f64> = keep
                .iter()
                .map(|&k| est.multiple_coherence[output][k])
                .collect();
            r.h.push(
                keep.iter()
                    .zip(&coh)
                    .map(|(&k, &c)| {
                        if c >= min_coherence {
                            est.frf.h()[k][(output, 0)]
                        } else {
                            Complex64::new(f64::NAN, f64::NAN)
                        }
                    })
                    .collect(),
            );
            r.coh.push(coh);
        }
        let db: Vec<Vec<f64>> =
            r.h.iter()
                .map(|h| h.iter().map(|v| 20.0 * v.norm().log10()).collect())
                .collect();
        let db: Vec<&[f64]> = db.iter().map(Vec::as_slice).collect();
        mark_coincident(&mut r.labels, &db, COINCIDENT_DB);
        r
    }

    fn frf_curves(&self) -> Vec<FrfCurve<'_>> {
        (0..self.labels.len())
            .map(|i| FrfCurve {
                name: &self.labels[i],
                style: self.styles[i],
                freq_hz: &self.freqs[i],
                response: &self.h[i],
            })
            .collect()
    }
}

/// Closed-loop FRF disturbance -> output magnitude and phase of each selected run (paper
/// Fig. 12); `closed` from [`crate::evaluate::closed_loop_frfs`].
pub fn closed_loop_frf_figure(
    title: &str,
    set: &RunSet,
    closed: &[(String, FrfEstimate)],
    controllers: &[&str],
    fmax_hz: f64,
) -> Result<Figure, FigureError> {
    let m = &set.manifest;
    let r = Responses::collect(set, closed, controllers, 0, fmax_hz, 0.0);
    let panel_title = format!("{} / {}", m.output, m.disturbance);
    frf_figure(
        title,
        if m.output == "ldv" && m.disturbance == "shaker" {
            "Magnitude (dB re 1 m/s per N)"
        } else {
            "Magnitude (dB)"
        },
        &[FrfPanel {
            title: &panel_title,
            curves: r.frf_curves(),
        }],
    )
}

/// Coherence of the closed-loop FRF estimates (paper Fig. 13).
pub fn closed_loop_coherence_figure(
    title: &str,
    set: &RunSet,
    closed: &[(String, FrfEstimate)],
    controllers: &[&str],
    fmax_hz: f64,
) -> Result<Figure, FigureError> {
    let r = Responses::collect(set, closed, controllers, 0, fmax_hz, 0.0);
    let curves: Vec<Curve> = (0..r.labels.len())
        .map(|i| Curve {
            name: &r.labels[i],
            style: Style {
                width: 1,
                ..r.styles[i]
            },
            x: &r.freqs[i],
            y: &r.coh[i],
        })
        .collect();
    coherence_figure(title, &curves, Scale::Log)
}

/// Lines of a controller FRF drawn only where the coherence output -> actuator reaches this
/// (0.5 still left islands of the LQG's estimate above 300 Hz whose phase unwrapped by turns):
/// above the band where the output is at the sensor's noise floor the H2 estimate is noise, and
/// its unwrapped phase would wander over thousands of degrees.
pub const CONTROLLER_FRF_MIN_COHERENCE: f64 = 0.7;

/// The controllers' FRF output -> each actuator (one column per actuator, paper Fig. 14),
/// drawn where the coherence is at least [`CONTROLLER_FRF_MIN_COHERENCE`] (gaps elsewhere);
/// `controller` from [`crate::evaluate::controller_frfs`].
pub fn controller_frf_figure(
    title: &str,
    set: &RunSet,
    controller: &[(String, FrfEstimate)],
    controllers: &[&str],
    fmax_hz: f64,
) -> Result<Figure, FigureError> {
    let m = &set.manifest;
    let per_actuator: Vec<Responses> = (0..m.actuators.len())
        .map(|j| {
            Responses::collect(
                set,
                controller,
                controllers,
                j,
                fmax_hz,
                CONTROLLER_FRF_MIN_COHERENCE,
            )
        })
        .collect();
    let titles: Vec<String> = m
        .actuators
        .iter()
        .map(|a| format!("{a} / {}", m.output))
        .collect();
    let panels: Vec<FrfPanel> = per_actuator
        .iter()
        .zip(&titles)
        .map(|(r, t)| FrfPanel {
            title: t,
            curves: r.frf_curves(),
        })
        .collect();
    let ylabel = if m.output == "ldv" {
        "Magnitude (dB re 1 V per m/s)"
    } else {
        "Magnitude (dB)"
    };
    frf_figure(title, ylabel, &panels)
}

/// Why `avc report` cannot draw a runs directory.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Eval(#[from] crate::evaluate::EvalError),
    #[error("figure `{stem}`: {source}")]
    Figure {
        stem: &'static str,
        #[source]
        source: FigureError,
    },
}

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
    settings: &crate::evaluate::AnalyzeSettings,
    window: Option<(f64, f64)>,
    fmax_hz: f64,
    out: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, ReportError> {
    use crate::evaluate::{closed_loop_frfs, controller_frfs, welch_plan};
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
        .map(|a| format!("{a}{COMMAND_SUFFIX}"))
        .unwrap_or_default();
    if has_channel(set, &first_cmd) {
        figs.push((
            "commands",
            actuator_panels_figure(
                &title("commands before the limit"),
                set,
                &controlled,
                window,
                |a| format!("{a}{COMMAND_SUFFIX}"),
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
        closed_loop_coherence_figure(&title("coherence"), set, &closed, &names, fmax_hz),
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

/// Write each figure as `<out>/<stem>.png` and `.svg` ([`Figure::save`]); the files written, or
/// the first figure that could not be drawn or written.
pub(crate) fn save_figures(
    figs: impl IntoIterator<Item = (&'static str, Result<Figure, FigureError>)>,
    out: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, ReportError> {
    let mut files = Vec::new();
    for (stem, fig) in figs {
        let saved = fig
            .and_then(|f| f.save(&out.join(stem)))
            .map_err(|source| ReportError::Figure { stem, source })?;
        files.push(saved.png);
        files.push(saved.svg);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::Manifest;

    #[test]
    fn coincident_curves_are_named_in_the_legend() {
        let a = [0.0, 1.0, -1.0];
        let b = [0.0, 1.001, -1.0];
        let c = [0.0, 0.5, -1.0];
        let mut labels = vec!["MPC".to_string(), "MPC+DRC".into(), "PID".into()];
        mark_coincident(&mut labels, &[&a, &b, &c], 0.005);
        assert_eq!(labels, ["MPC", "MPC+DRC (= MPC here)", "PID"]);
    }

    #[test]
    fn simulated_scenarios_are_recognised_by_name_and_band() {
        let rec =
            TimeRecord::new(2000.0, 0.0, vec!["shaker".into()], vec![vec![0.0; 100]]).unwrap();
        let set = |scenario: &str, band: Option<[f64; 2]>| RunSet {
            manifest: Manifest {
                scenario: scenario.into(),
                controllers: vec!["open".into()],
                disturbance: "shaker".into(),
                output: "shaker".into(),
                actuators: vec![],
                u_max: 200.0,
                modes_hz: vec![16.0],
                excitation_hz: band,
                description: None,
            },
            runs: vec![("open".into(), rec.clone())],
        };
        assert_eq!(
            default_window(&set("pulse", Some([0.0, 1000.0]))),
            Some(super::super::figure_set::PULSE_WINDOW)
        );
        let sat = set("saturation", Some([6.0, 25.0]));
        assert_eq!(sweep_of(&sat).map(|c| (c.f0, c.f1)), Some((6.0, 25.0)));
        // A user's runs that only share the name are not taken for the simulated scenario.
        assert!(sweep_of(&set("saturation", Some([5.0, 30.0]))).is_none());
        assert_eq!(default_window(&set("pulse", None)), None);
    }
}
