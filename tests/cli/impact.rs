//! `avc impact` end to end on the synthetic hammer test of `tests/data/impact/` (made by
//! `make_hammer.py`, seed 15): the clipped hit and the double hit are rejected with their
//! reasons, the H1 of the four good hits matches the independent numpy implementation of the same
//! windows, the exponential window's damping is removed by `avc identify --exp-decay`, and bad
//! input exits 2 with a named problem.

use crate::common::{avc_text as avc, scratch};
use avc_ident::frf::read_frf;

fn data(name: &str) -> String {
    format!("{}/tests/data/impact/{name}", env!("CARGO_MANIFEST_DIR"))
}

const SETTINGS: [&str; 14] = [
    "--excitation",
    "force",
    "--response",
    "acc",
    "--record-samples",
    "2048",
    "--pretrigger",
    "20",
    "--force-window",
    "0.05",
    "--exp-window",
    "0.25",
    "--fmin",
    "2",
];

#[test]
fn rejects_the_clipped_and_the_double_hit_and_matches_numpy() {
    let d = scratch("impact", "good");
    let out = d.join("frf.csv");
    let input = data("hammer.csv");
    let mut args = vec![
        "impact",
        "--input",
        &input,
        "--fmax",
        "400",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend(SETTINGS);
    let (code, stdout, err) = avc(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("6 hit(s) found") && stdout.contains("4 used"),
        "{stdout}"
    );
    assert!(
        stdout.contains("hit   3 at    2.6997 s") && stdout.contains("overload: `force` clipped"),
        "{stdout}"
    );
    assert!(
        stdout.contains("rejected, double hit 0.0298 s after the first"),
        "{stdout}"
    );
    assert!(stdout.contains("--exp-decay 4"), "{stdout}");
    let frf = read_frf(&out).unwrap();
    let reference = read_frf(std::path::Path::new(&data("h1_reference.csv"))).unwrap();
    assert_eq!(frf.freqs_hz(), reference.freqs_hz());
    // Same arithmetic up to the FFT's round-off: 1e-9 of the largest |H1|.
    let big = reference
        .h()
        .iter()
        .map(|h| h[(0, 0)].norm())
        .fold(0.0, f64::max);
    for ((f, a), b) in frf.freqs_hz().iter().zip(frf.h()).zip(reference.h()) {
        assert!(
            (a[(0, 0)] - b[(0, 0)]).norm() < 1e-9 * big,
            "{f} Hz: {} vs {}",
            a[(0, 0)],
            b[(0, 0)]
        );
    }
    assert!(frf.coherence().is_some() && frf.std().is_some());
    // The exponential window added 4 1/s to every pole: removed, the modes are the record's
    // (35 Hz, 2 %; 120 Hz, 1 %).
    let model = d.join("m.json");
    let (code, _, err) = avc(&[
        "identify",
        "--frf",
        out.to_str().unwrap(),
        "--order",
        "4",
        "--exp-decay",
        "4",
        "-o",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let modes = avc_ident::model_io::read_model(&model)
        .unwrap()
        .modes()
        .unwrap();
    for (m, (f, z)) in modes.iter().zip([(35.0, 0.02), (120.0, 0.01)]) {
        assert!((m.freq_hz / f - 1.0).abs() < 2e-3, "{m:?}");
        assert!((m.zeta / z - 1.0).abs() < 0.05, "{m:?}");
    }
}

#[test]
fn bad_hammer_input_exits_2_with_a_named_problem() {
    let d = scratch("impact", "bad");
    let out = d.join("frf.csv");
    let input = data("hammer.csv");
    let quiet = d.join("quiet.csv");
    let rows: String = (0..4096)
        .map(|i| format!("{i},{},{}\n", 1e-3 * ((i * 7919) % 13) as f64, 0.0))
        .collect();
    std::fs::write(&quiet, format!("# fs_hz=2048\nk,force,acc\n{rows}")).unwrap();
    let cases: [(&str, &[&str], &str); 4] = [
        (
            &input,
            &["--record-samples", "100000"],
            "shorter than one hit record",
        ),
        (
            &input,
            &["--record-samples", "2048", "--trigger-level", "1000"],
            "no hit found",
        ),
        (
            quiet.to_str().unwrap(),
            &["--record-samples", "2048"],
            "never rises above the noise",
        ),
        (
            &input,
            &["--record-samples", "2048", "--pretrigger", "4000"],
            "pretrigger",
        ),
    ];
    for (file, extra, needle) in cases {
        let mut args = vec![
            "impact",
            "--input",
            file,
            "--excitation",
            "force",
            "--response",
            "acc",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = avc(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(
            err.contains(needle) && err.trim_end().lines().count() == 1,
            "{extra:?}: {err}"
        );
        assert!(!out.exists());
    }
}
