//! Which part of a record the time figures show: the windows of the paper's scenarios, the
//! scenario of `avc simulate` behind a run set, and the zoom of the estimation figure.

use crate::experiments::Scenario;
use crate::runs::RunSet;
use crate::signals::Chirp;
use avc_ident::record::TimeRecord;

/// Window of the pulse figures: the first pulse, its rising edge (0.5 s), its falling edge
/// (3.0 s) and the ringing after both, s.
pub const PULSE_WINDOW: (f64, f64) = (0.3, 5.0);
/// Window of the saturation figures: the whole 10 s event (the chirp crosses the first mode,
/// 16 Hz, at 5.3 s), s.
pub const SATURATION_WINDOW: (f64, f64) = (0.0, 10.0);

/// The scenario of `avc simulate` behind `set`: its manifest names one and states that
/// scenario's band as `excitation_hz` (so a user's recorded runs that only share a name are not
/// taken for it).
pub(super) fn simulated_scenario(set: &RunSet) -> Option<Scenario> {
    let fs = set.runs.first()?.1.fs_hz();
    let scenario: Scenario = set.manifest.scenario.parse().ok()?;
    (set.manifest.excitation_hz == Some(scenario.band_hz(fs))).then_some(scenario)
}

/// The linear sweep behind `set` when it holds a swept scenario of `avc simulate` (`chirp`,
/// `saturation`; [`simulated_scenario`]).
pub(super) fn sweep_of(set: &RunSet) -> Option<Chirp> {
    let fs = set.runs.first()?.1.fs_hz();
    simulated_scenario(set)?.chirp(fs, 1.0)
}

/// Window of the random scenario's time figures in `avc report`: one second, s.
pub const RANDOM_WINDOW: (f64, f64) = (10.0, 11.0);

/// The time window `avc report` shows when none is given: for the runs of an `avc simulate`
/// scenario the paper figures' window (pulse [`PULSE_WINDOW`], saturation
/// [`SATURATION_WINDOW`]), one second of the random test
/// ([`RANDOM_WINDOW`]) and the whole chirp; the whole record for other runs.
/// A window that starts after the shortest run ends (a short preview run) gives the whole
/// record instead.
pub fn default_window(set: &RunSet) -> Option<(f64, f64)> {
    use {PULSE_WINDOW, SATURATION_WINDOW};
    let window = match simulated_scenario(set)? {
        Scenario::Pulse => PULSE_WINDOW,
        Scenario::Saturation => SATURATION_WINDOW,
        Scenario::Random => RANDOM_WINDOW,
        Scenario::Chirp => return None,
    };
    let end = set
        .runs
        .iter()
        .map(|(_, r)| r.t0_s() + r.len() as f64 / r.fs_hz())
        .fold(f64::INFINITY, f64::min);
    (window.0 < end).then_some(window)
}

/// The zoom window of [`estimation_error_figure`] when none is given: four periods either side
/// of the moment a sweep crosses the first manifest mode inside its band (its centre without
/// one); without a sweep, 1 s from 0.1 s before the disturbance first reaches 1 % of its peak.
pub(super) fn estimate_zoom(set: &RunSet, rec: &TimeRecord) -> Option<(f64, f64)> {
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
