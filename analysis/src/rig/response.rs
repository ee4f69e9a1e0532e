//! Exact steady-state response of a continuous system to periodic band-limited inputs (and of a
//! discrete one to periodic sequences at its rate).
//!
//! An `n`-sample periodic sequence `u[k]` at rate `fs` is the sample sequence of exactly one
//! continuous periodic signal without content above `fs/2`: `u(t) = sum_m U_m e^{j w_m t}` with the
//! DFT coefficients `U_m` and `w_m = 2 pi m fs / n` (the Nyquist term as its real part
//! `cos(pi fs t)`). A stable continuous LTI system driven by it has the periodic steady state
//! `y(t) = sum_m G(j w_m) e^{-j w_m tau} U_m e^{j w_m t}`; its samples are `irfft(G X)`. No time
//! stepping, no hold, no aliasing: the sampled FRF of input to output is the continuous `G(j w)`
//! itself. (A zero-order-held drive would instead give the ZOH-discretised FRF, 2.4 dB and 70 degrees
//! off at 800 Hz for a 2048 Hz hold.) At DC and Nyquist the sampled response is the real part of
//! `G X`, which is what the inverse real FFT keeps.

use avc_ident::lti::{Domain, LtiError, StateSpace};
use num_complex::Complex64;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Samples of the steady-state outputs (one `Vec` per output of `sys`) for the input sample
/// sequences `inputs` (one per input of `sys`, all of length `n`, periodic), delayed by `delay_s`.
///
/// A discrete `sys` whose sample time is `1 / fs` gives the periodic steady state of the
/// difference equation the same way (`G(e^{j w / fs})` per bin: the samples a controller's own
/// DAQ sees, hold and aliasing included in `sys`); a delay of whole samples is then exact.
///
/// Fails if `sys` is discrete at another rate, or if `inputs` does not match it.
pub fn periodic_response(
    sys: &StateSpace,
    inputs: &[Vec<f64>],
    fs: f64,
    delay_s: f64,
) -> Result<Vec<Vec<f64>>, LtiError> {
    if let Domain::Discrete { ts } = sys.domain() {
        if (ts * fs - 1.0).abs() > 1e-9 {
            return Err(LtiError::WrongDomain {
                operation: "periodic_response",
                needed: "continuous, or discrete at the record's rate",
            });
        }
    }
    let n = inputs.first().map_or(0, Vec::len);
    if inputs.len() != sys.ninputs() || inputs.iter().any(|u| u.len() != n) {
        return Err(LtiError::Dimension {
            field: "inputs",
            expected: format!("{} sequences of equal length", sys.ninputs()),
            found: format!("{} sequences", inputs.len()),
        });
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(n);
    let inverse = planner.plan_fft_inverse(n);
    let bins = n / 2 + 1;
    let spectra: Vec<Vec<Complex64>> = inputs
        .iter()
        .map(|u| {
            let mut buf = u.clone();
            let mut spec = forward.make_output_vec();
            forward
                .process(&mut buf, &mut spec)
                .expect("buffer lengths from the plan");
            spec
        })
        .collect();
    let freqs: Vec<f64> = (0..bins).map(|m| m as f64 * fs / n as f64).collect();
    let g = sys.freqresp(&freqs)?;
    let mut outputs = Vec::with_capacity(sys.noutputs());
    for i in 0..sys.noutputs() {
        let mut y: Vec<Complex64> = (0..bins)
            .map(|m| {
                let lag = Complex64::from_polar(1.0, -2.0 * PI * freqs[m] * delay_s);
                let s: Complex64 = (0..sys.ninputs())
                    .map(|j| g[m][(i, j)] * spectra[j][m])
                    .sum();
                s * lag / n as f64
            })
            .collect();
        y[0].im = 0.0;
        if n % 2 == 0 {
            y[bins - 1].im = 0.0;
        }
        let mut out = inverse.make_output_vec();
        inverse
            .process(&mut y, &mut out)
            .expect("DC and Nyquist bins are real");
        outputs.push(out);
    }
    Ok(outputs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// First-order lag 1/(s/a + 1) driven by a cosine on a DFT bin: the steady state is the cosine
    /// scaled and shifted by G(j w), delayed by tau.
    #[test]
    fn a_tone_comes_out_scaled_shifted_and_delayed() {
        let a = 2.0 * PI * 50.0;
        let sys = StateSpace::with_default_names(
            Domain::Continuous,
            Mat::from_fn(1, 1, |_, _| -a),
            Mat::from_fn(1, 1, |_, _| a),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::zeros(1, 1),
        )
        .unwrap();
        let (n, fs, m, tau) = (1000, 1000.0, 37, 1.3e-3);
        let w = 2.0 * PI * m as f64 * fs / n as f64;
        let u: Vec<f64> = (0..n).map(|k| (w * k as f64 / fs).cos()).collect();
        let y = periodic_response(&sys, &[u], fs, tau).unwrap();
        let g = Complex64::new(1.0, 0.0) / Complex64::new(1.0, w / a);
        for k in [0, 1, 17, 999] {
            let t = k as f64 / fs - tau;
            let want = g.norm() * (w * t + g.arg()).cos();
            assert!(
                (y[0][k] - want).abs() < 1e-12,
                "sample {k}: {} vs {want}",
                y[0][k]
            );
        }
    }
}
