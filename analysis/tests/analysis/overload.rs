//! The overload scan of issue 7 (REFERENCE §7 "saturation scan", §10.4): a pulse disturbance
//! through the shaker column of the Appendix A plant (ZOH, 500 us), amplitude = factor x the
//! amplitude at which the unconstrained MPC's peak |u| reaches 200 V, with the paper's saturation
//! handling and with the rollout fallback (`control::mpc::rollout`).
//!
//! Measured per factor: RMS of y over the 5 s run relative to the open loop, RMS of y over the
//! last 2 s (the pulse is off from 2.5 s) and its dominant frequency. The overload cases are
//! chaotic and solver-dependent (REFERENCE §10.4), so only the qualitative properties are
//! asserted: the paper's formulation keeps oscillating after the overload at some factor; the
//! rollout handling never does worse than the open loop after the overload, and over the whole
//! run (the pulse included) no more than 15 % worse (measured 0.98-1.10: against this step the
//! damping fallback barely acts on the slow real mode); both coincide in the linear range. Run
//! with `--nocapture` for the table.

use crate::common::{appendix_a_loop, rms, TS};
use avc_analysis::sim::{ClosedLoop, OpenLoop};
use avc_control::design::RepetitiveDesign;
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions, SaturationHandling};
const STEPS: usize = 10_000;
/// The pulse is on for the first 2.5 s; "after the overload" = the last 2 s.
const PULSE_OFF: usize = 5_000;
const LAST_2S: usize = 6_000;
const FACTORS: [f64; 6] = [1.05, 1.1, 1.2, 1.5, 2.0, 3.0];

/// Frequency (Hz) of the largest DFT line of `x` up to 400 Hz (resolution 1 / duration).
fn dominant_hz(x: &[f64]) -> f64 {
    let n = x.len();
    let lines = ((400.0 * n as f64 * TS) as usize).min(n / 2);
    let (mut best, mut at) = (0.0, 0);
    for k in 1..=lines {
        let w = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (t, v) in x.iter().enumerate() {
            re += v * (w * t as f64).cos();
            im += v * (w * t as f64).sin();
        }
        if re * re + im * im > best {
            best = re * re + im * im;
            at = k;
        }
    }
    at as f64 / (n as f64 * TS)
}

struct Row {
    ratio: f64,
    after: f64,
    after_open: f64,
    hz: f64,
}

struct Bench {
    sim: ClosedLoop,
    design: RepetitiveDesign,
}

impl Bench {
    fn new() -> Self {
        let (sim, design) = appendix_a_loop();
        Bench { sim, design }
    }

    fn controller(&self, handling: SaturationHandling, constrained: bool) -> RepetitiveMpc {
        let mut opts = RuntimeOptions::from_design(&self.design);
        opts.saturation = handling;
        opts.constrained = constrained;
        RepetitiveMpc::new(&self.design, opts).unwrap()
    }

    fn pulse(a: f64) -> Vec<f64> {
        (0..STEPS)
            .map(|k| if k < PULSE_OFF { a } else { 0.0 })
            .collect()
    }

    /// Pulse amplitude at which the unconstrained MPC's peak |u| is 200 V.
    fn full_voltage_amplitude(&self) -> f64 {
        let mut c = self.controller(SaturationHandling::Paper, false);
        let run = self.sim.run(&mut c, &[&Self::pulse(1.0)]).unwrap();
        let peak = ["piezo1", "piezo2"]
            .iter()
            .flat_map(|ch| run.channel(ch).unwrap().iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        200.0 / peak
    }

    fn row(&self, amplitude: f64, handling: SaturationHandling) -> Row {
        let w = Self::pulse(amplitude);
        let open = self.sim.run(&mut OpenLoop::new(2, 1, TS), &[&w]).unwrap();
        let y0 = open.channel("ldv").unwrap();
        let mut c = self.controller(handling, true);
        let run = self.sim.run(&mut c, &[&w]).unwrap();
        let y = run.channel("ldv").unwrap();
        Row {
            ratio: rms(y) / rms(y0),
            after: rms(&y[LAST_2S..]),
            after_open: rms(&y0[LAST_2S..]),
            hz: dominant_hz(&y[LAST_2S..]),
        }
    }
}

#[test]
fn rollout_removes_the_overload_limit_cycle_and_keeps_the_linear_range() {
    let bench = Bench::new();
    let a200 = bench.full_voltage_amplitude();
    println!("full-voltage pulse amplitude: {a200:.6}");
    println!("| factor | paper: RMS ratio | after / open loop | Hz | rollout: RMS ratio | after / open loop | Hz |");
    let mut paper_cycles = false;
    for f in FACTORS {
        let p = bench.row(f * a200, SaturationHandling::Paper);
        let r = bench.row(f * a200, SaturationHandling::Rollout);
        println!(
            "| {f} | {:.4} | {:.4e} / {:.4e} | {:.1} | {:.4} | {:.4e} / {:.4e} | {:.1} |",
            p.ratio, p.after, p.after_open, p.hz, r.ratio, r.after, r.after_open, r.hz
        );
        paper_cycles |= p.after > p.after_open;
        assert!(
            r.ratio <= 1.15,
            "rollout at {f}x: RMS {} x open loop",
            r.ratio
        );
        assert!(
            r.after <= r.after_open,
            "rollout at {f}x: RMS after the overload {} > open loop {}",
            r.after,
            r.after_open
        );
    }
    assert!(
        paper_cycles,
        "the paper's formulation no longer shows the limit cycle"
    );
    // linear range: the pulse at half the full-voltage amplitude never saturates
    let p = bench.row(0.5 * a200, SaturationHandling::Paper);
    let r = bench.row(0.5 * a200, SaturationHandling::Rollout);
    println!(
        "0.5x: paper RMS ratio {:.6}, rollout {:.6}",
        p.ratio, r.ratio
    );
    assert!((r.ratio / p.ratio - 1.0).abs() < 0.01);
}
