//! The embedded rig dataset `datasets/rig/`: fixed experiments on the default rig, with fixed seeds.
//!
//! | file | content |
//! |---|---|
//! | `rig.toml` | the default configuration, every field |
//! | `truth.json` | the continuous truth model (model JSON) |
//! | `plant_frf.csv` | multi-reference H1, piezo1 + piezo2 + shaker -> ldv, 0–250 Hz, 60 averages, seed 1 |
//! | `disturbance_frf.csv` | H1, shaker -> ldv, 0–800 Hz, 60 averages, seed 2 |
//! | `plant_record.csv` | the first 2 s (4096 samples) of the plant experiment's record |
//!
//! [`dataset_files`] makes the bytes; `avc rig dataset -o datasets/rig` writes them. The same
//! code on the same platform gives the same bytes (every value is written as its shortest
//! round-trip decimal).

use super::config::RigConfig;
use super::excitation::Band;
use super::measure::{
    describe, ExcitationPath, Experiment, MeasureError, Measurement, Rate, Signal,
};
use super::truth::TruthModel;
use avc_ident::frf::frf_to_csv;
use avc_ident::model_io::model_to_json;
use avc_ident::record::{record_to_csv, TimeRecord};

/// The plant experiment (paper: multi-reference modal analysis over [0 250] Hz).
pub const PLANT: Experiment = Experiment {
    path: ExcitationPath::Plant,
    band: Band::constant(0.0, 250.0),
    signal: Signal::Random { averages: 60 },
    rate: Rate::Analyser,
    seed: 1,
};

/// The disturbance-path experiment (paper: shaker, random [0 800] Hz, 60 averages).
pub const DISTURBANCE: Experiment = Experiment {
    path: ExcitationPath::Disturbance,
    band: Band::constant(0.0, 800.0),
    signal: Signal::Random { averages: 60 },
    rate: Rate::Analyser,
    seed: 2,
};

/// Samples of the plant record kept in `plant_record.csv`.
pub const RECORD_SAMPLES: usize = 4096;

/// The command that writes the dataset.
pub const COMMAND: &str = "avc rig dataset -o datasets/rig";

/// One file of the dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetFile {
    pub name: &'static str,
    pub contents: String,
}

/// Every file of the dataset, in the order of the table above.
pub fn dataset_files() -> Result<Vec<DatasetFile>, MeasureError> {
    let config = RigConfig::default();
    let truth = TruthModel::new(&config)?;
    let made = format!("made by `{COMMAND}`");
    let truth_json = model_to_json(
        &truth.sys,
        Some(&format!(
            "virtual rig truth model (calibrated default), {made}; natural frequencies {} Hz",
            truth
                .natural_frequencies_hz()
                .iter()
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    );
    let plant = PLANT.run(&config)?;
    let disturbance = DISTURBANCE.run(&config)?;
    let frf_file = |e: &Experiment, m: &Measurement| {
        let about = describe(&config, e);
        frf_to_csv(
            m.estimate.frf(),
            &[
                &about,
                &made,
                "units: ldv m/s; piezo inputs DAQ V (amplifier gain 100); shaker N",
                "coherence: ordinary coherence of each pair",
            ],
        )
    };
    let r = &plant.record;
    let short = TimeRecord::new(
        r.fs_hz(),
        r.t0_s(),
        r.names().to_vec(),
        r.channels()
            .iter()
            .map(|c| c[..RECORD_SAMPLES].to_vec())
            .collect(),
    )?;
    let record = record_to_csv(
        &short,
        &[
            &describe(&config, &PLANT),
            &format!("first {RECORD_SAMPLES} samples; {made}"),
            "units: piezo1, piezo2 DAQ V (commands); shaker N (command); ldv m/s; force N; acc m/s^2",
        ],
    );
    Ok(vec![
        DatasetFile {
            name: "rig.toml",
            contents: format!(
                "# the default virtual rig (analysis::rig), {made}\n{}",
                RigConfig::default_toml()
            ),
        },
        DatasetFile {
            name: "truth.json",
            contents: truth_json,
        },
        DatasetFile {
            name: "plant_frf.csv",
            contents: frf_file(&PLANT, &plant),
        },
        DatasetFile {
            name: "disturbance_frf.csv",
            contents: frf_file(&DISTURBANCE, &disturbance),
        },
        DatasetFile {
            name: "plant_record.csv",
            contents: record,
        },
    ])
}
