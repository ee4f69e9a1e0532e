//! The model commands (`avc inspect`, `avc c2d`) end to end: results, and one-line errors with exit 2.

use crate::common::{assert_refused, avc, root};
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn inspect_reports_the_appendix_a_modes() {
    let plant = root().join("datasets/appendix_a/plant.json");
    let out = avc(&["inspect", plant.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f: Vec<f64> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["freq_hz"].as_f64().unwrap())
        .collect();
    for (got, want) in f.iter().zip([16.07536031, 77.13490659, 209.6126054]) {
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    }
    let dc = v["dc_gain"][0].as_array().unwrap();
    assert!((dc[2].as_f64().unwrap() + 0.01279261577).abs() < 1e-11);
    // The shaker-to-LDV peak at the first mode is found on the dense grid.
    let peaks = v["peaks"].as_array().unwrap();
    assert!(peaks
        .iter()
        .any(|p| p["input"] == "shaker" && (p["freq_hz"].as_f64().unwrap() - 16.07).abs() < 0.05));
    let sub = avc(&[
        "inspect",
        plant.to_str().unwrap(),
        "--inputs",
        "piezo2",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&sub.stdout).unwrap();
    assert_eq!(v["inputs"], serde_json::json!(["piezo2"]));
}

#[test]
fn c2d_writes_a_discrete_model() {
    let d = crate::common::scratch("models", "c2d");
    let out_path = d.join("plant_d.json");
    let plant = root().join("datasets/appendix_a/plant.json");
    let out = avc(&[
        "c2d",
        plant.to_str().unwrap(),
        "--ts",
        "500e-6",
        "--method",
        "zoh",
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m = avc_ident::model_io::read_model(&out_path).unwrap();
    assert_eq!(m.ts(), Some(5e-4));
    assert!((m.a()[(0, 0)] - 0.7871316128155449).abs() < 1e-12);
    // Refuses to overwrite its input, and leaves it intact.
    let copy = d.join("copy.json");
    std::fs::copy(&plant, &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let out = avc(&[
        "c2d",
        copy.to_str().unwrap(),
        "--ts",
        "5e-4",
        "-o",
        copy.to_str().unwrap(),
    ]);
    assert_refused(&out, &["copy.json", "input"]);
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    // c2d of a discrete model is refused.
    let out = avc(&[
        "c2d",
        out_path.to_str().unwrap(),
        "--ts",
        "5e-4",
        "-o",
        d.join("x.json").to_str().unwrap(),
    ]);
    assert_refused(&out, &["plant_d.json", "continuous"]);
    assert!(!d.join("x.json").exists());
}

#[test]
fn bad_models_fail_with_one_line_naming_file_and_field() {
    let d = crate::common::scratch("models", "bad");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "dims.json",
            r#"{"domain":"continuous","a":[[1,0],[0,1]],"b":[[1],[0]],"c":[[1,0,0]],"d":[[0]]}"#,
            &["dims.json", "c[0]", "expected 2"],
        ),
        (
            "nan.json",
            r#"{"domain":"continuous","a":[[NaN]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            &["nan.json", ":1:"],
        ),
        (
            "inf.json",
            r#"{"domain":"continuous","a":[[1e400]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            &["inf.json"],
        ),
        (
            "malformed.json",
            "{\"domain\": \"continuous\",\n \"a\": [[1]\n",
            &["malformed.json", ":"],
        ),
        (
            "names.json",
            r#"{"domain":"continuous","a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]],"inputs":["a","b"]}"#,
            &["names.json", "field `b[0]`"],
        ),
        (
            "dup.json",
            r#"{"domain":"continuous","a":[[1]],"b":[[1,1]],"c":[[1]],"d":[[0,0]],"inputs":["u","u"]}"#,
            &["dup.json", "duplicated"],
        ),
        (
            "domain.json",
            r#"{"domain":"laplace","a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            &["domain.json", "field `domain`"],
        ),
        (
            "ts.json",
            r#"{"domain":"discrete","ts":-1,"a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            &["ts.json", "ts"],
        ),
    ];
    for (name, text, must) in cases {
        let p = write(&d, name, text);
        assert_refused(&avc(&["inspect", p.to_str().unwrap()]), must);
    }
    let plant = root().join("datasets/appendix_a/plant.json");
    assert_refused(
        &avc(&["inspect", plant.to_str().unwrap(), "--inputs", "piezo3"]),
        &["plant.json", "unknown input `piezo3`"],
    );
    assert_refused(
        &avc(&["inspect", d.join("missing.json").to_str().unwrap()]),
        &["missing.json"],
    );
}

#[test]
fn inspect_prints_the_units_of_measurement_files() {
    let mpstd = root().join("ident/tests/data/uff/mpstd_trimmed.uff");
    let out = crate::common::assert_ran(&avc(&["inspect", mpstd.to_str().unwrap()]));
    assert!(
        out.contains("4 channels, 2000 samples at 3200 Hz")
            && out.contains("1Z (m/s2, Acceleration), 2Z (m/s2, Acceleration)"),
        "{out}"
    );
    // Through CSV (the unit label kept in `# unit.` comments) and back to UFF.
    let d = crate::common::scratch("models", "inspect_units");
    let (csv, uff) = (d.join("acc.csv"), d.join("acc.uff"));
    for (from, to) in [(&mpstd, &csv), (&csv, &uff)] {
        let _ = std::fs::remove_file(to);
        crate::common::assert_ran(&avc(&[
            "convert",
            from.to_str().unwrap(),
            to.to_str().unwrap(),
        ]));
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("# unit.1Z=m/s2\n# unit.2Z=m/s2\n"),
        "{text:.80}"
    );
    let json = crate::common::assert_ran(&avc(&["inspect", uff.to_str().unwrap(), "--json"]));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["kind"], "record");
    assert_eq!(v["channels"][3]["name"], "1Z_2");
    assert_eq!(v["channels"][3]["unit"], "m/s2");
    // A file from before units: every unit not known.
    let old = root().join("datasets/rig/plant_frf.csv");
    let out = crate::common::assert_ran(&avc(&["inspect", old.to_str().unwrap()]));
    assert!(
        out.contains("FRF, 1 outputs x 3 inputs, 2000 lines")
            && out.contains("outputs    ldv (unit not known)"),
        "{out}"
    );
    // A unit comment naming no channel: one line, exit 2.
    let bad = write(
        &d,
        "bad.csv",
        "# unit.acc=m/s2\n# fs_hz=10\ntime_s,ldv\n0,1\n0.1,2\n",
    );
    assert_refused(
        &avc(&["inspect", bad.to_str().unwrap()]),
        &["bad.csv:1:1", "no channel `acc`"],
    );
}
