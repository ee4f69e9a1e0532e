//! The `Controller` contract (`avc_control::testing::check_controller`: shapes, `reset`
//! reproducible to the bit, no heap allocation in `step`) on every controller of this crate:
//! the repetitive MPC (with and without DRC, both saturation handlings, a longer constraint
//! horizon), the PID and the LQG in both estimate forms. The analysis crate runs it on its own
//! (open loop, the scaled controllers of the experiments).

use crate::mpc_common::loop_sim::*;
use avc_control::controller::Controller;
use avc_control::design::DesignConfig;
use avc_control::lqg::{EstimateForm, Lqg, LqgSettings};
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions, SaturationHandling};
use avc_control::pid::{Pid, PidSettings};
use avc_control::testing::check_controller;
use faer::Mat;

/// A measurement that drives the constraints: a 16 Hz sine of 1e-2 m/s plus a step.
pub fn measurement(k: usize, _output: usize) -> f64 {
    1e-2 * (2.0 * std::f64::consts::PI * 16.0 * k as f64 * 5e-4).sin()
        + if k > 300 { 5e-3 } else { 0.0 }
}

/// Every controller of the crate, named: the MPC variants, the PID, the LQG in both forms.
pub fn all_controllers() -> Vec<(String, Box<dyn Controller>)> {
    let mut controllers: Vec<(String, Box<dyn Controller>)> = Vec::new();
    for (nc, drc, saturation) in [
        (1, false, SaturationHandling::Rollout),
        (1, true, SaturationHandling::Rollout),
        (1, false, SaturationHandling::Paper),
        (3, true, SaturationHandling::Rollout),
    ] {
        let mut config = DesignConfig::default();
        config.constraints.horizon = nc;
        let d = full_design(&config);
        let opts = RuntimeOptions {
            drc,
            saturation,
            ..RuntimeOptions::from_design(&d)
        };
        controllers.push((
            format!("MPC Nc={nc} drc={drc} {saturation:?}"),
            Box::new(RepetitiveMpc::new(&d, opts).unwrap()),
        ));
    }
    controllers.push((
        "PID".into(),
        Box::new(Pid::new(PidSettings::reference_default()).unwrap()),
    ));
    let mut rolled_off = PidSettings::reference_default();
    for c in &mut rolled_off.channels {
        c.rolloff_hz = Some(150.0);
    }
    controllers.push((
        "PID with roll-off".into(),
        Box::new(Pid::new(rolled_off).unwrap()),
    ));
    let d = full_design(&DesignConfig::default());
    for form in [EstimateForm::Current, EstimateForm::Predicted] {
        let (m, p, r) = (
            d.plant.sys.ninputs(),
            d.plant.sys.noutputs(),
            d.plant.h.ncols(),
        );
        let settings = LqgSettings {
            output_weight: Mat::<f64>::identity(p, p) * faer::Scale(1e6),
            input_weight: Mat::<f64>::identity(m, m),
            process_noise: Mat::<f64>::identity(r, r),
            measurement_noise: Mat::<f64>::identity(p, p) * faer::Scale(1e-6),
            u_max: vec![200.0; m],
            form,
            measurement: Default::default(),
        };
        controllers.push((
            format!("LQG {form:?}"),
            Box::new(Lqg::new(&d.plant.sys, &d.plant.h, &settings).unwrap()),
        ));
    }
    controllers
}

#[test]
fn every_controller_keeps_the_contract() {
    for (name, mut c) in all_controllers() {
        check_controller(&name, c.as_mut(), 1000, measurement).unwrap();
    }
}
