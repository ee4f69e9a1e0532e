use super::geometry::*;
use super::ticks::*;
use super::*;
use num_complex::Complex64;

#[test]
fn phase_is_unwrapped_across_the_branch_cut() {
    // a pure delay: the phase falls linearly far below -180 deg
    let h: Vec<Complex64> = (0..200)
        .map(|k| Complex64::from_polar(1.0, -0.1 * k as f64))
        .collect();
    let deg = unwrapped_phase_deg(&h);
    for (k, d) in deg.iter().enumerate() {
        assert!(
            (d + 0.1f64.to_degrees() * k as f64).abs() < 1e-9,
            "k={k}: {d}"
        );
    }
}

#[test]
fn log_ticks_sit_on_decades_with_minor_lines_between() {
    let t = Ticks::log(0.0, 3.0);
    assert_eq!(t.major, vec![0.0, 1.0, 2.0, 3.0]);
    assert_eq!(t.minor.len(), 3 * 9 + 1);
    let labels: Vec<String> = t.major.iter().map(|v| t.label(*v)).collect();
    assert_eq!(labels, ["1", "10", "100", "1000"]);
    // less than two decades: 1-2-5 labels
    let t = Ticks::log(6f64.log10(), 25f64.log10());
    let labels: Vec<String> = t.major.iter().map(|v| t.label(*v)).collect();
    assert_eq!(labels, ["10", "20"]);
}

#[test]
fn linear_ticks_have_round_steps_and_clean_labels() {
    let t = Ticks::linear(-0.022, 0.021, None);
    let labels: Vec<String> = t.major.iter().map(|v| t.label(*v)).collect();
    assert_eq!(labels, ["-0.02", "-0.01", "0.00", "0.01", "0.02"]);
    let t = Ticks::linear(-210.0, 210.0, None);
    assert_eq!(t.major, vec![-200.0, -100.0, 0.0, 100.0, 200.0]);
}

#[test]
fn polylines_are_clipped_to_the_plot_rectangle() {
    let run = [(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, 0.5)];
    let pieces = clip_polyline(&run, (0.0, 3.0), (0.0, 1.0));
    assert_eq!(pieces.len(), 2);
    assert_eq!(pieces[0], vec![(0.0, 0.0), (0.5, 1.0)]);
    assert_eq!(pieces[1], vec![(1.5, 1.0), (2.0, 0.0), (3.0, 0.5)]);
    for p in pieces.iter().flatten() {
        assert!(p.1 >= 0.0 && p.1 <= 1.0);
    }
}

#[test]
fn decimation_keeps_the_envelope() {
    let run: Vec<(f64, f64)> = (0..10_000)
        .map(|k| {
            (
                k as f64,
                if k % 2 == 0 { 1.0 } else { -1.0 } * (k as f64 / 10_000.0),
            )
        })
        .collect();
    let d = decimate(&run, (0.0, 9999.0), 100);
    assert!(d.len() <= 4 * 101);
    let max = d.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    let min = d.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    assert_eq!((min, max), (-0.9999, 0.9998));
}
