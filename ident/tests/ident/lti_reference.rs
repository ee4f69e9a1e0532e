//! The LTI layer against independent results (scipy / python-control), see tests/data/README.md.

use avc_ident::discretize::{c2d, d2c_tustin, Method};
use avc_ident::lti::Domain;
use avc_ident::modal::modal_form;
use avc_ident::model_io::read_model;
use faer::Mat;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn plant() -> avc_ident::lti::StateSpace {
    read_model(&root().join("../datasets/appendix_a/plant.json")).unwrap()
}

fn reference() -> serde_json::Value {
    let txt = std::fs::read_to_string(root().join("tests/data/appA_discretised.json")).unwrap();
    serde_json::from_str(&txt).unwrap()
}

fn mat(v: &serde_json::Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// max |x - y| / max |y| over all entries.
fn rel_err(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    assert_eq!((x.nrows(), x.ncols()), (y.nrows(), y.ncols()));
    let mut num: f64 = 0.0;
    let mut den: f64 = 0.0;
    for i in 0..x.nrows() {
        for j in 0..x.ncols() {
            num = num.max((x[(i, j)] - y[(i, j)]).abs());
            den = den.max(y[(i, j)].abs());
        }
    }
    num / den
}

#[test]
fn zoh_and_tustin_match_scipy() {
    let r = reference();
    for (method, key) in [(Method::Zoh, "zoh"), (Method::Tustin, "tustin")] {
        let d = c2d(&plant(), 5e-4, method).unwrap();
        assert_eq!(d.domain(), Domain::Discrete { ts: 5e-4 });
        for (name, m) in [("a", d.a()), ("b", d.b()), ("c", d.c()), ("d", d.d())] {
            let want = mat(&r[key][name]);
            if want.col_iter().all(|c| c.iter().all(|&v| v == 0.0)) {
                assert!(
                    m.col_iter().all(|c| c.iter().all(|&v| v.abs() < 1e-15)),
                    "{key}.{name}"
                );
                continue;
            }
            let e = rel_err(m, &want);
            assert!(e < 1e-10, "{key}.{name}: rel err {e:e}");
        }
    }
}

#[test]
fn tustin_round_trip() {
    let p = plant();
    let back = d2c_tustin(&c2d(&p, 5e-4, Method::Tustin).unwrap()).unwrap();
    for (x, y) in [(back.a(), p.a()), (back.b(), p.b()), (back.c(), p.c())] {
        assert!(rel_err(x, y) < 1e-11);
    }
    assert!(back
        .d()
        .col_iter()
        .all(|c| c.iter().all(|v| v.abs() < 1e-12)));
}

#[test]
fn poles_match_numpy() {
    let r = reference();
    let want: Vec<[f64; 2]> = serde_json::from_value(r["poles_ct"].clone()).unwrap();
    let got = plant().poles().unwrap();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        let e = ((g.re - w[0]).powi(2) + (g.im - w[1]).powi(2)).sqrt() / (w[0].hypot(w[1]));
        assert!(e < 1e-12, "pole {g} vs {w:?}");
    }
    // The ZOH model's poles are exp(s ts) of the continuous ones: its modes are the same.
    let dm = c2d(&plant(), 5e-4, Method::Zoh).unwrap().modes().unwrap();
    let cm = plant().modes().unwrap();
    for (d, c) in dm.iter().zip(&cm) {
        assert!(
            (d.freq_hz / c.freq_hz - 1.0).abs() < 1e-12 && (d.zeta / c.zeta - 1.0).abs() < 1e-9
        );
    }
}

fn reference_frf() -> (Vec<f64>, Vec<[num_complex::Complex64; 3]>) {
    let txt =
        std::fs::read_to_string(root().join("tests/data/appA_plant_ct_frf_exact.csv")).unwrap();
    let mut f = Vec::new();
    let mut g = Vec::new();
    for line in txt.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        f.push(v[0]);
        g.push([0, 1, 2].map(|j| num_complex::Complex64::new(v[1 + 2 * j], v[2 + 2 * j])));
    }
    (f, g)
}

#[test]
fn frequency_response_matches_reference() {
    let (f, want) = reference_frf();
    let got = plant().freqresp(&f).unwrap();
    let mut worst: f64 = 0.0;
    for (gk, wk) in got.iter().zip(&want) {
        for j in 0..3 {
            worst = worst.max((gk[(0, j)] - wk[j]).norm() / wk[j].norm());
        }
    }
    assert!(worst < 1e-10, "worst relative FRF error {worst:e}");
    // DC gain = the 0 Hz line.
    let dc = plant().dc_gain().unwrap();
    for j in 0..3 {
        assert!((dc[(0, j)] - want[0][j].re).abs() < 1e-12 * want[0][j].norm());
    }
}

#[test]
fn discrete_frequency_response_is_consistent_with_zoh_poles() {
    // A discrete first-order system y(k+1) = a y(k) + u(k): G(z) = 1 / (z - a).
    let a = 0.9;
    let sys = avc_ident::lti::StateSpace::with_default_names(
        Domain::Discrete { ts: 0.01 },
        Mat::from_fn(1, 1, |_, _| a),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 1),
    )
    .unwrap();
    for f in [0.0, 3.0, 17.0, 49.0] {
        let z = num_complex::Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * f * 0.01);
        let want = 1.0 / (z - a);
        let got = sys.freqresp(&[f]).unwrap()[0][(0, 0)];
        assert!((got - want).norm() < 1e-14 * want.norm());
    }
}

#[test]
fn modal_form_is_block_diagonal_and_keeps_the_frf() {
    let dist = read_model(&root().join("../datasets/appendix_a/disturbance.json")).unwrap();
    // A non-modal realisation of the plant: scramble the states with a fixed well-conditioned T.
    let p = plant();
    let t = Mat::from_fn(6, 6, |i, j| {
        if i == j {
            2.0
        } else {
            0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.6
        }
    });
    let scrambled = p.transformed(&t).unwrap();
    let m = modal_form(&scrambled).unwrap().sys;
    let a = m.a();
    for i in 0..6 {
        for j in 0..6 {
            if i / 2 != j / 2 {
                assert!(
                    a[(i, j)].abs() < 1e-9 * 1317.0,
                    "A[{i}][{j}] = {}",
                    a[(i, j)]
                );
            }
        }
    }
    // Blocks [[s, w], [-w, s]] sorted by frequency: 101, 484.65, 1317 rad/s.
    for (k, w) in [101.0, 484.65, 1317.0].iter().enumerate() {
        let (i, j) = (2 * k, 2 * k + 1);
        assert!((a[(i, j)].abs() - w).abs() < 1e-9 * w);
        assert!((a[(i, j)] + a[(j, i)]).abs() < 1e-9 * w);
        assert!((a[(i, i)] - a[(j, j)]).abs() < 1e-9 * w);
    }
    let f = [1.0, 16.0, 50.0, 77.0, 150.0, 209.6];
    let g0 = p.freqresp(&f).unwrap();
    let g1 = m.freqresp(&f).unwrap();
    for (x, y) in g0.iter().zip(&g1) {
        for j in 0..3 {
            assert!((x[(0, j)] - y[(0, j)]).norm() < 1e-10 * x[(0, j)].norm());
        }
    }
    // The 12-state generator (real poles included) also has a modal form with the same poles.
    let md = modal_form(&dist).unwrap().sys;
    let (pa, pb) = (dist.poles().unwrap(), md.poles().unwrap());
    for (x, y) in pa.iter().zip(&pb) {
        assert!((x - y).norm() < 1e-9 * x.norm());
    }
}

#[test]
fn select_by_name() {
    let p = plant();
    let s = p.select(&["shaker", "piezo1"], &["ldv"]).unwrap();
    assert_eq!(s.inputs(), ["shaker", "piezo1"]);
    assert_eq!(s.b()[(0, 0)], p.b()[(0, 2)]);
    let e = p.select(&["piezo3"], &["ldv"]).unwrap_err();
    assert!(e.to_string().contains("piezo3") && e.to_string().contains("piezo1, piezo2, shaker"));
}
