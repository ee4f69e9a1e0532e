//! The online repetitive MPC against the linear closed loop and the reference simulation.

use crate::mpc_common::loop_sim::*;
use crate::mpc_common::*;
use avc_control::controller::Controller;
use avc_control::design::{full_loop_matrix, DesignConfig, ObserverSettings};
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions};
use avc_control::mpc::design::MpcSettings;
use faer::Mat;

fn literal_config(internal_model: &str) -> DesignConfig {
    DesignConfig {
        internal_model: internal_model.to_string(),
        mpc: MpcSettings::paper_literal(),
        observer: ObserverSettings {
            time_varying: false,
            ..ObserverSettings::default()
        },
        ..DesignConfig::default()
    }
}

/// `sim_consistency`: with the steady Kalman gain, no DRC and inactive constraints the
/// step-by-step controller equals the linear closed-loop matrix, and the pulse RMS matches the
/// reference's.
#[test]
fn step_matches_linear_closed_loop_and_reference_rms() {
    let r = reference();
    // (internal model, RMS tolerance, step-vs-matrix tolerance relative to max |y|); the
    // reference's own simulator agrees with its matrix to 1e-15 / 1e-11
    for (name, tol, tol_lin) in [("osc103.86", 1e-9, 1e-11), ("full", 1e-7, 1e-8)] {
        let d = full_design(&literal_config(name));
        let mut opts = RuntimeOptions::from_design(&d);
        opts.drc = false;
        let mut ctl = RepetitiveMpc::new(&d, opts).unwrap();
        let t = full_loop_matrix(&d.plant.sys, &d.aug, &d.mpc.k, &d.kalman_gain);
        let dim = t.nrows();
        let mut z = Mat::<f64>::zeros(dim, 1);
        let mut plant = PlantSim::new(&d);
        let mut u = [0.0; 2];
        let (mut sum_sq, mut max_diff, mut max_y) = (0.0, 0.0f64, 0.0f64);
        for k in 0..10_000 {
            let dist = if k < 5000 { 1.0 } else { 0.0 };
            let y = plant.output();
            let y_lin: f64 = (0..6).map(|j| d.plant.sys.c()[(0, j)] * z[(j, 0)]).sum();
            max_diff = max_diff.max((y - y_lin).abs());
            max_y = max_y.max(y.abs());
            sum_sq += y * y;
            ctl.step(&[y], &mut u);
            plant.advance(&u, dist);
            let mut zn = &t * &z;
            for j in 0..6 {
                zn[(j, 0)] += d.plant.h[(j, 0)] * dist;
            }
            z = zn;
        }
        assert_eq!(
            ctl.qp_stats().calls,
            0,
            "{name}: constraints should be inactive"
        );
        assert!(
            max_diff < tol_lin * max_y,
            "{name}: step vs linear loop {max_diff:e}"
        );
        let rms = (sum_sq / 10_000.0).sqrt();
        let want = r["sim_consistency"][name]["rms_y_steady_kalman"]
            .as_f64()
            .unwrap();
        assert!(
            (rms - want).abs() < tol * want,
            "{name}: rms {rms} vs {want}"
        );
    }
}

#[test]
fn steady_kalman_gain_matches_reference() {
    let r = reference();
    for name in ["osc103.86", "full"] {
        let d = full_design(&literal_config(name));
        let want = mat(&r["designs"][name]["kalman"]["Kf"]);
        let e = max_abs_diff(&d.kalman_gain, &want) / max_abs(&want);
        assert!(e < 1e-9, "{name}: Kf rel. error {e:e}");
    }
}

#[test]
fn full_loop_radius_and_drc_gain_match_reference() {
    let r = reference();
    for name in ["osc103.86", "full"] {
        let d = full_design(&literal_config(name));
        let want = r["designs"][name]["full_loop_max_abs_eig"]
            .as_f64()
            .unwrap();
        // the reference's 48-state eigenvalue solve is itself off by 2e-8 (the Gamma roots are
        // the same 0.9993102380 for both internal models)
        let got = d.full_loop_radius;
        assert!((got - want).abs() < 3e-8, "{name}: {got} vs {want}");
        if name == "osc103.86" {
            // the 18-state loop matrix itself has the same radius
            let t = full_loop_matrix(&d.plant.sys, &d.aug, &d.mpc.k, &d.kalman_gain);
            let rho = avc_control::riccati::spectral_radius(&t).unwrap();
            assert!((rho - want).abs() < 1e-9, "matrix radius {rho}");
        }
        let g = mat(&r["rls"]["G_discrete"]);
        assert!(max_abs_diff(&d.drc_gain, &g) < 1e-10);
    }
}

/// With large disturbances the first-move constraints hold on the actual input (no clipping).
#[test]
fn first_move_constraints_hold_on_the_actual_input() {
    for name in ["osc103.86", "full"] {
        let d = full_design(&DesignConfig {
            internal_model: name.to_string(),
            ..DesignConfig::default()
        });
        let mut ctl = RepetitiveMpc::new(&d, RuntimeOptions::from_design(&d)).unwrap();
        let mut plant = PlantSim::new(&d);
        let mut u = [0.0; 2];
        let mut peak = 0.0f64;
        let amp = if name == "full" { 3.0 } else { 30.0 };
        for k in 0..3000 {
            let dist = amp * (2.0 * std::f64::consts::PI * 16.0 * k as f64 * 5e-4).sin();
            ctl.step(&[plant.output()], &mut u);
            peak = peak.max(u[0].abs()).max(u[1].abs());
            plant.advance(&u, dist);
        }
        let s = ctl.qp_stats();
        assert!(s.calls > 0, "{name}: the constraints were never active");
        assert_eq!(s.not_converged, 0, "{name}");
        assert!(peak <= 200.0 + 1e-6, "{name}: peak |u| = {peak}");
    }
}

/// The applied-input hook: telling the controller the command itself changes nothing; telling
/// it a clipped input changes its internal-model filter and observer.
#[test]
fn applied_input_feeds_the_internal_model_filter() {
    let d = full_design(&DesignConfig::default());
    let opts = RuntimeOptions::from_design(&d);
    let mut a = RepetitiveMpc::new(&d, opts.clone()).unwrap();
    let mut b = RepetitiveMpc::new(&d, opts.clone()).unwrap();
    let mut c = RepetitiveMpc::new(&d, opts).unwrap();
    let (mut ua, mut ub, mut uc) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for k in 0..50 {
        let y = [1e-3 * (k as f64 * 0.2).sin()];
        a.step(&y, &mut ua);
        b.step(&y, &mut ub);
        c.step(&y, &mut uc);
        b.set_applied_input(&ub.clone());
        let clipped = [uc[0].clamp(-0.1, 0.1), uc[1].clamp(-0.1, 0.1)];
        c.set_applied_input(&clipped);
    }
    assert!((ua[0] - ub[0]).abs() < 1e-12 && (ua[1] - ub[1]).abs() < 1e-12);
    assert_ne!(a.state_estimate(), c.state_estimate());
}

#[test]
fn reset_restarts_the_controller() {
    let d = full_design(&DesignConfig::default());
    let mut ctl = RepetitiveMpc::new(&d, RuntimeOptions::from_design(&d)).unwrap();
    let mut first = Vec::new();
    let mut u = [0.0; 2];
    for round in 0..2 {
        for k in 0..20 {
            ctl.step(&[1e-3 * k as f64], &mut u);
            if round == 0 {
                first.push(u);
            } else {
                assert_eq!(first[k], u);
            }
        }
        ctl.reset();
    }
    assert!(ctl.telemetry().disturbance_estimate.is_some());
}

/// The design JSON (ARCHITECTURE.md "Design JSON") carries what `avc design` reports.
#[test]
fn design_json_has_the_documented_fields() {
    let d = full_design(&DesignConfig::default());
    let j: serde_json::Value = serde_json::from_str(&d.to_json()).unwrap();
    assert_eq!(j["mpc"]["decision_variables"], 10);
    assert_eq!(j["mpc"]["conventional_decision_variables"], 40);
    assert_eq!(j["gamma"]["modes"][0], "osc103.86");
    assert_eq!(j["augmented"]["a"].as_array().unwrap().len(), 8);
    assert_eq!(
        j["mpc"]["closed_loop_eigenvalues"][0]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    assert_eq!(
        j["lqr"]["closed_loop_eigenvalues"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    assert_eq!(j["kalman"]["predictor_gain"].as_array().unwrap().len(), 8);
    assert_eq!(j["constraints"]["horizon"], 1);
    assert_eq!(j["settings"]["mpc"]["basis"], "unscaled");
    let rho = j["full_loop_spectral_radius"].as_f64().unwrap();
    assert!((rho - 0.999310238).abs() < 1e-8);
    // deterministic bytes
    assert_eq!(d.to_json(), full_design(&DesignConfig::default()).to_json());
}
