//! LQG baseline: steady-state Kalman filter + LQR on the output, with actuator saturation
//! (issue 7; MATLAB `kalman` + `lqry` + `lqgreg`).
//!
//! Plant (discrete, `D = 0`): `x(k+1) = A x + B u + G w`, `y = C x + v`, with the process noise
//! `w` (covariance `Qn`) entering through `G` (on the rig: the shaker disturbance, `G = H`) and
//! the measurement noise `v` (covariance `Rn`).
//!
//! - Regulator (`lqry`): `u = -K x_hat` minimising `sum y'Qy y + u'R u`, i.e. `dlqr(A, B, C'QyC, R)`;
//! - estimator (`kalman`): steady state of `(A, C, G Qn G', Rn)` (see [`crate::kalman`]);
//! - saturation: the command is clipped to `|u_i| <= u_max_i` before the actuators, and the
//!   observer is propagated with the clipped command (what the plant really receives), so the
//!   estimate stays consistent during saturation.
//!
//! [`EstimateForm`] chooses the state the regulator uses: `x_hat(k|k)` (MATLAB `lqgreg(...,
//! 'current')`, the default: the measurement of the same sample is used) or `x_hat(k|k-1)`
//! (`lqgreg` default, one sample of estimator delay, the form of the paper's eq. 8).
//!
//! Every sample goes through the measurement check ([`crate::measurement`]; the innovation
//! test on the estimator's steady innovation covariance): a rejected one is dropped (the
//! estimator predicts open loop), and the command is multiplied by the check's gain before the
//! clip, the observer propagated with the result.

use crate::check::{self, MatrixError};
use crate::controller::{Controller, Telemetry};
use crate::kalman::{self, GainSchedule, KalmanError, Observer, SteadyKalman};
use crate::measurement::{MeasurementCheck, MeasurementCheckError, MeasurementGuard};
use crate::riccati::{self, Lqr, RiccatiError};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// Why an LQG design cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqgError {
    /// A matrix argument is malformed.
    #[error("lqg: {0}")]
    Matrix(#[from] MatrixError),
    /// The plant must be a discrete-time model without feedthrough.
    #[error("lqg: the plant must be discrete time with D = 0 ({0})")]
    Plant(&'static str),
    /// A saturation limit is not finite and > 0.
    #[error("lqg: `u_max[{index}]` must be finite and > 0, found {value}")]
    Limit { index: usize, value: f64 },
    /// The regulator Riccati equation failed.
    #[error("lqg: regulator: {0}")]
    Regulator(#[from] RiccatiError),
    /// The estimator design failed.
    #[error("lqg: estimator: {0}")]
    Estimator(#[from] KalmanError),
    /// The measurement check's settings.
    #[error("lqg: {0}")]
    Measurement(#[from] MeasurementCheckError),
}

/// Which estimate the regulator uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EstimateForm {
    /// `u(k) = -K x_hat(k|k)` (uses `y(k)`).
    #[default]
    Current,
    /// `u(k) = -K x_hat(k|k-1)` (one-step predictor).
    Predicted,
}

/// Weights, noise covariances and limits of the LQG design.
#[derive(Clone, Debug)]
pub struct LqgSettings {
    /// Output weight `Qy` (p x p).
    pub output_weight: Mat<f64>,
    /// Input weight `R` (m x m, positive definite).
    pub input_weight: Mat<f64>,
    /// Process-noise covariance `Qn` (r x r) of the noise entering through `G`.
    pub process_noise: Mat<f64>,
    /// Measurement-noise covariance `Rn` (p x p, positive definite).
    pub measurement_noise: Mat<f64>,
    /// Saturation limits `u_max_i > 0` per input (volts at the actuators).
    pub u_max: Vec<f64>,
    /// State estimate used by the regulator.
    pub form: EstimateForm,
    /// The check of each measurement sample.
    pub measurement: MeasurementCheck,
}

/// The offline LQG design.
#[derive(Clone, Debug)]
pub struct LqgDesign {
    /// The regulator (`dlqr(A, B, C'QyC, R)`).
    pub regulator: Lqr,
    /// The steady-state estimator.
    pub estimator: SteadyKalman,
    /// Eigenvalues of the linear (unsaturated) closed loop: those of `A - B K` and of the
    /// estimator (separation principle), by decreasing modulus.
    pub closed_loop_poles: Vec<Complex64>,
}

/// The running LQG controller (allocation-free [`Controller::step`]).
#[derive(Clone, Debug)]
pub struct Lqg {
    design: LqgDesign,
    ts: f64,
    form: EstimateForm,
    u_max: Vec<f64>,
    k: DMatrix<f64>,
    observer: Observer,
    guard: MeasurementGuard,
    u: DVector<f64>,
}

impl Lqg {
    /// Design for `plant` (discrete, `D = 0`) with process noise through `noise_input` = `G`
    /// (n x r).
    pub fn new(
        plant: &StateSpace,
        noise_input: &Mat<f64>,
        settings: &LqgSettings,
    ) -> Result<Self, LqgError> {
        let ts = match plant.domain() {
            Domain::Discrete { ts } => ts,
            Domain::Continuous => return Err(LqgError::Plant("continuous-time model given")),
        };
        if plant.d().norm_max() != 0.0 {
            return Err(LqgError::Plant("nonzero feedthrough D"));
        }
        let (a, b, c) = (plant.a(), plant.b(), plant.c());
        let (n, m, p) = (plant.nstates(), plant.ninputs(), plant.noutputs());
        let r = noise_input.ncols();
        check::shape("noise_input", noise_input, n, r)?;
        check::shape("output_weight", &settings.output_weight, p, p)?;
        check::shape("input_weight", &settings.input_weight, m, m)?;
        check::shape("process_noise", &settings.process_noise, r, r)?;
        check::shape("measurement_noise", &settings.measurement_noise, p, p)?;
        check::length("u_max", &settings.u_max, m)?;
        for (index, &value) in settings.u_max.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(LqgError::Limit { index, value });
            }
        }
        let q = c.transpose() * &settings.output_weight * c;
        let q = check::symmetrised(&q);
        let regulator = riccati::dlqr(a, b, &q, &settings.input_weight)?;
        let qf =
            check::symmetrised(&(noise_input * &settings.process_noise * noise_input.transpose()));
        let estimator = kalman::steady_state(a, c, &qf, &settings.measurement_noise)?;
        let mut closed_loop_poles = regulator.closed_loop_poles.clone();
        closed_loop_poles.extend(estimator.observer_poles.iter().copied());
        let closed_loop_poles = sort_by_modulus(closed_loop_poles);
        let observer = Observer::new(a, b, c, &GainSchedule::steady(&estimator))?;
        let guard = MeasurementGuard::new(
            &settings.measurement,
            ts,
            p,
            Some(&estimator.innovation_sd()),
        )?;
        let k = kalman::to_na(&regulator.k);
        Ok(Self {
            design: LqgDesign {
                regulator,
                estimator,
                closed_loop_poles,
            },
            ts,
            form: settings.form,
            u_max: settings.u_max.clone(),
            k,
            observer,
            guard,
            u: DVector::zeros(m),
        })
    }

    /// The offline design (gains, covariances, poles).
    pub fn design(&self) -> &LqgDesign {
        &self.design
    }
}

fn sort_by_modulus(mut v: Vec<Complex64>) -> Vec<Complex64> {
    v.sort_by(|x, y| {
        (y.norm(), y.re, y.im)
            .partial_cmp(&(x.norm(), x.re, x.im))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    v
}

impl Controller for Lqg {
    fn noutputs(&self) -> usize {
        self.observer.noutputs()
    }

    fn ninputs(&self) -> usize {
        self.u.len()
    }

    fn ts(&self) -> f64 {
        self.ts
    }

    fn reset(&mut self) {
        self.observer.reset();
        self.guard.reset();
        self.u.fill(0.0);
    }

    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        let (_, gain) = self.guard.observe(y, &mut self.observer);
        let x = match self.form {
            EstimateForm::Current => self.observer.filtered(),
            EstimateForm::Predicted => self.observer.predicted(),
        };
        for (i, ui) in self.u.iter_mut().enumerate() {
            let v: f64 = -(0..x.len()).map(|j| self.k[(i, j)] * x[j]).sum::<f64>();
            *ui = MeasurementGuard::finite(gain * v).clamp(-self.u_max[i], self.u_max[i]);
        }
        self.observer.propagate(self.u.as_slice());
        u.copy_from_slice(self.u.as_slice());
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            output_error: self.guard.output_error(&self.observer),
            disturbance_estimate: None,
        }
    }
}

/// The linear (unsaturated) LQG loop as one 2n-state matrix acting on
/// `[x(k); x_hat(k|k-1)]` (no noise): for analysis, and to check the separation principle
/// behind [`LqgDesign::closed_loop_poles`].
pub fn closed_loop_matrix(plant: &StateSpace, design: &LqgDesign, form: EstimateForm) -> Mat<f64> {
    let (a, b, c) = (plant.a(), plant.b(), plant.c());
    let n = a.nrows();
    let k = &design.regulator.k;
    let kp = &design.estimator.gains.predictor;
    let kf = &design.estimator.gains.filter;
    // u = -K (x_hat + F (y - C x_hat)) with F = Kf (current) or 0 (predicted).
    let f = match form {
        EstimateForm::Current => kf.clone(),
        EstimateForm::Predicted => Mat::zeros(n, c.nrows()),
    };
    let eye = Mat::<f64>::identity(n, n);
    let ux = -(k * &f * c); // d u / d x
    let uxh = -(k * (&eye - &f * c)); // d u / d x_hat
    let top_left = a + b * &ux;
    let top_right = b * &uxh;
    let bottom_left = kp * c + b * &ux;
    let bottom_right = a - kp * c + b * &uxh;
    Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => top_left[(i, j)],
        (true, false) => top_right[(i, j - n)],
        (false, true) => bottom_left[(i - n, j)],
        (false, false) => bottom_right[(i - n, j - n)],
    })
}
