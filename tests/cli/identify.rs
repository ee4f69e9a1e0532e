//! `avc identify` end to end: a good FRF gives a model file; bad input exits 2 with one line.

use std::path::{Path, PathBuf};

/// FRF CSV of two modes (16 and 77 Hz), outputs `ldv`, inputs `piezo1`, `shaker`, on `lines`
/// lines from 0 to 250 Hz; `edit` may alter the rows.
fn write_frf(dir: &Path, lines: usize, edit: impl Fn(usize, &mut Vec<String>)) -> PathBuf {
    let modes = [(16.0, 0.01, [1.0, 0.5]), (77.0, 0.005, [0.3, -0.8])];
    let mut text = String::from(
        "# two-mode test FRF\nfreq_hz,ldv/piezo1.re,ldv/piezo1.im,ldv/shaker.re,ldv/shaker.im\n",
    );
    for k in 0..lines {
        let f = 250.0 * k as f64 / (lines - 1) as f64;
        let s = num_complex::Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let mut row = vec![format!("{f:e}")];
        for j in 0..2 {
            let g: num_complex::Complex64 = modes
                .iter()
                .map(|(fm, z, r)| {
                    let w = 2.0 * std::f64::consts::PI * fm;
                    r[j] * s / (s * s + 2.0 * z * w * s + w * w)
                })
                .sum();
            row.push(format!("{:e}", g.re));
            row.push(format!("{:e}", g.im));
        }
        edit(k, &mut row);
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let path = dir.join("frf.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn avc(args: &[&str]) -> (i32, String, String) {
    let out = crate::common::avc(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn identifies_two_modes_and_writes_a_model() {
    let dir = crate::common::scratch("identify", "good");
    let frf = write_frf(&dir, 501, |_, _| {});
    let model = dir.join("model.json");
    let (code, stdout, stderr) = avc(&[
        "identify",
        "--frf",
        frf.to_str().unwrap(),
        "--order",
        "auto",
        "--q",
        "16",
        "--d-zero",
        "-o",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("order 4"), "{stdout}");
    assert!(
        stdout.contains("16.0000") && stdout.contains("77.0000"),
        "{stdout}"
    );
    assert!(stdout.contains("ldv/shaker"), "{stdout}");
    let sys = avc_ident::model_io::read_model(&model).unwrap();
    assert_eq!(sys.inputs(), ["piezo1", "shaker"]);
    assert_eq!(sys.outputs(), ["ldv"]);
    let modes = sys.modes().unwrap();
    assert!((modes[0].freq_hz - 16.0).abs() < 1e-6 && (modes[1].zeta - 0.005).abs() < 1e-8);
    // Channel selection and a discrete model from the same data.
    let (code, stdout, stderr) = avc(&[
        "identify",
        "--frf",
        frf.to_str().unwrap(),
        "--order",
        "4",
        "--inputs",
        "shaker",
        "--domain",
        "discrete",
        "--ts",
        "0.001",
        "-o",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("arbitrary frequencies"), "{stdout}");
    let sys = avc_ident::model_io::read_model(&model).unwrap();
    assert_eq!(sys.inputs(), ["shaker"]);
    assert_eq!(sys.ts(), Some(0.001));
}

/// Exit code 2 and a one-line message containing `needle`.
fn fails(args: &[&str], needle: &str) {
    crate::common::assert_refused(&crate::common::avc(args), &[needle]);
}

#[test]
fn bad_input_exits_2() {
    let dir = crate::common::scratch("identify", "bad");
    let out = dir.join("model.json");
    let out = out.to_str().unwrap();
    let good = write_frf(&dir, 501, |_, _| {});
    let good = good.to_str().unwrap().to_string();
    let run = |order: &str, extra: &[&str], needle: &str| {
        let mut args = vec!["identify", "--frf", &good, "--order", order, "-o", out];
        args.extend_from_slice(extra);
        fails(&args, needle);
    };
    run("0", &[], "order must be at least 1");
    run("6", &["--q", "5"], "above what the data supports");
    run("30", &["--q", "40"], "above what the data supports");
    run("4", &["--fmax", "3"], "too few frequencies");
    run("4", &["--inputs", "piezo9"], "unknown input `piezo9`");
    run("4", &["--domain", "discrete"], "needs --ts");
    run("4", &["--weight", "coherence"], "no .coh columns");

    let nan = crate::common::scratch("identify", "nan");
    let path = write_frf(&nan, 101, |k, row| {
        if k == 7 {
            row[1] = "NaN".into();
        }
    });
    fails(
        &[
            "identify",
            "--frf",
            path.to_str().unwrap(),
            "--order",
            "4",
            "-o",
            out,
        ],
        "not finite",
    );
    let dup = crate::common::scratch("identify", "dup");
    let path = write_frf(&dup, 101, |k, row| {
        if k == 9 {
            row[0] = "1e0".into();
        }
    });
    fails(
        &[
            "identify",
            "--frf",
            path.to_str().unwrap(),
            "--order",
            "4",
            "-o",
            out,
        ],
        "increas",
    );
}

#[test]
fn plot_draws_the_fit_and_report_draws_an_frf() {
    let dir = crate::common::scratch("identify", "plot");
    let frf = crate::common::root().join("datasets/rig/plant_frf.csv");
    let model = dir.join("m.json");
    let plots = dir.join("fit");
    let (code, stdout, stderr) = avc(&[
        "identify",
        "--frf",
        frf.to_str().unwrap(),
        "--order",
        "6",
        "--fmax",
        "250",
        "--d-zero",
        "-o",
        model.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    for stem in ["fit_frf", "fit_coherence", "singular_values"] {
        for ext in ["png", "svg"] {
            let f = plots.join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&f).unwrap().len() > 1000,
                "{}",
                f.display()
            );
            assert!(stdout.contains(&f.display().to_string()));
        }
    }
    let svg = std::fs::read_to_string(plots.join("fit_frf.svg")).unwrap();
    assert!(svg.contains("ldv / shaker") && svg.contains("model"));
    let report = dir.join("report");
    let (code, _, stderr) = avc(&[
        "report",
        frf.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
        "-o",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(report.join("fit_frf.png").exists() && report.join("fit_coherence.png").exists());
    assert!(!report.join("singular_values.png").exists());
}
