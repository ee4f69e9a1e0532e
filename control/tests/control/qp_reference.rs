//! Hildreth's QP against Clarabel (an interior-point solver) and the reference's certified
//! optima (REFERENCE.md section 5).

use crate::common::*;
use avc_control::qp::{Hildreth, HildrethSettings, QpStatus};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use faer::Mat;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal, Uniform};

/// `min 1/2 x'Ex + x'F s.t. Mx <= b` by Clarabel with tight tolerances.
fn clarabel_solve(e: &Mat<f64>, f: &[f64], m: &Mat<f64>, b: &[f64]) -> Vec<f64> {
    let dense = |a: &Mat<f64>| -> Vec<Vec<f64>> {
        (0..a.nrows())
            .map(|i| (0..a.ncols()).map(|j| a[(i, j)]).collect())
            .collect()
    };
    let p = CscMatrix::from(dense(e).iter().map(|r| r.as_slice())).to_triu();
    let a = CscMatrix::from(dense(m).iter().map(|r| r.as_slice()));
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        tol_ktratio: 1e-8,
        max_iter: 400,
        ..DefaultSettings::default()
    };
    let cones = [NonnegativeConeT(m.nrows())];
    let mut solver = DefaultSolver::new(&p, f, &a, b, &cones, settings).unwrap();
    solver.solve();
    assert!(
        matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "clarabel: {:?}",
        solver.solution.status
    );
    solver.solution.x.clone()
}

fn max_abs_diff(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// The reference generator's distributions (G = N(10,10), E = GG' + 10I, F = 5 N(10),
/// M = N(40,10), b = U(0.1, 1)), here from a seeded ChaCha8 stream.
fn random_qp(
    rng: &mut ChaCha8Rng,
    n: usize,
    nc: usize,
) -> (Mat<f64>, Vec<f64>, Mat<f64>, Vec<f64>) {
    let mut normal = || -> f64 { StandardNormal.sample(rng) };
    let g = Mat::from_fn(n, n, |_, _| normal());
    let e = &g * g.transpose() + Mat::<f64>::identity(n, n) * faer::Scale(10.0);
    let f: Vec<f64> = (0..n).map(|_| 5.0 * normal()).collect();
    let m = Mat::from_fn(nc, n, |_, _| normal());
    let uniform = Uniform::new(0.1, 1.0).unwrap();
    let b: Vec<f64> = (0..nc).map(|_| uniform.sample(rng)).collect();
    (e, f, m, b)
}

#[test]
fn agrees_with_clarabel_on_200_seeded_random_qps() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let mut worst = 0.0f64;
    let mut max_sweeps = 0;
    let mut active = 0;
    for case in 0..200 {
        let (e, f, m, b) = random_qp(&mut rng, 10, 40);
        let mut qp = Hildreth::new(&e, &m, HildrethSettings::default()).unwrap();
        let s = qp.solve(&f, &b).unwrap();
        assert_eq!(s.status, QpStatus::Solved, "case {case}");
        let x_ref = clarabel_solve(&e, &f, &m, &b);
        let err = max_abs_diff(&s.x, &x_ref);
        assert!(err < 1e-8, "case {case}: |x - x_clarabel| = {err:e}");
        assert!(
            s.max_violation < 1e-10,
            "case {case}: violation {:e}",
            s.max_violation
        );
        worst = worst.max(err);
        max_sweeps = max_sweeps.max(s.sweeps);
        active += s.multipliers.iter().filter(|&&l| l > 0.0).count();
    }
    eprintln!(
        "200 random QPs: max |x - x_clarabel| = {worst:e}, max sweeps {max_sweeps}, mean active {}",
        active as f64 / 200.0
    );
}

/// A stored instance: `E, F, M, b` and the certified optimum `x` with its cost.
struct Instance {
    e: Mat<f64>,
    f: Vec<f64>,
    m: Mat<f64>,
    b: Vec<f64>,
    x: Vec<f64>,
    cost: f64,
}

fn instance(name: &str) -> Instance {
    let reference = reference();
    let h = &reference["hildreth"][name];
    Instance {
        e: mat_of(&h["E"]),
        f: vec_of(&h["F"]),
        m: mat_of(&h["M"]),
        b: vec_of(&h["b"]),
        x: vec_of(&h["exact_x"]),
        cost: h["exact_cost"].as_f64().unwrap(),
    }
}

#[test]
fn seeded_reference_instance_reaches_the_certified_optimum() {
    let Instance {
        e,
        f,
        m,
        b,
        x: x_exact,
        cost,
    } = instance("random_seed12345");
    let mut qp = Hildreth::new(&e, &m, HildrethSettings::default()).unwrap();
    let s = qp.solve(&f, &b).unwrap().clone();
    assert_eq!(s.status, QpStatus::Solved);
    let err = max_abs_diff(&s.x, &x_exact);
    assert!(err < 1e-12, "|x - x_exact| = {err:e}");
    let ex = (0..e.nrows())
        .map(|i| (0..e.ncols()).map(|j| e[(i, j)] * s.x[j]).sum::<f64>())
        .collect::<Vec<_>>();
    let c: f64 = 0.5 * s.x.iter().zip(&ex).map(|(a, b)| a * b).sum::<f64>()
        + s.x.iter().zip(&f).map(|(a, b)| a * b).sum::<f64>();
    assert!((c - cost).abs() < 1e-12, "cost {c} vs {cost}");
    // The active set is the certified one [0, 7, 13, 17, 21, 26, 31].
    let active: Vec<usize> = (0..s.multipliers.len())
        .filter(|&i| s.multipliers[i] > 0.0)
        .collect();
    assert_eq!(active, vec![0, 7, 13, 17, 21, 26, 31]);
    let x_clarabel = clarabel_solve(&e, &f, &m, &b);
    assert!(max_abs_diff(&s.x, &x_clarabel) < 1e-8);
    eprintln!(
        "random_seed12345: {} sweeps, |x - x_exact| = {err:e}",
        s.sweeps
    );

    // Wang's rule (38 sweeps) is not converged here: the limit is flagged.
    let mut wang = Hildreth::new(
        &e,
        &m,
        HildrethSettings {
            max_sweeps: 38,
            ..HildrethSettings::default()
        },
    )
    .unwrap();
    let w = wang.solve(&f, &b).unwrap();
    assert_eq!(w.status, QpStatus::NotConverged);
    assert!(max_abs_diff(&w.x, &x_exact) > 1e-5);
}

#[test]
fn first_move_mpc_instances_converge_in_a_few_sweeps() {
    for name in ["mpc_osc103.86_scaled_Nc1", "mpc_full_scaled_Nc1"] {
        let Instance {
            e,
            f,
            m,
            b,
            x: x_exact,
            ..
        } = instance(name);
        let mut qp = Hildreth::new(&e, &m, HildrethSettings::default()).unwrap();
        let s = qp.solve(&f, &b).unwrap().clone();
        assert_eq!(s.status, QpStatus::Solved, "{name}");
        assert!(s.sweeps <= 10, "{name}: {} sweeps", s.sweeps);
        let scale = x_exact.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let err = max_abs_diff(&s.x, &x_exact) / scale;
        assert!(
            err < 1e-10,
            "{name}: relative error to the certified optimum {err:e}"
        );
        let x_clarabel = clarabel_solve(&e, &f, &m, &b);
        let err_c = max_abs_diff(&s.x, &x_clarabel) / scale;
        assert!(err_c < 1e-8, "{name}: relative error to clarabel {err_c:e}");
        // A warm start from the converged multipliers needs at most one sweep.
        let again = qp.solve(&f, &b).unwrap();
        assert!(
            again.sweeps <= 1,
            "{name}: warm start took {} sweeps",
            again.sweeps
        );
        eprintln!(
            "{name}: {} sweeps, rel. error {err:e} (exact), {err_c:e} (clarabel)",
            s.sweeps
        );
    }
}

#[test]
fn horizon_constrained_mpc_instances_are_flagged_not_converged() {
    // REFERENCE.md section 10 item 2: with constraints over the whole horizon the rows grow
    // like beta^j and Hildreth is still far off after 1e5 sweeps; the solver must say so.
    for name in ["mpc_osc103.86_scaled_Nc20", "mpc_osc103.86_unscaled_Nc20"] {
        let Instance {
            e,
            f,
            m,
            b,
            x: x_exact,
            ..
        } = instance(name);
        let mut qp = Hildreth::new(
            &e,
            &m,
            HildrethSettings {
                max_sweeps: 2000,
                ..HildrethSettings::default()
            },
        )
        .unwrap();
        let s = qp.solve(&f, &b).unwrap();
        assert_eq!(s.status, QpStatus::NotConverged, "{name}");
        assert!(max_abs_diff(&s.x, &x_exact) > 1.0, "{name}");
    }
}
