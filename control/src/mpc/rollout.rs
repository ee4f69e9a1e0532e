//! Saturation handling of the repetitive MPC (issue 7): the open-loop rollout fallback.
//!
//! Once the disturbance needs more than the available voltage, the paper's repetitive MPC (first
//! move constrained, future moves assumed free) locks into a full-voltage 16 Hz oscillation that
//! outlasts the disturbance (REFERENCE §7, §10.4; `control/INTERPRETATION.md` item 21). The
//! fallback used instead while the actuators saturate is the *rollout* of the open loop
//! (Bertsekas, *Dynamic Programming and Optimal Control*, vol. 1, section 6.4): with the stage
//! cost `y'y + rho u'u` and the open loop `u = 0` as base policy, whose cost-to-go is `x'Px` with
//! `P = C'C + A'PA` (the plant is stable), the command is the one-step look-ahead
//!
//! ```text
//! u(k) = argmin_{|u_i| <= u_i0}  rho u'u + (A x + B u)' P (A x + B u),     x = x_hat(k|k),
//! ```
//!
//! a box QP in `m` variables (Hildreth). Policy improvement gives `J_rollout(x) <= x'Px =
//! J_open(x)` for every state once the disturbance is over: the fallback can never do worse than
//! the open loop, whatever the overload did before, and it keeps the limit by construction.
//!
//! The fallback acts only in an overload, so both its free parameters are set by the *overload
//! force* `F_o`: the smallest amplitude of a sinusoidal disturbance at a root `z_o` of `Gamma`
//! (the frequencies the MPC cancels) whose cancellation at the output takes the whole limit,
//! `F_o = min_roots sum_i u_i0 |G_yu_i(z)| / |G_yd(z)|` (column 2-norms over the outputs), from
//! the design model:
//! - the input weight `rho` is the one at which the rollout's linear loop `u = -K x`, driven at
//!   the root by `F_o`, uses [`LINEAR_SHARE`] (90 %) of the limit: below the overload it acts
//!   almost like the cancelling input, above it it saturates (a weaker loop, e.g. one that
//!   merely reaches the limit on the open loop's steady state, gave 0.70 x the open loop's RMS
//!   in the rig's saturation event instead of 0.45; `rho -> 0` chatters on the sensor noise at
//!   full voltage);
//! - the plant observer `x_hat` (a steady Kalman predictor of the plant alone) takes
//!   `Qf = qf_b [B H][B H]' + qf_i I + sigma^2 h h'`, `Rf = rf I`: the design's observer settings
//!   plus the overload as white process noise through the disturbance column `h`, with the
//!   variance that puts the sinusoid's power `F_o^2 / 2` into the half-power band of the plant
//!   mode it excites, `sigma^2 = F_o^2 pi / (4 zeta omega ts)` (about 1800 F_o^2 on the rig).
//!   Without that term the plant-only observer, unlike the MPC's augmented one, has no internal
//!   model of the disturbance and hardly sees it, and the fallback acts on an estimate near
//!   zero (rig saturation event: output RMS 1.004 x the open loop, against 0.389 with it).
//!
//! The observer is fed the applied input at every step, also while the MPC is in charge, so the
//! hand-over is bumpless both ways.

use crate::internal_model::InternalModel;
use crate::kalman::{steady_state, GainSchedule, KalmanError, KalmanTuning, Observer};
use crate::qp::{Hildreth, HildrethSettings, QpError};
use avc_ident::freqresp::Resolvent;
use avc_ident::lti::{Domain, StateSpace};
use faer::linalg::solvers::Solve;
use faer::Mat;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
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
    /// Seconds the MPC's move must stay within the limits before the MPC takes over again
    /// (doubled on each re-entry within one hold, at most 16 x; `controller` module docs).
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
    /// No root of Gamma gives a finite overload force (the disturbance does not reach the
    /// output there, or the inputs cannot act on it).
    #[error("no root of Gamma gives a finite overload force (|G_yd| = 0 or a pole on the root)")]
    NoOverload,
}

/// `[B H]`: the control and the disturbance inputs side by side.
fn input_matrix(b: &Mat<f64>, h: &Mat<f64>) -> Mat<f64> {
    let m = b.ncols();
    Mat::from_fn(b.nrows(), m + h.ncols(), |i, j| {
        if j < m {
            b[(i, j)]
        } else {
            h[(i, j - m)]
        }
    })
}

/// Share of the limit that the fallback's linear loop uses against the overload force
/// ([`Overload::input_weight`]): it reaches the limit at about `F_o / 0.9`.
pub const LINEAR_SHARE: f64 = 0.9;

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

/// The weakest overload of the internal model's frequencies: the force `F_o` and the plant
/// state's complex amplitude `x = (z_o I - A)^-1 h F_o` it drives (`h` the weakest column).
struct Overload {
    force: f64,
    /// The root's point on the unit circle.
    z: Complex64,
    /// The column of `H`.
    column: Vec<f64>,
    state: Vec<Complex64>,
}

impl Overload {
    /// `F_o = min over the roots z of Gamma and the columns d of H of
    /// sum_i u_i0 ||G_yu_i(z)|| / ||G_yd(z)||` (without an internal model, `Gamma = 1`, over
    /// the frequencies of the plant's oscillatory poles instead).
    fn of(
        a: &Mat<f64>,
        b: &Mat<f64>,
        c: &Mat<f64>,
        h: &Mat<f64>,
        gamma: &InternalModel,
        umax: &[f64],
    ) -> Result<Self, RolloutError> {
        let (n, m, p, r) = (a.nrows(), b.ncols(), c.nrows(), h.ncols());
        // inputs [B H], outputs [C; I]: the output and the state responses in one evaluation
        let inputs = input_matrix(b, h);
        let outputs = Mat::from_fn(p + n, n, |i, j| {
            if i < p {
                c[(i, j)]
            } else if i - p == j {
                1.0
            } else {
                0.0
            }
        });
        let names = |k: usize| (0..k).map(|i| i.to_string()).collect::<Vec<_>>();
        let sys = StateSpace::new(
            Domain::Discrete { ts: 1.0 },
            a.clone(),
            inputs,
            outputs,
            Mat::zeros(p + n, m + r),
            names(m + r),
            names(p + n),
        )
        .map_err(|_| RolloutError::NoOverload)?;
        let resolvent = Resolvent::new(&sys);
        let col_norm =
            |g: &Mat<Complex64>, j: usize| (0..p).map(|i| g[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        // without an internal model (Gamma = 1) the frequencies of the plant's oscillatory poles
        let candidates: Vec<Complex64> = if gamma.roots.is_empty() {
            a.eigenvalues()
                .map_err(|_| RolloutError::UnstablePlant)?
                .into_iter()
                .filter(|z| z.im > 0.0)
                .collect()
        } else {
            gamma.roots.clone()
        };
        let mut best: Option<Overload> = None;
        for z in candidates.iter().filter(|z| z.im >= 0.0) {
            // the steady sinusoid at the root's frequency (on the unit circle)
            let zu = Complex64::from_polar(1.0, z.arg());
            let Some(g) = resolvent.eval(zu) else {
                continue;
            };
            let reach: f64 = (0..m).map(|j| umax[j] * col_norm(&g, j)).sum();
            for d in m..m + r {
                let force = reach / col_norm(&g, d);
                if force.is_finite() && best.as_ref().is_none_or(|o| force < o.force) {
                    let state = (0..n).map(|i| g[(p + i, d)] * force).collect();
                    let column = (0..n).map(|i| h[(i, d - m)]).collect();
                    best = Some(Overload {
                        force,
                        z: zu,
                        column,
                        state,
                    });
                }
            }
        }
        best.ok_or(RolloutError::NoOverload)
    }

    /// The white process-noise variance through `h` that puts the overload sinusoid's power
    /// `F_o^2 / 2` into the half-power band `2 zeta f` of the plant mode it excites (the pole
    /// `p` of `A` nearest `z_o`, `zeta omega ts = -ln|p|`), the noise's one-sided density being
    /// `2 sigma^2 ts`: `sigma^2 = F_o^2 pi / (4 zeta omega ts)`.
    fn process_variance(&self, a: &Mat<f64>) -> Result<f64, RolloutError> {
        let poles = a.eigenvalues().map_err(|_| RolloutError::UnstablePlant)?;
        let nearest = poles
            .iter()
            .min_by(|p, q| {
                (**p - self.z)
                    .norm()
                    .partial_cmp(&(**q - self.z).norm())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .ok_or(RolloutError::UnstablePlant)?;
        let decay = -nearest.norm().ln();
        if !(decay.is_finite() && decay > 0.0) {
            return Err(RolloutError::UnstablePlant);
        }
        Ok(self.force.powi(2) * std::f64::consts::PI / (4.0 * decay))
    }

    /// The `rho` at which the rollout's linear loop `u = -K x`, `K = (rho I + E1)^-1 G`
    /// (`E1 = B'PB`, `G = B'PA` for the unit output weight), driven at the root by the
    /// overload force, uses [`LINEAR_SHARE`] of the limit:
    /// `max_i |u_i| / u_i0 = LINEAR_SHARE` for `u = -K (z_o I - A + B K)^-1 h F_o`.
    ///
    /// The command falls from its high-gain limit (the cancelling input, `>= 1` by the
    /// definition of `F_o`) to 0 as `rho` grows, so the share is crossed; bisection on
    /// `log rho` over 16 decades around the scale `max_i |G x|_i / u_i0`.
    fn input_weight(
        &self,
        a: &Mat<f64>,
        b: &Mat<f64>,
        g: &Mat<f64>,
        e1: &Mat<f64>,
        umax: &[f64],
    ) -> f64 {
        let (n, m) = (a.nrows(), b.ncols());
        let peak = |rho: f64| {
            let lhs = e1 + Mat::<f64>::identity(m, m) * faer::Scale(rho);
            let k = lhs.partial_piv_lu().solve(g);
            let sys = StateSpace::new(
                Domain::Discrete { ts: 1.0 },
                a - b * &k,
                Mat::from_fn(n, 1, |i, _| self.column[i]),
                -k,
                Mat::zeros(m, 1),
                vec!["d".into()],
                (0..m).map(|i| i.to_string()).collect(),
            );
            match sys.ok().and_then(|s| Resolvent::new(&s).eval(self.z)) {
                Some(u) => (0..m)
                    .map(|i| (u[(i, 0)] * self.force).norm() / umax[i])
                    .fold(0.0, f64::max),
                None => f64::INFINITY,
            }
        };
        let scale = (0..m)
            .map(|i| {
                let gx: Complex64 = (0..n).map(|j| self.state[j] * g[(i, j)]).sum();
                gx.norm() / umax[i]
            })
            .fold(0.0, f64::max);
        let (mut lo, mut hi) = ((scale * 1e-8).ln(), (scale * 1e8).ln());
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if peak(mid.exp()) > LINEAR_SHARE {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (0.5 * (lo + hi)).exp()
    }
}

impl RolloutFallback {
    /// Build it for the discrete plant `(A, B, C)` with disturbance input `H`, the internal
    /// model `gamma` (its roots set the overload force), limits `umax` and the design's observer
    /// settings `(qf_b, qf_i, rf)` (module documentation).
    pub fn new(
        a: &Mat<f64>,
        b: &Mat<f64>,
        c: &Mat<f64>,
        h: &Mat<f64>,
        gamma: &InternalModel,
        umax: &[f64],
        observer: (f64, f64, f64),
    ) -> Result<Self, RolloutError> {
        let (n, m) = (a.nrows(), b.ncols());
        let p1 =
            open_loop_cost_to_go(a, &(c.transpose() * c)).ok_or(RolloutError::UnstablePlant)?;
        let g = b.transpose() * &p1 * a;
        let e1 = b.transpose() * &p1 * b;
        let overload = Overload::of(a, b, c, h, gamma, umax)?;
        let rho = overload.input_weight(a, b, &g, &e1, umax);
        let e = &e1 + Mat::<f64>::identity(m, m) * faer::Scale(rho);
        let mut box_rows = Mat::<f64>::zeros(2 * m, m);
        for i in 0..m {
            box_rows[(i, i)] = 1.0;
            box_rows[(m + i, i)] = -1.0;
        }
        let qp = Hildreth::new(&e, &box_rows, HildrethSettings::default())?;
        let bh = input_matrix(b, h);
        let (qf_b, qf_i, rf) = observer;
        let tuning = KalmanTuning::input_shaped(&bh, c.nrows(), qf_b, qf_i, rf, 1.0);
        let qf = &tuning.qf + h * h.transpose() * faer::Scale(overload.process_variance(a)?);
        let kf = steady_state(a, c, &qf, &tuning.rf)?;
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

    /// Take `y(k)` (the estimator's measurement update; cheap, run at every step); with
    /// `accepted` false (rejected by the measurement check) the estimator predicts open loop.
    pub fn measure(&mut self, y: &[f64], accepted: bool) {
        self.observer.measure(y);
        if !accepted {
            self.observer.discard_measurement();
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::discretize::{c2d, Method};

    const TS: f64 = 5e-4;

    /// One 16 Hz mode (1 % damping), velocity output; the disturbance enters like the input at
    /// half its gain (`G_yd = G_yu / 2`, so `F_o = 2 u_max` exactly) plus `skew` on the
    /// displacement.
    fn one_mode(skew: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, InternalModel) {
        let w = 2.0 * std::f64::consts::PI * 16.0;
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -w * w,
            (1, 1) => -0.02 * w,
            _ => 0.0,
        });
        let b = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (1, 0) => 1.0,
            (1, 1) => 0.5,
            (0, 1) => skew,
            _ => 0.0,
        });
        let c = Mat::from_fn(1, 2, |_, j| j as f64);
        let names = |k: usize| (0..k).map(|i| format!("c{i}")).collect::<Vec<_>>();
        let sys = StateSpace::new(
            Domain::Continuous,
            a,
            b,
            c,
            Mat::zeros(1, 2),
            names(2),
            names(1),
        )
        .unwrap();
        let d = c2d(&sys, TS, Method::Zoh).unwrap();
        let bd = Mat::from_fn(2, 1, |i, _| d.b()[(i, 0)]);
        let hd = Mat::from_fn(2, 1, |i, _| d.b()[(i, 1)]);
        // Gamma: the undamped 15 Hz pair
        let th = 2.0 * std::f64::consts::PI * 15.0 * TS;
        let z = Complex64::from_polar(1.0, th);
        let gamma = InternalModel {
            coeffs: vec![1.0, -2.0 * th.cos(), 1.0],
            roots: vec![z, z.conj()],
            modes: vec!["osc94.25".into()],
        };
        (d.a().clone(), bd, d.c().clone(), hd, gamma)
    }

    #[test]
    fn overload_force_and_input_weight_follow_their_definitions() {
        let umax = [2.0];
        let (a, b, c, h, gamma) = one_mode(0.0);
        let o = Overload::of(&a, &b, &c, &h, &gamma, &umax).unwrap();
        assert!((o.force / 4.0 - 1.0).abs() < 1e-9, "F_o = {}", o.force);
        let (a, b, c, h, gamma) = one_mode(20.0);
        let o = Overload::of(&a, &b, &c, &h, &gamma, &umax).unwrap();
        let p1 = open_loop_cost_to_go(&a, &(c.transpose() * &c)).unwrap();
        let g = b.transpose() * &p1 * &a;
        let e1 = b.transpose() * &p1 * &b;
        let rho = o.input_weight(&a, &b, &g, &e1, &umax);
        // the linear loop at that weight, driven by F_o at the root, uses half the limit
        let k = (&e1 + Mat::<f64>::identity(1, 1) * faer::Scale(rho))
            .partial_piv_lu()
            .solve(&g);
        let sys = StateSpace::new(
            Domain::Discrete { ts: TS },
            &a - &b * &k,
            h.clone(),
            -k,
            Mat::zeros(1, 1),
            vec!["d".into()],
            vec!["u".into()],
        )
        .unwrap();
        let u = Resolvent::new(&sys).eval(o.z).unwrap()[(0, 0)] * o.force;
        assert!(
            (u.norm() / umax[0] - LINEAR_SHARE).abs() < 1e-9,
            "|u| = {}",
            u.norm()
        );
        // sigma^2 = F_o^2 pi / (4 zeta omega ts), zeta omega = 0.01 * 2 pi 16
        let expected = o.force.powi(2) * std::f64::consts::PI
            / (4.0 * 0.01 * 2.0 * std::f64::consts::PI * 16.0 * TS);
        let got = o.process_variance(&a).unwrap();
        assert!((got / expected - 1.0).abs() < 1e-6, "{got} vs {expected}");
    }

    #[test]
    fn the_command_keeps_the_box_and_is_zero_at_rest() {
        let (a, b, c, h, gamma) = one_mode(0.0);
        let mut f =
            RolloutFallback::new(&a, &b, &c, &h, &gamma, &[2.0], (1e-9, 1e-9, 1e-4)).unwrap();
        f.measure(&[0.0], true);
        assert_eq!(f.command(), &[0.0]);
        for y in [1e-3, 1.0, -1e3] {
            f.reset();
            f.measure(&[y], true);
            let u = f.command()[0];
            assert!(u.abs() <= 2.0 + 1e-12 && u != 0.0, "y = {y}: u = {u}");
        }
    }

    #[test]
    fn an_unstable_plant_is_a_named_error() {
        let (_, b, c, h, gamma) = one_mode(0.0);
        let a = Mat::from_fn(2, 2, |i, j| if i == j { 1.01 } else { 0.0 });
        assert!(matches!(
            RolloutFallback::new(&a, &b, &c, &h, &gamma, &[2.0], (1e-9, 1e-9, 1e-4)),
            Err(RolloutError::UnstablePlant)
        ));
    }
}
