//! What every experiment shares: the [`Bench`] (truth model at the control rate, simulator
//! wiring, units, amplitudes) and the baselines tuned on it ([`super::tuning`]), each tuned on
//! first use and then kept.

use super::bench::Bench;
use super::error::ExperimentError;
use super::scenario::ControllerKind;
use super::tuning::{tune_lqg, tune_pid, LqgTuning, PidTuning};
use crate::rig::config::RigConfig;
use crate::rig::truth::ModalPerturbation;
use avc_control::controller::Controller;
use avc_control::design::RepetitiveDesign;
use avc_control::mpc::controller::SaturationHandling;
use avc_control::pid::{Pid, PidSettings};
use std::cell::OnceCell;

/// How the baselines are obtained.
#[derive(Clone, Debug, Default)]
pub struct BaselineSettings {
    /// Fixed PID gains (design units), or `None`: tuned by [`tune_pid`] on the pulse test.
    pub pid: Option<PidSettings>,
    /// Fixed LQG output weight `q` (`Qy = q I`, `R = I`), or `None`: the bisection of
    /// [`tune_lqg`] matching the MPC's time in saturation.
    pub lqg_output_weight: Option<f64>,
}

/// The bench with its baselines. It dereferences to its [`Bench`] (plant, wiring, amplitudes).
pub struct ExperimentContext {
    bench: Bench,
    baselines: BaselineSettings,
    pid: OnceCell<PidTuning>,
    lqg: OnceCell<LqgTuning>,
}

impl std::ops::Deref for ExperimentContext {
    type Target = Bench;
    fn deref(&self) -> &Bench {
        &self.bench
    }
}

impl ExperimentContext {
    /// Build the [`Bench`] of `rig` and `design`; the baselines are tuned on first use unless
    /// `baselines` fixes them.
    pub fn new(
        rig: &RigConfig,
        design: &RepetitiveDesign,
        baselines: &BaselineSettings,
    ) -> Result<Self, ExperimentError> {
        Ok(ExperimentContext {
            bench: Bench::new(rig, design)?,
            baselines: baselines.clone(),
            pid: OnceCell::new(),
            lqg: OnceCell::new(),
        })
    }

    /// The experiments on the rig with its modes perturbed ([`ModalPerturbation`]: the
    /// robustness scan, [`crate::robustness`]) with the baselines tuned here (tuned now if they
    /// were not yet), unchanged: a controller does not know the plant moved.
    pub fn perturbed(
        &self,
        perturbation: ModalPerturbation,
    ) -> Result<ExperimentContext, ExperimentError> {
        let baselines = BaselineSettings {
            pid: Some(self.pid()?.settings.clone()),
            lqg_output_weight: Some(self.lqg()?.output_weight),
        };
        Ok(ExperimentContext {
            bench: self.bench.perturbed(perturbation)?,
            baselines,
            pid: OnceCell::new(),
            lqg: OnceCell::new(),
        })
    }

    /// The bench the baselines are tuned on.
    pub fn bench(&self) -> &Bench {
        &self.bench
    }

    /// The PID baseline and how it was tuned (tuned on first use, then kept).
    pub fn pid(&self) -> Result<&PidTuning, ExperimentError> {
        if let Some(t) = self.pid.get() {
            return Ok(t);
        }
        let t = match &self.baselines.pid {
            Some(s) => PidTuning::fixed_gains(s.clone()),
            None => tune_pid(&self.bench)?,
        };
        Ok(self.pid.get_or_init(|| t))
    }

    /// The LQG baseline and how it was tuned (tuned on first use, then kept).
    pub fn lqg(&self) -> Result<&LqgTuning, ExperimentError> {
        if let Some(t) = self.lqg.get() {
            return Ok(t);
        }
        let t = match self.baselines.lqg_output_weight {
            Some(q) => LqgTuning::fixed(q),
            None => tune_lqg(&self.bench)?,
        };
        Ok(self.lqg.get_or_init(|| t))
    }

    /// A fresh controller of the given kind, commanding actuator volts.
    pub fn controller(&self, kind: ControllerKind) -> Result<Box<dyn Controller>, ExperimentError> {
        use ControllerKind as K;
        let b = &self.bench;
        match kind {
            K::Open => Ok(b.open_loop()),
            K::Mpc => b.mpc(false, None),
            K::MpcDrc => b.mpc(true, None),
            K::MpcPaper => b.mpc(false, Some(SaturationHandling::Paper)),
            K::Pid => {
                // whatever check fixed settings carry, the bench's (the rig's sensor range)
                let settings = PidSettings {
                    measurement: b.measurement_check(),
                    ..self.pid()?.settings.clone()
                };
                Ok(b.scaled(Box::new(Pid::new(settings)?)))
            }
            K::Lqg => Ok(b.scaled(Box::new(b.lqg_controller(self.lqg()?.output_weight)?))),
        }
    }
}
