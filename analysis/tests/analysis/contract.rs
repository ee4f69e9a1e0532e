//! The `Controller` contract (`avc_control::testing::check_controller`) on the controllers of
//! this crate: the simulator's open loop and every controller of the experiments as the bench
//! runs it (scaled from design units to actuator volts; the baselines with fixed settings).

use crate::experiments::context_with;
use avc_analysis::experiments::{BaselineSettings, ControllerKind};
use avc_analysis::sim::OpenLoop;
use avc_control::pid::PidSettings;
use avc_control::testing::check_controller;

fn measurement(k: usize, _output: usize) -> f64 {
    2e-3 * (2.0 * std::f64::consts::PI * 16.0 * k as f64 * 5e-4).sin()
}

#[test]
fn every_controller_keeps_the_contract() {
    check_controller(
        "open loop",
        &mut OpenLoop::new(2, 1, 5e-4),
        200,
        measurement,
    )
    .unwrap();
    let mut pid = PidSettings::reference_default();
    for c in &mut pid.channels {
        c.u_max = 2.0; // design units of the rig design: DAQ volts
    }
    let ctx = context_with(&BaselineSettings {
        pid: Some(pid.clone()),
        lqg_output_weight: Some(1e6),
    });
    for kind in ControllerKind::ALL {
        let mut c = ctx.controller(kind).unwrap();
        check_controller(kind.name(), c.as_mut(), 1000, measurement).unwrap();
    }
}
