//! The truth model as the controller's own DAQ sees it at the control period `ts`: the actuator
//! commands held (ZOH) and delayed by the input and computation delays, the outputs sampled after
//! the output delay — the plant of the simulator ([`crate::sim`]) and of control-rate measurements
//! ([`super::measure::Rate::Control`]).
//!
//! A delay of `tau` is `floor(tau / ts)` whole samples plus a fraction in `[0, ts)`; the fraction
//! enters the delayed ZOH of the actuator columns (`ident::discretize::c2d_zoh_delayed`), the whole
//! samples are left to the caller (delay lines in the simulator, a rotation of a periodic record
//! in a measurement). The output delay is rounded to whole samples. What the structure does above
//! the Nyquist frequency `1 / (2 ts)` folds into the band here, after the anti-aliasing filter of
//! the signal chain: this model sees what aliases.

use super::config::RigConfig;
use avc_ident::discretize::c2d_zoh_delayed;
use avc_ident::lti::{LtiError, StateSpace};

/// The sampled truth and its whole-sample delays.
#[derive(Clone, Debug)]
pub struct SampledTruth {
    /// The continuous system ZOH-discretised at `ts`, the actuator columns with the fractional
    /// delay.
    pub plant: StateSpace,
    /// Whole samples of input plus computation delay on the actuators.
    pub input_delay: usize,
    /// Whole samples of output delay on every output.
    pub output_delay: usize,
}

/// A delay of `delay_s` as whole samples of `ts` and the remaining fraction (s, in `[0, ts)`).
fn split_delay(delay_s: f64, ts: f64) -> (usize, f64) {
    let whole = (delay_s / ts + 1e-9).floor();
    let fraction = (delay_s - whole * ts).max(0.0);
    if fraction < 1e-12 * ts {
        (whole as usize, 0.0)
    } else {
        (whole as usize, fraction.min(ts * (1.0 - 1e-12)))
    }
}

/// Sample `sys` (continuous, a model of `rig`) at `ts` with `rig`'s delays on the inputs
/// `actuators` (indices into `sys`'s inputs; the others, the shaker, are not delayed).
pub fn sampled_truth(
    rig: &RigConfig,
    sys: &StateSpace,
    ts: f64,
    actuators: &[usize],
) -> Result<SampledTruth, LtiError> {
    let (input_delay, fraction) = split_delay(rig.delay.input_s + rig.delay.computation_s, ts);
    Ok(SampledTruth {
        plant: c2d_zoh_delayed(sys, ts, fraction, actuators)?,
        input_delay,
        output_delay: (rig.delay.output_s / ts).round() as usize,
    })
}
