use super::traces::mark_coincident;
use super::windows::sweep_of;
use super::*;
use crate::figures::{Dash, Style};
use crate::runs::Manifest;
use avc_ident::band::Band;
use avc_ident::record::TimeRecord;

#[test]
fn coincident_curves_are_named_in_the_legend() {
    let a = [0.0, 1.0, -1.0];
    let b = [0.0, 1.001, -1.0];
    let c = [0.0, 0.5, -1.0];
    let mut labels = vec!["MPC".to_string(), "MPC+DRC".into(), "PID".into()];
    let mut styles = vec![Style::nth(0), Style::nth(0), Style::nth(3)];
    mark_coincident(&mut labels, &mut styles, &[&a, &b, &c], 0.005);
    assert_eq!(labels, ["MPC", "MPC+DRC (dashed, on MPC)", "PID"]);
    assert_eq!(styles[1].dash, Dash::Long);
    assert_eq!((styles[0], styles[2]), (Style::nth(0), Style::nth(3)));
}

#[test]
fn simulated_scenarios_are_recognised_by_name_and_band() {
    let record =
        |n: usize| TimeRecord::new(2000.0, 0.0, vec!["shaker".into()], vec![vec![0.0; n]]).unwrap();
    let rec = record(24_000);
    let set = |scenario: &str, band: Option<(f64, f64)>| RunSet {
        manifest: Manifest {
            scenario: scenario.into(),
            controllers: vec!["open".into()],
            disturbance: "shaker".into(),
            output: "shaker".into(),
            actuators: vec![],
            u_max: 200.0,
            modes_hz: vec![16.0],
            excitation_hz: band.map(|(lo, hi)| Band::new(lo, hi).unwrap()),
            description: None,
            faults: Vec::new(),
        },
        runs: vec![("open".into(), rec.clone())],
    };
    assert_eq!(
        default_window(&set("pulse", Some((0.0, 1000.0)))),
        Some(PULSE_WINDOW)
    );
    let sat = set("saturation", Some((6.0, 25.0)));
    assert_eq!(sweep_of(&sat).map(|c| (c.f0, c.f1)), Some((6.0, 25.0)));
    // A user's runs that only share the name are not taken for the simulated scenario.
    assert!(sweep_of(&set("saturation", Some((5.0, 30.0)))).is_none());
    assert_eq!(default_window(&set("pulse", None)), None);
    // a preview run ending before the window: the whole record
    let mut short = set("random", Some((0.0, 800.0)));
    assert_eq!(default_window(&short), Some(RANDOM_WINDOW));
    short.runs[0].1 = record(100);
    assert_eq!(default_window(&short), None);
}

#[test]
fn fit_figure_magnitude_axis_carries_the_frf_units() {
    use avc_ident::frf::Frf;
    use avc_ident::units::Unit;
    use faer::Mat;
    use num_complex::Complex64;
    let freqs: Vec<f64> = (1..200).map(|k| k as f64).collect();
    let h = freqs
        .iter()
        .map(|&f| {
            Mat::from_fn(1, 2, |_, j| {
                let s = Complex64::new(0.0, f);
                (1.0 + j as f64) / (s * s + 2.0 * s + 2500.0)
            })
        })
        .collect();
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let frf = Frf::new(
        freqs,
        names(&["ldv"]),
        names(&["piezo1", "shaker"]),
        h,
        None,
    )
    .unwrap();
    let unit = |s: &str| Unit::new(s).unwrap();
    let dir = std::env::temp_dir().join(format!("avc_fit_units_{}", std::process::id()));
    let svg = |frf: &Frf, case: &str| {
        let what = FitInputs {
            model: None,
            singular_values: None,
            source: "test",
        };
        let out = dir.join(case);
        std::fs::create_dir_all(&out).unwrap();
        write_fit_figures(frf, &what, &out).unwrap();
        std::fs::read_to_string(out.join("fit_frf.svg")).unwrap()
    };
    // Units not known: the old label.
    let plain = svg(&frf, "plain");
    assert!(plain.contains("Magnitude (dB)") && !plain.contains("|H|"));
    // One unit for every pair: on the axis.
    let same = frf
        .clone()
        .with_units(vec![unit("m/s")], vec![unit("V"), unit("V")])
        .unwrap();
    let text = svg(&same, "same");
    assert!(
        text.contains("|H| (dB re 1 m/s / V)"),
        "no unit on the axis"
    );
    // Different units: in the panel titles.
    let mixed = frf
        .with_units(vec![unit("m/s")], vec![unit("V"), unit("N")])
        .unwrap();
    let text = svg(&mixed, "mixed");
    assert!(text.contains("Magnitude (dB)") && text.contains("ldv / shaker (m/s / N)"));
    std::fs::remove_dir_all(&dir).ok();
}
