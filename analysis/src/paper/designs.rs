//! The designs `avc paper` compares, each through every scenario with every controller:
//!
//! - **rig setting** ([`Setting::Rig`], the report's main design): the paper's Table 1 on the
//!   identified 6-state plant with the observer slowed (`rf = 2`, [`stages::SPILLOVER_SAFE_RF`]);
//! - **printed** ([`Setting::Printed`]): the paper's Table 1 as printed (`rf = 2e-4`) on the same
//!   models;
//! - **tuned**: the design [`crate::tune`] searches from FRFs measured as the README's pipeline
//!   measures them ([`TUNE_PLANT`], [`TUNE_DISTURBANCE`]: random-phase multisines, 0–1000 Hz, by
//!   the controller's own DAQ at the design's period, so the anti-aliasing filter, the delays and
//!   what folds into the band are in the FRFs), the design plant identified in discrete time,
//!   the base settings the rig setting's ([`stages::rig_config`]): the best design of all;
//! - **tuned-repetitive**: the same search's best design with the repetitive internal model (the
//!   paper's method), when the best of all has none. The tuner reports both (the internal model
//!   is a trade-off, not a fixed choice), and only a design with an internal model has the
//!   saturation limit cycle the rollout remedy exists for (`control::mpc::rollout`): this is the
//!   tuned design the remedy is shown on.
//!
//! The PID gains of the rig setting serve every design (a baseline does not depend on the MPC);
//! the LQG weight is matched to each design's MPC, as in the main study.

use super::error::PaperError;
use super::outcome::ScenarioOutcome;
use super::stages::{self, Designed, IdentifiedModel, Setting};
use crate::experiments::{BaselineSettings, ControllerKind, ExperimentContext};
use crate::predict::Sampling;
use crate::rig::config::RigConfig;
use crate::rig::excitation::{Band, Grid};
use crate::rig::measure::{ExcitationPath, Experiment, Rate, Signal};
use crate::runs::RunSet;
use crate::tune::{tune, TuneSettings, Tuned, NO_INTERNAL_MODEL};
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_ident::spectral::FrfEstimate;

/// The control period of the tuned design's measurements, s (the paper's 500 us).
pub const CONTROL_PERIOD_S: f64 = 5e-4;

/// The tuned design's plant measurement: every input (piezo1, piezo2, shaker) -> ldv, a full-grid
/// multisine of 4 periods per block over 0–1000 Hz at the control rate, seed 1 (the README's
/// `avc rig measure --path plant --band 0:1000 --excitation multisine --control-period 0.0005`).
pub const TUNE_PLANT: Experiment = Experiment {
    path: ExcitationPath::Plant,
    band: Band::constant(0.0, 1000.0),
    signal: Signal::Multisine {
        grid: Grid::Full,
        periods: 4,
    },
    rate: Rate::Control {
        ts: CONTROL_PERIOD_S,
    },
    seed: 1,
};

/// The tuned design's disturbance-path measurement: [`TUNE_PLANT`] from the shaker, seed 2.
pub const TUNE_DISTURBANCE: Experiment = Experiment {
    path: ExcitationPath::Disturbance,
    seed: 2,
    ..TUNE_PLANT
};

/// Which design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignChoice {
    Rig,
    Printed,
    Tuned,
    TunedRepetitive,
}

impl DesignChoice {
    /// The short name (`summary.json`, progress).
    pub fn name(self) -> &'static str {
        match self {
            DesignChoice::Rig => "rig",
            DesignChoice::Printed => "printed",
            DesignChoice::Tuned => "tuned",
            DesignChoice::TunedRepetitive => "tuned-repetitive",
        }
    }

    /// The name in tables and legends.
    pub fn label(self) -> &'static str {
        match self {
            DesignChoice::Rig => "rig setting (rf = 2)",
            DesignChoice::Printed => "paper's printed settings",
            DesignChoice::Tuned => "tuned (avc tune)",
            DesignChoice::TunedRepetitive => "tuned with internal model (avc tune)",
        }
    }
}

/// What a design's settings are, in words and numbers.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DesignSettings {
    /// The design plant: its states, band and domain.
    pub plant_model: String,
    pub internal_model: String,
    pub gamma: f64,
    pub r_weight: f64,
    pub rf: f64,
    /// Extra output weight per design-plant mode (empty: the paper's `Qbar`).
    pub mode_weights: Vec<f64>,
    /// The tuner's predicted attenuation of the target modes (dB), for the tuned design.
    pub predicted_attenuation_db: Option<Vec<f64>>,
    /// The tuner's predicted worst amplification over 5–800 Hz (dB, Hz), for the tuned design.
    pub predicted_worst_db: Option<[f64; 2]>,
}

impl DesignSettings {
    fn of(config: &DesignConfig, plant_model: String) -> Self {
        DesignSettings {
            plant_model,
            internal_model: config.internal_model.clone(),
            gamma: config.mpc.gamma,
            r_weight: config.mpc.r_weight,
            rf: config.observer.rf,
            mode_weights: config.mpc.mode_weights.clone(),
            predicted_attenuation_db: None,
            predicted_worst_db: None,
        }
    }
}

/// One design made, before its experiments.
pub struct Candidate {
    pub choice: DesignChoice,
    pub designed: Designed,
    pub settings: DesignSettings,
}

/// The label of an identified plant: `6 states, 1-250 Hz, continuous`.
fn plant_label(p: &IdentifiedModel) -> String {
    format!(
        "{} states, {}-{} Hz, continuous (Welch H1 at {} Hz)",
        p.spec.order,
        p.spec.band.lo_hz(),
        p.spec.band.hi_hz(),
        Rate::Analyser.fs_hz()
    )
}

/// The hand-set design of `setting` on the study's identified models.
pub fn hand_set(
    setting: Setting,
    rig: &RigConfig,
    plant: &IdentifiedModel,
    dist: &IdentifiedModel,
) -> Result<Candidate, PaperError> {
    let designed = stages::design_as(rig, &plant.model, &dist.model, setting)?;
    let settings = DesignSettings::of(&designed.design.config, plant_label(plant));
    Ok(Candidate {
        choice: match setting {
            Setting::Rig => DesignChoice::Rig,
            Setting::Printed => DesignChoice::Printed,
        },
        designed,
        settings,
    })
}

/// The tuned designs (module docs) from their own measurements, with the rig setting's settings
/// (on the study's disturbance model `dist`) as their base: the best design of all, then the
/// best with the repetitive internal model when the best of all has none and the search found
/// one.
pub fn tuned(rig: &RigConfig, dist: &IdentifiedModel) -> Result<Vec<Candidate>, PaperError> {
    let generator =
        stages::disturbance_generator(&dist.model).map_err(|source| stages::StageError::Model {
            which: "disturbance generator",
            source,
        })?;
    let base = stages::rig_config(rig, &generator, Setting::Rig)?;
    let plant = TUNE_PLANT.run(rig).map_err(stages::StageError::from)?;
    let dist = TUNE_DISTURBANCE
        .run(rig)
        .map_err(stages::StageError::from)?;
    let settings = TuneSettings {
        sampling: Sampling::ControlRate,
        ..TuneSettings::default()
    };
    let result = tune(
        plant.estimate.frf(),
        dist.estimate.frf(),
        &base,
        &settings,
        &|_, _| {},
    )?;
    let best = result.best();
    let repetitive = result
        .per_internal_model
        .iter()
        .filter(|(im, _)| im != NO_INTERNAL_MODEL)
        .find_map(|(_, t)| t.as_ref())
        .filter(|_| best.knobs.internal_model == NO_INTERNAL_MODEL);
    let described = |choice, t: &Tuned| {
        let model = &result.models.plants[t.knobs.plant];
        let mut settings = DesignSettings::of(
            &t.design.config,
            format!(
                "{} (fit {:.3}), discrete at {} s (control-rate multisine)",
                model.label, model.fit, CONTROL_PERIOD_S
            ),
        );
        settings.predicted_attenuation_db = Some(t.evaluation.attenuation_db.clone());
        settings.predicted_worst_db = Some([t.evaluation.worst_db, t.evaluation.worst_hz]);
        Candidate {
            choice,
            designed: Designed {
                generator: result.models.generator.clone(),
                design: t.design.clone(),
            },
            settings,
        }
    };
    let mut out = vec![described(DesignChoice::Tuned, best)];
    out.extend(repetitive.map(|t| described(DesignChoice::TunedRepetitive, t)));
    Ok(out)
}

/// A design through every scenario.
pub struct Compared {
    pub candidate: Candidate,
    pub ctx: ExperimentContext,
    pub outcomes: Vec<ScenarioOutcome>,
}

/// The experiments of an alternative design: the rig setting's PID gains, its own LQG.
pub fn context(
    rig: &RigConfig,
    design: &RepetitiveDesign,
    main: &ExperimentContext,
) -> Result<ExperimentContext, PaperError> {
    let baselines = BaselineSettings {
        pid: Some(main.pid()?.settings.clone()),
        lqg_output_weight: None,
    };
    Ok(ExperimentContext::new(rig, design, &baselines)?)
}

/// One scenario's runs of every design side by side: the open loop (of the first design) and
/// `controller`'s run of each design, named `<controller label>, <design label>`, with their
/// closed-loop FRFs (for the comparison figures).
pub fn side_by_side(
    designs: &[(DesignChoice, &ScenarioOutcome)],
    controller: ControllerKind,
) -> (RunSet, Vec<(String, FrfEstimate)>) {
    let first = designs[0].1;
    let mut runs = Vec::new();
    let mut closed = Vec::new();
    let mut take = |o: &ScenarioOutcome, from: &str, name: String| {
        if let Some(r) = o.set.run(from) {
            runs.push((name.clone(), r.clone()));
        }
        if let Some((_, f)) = o.closed.iter().find(|(n, _)| n == from) {
            closed.push((name, f.clone()));
        }
    };
    let open = ControllerKind::Open.name();
    take(first, open, open.into());
    for (choice, o) in designs {
        take(
            o,
            controller.name(),
            format!("{}, {}", controller.label(), choice.label()),
        );
    }
    (
        RunSet {
            manifest: first.set.manifest.clone(),
            runs,
        },
        closed,
    )
}
