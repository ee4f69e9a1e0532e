//! The Kalman filter of eq. (8) with the paper's tuning against the reference
//! (REFERENCE.md section 3): steady predictor gain, observer poles, and the time-varying gains
//! from Pf0 (relative Frobenius error to the steady gain at k = 0, 1, 10, 100, 1000).

use crate::common::*;
use avc_control::kalman::{steady_state, CovarianceRecursion, GainSchedule, KalmanTuning};
use faer::Mat;

fn tuning_for(reference: &serde_json::Value, aug: &Augmented) -> KalmanTuning {
    let t = &reference["tuning"];
    let f = |k: &str| t[k].as_f64().unwrap();
    let tuning = KalmanTuning::input_shaped(&aug.b, 1, f("qf_b"), f("qf_i"), f("rf"), f("pf0"));
    // The paper's numbers are the `paper()` preset.
    let preset = KalmanTuning::paper(&aug.b, 1);
    assert_eq!(rel_err(&tuning.qf, &preset.qf), 0.0);
    assert_eq!(tuning.rf[(0, 0)], preset.rf[(0, 0)]);
    assert_eq!(tuning.p0[(0, 0)], preset.p0[(0, 0)]);
    tuning
}

fn check(internal_model: &str, gain_tol: f64, eig_tol: f64, tv_tol: f64) {
    let reference = reference();
    let aug = paper_augmented(&reference, internal_model);
    let kal = &reference["designs"][internal_model]["kalman"];
    let tuning = tuning_for(&reference, &aug);
    let qf_diag = vec_of(&kal["Qf_diag"]);
    for (i, q) in qf_diag.iter().enumerate() {
        assert!((tuning.qf[(i, i)] - q).abs() < 1e-22, "Qf[{i}][{i}]");
    }

    let ss = steady_state(&aug.a, &aug.c, &tuning.qf, &tuning.rf).unwrap();
    let kf_ref = mat_of(&kal["Kf"]);
    let gain_err = rel_err(&ss.gains.predictor, &kf_ref);
    assert!(
        gain_err < gain_tol,
        "{internal_model}: steady gain rel. error {gain_err:e}"
    );
    // Filter and predictor gains are tied by Kp = A Kf.
    assert!(rel_err(&(&aug.a * &ss.gains.filter), &ss.gains.predictor) < 1e-14);
    let eig_err = eig_distance(&ss.observer_poles, &complex_of(&kal["eig"]));
    assert!(
        eig_err < eig_tol,
        "{internal_model}: observer poles {eig_err:e}"
    );
    let trace: f64 = (0..ss.p.nrows()).map(|i| ss.p[(i, i)]).sum();
    let tr_ref = kal["P_trace"].as_f64().unwrap();
    assert!(((trace - tr_ref) / tr_ref).abs() < gain_tol, "P trace");

    // Time-varying gains: K_k from P(k), P(0) = Pf0.
    let mut rec = CovarianceRecursion::new(&aug.a, &aug.c, &tuning).unwrap();
    let tv = &kal["tv"];
    let tv_err = &kal["tv_relerr_vs_ss"];
    for k in 0..=1000 {
        assert_eq!(rec.step_index(), k);
        let gains = rec.advance().unwrap();
        let key = format!("K_{k}");
        if tv.get(&key).is_some() {
            let e = rel_err(&gains.predictor, &mat_of(&tv[&key]));
            assert!(e < tv_tol, "{internal_model}: K_{k} vs reference {e:e}");
            let ours = rel_err(&gains.predictor, &kf_ref);
            let Some(theirs) = tv_err.get(k.to_string()).and_then(|v| v.as_f64()) else {
                continue;
            };
            assert!(
                ((ours - theirs) / theirs).abs() < 1e-3,
                "{internal_model}: k = {k}: rel. error to steady {ours:e} vs {theirs:e}"
            );
            eprintln!("{internal_model}: k = {k}: |K_k - K_ss|/|K_ss| = {ours:.6e} (reference {theirs:.6e})");
        }
    }

    // The stored schedule switches to the steady gain at the step the reference reports for
    // 1e-6 (688 / 733 steps).
    let schedule = GainSchedule::time_varying(&aug.a, &aug.c, &tuning, 1e-6, 5000).unwrap();
    let steps = kal["tv_steps_to_1e-6"].as_u64().unwrap() as usize;
    assert!(
        schedule.len().abs_diff(steps + 1) <= 1,
        "{internal_model}: schedule of {} entries, reference reaches 1e-6 at {steps}",
        schedule.len()
    );
    assert!(rel_err(&schedule.at(100_000).predictor, &ss.gains.predictor) == 0.0);
}

#[test]
fn paper_kalman_8_state_matches_reference() {
    check("osc103.86", 1e-9, 1e-10, 1e-9);
}

#[test]
fn paper_kalman_18_state_matches_reference() {
    check("full", 1e-9, 1e-9, 1e-8);
}

#[test]
fn observer_follows_eq8_with_the_time_varying_gains() {
    // X_hat(k+1) = A X_hat(k) + B u(k) + Kp(k) (y(k) - C X_hat(k)), X_hat(0) = 0, with Kp(k)
    // from the covariance recursion, against the allocation-free observer up to the switch to
    // the steady gain.
    let reference = reference();
    let aug = paper_augmented(&reference, "osc103.86");
    let tuning = KalmanTuning::paper(&aug.b, 1);
    let schedule = GainSchedule::time_varying(&aug.a, &aug.c, &tuning, 1e-3, 5000).unwrap();
    let mut observer =
        avc_control::kalman::Observer::new(&aug.a, &aug.b, &aug.c, &schedule).unwrap();
    let mut rec = CovarianceRecursion::new(&aug.a, &aug.c, &tuning).unwrap();
    let n = aug.a.nrows();
    let mut x = Mat::<f64>::zeros(n, 1);
    for k in 0..schedule.len() - 1 {
        let y = (0.01 * k as f64).sin();
        let u = Mat::from_fn(2, 1, |i, _| (0.03 * k as f64 + i as f64).cos());
        let gains = rec.advance().unwrap();
        observer.measure(&[y]);
        let innovation = y - (&aug.c * &x)[(0, 0)];
        assert!(
            (observer.innovation()[0] - innovation).abs() < 1e-11 * (1.0 + x.norm_max()),
            "k = {k}"
        );
        let filtered = &x + &gains.filter * faer::Scale(innovation);
        let f_err = (0..n)
            .map(|i| (observer.filtered()[i] - filtered[(i, 0)]).abs())
            .fold(0.0, f64::max);
        x = &aug.a * &x + &aug.b * &u + &gains.predictor * faer::Scale(innovation);
        observer.propagate(&[u[(0, 0)], u[(1, 0)]]);
        let err = (0..n)
            .map(|i| (observer.predicted()[i] - x[(i, 0)]).abs())
            .fold(0.0, f64::max);
        let tol = 1e-11 * (1.0 + x.norm_max());
        assert!(err < tol && f_err < tol, "k = {k}: {err:e} / {f_err:e}");
    }
}
