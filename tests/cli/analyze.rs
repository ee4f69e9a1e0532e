//! `avc analyze` end to end on a synthetic runs directory: a lightly damped resonance driven by
//! seeded noise (open loop) and the same resonance with ten times the damping and a clipped
//! actuator signal ("controlled"); plus a bad-input case.

use crate::common::{assert_refused, avc};
use avc_analysis::runs::{write_runs, Manifest, RunSet};
use avc_ident::record::TimeRecord;

const FS: f64 = 1000.0;
const MODE_HZ: f64 = 50.0;
const U_MAX: f64 = 200.0;

/// Uniform noise in [-0.5, 0.5) from a fixed-seed LCG.
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// A resonance at MODE_HZ with damping `zeta` (impulse-invariant poles
/// `r e^{+-j w T}`, `r = e^{-zeta w T}`) driven by `d`: `y_k = 2 r cos(wT) y_{k-1} - r^2 y_{k-2} + d_{k-1}`.
fn resonance(d: &[f64], zeta: f64) -> Vec<f64> {
    let wt = 2.0 * std::f64::consts::PI * MODE_HZ / FS;
    let r = (-zeta * wt).exp();
    let (a1, a2) = (2.0 * r * wt.cos(), -r * r);
    let mut y = vec![0.0; d.len()];
    for k in 2..d.len() {
        y[k] = a1 * y[k - 1] + a2 * y[k - 2] + d[k - 1];
    }
    y
}

fn record(d: &[f64], y: Vec<f64>, u1: Vec<f64>) -> TimeRecord {
    let u2 = vec![0.0; d.len()];
    TimeRecord::new(
        FS,
        0.0,
        vec![
            "shaker".into(),
            "piezo1".into(),
            "piezo2".into(),
            "ldv".into(),
        ],
        vec![d.to_vec(), u1, u2, y],
    )
    .unwrap()
}

#[test]
fn attenuation_rms_ratio_and_saturation() {
    let n = 40_000;
    let d = noise(n, 7);
    let open = resonance(&d, 0.01);
    let controlled = resonance(&d, 0.1);
    // A velocity-like feedback scaled so that its peaks exceed the limit, then clipped.
    let peak = controlled.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let u1: Vec<f64> = controlled
        .iter()
        .map(|v| (-1.5 * U_MAX * v / peak).clamp(-U_MAX, U_MAX))
        .collect();
    let at_limit = u1.iter().filter(|v| v.abs() >= U_MAX).count();
    assert!(at_limit > 0);
    let set = RunSet {
        manifest: Manifest {
            scenario: "random".into(),
            controllers: vec!["open".into(), "damped".into()],
            disturbance: "shaker".into(),
            output: "ldv".into(),
            actuators: vec!["piezo1".into(), "piezo2".into()],
            u_max: U_MAX,
            modes_hz: vec![MODE_HZ],
            excitation_hz: None,
            description: None,
            faults: Vec::new(),
        },
        runs: vec![
            ("open".into(), record(&d, open, vec![0.0; n])),
            ("damped".into(), record(&d, controlled, u1)),
        ],
    };
    let runs = crate::common::scratch("analyze_cli", "ok");
    write_runs(&set, &runs).unwrap();
    let out = runs.join("results.json");
    let o = avc(&[
        "analyze",
        runs.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let first = std::fs::read(&out).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&first).unwrap();
    assert_eq!(v["runs"][0]["controller"], "open");
    assert!(v["runs"][0]["versus_open"].is_null());
    let damped = &v["runs"][1];
    let vs = &damped["versus_open"];
    assert_eq!(vs["modes"][0]["excited"], true);
    let att = vs["modes"][0]["attenuation"]["attenuation_db"]
        .as_f64()
        .unwrap();
    // Ten times the damping lowers the resonance peak by about 20 dB (less after Hann leakage).
    assert!(att > 10.0 && att < 25.0, "attenuation {att} dB");
    let ratio = vs["rms_ratio"].as_f64().unwrap();
    assert!(ratio > 0.0 && ratio < 1.0, "rms ratio {ratio}");
    assert!(vs["band_rms_ratio"].as_f64().unwrap() < 1.0);
    let sat = &damped["actuators"][0];
    assert_eq!(sat["actuator"], "piezo1");
    assert_eq!(sat["violations"], 0);
    let time_s = sat["time_s"].as_f64().unwrap();
    assert!(
        (time_s * FS - at_limit as f64).abs() < 1e-6,
        "{time_s} s vs {at_limit} samples"
    );
    assert_eq!(damped["actuators"][1]["time_s"], 0.0);
    assert!(damped["observer_error"].is_null());
    assert!(v["runs"][0]["coherence"]["median"].as_f64().unwrap() > 0.99);
    // Same command, same bytes.
    let o = avc(&[
        "analyze",
        runs.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), first);
}

#[test]
fn missing_runs_directory_is_one_line_exit_2() {
    let d = crate::common::scratch("analyze_cli", "bad");
    let out = d.join("results.json");
    let o = avc(&[
        "analyze",
        d.join("nope").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_refused(&o, &["manifest.json"]);
    assert!(!out.exists());
}
