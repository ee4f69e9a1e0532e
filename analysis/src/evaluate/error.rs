//! Why an evaluation cannot be done.

use avc_ident::spectral::SpectralError;

/// Why an evaluation cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// An FRF lacks the requested channel pair.
    #[error("FRF `{which}` has no channel {output}/{input}")]
    MissingChannel {
        which: &'static str,
        output: String,
        input: String,
    },
    /// The FRF has no line inside the window around a mode.
    #[error("FRF `{which}` has no line within {lo:.3}..{hi:.3} Hz (mode at {freq_hz:.3} Hz)")]
    NoLinesNearMode {
        which: &'static str,
        freq_hz: f64,
        lo: f64,
        hi: f64,
    },
    /// An empty signal, band or window.
    #[error("{0}")]
    Empty(String),
    /// A non-positive actuator limit or sample rate.
    #[error("{0}")]
    BadSetting(String),
    /// A run lacks a channel the manifest names.
    #[error("run `{controller}` has no channel `{channel}`")]
    MissingRunChannel { controller: String, channel: String },
    /// The FRF of one run cannot be estimated (record too short for the segment, ...).
    #[error("run `{controller}`: closed-loop FRF: {source}")]
    Spectral {
        controller: String,
        #[source]
        source: SpectralError,
    },
}
