//! `avc simulate` end to end: a design made by `avc design` on the rig's identified plant, a
//! short run, and the one-line errors for bad names and a missing design.

use crate::common::{arg, assert_refused, avc};
use std::path::{Path, PathBuf};
use std::process::Output;

/// `avc design` on the identified rig plant with the rig's settings
/// (`datasets/rig/design.toml`, the README's pipeline).
fn design(d: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = root.join("datasets/rig/design.toml");
    let out = d.join("design.json");
    let o = avc(&[
        "design",
        "--plant",
        root.join("analysis/tests/data/rig_plant.json")
            .to_str()
            .unwrap(),
        "--disturbance",
        root.join("datasets/appendix_a/disturbance.json")
            .to_str()
            .unwrap(),
        "--config",
        config.to_str().unwrap(),
        "--timing-steps",
        "10",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn one_line_error(o: &Output, needle: &str) {
    assert_refused(o, &[needle]);
}

#[test]
fn short_run_and_errors() {
    let d = crate::common::scratch("simulate_cli", "run");
    let design = design(&d);
    let runs = d.join("runs");
    let args = |scenario: &'static str, controllers: &'static str| {
        vec![
            "simulate".to_string(),
            "--design".into(),
            design.to_str().unwrap().into(),
            "--scenario".into(),
            scenario.into(),
            "--controllers".into(),
            controllers.into(),
            "--duration".into(),
            "2".into(),
            "-o".into(),
            runs.to_str().unwrap().into(),
        ]
    };
    let run = |a: Vec<String>| avc(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let o = run(args("random", "open,mpc-drc"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let set = avc_analysis::runs::read_runs(
        &runs,
        avc_ident::import::Format::Auto,
        &avc_ident::import::RecordOptions::default(),
    )
    .unwrap();
    assert_eq!(set.manifest.controllers, ["open", "mpc-drc"]);
    assert_eq!(set.manifest.u_max, 200.0);
    assert_eq!(set.runs[0].1.len(), 4000);
    let mpc = set.run("mpc-drc").unwrap();
    assert!(mpc.channel("d_estimate").is_ok() && mpc.channel("output_error").is_ok());
    let first = std::fs::read(runs.join("mpc-drc.csv")).unwrap();
    let o = run(args("random", "open,mpc-drc"));
    assert!(o.status.success());
    assert_eq!(
        std::fs::read(runs.join("mpc-drc.csv")).unwrap(),
        first,
        "same bytes"
    );

    one_line_error(&run(args("pulses", "open")), "unknown scenario `pulses`");
    one_line_error(
        &run(args("pulse", "open,hinf")),
        "unknown controller `hinf`",
    );
    let o = avc(&[
        "simulate",
        "--design",
        d.join("missing.json").to_str().unwrap(),
        "--scenario",
        "pulse",
        "-o",
        runs.to_str().unwrap(),
    ]);
    one_line_error(&o, "missing.json");
    std::fs::write(d.join("bad.json"), "{\"format\": \"avc-design-0\"}").unwrap();
    let o = avc(&[
        "simulate",
        "--design",
        d.join("bad.json").to_str().unwrap(),
        "--scenario",
        "pulse",
        "-o",
        runs.to_str().unwrap(),
    ]);
    one_line_error(&o, "bad.json");
}

/// Issue 17: `--fault` injects faults and the manifest lists them; the faulted runs (a laser
/// dropout in the output, NaN in the observer telemetry where the MPC rejected samples) go
/// through `avc analyze` and `avc report`, also as a recorded lab run whose manifest does not
/// know the faults; bad specifications are one-line errors.
#[test]
fn faulted_runs_are_analyzed_and_reported() {
    let d = crate::common::scratch("simulate_cli", "faults");
    let design = design(&d);
    let runs = d.join("runs");
    let simulate = |extra: &[&str]| {
        let mut a = vec![
            "simulate",
            "--design",
            design.to_str().unwrap(),
            "--scenario",
            "random",
            "--controllers",
            "open,mpc",
            "--duration",
            "6",
            "-o",
            runs.to_str().unwrap(),
        ];
        a.extend(extra);
        avc(&a)
    };
    let o = simulate(&[
        "--fault",
        "ldv-dropout@2+0.05",
        "--fault",
        "piezo1-open@3+1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest = std::fs::read_to_string(runs.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"ldv-dropout@2+0.05\""), "{manifest}");
    let mpc = std::fs::read_to_string(runs.join("mpc.csv")).unwrap();
    assert!(mpc.contains("NaN"), "the dropout is recorded as NaN");

    let results = d.join("results.json");
    let ok = |args: &[&str]| {
        let o = avc(args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let text = ok(&["analyze", arg(&runs), "-o", arg(&results)]);
    assert!(
        text.contains("fault ldv-dropout@2+0.05: 2 s .. 2.05 s"),
        "{text}"
    );
    assert!(
        text.contains("Welch segments with a missing sample dropped"),
        "{text}"
    );
    let r = avc_analysis::evaluate::read_results(&results).unwrap();
    assert_eq!(r.faults.len(), 2);
    assert!(r.runs.iter().all(|run| run.output_rms.is_finite()));
    let figures = d.join("figures");
    ok(&["report", arg(&runs), "-o", arg(&figures)]);

    // the same runs as a lab would record them: gaps, no fault list
    let mut m: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    m.as_object_mut().unwrap().remove("faults");
    std::fs::write(runs.join("manifest.json"), m.to_string()).unwrap();
    let text = ok(&["analyze", arg(&runs), "-o", arg(&results)]);
    assert!(text.contains("mpc: 100 samples left out"), "{text}");
    ok(&["report", arg(&runs), "-o", arg(&figures)]);
    ok(&["report", arg(&results), "-o", arg(&figures.join("numbers"))]);

    for (spec, needle) in [
        ("ldv-melt@1+1", "unknown kind `ldv-melt`"),
        (
            "ldv-dropout@1+-1",
            "DURATION must be a number of seconds >= 0",
        ),
        ("ldv-dropout@1", "expected KIND@START+DURATION"),
        (
            "acc-dropout@1+1",
            "the rig has no measured output `acc` (it has: ldv)",
        ),
        (
            "piezo3-open@1+1",
            "the rig has no actuator `piezo3` (it has: piezo1, piezo2)",
        ),
    ] {
        one_line_error(&simulate(&["--fault", spec]), needle);
    }
}
