//! `avc report` on a small synthetic runs directory (open loop and a damped "controlled" run with
//! a command channel and an observer error) and on its RESULTS.json from `avc analyze`, and its
//! bad inputs (exit 2, one line).

use crate::common::{assert_refused, avc};
use avc_analysis::runs::{write_runs, Manifest, RunSet};
use avc_ident::record::TimeRecord;
use std::process::Output;

const FS: f64 = 1000.0;
const MODE_HZ: f64 = 50.0;

/// A resonance at MODE_HZ with damping `zeta` driven by a fixed-seed pseudo-random force.
fn resonance(n: usize, zeta: f64) -> (Vec<f64>, Vec<f64>) {
    let mut s = 7u64;
    let d: Vec<f64> = (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let wt = 2.0 * std::f64::consts::PI * MODE_HZ / FS;
    let r = (-zeta * wt).exp();
    let mut y = vec![0.0; n];
    for k in 2..n {
        y[k] = 2.0 * r * wt.cos() * y[k - 1] - r * r * y[k - 2] + d[k - 1];
    }
    (d, y)
}

fn runs_dir(name: &str) -> crate::common::Scratch {
    let n = 8000;
    let (d, open) = resonance(n, 0.01);
    let (_, controlled) = resonance(n, 0.1);
    let u: Vec<f64> = controlled
        .iter()
        .map(|v| (-50.0 * v).clamp(-200.0, 200.0))
        .collect();
    let err: Vec<f64> = controlled.iter().map(|v| 0.01 * v).collect();
    let names = ["shaker", "piezo1", "piezo1_cmd", "ldv", "output_error"].map(String::from);
    let rec = |y: Vec<f64>, u: Vec<f64>, e: Vec<f64>| {
        TimeRecord::new(FS, 0.0, names.to_vec(), vec![d.clone(), u.clone(), u, y, e]).unwrap()
    };
    let set = RunSet {
        manifest: Manifest {
            scenario: "synthetic".into(),
            controllers: vec!["open".into(), "mpc".into()],
            disturbance: "shaker".into(),
            output: "ldv".into(),
            actuators: vec!["piezo1".into()],
            u_max: 200.0,
            modes_hz: vec![MODE_HZ],
            excitation_hz: None,
            description: None,
            faults: Vec::new(),
        },
        runs: vec![
            ("open".into(), rec(open, vec![0.0; n], vec![0.0; n])),
            ("mpc".into(), rec(controlled, u, err)),
        ],
    };
    let dir = crate::common::scratch("report_cli", name);
    write_runs(&set, &dir).unwrap();
    dir
}

#[test]
fn draws_every_figure_of_a_runs_dir() {
    let runs = runs_dir("runs");
    let out = runs.with_file_name(format!(
        "{}_out",
        runs.file_name().unwrap().to_string_lossy()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let o = avc(&[
        "report",
        runs.to_str().unwrap(),
        "--window",
        "1:3",
        "--fmax",
        "400",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in [
        "response",
        "efforts",
        "commands",
        "observer_error",
        "closed_loop_frf",
        "closed_loop_coherence",
        "controller_frf",
    ] {
        for ext in ["png", "svg"] {
            let f = out.join(format!("{stem}.{ext}"));
            assert!(
                f.metadata().is_ok_and(|m| m.len() > 1000),
                "{}",
                f.display()
            );
        }
    }
    // no d_estimate channel: no estimation-error figure
    assert!(!out.join("estimation_error.png").exists());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn draws_the_figures_of_a_results_json() {
    let runs = runs_dir("results");
    let results = runs.join("RESULTS.json");
    let o = avc(&[
        "analyze",
        runs.to_str().unwrap(),
        "-o",
        results.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = runs.join("figures");
    let o = avc(&[
        "report",
        results.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in ["attenuation", "rms_ratio", "actuators"] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}: not a PNG");
        // a blank canvas of this size compresses (best PNG compression) to a few kB
        assert!(png.len() > 10_000, "{stem}: PNG only {} bytes", png.len());
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        // the legend names the controller
        assert!(svg.contains("MPC"), "{stem}: SVG lacks the legend");
    }
    // the time-record options do not apply to a RESULTS.json
    let o = avc(&[
        "report",
        results.to_str().unwrap(),
        "--window",
        "1:2",
        "-o",
        out.to_str().unwrap(),
    ]);
    one_line_error(&o, "runs directory");
}

fn one_line_error(o: &Output, needle: &str) {
    assert_refused(o, &[needle]);
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let base = crate::common::scratch("report_cli", "bad");
    let out = base.join("out");
    let out = out.to_str().unwrap();
    // a missing runs directory
    let missing = base.join("missing");
    one_line_error(
        &avc(&["report", missing.to_str().unwrap(), "-o", out]),
        "manifest.json",
    );
    // a file that is not JSON, and JSON of another shape, given as a RESULTS.json
    let results = base.join("results.json");
    for (text, needle) in [
        ("controller,rms\n", "expected value"),
        ("{}\n", "missing field `format`"),
    ] {
        std::fs::write(&results, text).unwrap();
        let o = avc(&["report", results.to_str().unwrap(), "-o", out]);
        one_line_error(&o, "not a RESULTS.json of `avc analyze`");
        one_line_error(&o, needle);
        assert!(String::from_utf8_lossy(&o.stderr).contains("results.json"));
    }
    // a manifest naming a channel the runs lack
    let runs = runs_dir("badmanifest");
    let m = runs.join("manifest.json");
    let text = std::fs::read_to_string(&m)
        .unwrap()
        .replace("\"ldv\"", "\"acc\"");
    std::fs::write(&m, text).unwrap();
    one_line_error(&avc(&["report", runs.to_str().unwrap(), "-o", out]), "acc");
}
