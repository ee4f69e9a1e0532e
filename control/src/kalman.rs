//! The Kalman filter of the paper's eq. (8): time-varying gains from `Pf0`, their steady state,
//! and an allocation-free online observer.
//!
//! Model: `X(k+1) = A X(k) + B u(k) + w(k)`, `y(k) = C X(k) + v(k)` with `E[w w'] = Qf`,
//! `E[v v'] = Rf`. With `P(k)` the covariance of the one-step prediction error
//! `X(k) - X_hat(k|k-1)` and `S(k) = C P(k) C' + Rf` (innovation covariance), two gains are named:
//!
//! - **predictor gain** `Kp(k) = A P(k) C' S(k)^-1` (the paper's `K_f(k)`, eq. 8):
//!   `X_hat(k+1|k) = A X_hat(k|k-1) + B u(k) + Kp(k) (y(k) - C X_hat(k|k-1))`;
//! - **filter gain** `Kf(k) = P(k) C' S(k)^-1` (measurement update, MATLAB `kalman`'s `M`):
//!   `X_hat(k|k) = X_hat(k|k-1) + Kf(k) (y(k) - C X_hat(k|k-1))`, and `Kp = A Kf`.
//!
//! Covariance recursion (REFERENCE.md section 9 item 9, the consistent reading of eq. 8):
//! `P(k+1) = (A - Kp(k) C) P(k) A' + Qf`, `P(0) = Pf0`. The paper prints
//! `A (I - K C) P A'` with the predictor gain, which applies `A` twice; that form belongs to the
//! filter gain, `A (I - Kf C) P A' = (A - Kp C) P A'`, so both readings agree once the gain is
//! named correctly. The steady state solves the dual DARE
//! `P = A P A' - A P C' (C P C' + Rf)^-1 C P A' + Qf`.

use crate::check::{self, MatrixError};
use crate::riccati::{self, eigenvalues_by_modulus, RiccatiError};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// Why a Kalman design or observer cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KalmanError {
    /// A matrix argument is malformed.
    #[error("kalman: {0}")]
    Matrix(#[from] MatrixError),
    /// A covariance (`qf`, `rf`, `p0`, or the innovation covariance) is not symmetric positive
    /// (semi)definite as required.
    #[error("kalman: `{0}` is not symmetric positive definite")]
    NotPositiveDefinite(&'static str),
    /// The steady-state Riccati equation failed (e.g. `(C, A)` not detectable).
    #[error("kalman: steady state: {0}")]
    Riccati(#[from] RiccatiError),
    /// The time-varying gains did not reach the steady gain within the step limit.
    #[error(
        "kalman: time-varying gain still {rel_error:e} (relative) from the steady gain after \
         {steps} steps"
    )]
    NotConverged { steps: usize, rel_error: f64 },
}

/// The noise covariances and initial covariance of eq. (8).
#[derive(Clone, Debug)]
pub struct KalmanTuning {
    /// Process-noise covariance `Qf` (n x n, symmetric positive semidefinite).
    pub qf: Mat<f64>,
    /// Measurement-noise covariance `Rf` (p x p, symmetric positive definite).
    pub rf: Mat<f64>,
    /// Initial prediction-error covariance `Pf0` (n x n, symmetric positive definite).
    pub p0: Mat<f64>,
}

impl KalmanTuning {
    /// The paper's tuning (Section 4): `Qf = qf_b B B' + qf_i I`, `Rf = rf I_p`, `Pf0 = pf0 I`,
    /// with `(qf_b, qf_i, rf, pf0) = (4.9e-9, 1e-9, 2e-4, 1e-4)` in the paper.
    pub fn input_shaped(b: &Mat<f64>, p: usize, qf_b: f64, qf_i: f64, rf: f64, pf0: f64) -> Self {
        let n = b.nrows();
        let qf =
            b * b.transpose() * faer::Scale(qf_b) + Mat::<f64>::identity(n, n) * faer::Scale(qf_i);
        Self {
            qf,
            rf: Mat::<f64>::identity(p, p) * faer::Scale(rf),
            p0: Mat::<f64>::identity(n, n) * faer::Scale(pf0),
        }
    }

    /// [`KalmanTuning::input_shaped`] with the paper's numbers (Section 4).
    pub fn paper(b_aug: &Mat<f64>, p: usize) -> Self {
        Self::input_shaped(b_aug, p, 4.9e-9, 1e-9, 2e-4, 1e-4)
    }
}

/// The gains for one covariance `P`: `S = C P C' + Rf`, `Kf = P C' S^-1`, `Kp = A Kf`.
#[derive(Clone, Debug)]
pub struct KalmanGains {
    /// Predictor gain `A P C' S^-1` (n x p): the paper's `K_f`.
    pub predictor: Mat<f64>,
    /// Filter (measurement-update) gain `P C' S^-1` (n x p).
    pub filter: Mat<f64>,
}

/// The steady-state filter.
#[derive(Clone, Debug)]
pub struct SteadyKalman {
    /// Steady prediction-error covariance `P` (solution of the dual DARE).
    pub p: Mat<f64>,
    /// Steady gains.
    pub gains: KalmanGains,
    /// Innovation covariance `C P C' + Rf`.
    pub innovation_covariance: Mat<f64>,
    /// Observer poles: eigenvalues of `A - Kp C`, by decreasing modulus.
    pub observer_poles: Vec<Complex64>,
}

/// The steady-state Kalman filter of `(A, C, Qf, Rf)` (the dual DARE; MATLAB `kalman`/`dlqe`).
pub fn steady_state(
    a: &Mat<f64>,
    c: &Mat<f64>,
    qf: &Mat<f64>,
    rf: &Mat<f64>,
) -> Result<SteadyKalman, KalmanError> {
    check_model(a, c, qf, rf)?;
    let sol = riccati::dare(&a.transpose().to_owned(), &c.transpose().to_owned(), qf, rf)?;
    let (gains, innovation_covariance) = gains_for(a, c, rf, &sol.p)?;
    let observer_poles = eigenvalues_by_modulus(&(a - &gains.predictor * c))?;
    Ok(SteadyKalman {
        p: sol.p,
        gains,
        innovation_covariance,
        observer_poles,
    })
}

/// The covariance recursion of eq. (8) from `Pf0`, one step per call (offline).
#[derive(Clone, Debug)]
pub struct CovarianceRecursion {
    a: Mat<f64>,
    c: Mat<f64>,
    qf: Mat<f64>,
    rf: Mat<f64>,
    p: Mat<f64>,
    k: usize,
}

impl CovarianceRecursion {
    /// Start at `P(0) = tuning.p0`.
    pub fn new(a: &Mat<f64>, c: &Mat<f64>, tuning: &KalmanTuning) -> Result<Self, KalmanError> {
        check_model(a, c, &tuning.qf, &tuning.rf)?;
        check::shape("p0", &tuning.p0, a.nrows(), a.nrows())?;
        if tuning.p0.llt(Side::Lower).is_err() || check::relative_asymmetry(&tuning.p0) > 1e-12 {
            return Err(KalmanError::NotPositiveDefinite("p0"));
        }
        Ok(Self {
            a: a.clone(),
            c: c.clone(),
            qf: tuning.qf.clone(),
            rf: tuning.rf.clone(),
            p: tuning.p0.clone(),
            k: 0,
        })
    }

    /// The step index `k` of the covariance [`CovarianceRecursion::covariance`] holds.
    pub fn step_index(&self) -> usize {
        self.k
    }

    /// `P(k)`.
    pub fn covariance(&self) -> &Mat<f64> {
        &self.p
    }

    /// The gains at `P(k)`, then `P(k+1) = (A - Kp(k) C) P(k) A' + Qf` and `k += 1`.
    pub fn advance(&mut self) -> Result<KalmanGains, KalmanError> {
        let (gains, _) = gains_for(&self.a, &self.c, &self.rf, &self.p)?;
        let next = (&self.a - &gains.predictor * &self.c) * &self.p * self.a.transpose() + &self.qf;
        self.p = check::symmetrised(&next);
        self.k += 1;
        Ok(gains)
    }
}

/// Gains for every step `k`: `gains[k]` for `k < len - 1`, the last entry (the steady gains)
/// from then on. Computed offline ("the gain matrix K_f(.) can be computed offline and stored",
/// paper Section 2.2) so the observer's online step only multiplies.
#[derive(Clone, Debug)]
pub struct GainSchedule {
    gains: Vec<KalmanGains>,
}

impl GainSchedule {
    /// The constant steady-state gains.
    pub fn steady(steady: &SteadyKalman) -> Self {
        Self {
            gains: vec![steady.gains.clone()],
        }
    }

    /// The time-varying gains of eq. (8) from `Pf0` until the predictor gain is within
    /// `rel_tol` (Frobenius, relative) of the steady predictor gain, which then holds for all
    /// later steps. `max_steps` bounds the table; not reaching `rel_tol` is an error.
    pub fn time_varying(
        a: &Mat<f64>,
        c: &Mat<f64>,
        tuning: &KalmanTuning,
        rel_tol: f64,
        max_steps: usize,
    ) -> Result<Self, KalmanError> {
        let steady = steady_state(a, c, &tuning.qf, &tuning.rf)?;
        let mut rec = CovarianceRecursion::new(a, c, tuning)?;
        let scale = steady.gains.predictor.norm_l2();
        let mut gains = Vec::new();
        let mut rel_error = f64::INFINITY;
        while gains.len() < max_steps {
            let g = rec.advance()?;
            rel_error = (&g.predictor - &steady.gains.predictor).norm_l2() / scale;
            if rel_error <= rel_tol {
                gains.push(steady.gains);
                return Ok(Self { gains });
            }
            gains.push(g);
        }
        Err(KalmanError::NotConverged {
            steps: max_steps,
            rel_error,
        })
    }

    /// The gains used at step `k` (0-based).
    pub fn at(&self, k: usize) -> &KalmanGains {
        &self.gains[k.min(self.gains.len() - 1)]
    }

    /// Number of stored entries (the last one is the steady state).
    pub fn len(&self) -> usize {
        self.gains.len()
    }

    /// Always false: a schedule holds at least the steady gains.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The online Kalman observer (allocation-free after construction).
///
/// Per control period: [`Observer::measure`] with `y(k)` (innovation and `X_hat(k|k)`), read
/// [`Observer::predicted`] (`X_hat(k|k-1)`, what eq. 8's MPC uses) or [`Observer::filtered`]
/// (`X_hat(k|k)`), compute the input, then [`Observer::propagate`] with the input actually
/// applied to the model's input channel: `X_hat(k+1|k) = A X_hat(k|k-1) + B u(k) + Kp(k) e(k)`.
/// `X_hat(0|-1) = 0` (eq. 8).
#[derive(Clone, Debug)]
pub struct Observer {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    predictor: Vec<DMatrix<f64>>,
    filter: Vec<DMatrix<f64>>,
    k: usize,
    predicted: DVector<f64>,
    filtered: DVector<f64>,
    innovation: DVector<f64>,
    next: DVector<f64>,
}

impl Observer {
    /// An observer for `X(k+1) = A X + B u`, `y = C X` with the given gain schedule.
    pub fn new(
        a: &Mat<f64>,
        b: &Mat<f64>,
        c: &Mat<f64>,
        schedule: &GainSchedule,
    ) -> Result<Self, KalmanError> {
        let n = a.nrows();
        let p = c.nrows();
        check::shape("a", a, n, n)?;
        check::shape("b", b, n, b.ncols())?;
        check::shape("c", c, p, n)?;
        check::shape("gain", &schedule.at(0).predictor, n, p)?;
        Ok(Self {
            a: to_na(a),
            b: to_na(b),
            c: to_na(c),
            predictor: schedule.gains.iter().map(|g| to_na(&g.predictor)).collect(),
            filter: schedule.gains.iter().map(|g| to_na(&g.filter)).collect(),
            k: 0,
            predicted: DVector::zeros(n),
            filtered: DVector::zeros(n),
            innovation: DVector::zeros(p),
            next: DVector::zeros(n),
        })
    }

    /// State dimension.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }

    /// Number of model inputs `u` taken by [`Observer::propagate`].
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of measured outputs taken by [`Observer::measure`].
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }

    /// Back to `X_hat(0|-1) = 0` and the first gain of the schedule.
    pub fn reset(&mut self) {
        self.k = 0;
        self.predicted.fill(0.0);
        self.filtered.fill(0.0);
        self.innovation.fill(0.0);
    }

    /// Take `y(k)`: innovation `e = y - C X_hat(k|k-1)`, `X_hat(k|k) = X_hat(k|k-1) + Kf(k) e`.
    /// `y` must have [`Observer::noutputs`] entries (checked with a debug assertion).
    pub fn measure(&mut self, y: &[f64]) {
        debug_assert_eq!(y.len(), self.innovation.len());
        self.innovation.copy_from_slice(y);
        self.innovation.gemv(-1.0, &self.c, &self.predicted, 1.0);
        let kf = &self.filter[self.k.min(self.filter.len() - 1)];
        self.filtered.copy_from(&self.predicted);
        self.filtered.gemv(1.0, kf, &self.innovation, 1.0);
    }

    /// Drop the sample of the last [`Observer::measure`] (rejected by the measurement check,
    /// [`crate::measurement`]): zero innovation, `X_hat(k|k) = X_hat(k|k-1)`, so the next
    /// [`Observer::propagate`] predicts open loop and nothing of the sample enters the state.
    pub fn discard_measurement(&mut self) {
        self.innovation.fill(0.0);
        self.filtered.copy_from(&self.predicted);
    }

    /// `X_hat(k+1|k) = A X_hat(k|k-1) + B u(k) + Kp(k) e(k)`, then `k += 1`. `u` must have
    /// [`Observer::ninputs`] entries.
    pub fn propagate(&mut self, u: &[f64]) {
        debug_assert_eq!(u.len(), self.b.ncols());
        let kp = &self.predictor[self.k.min(self.predictor.len() - 1)];
        self.next.gemv(1.0, &self.a, &self.predicted, 0.0);
        for (j, &uj) in u.iter().enumerate() {
            self.next.axpy(uj, &self.b.column(j), 1.0);
        }
        self.next.gemv(1.0, kp, &self.innovation, 1.0);
        std::mem::swap(&mut self.predicted, &mut self.next);
        self.k = self.k.saturating_add(1);
    }

    /// `X_hat(k|k-1)`.
    pub fn predicted(&self) -> &[f64] {
        self.predicted.as_slice()
    }

    /// `X_hat(k|k)` (valid after [`Observer::measure`]).
    pub fn filtered(&self) -> &[f64] {
        self.filtered.as_slice()
    }

    /// The innovation `y(k) - C X_hat(k|k-1)` of the last [`Observer::measure`].
    pub fn innovation(&self) -> &[f64] {
        self.innovation.as_slice()
    }
}

impl SteadyKalman {
    /// `sqrt(S_ii)`: the standard deviation of each output's innovation in steady state.
    pub fn innovation_sd(&self) -> Vec<f64> {
        let s = &self.innovation_covariance;
        (0..s.nrows()).map(|i| s[(i, i)].max(0.0).sqrt()).collect()
    }
}

/// A faer matrix as an nalgebra one (column-major copy).
pub(crate) fn to_na(m: &Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn gains_for(
    a: &Mat<f64>,
    c: &Mat<f64>,
    rf: &Mat<f64>,
    p: &Mat<f64>,
) -> Result<(KalmanGains, Mat<f64>), KalmanError> {
    let pct = p * c.transpose();
    let s = c * &pct + rf;
    let s = check::symmetrised(&s);
    let llt = s
        .llt(Side::Lower)
        .map_err(|_| KalmanError::NotPositiveDefinite("innovation covariance"))?;
    // Kf = P C' S^-1 = (S^-1 C P)'.
    let filter = llt.solve(pct.transpose()).transpose().to_owned();
    let predictor = a * &filter;
    Ok((KalmanGains { predictor, filter }, s))
}

fn check_model(
    a: &Mat<f64>,
    c: &Mat<f64>,
    qf: &Mat<f64>,
    rf: &Mat<f64>,
) -> Result<(), KalmanError> {
    let n = a.nrows();
    let p = c.nrows();
    check::shape("a", a, n, n)?;
    check::shape("c", c, p, n)?;
    check::shape("qf", qf, n, n)?;
    check::shape("rf", rf, p, p)?;
    for (field, m) in [("a", a), ("c", c), ("qf", qf), ("rf", rf)] {
        check::finite(field, m)?;
    }
    if rf.llt(Side::Lower).is_err() || check::relative_asymmetry(rf) > 1e-12 {
        return Err(KalmanError::NotPositiveDefinite("rf"));
    }
    Ok(())
}
