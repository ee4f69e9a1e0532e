//! The real-time figure of a design: the wall time of the repetitive MPC's online step in a
//! closed loop with the design's own plant (`avc design` prints it). Performance is measured in
//! the criterion benchmarks (`benches/mpc_step.rs`); this is the quick figure a user sees.

use crate::controller::Controller;
use crate::design::RepetitiveDesign;
use crate::mpc::controller::{ControllerBuildError, RepetitiveMpc, RuntimeOptions};
use std::time::Instant;

/// Wall time of one controller step over a run, seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTiming {
    pub steps: usize,
    pub median_s: f64,
    pub p99_s: f64,
    pub worst_s: f64,
}

/// Time `steps` steps of the design's repetitive MPC (its constraints and DRC) in a closed loop
/// with the design's plant `x+ = A x + B u + H d`, `y = C x`, driven by a unit 16 Hz disturbance
/// `d` through `H`.
pub fn time_mpc_steps(
    d: &RepetitiveDesign,
    steps: usize,
) -> Result<StepTiming, ControllerBuildError> {
    let mut ctl = RepetitiveMpc::new(d, RuntimeOptions::from_design(d))?;
    let sys = &d.plant.sys;
    let (n, m) = (sys.nstates(), sys.ninputs());
    let mut x = vec![0.0; n];
    let mut xn = vec![0.0; n];
    let mut y = vec![0.0; sys.noutputs()];
    let mut u = vec![0.0; m];
    let mut times = Vec::with_capacity(steps);
    for k in 0..steps {
        for (r, yr) in y.iter_mut().enumerate() {
            *yr = (0..n).map(|j| sys.c()[(r, j)] * x[j]).sum();
        }
        let t0 = Instant::now();
        ctl.step(&y, &mut u);
        times.push(t0.elapsed().as_secs_f64());
        let dist = (2.0 * std::f64::consts::PI * 16.0 * k as f64 * d.config.ts).sin();
        for (r, xr) in xn.iter_mut().enumerate() {
            *xr = (0..n).map(|j| sys.a()[(r, j)] * x[j]).sum::<f64>()
                + (0..m).map(|j| sys.b()[(r, j)] * u[j]).sum::<f64>()
                + (0..d.plant.h.ncols())
                    .map(|j| d.plant.h[(r, j)] * dist)
                    .sum::<f64>();
        }
        std::mem::swap(&mut x, &mut xn);
    }
    times.sort_by(f64::total_cmp);
    let at = |q: f64| {
        times
            .get((q * steps as f64) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    Ok(StepTiming {
        steps,
        median_s: at(0.5),
        p99_s: at(0.99),
        worst_s: times.last().copied().unwrap_or(0.0),
    })
}
