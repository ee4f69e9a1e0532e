//! `avc frf` end to end: a good record gives the expected FRF file; bad input exits 2 with a
//! one-line message.

use crate::common::{assert_refused, avc};
use avc_ident::frf::read_frf;
use avc_ident::record::{write_record, TimeRecord};

/// A deterministic broadband signal (a fixed LCG) and a response delayed by 3 samples and halved.
fn record(n: usize) -> TimeRecord {
    let mut s: u64 = 12345;
    let x: Vec<f64> = (0..n + 3)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    TimeRecord::new(
        1024.0,
        0.0,
        vec!["shaker".into(), "ldv".into()],
        vec![x[3..].to_vec(), x[..n].iter().map(|v| 0.5 * v).collect()],
    )
    .unwrap()
}

#[test]
fn estimates_a_delay_and_reports_averages() {
    let d = crate::common::scratch("frf_cli", "ok");
    let input = d.join("rec.csv");
    write_record(&record(4000), &input, &[]).unwrap();
    let out = d.join("frf.csv");
    let o = avc(&[
        "frf",
        "--input",
        input.to_str().unwrap(),
        "--excitation",
        "shaker",
        "--response",
        "ldv",
        "--nperseg",
        "512",
        "--overlap",
        "0.6667",
        "--fmin",
        "2",
        "--fmax",
        "100",
        "-o",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // noverlap = round(0.6667 * 512) = 341, step 171, K = (4000 - 341) / 171 = 21.
    assert!(
        stdout.contains("21 averages") && stdout.contains("df = 2 Hz"),
        "{stdout}"
    );
    assert!(stdout.contains("2 to 100 Hz (50 lines)"), "{stdout}");
    let frf = read_frf(&out).unwrap();
    assert_eq!(
        (frf.outputs(), frf.inputs()),
        (&["ldv".to_string()][..], &["shaker".to_string()][..])
    );
    for (f, h) in frf.freqs_hz().iter().zip(frf.h()) {
        let expected =
            num_complex::Complex64::from_polar(0.5, -2.0 * std::f64::consts::PI * f * 3.0 / 1024.0);
        assert!(
            (h[(0, 0)] - expected).norm() < 0.02,
            "{f} Hz: {}",
            h[(0, 0)]
        );
    }
    assert!(frf.coherence().is_some());
    // Same command, same bytes.
    let first = std::fs::read(&out).unwrap();
    let o2 = avc(&[
        "frf",
        "--input",
        input.to_str().unwrap(),
        "--excitation",
        "shaker",
        "--response",
        "ldv",
        "--nperseg",
        "512",
        "--overlap",
        "0.6667",
        "--fmin",
        "2",
        "--fmax",
        "100",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o2.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), first);
}

/// Run `avc frf` on `csv` with `extra` arguments; expect exit 2 and a message containing `needle`.
fn fails(name: &str, csv: &str, extra: &[&str], needle: &str) {
    let d = crate::common::scratch("frf_cli", name);
    let input = d.join("rec.csv");
    std::fs::write(&input, csv).unwrap();
    let out = d.join("frf.csv");
    let mut args = vec![
        "frf",
        "--input",
        input.to_str().unwrap(),
        "--nperseg",
        "4",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = avc(&args);
    assert_refused(&o, &[needle]);
    assert!(!out.exists(), "{name}: wrote an output");
}

fn good_rows(n: usize) -> String {
    (0..n)
        .map(|i| {
            format!(
                "{},{},{}\n",
                i as f64 / 8.0,
                (i * 7 % 5) as f64,
                (i * 3 % 7) as f64
            )
        })
        .collect()
}

#[test]
fn bad_input_exits_2_with_a_named_problem() {
    let io = ["--excitation", "u", "--response", "y"];
    let ok = format!("time_s,u,y\n{}", good_rows(16));
    fails(
        "nonuniform",
        "time_s,u,y\n0,1,2\n0.125,1,2\n0.3,1,2\n0.375,1,2\n0.5,1,2\n",
        &io,
        "rec.csv:4:1:",
    );
    fails(
        "nonincreasing",
        "time_s,u,y\n0,1,2\n0.125,1,2\n0.125,1,2\n0.375,1,2\n",
        &io,
        "does not increase",
    );
    fails(
        "nan",
        "time_s,u,y\n0,1,2\n0.125,1,2\n0.25,NaN,2\n0.375,1,2\n",
        &io,
        "rec.csv:4:2:",
    );
    fails(
        "inf",
        "time_s,u,y\n0,1,2\n0.125,inf,2\n0.25,1,2\n0.375,1,2\n",
        &io,
        "not finite",
    );
    fails(
        "short",
        "time_s,u,y\n0,1,2\n0.125,1,2\n0.25,1,2\n",
        &io,
        "shorter than one segment",
    );
    fails(
        "overlap",
        &ok,
        &["--excitation", "u", "--response", "y", "--overlap", "1.0"],
        "overlap fraction",
    );
    fails(
        "unknown",
        &ok,
        &["--excitation", "u", "--response", "ldv"],
        "unknown channel `ldv`",
    );
    fails(
        "duplicated",
        &ok,
        &["--excitation", "u", "--response", "u"],
        "more than once",
    );
    fails(
        "dupheader",
        "time_s,u,u\n0,1,2\n0.125,1,2\n",
        &io,
        "duplicated name `u`",
    );
}

/// `--estimator lpm`: the whole record (not periodic: the 3-sample delay leaves a transient at
/// both ends) gives 0.5 e^{-j w 3 / fs} at every DFT line, with `.std` columns; `--std` adds the
/// Welch standard deviation to an H1 file.
#[test]
fn lpm_estimates_the_delay_without_leakage_and_writes_std() {
    let d = crate::common::scratch("frf_cli", "lpm");
    let input = d.join("rec.csv");
    write_record(&record(4000), &input, &[]).unwrap();
    let out = d.join("frf.csv");
    let io = [
        "frf",
        "--input",
        input.to_str().unwrap(),
        "--excitation",
        "shaker",
        "--response",
        "ldv",
        "--fmin",
        "2",
        "--fmax",
        "100",
        "-o",
        out.to_str().unwrap(),
    ];
    let mut args = io.to_vec();
    args.extend(["--estimator", "lpm"]);
    let o = avc(&args);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // fs / N = 0.256 Hz; lines 8 (2.048 Hz) to 390 (99.84 Hz); one input: 9-line windows.
    assert!(
        stdout.contains("(383 lines)") && stdout.contains("9 lines per window"),
        "{stdout}"
    );
    let frf = read_frf(&out).unwrap();
    let std = frf.std().expect(".std columns");
    for ((f, h), s) in frf.freqs_hz().iter().zip(frf.h()).zip(std) {
        let expected =
            num_complex::Complex64::from_polar(0.5, -2.0 * std::f64::consts::PI * f * 3.0 / 1024.0);
        assert!(
            (h[(0, 0)] - expected).norm() < 1e-3,
            "{f} Hz: {}",
            h[(0, 0)]
        );
        assert!(s[(0, 0)] < 1e-3, "{f} Hz: std {}", s[(0, 0)]);
    }
    let mut args = io.to_vec();
    args.extend(["--nperseg", "512", "--std"]);
    let o = avc(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let frf = read_frf(&out).unwrap();
    assert!(frf.std().is_some() && frf.coherence().is_some());
}

#[test]
fn lpm_with_too_few_lines_exits_2() {
    // 16 samples: DFT lines 1..=8, one input needs a 9-line window.
    let ok = format!("time_s,u,y\n{}", good_rows(16));
    fails(
        "lpm_lines",
        &ok,
        &["--excitation", "u", "--response", "y", "--estimator", "lpm"],
        "too few lines for the local polynomial",
    );
    fails(
        "lpm_dof",
        &ok,
        &[
            "--excitation",
            "u",
            "--response",
            "y",
            "--estimator",
            "lpm",
            "--lpm-half-width",
            "2",
        ],
        "degrees of freedom",
    );
}

/// A bad band is refused where it enters, before any file is read (the input does not exist),
/// with one line naming the argument and the problem: `--fmin/--fmax` of `frf`, `identify`,
/// `impact` and `predict`, `tune --judged`, `rig measure --band`.
fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
    [base, extra].concat()
}

#[test]
fn bad_bands_are_refused_at_the_command_line() {
    let missing = "no_such_input.csv";
    let reversed = "--fmin/--fmax: band 300:100 Hz: the lower edge is above the upper one";
    let refused = |args: &[&str], needle: &str| assert_refused(&avc(args), &[needle]);
    let frf = [
        "frf",
        "--input",
        missing,
        "--excitation",
        "u",
        "--response",
        "y",
        "-o",
        "x.csv",
    ];
    refused(&with(&frf, &["--fmin", "300", "--fmax", "100"]), reversed);
    refused(
        &with(&frf, &["--fmax", "NaN"]),
        "the edges must be finite numbers",
    );
    refused(
        &with(&frf, &["--fmax", "inf"]),
        "the edges must be finite numbers",
    );
    refused(
        &with(&frf, &["--fmin=-1"]),
        "the lower edge must be >= 0 Hz",
    );
    let identify = ["identify", "--frf", missing, "--order", "4", "-o", "m.json"];
    refused(
        &with(&identify, &["--fmin", "300", "--fmax", "100"]),
        reversed,
    );
    let impact = [
        "impact",
        "--input",
        missing,
        "--excitation",
        "f",
        "--response",
        "y",
    ];
    refused(
        &with(
            &impact,
            &[
                "--record-samples",
                "64",
                "--fmin",
                "300",
                "--fmax",
                "100",
                "-o",
                "x.csv",
            ],
        ),
        reversed,
    );
    let predict = ["predict", "--design", missing, "--frf", missing, "-o", "p"];
    refused(
        &with(&predict, &["--fmin", "300", "--fmax", "100"]),
        reversed,
    );
    refused(
        &[
            "tune",
            "--plant-frf",
            missing,
            "--disturbance-frf",
            missing,
            "--judged",
            "800:5",
            "-o",
            "t.json",
        ],
        "--judged: band 800:5 Hz: the lower edge is above the upper one",
    );
    refused(
        &[
            "rig", "measure", "--path", "plant", "--band", "0:nan", "-o", "x.csv",
        ],
        "--band: band 0:NaN Hz: the edges must be finite numbers",
    );
    refused(
        &[
            "rig", "measure", "--path", "plant", "--band", "800", "-o", "x.csv",
        ],
        "--band: band `800`: expected LO:HI in Hz",
    );
}
