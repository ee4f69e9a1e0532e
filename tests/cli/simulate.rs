//! `avc simulate` end to end: a design made by `avc design` on the rig's identified plant, a
//! short run, and the one-line errors for bad names and a missing design.

use crate::common::{assert_refused, avc};
use std::path::{Path, PathBuf};
use std::process::Output;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("avc_simulate_cli_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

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
    let d = dir("run");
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
    std::fs::remove_dir_all(&d).unwrap();
}
