//! Imperfect runs (issue 17): the fault intervals a manifest lists and the missing (`NaN`)
//! samples of a recorded or faulted run. The time-domain numbers (output RMS, actuator use,
//! observer error) are taken over the *judged* samples: outside every fault interval and with
//! the channel itself present; the Welch segments holding a missing sample are left out of the
//! FRFs ([`avc_ident::spectral::Welch::cross_spectra`]).

use super::error::EvalError;
use crate::runs::Manifest;
use crate::sim::Fault;
use avc_ident::record::TimeRecord;

/// A fault of the manifest and its interval in seconds (`end_s` may be infinite).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaultInterval {
    /// The fault as the manifest writes it (`KIND@START+DURATION`).
    pub fault: String,
    pub start_s: f64,
    pub end_s: f64,
}

/// The intervals of the manifest's faults, in its order.
pub fn fault_intervals(manifest: &Manifest) -> Result<Vec<FaultInterval>, EvalError> {
    manifest
        .faults
        .iter()
        .map(|text| {
            let f: Fault = text
                .parse()
                .map_err(|e| EvalError::BadSetting(format!("manifest: {e}")))?;
            Ok(FaultInterval {
                fault: text.clone(),
                start_s: f.start_s,
                end_s: f.start_s + f.duration_s,
            })
        })
        .collect()
}

/// Which samples of `rec` lie outside every interval (time `t0 + i / fs`).
pub fn outside_faults(rec: &TimeRecord, intervals: &[FaultInterval]) -> Vec<bool> {
    let (t0, fs) = (rec.t0_s(), rec.fs_hz());
    (0..rec.len())
        .map(|i| {
            let t = t0 + i as f64 / fs;
            !intervals.iter().any(|f| f.start_s <= t && t < f.end_s)
        })
        .collect()
}

/// The samples of `x` where `keep` holds and `x` is finite.
pub fn judged(x: &[f64], keep: &[bool]) -> Vec<f64> {
    x.iter()
        .zip(keep)
        .filter(|(v, k)| **k && v.is_finite())
        .map(|(v, _)| *v)
        .collect()
}
