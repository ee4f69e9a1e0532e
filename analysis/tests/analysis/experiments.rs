//! The experiments on the virtual rig: properties of the closed loops, on short signals.
//!
//! The design: the 6-state plant identified from `datasets/rig/plant_frf.csv` (`avc identify
//! --order 6 --fmax 250 --inputs piezo1,piezo2,shaker --d-zero`, copied to `tests/data/`; inputs
//! in DAQ volts), the paper's disturbance generator S, and the rig settings of
//! `datasets/rig/design.toml` (`umax = 2`: 200 V at the patches through the gain-100 amplifier;
//! `r_weight = 30`: the paper's 3e-3 per actuator volt squared, in DAQ volts; `rf = 2`: a slower
//! observer, with the paper's 2e-4 the loop destabilises the truth's unmodelled modes).

use avc_analysis::evaluate::{
    closed_loop_frfs, controller_frfs, evaluate_runs, AnalyzeSettings, AWAY_BANDS_HZ,
    COHERENCE_REQUIRED,
};
use avc_analysis::experiments::tuning::{PID_ROLLOFF_HZ, PID_STABILITY_MARGIN};
use avc_analysis::experiments::{
    run_scenario_for, BaselineSettings, ControllerKind, ExperimentContext, Scenario,
};
use avc_analysis::rig::config::RigConfig;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_ident::model_io::read_model;
use std::path::Path;

fn design() -> RepetitiveDesign {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let plant = read_model(&root.join("tests/data/rig_plant.json")).unwrap();
    let dist = read_model(&root.join("../datasets/appendix_a/disturbance.json")).unwrap();
    let config = DesignConfig::read(&root.join("../datasets/rig/design.toml")).unwrap();
    RepetitiveDesign::new(&plant, &dist, &config).unwrap()
}

fn context() -> ExperimentContext {
    context_with(&BaselineSettings::default())
}

/// The experiments on the rig with the design of the module documentation.
pub fn context_with(baselines: &BaselineSettings) -> ExperimentContext {
    ExperimentContext::new(&RigConfig::default(), &design(), baselines).unwrap()
}

#[test]
fn names_parse_and_print() {
    for s in Scenario::ALL {
        assert_eq!(s.name().parse::<Scenario>().unwrap(), s);
    }
    for c in ControllerKind::ALL {
        assert_eq!(c.name().parse::<ControllerKind>().unwrap(), c);
    }
    assert!("pulses".parse::<Scenario>().is_err());
    assert!("mpc+drc".parse::<ControllerKind>().is_err());
}

#[test]
fn units_and_limits_of_the_rig() {
    let ctx = context();
    // the identified plant has DAQ-volt inputs: commands are scaled by the amplifier gain
    assert_eq!(ctx.command_scale(), 100.0);
    assert_eq!(ctx.setup().u_max, 200.0);
    let m = ctx.modes_hz();
    assert!(m.len() == 5 && (m[0] - 16.07).abs() < 0.05 && (m[3] - 416.5).abs() < 0.5);
    // the paper's design constrains 200 "V" of DAQ input: 20 kV at the patch, refused
    let mut d = design();
    d.constraints.umax = vec![200.0];
    let e = ExperimentContext::new(&RigConfig::default(), &d, &BaselineSettings::default());
    assert!(matches!(
        e,
        Err(avc_analysis::experiments::ExperimentError::ConstraintAboveLimit { .. })
    ));
}

/// 16 s of the random scenario: the MPCs attenuate the first two modes (mode 3 by only
/// ~0.3 dB with this design: not asserted, reported) and stay within the limit; every run's
/// closed-loop FRF is coherent (> 0.9) on every line away from resonances and anti-resonances
/// in each band to 800 Hz (issue 7's acceptance; 9 averages of 4.1 s here, the paper's 20 of
/// 8 s in `avc paper`).
#[test]
fn mpc_attenuates_the_first_modes_on_random_noise() {
    let ctx = context();
    let kinds = [
        ControllerKind::Open,
        ControllerKind::Mpc,
        ControllerKind::MpcDrc,
    ];
    let set = run_scenario_for(&ctx, Scenario::Random, Some(16.0), &kinds, &mut |_, _| {}).unwrap();
    assert_eq!(set.manifest.u_max, 200.0);
    let r = evaluate_runs(&set, &AnalyzeSettings::default()).unwrap();
    for run in &r.runs[1..] {
        let v = run.versus_open.as_ref().unwrap();
        for (k, want) in [(0, 20.0), (1, 2.0)] {
            assert!(
                v.modes[k].attenuation_db().is_some_and(|a| a > want),
                "{} mode {}: {:?}",
                run.controller,
                k + 1,
                v.modes[k]
            );
        }
        assert!(run.actuators.iter().all(|a| a.saturation.violations == 0));
        assert!(run.actuators.iter().all(|a| a.saturation.max_abs <= 200.0));
    }
    for run in &r.runs {
        let bands: Vec<(f64, f64)> = run
            .coherence_away
            .iter()
            .map(|b| (b.start_hz, b.end_hz))
            .collect();
        let want: Vec<(f64, f64)> = AWAY_BANDS_HZ
            .iter()
            .map(|b| (b.lo_hz(), b.hi_hz()))
            .collect();
        assert_eq!(bands, want, "{}", run.controller);
        for b in &run.coherence_away {
            assert!(
                b.min > COHERENCE_REQUIRED && b.away_lines > b.lines / 2,
                "{}: {b:?}",
                run.controller
            );
        }
    }
    let config = avc_ident::spectral::WelchConfig {
        nperseg: r.nperseg,
        ..ctx.welch()
    };
    let frfs = closed_loop_frfs(&set, &config).unwrap();
    assert_eq!(frfs.len(), 3);
    let ctl = controller_frfs(&set, &config).unwrap();
    assert_eq!(ctl.len(), 2);
    assert_eq!(ctl[0].1.frf.inputs(), ["ldv"]);
    assert_eq!(ctl[0].1.frf.outputs(), ["piezo1", "piezo2"]);
}

/// The PID tuning improves on the open loop on its pulse test and keeps the truth loop stable
/// with its margin and without spillover; the LQG weight search matches (or approaches) the
/// MPC's saturation time. (That both tunings are deterministic is checked by
/// `tests/cli/paper_current.rs`: the committed report holds their gains, and a fresh run must
/// reproduce them; a second tuning here cost 37 s of every CI run.)
#[test]
fn baselines_are_tuned_within_their_limits() {
    let ctx = context();
    let pid = ctx.pid().unwrap().clone();
    let ratio = pid.cost_ratio.unwrap();
    assert!(ratio < 0.8, "pulse-test RMS ratio {ratio}");
    // inside the limits of the tuning on the truth (radius, spillover), with the roll-off
    let truth = pid.truth.unwrap();
    assert!(truth.admissible(), "{truth:?}");
    assert!(truth.radius <= 1.0 - PID_STABILITY_MARGIN && truth.worst_db <= 6.0);
    assert!(pid
        .settings
        .channels
        .iter()
        .all(|c| c.rolloff_hz == Some(PID_ROLLOFF_HZ)));
    let lqg = ctx.lqg().unwrap();
    let (target, got) = (lqg.target_saturation_s.unwrap(), lqg.saturation_s.unwrap());
    // With the rollout saturation handling the MPC hands over to its fallback within tens of
    // milliseconds (control/INTERPRETATION.md item 21), so its time at the limit is short.
    assert!(
        target > 0.0,
        "the MPC reaches the limit in the saturation scenario: {target} s"
    );
    assert!(got > 0.5 * target, "LQG {got} s vs MPC {target} s");
}

/// The saturation event drives the rig's tip past the LDV's 0.2 m/s: the bench measures it on
/// the decoder range that holds it (1.25 x the open loop's peak, on the 0.2 x 1-2-5 ladder), so
/// no controller runs blind through it and the open loop it is judged against is not clipped.
#[test]
fn the_saturation_event_stays_inside_the_sensor_range() {
    use avc_analysis::experiments::bench::{decoder_range, RANGE_MARGIN};
    assert_eq!(decoder_range(0.2, 0.1), 0.2);
    assert_eq!(decoder_range(0.2, 0.3), 0.4);
    assert_eq!(decoder_range(0.2, 2.88), 4.0);
    assert_eq!(decoder_range(0.2, f64::INFINITY), f64::INFINITY);
    let ctx = context();
    let range = ctx.setup().output_range;
    assert!(range > 0.2, "{range}");
    let w = ctx.disturbance(Scenario::Saturation, None).unwrap();
    let run = ctx
        .closed_loop()
        .unwrap()
        .run(
            ctx.controller(ControllerKind::Open).unwrap().as_mut(),
            &[&w],
        )
        .unwrap();
    let peak = run
        .channel("ldv")
        .unwrap()
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(
        peak > 0.2 && RANGE_MARGIN * peak <= range,
        "{peak} vs {range}"
    );
    // the range is the smallest rung that holds it
    assert!(RANGE_MARGIN * peak > range / 2.5, "{peak} vs {range}");
}

/// The saturation chirp (6–25 Hz, 2x the cancelling force, compressed to 4 s) and 2 s of
/// silence on the rig's truth model: the rollout MPC ends at the noise floor, below the open
/// loop's ringing, and does better than the open loop over the event.
#[test]
fn the_mpc_recovers_from_the_rig_saturation_event() {
    let ctx = context();
    let sim = ctx.closed_loop().unwrap();
    let mut w = ctx.disturbance(Scenario::Saturation, Some(4.0)).unwrap();
    let event = w.len();
    w.extend(std::iter::repeat_n(0.0, event / 2));
    let tail = event + event / 4; // the last 1.5 s
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let run = |kind: ControllerKind| {
        let mut c = ctx.controller(kind).unwrap();
        let run = sim.run(c.as_mut(), &[&w]).unwrap();
        let y = run.channel("ldv").unwrap().to_vec();
        (rms(&y[..event]), rms(&y[tail..]))
    };
    let (open_event, open_tail) = run(ControllerKind::Open);
    let (mpc_event, mpc_tail) = run(ControllerKind::Mpc);
    println!(
        "event RMS / open {:.3}, tail {mpc_tail:.3e} vs open {open_tail:.3e}",
        mpc_event / open_event
    );
    assert!(mpc_event < open_event, "{mpc_event} vs open {open_event}");
    assert!(mpc_tail < 0.1 * open_tail, "{mpc_tail} vs open {open_tail}");
}

/// The PID tuning on a second beam (`tests/data/long_beam_rig.toml`: 0.52 m x 2.5 mm, its modes
/// about 0.6 x the default's, more of them below the anti-aliasing filter): the tuned loop on
/// that truth stays inside the tuning's limits (radius, no spillover) and improves on the open
/// loop's pulse test. The design is the default rig's: the bench needs its period, channels and units only.
#[test]
fn the_pid_tuning_keeps_its_limits_on_a_second_beam() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rig = RigConfig::read(&root.join("tests/data/long_beam_rig.toml")).unwrap();
    let ctx = ExperimentContext::new(&rig, &design(), &BaselineSettings::default()).unwrap();
    let pid = ctx.pid().unwrap();
    let truth = pid.truth.unwrap();
    eprintln!(
        "second beam: modes {:?} Hz, PID pulse-test RMS ratio {:.4}, {truth:?}",
        ctx.modes_hz(),
        pid.cost_ratio.unwrap()
    );
    assert!(truth.admissible(), "{truth:?}");
    assert!(pid.cost_ratio.unwrap() < 0.8);
}
