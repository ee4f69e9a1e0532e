//! `avc predict` end to end: a design made by `avc design` on the rig's identified plant
//! (`datasets/rig/design.toml`), the rig's measured FRFs, the truth loop with `--rig` (the
//! default rig, and one without its anti-aliasing filter that the paper's `rf = 2e-4`
//! destabilises), and the
//! one-line errors (exit 2) for an FRF without the design's channels, grids that do not match
//! and a missing design.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn avc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_avc"))
        .args(args)
        .output()
        .unwrap()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `avc design` on the identified rig plant with the rig settings, `rf` overridden.
fn design(d: &Path, rf: &str) -> PathBuf {
    let base = std::fs::read_to_string(root().join("datasets/rig/design.toml")).unwrap();
    let config = d.join("design.toml");
    std::fs::write(&config, base.replace("rf = 2.0", &format!("rf = {rf}"))).unwrap();
    let out = d.join("design.json");
    let o = avc(&[
        "design",
        "--plant",
        s(&root().join("analysis/tests/data/rig_plant.json")),
        "--disturbance",
        s(&root().join("datasets/appendix_a/disturbance.json")),
        "--config",
        s(&config),
        "--timing-steps",
        "10",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn one_line_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.starts_with("avc: ") && err.contains(needle), "{err}");
}

#[test]
fn predicts_flags_the_fast_observer_and_names_bad_inputs() {
    let plant_frf = root().join("datasets/rig/plant_frf.csv");
    let dist_frf = root().join("datasets/rig/disturbance_frf.csv");
    // the rig without its anti-aliasing filter, on which the paper's rf = 2e-4 is unstable
    let rig = std::fs::read_to_string(root().join("datasets/rig/rig.toml")).unwrap();
    let no_filter = rig.replacen(
        "[anti_aliasing]\nenabled = true",
        "[anti_aliasing]\nenabled = false",
        1,
    );
    assert_ne!(rig, no_filter);
    let rig_dir = crate::common::scratch("predict_cli", "rig");
    let rig_path = rig_dir.join("no_filter.toml");
    std::fs::write(&rig_path, no_filter).unwrap();
    for (rf, rig_file, rig_stable) in [
        ("2.0", None, true),
        ("2e-4", None, true),
        ("2e-4", Some(&rig_path), false),
    ] {
        let d = crate::common::scratch("predict_cli", &format!("rf{rf}{}", rig_file.is_some()));
        let design = design(&d, rf);
        let out = d.join("out");
        let mut args = vec![
            "predict",
            "--design",
            s(&design),
            "--frf",
            s(&plant_frf),
            "--disturbance-frf",
            s(&dist_frf),
            "-o",
            s(&out),
            "--rig",
        ];
        args.extend(rig_file.map(|p| s(p)));
        let o = avc(&args);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("prediction.json")).unwrap())
                .unwrap();
        assert_eq!(json["format"], "avc-prediction-1");
        let measured = &json["measured"];
        assert_eq!(measured["lines"], 2000);
        let modes = measured["pairs"][0]["modes"].as_array().unwrap();
        // the design plant's three modes inside 0.125-250 Hz
        assert_eq!(modes.len(), 3, "{stdout}");
        assert!(measured["margin"]["sigma_min"].as_f64().unwrap() > 0.0);
        assert!(measured["stable"].is_boolean());
        let rig = &json["rig"];
        assert_eq!(rig["stable"], rig_stable, "rf {rf}: {stdout}");
        let radius = rig["spectral_radius"].as_f64().unwrap();
        assert_eq!(radius < 1.0, rig_stable);
        for ext in ["png", "svg"] {
            assert!(out.join(format!("prediction.{ext}")).is_file());
        }
        assert!(stdout.contains(if rig_stable { "stable" } else { "UNSTABLE" }));
    }

    let d = crate::common::scratch("predict_cli", "errors");
    let design = design(&d, "2.0");
    let out = d.join("out");
    let args = |frf: &Path, dist: Option<&Path>| {
        let mut a = vec![
            "predict".to_string(),
            "--design".into(),
            s(&design).into(),
            "--frf".into(),
            s(frf).into(),
            "-o".into(),
            s(&out).into(),
        ];
        if let Some(p) = dist {
            a.extend(["--disturbance-frf".to_string(), s(p).into()]);
        }
        a
    };
    let run = |a: Vec<String>| avc(&a.iter().map(String::as_str).collect::<Vec<_>>());
    // the disturbance FRF has no actuator columns
    one_line_error(&run(args(&dist_frf, None)), "has no channel ldv/piezo1");
    // a disturbance FRF on another grid (every other line)
    let text = std::fs::read_to_string(&dist_frf).unwrap();
    let mut data = 0;
    let thinned: String = text
        .lines()
        .filter(|l| {
            if l.starts_with('#') || l.starts_with("freq_hz") {
                return true;
            }
            data += 1;
            data % 2 == 0
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let thin = d.join("thin.csv");
    std::fs::write(&thin, thinned).unwrap();
    one_line_error(&run(args(&plant_frf, Some(&thin))), "the grids must match");
    // a missing design
    let o = avc(&[
        "predict",
        "--design",
        s(&d.join("missing.json")),
        "--frf",
        s(&plant_frf),
        "-o",
        s(&out),
    ]);
    one_line_error(&o, "missing.json");
}
