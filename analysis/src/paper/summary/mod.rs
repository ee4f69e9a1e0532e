//! `summary.json`, `summary.md` and `timing.json` of `avc paper`.
//!
//! [`Summary`] holds every number of the study that does not depend on the wall clock, each
//! rounded to 7 significant digits ([`sig`]) so that the file reads well and is stable; it is
//! written as pretty JSON in a fixed field order (`summary.json`, byte-identical on rerun).
//! `summary.md` renders the same numbers as tables; `timing.json` holds the wall times alone
//! (not committed: `reports/paper/timing.json` is ignored by git, the CLI prints the times).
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
//!    ([`ControllerSummary::coherence_away`] has the numbers per band);
//! 6. MPC beats PID at the fundamental: a larger attenuation of mode 1 in the pulse test;
//! 7. MPC beats PID at the higher frequencies: in the chirp test, the MPC's and the MPC+DRC's
//!    FRF RMS ratio over [`UPPER_BAND_HZ`] is below the PID's;
//! 8. the MPCs' efforts stay below [`CHIRP_EFFORT_V`] at the actuator in the chirp test;
//! 9. the Laguerre parameterisation needs [`FEWER_VARIABLES_PCT`] % fewer decision variables
//!    than the conventional `N m` moves;
//! 10. the MPCs' closed-loop coherence is close to one (smallest >= [`CLOSE_TO_ONE`]) over
//!     [`FIRST_MODE_ZOOM_HZ`] and the PID's is lower (Fig. 13's subplot);
//! 11. the MPC acts at the first two modes: the two largest peaks of its controller FRF in the
//!     nominal band lie within [`PEAK_AT_MODE`] of modes 1 and 2 (Fig. 14);
//! 12. the MPCs attenuate beyond the plant model's band: FRF RMS ratio over
//!     [`BEYOND_MODEL_BAND_HZ`] below 1 (random).
//!
//! Where this run departs from the paper's setting, a claim says what the paper's own setting
//! gives ([`Claim::paper_setting`]): the saturation claim holds for the MPC with the rollout
//! remedy, and the MPC with the paper's saturation handling (`mpc-paper`) is reported beside it.
//! `summary.md` also states the worst amplification of every controller in every scenario.

mod claims;
mod comparison;
mod document;
mod markdown;
mod sections;
mod timing;

pub use claims::{
    claims, Claim, ATTENUATED_DB, CHIRP_EFFORT_V, CLOSE_TO_ONE, FEWER_VARIABLES_PCT,
    NEARLY_UNDAMPED_DB, PEAK_AT_MODE,
};
pub use comparison::DesignComparison;
pub use document::Summary;
pub use sections::{
    sig, BaselineSummary, ChannelFit, ControllerSummary, DesignSummary, IdentSummary, ModeDb,
    ModeMatch, Pole, ScenarioSummary, TruthMode, BEYOND_MODEL_BAND_HZ, FIRST_MODE_ZOOM_HZ,
    NOMINAL_BAND_HZ, SPILLOVER_ABOVE_HZ, UPPER_BAND_HZ, WORST_BANDS,
};
pub use timing::{write_timing, LoopStepTime, StageTime, Timing};

use crate::paper::error::PaperError;
use avc_ident::fsio::write_atomic;
use std::path::{Path, PathBuf};

/// Write `summary.json` and `summary.md` into `out`.
pub fn write(summary: &Summary, out: &Path) -> Result<Vec<PathBuf>, PaperError> {
    let json = out.join("summary.json");
    let md = out.join("summary.md");
    write_atomic(&json, summary.to_json().as_bytes())?;
    write_atomic(&md, summary.to_markdown().as_bytes())?;
    Ok(vec![json, md])
}
