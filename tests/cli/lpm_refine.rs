//! Issue 15 end to end: a rig record through `avc frf --estimator lpm` and `avc identify` (mode-1
//! damping against the truth), `--refine ml` (cost, mode standard deviations, the ldv/piezo2 zeros
//! near 50 Hz), and the named errors of the new options.

use crate::common::{avc_text as avc, scratch};
use avc_analysis::rig::config::RigConfig;
use avc_analysis::rig::truth::TruthModel;
use avc_ident::model_io::read_model;
use avc_ident::zeros::channel_zeros;
use num_complex::Complex64;

fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

/// The zero of ldv/piezo2 nearest 50 Hz (upper half plane).
fn zero_near_50_hz(model: &avc_ident::lti::StateSpace) -> Complex64 {
    let y = model.outputs().iter().position(|n| n == "ldv").unwrap();
    let u = model.inputs().iter().position(|n| n == "piezo2").unwrap();
    channel_zeros(model, y, u)
        .unwrap()
        .into_iter()
        .filter(|z| z.im > 0.0)
        .min_by(|a, b| {
            let d = |z: &Complex64| (z.norm() / (2.0 * std::f64::consts::PI) - 50.0).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap()
}

/// The fit in dB of the printed line that starts with `prefix`: `... (-35.0 dB) ...`.
fn overall_db(out: &str, prefix: &str) -> f64 {
    let l = out
        .lines()
        .find(|l| l.trim_start().starts_with(prefix))
        .expect(out);
    l.split('(')
        .nth(1)
        .unwrap()
        .split(" dB")
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// The rig measurement (plant path, 0-250 Hz, 60 averages' worth of samples, seed 1):
/// Hann H1 puts mode 1 at 0.851 % damping (truth 0.730 %); the LPM on the same record gets it
/// within 5 % (0.7295 % measured). The order-6 model refined by ML with D estimated puts the
/// ldv/piezo2 zero pair near 50 Hz in the left half plane within 5 % of the truth's (50.17 Hz vs
/// 50.22 Hz measured) and fits better than the subspace model it starts from: D carries the
/// residual of the modes outside the band (about 0.005-0.007 m/s/V over the band on ldv/piezo2,
/// nearly constant); with `--d-zero` that residual has nowhere to go and the pair moves to the
/// right half plane (README).
#[test]
fn rig_record_through_lpm_gets_mode_1_damping_and_the_50_hz_zero() {
    let d = scratch("lpm_refine", "rig");
    let (rec, h1, lpm) = (d.join("rec.csv"), d.join("h1.csv"), d.join("lpm.csv"));
    let (code, _, err) = avc(&[
        "rig",
        "measure",
        "--path",
        "plant",
        "--band",
        "0:250",
        "--averages",
        "60",
        "--seed",
        "1",
        "-o",
        s(&h1),
        "--record",
        s(&rec),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = avc(&[
        "frf",
        "--input",
        s(&rec),
        "--excitation",
        "piezo1,piezo2,shaker",
        "--response",
        "ldv",
        "--estimator",
        "lpm",
        "--fmin",
        "1",
        "--fmax",
        "250",
        "-o",
        s(&lpm),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("17 lines per window, 5 dof"), "{out}");
    let truth = TruthModel::new(&RigConfig::default()).unwrap();
    let zeta1 = truth.zeta[0];
    let model = d.join("m6.json");
    let (code, out, err) = avc(&[
        "identify",
        "--frf",
        s(&lpm),
        "--order",
        "6",
        "--fmax",
        "250",
        "--d-zero",
        "-o",
        s(&model),
    ]);
    assert_eq!(code, 0, "{err}");
    // D = 0 leaves the out-of-band residual no place: the right-half-plane pair is named.
    assert!(
        out.contains("note: ldv/piezo2: right-half-plane zero(s)"),
        "{out}"
    );
    let m6 = read_model(&model).unwrap();
    let mode1 = m6.modes().unwrap()[0];
    assert!(
        (mode1.zeta / zeta1 - 1.0).abs() < 0.05,
        "mode 1 damping {} vs truth {zeta1}",
        mode1.zeta
    );
    let refined = d.join("m6_refined.json");
    let (code, out, err) = avc(&[
        "identify",
        "--frf",
        s(&lpm),
        "--order",
        "6",
        "--fmax",
        "250",
        "--refine",
        "ml",
        "-o",
        s(&refined),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("refinement (ML"), "{out}");
    assert!(
        overall_db(&out, "overall:") < overall_db(&out, "subspace model before"),
        "{out}"
    );
    let z = zero_near_50_hz(&read_model(&refined).unwrap());
    let zt = zero_near_50_hz(&truth.sys);
    assert!(z.re < 0.0, "zero {z} in the right half plane");
    assert!(
        (z.norm() / zt.norm() - 1.0).abs() < 0.05,
        "zero {z} vs truth {zt}"
    );
}

/// `--refine ml` on the embedded plant FRF: the cost drops, the fit does not get worse, and every
/// mode gets a standard deviation.
#[test]
fn refine_ml_lowers_the_cost_on_the_rig_plant() {
    let d = scratch("lpm_refine", "refine");
    let frf = concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/rig/plant_frf.csv");
    let out_model = d.join("m.json");
    let (code, out, err) = avc(&[
        "identify",
        "--frf",
        frf,
        "--order",
        "6",
        "--fmax",
        "250",
        "--d-zero",
        "--refine",
        "ml",
        "-o",
        s(&out_model),
    ]);
    assert_eq!(code, 0, "{err}");
    let line = out
        .lines()
        .find(|l| l.starts_with("refinement (ML"))
        .expect(&out);
    let costs: Vec<f64> = line
        .split("cost ")
        .nth(1)
        .unwrap()
        .split(" (")
        .next()
        .unwrap()
        .split(" -> ")
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(costs[1] < costs[0], "{line}");
    assert!(
        overall_db(&out, "overall:") <= overall_db(&out, "subspace model before refinement"),
        "{out}"
    );
    assert!(out.contains("std [Hz]"), "{out}");
}

#[test]
fn new_options_reject_bad_input_with_exit_2() {
    let d = scratch("lpm_refine", "bad");
    let frf = concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/rig/plant_frf.csv");
    let m = d.join("m.json");
    let cases: [(&[&str], &str); 3] = [
        (&["--weight", "std"], "no .std columns"),
        (
            &["--refine", "ml", "--domain", "discrete", "--ts", "0.0005"],
            "continuous model",
        ),
        (&["--exp-decay=-1"], "--exp-decay must be"),
    ];
    for (extra, needle) in cases {
        let mut args = vec![
            "identify",
            "--frf",
            frf,
            "--order",
            "6",
            "--fmax",
            "250",
            "-o",
            s(&m),
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = avc(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(
            err.contains(needle) && err.trim_end().lines().count() == 1,
            "{extra:?}: {err}"
        );
    }
}
