use super::*;
use avc_ident::band::Band;

fn band(lo: f64, hi: f64) -> Band {
    Band::new(lo, hi).unwrap()
}
use avc_ident::frf::Frf;
use avc_ident::spectral::{Detrend, Overlap, WelchConfig};
use avc_ident::window::Window;

#[test]
fn a_nan_coherence_survives_json_as_null() {
    let m = ModeResult {
        freq_hz: 16.1,
        open_coherence: f64::NAN,
        excited: false,
        attenuation: None,
    };
    let json = serde_json::to_string(&m).unwrap();
    assert!(json.contains("\"open_coherence\":null"), "{json}");
    let back: ModeResult = serde_json::from_str(&json).unwrap();
    assert!(back.open_coherence.is_nan() && back.attenuation.is_none());
}
use faer::Mat;
use num_complex::Complex64;

/// A one-channel FRF of a sum of resonances `sum_k g_k / (1 - (f/f_k)^2 + 2 j zeta (f/f_k))`.
fn resonances(f: &[f64], modes: &[(f64, f64, f64)]) -> Frf {
    let h = f
        .iter()
        .map(|&x| {
            let v: Complex64 = modes
                .iter()
                .map(|&(fk, zk, gk)| gk / Complex64::new(1.0 - (x / fk).powi(2), 2.0 * zk * x / fk))
                .sum();
            Mat::from_fn(1, 1, |_, _| v)
        })
        .collect();
    Frf::new(f.to_vec(), vec!["y".into()], vec!["d".into()], h, None).unwrap()
}

#[test]
fn attenuation_of_added_damping() {
    let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
    let open = resonances(&f, &[(16.0, 0.01, 1.0), (77.0, 0.004, 0.2)]);
    // Ten times the damping of the first mode: its peak drops by ~20 dB; the second is unchanged.
    let closed = resonances(&f, &[(16.0, 0.1, 1.0), (77.0, 0.004, 0.2)]);
    let a = attenuation_per_mode(&open, &closed, "y", "d", &[16.0, 77.0], 0.05).unwrap();
    assert!((a[0].attenuation_db - 20.0).abs() < 0.5, "{:?}", a[0]);
    assert!(a[1].attenuation_db.abs() < 0.2, "{:?}", a[1]);
    assert!((a[0].open_peak_hz - 16.0).abs() < 0.2);
    let r = band_rms_ratio(&open, &closed, "y", "d", band(0.0, 500.0)).unwrap();
    assert!(r < 1.0 && r > 0.05, "{r}");
    // A closed loop that halves the response everywhere halves the band RMS.
    let half = Frf::new(
        f.clone(),
        vec!["y".into()],
        vec!["d".into()],
        open.h()
            .iter()
            .map(|h| Mat::from_fn(1, 1, |_, _| h[(0, 0)] * 0.5))
            .collect(),
        None,
    )
    .unwrap();
    assert!(
        (band_rms_ratio(&open, &half, "y", "d", band(10.0, 100.0)).unwrap() - 0.5).abs() < 1e-14
    );
    assert_eq!(
        band_rms_ratio(&open, &open, "y", "d", band(0.0, 500.0)).unwrap(),
        1.0
    );
    let amp = amplification_bands(&closed, &open, "y", "d", 3.0, band(0.0, 500.0)).unwrap();
    assert!(
        amplification_bands(&closed, &open, "y", "d", 3.0, band(30.0, 500.0))
            .unwrap()
            .is_empty()
    );
    assert_eq!(amp.len(), 1);
    assert!(amp[0].0.lo_hz() < 16.0 && amp[0].0.hi_hz() > 16.0 && amp[0].1 > 19.0);
    assert!(matches!(
        attenuation_per_mode(&open, &closed, "y", "u", &[16.0], 0.05),
        Err(EvalError::MissingChannel { .. })
    ));
    assert!(matches!(
        attenuation_per_mode(&open, &closed, "y", "d", &[900.0], 0.01),
        Err(EvalError::NoLinesNearMode { .. })
    ));
}

#[test]
fn away_lines_leave_out_resonances_and_notches() {
    let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
    // two modes with residues of one sign (collocated): an anti-resonance between them
    let frf = resonances(&f, &[(50.0, 0.005, 1.0), (120.0, 0.005, 1.0)]);
    let mag: Vec<f64> = frf.h().iter().map(|h| h[(0, 0)].norm()).collect();
    let away = away_lines(&f, &mag);
    let at = |hz: f64| away[f.iter().position(|x| (*x - hz).abs() < 1e-9).unwrap()];
    let notch = (1..f.len() - 1)
        .filter(|&k| f[k] > 55.0 && f[k] < 115.0 && mag[k] < mag[k - 1] && mag[k] < mag[k + 1])
        .map(|k| f[k])
        .next()
        .expect("an anti-resonance between the modes");
    assert!(
        !at(50.0) && !at(50.25) && !at(120.0),
        "resonances are excluded"
    );
    assert!(!at(notch), "the anti-resonance at {notch} Hz is excluded");
    assert!(at(30.0) && at(200.0) && at(400.0), "flat parts are kept");
    let n_away = away.iter().filter(|a| **a).count();
    assert!(
        n_away > f.len() * 3 / 4,
        "{n_away} of {} lines away",
        f.len()
    );
}

#[test]
fn a_moved_closed_loop_peak_is_found_in_its_basin() {
    let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
    let modes = [16.0, 77.0, 210.0];
    let open = resonances(
        &f,
        &[(16.0, 0.01, 1.0), (77.0, 0.004, 0.2), (210.0, 0.01, 0.1)],
    );
    // feedback stiffens mode 2 to 93 Hz without damping it
    let closed = resonances(
        &f,
        &[(16.0, 0.1, 1.0), (93.0, 0.004, 0.2), (210.0, 0.01, 0.1)],
    );
    let m = attenuation_per_mode(&open, &closed, "y", "d", &modes, 0.05).unwrap();
    assert!((m[1].closed_peak_hz - 93.0).abs() < 0.5, "{:?}", m[1]);
    assert!(m[1].attenuation_db < 3.0, "{:?}", m[1]);
    assert!(m[0].attenuation_db > 15.0, "{:?}", m[0]);
    let b = mode_basins(&modes, 0.05);
    assert!((b[1].0 - (16.0f64 * 77.0).sqrt()).abs() < 1e-12);
    assert!((b[1].1 - (77.0f64 * 210.0).sqrt()).abs() < 1e-12);
    assert!(
        (b[0].0 * b[0].1 - 16.0 * 16.0).abs() < 1e-9,
        "log-symmetric outer basin"
    );
    let single = mode_basins(&[50.0], 0.1)[0];
    assert!((single.0 - 45.0).abs() < 1e-12 && (single.1 - 55.0).abs() < 1e-12);
}

#[test]
fn a_mode_outside_the_excitation_gets_no_number() {
    let f: Vec<f64> = (1..4000).map(|k| k as f64 * 0.125).collect();
    // Coherence 0.95 below 40 Hz (excited), 0.05 above (noise only).
    let coh: Vec<Mat<f64>> = f
        .iter()
        .map(|&x| Mat::from_fn(1, 1, |_, _| if x < 40.0 { 0.95 } else { 0.05 }))
        .collect();
    let with_coh = |frf: Frf| {
        Frf::new(
            frf.freqs_hz().to_vec(),
            vec!["y".into()],
            vec!["d".into()],
            frf.h().to_vec(),
            Some(coh.clone()),
        )
        .unwrap()
    };
    let open = with_coh(resonances(&f, &[(16.0, 0.01, 1.0), (77.0, 0.004, 0.2)]));
    let closed = with_coh(resonances(&f, &[(16.0, 0.1, 1.0), (77.0, 0.04, 0.2)]));
    let modes = [16.0, 77.0];
    // The saturation chirp's band: only the 16 Hz mode is judged.
    let chirp = Some(band(6.0, 25.0));
    let m = judge_modes(&open, &closed, "y", "d", &modes, 0.05, chirp).unwrap();
    assert!(
        m[0].excited && m[0].attenuation_db().unwrap() > 15.0,
        "{:?}",
        m[0]
    );
    assert!(!m[1].excited && m[1].attenuation.is_none(), "{:?}", m[1]);
    assert!((m[1].open_coherence - 0.05).abs() < 1e-15);
    // Without a band, the open-loop coherence decides, with the same outcome.
    let m = judge_modes(&open, &closed, "y", "d", &modes, 0.05, None).unwrap();
    assert!(m[0].attenuation.is_some() && m[1].attenuation.is_none());
    // A wide band judges both; a mode beyond the FRF outside the band is no error.
    let m = judge_modes(
        &open,
        &closed,
        "y",
        "d",
        &modes,
        0.05,
        Some(band(0.0, 400.0)),
    )
    .unwrap();
    assert!(m.iter().all(|r| r.attenuation.is_some()));
    assert!(judge_modes(&open, &closed, "y", "d", &[900.0], 0.05, chirp).is_ok());
    // A mode within the guard of the band's end is not judged (its window would reach past
    // the excitation), one just inside is.
    let up_to = |hi: f64| {
        judge_modes(&open, &closed, "y", "d", &[16.0], 0.05, Some(band(0.0, hi))).unwrap()
    };
    let m = up_to(16.5);
    assert!(!m[0].excited && m[0].attenuation.is_none(), "{:?}", m[0]);
    let m = up_to(17.0);
    let a = m[0].attenuation.expect("judged");
    assert!(a.open_peak_hz <= 17.0 / (1.0 + BAND_EDGE_GUARD), "{a:?}");
    // The band of the ratios: the excitation within the FRF band.
    let frf_band = band(0.125, 499.0);
    assert_eq!(judged_band(frf_band, chirp).unwrap(), band(6.0, 25.0));
    assert_eq!(judged_band(frf_band, None).unwrap(), frf_band);
    assert_eq!(
        judged_band(frf_band, Some(band(0.0, 800.0))).unwrap(),
        frf_band
    );
    assert!(judged_band(frf_band, Some(band(600.0, 800.0))).is_err());
    // touching at one line only: no band to judge
    assert!(judged_band(frf_band, Some(band(499.0, 800.0))).is_err());
}

#[test]
fn automatic_segment_length() {
    // 40000 samples: 8192 gives 1 + 31808 / 2731 = 12 averages, 16384 only 5.
    assert_eq!(auto_nperseg(40_000), Some(8192));
    let n = auto_nperseg(40_000).unwrap();
    let welch = avc_ident::spectral::Welch::new(
        1000.0,
        &WelchConfig {
            nperseg: n,
            overlap: Overlap::Fraction(2.0 / 3.0),
            window: Window::Hann,
            detrend: Detrend::Constant,
        },
    )
    .unwrap();
    assert_eq!(welch.nsegments(40_000).unwrap(), 12);
    assert_eq!(auto_nperseg(20), None);
}

#[test]
fn saturation_and_statistics() {
    let u = [0.0, 100.0, 200.0, -200.0, 200.001, 50.0];
    let s = saturation(&u, 200.0, 2000.0).unwrap();
    assert_eq!(s.violations, 1);
    assert!((s.time_s - 3.0 / 2000.0).abs() < 1e-15 && (s.fraction - 0.5).abs() < 1e-15);
    assert!(saturation(&u, 0.0, 2000.0).is_err());
    let st = stats(&[1.0, -1.0, 1.0, -1.0]).unwrap();
    assert_eq!((st.mean, st.std, st.max_abs), (0.0, 1.0, 1.0));
    assert!((rms(&[3.0, -3.0]).unwrap() - 3.0).abs() < 1e-15);
    assert!(rms(&[]).is_err());
}

/// The DC line of a Welch estimate (segment means removed) never counts as amplification.
#[test]
fn the_dc_line_is_not_an_amplification_band() {
    let f = vec![0.0, 1.0, 2.0];
    let frf = |dc: f64| {
        Frf::new(
            f.clone(),
            vec!["y".into()],
            vec!["d".into()],
            [dc, 1.0, 1.0]
                .iter()
                .map(|&x| Mat::from_fn(1, 1, |_, _| Complex64::new(x, 0.0)))
                .collect(),
            None,
        )
        .unwrap()
    };
    let (open, closed) = (frf(1e-3), frf(1.0));
    let amp = amplification_bands(&open, &closed, "y", "d", 3.0, band(0.0, 2.0)).unwrap();
    assert!(amp.is_empty(), "{amp:?}");
}
