//! Time-domain numbers of one signal: RMS, saturation (time at the limit, violations), and
//! statistics (of the observer output error, say). Conventions: module docs of [`super`].

use super::error::EvalError;

/// Relative tolerance on the actuator limit for saturation and violation counts.
pub const SAT_TOL: f64 = 1e-9;

/// Root mean square of `x`.
pub fn rms(x: &[f64]) -> Result<f64, EvalError> {
    if x.is_empty() {
        return Err(EvalError::Empty("RMS of an empty signal".into()));
    }
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// How an actuator signal used its limit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Saturation {
    /// Largest |u| (V).
    pub max_abs: f64,
    /// Time spent at the limit, seconds.
    pub time_s: f64,
    /// The same as a fraction of the record.
    pub fraction: f64,
    /// Samples beyond the limit (a constrained controller must have none).
    pub violations: usize,
}

/// Saturation statistics of one actuator signal sampled at `fs_hz`, limit `u_max` (> 0).
pub fn saturation(u: &[f64], u_max: f64, fs_hz: f64) -> Result<Saturation, EvalError> {
    if !(u_max > 0.0 && fs_hz > 0.0) {
        return Err(EvalError::BadSetting(format!(
            "actuator limit ({u_max}) and sample rate ({fs_hz}) must be > 0"
        )));
    }
    if u.is_empty() {
        return Err(EvalError::Empty("saturation of an empty signal".into()));
    }
    let at = u
        .iter()
        .filter(|v| v.abs() >= (1.0 - SAT_TOL) * u_max)
        .count();
    Ok(Saturation {
        max_abs: u.iter().fold(0.0, |m, v| m.max(v.abs())),
        time_s: at as f64 / fs_hz,
        fraction: at as f64 / u.len() as f64,
        violations: u
            .iter()
            .filter(|v| v.abs() > (1.0 + SAT_TOL) * u_max)
            .count(),
    })
}

/// Mean, standard deviation and largest magnitude of a signal (e.g. the observer output error).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    pub mean: f64,
    pub std: f64,
    pub max_abs: f64,
}

/// [`Stats`] of `x` (population standard deviation).
pub fn stats(x: &[f64]) -> Result<Stats, EvalError> {
    if x.is_empty() {
        return Err(EvalError::Empty("statistics of an empty signal".into()));
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    Ok(Stats {
        mean,
        std: var.sqrt(),
        max_abs: x.iter().fold(0.0, |m, v| m.max(v.abs())),
    })
}
