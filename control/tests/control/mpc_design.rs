//! The gamma-LQR and the Laguerre MPC of eq. (16-18) against the reference (designs.*, sweep.*).

use crate::mpc_common::*;
use avc_control::mpc::constraints::{ConstraintSettings, InputConstraints};
use avc_control::mpc::design::{
    max_matched_distance, LaguerreBasis, MpcDesign, MpcSettings, RlForm,
};
use faer::Mat;

fn settings(basis: LaguerreBasis, r_form: RlForm) -> MpcSettings {
    MpcSettings {
        basis,
        r_form,
        ..MpcSettings::default()
    }
}

fn rel(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    max_abs_diff(a, b) / max_abs(b)
}

#[test]
fn gamma_lqr_matches_reference() {
    let r = reference();
    for (name, tol) in [("osc103.86", 1e-10), ("full", 1e-7)] {
        let aug = augmented(name);
        let d = MpcDesign::new(&aug, &MpcSettings::default()).unwrap();
        let want = mat(&r["designs"][name]["glqr"]["K"]);
        let e = rel(&d.gamma_lqr.k, &want);
        assert!(e < tol, "{name}: gamma-LQR gain rel. error {e:e}");
        let eig = complex(&r["designs"][name]["glqr"]["cl_eig"]);
        let de = max_matched_distance(&d.lqr_eigenvalues, &eig);
        assert!(de < tol, "{name}: gamma-LQR eigenvalues {de:e}");
        assert!(d.lqr_eigenvalues[0].norm() < 0.95);
    }
}

#[test]
fn laguerre_mpc_gains_match_reference_for_every_reading() {
    let r = reference();
    for (name, tol) in [("osc103.86", 1e-9), ("full", 1e-7)] {
        let aug = augmented(name);
        for (key, basis, form) in [
            ("scaled_paperRL", LaguerreBasis::Scaled, RlForm::FiniteSum),
            ("scaled_wangRL", LaguerreBasis::Scaled, RlForm::WangIdentity),
            (
                "unscaled_paperRL",
                LaguerreBasis::Unscaled,
                RlForm::FiniteSum,
            ),
        ] {
            let d = MpcDesign::new(&aug, &settings(basis, form)).unwrap();
            let want = &r["designs"][name]["mpc"][key];
            let e = rel(&d.k, &mat(&want["K"]));
            assert!(e < tol, "{name}/{key}: K rel. error {e:e}");
            assert!(
                rel(&d.omega, &mat(&want["Omega"])) < tol,
                "{name}/{key}: Omega"
            );
            assert!(rel(&d.psi, &mat(&want["Psi"])) < tol, "{name}/{key}: Psi");
            let de = max_matched_distance(&d.eigenvalues, &complex(&want["cl_eig"]));
            assert!(de < tol, "{name}/{key}: eigenvalues {de:e}");
            let ge = d.gain_error_vs_lqr();
            let gw = want["gain_relerr_vs_glqr"].as_f64().unwrap();
            assert!(
                (ge - gw).abs() < 1e-6 * gw.max(1e-3),
                "{name}/{key}: {ge} vs {gw}"
            );
            assert_eq!(d.decision_variables(), 10);
        }
    }
}

/// Section 3 convergence tables: the unconstrained MPC approaching the gamma-LQR as N_l grows.
#[test]
fn convergence_tables_of_section_3() {
    let r = reference();
    for (name, key, basis) in [
        ("osc103.86", "scaled_paperRL", LaguerreBasis::Scaled),
        ("osc103.86", "unscaled_paperRL", LaguerreBasis::Unscaled),
        ("full", "unscaled_paperRL", LaguerreBasis::Unscaled),
    ] {
        let aug = augmented(name);
        let cells = r["sweep"][name][key].as_array().unwrap();
        for cell in cells {
            let (n, nl) = (
                cell["N"].as_u64().unwrap() as usize,
                cell["Nl"].as_u64().unwrap() as usize,
            );
            if !([(5, 5), (10, 3), (20, 1), (20, 5), (40, 8)].contains(&(n, nl))) {
                continue;
            }
            let s = MpcSettings {
                horizon: n,
                laguerre_terms: vec![nl],
                ..settings(basis, RlForm::FiniteSum)
            };
            let d = MpcDesign::new(&aug, &s).unwrap();
            let want = cell["gain_relerr"].as_f64().unwrap();
            let got = d.gain_error_vs_lqr();
            // relative agreement; the smallest entries (~1e-8) are limited by the LQR accuracy
            let tol = if name == "full" { 1e-4 } else { 1e-6 };
            assert!(
                (got - want).abs() <= tol * want + 1e-10,
                "{name}/{key} N={n} Nl={nl}: {got:e} vs {want:e}"
            );
        }
    }
}

#[test]
fn paper_literal_is_selectable_and_default_is_unscaled() {
    assert_eq!(MpcSettings::default().basis, LaguerreBasis::Unscaled);
    assert_eq!(MpcSettings::paper_literal().basis, LaguerreBasis::Scaled);
    assert_eq!(MpcSettings::paper_literal().r_form, RlForm::FiniteSum);
}

#[test]
fn bad_settings_are_named_errors() {
    let aug = augmented("osc103.86");
    for s in [
        MpcSettings {
            gamma: 1.2,
            ..MpcSettings::default()
        },
        MpcSettings {
            horizon: 0,
            ..MpcSettings::default()
        },
        MpcSettings {
            laguerre_pole: vec![0.5, 0.5, 0.5],
            ..MpcSettings::default()
        },
    ] {
        assert!(matches!(
            MpcDesign::new(&aug, &s),
            Err(avc_control::mpc::design::MpcDesignError::BadSetting { .. })
        ));
    }
}

/// The constraint rows and bounds of the reference's Hildreth MPC instances
/// (`hildreth.mpc_*`: X0 scaled to a 400 V first move, u(k-i) = [150, -150]).
#[test]
fn constraint_rows_match_reference_instances() {
    let r = reference();
    for (key, name, nc) in [
        ("mpc_osc103.86_scaled_Nc1", "osc103.86", 1),
        ("mpc_osc103.86_scaled_Nc20", "osc103.86", 20),
        ("mpc_full_scaled_Nc1", "full", 1),
    ] {
        let inst = &r["hildreth"][key];
        let aug = augmented(name);
        let d = MpcDesign::new(&aug, &MpcSettings::paper_literal()).unwrap();
        let c = InputConstraints::new(
            &d,
            &aug.gamma,
            &ConstraintSettings {
                horizon: nc,
                ..ConstraintSettings::default()
            },
        )
        .unwrap();
        let want_m = mat(&inst["M"]);
        assert!(rel(&c.m, &want_m) < 1e-9, "{key}: M");
        let upast = vec(&inst["upast"]);
        let mut b = vec![0.0; c.nrows()];
        c.fill_bounds(&upast, &[0.0, 0.0], &mut b);
        let want_b = vec(&inst["b"]);
        let eb = b
            .iter()
            .zip(&want_b)
            .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
            .fold(0.0, f64::max);
        assert!(eb < 1e-9, "{key}: b {eb:e}");
        let x0 = vec(&inst["X0"]);
        let f: Vec<f64> = (0..d.psi.nrows())
            .map(|i| (0..x0.len()).map(|j| d.psi[(i, j)] * x0[j]).sum())
            .collect();
        let want_f = vec(&inst["F"]);
        let scale = want_f.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let ef = f
            .iter()
            .zip(&want_f)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        // the 18-state design is meaningful to ~8-9 digits (cond(P_inf) ~ 1e17, REFERENCE §10.6)
        let tol = if name == "full" { 1e-6 } else { 1e-9 };
        assert!(ef < tol * scale, "{key}: F {:e} (relative)", ef / scale);
    }
}

#[test]
fn rate_rows_difference_the_amplitude_rows() {
    let aug = augmented("osc103.86");
    let d = MpcDesign::new(&aug, &MpcSettings::default()).unwrap();
    let c = InputConstraints::new(
        &d,
        &aug.gamma,
        &ConstraintSettings {
            horizon: 3,
            rate: Some(vec![50.0]),
            ..ConstraintSettings::default()
        },
    )
    .unwrap();
    assert_eq!(c.nrows(), 4 * 3 * 2);
    let u_past = [10.0, -5.0, 8.0, -4.0];
    let mut b = vec![0.0; c.nrows()];
    c.fill_bounds(&u_past, &[0.0, 0.0], &mut b);
    // first-move rate row: Mu_0 eta <= 50 - (free_0 - u(k-1))
    let free0 = c.free[(0, 0)] * u_past[0] + c.free[(0, 1)] * u_past[2];
    assert!((b[12] - (50.0 - (free0 - u_past[0]))).abs() < 1e-12);
    for col in 0..10 {
        assert_eq!(c.m[(12, col)], c.mu[(0, col)]);
        assert!((c.m[(14, col)] - (c.mu[(2, col)] - c.mu[(0, col)])).abs() < 1e-12);
    }
}

/// Hildreth on the reference's MPC instances built from this crate's design: the first-move
/// problems (active constraints) agree with the certified optimum; the horizon-constrained one
/// (rows growing like beta^j) is flagged as not converged instead of returning a silent answer.
#[test]
fn hildreth_on_reference_mpc_instances() {
    use avc_control::qp::{Hildreth, HildrethSettings, QpStatus};
    let r = reference();
    for (key, name, nc) in [
        ("mpc_osc103.86_scaled_Nc1", "osc103.86", 1),
        ("mpc_full_scaled_Nc1", "full", 1),
        ("mpc_osc103.86_scaled_Nc20", "osc103.86", 20),
    ] {
        let inst = &r["hildreth"][key];
        let aug = augmented(name);
        let d = MpcDesign::new(&aug, &MpcSettings::paper_literal()).unwrap();
        let c = InputConstraints::new(
            &d,
            &aug.gamma,
            &ConstraintSettings {
                horizon: nc,
                ..ConstraintSettings::default()
            },
        )
        .unwrap();
        let upast = vec(&inst["upast"]);
        let mut b = vec![0.0; c.nrows()];
        c.fill_bounds(&upast, &[0.0, 0.0], &mut b);
        let x0 = vec(&inst["X0"]);
        let f: Vec<f64> = (0..d.psi.nrows())
            .map(|i| (0..x0.len()).map(|j| d.psi[(i, j)] * x0[j]).sum())
            .collect();
        let settings = HildrethSettings {
            max_sweeps: 2000,
            ..HildrethSettings::default()
        };
        let mut qp = Hildreth::new(&d.omega, &c.m, settings).unwrap();
        let sol = qp.solve(&f, &b).unwrap();
        let exact = vec(&inst["exact_x"]);
        let err = sol
            .x
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if nc == 1 {
            assert_eq!(sol.status, QpStatus::Solved, "{key}");
            let scale = exact.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let tol = if name == "full" { 1e-6 } else { 1e-8 };
            assert!(err < tol * scale.max(1.0), "{key}: {err:e}");
            assert!(sol.sweeps < 20, "{key}: {} sweeps", sol.sweeps);
        } else {
            assert_eq!(sol.status, QpStatus::NotConverged, "{key}");
        }
    }
}
