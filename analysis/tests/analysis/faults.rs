//! Faults in the loop (issue 17): every controller of the experiments through a laser dropout,
//! a frozen sensor and an open actuator line, and the evaluation of the faulted runs.
//!
//! Baselines fixed at the paper run's tuning (`reports/paper/summary.json`, `baselines`: PID
//! gains per actuator in design units, LQG output weight), so the test does not tune them.

use crate::experiments::context_with;
use avc_analysis::evaluate::{evaluate_runs, AnalyzeSettings};
use avc_analysis::experiments::tuning::{PID_DERIVATIVE_FILTER_S, PID_ROLLOFF_HZ};
use avc_analysis::experiments::{
    run_scenario_for, run_scenario_with_faults, BaselineSettings, ControllerKind,
    ExperimentContext, Scenario,
};
use avc_analysis::runs::{command_channel, RunSet};
use avc_analysis::sim::Fault;
use avc_control::measurement::MeasurementCheck;
use avc_control::pid::{AntiWindup, PidChannel, PidSettings};

/// The paper run's PID and LQG (summary.json `baselines`).
pub fn paper_baselines() -> BaselineSettings {
    let channel = |kp, ki| PidChannel {
        output: 0,
        kp,
        ki,
        kd: 0.0,
        derivative_filter: PID_DERIVATIVE_FILTER_S,
        rolloff_hz: Some(PID_ROLLOFF_HZ),
        u_max: 2.0,
    };
    BaselineSettings {
        pid: Some(PidSettings {
            ts: 5e-4,
            noutputs: 1,
            channels: vec![channel(32.57829, 6214.716), channel(61.13457, 3615.096)],
            anti_windup: AntiWindup::Clamping,
            measurement: MeasurementCheck::default(),
        }),
        lqg_output_weight: Some(213534.4),
    }
}

fn context() -> ExperimentContext {
    context_with(&paper_baselines())
}

const KINDS: [ControllerKind; 5] = [
    ControllerKind::Mpc,
    ControllerKind::MpcDrc,
    ControllerKind::Pid,
    ControllerKind::Lqg,
    ControllerKind::MpcPaper,
];

/// Every command of `kind`'s run in `set` is finite and within `+-u_max`.
fn assert_commands_within(set: &RunSet, kind: ControllerKind, u_max: f64) {
    let run = set.run(kind.name()).unwrap();
    for act in &set.manifest.actuators {
        let cmd = run.channel(&command_channel(act)).unwrap();
        assert!(
            cmd.iter()
                .all(|v| v.is_finite() && v.abs() <= u_max * (1.0 + 1e-9)),
            "{kind}: {act} command leaves +-{u_max} V or is not finite"
        );
    }
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Issue 17's acceptance on 20 s of the random test: a 50 ms laser dropout at 1 s, a 0.2 s
/// frozen sensor at 2 s and piezo1's line open for 5 s from 3 s. Every controller's commands
/// stay finite and within +-200 V, and its output RMS over the last 10 s is within 10 % of the
/// same run without faults (measured: MPC 0.970, MPC+DRC 0.970, PID 1.000, LQG 1.000,
/// MPC-paper 1.008). The PID's fault-free run settles since its tuning bounds its loop on the
/// truth (radius 0.9892 without the integrators, at most +6 dB anywhere; before the roll-off:
/// radius 0.99998 and +56.7 dB at 419 Hz, the ratio 0.778).
#[test]
fn every_controller_survives_dropout_frozen_sensor_and_open_actuator() {
    let ctx = context();
    let faults: Vec<Fault> = ["ldv-dropout@1+0.05", "ldv-stuck@2+0.2", "piezo1-open@3+5"]
        .iter()
        .map(|f| f.parse().unwrap())
        .collect();
    let duration = Some(20.0);
    let nominal =
        run_scenario_for(&ctx, Scenario::Random, duration, &KINDS, &mut |_, _| ()).unwrap();
    let faulted = run_scenario_with_faults(
        &ctx,
        Scenario::Random,
        duration,
        &KINDS,
        &faults,
        &mut |_, _| (),
    )
    .unwrap();
    assert_eq!(
        faulted.manifest.faults,
        ["ldv-dropout@1+0.05", "ldv-stuck@2+0.2", "piezo1-open@3+5"]
    );
    let fs = ctx.fs_hz();
    let last = (10.0 * fs) as usize;
    let u_max = ctx.setup().u_max;
    let mut report = Vec::new();
    for kind in KINDS {
        let (a, b) = (
            nominal.run(kind.name()).unwrap(),
            faulted.run(kind.name()).unwrap(),
        );
        let y = faulted.manifest.output.as_str();
        // the dropout is in the recorded output, as the controller saw it
        assert!(b.channel(y).unwrap()[(1.02 * fs) as usize].is_nan());
        assert_commands_within(&faulted, kind, u_max);
        let ya = a.channel(y).unwrap();
        let yb = b.channel(y).unwrap();
        let ratio = rms(&yb[yb.len() - last..]) / rms(&ya[ya.len() - last..]);
        report.push(format!("{kind} {ratio:.4}"));
        assert!(
            (0.9..=1.1).contains(&ratio),
            "{kind}: last-10-s RMS ratio {ratio}"
        );
    }
    eprintln!(
        "faulted / nominal output RMS, last 10 s: {}",
        report.join(", ")
    );
}

/// The evaluation of a faulted run set: the manifest's intervals reported, the time-domain
/// numbers outside them, the Welch segments with the dropout dropped.
#[test]
fn the_faulted_runs_are_evaluated() {
    let ctx = context();
    let faults: Vec<Fault> = ["ldv-dropout@2+0.05", "piezo2-open@6+1"]
        .iter()
        .map(|f| f.parse().unwrap())
        .collect();
    let kinds = [ControllerKind::Open, ControllerKind::Mpc];
    let set = run_scenario_with_faults(
        &ctx,
        Scenario::Random,
        Some(16.0),
        &kinds,
        &faults,
        &mut |_, _| (),
    )
    .unwrap();
    let r = evaluate_runs(&set, &AnalyzeSettings::default()).unwrap();
    assert_eq!(r.faults.len(), 2);
    assert_eq!((r.faults[0].start_s, r.faults[1].end_s), (2.0, 7.0));
    for run in &r.runs {
        assert!(run.output_rms.is_finite(), "{}", run.controller);
        // 1.05 s of fault intervals at 2 kHz
        assert_eq!(run.excluded_samples, 2100, "{}", run.controller);
        assert!(run.dropped_segments >= 1, "{}", run.controller);
    }
    let mpc = &r.runs[1];
    let v = mpc.versus_open.as_ref().unwrap();
    assert!(v.rms_ratio < 0.9, "{}", v.rms_ratio);
    assert!(mpc.observer_error.unwrap().std.is_finite());
}

/// Bad fault specifications against the rig: a channel it does not have, a clip on a sensor
/// without range are named errors.
#[test]
fn faults_name_the_rigs_channels() {
    let ctx = context();
    let plan = |s: &str| avc_analysis::experiments::fault_plan(&ctx, &[s.parse().unwrap()]);
    let e = plan("acc-dropout@1+1").unwrap_err().to_string();
    assert!(
        e.contains("no measured output `acc`") && e.contains("ldv"),
        "{e}"
    );
    let e = plan("piezo3-open@1+1").unwrap_err().to_string();
    assert!(
        e.contains("no actuator `piezo3`") && e.contains("piezo1, piezo2"),
        "{e}"
    );
    let e = plan("ldv-open@1+1").unwrap_err().to_string();
    assert!(e.contains("no actuator `ldv`"), "{e}");
    plan("ldv-clip@1+1").unwrap();
    plan("plant-shift:3@1+inf").unwrap();
}

/// The robustness scan on three cases of issue 17's grid (8 s random runs), its verdicts
/// pinned: with the modes 5 % lower or the damping doubled the MPCs and the LQG stay stable and
/// the MPCs keep more than 20 dB on mode 1; with the modes 5 % higher and half the damping the
/// MPC loop is unstable (radius 1.001) and only the LQG holds; the PID baseline (with its
/// roll-off) is marginal in all three (radius 1 to eight digits: its integrators' equilibrium
/// at z = 1, `experiments::tuning::PidLoop`), its runs bounded. The whole grid:
/// `avc robustness` (table in ARCHITECTURE.md).
#[test]
fn the_designs_survive_shifted_modes_and_scaled_damping() {
    use avc_analysis::robustness::{markdown_table, robustness_scan, RobustnessCase, Stability};
    let ctx = context();
    let cases = [(-5.0, 1.0), (5.0, 0.5), (0.0, 2.0)].map(|(f, d)| RobustnessCase {
        frequency_shift_pct: f,
        damping_scale: d,
    });
    let kinds = [
        ControllerKind::Mpc,
        ControllerKind::MpcDrc,
        ControllerKind::Pid,
        ControllerKind::Lqg,
    ];
    let rows = robustness_scan(&ctx, &cases, &kinds, 8.0).unwrap();
    eprintln!("{}", markdown_table(&rows, 3));
    // stable per case, in the order mpc, mpc-drc, pid, lqg
    let expected = [
        [true, true, false, true],
        [false, false, false, true],
        [true, true, false, true],
    ];
    assert_eq!(rows.len(), 12);
    for (r, want) in rows.iter().zip(expected.iter().flatten()) {
        assert_eq!(r.stable(), *want, "{} at {:?}: {r:?}", r.controller, r.case);
        if r.controller == "pid" {
            assert_eq!(r.stability(), Stability::Marginal, "{r:?}");
        }
        assert_eq!(r.spectral_radius.is_some(), r.controller != "mpc-drc");
        if r.controller.starts_with("mpc") && r.stable() {
            let mode1 = r.attenuation_db[0].unwrap();
            assert!(
                mode1 > 20.0,
                "{} at {:?}: mode 1 {mode1} dB",
                r.controller,
                r.case
            );
        }
    }
}

/// The other two faults: a clipped sensor (it reads its 0.2 m/s range) and the truth's modes
/// 3 % higher from 2 s on: every command finite and within the limit, the clip seen by the
/// controllers (the output recorded at the range), the shifted loop still attenuating with
/// the MPC.
#[test]
fn clipped_sensor_and_shifted_plant() {
    let ctx = context();
    let faults: Vec<Fault> = ["ldv-clip@1+0.1", "plant-shift:3@2+inf"]
        .iter()
        .map(|f| f.parse().unwrap())
        .collect();
    let mut kinds = vec![ControllerKind::Open];
    kinds.extend(KINDS);
    let set = run_scenario_with_faults(
        &ctx,
        Scenario::Random,
        Some(8.0),
        &kinds,
        &faults,
        &mut |_, _| (),
    )
    .unwrap();
    let fs = ctx.fs_hz();
    let u_max = ctx.setup().u_max;
    let range = ctx.setup().output_range;
    for kind in &kinds {
        let run = set.run(kind.name()).unwrap();
        let y = run.channel(&set.manifest.output).unwrap();
        assert_eq!(y[(1.05 * fs) as usize].abs(), range, "{kind}: clipped");
        assert_commands_within(&set, *kind, u_max);
    }
    let open = set.run("open").unwrap().channel("ldv").unwrap();
    let mpc = set.run("mpc").unwrap().channel("ldv").unwrap();
    let tail = (4.0 * fs) as usize;
    let ratio = rms(&mpc[mpc.len() - tail..]) / rms(&open[open.len() - tail..]);
    assert!(ratio < 0.7, "MPC on the shifted plant: {ratio}");
}
