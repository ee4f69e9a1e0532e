//! One repetitive-MPC controller step (unconstrained and with active first-move constraints) at
//! the paper's design size (8 and 18 augmented states), against the equivalent full-horizon MPC
//! (N*m = 40 decision variables) solved by Clarabel on the same instance.
//!
//! `kernel_*`: the matrix-vector products of one step (the controller's online path) at the
//! design's sizes, in nalgebra (what `RepetitiveMpc` and the Kalman observer use) against faer
//! (the offline design's library) and a plain loop, all into preallocated storage: the
//! measured basis of the choice of nalgebra on the controller path (ARCHITECTURE.md).
//!
//! Run: `cargo bench -p avc-control --bench mpc_step -- --warm-up-time 1 --measurement-time 3`

use avc_control::controller::Controller;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions, SaturationHandling};
use avc_ident::model_io::read_model;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT};
use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn design(internal_model: &str) -> RepetitiveDesign {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../datasets/appendix_a");
    let plant = read_model(&dir.join("plant.json")).unwrap();
    let dist = read_model(&dir.join("disturbance.json")).unwrap();
    let config = DesignConfig {
        internal_model: internal_model.to_string(),
        ..DesignConfig::default()
    };
    RepetitiveDesign::new(&plant, &dist, &config).unwrap()
}

/// Time `iters` controller steps in closed loop with the plant, driven by a 16 Hz disturbance of
/// amplitude `amp` through H; only the `step` call is timed.
fn closed_loop_steps(
    ctl: &mut RepetitiveMpc,
    d: &RepetitiveDesign,
    amp: f64,
    iters: u64,
) -> Duration {
    let sys = &d.plant.sys;
    let (n, m) = (sys.nstates(), sys.ninputs());
    let mut x = vec![0.0; n];
    let mut xn = vec![0.0; n];
    let mut y = vec![0.0; 1];
    let mut u = vec![0.0; m];
    let mut total = Duration::ZERO;
    for k in 0..iters {
        y[0] = (0..n).map(|j| sys.c()[(0, j)] * x[j]).sum();
        let t0 = Instant::now();
        ctl.step(black_box(&y), &mut u);
        total += t0.elapsed();
        for ui in u.iter_mut() {
            *ui = ui.clamp(-200.0, 200.0);
        }
        ctl.set_applied_input(&u);
        let dist = amp * (2.0 * std::f64::consts::PI * 16.0 * (k % 10_000) as f64 * 5e-4).sin();
        for (r, xr) in xn.iter_mut().enumerate() {
            *xr = (0..n).map(|j| sys.a()[(r, j)] * x[j]).sum::<f64>()
                + (0..m).map(|j| sys.b()[(r, j)] * u[j]).sum::<f64>()
                + d.plant.h[(r, 0)] * dist;
        }
        std::mem::swap(&mut x, &mut xn);
    }
    total
}

fn bench_steps(c: &mut Criterion) {
    for im in ["osc103.86", "full"] {
        let d = design(im);
        let na = d.aug.nstates();
        let mut opts = RuntimeOptions::from_design(&d);
        opts.constrained = false;
        let mut ctl = RepetitiveMpc::new(&d, opts).unwrap();
        c.bench_function(&format!("step_unconstrained_{na}_states"), |b| {
            b.iter_custom(|iters| closed_loop_steps(&mut ctl, &d, 1.0, iters))
        });
        // the same with the paper's saturation handling (no rollout fallback estimator)
        let mut paper = RuntimeOptions::from_design(&d);
        paper.constrained = false;
        paper.saturation = SaturationHandling::Paper;
        let mut ctl = RepetitiveMpc::new(&d, paper).unwrap();
        c.bench_function(&format!("step_unconstrained_{na}_states_paper"), |b| {
            b.iter_custom(|iters| closed_loop_steps(&mut ctl, &d, 1.0, iters))
        });
        // amplitude chosen so the first-move constraints are active at most samples
        let mut ctl = RepetitiveMpc::new(&d, RuntimeOptions::from_design(&d)).unwrap();
        let amp = if na == 8 { 40.0 } else { 4.0 };
        c.bench_function(&format!("step_constrained_{na}_states"), |b| {
            b.iter_custom(|iters| closed_loop_steps(&mut ctl, &d, amp, iters))
        });
        let stats = ctl.qp_stats();
        eprintln!("{na} states, constrained run: {} QP calls", stats.calls);
    }
}

/// Dense to CSC (upper triangle only when `upper`).
fn csc(m: &Mat<f64>, upper: bool) -> CscMatrix<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for j in 0..c {
        for i in 0..r {
            if (!upper || i <= j) && m[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(r, c, colptr, rowval, nzval)
}

/// The full-horizon MPC of the same design: decision variables `u_f^beta(k..k+N-1)` (N m),
/// same scaled dynamics and weights (eq. 11, 18), first-move constraints on the actual input.
/// Returns (E, Psi, M) with cost `1/2 U'EU + U'Psi X` and `M U <= b`.
fn full_horizon_qp(d: &RepetitiveDesign) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let (na, m) = (d.aug.nstates(), d.aug.ninputs());
    let s = &d.mpc.settings;
    let n = s.horizon;
    let nv = n * m;
    let ab = &d.aug.a * faer::Scale(1.0 / s.beta);
    let bb = &d.aug.b * faer::Scale(1.0 / s.beta);
    let mut e = Mat::<f64>::zeros(nv, nv);
    let mut psi = Mat::<f64>::zeros(nv, na);
    let mut phi = Mat::<f64>::zeros(na, nv);
    let mut apow = Mat::<f64>::identity(na, na);
    for j in 0..n {
        let mut sel = Mat::<f64>::zeros(m, nv);
        for i in 0..m {
            sel[(i, j * m + i)] = 1.0;
        }
        phi = &ab * &phi + &bb * &sel;
        apow = &ab * &apow;
        let qphi = &d.mpc.q * &phi;
        e += phi.transpose() * &qphi + sel.transpose() * &d.mpc.r * &sel;
        psi += qphi.transpose() * &apow;
    }
    let mut mm = Mat::<f64>::zeros(2 * m, nv);
    for i in 0..m {
        mm[(i, i)] = 1.0;
        mm[(m + i, i)] = -1.0;
    }
    (e, psi, mm)
}

fn bench_full_horizon(c: &mut Criterion) {
    for im in ["osc103.86", "full"] {
        let d = design(im);
        let na = d.aug.nstates();
        let (e, psi, mm) = full_horizon_qp(&d);
        // the reference's instance: X0 along ones, 400 V unconstrained first move, u(k-i) = +-150
        let ones = Mat::<f64>::from_fn(na, 1, |_, _| 1.0 / (na as f64).sqrt());
        let u0 = &d.mpc.k * &ones;
        let scale = 400.0
            / (0..u0.nrows())
                .map(|i| u0[(i, 0)].abs())
                .fold(0.0, f64::max);
        let x0 = &ones * faer::Scale(scale);
        let q: Vec<f64> = (0..e.nrows()).map(|i| (&psi * &x0)[(i, 0)]).collect();
        let nw = d.aug.gamma.order();
        let upast: Vec<f64> = (0..nw).flat_map(|_| [150.0, -150.0]).collect();
        let mut b = vec![0.0; mm.nrows()];
        d.constraints.fill_bounds(&upast, &[0.0, 0.0], &mut b);
        let (p, a) = (csc(&e, true), csc(&mm, false));
        c.bench_function(&format!("full_horizon_clarabel_{na}_states"), |bch| {
            bch.iter(|| {
                let settings = DefaultSettings {
                    verbose: false,
                    ..DefaultSettings::default()
                };
                let cones = [NonnegativeConeT(b.len())];
                let mut solver =
                    DefaultSolver::new(&p, black_box(&q), &a, &b, &cones, settings).unwrap();
                solver.solve();
                black_box(solver.solution.x[0])
            })
        });
    }
}

/// `y = M x` at the sizes of one step: the observer update (n_aug x n_aug, n_aug x p), the
/// Laguerre gain (m x n_aug after the projection, n_eta x n_aug), in nalgebra, faer and a loop.
fn bench_kernels(c: &mut Criterion) {
    for (rows, cols) in [(8, 8), (18, 18), (10, 18), (2, 18)] {
        let f = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.5;
        let na = nalgebra::DMatrix::<f64>::from_fn(rows, cols, f);
        let xa = nalgebra::DVector::<f64>::from_fn(cols, |j, _| f(j, 1));
        let mut ya = nalgebra::DVector::<f64>::zeros(rows);
        c.bench_function(&format!("kernel_nalgebra_gemv_{rows}x{cols}"), |b| {
            b.iter(|| {
                ya.gemv(1.0, black_box(&na), black_box(&xa), 0.0);
                black_box(ya[0])
            })
        });
        let fa = Mat::<f64>::from_fn(rows, cols, f);
        let xf = Mat::<f64>::from_fn(cols, 1, |j, _| f(j, 1));
        let mut yf = Mat::<f64>::zeros(rows, 1);
        c.bench_function(&format!("kernel_faer_gemv_{rows}x{cols}"), |b| {
            b.iter(|| {
                faer::linalg::matmul::matmul(
                    yf.as_mut(),
                    faer::Accum::Replace,
                    black_box(&fa).as_ref(),
                    black_box(&xf).as_ref(),
                    1.0,
                    faer::Par::Seq,
                );
                black_box(yf[(0, 0)])
            })
        });
        let xs: Vec<f64> = (0..cols).map(|j| f(j, 1)).collect();
        let mut ys = vec![0.0; rows];
        c.bench_function(&format!("kernel_loop_gemv_{rows}x{cols}"), |b| {
            b.iter(|| {
                let (m, x) = (black_box(&na), black_box(&xs));
                for (i, y) in ys.iter_mut().enumerate() {
                    *y = (0..cols).map(|j| m[(i, j)] * x[j]).sum();
                }
                black_box(ys[0])
            })
        });
    }
}

/// The measurement check alone (`control::measurement`), as every controller runs it per step
/// on one output: screen, innovation test, conclude; its share of a step above.
fn bench_measurement_check(c: &mut Criterion) {
    use avc_control::measurement::{MeasurementCheck, MeasurementGuard};
    let mut guard = MeasurementGuard::new(&MeasurementCheck::default(), 5e-4, 1, Some(&[1.0]))
        .expect("default settings");
    let mut k = 0u32;
    c.bench_function("measurement_check_1_output", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let y = [black_box(f64::from(k % 97) * 1e-3)];
            let ok = guard.screen(&y) && guard.innovation_ok(black_box(&[0.1]));
            black_box(guard.conclude(ok))
        })
    });
}

criterion_group!(
    benches,
    bench_steps,
    bench_measurement_check,
    bench_full_horizon,
    bench_kernels
);
criterion_main!(benches);
