//! The controller step allocates nothing on the heap (a counting global allocator).

use crate::mpc_common::loop_sim::*;
use avc_control::controller::Controller;
use avc_control::design::DesignConfig;
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions};
use avc_control::testing::{allocations_in, counting_is_installed};

#[test]
fn step_allocates_nothing() {
    for (name, amp, nc) in [
        ("osc103.86", 30.0, 1),
        ("full", 3.0, 1),
        ("osc103.86", 30.0, 3),
    ] {
        let mut config = DesignConfig {
            internal_model: name.to_string(),
            ..DesignConfig::default()
        };
        config.constraints.horizon = nc;
        let d = full_design(&config);
        let mut ctl = RepetitiveMpc::new(&d, RuntimeOptions::from_design(&d)).unwrap();
        let mut plant = PlantSim::new(&d);
        let mut u = [0.0; 2];
        assert!(counting_is_installed());
        let n = allocations_in(|| {
            for k in 0..2000 {
                let dist = amp * (2.0 * std::f64::consts::PI * 16.0 * k as f64 * 5e-4).sin();
                ctl.step(&[plant.output()], &mut u);
                let applied = [u[0].clamp(-200.0, 200.0), u[1].clamp(-200.0, 200.0)];
                ctl.set_applied_input(&applied);
                plant.advance(&applied, dist);
                if k == 1000 {
                    ctl.reset();
                }
                let _ = ctl.telemetry();
            }
        });
        assert!(ctl.qp_stats().calls > 0, "{name}: constraints never active");
        assert_eq!(
            n, 0,
            "{name}, Nc = {nc}: {n} heap allocations in 2000 steps"
        );
    }
}
