//! The gamma-LQR of the reference (REFERENCE.md section 3): `dlqr(A_aug/0.95, B_aug/0.95,
//! Qbar, Rbar)` with Qbar = 10 C_aug' C_aug, Rbar = 3e-3 I, for the 8-state (`osc103.86`) and the
//! 18-state (`full`) augmented system of eq. (6).

use crate::common::*;
use avc_control::riccati::{dlqr, Lqr};
use faer::Mat;

fn gamma_lqr(internal_model: &str) -> (Lqr, serde_json::Value) {
    let reference = reference();
    let aug = paper_augmented(&reference, internal_model);
    let tuning = &reference["tuning"];
    let gamma = tuning["gamma"].as_f64().unwrap();
    let qbar = aug.c.transpose() * &aug.c * faer::Scale(tuning["q_weight"].as_f64().unwrap());
    let rbar = Mat::<f64>::identity(2, 2) * faer::Scale(tuning["r_weight"].as_f64().unwrap());
    let lqr = dlqr(
        &(&aug.a * faer::Scale(1.0 / gamma)),
        &(&aug.b * faer::Scale(1.0 / gamma)),
        &qbar,
        &rbar,
    )
    .expect("gamma-LQR exists");
    (lqr, reference["designs"][internal_model]["glqr"].clone())
}

/// The poles of the gamma-scaled loop, times gamma, are those of `A_aug - B_aug K`, which the
/// reference lists (all inside |z| < gamma).
fn unscaled_poles(lqr: &Lqr) -> Vec<num_complex::Complex64> {
    lqr.closed_loop_poles.iter().map(|z| z * 0.95).collect()
}

#[test]
fn gamma_lqr_8_state_matches_reference_to_1e10() {
    let (lqr, glqr) = gamma_lqr("osc103.86");
    let k_err = rel_err(&lqr.k, &mat_of(&glqr["K"]));
    assert!(k_err < 1e-10, "gain rel. error {k_err:e}");
    let eig_err = eig_distance(&unscaled_poles(&lqr), &complex_of(&glqr["cl_eig"]));
    assert!(eig_err < 1e-10, "eigenvalue distance {eig_err:e}");
    assert!(lqr.residual < 1e-12, "residual {:e}", lqr.residual);
    eprintln!(
        "osc103.86: K rel err {k_err:e}, eig dist {eig_err:e}, residual {:e}",
        lqr.residual
    );
    let trace: f64 = (0..lqr.p.nrows()).map(|i| lqr.p[(i, i)]).sum();
    let tr_ref = glqr["P_inf_trace"].as_f64().unwrap();
    assert!(((trace - tr_ref) / tr_ref).abs() < 1e-10);
}

#[test]
fn gamma_lqr_18_state_matches_reference_to_1e7() {
    let (lqr, glqr) = gamma_lqr("full");
    let k_err = rel_err(&lqr.k, &mat_of(&glqr["K"]));
    assert!(k_err < 1e-7, "gain rel. error {k_err:e}");
    let eig_err = eig_distance(&unscaled_poles(&lqr), &complex_of(&glqr["cl_eig"]));
    assert!(eig_err < 1e-7, "eigenvalue distance {eig_err:e}");
    // cond(P) ~ 2.5e17 here: the residual is still at rounding level relative to ||A'PA||.
    assert!(lqr.residual < 1e-12, "residual {:e}", lqr.residual);
    eprintln!(
        "full: K rel err {k_err:e}, eig dist {eig_err:e}, residual {:e}",
        lqr.residual
    );
}
