//! What `avc tune` must satisfy and where it is judged ([`TuneSettings`]), and which design
//! models it tries ([`DesignBands`]).

use super::TuneError;
use crate::predict::Sampling;
use avc_ident::band::Band;
use serde::Serialize;

/// What a design must satisfy, and where it is judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuneSettings {
    /// How many of the plant FRF's lowest resonances are the modes maximised (the paper's three:
    /// the modes of its 0-250 Hz plant band).
    pub target_modes: usize,
    /// The band over which amplification is bounded (Hz; closed, of positive width).
    pub judged_hz: Band,
    /// Largest predicted amplification `|T| / |G_d|` allowed on any line of the judged band (dB).
    pub amplification_db: f64,
    /// Smallest return-difference margin `sigma_min(I - L)` allowed over the lines.
    pub margin: f64,
    /// How the FRFs were measured: by an analyser (continuous design models, the loop adds the
    /// hold) or at the control rate (design plants identified in discrete time at the design's
    /// period: what aliases is in them).
    pub sampling: Sampling,
    /// Which design-plant models the search tries ([`DesignBands`]).
    pub design_bands: DesignBands,
    /// Whether the search moves one output weight per design-plant mode (`false`: the paper's
    /// `Qbar = q C_aug' C_aug`).
    pub mode_weights: bool,
    /// Whether a design must also stay stable on the measured FRF with the modes perturbed
    /// ([`super::robust::ROBUST_CASES`]: damping halved, frequencies -5 / 0 / +5 %); the
    /// search then descends on from the nominal optimum and again from the start, and keeps the
    /// better robust design.
    pub robust: bool,
}

/// The design-plant models a search tries ([`super::models::DesignModels`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DesignBands {
    /// The target band only (the paper's 0-250 Hz model).
    Target,
    /// The whole measured band only.
    Whole,
    /// Both (the default).
    Both,
}

impl std::str::FromStr for DesignBands {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "target" => Ok(DesignBands::Target),
            "whole" => Ok(DesignBands::Whole),
            "both" => Ok(DesignBands::Both),
            _ => Err(format!(
                "unknown design band `{s}` (expected target, whole or both)"
            )),
        }
    }
}

impl Default for TuneSettings {
    /// The three lowest modes; at most +3 dB predicted over 5-800 Hz (3 dB below the 6 dB a design
    /// must keep on the bench, for what the prediction neglects: the modes above the Nyquist
    /// frequency that fold into the band through the anti-aliasing filter's skirt, which no FRF
    /// below it measures, and the noise); margin 0.5 (no line closer than half way to the critical
    /// point).
    fn default() -> Self {
        TuneSettings {
            target_modes: 3,
            judged_hz: Band::constant(5.0, 800.0),
            amplification_db: 3.0,
            margin: 0.5,
            sampling: Sampling::Analyser,
            design_bands: DesignBands::Both,
            mode_weights: true,
            robust: false,
        }
    }
}

impl TuneSettings {
    pub(super) fn check(&self) -> Result<(), TuneError> {
        let bad = |field, problem: String| Err(TuneError::BadSetting { field, problem });
        if self.target_modes == 0 {
            return bad("target_modes", "must be at least 1".into());
        }
        if self.judged_hz.is_open() || self.judged_hz.width() <= 0.0 {
            return bad(
                "judged_hz",
                format!(
                    "must be closed, of positive width, found {}",
                    self.judged_hz
                ),
            );
        }
        if !self.amplification_db.is_finite() {
            return bad("amplification_db", "must be finite".into());
        }
        if !(self.margin.is_finite() && (0.0..1.0).contains(&self.margin)) {
            return bad(
                "margin",
                format!("must lie in [0, 1), found {}", self.margin),
            );
        }
        Ok(())
    }
}
