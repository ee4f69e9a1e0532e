//! The Appendix A closed loop shared by the overload-scan and DRC tests (REFERENCE §7): the
//! paper's plant, ZOH at 500 us, the disturbance through the shaker column, +-200 V, no noise.

use avc_analysis::sim::{ClosedLoop, Setup};
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_ident::discretize::{c2d, Method};
use avc_ident::model_io::read_model;
use std::path::PathBuf;

/// Control period, s.
pub const TS: f64 = 500e-6;

/// The closed loop of the Appendix A plant and the default repetitive design of it.
pub fn appendix_a_loop() -> (ClosedLoop, RepetitiveDesign) {
    let dataset = |name: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../datasets/appendix_a")
            .join(name)
    };
    let plant = read_model(&dataset("plant.json")).unwrap();
    let dist = read_model(&dataset("disturbance.json")).unwrap();
    let design = RepetitiveDesign::new(&plant, &dist, &DesignConfig::default()).unwrap();
    let setup = Setup {
        actuators: vec!["piezo1".into(), "piezo2".into()],
        disturbances: vec!["shaker".into()],
        measured: vec!["ldv".into()],
        u_max: 200.0,
        sensor_noise_rms: 0.0,
        input_noise_rms: 0.0,
        seed: 1,
        output_delay: 0,
        input_delay: 0,
        output_range: f64::INFINITY,
        slew_per_step: f64::INFINITY,
    };
    let sim = ClosedLoop::new(&c2d(&plant, TS, Method::Zoh).unwrap(), setup).unwrap();
    (sim, design)
}

/// RMS of a non-empty signal.
pub fn rms(x: &[f64]) -> f64 {
    avc_analysis::evaluate::rms(x).unwrap()
}
