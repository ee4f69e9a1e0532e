//! `avc rig` end to end: export, a short measurement, and a bad configuration.

use std::process::Command;

fn avc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_avc"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("avc-rig-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn export_writes_a_model_with_the_rig_channels() {
    let out = tmp("truth.json");
    let run = avc()
        .args(["rig", "export", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("16.07"), "{stdout}");
    let m = avc_ident::model_io::read_model(&out).unwrap();
    assert_eq!(m.inputs(), ["piezo1", "piezo2", "shaker"]);
    assert_eq!(m.outputs(), ["ldv", "force", "acc"]);
}

#[test]
fn measure_writes_an_frf_and_a_record() {
    let (out, rec) = (tmp("frf.csv"), tmp("rec.csv"));
    let run = avc()
        .args([
            "rig",
            "measure",
            "--path",
            "disturbance",
            "--band",
            "50:400",
            "--averages",
            "1",
            "-o",
        ])
        .arg(&out)
        .arg("--record")
        .arg(&rec)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let frf = avc_ident::frf::read_frf(&out).unwrap();
    assert_eq!(frf.inputs(), ["shaker"]);
    assert_eq!(frf.freqs_hz()[0], 50.0);
    assert_eq!(*frf.freqs_hz().last().unwrap(), 400.0);
    let r = avc_ident::record::read_record(&rec).unwrap();
    assert_eq!(r.len(), 16384);
}

#[test]
fn bad_configuration_is_one_line_and_exit_2() {
    let cfg = tmp("bad.toml");
    std::fs::write(&cfg, "[[patches]]\nname = \"p\"\nstart_m = 0.42\nlength_m = 0.061\nwidth_m = 0.035\nthickness_m = 0.0008\nyoungs_modulus_pa = 35e9\ndensity_kg_m3 = 7740\ncoupling_nm_per_v = 5.86e-4\n").unwrap();
    let run = avc()
        .args(["rig", "export", "--config"])
        .arg(&cfg)
        .args(["-o"])
        .arg(tmp("never.json"))
        .output()
        .unwrap();
    crate::common::assert_refused(
        &run,
        &["bad.toml", "patches[0].start_m", "outside the beam"],
    );
}

/// `rig measure --excitation multisine` and `avc frf --estimator periodic` on its record give the
/// same FRF (one estimator, two doors), with `.std` columns and the multisine's lines only; a
/// layout that does not divide the record is refused.
#[test]
fn multisine_record_gives_the_same_frf_through_avc_frf() {
    use crate::common::{arg, assert_refused, avc, scratch};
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
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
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
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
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
