//! The online calls allocate nothing: a counting global allocator around LQG and PID steps,
//! the Kalman observer, Hildreth solves (with active constraints and sweeps), RLS updates and
//! the feed-forward.

use crate::common::*;
use avc_control::controller::Controller;
use avc_control::kalman::{GainSchedule, KalmanTuning, Observer};
use avc_control::lqg::{EstimateForm, Lqg, LqgSettings};
use avc_control::pid::{Pid, PidSettings};
use avc_control::qp::{Hildreth, HildrethSettings, QpStatus};
use avc_control::rls::{DisturbanceEstimator, FeedForward, Rls, RlsSettings};
use avc_control::testing::{allocations_in, counting_is_installed};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;

#[test]
fn online_calls_do_not_allocate() {
    // The counter sees allocations (so a zero below means something).
    assert!(counting_is_installed());
    let reference = reference();
    let model = &reference["model"];
    let ts = model["Ts"].as_f64().unwrap();
    let (ad, bd, cd, hd) = (
        mat_of(&model["Ad"]),
        mat_of(&model["Bd"]),
        mat_of(&model["Cd"]),
        mat_of(&model["Hd"]),
    );
    let signal = |k: usize| (0.05 * k as f64).sin() * 2e-2;

    // LQG, both estimate forms, saturating.
    let plant = StateSpace::with_default_names(
        Domain::Discrete { ts },
        ad.clone(),
        bd.clone(),
        cd.clone(),
        Mat::zeros(1, 2),
    )
    .unwrap();
    for form in [EstimateForm::Current, EstimateForm::Predicted] {
        let settings = LqgSettings {
            output_weight: Mat::from_fn(1, 1, |_, _| 10.0),
            input_weight: Mat::<f64>::identity(2, 2) * faer::Scale(3e-3),
            process_noise: Mat::from_fn(1, 1, |_, _| 1.0),
            measurement_noise: Mat::from_fn(1, 1, |_, _| 1e-6),
            u_max: vec![1.0; 2],
            form,
            measurement: Default::default(),
        };
        let mut lqg = Lqg::new(&plant, &hd, &settings).unwrap();
        let mut u = [0.0; 2];
        let n = allocations_in(|| {
            for k in 0..500 {
                lqg.step(&[signal(k)], &mut u);
                let _ = lqg.telemetry();
            }
            lqg.reset();
        });
        assert_eq!(n, 0, "LQG {form:?} step allocated {n} times");
    }

    // PID, without and with the roll-off.
    for rolloff_hz in [None, Some(150.0)] {
        let mut settings = PidSettings::reference_default();
        for c in &mut settings.channels {
            c.rolloff_hz = rolloff_hz;
        }
        let mut pid = Pid::new(settings).unwrap();
        let mut u = [0.0; 2];
        let n = allocations_in(|| {
            for k in 0..500 {
                pid.step(&[signal(k) * 1e3], &mut u);
            }
            pid.reset();
        });
        assert_eq!(
            n, 0,
            "PID (roll-off {rolloff_hz:?}) step allocated {n} times"
        );
    }

    // Kalman observer with the time-varying schedule of eq. (8) on the 8-state design.
    let aug = paper_augmented(&reference, "osc103.86");
    let tuning = KalmanTuning::paper(&aug.b, 1);
    let schedule = GainSchedule::time_varying(&aug.a, &aug.c, &tuning, 1e-6, 5000).unwrap();
    let mut observer = Observer::new(&aug.a, &aug.b, &aug.c, &schedule).unwrap();
    let n = allocations_in(|| {
        for k in 0..1000 {
            observer.measure(&[signal(k)]);
            let _ = observer.filtered()[0] + observer.predicted()[0] + observer.innovation()[0];
            observer.propagate(&[1.0, -1.0]);
        }
        observer.reset();
    });
    assert_eq!(n, 0, "observer allocated {n} times");

    // Hildreth with active constraints, cold and warm.
    let h = &reference["hildreth"]["random_seed12345"];
    let (e, f, m, b) = (
        mat_of(&h["E"]),
        vec_of(&h["F"]),
        mat_of(&h["M"]),
        vec_of(&h["b"]),
    );
    let mut qp = Hildreth::new(&e, &m, HildrethSettings::default()).unwrap();
    let mut status = QpStatus::Unconstrained;
    let n = allocations_in(|| {
        for _ in 0..3 {
            assert_eq!(qp.solve(&f, &b).unwrap().status, QpStatus::Solved);
        }
        qp.reset();
        status = qp.solve(&f, &b).unwrap().status;
    });
    assert_eq!(status, QpStatus::Solved);
    assert_eq!(n, 0, "Hildreth solve allocated {n} times");

    // RLS, the eq. (20) estimator and the feed-forward.
    let rv = Mat::identity(6, 6);
    let mut rls = Rls::new(&hd, &rv, RlsSettings::default()).unwrap();
    let mut est = DisturbanceEstimator::new(&ad, &bd, &hd, &rv, RlsSettings::default()).unwrap();
    let ff = FeedForward::new(&bd, &hd).unwrap();
    let z = [1e-4, -2e-4, 3e-4, 1e-4, 0.0, -1e-4];
    let x = [1e-3; 6];
    let mut u_ff = [0.0; 2];
    let n = allocations_in(|| {
        for _ in 0..500 {
            let d = rls.update(&z)[0];
            let d2 = est.update(&z, &x, &[1.0, 2.0])[0];
            ff.apply(&[d + d2], &mut u_ff);
        }
        rls.reset();
        est.reset();
    });
    assert_eq!(n, 0, "RLS update allocated {n} times");
}
