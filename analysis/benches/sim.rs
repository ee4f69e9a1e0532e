//! The simulator's own overhead: one simulated second (2000 steps at 2 kHz) of an 8-state
//! plant (4 modes, 2 actuators, 1 disturbance, 1 output) under a static output feedback, with
//! sensor and input noise and the amplifier limit active.

use avc_analysis::signals::{Chirp, SampleGrid, Sweep};
use avc_analysis::sim::{ClosedLoop, Setup};
use avc_control::controller::Controller;
use avc_ident::discretize::{c2d, Method};
use avc_ident::lti::{Domain, StateSpace};
use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;
use std::f64::consts::PI;
use std::hint::black_box;

const TS: f64 = 5e-4;

/// Modal plant: per mode `q'' + 2 zeta w q' + w^2 q = b . u`, output the sum of velocities.
fn plant() -> StateSpace {
    let modes = [(30.0, 0.01), (180.0, 0.008), (490.0, 0.01), (900.0, 0.02)];
    let n = 2 * modes.len();
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 3);
    let mut c = Mat::<f64>::zeros(1, n);
    for (i, &(f, zeta)) in modes.iter().enumerate() {
        let w = 2.0 * PI * f;
        a[(2 * i, 2 * i + 1)] = 1.0;
        a[(2 * i + 1, 2 * i)] = -w * w;
        a[(2 * i + 1, 2 * i + 1)] = -2.0 * zeta * w;
        for j in 0..3 {
            b[(2 * i + 1, j)] = 1.0 + 0.3 * (i + j) as f64;
        }
        c[(0, 2 * i + 1)] = 1e-3;
    }
    let d = Mat::<f64>::zeros(1, 3);
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    let sys = StateSpace::new(
        Domain::Continuous,
        a,
        b,
        c,
        d,
        names(&["u1", "u2", "w"]),
        names(&["y"]),
    )
    .unwrap();
    c2d(&sys, TS, Method::Zoh).unwrap()
}

struct VelocityFeedback;

impl Controller for VelocityFeedback {
    fn noutputs(&self) -> usize {
        1
    }
    fn ninputs(&self) -> usize {
        2
    }
    fn ts(&self) -> f64 {
        TS
    }
    fn reset(&mut self) {}
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        u[0] = -400.0 * y[0];
        u[1] = -250.0 * y[0];
    }
}

fn bench(c: &mut Criterion) {
    let sim = ClosedLoop::new(
        &plant(),
        Setup {
            actuators: vec!["u1".into(), "u2".into()],
            disturbances: vec!["w".into()],
            measured: vec!["y".into()],
            u_max: 200.0,
            sensor_noise_rms: 1e-5,
            input_noise_rms: 0.1,
            seed: 1,
            output_delay: 0,
            input_delay: 0,
            output_range: f64::INFINITY,
            slew_per_step: f64::INFINITY,
        },
    )
    .unwrap();
    let grid = SampleGrid::new(1.0 / TS, 1.0).unwrap();
    let w = Chirp {
        f0: 1.0,
        f1: 250.0,
        amplitude: 50.0,
        sweep: Sweep::Linear,
    }
    .sample(&grid)
    .unwrap();
    let mut ctrl = VelocityFeedback;
    c.bench_function("closed loop, 8 states, 1 s at 2 kHz", |b| {
        b.iter(|| sim.run(&mut ctrl, black_box(&[&w])).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
