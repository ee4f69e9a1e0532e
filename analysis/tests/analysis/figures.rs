//! Renders every figure primitive on synthetic data into `target/tmp/figures/` (kept for
//! inspection) and checks the files.

use avc_analysis::figures::{
    bar_figure, coherence_figure, frf_figure, pole_map_figure, singular_value_figure, time_figure,
    BarGroup, BarPanel, Curve, Figure, FrfCurve, FrfPanel, PoleSet, Scale, Style, TimePanel,
};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::path::PathBuf;

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("figures");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Three lightly damped modes with a small delay: a stand-in for a beam's velocity FRF.
fn beam(f: f64, input: usize, detune: f64) -> Complex64 {
    let s = Complex64::new(0.0, 2.0 * PI * f);
    let modes = [(28.0, 0.012, 1.0), (176.0, 0.008, -0.6), (492.0, 0.01, 0.4)];
    let h: Complex64 = modes
        .iter()
        .map(|&(fn_hz, zeta, gain)| {
            let w = 2.0 * PI * fn_hz * detune;
            gain * (1.0 + 0.3 * input as f64) * w * s / (s * s + 2.0 * zeta * w * s + w * w)
        })
        .sum();
    h * (-s * 1e-4).exp()
}

fn check(fig: &Figure, name: &str, must_contain: &[&str]) {
    let files = fig.save(&out_dir().join(name)).unwrap();
    let png = std::fs::read(&files.png).unwrap();
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}: not a PNG");
    // a blank canvas of this size compresses (best PNG compression) to a few kB
    assert!(png.len() > 10_000, "{name}: PNG only {} bytes", png.len());
    assert!(
        svg.starts_with("<svg") && svg.len() > 5_000,
        "{name}: SVG too small"
    );
    for text in must_contain {
        assert!(svg.contains(text), "{name}: SVG lacks `{text}`");
    }
    // deterministic: the same figure gives the same bytes
    assert_eq!(fig.to_png().unwrap(), png, "{name}: PNG not reproducible");
}

#[test]
fn frf_figure_with_three_inputs() {
    let freqs: Vec<f64> = (1..=6400).map(|k| k as f64 * 0.125).collect();
    let meas: Vec<Vec<Complex64>> = (0..3)
        .map(|i| {
            freqs
                .iter()
                .enumerate()
                .map(|(k, &f)| {
                    beam(f, i, 1.0) * (1.0 + 0.05 * ((k * 7919 % 101) as f64 / 101.0 - 0.5))
                })
                .collect()
        })
        .collect();
    let ident: Vec<Vec<Complex64>> = (0..3)
        .map(|i| freqs.iter().map(|&f| beam(f, i, 1.01)).collect())
        .collect();
    let titles = ["Input: piezo 1", "Input: piezo 2", "Input: shaker"];
    let panels: Vec<FrfPanel> = (0..3)
        .map(|i| FrfPanel {
            title: titles[i],
            curves: vec![
                FrfCurve {
                    name: "measured",
                    style: Style::nth(0),
                    freq_hz: &freqs,
                    response: &meas[i],
                },
                FrfCurve {
                    name: "identified (n = 6)",
                    style: Style::nth(2),
                    freq_hz: &freqs,
                    response: &ident[i],
                },
            ],
        })
        .collect();
    let fig = frf_figure(
        "Plant FRF: measured vs identified",
        "Magnitude (dB re 1 m/s/V)",
        &panels,
    )
    .unwrap();
    check(
        &fig,
        "frf",
        &[
            "measured",
            "identified (n = 6)",
            "Frequency (Hz)",
            "Phase (deg)",
            "\n100\n</text>",
        ],
    );
}

#[test]
fn coherence_figure_linear_axis() {
    let freqs: Vec<f64> = (1..=6400).map(|k| k as f64 * 0.125).collect();
    let dip = |f: f64, c: f64| 1.0 - 0.6 / (1.0 + ((f - c) / 2.0).powi(2));
    let coh_ol: Vec<f64> = freqs
        .iter()
        .map(|&f| dip(f, 28.0) * dip(f, 176.0) * dip(f, 492.0) * 0.99)
        .collect();
    let coh_cl: Vec<f64> = freqs.iter().map(|&f| dip(f, 60.0) * 0.97).collect();
    let fig = coherence_figure(
        "Coherence",
        &[
            Curve {
                name: "open loop",
                style: Style::nth(0),
                x: &freqs,
                y: &coh_ol,
            },
            Curve {
                name: "MPC",
                style: Style::nth(1),
                x: &freqs,
                y: &coh_cl,
            },
        ],
        Scale::Linear,
    )
    .unwrap();
    check(&fig, "coherence", &["open loop", "MPC", "Coherence (-)"]);
}

#[test]
fn time_figure_with_limits() {
    let fs = 2000.0;
    let t: Vec<f64> = (0..20_000).map(|k| k as f64 / fs).collect();
    // response to a pulse train (edges at 0, 2.5, 5, 7.5 s) with decay rates per controller
    let resp = |decay: f64| -> Vec<f64> {
        t.iter()
            .map(|&t| {
                let since = t % 2.5;
                let sign = if (t / 2.5) as i64 % 2 == 0 { 1.0 } else { -1.0 };
                sign * 0.02 * (-decay * since).exp() * (2.0 * PI * 28.0 * since).sin()
            })
            .collect()
    };
    let (open, mpc, pid) = (resp(2.0), resp(12.0), resp(6.0));
    let u = |g: f64| -> Vec<f64> { mpc.iter().map(|y| (-g * y).clamp(-200.0, 200.0)).collect() };
    let (u1, u2, p1) = (u(12_000.0), u(6_000.0), u(3_000.0));
    let fig = time_figure(
        "Pulse response",
        &[
            TimePanel {
                ylabel: "Velocity (m/s)",
                curves: vec![
                    Curve {
                        name: "open loop",
                        style: Style::nth(0),
                        x: &t,
                        y: &open,
                    },
                    Curve {
                        name: "MPC",
                        style: Style::nth(1),
                        x: &t,
                        y: &mpc,
                    },
                    Curve {
                        name: "PID",
                        style: Style::nth(2),
                        x: &t,
                        y: &pid,
                    },
                ],
                limit: None,
            },
            TimePanel {
                ylabel: "Piezo 1 (V)",
                curves: vec![
                    Curve {
                        name: "MPC",
                        style: Style::nth(1),
                        x: &t,
                        y: &u1,
                    },
                    Curve {
                        name: "PID",
                        style: Style::nth(2),
                        x: &t,
                        y: &p1,
                    },
                ],
                limit: Some((200.0, "±200 V limit")),
            },
            TimePanel {
                ylabel: "Piezo 2 (V)",
                curves: vec![Curve {
                    name: "MPC",
                    style: Style::nth(1),
                    x: &t,
                    y: &u2,
                }],
                limit: Some((200.0, "±200 V limit")),
            },
        ],
    )
    .unwrap();
    check(
        &fig,
        "time",
        &["Time (s)", "Velocity (m/s)", "±200 V limit", "PID"],
    );
}

#[test]
fn singular_value_figure_marks_the_order() {
    let sv: Vec<f64> = (0..20)
        .map(|i| {
            if i < 6 {
                10f64.powf(2.0 - 0.3 * i as f64)
            } else {
                10f64.powf(-2.5 - 0.05 * i as f64)
            }
        })
        .collect();
    let fig =
        singular_value_figure("Singular values of the projected Hankel matrix", &sv, 6).unwrap();
    check(
        &fig,
        "singular_values",
        &["retained (order 6)", "discarded", "n = 6"],
    );
    assert!(singular_value_figure("x", &sv, 0).is_err());
}

#[test]
fn pole_map_figure_with_zoom() {
    let ts = 5e-4;
    let pole = |f: f64, zeta: f64| {
        let w = 2.0 * PI * f;
        let s = Complex64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        (s * ts).exp()
    };
    let pairs =
        |z: &[Complex64]| -> Vec<Complex64> { z.iter().flat_map(|p| [*p, p.conj()]).collect() };
    let mpc = pairs(&[
        pole(28.0, 0.2),
        pole(176.0, 0.1),
        pole(492.0, 0.05),
        pole(400.0, 0.6),
    ]);
    let lqr = pairs(&[
        pole(28.0, 0.1),
        pole(176.0, 0.05),
        pole(492.0, 0.02),
        pole(300.0, 0.9),
    ]);
    let fig = pole_map_figure(
        "Closed-loop poles",
        &[
            PoleSet {
                name: "MPC",
                style: Style::nth(1),
                poles: &mpc,
            },
            PoleSet {
                name: "LQR",
                style: Style::nth(2),
                poles: &lqr,
            },
        ],
        Some((Complex64::new(0.85, 0.3), 0.35)),
    )
    .unwrap();
    check(&fig, "pole_map", &["MPC", "LQR", "Re z", "Im z"]);
}

#[test]
fn mismatched_data_is_an_error() {
    let x = [1.0, 2.0, 3.0];
    let y = [1.0, 2.0];
    let err = coherence_figure(
        "c",
        &[Curve {
            name: "bad",
            style: Style::nth(0),
            x: &x,
            y: &y,
        }],
        Scale::Log,
    )
    .unwrap_err();
    assert!(err.to_string().contains("bad"));
}

#[test]
fn frf_figure_single_panel_several_controllers() {
    let freqs: Vec<f64> = (1..=6400).map(|k| k as f64 * 0.125).collect();
    let names = ["open loop", "MPC", "MPC + DRC", "PID", "LQG"];
    let damping = [1.0, 0.3, 0.25, 0.6, 0.4];
    let responses: Vec<Vec<Complex64>> = damping
        .iter()
        .map(|&g| {
            freqs
                .iter()
                .map(|&f| beam(f, 0, 1.0 + 0.02 * (1.0 - g)) * g.powf(0.5 + f / 800.0))
                .collect()
        })
        .collect();
    let curves = names
        .iter()
        .zip(&responses)
        .enumerate()
        .map(|(i, (name, h))| FrfCurve {
            name,
            style: Style::nth(i),
            freq_hz: &freqs,
            response: h,
        })
        .collect();
    let fig = frf_figure(
        "Closed-loop FRF, shaker to velocity",
        "Magnitude (dB re 1 m/s/N)",
        &[FrfPanel {
            title: "Disturbance input",
            curves,
        }],
    )
    .unwrap();
    check(&fig, "frf_closed_loop", &["MPC + DRC", "LQG"]);
}

#[test]
fn bar_figure_with_missing_values_and_a_reference() {
    let modes = ["16.1", "77.1", "209.6"].map(String::from);
    let mpc = [Some(42.7), Some(4.4), None];
    let pid = [Some(39.2), Some(-1.4), None];
    let fig = bar_figure(
        "Attenuation per mode",
        &[BarPanel {
            title: None,
            xlabel: "Mode (Hz)",
            categories: &modes,
            ylabel: "Attenuation (dB)",
            groups: vec![
                BarGroup {
                    name: "MPC",
                    style: Style::nth(1),
                    values: &mpc,
                },
                BarGroup {
                    name: "PID",
                    style: Style::nth(3),
                    values: &pid,
                },
            ],
            reference: Some((0.0, "open loop")),
            missing: "not excited",
        }],
    )
    .unwrap();
    check(
        &fig,
        "bars_attenuation",
        &["209.6", "not excited", "open loop", "42.7", "-1.40"],
    );
    // a group with a value per category or it is an error
    let short = [Some(1.0)];
    let bad = bar_figure(
        "t",
        &[BarPanel {
            groups: vec![BarGroup {
                name: "MPC",
                style: Style::nth(1),
                values: &short,
            }],
            ..fig_panel(&modes)
        }],
    );
    assert!(bad.is_err());
}

fn fig_panel(categories: &[String]) -> BarPanel<'_> {
    BarPanel {
        title: None,
        xlabel: "x",
        categories,
        ylabel: "y",
        groups: Vec::new(),
        reference: None,
        missing: "n/a",
    }
}
