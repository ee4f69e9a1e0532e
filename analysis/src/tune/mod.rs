//! `avc tune`: a repetitive-MPC design searched from measured FRFs only (a lab has no truth
//! model), judged by the closed loop [`crate::predict`] predicts from those FRFs.
//!
//! 1. **Models** ([`models`]): the resonances of the measured plant FRF are picked
//!    ([`models::resonances`]); the *target* modes are the lowest [`TuneSettings::target_modes`]
//!    of them (the paper's three, the modes of its 0–250 Hz plant band). The design plant is
//!    identified (McKelvey–Akçay–Ljung, continuous, `D = 0`, through
//!    [`crate::paper::stages::identify`]) on two bands: the target band (up to halfway to the
//!    next resonance: `2 n` states for its `n` resonances, the paper's model) and the whole
//!    measured band (`2 n` states for all its resonances or more, the lowest order whose fit is
//!    within 6 dB of the best up to 8 states more: [`models::whole_band_plant`]; the chain's
//!    dynamics and the modes folded by the sampling need states), so the design model can contain what
//!    the signal chain does to the phase up to the last mode; the disturbance generator is
//!    identified from the disturbance FRF the same way (paper section 3: 12 states).
//! 2. **Search** ([`search`]): coordinate descent, deterministic, over the settings that shape
//!    the loop — the prescribed degree of stability `gamma`, the input weight (a factor on the
//!    base `r_weight`), the observer's measurement weight `rf`, one output weight per design-plant
//!    mode ([`avc_control::modal_weights`]) — from the base configuration, for each design model
//!    and for each internal-model choice (`first-mode`, the paper's repetitive MPC, and `none`).
//!    Each sweep tries every value of one setting with the others fixed (the candidates of a
//!    sweep are evaluated in parallel) and keeps the best; when a full pass changes nothing, the
//!    pairs of gamma, the input weight and `rf` are swept together (a faster observer that
//!    breaks the waterbed bound alone can keep it with less gain), and it stops when those
//!    change nothing either.
//! 3. **Objective**: a design is *feasible* when the predicted loop is stable (generalised
//!    Nyquist), its return-difference margin `sigma_min(I - L)` is at least
//!    [`TuneSettings::margin`], and no line of the judged band amplifies by more than
//!    [`TuneSettings::amplification_db`]. Among feasible designs the largest smallest attenuation
//!    of the target modes wins (then the smaller FRF RMS ratio); among infeasible
//!    ones the smallest violation.
//!    With [`TuneSettings::robust`] a design that meets these bounds must also stay stable on
//!    the measured FRF with every mode's damping halved and the frequencies shifted by -5 / 0 /
//!    +5 % ([`robust`]: the shift computed from the whole-band model), the robust descent run
//!    on from the nominal optimum and from the start, the better kept; without it the best designs are still checked and the verdict
//!    reported ([`Evaluation::unstable_perturbed`]).
//! 4. **Reach** ([`Reach`]): each target mode the best design attenuates by less than
//!    [`REACH_DB`] is searched alone (the same descent from the best design, that mode's
//!    attenuation maximised under the same bounds, the observer's process noise on each target
//!    mode, [`Knobs::observer_weights`], searched too); a design found there that is better for all
//!    the target modes (the max-min objective has ridges a coordinate descent does not cross)
//!    starts a new main descent, at most twice. A mode even that cannot lift to
//!    [`REACH_DB`] is named out of reach of the bench; otherwise it was traded for the others.

pub mod models;
pub mod robust;
pub mod search;
pub mod settings;

pub use models::{resonances, DesignModels};
pub use search::{
    tune, Evaluation, Knobs, Reach, TuneProgress, TuneResult, Tuned, NO_INTERNAL_MODEL, REACH_DB,
};
pub use settings::{DesignBands, TuneSettings};

use crate::paper::stages::StageError;
use crate::predict::PredictError;
use avc_control::design::DesignError;
use avc_ident::band::BandError;
use avc_ident::frf::FrfError;

/// Why a tuning cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// A setting is out of range.
    #[error("tune setting `{field}`: {problem}")]
    BadSetting {
        field: &'static str,
        problem: String,
    },
    /// The plant FRF stops below the judged band: what the controller does above it (spillover
    /// into modes the FRF does not show) cannot be predicted.
    #[error(
        "the plant FRF ends at {plant_hz} Hz, below the judged band's {judged_hz} Hz: spillover \
         above its last line cannot be predicted (measure the plant to {judged_hz} Hz, or judge \
         a narrower band with --judged)"
    )]
    BandNotMeasured { plant_hz: f64, judged_hz: f64 },
    /// The plant FRF shows no resonance in a band the search needs.
    #[error("the plant FRF has no resonance in {lo}..{hi} Hz (nothing to attenuate)")]
    NoResonance { lo: f64, hi: f64 },
    /// An FRF ends below the lowest line a design model is fitted from.
    #[error("the band of a design model's fit: {0}")]
    Band(#[from] BandError),
    /// An FRF lacks what the design needs, or is malformed.
    #[error("{0}")]
    Frf(#[from] FrfError),
    /// Identification of a design model failed.
    #[error("{0}")]
    Stage(#[from] StageError),
    /// The base design cannot be made at all.
    #[error("base design: {0}")]
    Design(#[from] DesignError),
    /// The measured loop cannot be formed (channels, grids).
    #[error("{0}")]
    Predict(#[from] PredictError),
    /// No candidate gave a design whose loop could be predicted.
    #[error("no feasible design: every candidate failed ({0})")]
    NoDesign(String),
    /// Designs were made, but none meets the bounds.
    #[error(
        "no feasible design: the best ({internal_model}) predicts {worst_db:+.1} dB at {worst_hz:.1} Hz, \
         margin {margin:.3}, {stability} (bounds: +{max_db} dB, margin {min_margin}); relax \
         --max-amplification-db or --margin"
    )]
    Infeasible {
        internal_model: String,
        worst_db: f64,
        worst_hz: f64,
        margin: f64,
        stability: &'static str,
        max_db: f64,
        min_margin: f64,
    },
}
