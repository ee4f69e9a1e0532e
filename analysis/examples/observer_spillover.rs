//! Why the rig design slows the observer (`rf = 2` instead of the paper's `2e-4`,
//! `analysis::paper::stages::SPILLOVER_SAFE_RF`): the random test on the rig's truth model for
//! the identified 6-state design at several `rf`, MPC output RMS over the open loop's and the
//! attenuation of the five truth modes below 800 Hz (dB, negative = amplified).
//!
//! ```text
//! cargo run --release -p avc-analysis --example observer_spillover -- 2 0.2 0.02 2e-3 2e-4
//! ```
//!
//! A faster observer attenuates modes 2 and 3 (77 and 210 Hz) by up to 12 and 3 dB, but it
//! feeds the unmodelled 416 and 688 Hz modes back (spillover): the broadband RMS exceeds the
//! open loop's for every `rf <= 0.2`.

use avc_analysis::evaluate::{evaluate_runs, AnalyzeSettings};
use avc_analysis::experiments::{
    run_scenario, BaselineSettings, ControllerKind as K, ExperimentContext, Scenario,
};
use avc_analysis::paper::stages;
use avc_control::design::RepetitiveDesign;

fn main() {
    let measured = stages::measure().unwrap();
    let plant = stages::identify(measured.plant.estimate.frf(), stages::PLANT).unwrap();
    let dist = stages::identify(measured.disturbance.estimate.frf(), stages::DISTURBANCE).unwrap();
    let designed = stages::design(&measured.config, &plant.model, &dist.model).unwrap();
    for rf in std::env::args().skip(1).map(|s| s.parse::<f64>().unwrap()) {
        let mut config = designed.design.config.clone();
        config.observer.rf = rf;
        let d = RepetitiveDesign::new(&plant.model, &designed.generator, &config).unwrap();
        let ctx =
            ExperimentContext::new(&measured.config, &d, &BaselineSettings::default()).unwrap();
        let set = run_scenario(&ctx, Scenario::Random, &[K::Open, K::Mpc], &mut |_, _| {}).unwrap();
        let res = evaluate_runs(
            &set,
            &AnalyzeSettings {
                nperseg: Some(ctx.welch().nperseg),
                ..AnalyzeSettings::default()
            },
        )
        .unwrap();
        let r = &res.runs[1];
        let v = r.versus_open.as_ref().unwrap();
        let modes: Vec<String> = v
            .modes
            .iter()
            .map(|m| {
                m.attenuation_db()
                    .map_or("-".into(), |db| format!("{db:.1}"))
            })
            .collect();
        let peak = r
            .actuators
            .iter()
            .map(|a| a.saturation.max_abs)
            .fold(0.0, f64::max);
        println!(
            "rf {rf:.0e}: RMS / open {:.4}, modes (dB) {}, peak |u| {peak:.0} V",
            v.rms_ratio,
            modes.join(" / ")
        );
    }
}
