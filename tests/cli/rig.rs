//! `avc rig` end to end: export, a short measurement, and a bad configuration.

use crate::common::{arg, assert_ran, assert_refused, avc, scratch};

#[test]
fn export_writes_a_model_with_the_rig_channels() {
    let d = scratch("rig", "export");
    let out = d.join("truth.json");
    let stdout = assert_ran(&avc(&["rig", "export", "-o", arg(&out)]));
    assert!(stdout.contains("16.07"), "{stdout}");
    let m = avc_ident::model_io::read_model(&out).unwrap();
    assert_eq!(m.inputs(), ["piezo1", "piezo2", "shaker"]);
    assert_eq!(m.outputs(), ["ldv", "force", "acc"]);
}

#[test]
fn measure_writes_an_frf_and_a_record() {
    let d = scratch("rig", "measure");
    let (out, rec) = (d.join("frf.csv"), d.join("rec.csv"));
    assert_ran(&avc(&[
        "rig",
        "measure",
        "--path",
        "disturbance",
        "--band",
        "50:400",
        "--averages",
        "1",
        "-o",
        arg(&out),
        "--record",
        arg(&rec),
    ]));
    let frf = avc_ident::frf::read_frf(&out).unwrap();
    assert_eq!(frf.inputs(), ["shaker"]);
    assert_eq!(frf.freqs_hz()[0], 50.0);
    assert_eq!(*frf.freqs_hz().last().unwrap(), 400.0);
    let r = avc_ident::record::read_record(&rec).unwrap();
    assert_eq!(r.len(), 16384);
}

#[test]
fn bad_configuration_is_one_line_and_exit_2() {
    let d = scratch("rig", "bad_config");
    let cfg = d.join("bad.toml");
    std::fs::write(&cfg, "[[patches]]\nname = \"p\"\nstart_m = 0.42\nlength_m = 0.061\nwidth_m = 0.035\nthickness_m = 0.0008\nyoungs_modulus_pa = 35e9\ndensity_kg_m3 = 7740\ncoupling_nm_per_v = 5.86e-4\n").unwrap();
    let never = d.join("never.json");
    let run = avc(&["rig", "export", "--config", arg(&cfg), "-o", arg(&never)]);
    assert!(!never.exists());
    assert_refused(
        &run,
        &["bad.toml", "patches[0].start_m", "outside the beam"],
    );
}

/// `rig measure --excitation multisine` and `avc frf --estimator periodic` on its record give the
/// same FRF (one estimator, two doors), with `.std` columns and the multisine's lines only; a
/// layout that does not divide the record is refused.
#[test]
fn multisine_record_gives_the_same_frf_through_avc_frf() {
    let d = scratch("rig", "multisine");
    let (frf, rec, again) = (d.join("frf.csv"), d.join("rec.csv"), d.join("again.csv"));
    let run = avc(&[
        "rig",
        "measure",
        "--path",
        "disturbance",
        "--band",
        "100:300",
        "--excitation",
        "multisine",
        "--grid",
        "odd",
        "--periods",
        "2",
        "-o",
        arg(&frf),
        "--record",
        arg(&rec),
    ]);
    let stdout = assert_ran(&run);
    assert!(stdout.contains("1 block(s) of 2 periods"), "{stdout}");
    let measured = avc_ident::frf::read_frf(&frf).unwrap();
    // Odd lines of 0.125 Hz in (100, 300] Hz: 100.125, 100.375, ..., 299.875.
    assert_eq!(measured.nfreqs(), 800);
    assert!(measured.std().is_some());
    let run = avc(&[
        "frf",
        "--input",
        arg(&rec),
        "--excitation",
        "shaker",
        "--response",
        "ldv",
        "--estimator",
        "periodic",
        "--period",
        "16384",
        "--fmin",
        "0.125",
        "--fmax",
        "300",
        "-o",
        arg(&again),
    ]);
    assert_ran(&run);
    let again = avc_ident::frf::read_frf(&again).unwrap();
    assert_eq!(again.freqs_hz(), measured.freqs_hz());
    for (a, b) in again.h().iter().zip(measured.h()) {
        assert!((a[(0, 0)] - b[(0, 0)]).norm() <= 1e-12 * b[(0, 0)].norm());
    }
    let bad = avc(&[
        "frf",
        "--input",
        arg(&rec),
        "--excitation",
        "shaker",
        "--response",
        "ldv",
        "--estimator",
        "periodic",
        "--period",
        "10000",
        "-o",
        arg(&d.join("bad.csv")),
    ]);
    assert_refused(
        &bad,
        &[
            "rec.csv",
            "not 1 block(s) of whole periods of 10000 samples",
        ],
    );
    assert!(!d.join("bad.csv").exists());
}
