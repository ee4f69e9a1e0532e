//! `timing.json`: the wall-clock numbers of the study (the only non-deterministic output).

use crate::paper::error::PaperError;
use avc_ident::fsio::write_atomic;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Wall time of one stage, s.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

/// Mean wall time of one closed-loop step of one run (plant, noise and controller), µs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopStepTime {
    pub scenario: String,
    pub controller: String,
    pub steps: usize,
    pub mean_us: f64,
}

/// What `timing.json` holds: the only wall-clock numbers of the study.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    pub stages: Vec<StageTime>,
    pub loop_steps: Vec<LoopStepTime>,
}

/// Write `timing.json` into `out`.
pub fn write_timing(timing: &Timing, out: &Path) -> Result<PathBuf, PaperError> {
    let path = out.join("timing.json");
    let mut s = serde_json::to_string_pretty(timing).expect("the timing serialises");
    s.push('\n');
    write_atomic(&path, s.as_bytes())?;
    Ok(path)
}
