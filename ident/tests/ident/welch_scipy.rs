//! The Welch estimator against scipy 1.17 on the vectors in `tests/data/` (see its README).

use avc_ident::band::Band;
use avc_ident::record::{RecordError, TimeRecord};
use avc_ident::spectral::{
    estimate_frf, CrossSpectra, Detrend, Estimator, Overlap, SpectralError, Welch, WelchConfig,
};
use avc_ident::table::Table;
use avc_ident::window::Window;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};

const FS: f64 = 2048.0;

fn load(name: &str) -> Table {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    Table::parse(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn col<'a>(t: &'a Table, name: &str) -> &'a [f64] {
    let i = t.header.iter().position(|h| h == name).unwrap();
    &t.columns[i]
}

fn cplx(t: &Table, name: &str, k: usize) -> Complex64 {
    Complex64::new(
        col(t, &format!("{name}_re"))[k],
        col(t, &format!("{name}_im"))[k],
    )
}

fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm()
}

fn config(nperseg: usize, noverlap: usize, window: Window, detrend: Detrend) -> WelchConfig {
    WelchConfig {
        nperseg,
        overlap: Overlap::Samples(noverlap),
        window,
        detrend,
    }
}

/// Largest relative errors of Pxx, Pyy, Pxy, H1, H2, coh over the reference rows (bins found
/// from the reference frequencies).
#[derive(Debug, Default)]
struct Errors {
    pxx: f64,
    pyy: f64,
    pxy: f64,
    h1: f64,
    h2: f64,
    coh: f64,
}

/// Coherence below which a line counts as an anti-resonance / no-excitation line: there the
/// small bins carry the FFT's rounding (relative to the whole spectrum) amplified by the dynamic
/// range, in scipy's pocketfft as in rustfft, so the agreement is 1e-10 instead of 1e-12.
const LOW_COHERENCE: f64 = 0.9;

/// Errors on the lines with coherence >= [`LOW_COHERENCE`] and on the others.
fn compare_siso(cs: &CrossSpectra, r: &Table, with_h: bool) -> (Errors, Errors) {
    let h1 = cs.h1(&[0], &[1]).unwrap();
    let h2 = cs.h2(&[0], &[1]).unwrap();
    let coh = cs.coherence(&[0], &[1]);
    let df = cs.freqs_hz()[1];
    let (mut good, mut low) = (Errors::default(), Errors::default());
    for (row, &f) in col(r, "f_hz").iter().enumerate() {
        let k = (f / df).round() as usize;
        assert!((cs.freqs_hz()[k] - f).abs() < 1e-9 * FS, "bin {k}");
        let c_ref = col(r, "coh")[row];
        let e = if c_ref >= LOW_COHERENCE {
            &mut good
        } else {
            &mut low
        };
        let up = |m: &mut f64, v: f64| *m = m.max(v);
        up(&mut e.pxx, (cs.auto(0, k) / col(r, "Pxx")[row] - 1.0).abs());
        up(&mut e.pyy, (cs.auto(1, k) / col(r, "Pyy")[row] - 1.0).abs());
        up(&mut e.pxy, rel(cs.get(0, 1, k), cplx(r, "Pxy", row)));
        up(&mut e.coh, (coh[k][(0, 0)] / c_ref - 1.0).abs());
        if with_h {
            up(&mut e.h1, rel(h1[k][(0, 0)], cplx(r, "H1", row)));
            up(&mut e.h2, rel(h2[k][(0, 0)], cplx(r, "H2", row)));
        }
    }
    (good, low)
}

fn assert_within((good, low): &(Errors, Errors), tol: f64, tol_low: f64) {
    for (e, tol) in [(good, tol), (low, tol_low)] {
        for (name, v) in [
            ("Pxx", e.pxx),
            ("Pyy", e.pyy),
            ("Pxy", e.pxy),
            ("H1", e.h1),
            ("H2", e.h2),
            ("coh", e.coh),
        ] {
            assert!(
                v <= tol,
                "{name}: {v:e} > {tol:e} (good {good:?}, low {low:?})"
            );
        }
    }
}

fn siso_channels(t: &Table) -> [&[f64]; 2] {
    [col(t, "x_meas"), col(t, "y_meas")]
}

#[test]
fn small_set_matches_scipy_both_detrends() {
    let ts = load("welch_small_timeseries.csv");
    for (file, detrend) in [
        ("welch_small_spectra_detrend-none.csv", Detrend::None),
        (
            "welch_small_spectra_detrend-constant.csv",
            Detrend::Constant,
        ),
    ] {
        let mut w = Welch::new(FS, &config(1024, 683, Window::Hann, detrend)).unwrap();
        let cs = w.cross_spectra(&siso_channels(&ts)).unwrap();
        assert_eq!(cs.averages(), 20);
        let e = compare_siso(&cs, &load(file), true);
        eprintln!("{file}: {e:?}");
        assert_within(&e, 1e-12, 1e-10);
    }
}

#[test]
fn set_6400_matches_scipy() {
    let ts = load("welch_6400_timeseries.csv");
    let mut w = Welch::new(FS, &config(16384, 10923, Window::Hann, Detrend::Constant)).unwrap();
    let cs = w.cross_spectra(&siso_channels(&ts)).unwrap();
    assert_eq!((cs.averages(), cs.freqs_hz().len()), (3, 8193));
    let e = compare_siso(
        &cs,
        &load("welch_6400_spectra_detrend-constant_every8.csv"),
        true,
    );
    eprintln!("6400: {e:?}");
    assert_within(&e, 1e-12, 1e-10);
}

#[test]
fn own_cases_match_scipy() {
    // Non-power-of-two and odd nperseg, overlaps that do not divide the segment, dropped tails,
    // all windows, linear detrend.
    let ts = load("welch_small_timeseries.csv");
    let [x, y] = siso_channels(&ts);
    let (x, y) = (&x[..5000], &y[..5000]);
    for case in ["a", "b", "c", "d", "e"] {
        let r = load(&format!("scipy_case_{case}.csv"));
        let meta = |k: &str| r.meta(k).unwrap().1.to_string();
        let n: usize = meta("nperseg").parse().unwrap();
        let cfg = config(
            n,
            meta("noverlap").parse().unwrap(),
            meta("window").parse().unwrap(),
            meta("detrend").parse().unwrap(),
        );
        let mut w = Welch::new(FS, &cfg).unwrap();
        let cs = w.cross_spectra(&[x, y]).unwrap();
        assert_eq!(cs.averages().to_string(), meta("segments"), "case {case}");
        assert_eq!(cs.freqs_hz().len(), n / 2 + 1);
        let e = compare_siso(&cs, &r, false);
        eprintln!("case {case}: {e:?}");
        assert_within(&e, 1e-12, 1e-10);
    }
}

#[test]
fn overlap_fraction_rounds_like_python() {
    let cfg = |nperseg, f| WelchConfig {
        nperseg,
        overlap: Overlap::Fraction(f),
        window: Window::Hann,
        detrend: Detrend::Constant,
    };
    assert_eq!(cfg(16384, 0.6667).noverlap(), Ok(10923));
    assert_eq!(cfg(1024, 0.6667).noverlap(), Ok(683));
    assert_eq!(cfg(3, 0.5).noverlap(), Ok(2)); // round(1.5) = 2
    assert_eq!(cfg(5, 0.5).noverlap(), Ok(2)); // round(2.5) = 2 (ties to even)
    assert_eq!(
        cfg(16, 1.0).noverlap(),
        Err(SpectralError::BadOverlapFraction(1.0))
    );
    assert_eq!(
        cfg(16, -0.1).noverlap(),
        Err(SpectralError::BadOverlapFraction(-0.1))
    );
    assert!(matches!(
        cfg(16, 0.99).noverlap(),
        Err(SpectralError::OverlapTooLarge { .. })
    ));
    let mut w = Welch::new(FS, &cfg(1024, 0.5)).unwrap();
    assert_eq!(
        w.cross_spectra(&[&[0.0; 1000]]),
        Err(SpectralError::RecordTooShort {
            len: 1000,
            nperseg: 1024
        })
    );
    assert!(matches!(
        w.cross_spectra(&[&[0.0; 2000], &[0.0; 1999]]),
        Err(SpectralError::LengthMismatch { index: 1, .. })
    ));
}

#[test]
fn multi_input_h1_and_multiple_coherence_match_scipy() {
    let ts = load("welch_mimo_small_timeseries.csv");
    let names = ["x1", "x2", "x3", "y"];
    let data = ["x1_meas", "x2_meas", "x3_meas", "y_meas"]
        .iter()
        .map(|c| col(&ts, c).to_vec())
        .collect();
    let rec = TimeRecord::new(FS, 0.0, names.map(String::from).to_vec(), data).unwrap();
    let cfg = config(1024, 683, Window::Hann, Detrend::None);
    let est = estimate_frf(
        &rec,
        &["x1", "x2", "x3"],
        &["y"],
        &cfg,
        Estimator::H1,
        Band::ALL,
    )
    .unwrap();
    let r = load("welch_mimo_small_h1.csv");
    assert_eq!(est.frf.nfreqs(), col(&r, "f_hz").len());
    let (mut eh, mut ec) = (0.0f64, 0.0f64);
    let mcoh = col(&r, "mcoh");
    for (k, (h, mc)) in est
        .frf
        .h()
        .iter()
        .zip(&est.multiple_coherence[0])
        .enumerate()
    {
        for j in 0..3 {
            eh = eh.max(rel(h[(0, j)], cplx(&r, &format!("H1_1{}", j + 1), k)));
        }
        ec = ec.max((mc / mcoh[k] - 1.0).abs());
    }
    eprintln!("MIMO: H1 {eh:e}, mcoh {ec:e}");
    assert!(eh < 1e-12 && ec < 1e-12, "H1 {eh:e}, mcoh {ec:e}");
    assert_eq!(est.averages, 20);
}

#[test]
fn square_h2_inverts_a_known_system_and_siso_h2_agrees() {
    // y = M x with a constant 2 x 2 mixing matrix: H1 = H2 = M at every line.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let n = 4096;
    let x1: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let x2: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let y1: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| 2.0 * a - b).collect();
    let y2: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| 0.5 * a + 3.0 * b).collect();
    let rec = TimeRecord::new(
        FS,
        0.0,
        ["a", "b", "p", "q"].map(String::from).to_vec(),
        vec![x1, x2, y1, y2],
    )
    .unwrap();
    let cfg = config(256, 128, Window::Hann, Detrend::Constant);
    let m = [[2.0, -1.0], [0.5, 3.0]];
    for est in [Estimator::H1, Estimator::H2] {
        let e = estimate_frf(
            &rec,
            &["a", "b"],
            &["p", "q"],
            &cfg,
            est,
            Band::above(1.0).unwrap(),
        )
        .unwrap();
        for h in e.frf.h() {
            for (i, row) in m.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    assert!((h[(i, j)] - v).norm() < 1e-9, "{est:?}");
                }
            }
        }
    }
    assert!(matches!(
        estimate_frf(&rec, &["a", "b"], &["p"], &cfg, Estimator::H2, Band::ALL),
        Err(SpectralError::H2NotSquare { m: 2, p: 1 })
    ));
    assert!(matches!(
        estimate_frf(&rec, &["a"], &["a"], &cfg, Estimator::H1, Band::ALL),
        Err(SpectralError::Record(RecordError::DuplicatedChannel(_)))
    ));
    assert!(matches!(
        estimate_frf(&rec, &["nope"], &["p"], &cfg, Estimator::H1, Band::ALL),
        Err(SpectralError::Record(_))
    ));
    // One excitation, two responses: H2 per response is P_yy / P_yx.
    let e = estimate_frf(&rec, &["a"], &["p", "q"], &cfg, Estimator::H2, Band::ALL).unwrap();
    let mut w = Welch::new(FS, &cfg).unwrap();
    let chans = [rec.channel("a").unwrap(), rec.channel("q").unwrap()];
    let cs = w.cross_spectra(&chans).unwrap();
    for k in [1, 10, 100] {
        let h2 = cs.auto(1, k) / cs.get(1, 0, k);
        assert!(rel(e.frf.h()[k][(1, 0)], h2) < 1e-14);
    }
}

#[test]
fn pure_delay_gives_negative_phase_slope() {
    // y[n] = x[n - d]: H = exp(-j 2 pi f d / fs), phase slope -2 pi d / fs rad/Hz.
    let d = 5;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let x: Vec<f64> = (0..20000).map(|_| rng.random_range(-1.0..1.0)).collect();
    let rec = TimeRecord::new(
        FS,
        0.0,
        vec!["u".into(), "y".into()],
        vec![x[d..].to_vec(), x[..x.len() - d].to_vec()],
    )
    .unwrap();
    let cfg = config(1024, 512, Window::Hann, Detrend::Constant);
    let e = estimate_frf(
        &rec,
        &["u"],
        &["y"],
        &cfg,
        Estimator::H1,
        Band::new(1.0, 200.0).unwrap(),
    )
    .unwrap();
    let f = e.frf.freqs_hz();
    let mut phase: Vec<f64> = e.frf.h().iter().map(|h| h[(0, 0)].arg()).collect();
    for k in 1..phase.len() {
        while phase[k] - phase[k - 1] > std::f64::consts::PI {
            phase[k] -= 2.0 * std::f64::consts::PI;
        }
        while phase[k] - phase[k - 1] < -std::f64::consts::PI {
            phase[k] += 2.0 * std::f64::consts::PI;
        }
    }
    let slope = (phase[phase.len() - 1] - phase[0]) / (f[f.len() - 1] - f[0]);
    let expected = -2.0 * std::f64::consts::PI * d as f64 / FS;
    assert!(slope < 0.0, "slope {slope}");
    assert!(
        (slope / expected - 1.0).abs() < 0.01,
        "{slope} vs {expected}"
    );
}
