//! The numbers that decide a controller comparison (paper Section 4): attenuation per mode from
//! closed- vs open-loop FRFs, broadband RMS ratios, time in saturation, constraint violations and
//! observer error statistics.
//!
//! Conventions: an *attenuation* is reported in dB as `20 log10(open / closed)`, so a positive
//! number is a reduction and a negative one an amplification. RMS is the root mean square of the
//! samples (no mean removal). A sample is *in saturation* when `|u| >= (1 - SAT_TOL) u_max`, and a
//! *violation* when `|u| > (1 + SAT_TOL) u_max`.
//!
//! [`evaluate_runs`] applies all of these to a whole runs directory ([`RunSet`]): the closed-loop
//! FRF disturbance -> output of every run is a Welch H1 estimate (periodic Hann, overlap 2/3,
//! constant detrend, one-sided density spectra as in `avc frf`), and the open run is the reference.
//!
//! **Only where the disturbance excites.** A closed/open FRF ratio at a frequency the disturbance
//! does not drive is a ratio of two noise estimates (the saturation chirp, 6–25 Hz, says nothing
//! about the 77 Hz mode). So [`evaluate_runs`] reports a mode's attenuation only for an *excited*
//! mode ([`mode_excited`]: inside the manifest's `excitation_hz`, or, for runs whose manifest
//! does not state the band, with a median open-loop coherence of at least
//! [`MIN_MODE_COHERENCE`] over the mode's window) and computes the band RMS ratio and the
//! amplifying bands over the excitation band ([`judged_band`]).

mod bands;
mod coherence;
mod error;
mod gaps;
mod metrics;
mod modes;
mod results;
mod run_set;
mod settings;
#[cfg(test)]
mod tests;

pub use crate::runs::{OBSERVER_ERROR_CHANNEL, OPEN_LOOP};
pub use bands::{amplification_bands, band_rms_ratio, judged_band};
pub use coherence::{
    away_lines, coherence_away, AwayCoherence, CoherenceSummary, AWAY_BANDS_HZ, AWAY_GUARD_LINES,
    AWAY_LEVEL_DB, AWAY_WINDOW, AWAY_WINDOW_MIN_HZ, COHERENCE_REQUIRED,
};
pub use error::EvalError;
pub use gaps::{fault_intervals, judged, outside_faults, FaultInterval};
pub use metrics::{rms, saturation, stats, Saturation, Stats, SAT_TOL};
pub use modes::{
    attenuation_per_mode, judge_modes, mode_basins, mode_excited, ModeAttenuation, ModeResult,
    BAND_EDGE_GUARD, MIN_MODE_COHERENCE,
};
pub use results::{
    read_results, write_results, ActuatorUse, AmplificationBand, Results, ResultsReadError,
    RunResult, VersusOpen, RESULTS_FORMAT,
};
pub use run_set::{closed_loop_frfs, controller_frfs, evaluate, evaluate_runs, Evaluation};
pub use settings::{auto_nperseg, welch_plan, AnalyzeSettings, MIN_AVERAGES};
