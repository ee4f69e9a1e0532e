//! The stages of the study before the closed-loop experiments: the rig measurements, the
//! identification of the plant and of the disturbance model, and the repetitive MPC design.
//!
//! 1. **Measure** ([`measure`]): the two experiments of the embedded dataset
//!    ([`dataset::PLANT`], [`dataset::DISTURBANCE`]) on the rig, Welch H1 with coherence
//!    (paper section 3), the same FRFs as `datasets/rig/*.csv`.
//! 2. **Identify** ([`identify`]): McKelvey–Akçay–Ljung through the bilinear map (continuous),
//!    D = 0, unstable poles mirrored, real modal form: the 6-state plant `piezo1, piezo2, shaker ->
//!    ldv` on 1–250 Hz (paper: 0–250 Hz) and the 12-state disturbance path `shaker -> ldv` on
//!    1–800 Hz, whose A is the generator S of eq. (2) ([`disturbance_generator`]). Lines below
//!    1 Hz are left out: the piezo patches have no static path to the velocity (0.125 Hz is
//!    noise), and the same band is plotted in the figures.
//! 3. **Design** ([`design`]): [`RepetitiveDesign`] with the paper's defaults expressed in the
//!    design's input unit, DAQ volts (amplifier gain `g` = 100 inside the plant): the constraint
//!    `+-200 V / g`, the input weight `r_weight = 3e-3 g^2` (the paper's weight per actuator volt
//!    squared); one deliberate departure, the observer's measurement weight `rf = 2` instead of
//!    2e-4 (a slower Kalman predictor): with the paper's `rf` the loop on the 10-mode truth is
//!    unstable through spillover into the 416 Hz mode, which the 0–250 Hz plant FRF cannot
//!    identify (stable with 3 truth modes, unstable from 4 on; `analysis/tests/analysis/experiments.rs`);
//!    and the internal model of the lowest oscillatory mode of the identified S ([`first_oscillatory_mode`]; the
//!    paper's `osc103.86`, 16.53 Hz, is the first mode of its own S).

use crate::rig::config::RigConfig;
use crate::rig::dataset;
use crate::rig::measure::{MeasureError, Measurement};
use crate::rig::truth::TruthModel;
use avc_control::design::{DesignConfig, DesignError, RepetitiveDesign};
use avc_control::internal_model::{generator_modes, InternalModelError};
use avc_ident::band::Band;
use avc_ident::discretize::expm;
use avc_ident::frf::{Frf, FrfError};
use avc_ident::identify::{IdentifyError, Target};
use avc_ident::lti::{Domain, LtiError, StateSpace};
use avc_ident::subspace::fit::FitReport;
use avc_ident::subspace::{Feedthrough, Identified, Options, Order, Stability};
use faer::Mat;

/// Why a stage failed.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    #[error("measurement: {0}")]
    Measure(#[from] MeasureError),
    #[error("{which}: band selection: {source}")]
    Band {
        which: &'static str,
        #[source]
        source: FrfError,
    },
    #[error("{which}: identification: {source}")]
    Identify {
        which: &'static str,
        #[source]
        source: IdentifyError,
    },
    #[error("{which}: model: {source}")]
    Model {
        which: &'static str,
        #[source]
        source: LtiError,
    },
    #[error("internal model: {0}")]
    InternalModel(#[from] InternalModelError),
    #[error("the identified disturbance generator has no oscillatory mode")]
    NoOscillatoryMode,
    #[error("design: {0}")]
    Design(#[from] DesignError),
}

/// The rig, its truth model and the two measured FRFs.
#[derive(Clone, Debug)]
pub struct Measured {
    pub config: RigConfig,
    pub truth: TruthModel,
    /// piezo1, piezo2, shaker -> ldv, 0–250 Hz.
    pub plant: Measurement,
    /// shaker -> ldv, 0–800 Hz.
    pub disturbance: Measurement,
}

/// Run the two measurement experiments on the default rig.
pub fn measure() -> Result<Measured, StageError> {
    let config = RigConfig::default();
    let truth = TruthModel::new(&config).map_err(MeasureError::from)?;
    let plant = dataset::PLANT.run(&config)?;
    let disturbance = dataset::DISTURBANCE.run(&config)?;
    Ok(Measured {
        config,
        truth,
        plant,
        disturbance,
    })
}

/// What one identification needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentSpec {
    /// Label in errors and tables.
    pub which: &'static str,
    pub order: usize,
    /// Band of the FRF lines used.
    pub band: Band,
}

/// The plant: 6 states on 1–250 Hz.
pub const PLANT: IdentSpec = IdentSpec {
    which: "plant",
    order: 6,
    band: Band::constant(1.0, 250.0),
};

/// The disturbance path: 12 states on 1–800 Hz.
pub const DISTURBANCE: IdentSpec = IdentSpec {
    which: "disturbance",
    order: 12,
    band: Band::constant(1.0, 800.0),
};

/// An identified model with the data it was fitted to.
#[derive(Clone, Debug)]
pub struct IdentifiedModel {
    pub spec: IdentSpec,
    /// The measured FRF in the band used.
    pub frf: Frf,
    pub id: Identified,
    /// Continuous, real modal form, the FRF's channel names.
    pub model: StateSpace,
    /// Relative FRF error per channel and overall.
    pub fit: FitReport,
}

/// Identify a model of `spec.order` states from `frf` in `spec`'s band (see the module docs).
pub fn identify(frf: &Frf, spec: IdentSpec) -> Result<IdentifiedModel, StageError> {
    identify_as(frf, spec, Target::Continuous { alpha: None })
}

/// [`identify`] with the model's domain chosen: `Target::Discrete { ts }` for an FRF sampled at
/// the control period (MAL96 Algorithm 2 on the measured lines).
pub fn identify_as(
    frf: &Frf,
    spec: IdentSpec,
    target: Target,
) -> Result<IdentifiedModel, StageError> {
    let which = spec.which;
    let frf = frf
        .band(spec.band)
        .map_err(|source| StageError::Band { which, source })?;
    let options = Options {
        order: Order::Fixed(spec.order),
        q: None,
        feedthrough: Feedthrough::Zero,
        stability: Stability::Reflect,
    };
    let found = avc_ident::identify::identify(&frf, target, &options, None)
        .map_err(|source| StageError::Identify { which, source })?;
    Ok(IdentifiedModel {
        spec,
        frf,
        id: found.id,
        model: found.model,
        fit: found.fit,
    })
}

/// The disturbance generator of eq. (2) from an identified disturbance path: `S = A`, `E = C`,
/// no inputs, output `d` (model JSON's generator convention).
pub fn disturbance_generator(path: &StateSpace) -> Result<StateSpace, LtiError> {
    let n = path.nstates();
    StateSpace::new(
        Domain::Continuous,
        path.a().clone(),
        Mat::zeros(n, 0),
        path.c().clone(),
        Mat::zeros(path.noutputs(), 0),
        Vec::new(),
        path.outputs().to_vec(),
    )
}

/// The label (`osc<rad/s>`) of the lowest-frequency oscillatory mode of a continuous generator
/// discretised at `ts`.
pub fn first_oscillatory_mode(generator: &StateSpace, ts: f64) -> Result<String, StageError> {
    let sd = expm(&(generator.a() * faer::Scale(ts)));
    generator_modes(&sd, ts)?
        .into_iter()
        .find(|m| m.label.starts_with("osc"))
        .map(|m| m.label)
        .ok_or(StageError::NoOscillatoryMode)
}

/// The design and the generator it used.
#[derive(Clone, Debug)]
pub struct Designed {
    pub generator: StateSpace,
    pub design: RepetitiveDesign,
}

/// Observer measurement weight of the rig design (module docs, step 3; the paper: 2e-4).
pub const SPILLOVER_SAFE_RF: f64 = 2.0;

/// The two hand-set designs of the study: the rig setting (the module docs, step 3) and the
/// paper's printed settings (Table 1: `rf = 2e-4`), both on the same identified models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// The paper's settings with the observer slowed to [`SPILLOVER_SAFE_RF`].
    Rig,
    /// The paper's settings as printed.
    Printed,
}

/// The design settings of `setting` for the rig (module docs, step 3), with the internal model of
/// the generator's first oscillatory mode.
pub fn rig_config(
    rig: &RigConfig,
    generator: &StateSpace,
    setting: Setting,
) -> Result<DesignConfig, StageError> {
    let defaults = DesignConfig::default();
    let mut config = DesignConfig {
        internal_model: first_oscillatory_mode(generator, defaults.ts)?,
        ..defaults
    };
    let gain = rig.amplifier.gain;
    config.constraints.umax = vec![rig.amplifier.limit_v / gain];
    config.mpc.r_weight *= gain * gain;
    if setting == Setting::Rig {
        config.observer.rf = SPILLOVER_SAFE_RF;
    }
    Ok(config)
}

/// The repetitive MPC (+ DRC) of the identified plant and disturbance path (module docs), in the
/// rig setting. The identified plant's patch inputs are DAQ volts (the FRF's reference, the
/// amplifier gain inside, which is also the scale of the paper's Appendix A plant: the rig's
/// calibration matched its gains so), so the paper's +-200 V at the patches is a first-move
/// constraint of `limit / gain` = +-2 V on the design's input.
pub fn design(
    rig: &RigConfig,
    plant: &StateSpace,
    disturbance_path: &StateSpace,
) -> Result<Designed, StageError> {
    design_as(rig, plant, disturbance_path, Setting::Rig)
}

/// [`design`] in either [`Setting`].
pub fn design_as(
    rig: &RigConfig,
    plant: &StateSpace,
    disturbance_path: &StateSpace,
    setting: Setting,
) -> Result<Designed, StageError> {
    let generator =
        disturbance_generator(disturbance_path).map_err(|source| StageError::Model {
            which: "disturbance generator",
            source,
        })?;
    let config = rig_config(rig, &generator, setting)?;
    let design = RepetitiveDesign::new(plant, &generator, &config)?;
    Ok(Designed { generator, design })
}
