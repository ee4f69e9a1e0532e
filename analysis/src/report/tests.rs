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
