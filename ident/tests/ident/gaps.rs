//! Records with gaps (issue 17): `NaN` marks a missing sample in a record read or built "with
//! gaps" (refused otherwise), and Welch leaves the segments holding one out of the average.

use avc_ident::band::Band;
use avc_ident::record::{parse_record, parse_record_with_gaps, TimeRecord};
use avc_ident::spectral::{
    estimate_frf, Detrend, Estimator, Overlap, SpectralError, Welch, WelchConfig,
};
use avc_ident::table::Delimiter;
use avc_ident::window::Window;
use std::path::Path;

const CSV: &str = "# fs_hz=10\ntime_s,u,y\n0,1,2\n0.1,NaN,3\n0.2,2,4\n";

#[test]
fn nan_is_a_missing_sample_only_in_a_record_with_gaps() {
    let p = Path::new("run.csv");
    assert!(parse_record(CSV, p).is_err());
    let r = parse_record_with_gaps(CSV, p, Delimiter::Auto).unwrap();
    assert!(r.channel("u").unwrap()[1].is_nan());
    assert!(parse_record_with_gaps(&CSV.replace("NaN", "inf"), p, Delimiter::Auto).is_err());
    assert!(parse_record_with_gaps(&CSV.replace("0.1,NaN", "NaN,1"), p, Delimiter::Auto).is_err());
    let data = vec![vec![1.0, f64::NAN], vec![1.0, 2.0]];
    let names = vec!["u".to_string(), "y".to_string()];
    assert!(TimeRecord::new(10.0, 0.0, names.clone(), data.clone()).is_err());
    assert!(TimeRecord::with_gaps(10.0, 0.0, names, data).is_ok());
}

/// A record of 16 segments without overlap whose 6th segment holds a NaN: the estimate is
/// the one of the 15 complete segments (the same as the record without that segment).
#[test]
fn welch_drops_the_segments_with_a_missing_sample() {
    let n = 64;
    let x: Vec<f64> = (0..16 * n)
        .map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0)
        .collect();
    let y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, v)| v + if k > 0 { 0.5 * x[k - 1] } else { 0.0 })
        .collect();
    let config = WelchConfig {
        nperseg: n,
        overlap: Overlap::Samples(0),
        window: Window::Hann,
        detrend: Detrend::Constant,
    };
    let (mut xg, yg) = (x.clone(), y.clone());
    xg[5 * n + 10] = f64::NAN;
    let names = vec!["x".to_string(), "y".to_string()];
    let gapped = TimeRecord::with_gaps(100.0, 0.0, names.clone(), vec![xg, yg]).unwrap();
    let cut = |v: &[f64]| [&v[..5 * n], &v[6 * n..]].concat();
    let complete = TimeRecord::new(100.0, 0.0, names, vec![cut(&x), cut(&y)]).unwrap();
    let a = estimate_frf(&gapped, &["x"], &["y"], &config, Estimator::H1, Band::ALL).unwrap();
    let b = estimate_frf(&complete, &["x"], &["y"], &config, Estimator::H1, Band::ALL).unwrap();
    assert_eq!((a.averages, a.dropped_segments), (15, 1));
    assert_eq!((b.averages, b.dropped_segments), (15, 0));
    for (ha, hb) in a.frf.h().iter().zip(b.frf.h()) {
        assert!((ha[(0, 0)] - hb[(0, 0)]).norm() <= 1e-12 * hb[(0, 0)].norm().max(1.0));
    }
    let all_nan = vec![f64::NAN; 2 * n];
    let mut w = Welch::new(100.0, &config).unwrap();
    assert_eq!(
        w.cross_spectra(&[&all_nan]).unwrap_err(),
        SpectralError::NoCompleteSegment { segments: 2 }
    );
}
