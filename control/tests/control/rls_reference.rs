//! The RLS estimator and feed-forward of section 2.6 against the reference's synthetic test
//! (REFERENCE.md section 6): lambda = 0.7, P0 = 1e6, Rv = I,
//! z(k) = Hd d(k) + 1e-5 cos(k [1..6]), d(k) = sin(2 pi 16 k Ts) + 0.5, k = 0..199.

use crate::common::*;
use avc_control::rls::{DisturbanceEstimator, FeedForward, Rls, RlsSettings};
use faer::Mat;
use std::f64::consts::PI;

fn synthetic_z(hd: &Mat<f64>, ts: f64, k: usize) -> Vec<f64> {
    let d = (2.0 * PI * 16.0 * k as f64 * ts).sin() + 0.5;
    (0..6)
        .map(|i| hd[(i, 0)] * d + 1e-5 * (k as f64 * (i + 1) as f64).cos())
        .collect()
}

#[test]
fn synthetic_rls_matches_reference() {
    let reference = reference();
    let hd = mat_of(&reference["model"]["Hd"]);
    let ts = reference["model"]["Ts"].as_f64().unwrap();
    let syn = &reference["rls"]["synthetic"];
    let first = vec_of(&syn["d_hat_first10"]);
    let at_199 = syn["d_hat_at_199"].as_f64().unwrap();
    let mut rls = Rls::new(&hd, &Mat::identity(6, 6), RlsSettings::default()).unwrap();
    for k in 0..200 {
        let d_hat = rls.update(&synthetic_z(&hd, ts, k))[0];
        if let Some(expected) = first.get(k) {
            assert!(
                (d_hat - expected).abs() < 1e-12,
                "k = {k}: {d_hat} vs {expected}"
            );
        }
        if k == 199 {
            assert!(
                (d_hat - at_199).abs() < 1e-12,
                "k = 199: {d_hat} vs {at_199}"
            );
        }
    }
    rls.reset();
    assert_eq!(rls.estimate(), &[0.0]);
    assert!((rls.update(&synthetic_z(&hd, ts, 0))[0] - first[0]).abs() < 1e-12);
}

#[test]
fn eq20_regression_feeds_the_same_estimator() {
    // With x_hat(k+1) = A x_hat(k) + B u(k) + z(k), the eq. (20) regression recovers z(k).
    let reference = reference();
    let model = &reference["model"];
    let (ad, bd, hd) = (
        mat_of(&model["Ad"]),
        mat_of(&model["Bd"]),
        mat_of(&model["Hd"]),
    );
    let ts = model["Ts"].as_f64().unwrap();
    let rv = Mat::identity(6, 6);
    let mut direct = Rls::new(&hd, &rv, RlsSettings::default()).unwrap();
    let mut est = DisturbanceEstimator::new(&ad, &bd, &hd, &rv, RlsSettings::default()).unwrap();
    let mut x = vec![0.0; 6];
    for k in 0..50 {
        let u = [(k as f64 * 0.3).sin(), (k as f64 * 0.7).cos()];
        let z = synthetic_z(&hd, ts, k);
        let x_next: Vec<f64> = (0..6)
            .map(|i| {
                (0..6).map(|j| ad[(i, j)] * x[j]).sum::<f64>()
                    + (0..2).map(|j| bd[(i, j)] * u[j]).sum::<f64>()
                    + z[i]
            })
            .collect();
        let a = est.update(&x_next, &x, &u)[0];
        let b = direct.update(&z)[0];
        assert!(
            (a - b).abs() < 1e-9 * (1.0 + b.abs()),
            "k = {k}: {a} vs {b}"
        );
        x = x_next;
    }
}

#[test]
fn feedforward_gain_matches_reference() {
    let reference = reference();
    let model = &reference["model"];
    let ff = FeedForward::new(&mat_of(&model["Bd"]), &mat_of(&model["Hd"])).unwrap();
    let g_ref = mat_of(&reference["rls"]["G_discrete"]);
    // REFERENCE.md section 6: [-0.251404929, -0.2608829638].
    assert!(rel_err(ff.gain(), &g_ref) < 1e-12, "G = {:?}", ff.gain());
    let mut u = [0.0; 2];
    ff.apply(&[2.0], &mut u);
    assert!((u[0] - 2.0 * 0.2514049290184744).abs() < 1e-12);
    assert!((u[1] - 2.0 * 0.26088296382800974).abs() < 1e-12);
}
