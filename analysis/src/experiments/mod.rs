//! The paper's closed-loop experiments on the virtual rig (Section 4): scenarios, the controllers
//! compared, their tuning, and the runs directory they produce.
//!
//! - [`scenario`]: [`Scenario`] (pulse, chirp, random, saturation: signals, lengths, amplitudes,
//!   seeds) and [`ControllerKind`];
//! - [`bench`]: [`Bench`], built once from the rig and the design (truth model at the control
//!   rate, simulator wiring, units, amplitudes, the controllers that need no tuning);
//! - [`context`]: [`ExperimentContext`], the bench with the baselines tuned on it;
//! - [`tuning`]: the documented PID and LQG tuning procedures;
//! - [`run_scenario`]: one scenario for a list of controllers -> a [`RunSet`] with its manifest.
//!
//! The controllers see only the measured output; the plant is the rig's truth model (not the
//! design model), with sensor and actuator noise and the amplifier limit ([`crate::sim`]).

pub mod bench;
pub mod context;
pub(crate) mod error;
pub mod scenario;
pub mod tuning;

pub use bench::Bench;
pub use context::{BaselineSettings, ExperimentContext};
pub use error::ExperimentError;
pub use scenario::{ControllerKind, Scenario, UnknownController, UnknownScenario};

use crate::rig::truth::ModalPerturbation;
use crate::runs::{Manifest, RunSet};
use crate::sim::faults::{shifted_matrices, FaultError};
use crate::sim::{Fault, FaultPlan};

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
    run_scenario_with_faults(ctx, scenario, duration_s, kinds, &[], progress)
}

/// The faults of `faults` checked against the bench's loop: channels from its wiring, the
/// sensor range, a `plant-shift` as the truth with its modal frequencies shifted
/// ([`crate::sim::faults`]).
pub fn fault_plan(ctx: &Bench, faults: &[Fault]) -> Result<FaultPlan, ExperimentError> {
    let sim = ctx.closed_loop()?;
    let mut shifted = |f: &Fault, percent: f64| -> Result<_, FaultError> {
        let plant = ctx
            .perturbed_plant(ModalPerturbation::frequency_shift(percent))
            .map_err(|e| FaultError::ShiftedPlant {
                spec: f.to_string(),
                problem: e.to_string(),
            })?;
        shifted_matrices(&plant, ctx.setup(), sim.nstates(), f)
    };
    Ok(FaultPlan::new(
        ctx.setup(),
        ctx.design().config.ts,
        faults,
        &mut shifted,
    )?)
}

/// [`run_scenario_for`] with `faults` injected in every run ([`crate::sim::faults`]); the
/// manifest lists them.
pub fn run_scenario_with_faults(
    ctx: &ExperimentContext,
    scenario: Scenario,
    duration_s: Option<f64>,
    kinds: &[ControllerKind],
    faults: &[Fault],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunSet, ExperimentError> {
    let sim = ctx.closed_loop()?;
    let plan = fault_plan(ctx, faults)?;
    let w = ctx.disturbance(scenario, duration_s)?;
    let mut runs = Vec::with_capacity(kinds.len());
    for (i, &kind) in kinds.iter().enumerate() {
        let mut controller = ctx.controller(kind)?;
        let run = sim.run_with_faults(controller.as_mut(), &[&w], &plan)?;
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
            excitation_hz: Some(scenario.band_hz(1.0 / ctx.design().config.ts)),
            description: Some(description),
            faults: faults.iter().map(|f| f.to_string()).collect(),
        },
        runs,
    })
}
