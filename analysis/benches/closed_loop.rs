//! One simulated second (2000 steps at 2 kHz) of the closed loop with MPC+DRC on the rig's
//! truth model (20 states, sensor and actuator noise, amplifier limit), the controller designed
//! on the 6-state plant identified from the rig (`tests/data/rig_plant.json`) with the settings
//! of `datasets/rig/design.toml` (as `tests/analysis/experiments.rs`). Target: >= 100x faster than real
//! time, i.e. < 10 ms per iteration.

use avc_analysis::experiments::{BaselineSettings, ControllerKind, ExperimentContext, Scenario};
use avc_analysis::rig::config::RigConfig;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_ident::model_io::read_model;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let plant = read_model(&root.join("tests/data/rig_plant.json")).unwrap();
    let dist = read_model(&root.join("../datasets/appendix_a/disturbance.json")).unwrap();
    let config = DesignConfig::read(&root.join("../datasets/rig/design.toml")).unwrap();
    let design = RepetitiveDesign::new(&plant, &dist, &config).unwrap();
    let ctx = ExperimentContext::new(&RigConfig::default(), &design, &BaselineSettings::default())
        .unwrap();
    let sim = ctx.closed_loop().unwrap();
    let w = ctx.disturbance(Scenario::Chirp, Some(1.0)).unwrap();
    let mut mpc = ctx.controller(ControllerKind::MpcDrc).unwrap();
    c.bench_function(
        "closed loop 1 s (2000 steps), MPC+DRC on the rig truth",
        |b| b.iter(|| black_box(sim.run(mpc.as_mut(), &[black_box(&w)]).unwrap())),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
