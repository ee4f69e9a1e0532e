//! The curves of a run set: which runs, their legend labels and fixed styles, the samples of a
//! channel inside a time window, and curves that coincide named in the legend.

use crate::figures::{Curve, Style};
use crate::runs::RunSet;
use avc_ident::record::TimeRecord;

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
pub(super) fn unit_label(channel: &str, what: &str) -> String {
    match channel {
        "ldv" => format!("{what} ldv (m/s)"),
        "shaker" => format!("{what} shaker (N)"),
        c if c.starts_with("piezo") => format!("{what} {c} (V)"),
        c => format!("{what} {c}"),
    }
}

/// `(time, values)` of a channel inside the window, `None` when absent or all NaN.
pub(super) fn windowed(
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
pub(super) fn selected<'a>(
    set: &'a RunSet,
    controllers: &[&str],
) -> Vec<(usize, &'a str, &'a TimeRecord)> {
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
pub(super) fn mark_coincident(labels: &mut [String], values: &[&[f64]], tol: f64) {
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
pub(super) struct Traces {
    pub(super) labels: Vec<String>,
    pub(super) styles: Vec<Style>,
    pub(super) data: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Traces {
    pub(super) fn collect(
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

    pub(super) fn curves(&self) -> Vec<Curve<'_>> {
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

/// A named, styled curve `(x, y)` of a figure being built.
pub(super) type Owned = (String, Style, (Vec<f64>, Vec<f64>));

pub(super) fn curves(v: &[Owned]) -> Vec<Curve<'_>> {
    v.iter()
        .map(|(name, style, (x, y))| Curve {
            name,
            style: *style,
            x,
            y,
        })
        .collect()
}
