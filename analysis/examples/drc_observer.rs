//! An alternative DRC tried for issue 7 (`control/INTERPRETATION.md` item 22): the disturbance
//! as an augmented observer state instead of the paper's RLS regression.
//!
//! A steady Kalman filter on `[x; d]` with `d(k+1) = d(k) + w` (random walk, `var w = sigma^2`;
//! the plant part tuned like the design's observer: `Qf = qf_b B_a B_a' + qf_i I`, `Rf = rf`)
//! gives `d_hat(k|k)`; the paper's feed-forward `u_ff = -(B'B)^-1 B'H d_hat` is added to the
//! rollout MPC's command (the sum clipped at the limit; the MPC is told its own share as
//! applied). Rig pulse, chirp and random tests, output RMS over the open loop's, against the
//! MPC alone:
//!
//! ```text
//! cargo run --release -p avc-analysis --example drc_observer -- 1e-3 1e-2 1e-1 1
//! ```
use avc_analysis::experiments::{
    BaselineSettings, ControllerKind as K, ExperimentContext, Scenario,
};
use avc_analysis::paper::stages;
use avc_control::controller::{Controller, Telemetry};
use avc_control::kalman::{steady_state, GainSchedule, Observer};
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions};
use avc_control::rls::FeedForward;
use faer::Mat;

/// Root mean square.
fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// The rollout MPC plus the observer-based feed-forward.
struct Dob {
    mpc: RepetitiveMpc,
    obs: Observer,
    ff: FeedForward,
    n: usize,
    u_mpc: Vec<f64>,
    u_ff: Vec<f64>,
    total: Vec<f64>,
    umax: f64,
    scale: f64,
    started: bool,
    dhat: f64,
}

impl Controller for Dob {
    fn noutputs(&self) -> usize {
        1
    }
    fn ninputs(&self) -> usize {
        2
    }
    fn ts(&self) -> f64 {
        self.mpc.ts()
    }
    fn reset(&mut self) {
        self.mpc.reset();
        self.obs.reset();
        self.started = false;
        self.dhat = 0.0;
    }
    fn telemetry(&self) -> Telemetry {
        Telemetry {
            output_error: None,
            disturbance_estimate: Some(self.dhat),
        }
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        if self.started {
            self.obs.propagate(&self.total);
        }
        self.started = true;
        self.obs.measure(y);
        let dh = [self.obs.filtered()[self.n]];
        self.dhat = dh[0];
        self.ff.apply(&dh, &mut self.u_ff);
        self.mpc.step(y, &mut self.u_mpc);
        let mut own = [0.0; 2];
        for i in 0..2 {
            self.total[i] = (self.u_mpc[i] + self.u_ff[i]).clamp(-self.umax, self.umax);
            own[i] = self.total[i] - self.u_ff[i];
            u[i] = self.total[i] * self.scale;
        }
        self.mpc.set_applied_input(&own);
    }
}

fn main() {
    let measured = stages::measure().unwrap();
    let plant = stages::identify(measured.plant.estimate.frf(), stages::PLANT).unwrap();
    let dist = stages::identify(measured.disturbance.estimate.frf(), stages::DISTURBANCE).unwrap();
    let designed = stages::design(&measured.config, &plant.model, &dist.model).unwrap();
    let d = &designed.design;
    let ctx = ExperimentContext::new(&measured.config, d, &BaselineSettings::default()).unwrap();
    let sim = ctx.closed_loop().unwrap();
    let (a, b, c, h) = (
        d.plant.sys.a(),
        d.plant.sys.b(),
        d.plant.sys.c(),
        &d.plant.h,
    );
    let n = a.nrows();
    let na = n + 1;
    let aa = Mat::from_fn(na, na, |i, j| {
        if i < n && j < n {
            a[(i, j)]
        } else if i < n {
            h[(i, 0)]
        } else if i == j {
            1.0
        } else {
            0.0
        }
    });
    let ba = Mat::from_fn(na, 2, |i, j| if i < n { b[(i, j)] } else { 0.0 });
    let ca = Mat::from_fn(1, na, |_, j| if j < n { c[(0, j)] } else { 0.0 });
    let o = &d.config.observer;
    let sigmas: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("sigma values (numbers)"))
        .collect();
    for s in [Scenario::Pulse, Scenario::Chirp, Scenario::Random] {
        let w = ctx.disturbance(s, None).unwrap();
        let y_rms =
            |c: &mut dyn Controller| rms(sim.run(c, &[&w]).unwrap().channel("ldv").unwrap());
        let open = y_rms(ctx.controller(K::Open).unwrap().as_mut());
        let mpc = y_rms(ctx.controller(K::Mpc).unwrap().as_mut()) / open;
        for &sig in &sigmas {
            let bb = &ba * ba.transpose() * faer::Scale(o.qf_b);
            let qf = Mat::from_fn(na, na, |i, j| {
                bb[(i, j)]
                    + match (i == j, i < n) {
                        (true, true) => o.qf_i,
                        (true, false) => sig * sig,
                        _ => 0.0,
                    }
            });
            let rf = Mat::from_fn(1, 1, |_, _| o.rf);
            let kf = steady_state(&aa, &ca, &qf, &rf).unwrap();
            let mut dob = Dob {
                mpc: RepetitiveMpc::new(d, RuntimeOptions::from_design(d)).unwrap(),
                obs: Observer::new(&aa, &ba, &ca, &GainSchedule::steady(&kf)).unwrap(),
                ff: FeedForward::new(b, h).unwrap(),
                n,
                u_mpc: vec![0.0; 2],
                u_ff: vec![0.0; 2],
                total: vec![0.0; 2],
                umax: d.constraints.umax[0],
                scale: ctx.command_scale(),
                started: false,
                dhat: 0.0,
            };
            let with = y_rms(&mut dob) / open;
            println!(
                "{} sigma {sig:.1e}: MPC {mpc:.4}, MPC + observer DRC {with:.4} (x open loop)",
                s.name()
            );
        }
    }
}
