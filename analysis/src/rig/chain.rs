//! The rig's linear signal chain around the beam: what a real bench puts between the
//! real-time processor and the structure, and that the structural model alone lacks.
//!
//! In signal order (each element from [`RigConfig`]; every one is part of the truth model, so the
//! measurement experiments and the closed-loop simulation see the same bench):
//! 1. **piezo amplifier**: a first-order pole at `amplifier.bandwidth_hz` on every patch input,
//!    `V_patch(s) / V_cmd(s) = g / (1 + s / w_a)` (the gain `g` stays in the beam's input matrix);
//!    its slew rate is a nonlinearity and acts in the simulator ([`crate::sim`]);
//! 2. the beam ([`super::truth`]);
//! 3. **vibrometer decoder**: a second-order Butterworth low-pass at `sensors.ldv_lowpass_hz` on
//!    `ldv` (its measuring range is a clip in the simulator);
//! 4. **anti-aliasing filter**: an `anti_aliasing.order` Butterworth low-pass at
//!    `anti_aliasing.cutoff_hz` on every sensor channel (`ldv`, `force`, `acc`).
//!
//! The Butterworth filters are cascades of unity-DC-gain sections in controllable canonical form:
//! `w^2 / (s^2 + 2 sin(theta_k) w s + w^2)` for the pole pairs at angles
//! `theta_k = (2k - 1) pi / (2n)` from the imaginary axis, and `w / (s + w)` for the real pole of
//! an odd order. Delays (transport and computation) are not rational: the measurement applies
//! them exactly in the frequency domain, the simulator by the delayed ZOH
//! ([`avc_ident::discretize::c2d_zoh_delayed`]).

use super::config::RigConfig;
use avc_ident::connect::{append, series, ConnectError};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;
use std::f64::consts::PI;

/// A SISO low-pass as a continuous state-space with channel names `input` -> `output`.
fn section(poly: &[f64], input: &str, output: &str) -> StateSpace {
    // poly = [a0, a1, ...] of s^n + a_{n-1} s^{n-1} + ... + a0, numerator a0 (unity DC gain)
    let n = poly.len();
    let a = Mat::from_fn(n, n, |i, j| {
        if i + 1 < n {
            if j == i + 1 {
                1.0
            } else {
                0.0
            }
        } else {
            -poly[j]
        }
    });
    let b = Mat::from_fn(n, 1, |i, _| if i + 1 == n { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, n, |_, j| if j == 0 { poly[0] } else { 0.0 });
    StateSpace::new(
        Domain::Continuous,
        a,
        b,
        c,
        Mat::zeros(1, 1),
        vec![input.into()],
        vec![output.into()],
    )
    .expect("a finite low-pass section is a valid model")
}

/// A pass-through of one channel (no states, `D = 1`).
fn wire(name: &str) -> StateSpace {
    StateSpace::new(
        Domain::Continuous,
        Mat::zeros(0, 0),
        Mat::zeros(0, 1),
        Mat::zeros(1, 0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        vec![name.into()],
        vec![name.into()],
    )
    .expect("a wire is a valid model")
}

/// The Butterworth low-pass of `order` at `cutoff_hz` on the channel `name` (module docs);
/// a wire for an infinite cut-off.
pub fn butterworth(order: usize, cutoff_hz: f64, name: &str) -> Result<StateSpace, ConnectError> {
    if cutoff_hz == f64::INFINITY || order == 0 {
        return Ok(wire(name));
    }
    let w = 2.0 * PI * cutoff_hz;
    let mut sections = Vec::new();
    for k in 1..=order / 2 {
        let theta = (2 * k - 1) as f64 * PI / (2 * order) as f64;
        sections.push(section(&[w * w, 2.0 * theta.sin() * w], name, name));
    }
    if order % 2 == 1 {
        sections.push(section(&[w], name, name));
    }
    let mut filter = sections.remove(0);
    for s in &sections {
        filter = series(&filter, s)?;
    }
    Ok(filter)
}

/// The structural model `beam` (continuous; inputs patches then `shaker`, outputs `ldv`, `force`,
/// `acc`) inside the signal chain of `config` (module documentation). Channel names are kept.
pub fn with_signal_chain(
    beam: &StateSpace,
    config: &RigConfig,
) -> Result<StateSpace, ConnectError> {
    let amp = &config.amplifier;
    let front: Vec<StateSpace> = beam
        .inputs()
        .iter()
        .map(|name| {
            if config.patches.iter().any(|p| &p.name == name) {
                butterworth(1, amp.bandwidth_hz, name)
            } else {
                Ok(wire(name))
            }
        })
        .collect::<Result<_, _>>()?;
    let aa = &config.anti_aliasing;
    let back: Vec<StateSpace> = beam
        .outputs()
        .iter()
        .map(|name| {
            let mut f = if aa.enabled {
                butterworth(aa.order, aa.cutoff_hz, name)?
            } else {
                wire(name)
            };
            if name == super::channels::LDV {
                f = series(&butterworth(2, config.sensors.ldv_lowpass_hz, name)?, &f)?;
            }
            Ok(f)
        })
        .collect::<Result<_, ConnectError>>()?;
    series(&series(&append(&front)?, beam)?, &append(&back)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn butterworth_is_minus_three_db_at_cutoff_and_rolls_off_by_its_order() {
        for order in 1..=6 {
            let f = butterworth(order, 800.0, "y").unwrap();
            assert_eq!(f.nstates(), order);
            let h = f.freqresp(&[0.0, 800.0, 8000.0]).unwrap();
            assert!(
                (h[0][(0, 0)].norm() - 1.0).abs() < 1e-9,
                "order {order}: {:?}",
                h[0][(0, 0)]
            );
            assert!(
                (h[1][(0, 0)].norm() - 0.5f64.sqrt()).abs() < 1e-9,
                "order {order}"
            );
            // |H|^2 = 1 / (1 + (f/fc)^(2n))
            let want = 1.0 / (1.0 + 10f64.powi(2 * order as i32)).sqrt();
            assert!(
                (h[2][(0, 0)].norm() / want - 1.0).abs() < 1e-9,
                "order {order}"
            );
        }
        // a fourth order at 800 Hz: -31 dB at the 1944 Hz mode that aliases to 56 Hz at 2 kHz
        let f = butterworth(4, 800.0, "y").unwrap();
        let h = f.freqresp(&[1944.0]).unwrap()[0][(0, 0)].norm();
        assert!(
            (20.0 * h.log10() + 30.9).abs() < 0.2,
            "{}",
            20.0 * h.log10()
        );
    }

    #[test]
    fn an_infinite_cutoff_is_a_wire() {
        let f = butterworth(4, f64::INFINITY, "y").unwrap();
        assert_eq!(f.nstates(), 0);
    }
}
