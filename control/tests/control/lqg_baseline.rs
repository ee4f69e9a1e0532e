//! The LQG baseline on the paper's design model (Appendix A, ZOH at 500 us): its step against
//! the linear closed-loop matrix, the separation principle, and the saturation block.

use crate::common::*;
use avc_control::controller::Controller;
use avc_control::lqg::{closed_loop_matrix, EstimateForm, Lqg, LqgSettings};
use avc_control::riccati::{dlqr, eigenvalues_by_modulus};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;

fn plant_and_h() -> (StateSpace, Mat<f64>) {
    let reference = reference();
    let model = &reference["model"];
    let plant = StateSpace::with_default_names(
        Domain::Discrete {
            ts: model["Ts"].as_f64().unwrap(),
        },
        mat_of(&model["Ad"]),
        mat_of(&model["Bd"]),
        mat_of(&model["Cd"]),
        Mat::zeros(1, 2),
    )
    .unwrap();
    (plant, mat_of(&model["Hd"]))
}

fn settings(form: EstimateForm, u_max: f64) -> LqgSettings {
    LqgSettings {
        output_weight: Mat::from_fn(1, 1, |_, _| 10.0),
        input_weight: Mat::<f64>::identity(2, 2) * faer::Scale(3e-3),
        process_noise: Mat::from_fn(1, 1, |_, _| 1.0),
        measurement_noise: Mat::from_fn(1, 1, |_, _| 1e-6),
        u_max: vec![u_max; 2],
        form,
        measurement: Default::default(),
    }
}

#[test]
fn regulator_is_lqry_and_loop_obeys_separation() {
    let (plant, h) = plant_and_h();
    let lqg = Lqg::new(&plant, &h, &settings(EstimateForm::Current, 200.0)).unwrap();
    let q = plant.c().transpose() * faer::Scale(10.0) * plant.c();
    let lqr = dlqr(
        plant.a(),
        plant.b(),
        &q,
        &(Mat::<f64>::identity(2, 2) * faer::Scale(3e-3)),
    )
    .unwrap();
    assert!(rel_err(&lqg.design().regulator.k, &lqr.k) < 1e-14);
    for form in [EstimateForm::Current, EstimateForm::Predicted] {
        let poles =
            eigenvalues_by_modulus(&closed_loop_matrix(&plant, lqg.design(), form)).unwrap();
        let d = eig_distance(&poles, &lqg.design().closed_loop_poles);
        assert!(d < 1e-9, "{form:?}: separation principle violated by {d:e}");
    }
    let rho = lqg.design().closed_loop_poles[0].norm();
    assert!(rho < 1.0);
}

/// Run the controller on the noise-free plant from `x0` and compare with powers of the linear
/// closed-loop matrix on `[x; x_hat(k|k-1)]`.
fn step_matches_linear_loop(form: EstimateForm) {
    let (plant, h) = plant_and_h();
    let mut lqg = Lqg::new(&plant, &h, &settings(form, 1e9)).unwrap();
    let big = closed_loop_matrix(&plant, lqg.design(), form);
    let x0 = [1e-3, -2e-3, 5e-4, 1e-3, -1e-3, 2e-3];
    let mut x: Vec<f64> = x0.to_vec();
    let mut z: Vec<f64> = x0.iter().copied().chain([0.0; 6]).collect();
    let mut u = [0.0; 2];
    let mut moved = false;
    for k in 0..400 {
        let y = [(0..6).map(|j| plant.c()[(0, j)] * x[j]).sum::<f64>()];
        lqg.step(&y, &mut u);
        moved |= u[0].abs() > 1e-3;
        x = (0..6)
            .map(|i| {
                (0..6).map(|j| plant.a()[(i, j)] * x[j]).sum::<f64>()
                    + (0..2).map(|j| plant.b()[(i, j)] * u[j]).sum::<f64>()
            })
            .collect();
        z = (0..12)
            .map(|i| (0..12).map(|j| big[(i, j)] * z[j]).sum())
            .collect();
        let err = (0..6).map(|i| (x[i] - z[i]).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "{form:?}: k = {k}: state differs by {err:e}");
    }
    assert!(moved, "the controller acted");
    assert!(lqg.telemetry().output_error.is_some());
}

#[test]
fn current_form_step_matches_linear_loop() {
    step_matches_linear_loop(EstimateForm::Current);
}

#[test]
fn predicted_form_step_matches_linear_loop() {
    step_matches_linear_loop(EstimateForm::Predicted);
}

#[test]
fn saturation_clips_and_reset_restarts() {
    let (plant, h) = plant_and_h();
    let mut lqg = Lqg::new(&plant, &h, &settings(EstimateForm::Current, 1.0)).unwrap();
    let mut u = [0.0; 2];
    let mut clipped = false;
    for k in 0..50 {
        let y = [if k < 25 { 1.0 } else { -1.0 }];
        lqg.step(&y, &mut u);
        assert!(u.iter().all(|v| v.abs() <= 1.0));
        clipped |= u.iter().any(|v| v.abs() == 1.0);
    }
    assert!(clipped);
    lqg.reset();
    let mut fresh = Lqg::new(&plant, &h, &settings(EstimateForm::Current, 1.0)).unwrap();
    let mut u2 = [0.0; 2];
    lqg.step(&[0.3], &mut u);
    fresh.step(&[0.3], &mut u2);
    assert_eq!(u, u2);
}

#[test]
fn invalid_design_inputs_are_named_errors() {
    let (plant, h) = plant_and_h();
    let mut s = settings(EstimateForm::Current, 200.0);
    s.u_max = vec![200.0, 0.0];
    assert!(Lqg::new(&plant, &h, &s)
        .unwrap_err()
        .to_string()
        .contains("u_max[1]"));
    let s = settings(EstimateForm::Current, 200.0);
    let e = Lqg::new(&plant, &Mat::zeros(5, 1), &s).unwrap_err();
    assert!(e.to_string().contains("noise_input"), "{e}");
}
