//! Saturation handling of the repetitive MPC (issue 7): the open-loop rollout fallback.
//!
//! Once the disturbance needs more than the available voltage, the paper's repetitive MPC (first
//! move constrained, future moves assumed free) locks into a full-voltage 16 Hz oscillation that
//! outlasts the disturbance (REFERENCE §7, §10.4; `control/INTERPRETATION.md` item 21). The
//! fallback used instead while the actuators saturate is the *rollout* of the open loop
//! (Bertsekas, *Dynamic Programming and Optimal Control*, vol. 1, section 6.4): with the stage
//! cost `q y'y + u'R u` and the open loop `u = 0` as base policy, whose cost-to-go is `x'Px` with
//! `P = q C'C + A'PA` (the plant is stable), the command is the one-step look-ahead
//!
//! ```text
//! u(k) = argmin_{|u_i| <= u_i0}  u'Ru + (A x + B u)' P (A x + B u),     x = x_hat(k|k),
//! ```
//!
//! a box QP in `m` variables (Hildreth). Policy improvement gives `J_rollout(x) <= x'Px =
//! J_open(x)` for every state once the disturbance is over: the fallback can never do worse than
//! the open loop, whatever the overload did before, and it keeps the limit by construction.
//! `x_hat` comes from a Kalman predictor of the plant alone (`Qf = qf_b [B H][B H]' + qf_i I`,
//! `Rf = rf I`, the observer settings of the design) that is fed the applied input at every
//! step, also while the MPC is in charge, so the hand-over is bumpless both ways.

use crate::kalman::{steady_state, GainSchedule, KalmanError, KalmanTuning, Observer};
use crate::qp::{Hildreth, HildrethSettings, QpError};
use faer::Mat;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How the repetitive MPC handles actuator saturation (`[saturation] handling` in the design
/// configuration).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SaturationHandling {
    /// The paper as printed: the QP constrains the first move, nothing else (limit cycle under
    /// overload, REFERENCE §10.4).
    Paper,
    /// Hand over to the open-loop rollout ([`RolloutFallback`]) once the MPC's move has violated
    /// a constraint in `patience` seconds' worth of steps more than it stayed within (a brief
    /// saturation is left to the MPC), back to the MPC after `hold` seconds without violation.
    Rollout,
}

/// `[saturation]` of the design configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SaturationSettings {
    /// Paper or rollout fallback.
    pub handling: SaturationHandling,
    /// Seconds the MPC's move must stay within the limits before the MPC takes over again.
    pub hold: f64,
    /// Net seconds of constraint violation (violating steps minus calm steps, floored at 0)
    /// before the fallback takes over.
    pub patience: f64,
}

impl Default for SaturationSettings {
    /// Rollout fallback, 0.5 s hold (8 periods of the 16 Hz mode), 10 ms patience.
    fn default() -> Self {
        SaturationSettings {
            handling: SaturationHandling::Rollout,
            hold: 0.5,
            patience: 0.01,
        }
    }
}

/// Why the fallback cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum RolloutError {
    /// The plant is not stable, so the open loop has no finite cost-to-go.
    #[error("the open-loop cost-to-go diverges (plant not stable, spectral radius >= 1)")]
    UnstablePlant,
    /// The plant observer.
    #[error("plant observer: {0}")]
    Kalman(#[from] KalmanError),
    /// The box QP.
    #[error("box QP: {0}")]
    Qp(#[from] QpError),
}

/// `P = Q + A'PA` by doubling (`P <- P + A_k' P A_k`, `A_k <- A_k^2`); `None` if it diverges.
fn open_loop_cost_to_go(a: &Mat<f64>, q: &Mat<f64>) -> Option<Mat<f64>> {
    let mut p = q.clone();
    let mut ak = a.clone();
    for _ in 0..64 {
        let inc = ak.transpose() * &p * &ak;
        p += &inc;
        if !(p.norm_max().is_finite()) {
            return None;
        }
        if inc.norm_max() <= 1e-15 * p.norm_max() {
            return Some(Mat::from_fn(p.nrows(), p.ncols(), |i, j| {
                0.5 * (p[(i, j)] + p[(j, i)])
            }));
        }
        ak = &ak * &ak;
    }
    None
}

/// The open-loop rollout controller of the plant (allocation-free online part).
pub struct RolloutFallback {
    observer: Observer,
    /// `B'PA` (m x n).
    g: DMatrix<f64>,
    qp: Hildreth,
    f: DVector<f64>,
    b: Vec<f64>,
    u: Vec<f64>,
}

impl RolloutFallback {
    /// Build it for the discrete plant `(A, B, C)` with disturbance input `H`, output weight `q`,
    /// input weight `r I`, limits `umax` and the observer settings `(qf_b, qf_i, rf)`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        a: &Mat<f64>,
        b: &Mat<f64>,
        c: &Mat<f64>,
        h: &Mat<f64>,
        q: f64,
        r: f64,
        umax: &[f64],
        observer: (f64, f64, f64),
    ) -> Result<Self, RolloutError> {
        let (n, m) = (a.nrows(), b.ncols());
        let qy = c.transpose() * c * faer::Scale(q);
        let p = open_loop_cost_to_go(a, &qy).ok_or(RolloutError::UnstablePlant)?;
        let e = b.transpose() * &p * b + Mat::<f64>::identity(m, m) * faer::Scale(r);
        let g = b.transpose() * &p * a;
        let mut box_rows = Mat::<f64>::zeros(2 * m, m);
        for i in 0..m {
            box_rows[(i, i)] = 1.0;
            box_rows[(m + i, i)] = -1.0;
        }
        let qp = Hildreth::new(&e, &box_rows, HildrethSettings::default())?;
        let bh = Mat::from_fn(n, m + h.ncols(), |i, j| {
            if j < m {
                b[(i, j)]
            } else {
                h[(i, j - m)]
            }
        });
        let (qf_b, qf_i, rf) = observer;
        let tuning = KalmanTuning::input_shaped(&bh, c.nrows(), qf_b, qf_i, rf, 1.0);
        let kf = steady_state(a, c, &tuning.qf, &tuning.rf)?;
        let observer = Observer::new(a, b, c, &GainSchedule::steady(&kf))?;
        let mut bounds = umax.to_vec();
        bounds.extend_from_slice(umax);
        Ok(RolloutFallback {
            observer,
            g: DMatrix::from_fn(m, n, |i, j| g[(i, j)]),
            qp,
            f: DVector::zeros(m),
            b: bounds,
            u: vec![0.0; m],
        })
    }

    /// Back to the initial state.
    pub fn reset(&mut self) {
        self.observer.reset();
        self.qp.reset();
        self.u.fill(0.0);
    }

    /// Take `y(k)` (the estimator's measurement update; cheap, run at every step).
    pub fn measure(&mut self, y: &[f64]) {
        self.observer.measure(y);
    }

    /// The rollout command for the last measured `y(k)` (solves the box QP).
    pub fn command(&mut self) -> &[f64] {
        let x = self.observer.filtered();
        for i in 0..self.f.len() {
            self.f[i] = (0..x.len()).map(|j| self.g[(i, j)] * x[j]).sum();
        }
        match self.qp.solve(self.f.as_slice(), &self.b) {
            Ok(sol) => self.u.copy_from_slice(&sol.x),
            // non-finite data (a diverged loop): the open loop itself
            Err(_) => self.u.fill(0.0),
        }
        &self.u
    }

    /// Finish the period with the input really applied (by this controller or another one).
    pub fn applied(&mut self, u: &[f64]) {
        self.observer.propagate(u);
    }
}
