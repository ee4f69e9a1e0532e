//! `avc tune` on a beam whose modes fold into the band: a 380 x 40 x 4 mm beam (piezo2 at
//! 0.15 m, shaker 0.37 m, LDV at the tip, 5 g tip mass, 200 us computation), fifth mode 1228 Hz,
//! which the 2 kHz loop folds to 772 Hz. Tuned from multisine FRFs measured by the controller's
//! own DAQ (`Rate::Control`, `Sampling::ControlRate`), the design is stable on the rig's truth
//! and the truth loop gives the predicted attenuation of every target mode. (From analyser FRFs,
//! blind above 1 kHz, the search picks a design predicted stable that the rig destabilises:
//! truth spectral radius 1.014, the issue 14 note.)

use avc_analysis::experiments::{BaselineSettings, ExperimentContext};
use avc_analysis::predict::{truth_loop, PredictSettings, Sampling};
use avc_analysis::rig::config::RigConfig;
use avc_analysis::rig::excitation::{Band, Grid};
use avc_analysis::rig::measure::{ExcitationPath, Experiment, Rate, Signal};
use avc_analysis::tune::{tune, TuneSettings};
use avc_control::design::DesignConfig;
use avc_control::linear::LinearController;
use std::path::Path;

fn folding_beam() -> RigConfig {
    let mut rig = RigConfig::default();
    rig.beam.length_m = 0.38;
    rig.beam.thickness_m = 0.004;
    rig.patches[1].start_m = 0.15;
    rig.shaker.position_m = 0.37;
    rig.sensors.ldv_position_m = 0.38;
    rig.shaker.sensor_mass_kg = 0.005;
    rig.modes.damping = vec![0.005, 0.006, 0.008];
    rig.delay.computation_s = 0.0002;
    rig
}

#[test]
fn control_rate_tuning_is_stable_where_modes_fold() {
    let rig = folding_beam();
    let base: DesignConfig = toml::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/rig/design.toml"),
        )
        .unwrap(),
    )
    .unwrap();
    let measure = |path, seed| {
        Experiment {
            path,
            band: Band::new(0.0, 1000.0).unwrap(),
            signal: Signal::Multisine {
                grid: Grid::Full,
                periods: 2,
            },
            rate: Rate::Control { ts: base.ts },
            seed,
        }
        .run(&rig)
        .unwrap()
        .estimate
        .frf()
        .clone()
    };
    let (plant, dist) = (
        measure(ExcitationPath::Plant, 1),
        measure(ExcitationPath::Disturbance, 2),
    );
    let settings = TuneSettings {
        sampling: Sampling::ControlRate,
        ..TuneSettings::default()
    };
    let r = tune(&plant, &dist, &base, &settings, &|_, _| {}).unwrap();
    let best = r.best();
    assert!(best.evaluation.feasible, "{:?}", best.evaluation);
    let ctx = ExperimentContext::new(&rig, &best.design, &BaselineSettings::default()).unwrap();
    let k = LinearController::repetitive_mpc(&best.design).unwrap();
    let s = PredictSettings {
        modes_hz: r.models.target_modes_hz.clone(),
        band_hz: settings.judged_hz,
        ..PredictSettings::default()
    };
    let truth = truth_loop(&ctx, &k, plant.freqs_hz(), &s).unwrap();
    eprintln!(
        "target modes {:?} Hz: predicted {:?} dB; truth radius {:.6}, {:?}",
        r.models.target_modes_hz,
        best.evaluation.attenuation_db,
        truth.spectral_radius,
        truth.pairs[0]
            .modes
            .iter()
            .map(|m| m.attenuation_db)
            .collect::<Vec<_>>()
    );
    assert!(truth.stable, "radius {}", truth.spectral_radius);
    for (p, t) in best
        .evaluation
        .attenuation_db
        .iter()
        .zip(&truth.pairs[0].modes)
    {
        assert!((p - t.attenuation_db).abs() < 0.5, "{p} vs {t:?}");
    }
}
