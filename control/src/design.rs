//! The complete offline design of `avc design`: plant discretisation, internal model, augmented
//! system (eq. 6), Laguerre MPC (eq. 16-18), constraints, Kalman predictor (eq. 8), the DRC
//! feed-forward gain (section 2.6), and the design JSON (ARCHITECTURE.md "Design JSON").
//!
//! Defaults are the paper's Section 4 tuning; every interpretation choice is listed in
//! `control/INTERPRETATION.md`.

use crate::gramian::{observability_gramian, GramianError};
use crate::internal_model::{AugmentedSystem, InternalModel, InternalModelError, ModeSelection};
use crate::kalman::{steady_state, KalmanError, KalmanTuning};
use crate::measurement::{MeasurementCheck, MeasurementCheckError};
use crate::modal_weights::{mode_projectors, process_noise};
use crate::mpc::constraints::{ConstraintError, ConstraintSettings, InputConstraints};
use crate::mpc::design::{MpcDesign, MpcDesignError, MpcSettings};
use crate::mpc::rollout::SaturationSettings;
use crate::riccati::RiccatiError;
use crate::rls::{FeedForward, RlsError};
use avc_ident::discretize::{c2d, Method};
use avc_ident::lti::{Domain, LtiError, StateSpace};
use avc_ident::model_io::model_to_json;
use faer::Mat;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Observer tuning (paper Section 4): `Qf = qf_b B_aug B_aug^T + qf_i I`, `Rf = rf I`,
/// `Pf0 = pf0 I`, plus optional mode-dependent process noise ([`crate::modal_weights`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObserverSettings {
    /// Weight of `B_aug B_aug^T` in `Qf`.
    pub qf_b: f64,
    /// Weight of the identity in `Qf`.
    pub qf_i: f64,
    /// Measurement noise variance `Rf` (per output).
    pub rf: f64,
    /// Initial covariance `Pf0 = pf0 I` of the time-varying filter.
    pub pf0: f64,
    /// Run the time-varying gains of eq. (8) from `Pf0` (true) or the steady-state gain only.
    pub time_varying: bool,
    /// Extra process noise per oscillatory mode of the plant, by increasing frequency
    /// ([`crate::modal_weights::process_noise`]): `Qf += sum_i v_i (Pi_i B)(Pi_i B)^T`.
    pub mode_weights: Vec<f64>,
}

impl Default for ObserverSettings {
    fn default() -> Self {
        ObserverSettings {
            qf_b: 4.9e-9,
            qf_i: 1e-9,
            rf: 2e-4,
            pf0: 1e-4,
            time_varying: true,
            mode_weights: Vec::new(),
        }
    }
}

/// The metric in which the DRC feed-forward fits `B G ~ H` (issue 14 item 5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DrcMetric {
    /// The paper's `G = (B'B)^-1 B'H`: Euclidean in the plant's state coordinates (what it reaches
    /// depends on the realisation's scaling).
    #[default]
    State,
    /// `G = (B'WB)^-1 B'WH` with the observability Gramian `W` of the discrete plant: the output
    /// energy of the uncancelled `(H - B G) d`, the same in every coordinate system.
    Output,
}

/// Disturbance rejection control (section 2.6): RLS estimate of d fed forward.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrcSettings {
    /// Feed the RLS estimate forward (MPC+DRC) or not (repetitive MPC alone).
    pub enabled: bool,
    /// The metric of the feed-forward fit `B G ~ H` ([`DrcMetric`]).
    pub metric: DrcMetric,
    /// Forgetting factor lambda in (0, 1].
    pub lambda: f64,
    /// Initial covariance `P0 = p0 I`.
    pub p0: f64,
}

impl Default for DrcSettings {
    fn default() -> Self {
        DrcSettings {
            enabled: true,
            metric: DrcMetric::State,
            lambda: 0.7,
            p0: 1e6,
        }
    }
}

/// Everything `avc design --config MPC.toml` may set (every field optional).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignConfig {
    /// Sample time in seconds (the paper: 500 us).
    pub ts: f64,
    /// The internal model's modes ([`ModeSelection::parse`]): `first-mode` (default: the
    /// generator pair nearest the plant's first mode), `nearest:<Hz>,...`, `full`, `none`, or
    /// mode labels such as `osc103.86`.
    pub internal_model: String,
    /// Plant inputs that carry the disturbance (the columns of H); the others are actuators.
    pub disturbance_inputs: Vec<String>,
    /// MPC tuning.
    pub mpc: MpcSettings,
    /// Input constraints.
    pub constraints: ConstraintSettings,
    /// Kalman predictor tuning.
    pub observer: ObserverSettings,
    /// RLS disturbance feed-forward.
    pub drc: DrcSettings,
    /// What the MPC does while the actuators saturate (issue 7).
    pub saturation: SaturationSettings,
    /// The check of every measurement sample ([`crate::measurement`], issue 17), for the MPC
    /// and the baselines run beside it.
    pub measurement: MeasurementCheck,
}

impl Default for DesignConfig {
    fn default() -> Self {
        DesignConfig {
            ts: 500e-6,
            internal_model: "first-mode".to_string(),
            disturbance_inputs: vec!["shaker".to_string()],
            mpc: MpcSettings::default(),
            constraints: ConstraintSettings::default(),
            observer: ObserverSettings::default(),
            drc: DrcSettings::default(),
            saturation: SaturationSettings::default(),
            measurement: MeasurementCheck::default(),
        }
    }
}

/// Why the complete design failed.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// The plant model is unusable (domain, sample time, channel names).
    #[error("plant: {0}")]
    Plant(#[from] LtiError),
    /// The plant's sample time differs from the configured one.
    #[error("plant sample time {found} s differs from ts = {expected} s")]
    SampleTime { expected: f64, found: f64 },
    /// Internal model or augmented system.
    #[error("internal model: {0}")]
    InternalModel(#[from] InternalModelError),
    /// MPC synthesis.
    #[error("mpc: {0}")]
    Mpc(#[from] MpcDesignError),
    /// Constraint set.
    #[error("constraints: {0}")]
    Constraints(#[from] ConstraintError),
    /// Kalman predictor.
    #[error("kalman: {0}")]
    Kalman(#[from] KalmanError),
    /// Closed-loop analysis.
    #[error("closed loop: {0}")]
    Riccati(#[from] RiccatiError),
    /// A configuration value is out of range.
    #[error("config `{field}`: {problem}")]
    BadConfig {
        field: &'static str,
        problem: String,
    },
    /// The DRC feed-forward gain `(B^T W B)^-1 B^T W H` is not defined.
    #[error("DRC feed-forward: {0}")]
    FeedForward(#[from] RlsError),
    /// The output metric of the DRC fit needs a stable plant.
    #[error("DRC feed-forward: {0}")]
    Gramian(#[from] GramianError),
    /// A `[measurement]` setting is out of range.
    #[error("config `measurement`: {0}")]
    Measurement(#[from] MeasurementCheckError),
}

/// The discrete plant split into actuator and disturbance channels.
#[derive(Clone, Debug)]
pub struct DiscretePlant {
    /// `x(k+1) = A x + B u + H d`, `y = C x` with inputs = the actuators.
    pub sys: StateSpace,
    /// `H` (n x r).
    pub h: Mat<f64>,
    /// Names of the disturbance inputs.
    pub disturbance_inputs: Vec<String>,
}

impl DiscretePlant {
    /// ZOH-discretise a continuous plant (a discrete one must have sample time `ts`) and split
    /// its inputs into actuators and the named disturbance inputs.
    pub fn new(plant: &StateSpace, ts: f64, disturbance: &[String]) -> Result<Self, DesignError> {
        let d = match plant.domain() {
            Domain::Continuous => c2d(plant, ts, Method::Zoh)?,
            Domain::Discrete { ts: t } => {
                if (t - ts).abs() > 1e-12 * ts {
                    return Err(DesignError::SampleTime {
                        expected: ts,
                        found: t,
                    });
                }
                plant.clone()
            }
        };
        let outputs: Vec<&str> = d.outputs().iter().map(String::as_str).collect();
        let dist: Vec<&str> = disturbance.iter().map(String::as_str).collect();
        let act: Vec<&str> = d
            .inputs()
            .iter()
            .map(String::as_str)
            .filter(|n| !dist.contains(n))
            .collect();
        let h_sys = d.select(&dist, &outputs)?;
        let sys = d.select(&act, &outputs)?;
        if sys.ninputs() == 0 {
            return Err(DesignError::BadConfig {
                field: "disturbance_inputs",
                problem: "no actuator input left".to_string(),
            });
        }
        Ok(DiscretePlant {
            sys,
            h: h_sys.b().clone(),
            disturbance_inputs: disturbance.to_vec(),
        })
    }
}

/// The complete repetitive-MPC design.
#[derive(Clone, Debug)]
pub struct RepetitiveDesign {
    /// The configuration used.
    pub config: DesignConfig,
    /// Discrete plant and disturbance input matrix.
    pub plant: DiscretePlant,
    /// Augmented system (eq. 6) with its Gamma.
    pub aug: AugmentedSystem,
    /// Laguerre MPC.
    pub mpc: MpcDesign,
    /// Constraint rows.
    pub constraints: InputConstraints,
    /// `Qf`, `Rf`, `Pf0` of the Kalman predictor (eq. 8).
    pub kalman_tuning: KalmanTuning,
    /// Steady-state predictor gain `Kf = A P C^T (C P C^T + Rf)^-1` (n_aug x p).
    pub kalman_gain: Mat<f64>,
    /// Eigenvalues of `A_aug - Kf C_aug`, decreasing modulus.
    pub observer_eigenvalues: Vec<Complex64>,
    /// DRC feed-forward `G = (B^T W B)^-1 B^T W H` (`W = I`: the paper's, or the observability
    /// Gramian, [`DrcMetric`]); the controller adds `-G d_hat`.
    pub drc_gain: Mat<f64>,
    /// Spectral radius of the complete linear loop (plant + steady Kalman + `Gamma^-1` filter),
    /// see [`full_loop_radius`].
    pub full_loop_radius: f64,
    /// The models the design was made from, as given (stored in the design JSON so that
    /// [`crate::design_file::read_design`] can rebuild it).
    pub sources: DesignSources,
}

/// The inputs of a design: the plant (actuators and disturbance inputs) and the disturbance
/// generator, exactly as passed to [`RepetitiveDesign::new`].
#[derive(Clone, Debug)]
pub struct DesignSources {
    pub plant: StateSpace,
    pub disturbance: StateSpace,
}

impl RepetitiveDesign {
    /// Design everything from the plant (inputs: actuators and disturbance), the disturbance
    /// generator and the configuration.
    pub fn new(
        plant: &StateSpace,
        disturbance: &StateSpace,
        config: &DesignConfig,
    ) -> Result<Self, DesignError> {
        if !(config.ts.is_finite() && config.ts > 0.0) {
            return Err(DesignError::BadConfig {
                field: "ts",
                problem: format!("must be finite and > 0, found {}", config.ts),
            });
        }
        let o = &config.observer;
        if [o.qf_b, o.qf_i, o.pf0]
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
            || !(o.rf.is_finite() && o.rf > 0.0)
        {
            return Err(DesignError::BadConfig {
                field: "observer",
                problem: "qf_b, qf_i, pf0 must be >= 0 and rf > 0".to_string(),
            });
        }
        let d = &config.drc;
        if !(d.lambda > 0.0 && d.lambda <= 1.0 && d.p0.is_finite() && d.p0 > 0.0) {
            return Err(DesignError::BadConfig {
                field: "drc",
                problem: "lambda must lie in (0, 1] and p0 > 0".to_string(),
            });
        }
        let sat = &config.saturation;
        for (field, v) in [
            ("saturation.hold", sat.hold),
            ("saturation.patience", sat.patience),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(DesignError::BadConfig {
                    field,
                    problem: format!("must be finite and >= 0, found {v}"),
                });
            }
        }
        config.measurement.validate()?;
        let dp = DiscretePlant::new(plant, config.ts, &config.disturbance_inputs)?;
        let selection = match ModeSelection::parse(&config.internal_model)? {
            ModeSelection::FirstPlantMode => ModeSelection::Nearest(vec![first_mode_hz(&dp.sys)?]),
            s => s,
        };
        let gamma = InternalModel::from_generator(disturbance, config.ts, &selection)?;
        let aug = AugmentedSystem::new(&dp.sys, gamma)?;
        let mpc = MpcDesign::new(&aug, &config.mpc)?;
        let constraints = InputConstraints::new(&mpc, &aug.gamma, &config.constraints)?;
        let mut kalman_tuning =
            KalmanTuning::input_shaped(&aug.b, aug.noutputs(), o.qf_b, o.qf_i, o.rf, o.pf0);
        if o.mode_weights.iter().any(|v| *v != 0.0) {
            let modes = mode_projectors(dp.sys.a()).map_err(MpcDesignError::from)?;
            kalman_tuning.qf += process_noise(dp.sys.b(), &modes, &o.mode_weights, aug.nstates())
                .map_err(MpcDesignError::from)?;
        }
        let kf = steady_state(&aug.a, &aug.c, &kalman_tuning.qf, &kalman_tuning.rf)?;
        let kalman_gain = kf.gains.predictor;
        let observer_eigenvalues = kf.observer_poles;
        let drc_gain = match config.drc.metric {
            DrcMetric::State => FeedForward::new(dp.sys.b(), &dp.h)?,
            DrcMetric::Output => {
                let w = observability_gramian(dp.sys.a(), dp.sys.c())?;
                FeedForward::weighted(dp.sys.b(), &dp.h, &w)?
            }
        }
        .gain()
        .clone();
        let full_loop_radius = full_loop_radius(&mpc, &observer_eigenvalues, &aug.gamma);
        Ok(RepetitiveDesign {
            config: config.clone(),
            plant: dp,
            aug,
            mpc,
            constraints,
            kalman_tuning,
            kalman_gain,
            observer_eigenvalues,
            drc_gain,
            full_loop_radius,
            sources: DesignSources {
                plant: plant.clone(),
                disturbance: disturbance.clone(),
            },
        })
    }
}

/// The frequency (Hz) of the lowest oscillatory mode of a discrete plant.
fn first_mode_hz(plant: &StateSpace) -> Result<f64, DesignError> {
    plant
        .modes()?
        .iter()
        .filter(|m| !m.real && m.freq_hz > 0.0)
        .map(|m| m.freq_hz)
        .min_by(f64::total_cmp)
        .ok_or(DesignError::InternalModel(InternalModelError::NoPlantMode))
}

/// Spectral radius of the complete linear loop of [`full_loop_matrix`], from its factors: by
/// separation its `n + n_aug + m n_w` eigenvalues are those of `A_aug - B_aug K` and
/// `A_aug - Kf C_aug` (`n_aug` each) and the roots of Gamma (`(m - p) n_w` hidden modes,
/// uncontrollable from d and unobservable from y). Computing them this way avoids the
/// ill-conditioned eigenvalue problem of the 48-state loop matrix (full internal model).
pub fn full_loop_radius(mpc: &MpcDesign, observer: &[Complex64], gamma: &InternalModel) -> f64 {
    mpc.eigenvalues
        .iter()
        .chain(observer)
        .chain(&gamma.roots)
        .fold(0.0, |r, z| r.max(z.norm()))
}

/// The complete linear loop (no constraints, no DRC, steady Kalman gain) with the state
/// `[x (n); X_hat (n_aug); u(k-1); ...; u(k-n_w)]`:
/// `u_f = -K X_hat`, `u = u_f - sum alpha_i u(k-i)`, `x+ = A x + B u`,
/// `X_hat+ = A_aug X_hat + B_aug u_f + Kf (C x - C_aug X_hat)`.
pub fn full_loop_matrix(
    plant: &StateSpace,
    aug: &AugmentedSystem,
    k: &Mat<f64>,
    kf: &Mat<f64>,
) -> Mat<f64> {
    let (n, m) = (plant.nstates(), plant.ninputs());
    let na = aug.nstates();
    let nw = aug.gamma.order();
    let dim = n + na + nw * m;
    let mut t = Mat::<f64>::zeros(dim, dim);
    // u = U X_hat-part + sum over history; build the row map of u as a (m x dim) matrix
    let mut u = Mat::<f64>::zeros(m, dim);
    for i in 0..m {
        for j in 0..na {
            u[(i, n + j)] = -k[(i, j)];
        }
        for l in 1..=nw {
            u[(i, n + na + (l - 1) * m + i)] = -aug.gamma.coeffs[l];
        }
    }
    let bu = plant.b() * &u;
    let kfc = kf * plant.c();
    let akc = &aug.a - kf * &aug.c;
    let bk = &aug.b * k;
    for r in 0..n {
        for c in 0..n {
            t[(r, c)] = plant.a()[(r, c)];
        }
        for c in 0..dim {
            t[(r, c)] += bu[(r, c)];
        }
    }
    for r in 0..na {
        for c in 0..n {
            t[(n + r, c)] = kfc[(r, c)];
        }
        for c in 0..na {
            t[(n + r, n + c)] = akc[(r, c)] - bk[(r, c)];
        }
    }
    for i in 0..m {
        for c in 0..dim {
            t[(n + na + i, c)] = u[(i, c)];
        }
    }
    for l in 1..nw {
        for i in 0..m {
            t[(n + na + l * m + i, n + na + (l - 1) * m + i)] = 1.0;
        }
    }
    t
}

/// A model as a JSON value in the model file format (`ident::model_io`).
fn model_value(sys: &StateSpace) -> serde_json::Value {
    serde_json::from_str(&model_to_json(sys, None)).expect("model JSON parses")
}

/// `[re, im]` pairs.
fn pairs(z: &[Complex64]) -> Vec<[f64; 2]> {
    z.iter().map(|z| [z.re, z.im]).collect()
}

fn rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The design JSON (ARCHITECTURE.md "Design JSON"); matrices as row lists, eigenvalues as
/// `[re, im]` pairs.
#[derive(Serialize)]
struct DesignJson<'a> {
    format: &'static str,
    settings: &'a DesignConfig,
    ts: f64,
    inputs: &'a [String],
    outputs: &'a [String],
    disturbance_inputs: &'a [String],
    plant: PlantJson,
    gamma: GammaJson,
    augmented: AugJson,
    laguerre: Vec<LaguerreJson>,
    mpc: MpcJson,
    lqr: LqrJson,
    kalman: KalmanJson,
    constraints: ConstraintJson,
    drc: DrcJson,
    full_loop_spectral_radius: f64,
    sources: SourcesJson,
}
/// The models the design was made from, in the model JSON format.
#[derive(Serialize)]
struct SourcesJson {
    plant: serde_json::Value,
    disturbance: serde_json::Value,
}
#[derive(Serialize)]
struct PlantJson {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    h: Vec<Vec<f64>>,
}
#[derive(Serialize)]
struct GammaJson {
    modes: Vec<String>,
    coeffs: Vec<f64>,
    roots: Vec<[f64; 2]>,
}
#[derive(Serialize)]
struct AugJson {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    pbh_margin_controllability: f64,
    pbh_margin_observability: f64,
}
#[derive(Serialize)]
struct LaguerreJson {
    pole: f64,
    terms: usize,
}
#[derive(Serialize)]
struct MpcJson {
    decision_variables: usize,
    conventional_decision_variables: usize,
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
    omega: Vec<Vec<f64>>,
    psi: Vec<Vec<f64>>,
    k: Vec<Vec<f64>>,
    closed_loop_eigenvalues: Vec<[f64; 2]>,
    closed_loop_spectral_radius: f64,
    gain_error_vs_lqr: f64,
    eigenvalue_distance_vs_lqr: f64,
}
#[derive(Serialize)]
struct LqrJson {
    kind: &'static str,
    k: Vec<Vec<f64>>,
    closed_loop_eigenvalues: Vec<[f64; 2]>,
    p_inf: Vec<Vec<f64>>,
}
#[derive(Serialize)]
struct KalmanJson {
    qf: Vec<Vec<f64>>,
    rf: Vec<Vec<f64>>,
    pf0: f64,
    predictor_gain: Vec<Vec<f64>>,
    observer_eigenvalues: Vec<[f64; 2]>,
}
#[derive(Serialize)]
struct ConstraintJson {
    umax: Vec<f64>,
    horizon: usize,
    rate: Option<Vec<f64>>,
    m: Vec<Vec<f64>>,
    free_response: Vec<Vec<f64>>,
}
#[derive(Serialize)]
struct DrcJson {
    enabled: bool,
    lambda: f64,
    p0: f64,
    feed_forward_gain: Vec<Vec<f64>>,
}

impl RepetitiveDesign {
    /// The design JSON text (pretty-printed, deterministic).
    pub fn to_json(&self) -> String {
        let mpc = &self.mpc;
        let j = DesignJson {
            format: "avc-design-1",
            settings: &self.config,
            ts: self.config.ts,
            inputs: self.plant.sys.inputs(),
            outputs: self.plant.sys.outputs(),
            disturbance_inputs: &self.plant.disturbance_inputs,
            plant: PlantJson {
                a: rows(self.plant.sys.a()),
                b: rows(self.plant.sys.b()),
                c: rows(self.plant.sys.c()),
                h: rows(&self.plant.h),
            },
            gamma: GammaJson {
                modes: self.aug.gamma.modes.clone(),
                coeffs: self.aug.gamma.coeffs.clone(),
                roots: pairs(&self.aug.gamma.roots),
            },
            augmented: AugJson {
                a: rows(&self.aug.a),
                b: rows(&self.aug.b),
                c: rows(&self.aug.c),
                pbh_margin_controllability: self.aug.pbh_margins.0,
                pbh_margin_observability: self.aug.pbh_margins.1,
            },
            laguerre: mpc
                .networks
                .iter()
                .map(|l| LaguerreJson {
                    pole: l.pole(),
                    terms: l.terms(),
                })
                .collect(),
            mpc: MpcJson {
                decision_variables: mpc.decision_variables(),
                conventional_decision_variables: mpc.settings.horizon * self.aug.ninputs(),
                q: rows(&mpc.q),
                r: rows(&mpc.r),
                omega: rows(&mpc.omega),
                psi: rows(&mpc.psi),
                k: rows(&mpc.k),
                closed_loop_eigenvalues: pairs(&mpc.eigenvalues),
                closed_loop_spectral_radius: mpc.eigenvalues.first().map_or(0.0, |z| z.norm()),
                gain_error_vs_lqr: mpc.gain_error_vs_lqr(),
                eigenvalue_distance_vs_lqr: mpc.eigenvalue_distance_vs_lqr(),
            },
            lqr: LqrJson {
                kind: "gamma-LQR: dlqr(A_aug/gamma, B_aug/gamma, Qbar, Rbar)",
                k: rows(&mpc.gamma_lqr.k),
                closed_loop_eigenvalues: pairs(&mpc.lqr_eigenvalues),
                p_inf: rows(&mpc.gamma_lqr.p),
            },
            kalman: KalmanJson {
                qf: rows(&self.kalman_tuning.qf),
                rf: rows(&self.kalman_tuning.rf),
                pf0: self.config.observer.pf0,
                predictor_gain: rows(&self.kalman_gain),
                observer_eigenvalues: pairs(&self.observer_eigenvalues),
            },
            constraints: ConstraintJson {
                umax: self.constraints.umax.clone(),
                horizon: self.constraints.horizon,
                rate: self.constraints.rate.clone(),
                m: rows(&self.constraints.m),
                free_response: rows(&self.constraints.free),
            },
            drc: DrcJson {
                enabled: self.config.drc.enabled,
                lambda: self.config.drc.lambda,
                p0: self.config.drc.p0,
                feed_forward_gain: rows(&self.drc_gain),
            },
            full_loop_spectral_radius: self.full_loop_radius,
            sources: SourcesJson {
                plant: model_value(&self.sources.plant),
                disturbance: model_value(&self.sources.disturbance),
            },
        };
        let mut s = serde_json::to_string_pretty(&j).expect("design JSON serialises");
        s.push('\n');
        s
    }
}
