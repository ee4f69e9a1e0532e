//! What each element of the design chain buys (issue 14's ablation): the README's pipeline
//! (control-rate multisine FRFs 0-1000 Hz -> `avc tune --sampling control-rate` -> the random
//! test on the rig's truth) with one element taken away at a time: the mode-dependent output
//! weights, the whole-band design model (the paper's target-band model only), both, and the
//! rig's anti-aliasing filter (the same pipeline on a bench without it, aliasing included).
//! Prints per variant the MPC's attenuation of modes 1-3 (simulated, dB), the worst
//! amplification over the judged band and the FRF RMS over open loop.
//!
//! ```text
//! cargo run --release -p avc-analysis --example tune_ablation
//! ```

use avc_analysis::evaluate::{evaluate_runs, AnalyzeSettings};
use avc_analysis::experiments::{
    run_scenario, BaselineSettings, ControllerKind as K, ExperimentContext, Scenario,
};
use avc_analysis::paper::designs::{TUNE_DISTURBANCE, TUNE_PLANT};
use avc_analysis::paper::stages;
use avc_analysis::predict::Sampling;
use avc_analysis::rig::config::RigConfig;
use avc_analysis::tune::{tune, DesignBands, TuneSettings};
use avc_control::design::DesignConfig;

fn run(name: &str, rig: &RigConfig, base: &DesignConfig, settings: &TuneSettings) {
    let plant = TUNE_PLANT.run(rig).unwrap();
    let dist = TUNE_DISTURBANCE.run(rig).unwrap();
    let result = match tune(
        plant.estimate.frf(),
        dist.estimate.frf(),
        base,
        settings,
        &|_, _| {},
    ) {
        Ok(r) => r,
        Err(e) => {
            println!("{name}: {e}");
            return;
        }
    };
    let best = result.best();
    let ctx = ExperimentContext::new(rig, &best.design, &BaselineSettings::default()).unwrap();
    let set = run_scenario(&ctx, Scenario::Random, &[K::Open, K::Mpc], &mut |_, _| {}).unwrap();
    let res = evaluate_runs(&set, &AnalyzeSettings::default()).unwrap();
    let v = res.runs[1].versus_open.as_ref().unwrap();
    let modes: Vec<String> = v
        .modes
        .iter()
        .take(3)
        .map(|m| {
            m.attenuation_db()
                .map_or("-".into(), |db| format!("{db:+.1}"))
        })
        .collect();
    let worst = v
        .amplification_bands
        .iter()
        .map(|b| b.worst_db)
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "{name}: {} ({}, gamma {}, rf {:e}) | modes {} dB | worst {} | FRF RMS / open {:.3}",
        result.models.plants[best.knobs.plant].label,
        best.knobs.internal_model,
        best.knobs.gamma,
        best.knobs.rf,
        modes.join(" / "),
        if worst.is_finite() {
            format!("{worst:+.1} dB")
        } else {
            "none".into()
        },
        v.band_rms_ratio,
    );
}

fn main() {
    let rig = RigConfig::default();
    // the base settings of `avc paper`'s tuned design (the rig setting's)
    let measured = stages::measure().unwrap();
    let dist = stages::identify(measured.disturbance.estimate.frf(), stages::DISTURBANCE).unwrap();
    let generator = stages::disturbance_generator(&dist.model).unwrap();
    let base = stages::rig_config(&rig, &generator, stages::Setting::Rig).unwrap();
    let full = TuneSettings {
        sampling: Sampling::ControlRate,
        ..TuneSettings::default()
    };
    run("tuned (everything)", &rig, &base, &full);
    let fixed_weights = TuneSettings {
        mode_weights: false,
        ..full.clone()
    };
    run("without mode weights", &rig, &base, &fixed_weights);
    let target_band = TuneSettings {
        design_bands: DesignBands::Target,
        ..full.clone()
    };
    run("target-band model only", &rig, &base, &target_band);
    run(
        "target-band model, no mode weights",
        &rig,
        &base,
        &TuneSettings {
            mode_weights: false,
            ..target_band.clone()
        },
    );
    let mut no_filter = rig.clone();
    no_filter.anti_aliasing.enabled = false;
    run(
        "bench without its anti-aliasing filter",
        &no_filter,
        &base,
        &full,
    );
}
