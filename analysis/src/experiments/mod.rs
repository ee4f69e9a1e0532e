//! The paper's closed-loop experiments on the virtual rig (Section 4): scenarios, the controllers
//! compared, their tuning, and the runs directory they produce.
//!
//! - [`scenario`]: [`Scenario`] (pulse, chirp, random, saturation: signals, lengths, amplitudes,
//!   seeds) and [`ControllerKind`];
//! - [`context`]: [`ExperimentContext`], built once from the rig, the design and the baseline
//!   settings (truth model at the control rate, simulator wiring, units, tuned baselines);
//! - [`tuning`]: the documented PID and LQG tuning procedures;
//! - [`run_scenario`]: one scenario for a list of controllers -> a [`RunSet`] with its manifest.
//!
//! The controllers see only the measured output; the plant is the rig's truth model (not the
//! design model), with sensor and actuator noise and the amplifier limit ([`crate::sim`]).

pub mod context;
pub mod scenario;
pub mod tuning;

pub use context::{BaselineSettings, ExperimentContext};
pub use scenario::{ControllerKind, Scenario, UnknownController, UnknownScenario};

use crate::runs::{Manifest, RunSet};

/// Why an experiment cannot be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// The rig's truth model cannot be built.
    #[error("rig: {0}")]
    Truth(#[from] crate::rig::truth::TruthError),
    /// A model operation (discretisation, frequency response, channel selection) failed.
    #[error("model: {0}")]
    Lti(#[from] avc_ident::lti::LtiError),
    /// The design and the rig do not share a channel.
    #[error("the rig has no {what} `{name}`")]
    UnknownChannel { what: &'static str, name: String },
    /// The design's actuator gains match the truth's neither in DAQ nor in actuator volts.
    #[error(
        "the design plant's actuator gain is {ratio:.3e} x the rig's per amplifier-input volt \
         (expected about 1, or 1/{gain} for a design in actuator volts): not a model of this rig"
    )]
    Units { ratio: f64, gain: f64 },
    /// The design lets the MPC ask for more than the amplifier delivers.
    #[error(
        "the design constrains `{actuator}` to {design_v} V at the actuator, above the \
         amplifier's {limit_v} V (a design in DAQ volts needs umax = limit / gain)"
    )]
    ConstraintAboveLimit {
        actuator: String,
        design_v: f64,
        limit_v: f64,
    },
    /// The simulator refused the wiring or a run.
    #[error("simulation: {0}")]
    Sim(#[from] crate::sim::SimError),
    /// A scenario signal cannot be generated.
    #[error("signal: {0}")]
    Signal(#[from] crate::signals::SignalError),
    /// The repetitive MPC cannot be built from the design.
    #[error("mpc: {0}")]
    Mpc(#[from] avc_control::mpc::controller::ControllerBuildError),
    /// The PID settings are invalid.
    #[error("{0}")]
    Pid(#[from] avc_control::pid::PidError),
    /// The LQG cannot be designed.
    #[error("{0}")]
    Lqg(#[from] avc_control::lqg::LqgError),
    /// A run cannot be turned into a time record (it diverged).
    #[error("run `{controller}`: {source}")]
    Record {
        controller: String,
        #[source]
        source: avc_ident::record::RecordError,
    },
    /// An evaluation step of a tuning procedure failed.
    #[error("evaluation: {0}")]
    Eval(#[from] crate::evaluate::EvalError),
    /// A tuning procedure found no admissible setting.
    #[error("tuning: {0}")]
    Tuning(String),
}

/// Simulate `scenario` on the rig's truth model for each controller of `kinds` (in that order)
/// and collect the runs with their manifest (disturbance `shaker`, the design's output and
/// actuators, `u_max` in actuator volts, `modes_hz` the truth's modes below 800 Hz,
/// `excitation_hz` the scenario's band).
/// `progress(done, total)` is called after each controller. The baselines are tuned on first
/// use ([`ExperimentContext::pid`], [`ExperimentContext::lqg`]).
pub fn run_scenario(
    ctx: &ExperimentContext,
    scenario: Scenario,
    kinds: &[ControllerKind],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunSet, ExperimentError> {
    run_scenario_for(ctx, scenario, None, kinds, progress)
}

/// [`run_scenario`] over `duration_s` seconds instead of the scenario's paper length (`None`):
/// short runs for tests and previews.
pub fn run_scenario_for(
    ctx: &ExperimentContext,
    scenario: Scenario,
    duration_s: Option<f64>,
    kinds: &[ControllerKind],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunSet, ExperimentError> {
    let sim = ctx.closed_loop()?;
    let w = ctx.disturbance(scenario, duration_s)?;
    let mut runs = Vec::with_capacity(kinds.len());
    for (i, &kind) in kinds.iter().enumerate() {
        let mut controller = ctx.controller(kind)?;
        let run = sim.run(controller.as_mut(), &[&w])?;
        let record = run.to_record().map_err(|source| ExperimentError::Record {
            controller: kind.name().to_string(),
            source,
        })?;
        runs.push((kind.name().to_string(), record));
        progress(i + 1, kinds.len());
    }
    let setup = ctx.setup();
    let mut description = format!(
        "avc simulate: virtual rig truth model (ZOH, ts = {} s), scenario {} with shaker \
         amplitude {:.6e} N over {} samples, noise seed {}; commands x{} to actuator volts",
        ctx.design().config.ts,
        scenario.name(),
        ctx.amplitude(scenario),
        w.len(),
        setup.seed,
        ctx.command_scale(),
    );
    if kinds.contains(&ControllerKind::Pid) {
        let gains: Vec<String> = ctx
            .pid()?
            .settings
            .channels
            .iter()
            .map(|c| format!("[{:.6e}, {:.6e}, {:.6e}]", c.kp, c.ki, c.kd))
            .collect();
        description.push_str(&format!(
            "; PID [Kp, Ki, Kd] (design units) {}",
            gains.join(" ")
        ));
    }
    if kinds.contains(&ControllerKind::Lqg) {
        description.push_str(&format!(
            "; LQG output weight {:.6e}",
            ctx.lqg()?.output_weight
        ));
    }
    Ok(RunSet {
        manifest: Manifest {
            scenario: scenario.name().to_string(),
            controllers: kinds.iter().map(|k| k.name().to_string()).collect(),
            disturbance: setup.disturbances[0].clone(),
            output: setup.measured[0].clone(),
            actuators: setup.actuators.clone(),
            u_max: setup.u_max,
            modes_hz: ctx.modes_hz().to_vec(),
            excitation_hz: Some(scenario.band_hz(1.0 / ctx.design().config.ts).into()),
            description: Some(description),
        },
        runs,
    })
}
