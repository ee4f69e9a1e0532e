//! Criterion benchmarks of the numerical core: DARE (gamma-LQR of the paper's 8- and 18-state
//! augmented designs), Hildreth on the reference's MPC instance (first-move constraints, one
//! active) and on a random 10-variable / 40-constraint QP, the RLS update, one LQG and one PID
//! step.

#[path = "../tests/control/common/mod.rs"]
mod common;

use avc_control::controller::Controller;
use avc_control::lqg::{EstimateForm, Lqg, LqgSettings};
use avc_control::pid::{Pid, PidSettings};
use avc_control::qp::{Hildreth, HildrethSettings};
use avc_control::riccati::dare;
use avc_control::rls::{Rls, RlsSettings};
use avc_ident::lti::{Domain, StateSpace};
use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;
use std::hint::black_box;

fn bench_dare(c: &mut Criterion) {
    let reference = reference();
    for name in ["osc103.86", "full"] {
        let aug = paper_augmented(&reference, name);
        let a = &aug.a * faer::Scale(1.0 / 0.95);
        let b = &aug.b * faer::Scale(1.0 / 0.95);
        let q = aug.c.transpose() * &aug.c * faer::Scale(10.0);
        let r = Mat::<f64>::identity(2, 2) * faer::Scale(3e-3);
        c.bench_function(&format!("dare gamma-LQR {} states", a.nrows()), |bench| {
            bench.iter(|| dare(black_box(&a), &b, &q, &r).unwrap())
        });
    }
}

fn bench_hildreth(c: &mut Criterion) {
    let reference = reference();
    for name in ["mpc_osc103.86_scaled_Nc1", "random_seed12345"] {
        let h = &reference["hildreth"][name];
        let (e, f, m, b) = (
            mat_of(&h["E"]),
            vec_of(&h["F"]),
            mat_of(&h["M"]),
            vec_of(&h["b"]),
        );
        for warm_start in [false, true] {
            let settings = HildrethSettings {
                warm_start,
                ..HildrethSettings::default()
            };
            let mut qp = Hildreth::new(&e, &m, settings).unwrap();
            let label = format!(
                "hildreth {name} ({}x{}, {})",
                m.nrows(),
                m.ncols(),
                if warm_start { "warm" } else { "cold" }
            );
            c.bench_function(&label, |bench| {
                bench.iter(|| qp.solve(black_box(&f), &b).unwrap().sweeps)
            });
        }
    }
}

fn bench_online(c: &mut Criterion) {
    let reference = reference();
    let model = &reference["model"];
    let (ad, bd, cd, hd) = (
        mat_of(&model["Ad"]),
        mat_of(&model["Bd"]),
        mat_of(&model["Cd"]),
        mat_of(&model["Hd"]),
    );
    let mut rls = Rls::new(&hd, &Mat::identity(6, 6), RlsSettings::default()).unwrap();
    let z = [1e-4, -2e-4, 3e-4, 1e-4, 0.0, -1e-4];
    c.bench_function("rls update (6 regressors, 1 disturbance)", |bench| {
        bench.iter(|| rls.update(black_box(&z))[0])
    });

    let ts = model["Ts"].as_f64().unwrap();
    let plant =
        StateSpace::with_default_names(Domain::Discrete { ts }, ad, bd, cd, Mat::zeros(1, 2))
            .unwrap();
    let settings = LqgSettings {
        output_weight: Mat::from_fn(1, 1, |_, _| 10.0),
        input_weight: Mat::<f64>::identity(2, 2) * faer::Scale(3e-3),
        process_noise: Mat::from_fn(1, 1, |_, _| 1.0),
        measurement_noise: Mat::from_fn(1, 1, |_, _| 1e-6),
        u_max: vec![200.0; 2],
        form: EstimateForm::Current,
        measurement: Default::default(),
    };
    let mut lqg = Lqg::new(&plant, &hd, &settings).unwrap();
    let mut u = [0.0; 2];
    c.bench_function("lqg step (6 states)", |bench| {
        bench.iter(|| lqg.step(black_box(&[1e-3]), &mut u))
    });
    let mut pid = Pid::new(PidSettings::reference_default()).unwrap();
    c.bench_function("pid step (2 channels)", |bench| {
        bench.iter(|| pid.step(black_box(&[1e-3]), &mut u))
    });
}

criterion_group!(benches, bench_dare, bench_hildreth, bench_online);
criterion_main!(benches);
