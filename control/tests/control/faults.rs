//! Faults in the measurement (issue 17) on every controller of the crate: the contract
//! (`check_controller`: every command finite, `reset` reproducible, no allocation in `step`)
//! holds through NaN dropouts, an infinite sample, a frozen sensor and a spike, and a long gap
//! ramps every command to zero.

use crate::contract::{all_controllers, measurement};
use avc_control::testing::check_controller;

/// [`measurement`] with a 50-sample NaN dropout from step 200, `+inf` at 350, the value of
/// step 399 frozen over steps 400..600, a 10 m/s spike at 700 and a 1-sample dropout at 800.
fn faulty(k: usize, output: usize) -> f64 {
    match k {
        200..250 | 800 => f64::NAN,
        350 => f64::INFINITY,
        400..600 => measurement(399, output),
        700 => 10.0,
        _ => measurement(k, output),
    }
}

#[test]
fn the_contract_holds_through_faulty_measurements() {
    for (name, mut c) in all_controllers() {
        check_controller(&name, c.as_mut(), 1200, faulty).unwrap();
    }
}

/// 2 s without a finite sample (far beyond the default short gap of 0.1 s and ramp of 0.1 s
/// at 2 kHz): every command is exactly 0 at the end of the gap, and the controller takes over
/// again after it without a NaN.
#[test]
fn a_long_gap_ramps_every_command_to_zero() {
    for (name, mut c) in all_controllers() {
        c.reset();
        let (p, m) = (c.noutputs(), c.ninputs());
        let mut y = vec![0.0; p];
        let mut u = vec![0.0; m];
        for k in 0..6000 {
            y.fill(if (1000..5000).contains(&k) {
                f64::NAN
            } else {
                measurement(k, 0)
            });
            c.step(&y, &mut u);
            assert!(u.iter().all(|v| v.is_finite()), "{name}: step {k}: {u:?}");
            if k == 4999 {
                assert!(u.iter().all(|v| *v == 0.0), "{name}: end of the gap: {u:?}");
            }
        }
        assert!(
            u.iter().any(|v| *v != 0.0),
            "{name}: no command after the gap"
        );
    }
}
