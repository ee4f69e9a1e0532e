//! The evaluation of a run set as `avc analyze` writes it (RESULTS.json).

use super::coherence::{AwayCoherence, CoherenceSummary};
use super::gaps::FaultInterval;
use super::metrics::{Saturation, Stats};
use super::modes::ModeResult;
use avc_ident::band::Band;
use avc_ident::fsio::{write_atomic, WriteError};
use std::path::{Path, PathBuf};

/// Saturation statistics of one named actuator.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatorUse {
    pub actuator: String,
    #[serde(flatten)]
    pub saturation: Saturation,
}

/// A band where the closed loop amplifies: `[start_hz, end_hz]`, worst amplification in dB.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AmplificationBand {
    pub start_hz: f64,
    pub end_hz: f64,
    pub worst_db: f64,
}

/// The comparison of a run with the open-loop run (absent for the open run itself).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VersusOpen {
    /// Time-domain output RMS divided by the open run's.
    pub rms_ratio: f64,
    /// [`band_rms_ratio`] over [`Results::judged_band_hz`].
    pub band_rms_ratio: f64,
    /// [`judge_modes`] at the manifest's modes.
    pub modes: Vec<ModeResult>,
    /// [`amplification_bands`] above [`AnalyzeSettings::amplification_db`] within
    /// [`Results::judged_band_hz`].
    pub amplification_bands: Vec<AmplificationBand>,
}

/// The evaluation of one controller's run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    pub controller: String,
    /// Time-domain RMS of the output.
    pub output_rms: f64,
    pub actuators: Vec<ActuatorUse>,
    /// Statistics of [`OBSERVER_ERROR_CHANNEL`] when the run has it.
    pub observer_error: Option<Stats>,
    pub coherence: CoherenceSummary,
    /// [`coherence_away`]: the coherence away from resonances and anti-resonances, per band.
    pub coherence_away: Vec<AwayCoherence>,
    /// `None` for the open run and when the set has no open run.
    pub versus_open: Option<VersusOpen>,
    /// Samples the time-domain numbers left out: inside a fault interval or missing (`NaN`) in
    /// the output ([`super::gaps`]).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub excluded_samples: usize,
    /// Welch segments of the closed-loop FRF left out for a missing sample.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropped_segments: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The evaluation of a whole run set, deterministic (no timings, manifest order).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Results {
    /// [`RESULTS_FORMAT`]: the reader refuses other versions.
    pub format: String,
    pub scenario: String,
    pub disturbance: String,
    pub output: String,
    pub u_max: f64,
    pub fs_hz: f64,
    /// Welch settings of the closed-loop FRFs.
    pub nperseg: usize,
    pub noverlap: usize,
    pub df_hz: f64,
    /// Averages of the shortest run.
    pub averages: usize,
    /// The FRF band (first and last line), Hz.
    pub band_hz: Band,
    /// The band the disturbance excites (the manifest's `excitation_hz`), Hz.
    pub excitation_hz: Option<Band>,
    /// The band of the RMS ratio and the amplifying bands ([`judged_band`]), Hz.
    pub judged_band_hz: Band,
    /// The manifest's fault intervals (none: the key is left out).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultInterval>,
    pub runs: Vec<RunResult>,
}

/// The format tag of RESULTS.json (`format`, the first field).
pub const RESULTS_FORMAT: &str = "avc-analyze-results-1";

/// Write `results` as RESULTS.json (pretty JSON, trailing newline) at `path`, atomically.
pub fn write_results(results: &Results, path: &Path) -> Result<(), WriteError> {
    let mut json = serde_json::to_string_pretty(results).expect("the results serialise");
    json.push('\n');
    write_atomic(path, json.as_bytes())
}

/// Why a RESULTS.json cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ResultsReadError {
    #[error("{path}: cannot read: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Not JSON, or JSON of another shape than `avc analyze` writes.
    #[error(
        "{path}: not a RESULTS.json of `avc analyze` (expected an object with `format`, \
         `scenario`, `u_max`, `judged_band_hz` and `runs`, each with `controller`, `output_rms`, \
         `actuators`, `versus_open`): {source}"
    )]
    Schema {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// A RESULTS.json of another format version.
    #[error("{path}: RESULTS.json format `{found}`, this avc reads `{RESULTS_FORMAT}`")]
    Format { path: PathBuf, found: String },
}

/// Read a RESULTS.json written by `avc analyze`.
pub fn read_results(path: &Path) -> Result<Results, ResultsReadError> {
    let text = std::fs::read_to_string(path).map_err(|source| ResultsReadError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let schema = |source| ResultsReadError::Schema {
        path: path.to_path_buf(),
        source,
    };
    let value: serde_json::Value = serde_json::from_str(&text).map_err(schema)?;
    if let Some(found) = value.get("format").and_then(|f| f.as_str()) {
        if found != RESULTS_FORMAT {
            return Err(ResultsReadError::Format {
                path: path.to_path_buf(),
                found: found.to_string(),
            });
        }
    }
    serde_json::from_value(value).map_err(schema)
}
