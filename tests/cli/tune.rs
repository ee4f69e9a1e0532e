//! `avc tune` end to end on the embedded rig FRFs (plant 0-250 Hz, judged over 5-250 Hz): the
//! design files and `tune.json` written, the robustness verdict printed for each design, and
//! `--robust` giving a design predicted stable on every perturbed loop; bad settings refused.

use crate::common::{arg, assert_ran, assert_refused, avc, root, scratch};
use std::path::Path;

/// `avc tune` on the embedded FRFs judged over `judged` (`lo:hi` Hz), with `extra` arguments.
fn tune(dir: &Path, judged: &str, extra: &[&str]) -> std::process::Output {
    let (plant, dist) = (
        root().join("datasets/rig/plant_frf.csv"),
        root().join("datasets/rig/disturbance_frf.csv"),
    );
    let (config, out, report) = (
        root().join("datasets/rig/design.toml"),
        dir.join("tuned.json"),
        dir.join("tune"),
    );
    let mut args = vec![
        "tune",
        "--plant-frf",
        arg(&plant),
        "--disturbance-frf",
        arg(&dist),
        "--config",
        arg(&config),
        "--judged",
        judged,
        "-o",
        arg(&out),
        "--report",
        arg(&report),
    ];
    args.extend_from_slice(extra);
    avc(&args)
}

fn best_unstable_perturbed(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("tune/tune.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["format"], "avc-tune-4");
    let best = json["best"].as_str().unwrap().to_string();
    let choice = json["choices"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["internal_model"] == best.as_str())
        .unwrap()
        .clone();
    choice["predicted"]["unstable_perturbed"].clone()
}

#[test]
fn every_design_gets_a_robustness_verdict_and_robust_asks_for_a_stable_one() {
    let d = scratch("tune", "verdict");
    let text = assert_ran(&tune(&d, "5:250", &[]));
    assert_eq!(
        text.matches("with the damping halved at -5 / 0 / +5 % frequency")
            .count(),
        2,
        "{text}"
    );
    assert!(d.join("tuned.toml").exists() && d.join("tuned.plant.json").exists());
    assert!(best_unstable_perturbed(&d).is_u64());

    let r = scratch("tune", "robust");
    let text = assert_ran(&tune(&r, "5:250", &["--robust"]));
    assert!(
        text.contains("stays stable with the damping halved"),
        "{text}"
    );
    assert_eq!(best_unstable_perturbed(&r), 0);
}

#[test]
fn bad_tune_settings_are_refused_in_one_line() {
    let d = scratch("tune", "bad");
    assert_refused(&tune(&d, "300:100", &[]), &["judged"]);
    assert!(!d.join("tuned.json").exists());
}
