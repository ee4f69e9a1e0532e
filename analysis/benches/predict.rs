//! One evaluation of a design against measured FRFs, the inner loop of `avc tune` (issue 14):
//! 6400 lines (0.125-800 Hz, the paper's analyser plan), 3 inputs (`piezo1`, `piezo2`,
//! `shaker`), 1 output (`ldv`). The "measurement" is the rig truth's continuous FRF on those
//! lines; the design is the rig design of `tests/experiments.rs`. The measured loop is
//! prepared once ([`MeasuredLoop`]); each iteration forms the controller `K(z)` and predicts.
//! Target: well under 10 ms. The second benchmark is one whole candidate of the search (design
//! and prediction): `avc tune` evaluates some 500-800 of them.

use avc_analysis::predict::{
    predict, predict_design, MeasuredLoop, Outside, PredictSettings, Sampling,
};
use avc_analysis::rig::config::RigConfig;
use avc_analysis::rig::truth::TruthModel;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_control::linear::LinearController;
use avc_ident::band::Band;
use avc_ident::frf::Frf;
use avc_ident::model_io::read_model;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let plant = read_model(&root.join("tests/data/rig_plant.json")).unwrap();
    let dist = read_model(&root.join("../datasets/appendix_a/disturbance.json")).unwrap();
    let settings = std::fs::read_to_string(root.join("../datasets/rig/design.toml")).unwrap();
    let config: DesignConfig = toml::from_str(&settings).unwrap();
    let design = RepetitiveDesign::new(&plant, &dist, &config).unwrap();
    let truth = TruthModel::new(&RigConfig::default()).unwrap();
    let sys = truth
        .sys
        .select(&["piezo1", "piezo2", "shaker"], &["ldv"])
        .unwrap();
    let lines: Vec<f64> = (1..=6400).map(|k| k as f64 * 0.125).collect();
    let h = sys.freqresp(&lines).unwrap();
    let frf = Frf::new(
        lines,
        sys.outputs().to_vec(),
        sys.inputs().to_vec(),
        h,
        None,
    )
    .unwrap();
    let measured = MeasuredLoop::for_design(&frf, None, &design, Sampling::Analyser).unwrap();
    let s = PredictSettings {
        modes_hz: vec![16.07, 77.14, 209.6, 416.5, 688.2],
        band_hz: Band::constant(5.0, 800.0),
        ..PredictSettings::default()
    };
    c.bench_function(
        "predict: K(z) of a design + 6400-line prediction (3 inputs, 1 output)",
        |b| {
            b.iter(|| {
                let k = LinearController::repetitive_mpc(black_box(&design)).unwrap();
                black_box(predict(&measured, &k, Outside::Model(&design.plant.sys), &s).unwrap())
            })
        },
    );
    // one candidate of `avc tune`: the whole design (augmented system, gamma-LQR, Laguerre MPC,
    // Kalman, constraints) with mode weights, then its prediction
    let mut tuned = config.clone();
    tuned.mpc.gamma = 0.98;
    tuned.mpc.mode_weights = vec![1e3, 1e2, 10.0];
    tuned.observer.rf = 2e-4;
    c.bench_function(
        "tune candidate: design with mode weights + 6400-line prediction",
        |b| {
            b.iter(|| {
                let d = RepetitiveDesign::new(&plant, &dist, black_box(&tuned)).unwrap();
                black_box(predict_design(&measured, &d, &s).unwrap())
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
