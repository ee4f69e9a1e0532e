//! `summary.json`, `summary.md` and `timing.json` of `avc paper`.
//!
//! [`Summary`] holds every number of the study that does not depend on the wall clock, each
//! rounded to 7 significant digits ([`sig`]) so that the file reads well and is stable; it is
//! written as pretty JSON in a fixed field order (`summary.json`, byte-identical on rerun).
//! `summary.md` renders the same numbers as tables and appends the measured times; `timing.json`
//! holds the times alone.
//!
//! **The paper's claims** ([`Claim`]) are each decided by a comparison of computed numbers, with
//! the thresholds below; the evidence string shows the numbers compared:
//! 1. MPC and MPC+DRC attenuate the first three modes: attenuation >= [`ATTENUATED_DB`] at each
//!    (random scenario, closed-loop FRF peaks; a mode the scenario does not excite has no
//!    attenuation and fails the claim);
//! 2. MPC+DRC attenuates more than MPC in the nominal band: its band RMS ratio over
//!    [`NOMINAL_BAND_HZ`] is smaller than the MPC's and below 1 (random scenario);
//! 3. PID leaves mode 2 nearly undamped (attenuation < [`NEARLY_UNDAMPED_DB`]) and is worse
//!    than the open loop somewhere above 400 Hz (an amplification band of more than 1 dB,
//!    [`crate::evaluate::AnalyzeSettings::amplification_db`], reaching above 400 Hz);
//! 4. in the saturation event the MPCs' commands stay within the limit (|u_cmd| <= u_max)
//!    while the clipped LQG, spending as long at the limit, attenuates less (larger output RMS
//!    ratio than either MPC).
//! 5. the closed-loop FRF measurements are coherent away from resonances and anti-resonances
//!    (paper Fig. 13): in the random scenario every controller's coherence exceeds
//!    [`COHERENCE_REQUIRED`] on every line [`crate::evaluate::away_lines`] keeps in 1–800 Hz
//!    ([`ControllerSummary::coherence_away`] has the numbers per band).

mod claims;
mod document;
mod markdown;
mod sections;
mod timing;

pub use claims::{claims, Claim, ATTENUATED_DB, NEARLY_UNDAMPED_DB};
pub use document::Summary;
pub use sections::{
    sig, BaselineSummary, ChannelFit, ControllerSummary, DesignSummary, IdentSummary, ModeDb,
    ModeMatch, Pole, ScenarioSummary, TruthMode, NOMINAL_BAND_HZ, SPILLOVER_ABOVE_HZ, WORST_BANDS,
};
pub use timing::{write_timing, LoopStepTime, StageTime, Timing};

use crate::paper::error::PaperError;
use avc_ident::fsio::write_atomic;
use std::path::{Path, PathBuf};

/// Write `summary.json` and `summary.md` into `out`.
pub fn write(summary: &Summary, timing: &Timing, out: &Path) -> Result<Vec<PathBuf>, PaperError> {
    let json = out.join("summary.json");
    let md = out.join("summary.md");
    write_atomic(&json, summary.to_json().as_bytes())?;
    write_atomic(&md, summary.to_markdown(timing).as_bytes())?;
    Ok(vec![json, md])
}
