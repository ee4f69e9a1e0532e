//! The online repetitive MPC (with optional RLS disturbance feed-forward, "MPC+DRC"): observer,
//! first-move/horizon-constrained Hildreth QP and the `Gamma^-1` input filter, allocation-free.
//!
//! One period `k` ([`Controller::step`]):
//! 1. finish period `k-1` with the input actually applied then (see
//!    [`RepetitiveMpc::set_applied_input`]): Kalman time update (eq. 8, predictor form)
//!    `X_hat(k) = A_aug X_hat(k-1) + B_aug u_f(k-1) + Kf(k-1) e(k-1)` with
//!    `u_f(k-1) = Gamma(q^-1) u_applied(k-1)`; with DRC, `x_hat(k) = Gamma^-1(q^-1) x_f(k)`, the
//!    regression (20) `z = x_hat(k) - A x_hat(k-1) - B u_applied(k-1) = H d(k-1)` updates the RLS
//!    estimate and `u_ff(k) = -(B^T B)^-1 B^T H d_hat(k-1)` (REFERENCE §9 item 18);
//! 2. innovation `e(k) = y(k) - C_aug X_hat(k)`;
//! 3. unconstrained `eta = -Omega^-1 Psi X_hat(k)`; if it violates `M eta <= b(u_past, u_ff)`,
//!    Hildreth's QP (warm-started) on `min 1/2 eta' Omega eta + eta' Psi X_hat` replaces it;
//! 4. `u_f(k) = Lb(0) eta`, `u(k) = u_f(k) - sum alpha_i u(k-i)` (the `Gamma^-1` filter) and the
//!    command `u(k) + u_ff(k)`.
//!
//! The observer update is deferred to the next step so that a saturating actuator stage can
//! report the input really applied before it enters the internal-model filter and the observer.
//!
//! Faults in the measurement ([`crate::measurement`]): every sample goes through the
//! [`MeasurementGuard`] before step 2 (not finite, out of range, frozen, innovation outside
//! `innovation_sigmas` standard deviations of the steady innovation covariance `C_aug P C_aug' +
//! Rf`). A rejected sample is dropped (zero innovation in both observers, the RLS estimate held
//! over the next period), the move is computed on the open-loop prediction, and the command is
//! multiplied by the guard's gain (1 through short gaps, ramping to 0 through long ones and
//! back after them); the scaled command is what enters the `Gamma^-1` history and the
//! observers, so the internal state stays that of the input really commanded.
//!
//! Saturation handling ([`SaturationHandling`], `control/INTERPRETATION.md` item 21): `Paper`
//! stops here. `Rollout` (the default) clamps the command to the limits itself and records the
//! clamped value as applied, and hands the actuators to the open-loop rollout
//! ([`RolloutFallback`]) once step 3 has found the unconstrained move violating a constraint
//! for `patience` (net); the MPC keeps running on the applied input (observer, `Gamma^-1`
//! history) and takes over again after `hold` seconds in which its unconstrained move stayed
//! within the limits, the hold doubling on every quick re-entry (a persistent overload is not
//! handed back and forth). The hand-over is for the repetitive internal model's limit cycle:
//! a design without one (`Gamma = 1`) has none and keeps its clamped move. (Measured on the
//! rig's saturation event with `avc tune`'s design, internal model `none`: clamped move 0.408 x
//! the open loop's output RMS, with the hand-over 1.086 — the fallback's plant-only observer
//! inherits the design's `rf = 2e-7`, made for the augmented observer, and chatters on the
//! noise; 0.51 with `rf = 0.2` in it.)

use super::constraints::InputConstraints;
pub use super::rollout::SaturationHandling;
use super::rollout::{RolloutError, RolloutFallback};
use crate::controller::{Controller, Telemetry};
use crate::design::RepetitiveDesign;
use crate::kalman::{steady_state, GainSchedule, KalmanError, Observer};
use crate::measurement::{MeasurementCheck, MeasurementCheckError, MeasurementGuard};
use crate::qp::{Hildreth, HildrethSettings, QpError, QpStatus};
use crate::rls::{DisturbanceEstimator, FeedForward, RlsError, RlsSettings};
use faer::linalg::solvers::Solve;
use faer::Mat;
use nalgebra::{DMatrix, DVector};

/// Run-time options of [`RepetitiveMpc`].
#[derive(Clone, Debug, PartialEq)]
pub struct RuntimeOptions {
    /// Feed the RLS disturbance estimate forward (MPC+DRC).
    pub drc: bool,
    /// Time-varying Kalman gains of eq. (8) from `Pf0` (then steady), or the steady gain only.
    pub time_varying_observer: bool,
    /// Enforce the input constraints with the QP (false: unconstrained law).
    pub constrained: bool,
    /// Hildreth iteration limit and stopping rule.
    pub qp: HildrethSettings,
    /// Paper (first-move QP only) or the rollout fallback under saturation.
    pub saturation: SaturationHandling,
    /// Steps without constraint violation before the MPC takes over from the fallback.
    pub hold_steps: usize,
    /// Net violating steps before the fallback takes over.
    pub patience_steps: usize,
    /// The check of each measurement sample ([`crate::measurement`]).
    pub measurement: MeasurementCheck,
}

impl RuntimeOptions {
    /// The design's settings (DRC switch, observer kind), constraints on, default QP settings.
    pub fn from_design(d: &RepetitiveDesign) -> Self {
        RuntimeOptions {
            drc: d.config.drc.enabled,
            time_varying_observer: d.config.observer.time_varying,
            constrained: d.constraints.horizon > 0,
            qp: HildrethSettings::default(),
            saturation: d.config.saturation.handling,
            hold_steps: (d.config.saturation.hold / d.config.ts).round() as usize,
            patience_steps: (d.config.saturation.patience / d.config.ts).round() as usize,
            measurement: d.config.measurement.clone(),
        }
    }
}

/// Why the controller cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum ControllerBuildError {
    /// Kalman gain schedule.
    #[error("kalman: {0}")]
    Kalman(#[from] KalmanError),
    /// QP set-up.
    #[error("qp: {0}")]
    Qp(#[from] QpError),
    /// RLS set-up.
    #[error("rls: {0}")]
    Rls(#[from] RlsError),
    /// The saturation fallback.
    #[error("saturation fallback: {0}")]
    Rollout(#[from] RolloutError),
    /// The measurement check's settings.
    #[error("{0}")]
    Measurement(#[from] MeasurementCheckError),
    /// `Omega` could not be inverted.
    #[error("the MPC Hessian Omega is singular")]
    SingularHessian,
}

/// Stop the time-varying Kalman gain table once within this of the steady gain (relative).
const KALMAN_SCHEDULE_TOL: f64 = 1e-9;
/// Doublings of the hand-back hold on repeated quick re-entries (0.5 s -> at most 8 s).
pub const MAX_HOLD_DOUBLINGS: u32 = 4;
/// Longest time-varying Kalman gain table.
const KALMAN_SCHEDULE_MAX: usize = 200_000;

/// `y = alpha M x` for a slice `x` (allocation-free).
fn gemv_slice(y: &mut DVector<f64>, alpha: f64, m: &DMatrix<f64>, x: &[f64]) {
    for i in 0..m.nrows() {
        let mut v = 0.0;
        for (j, xj) in x.iter().enumerate() {
            v += m[(i, j)] * xj;
        }
        y[i] = alpha * v;
    }
}

fn dm(m: &Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Shift a history buffer `[v(k-1); v(k-2); ...]` of blocks of `w` and put `v` first.
fn push_history(hist: &mut [f64], w: usize, v: &[f64]) {
    let len = hist.len();
    if len == 0 {
        return;
    }
    hist.copy_within(0..len - w, w);
    hist[..w].copy_from_slice(v);
}

/// Last QP outcome, for the telemetry and the tests.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QpStats {
    /// Steps at which the unconstrained move violated a constraint (QP solved).
    pub calls: u64,
    /// Of those, the ones that hit the iteration limit or found conflicting constraints.
    pub not_converged: u64,
    /// Steps at which the rollout fallback drove the actuators.
    pub fallback_steps: u64,
    /// Hand-overs from the MPC to the fallback.
    pub fallback_entries: u64,
}

/// The online repetitive MPC (optionally with DRC). Built from a [`RepetitiveDesign`].
pub struct RepetitiveMpc {
    ts: f64,
    m: usize,
    p: usize,
    n: usize,
    nw: usize,
    opts: RuntimeOptions,
    alpha: Vec<f64>,
    observer: Observer,
    /// `Omega^-1 Psi` (unconstrained eta = -K_eta X).
    k_eta: DMatrix<f64>,
    psi: DMatrix<f64>,
    lb0: DMatrix<f64>,
    constraints: InputConstraints,
    m_rows: DMatrix<f64>,
    qp: Hildreth,
    estimator: DisturbanceEstimator,
    feed_forward: FeedForward,
    fallback: RolloutFallback,
    /// Whether the design has a repetitive internal model (`Gamma != 1`): only then is the
    /// fallback handed the actuators (module docs).
    repetitive: bool,
    guard: MeasurementGuard,
    /// Whether the RLS regression of the coming period may learn (the sample that closed the
    /// last period was accepted).
    learn: bool,
    // state
    in_fallback: bool,
    calm_steps: usize,
    /// The current hold (doubled on a quick re-entry, see [`RepetitiveMpc::select_fallback`]).
    hold_steps: usize,
    /// Steps since the MPC last took over from the fallback.
    since_exit: usize,
    violating_steps: usize,
    started: bool,
    u_past: Vec<f64>,
    applied_past: Vec<f64>,
    pending_mpc: Vec<f64>,
    pending_applied: Vec<f64>,
    u_ff: Vec<f64>,
    x_plant: Vec<f64>,
    x_plant_new: Vec<f64>,
    x_plant_past: Vec<f64>,
    d_hat: Vec<f64>,
    stats: QpStats,
    // workspaces
    uf: DVector<f64>,
    eta: DVector<f64>,
    f: DVector<f64>,
    b: Vec<f64>,
    mx: DVector<f64>,
}

impl RepetitiveMpc {
    /// Build the controller of a design.
    pub fn new(d: &RepetitiveDesign, opts: RuntimeOptions) -> Result<Self, ControllerBuildError> {
        let aug = &d.aug;
        let (na, m, p) = (aug.nstates(), aug.ninputs(), aug.noutputs());
        let n = d.plant.sys.nstates();
        let nw = aug.gamma.order();
        let n_eta = d.mpc.decision_variables();
        let k_eta = d.mpc.omega.partial_piv_lu().solve(&d.mpc.psi);
        if (0..n_eta).any(|i| (0..na).any(|j| !k_eta[(i, j)].is_finite())) {
            return Err(ControllerBuildError::SingularHessian);
        }
        let steady = steady_state(&aug.a, &aug.c, &d.kalman_tuning.qf, &d.kalman_tuning.rf)?;
        let schedule = if opts.time_varying_observer {
            GainSchedule::time_varying(
                &aug.a,
                &aug.c,
                &d.kalman_tuning,
                KALMAN_SCHEDULE_TOL,
                KALMAN_SCHEDULE_MAX,
            )?
        } else {
            GainSchedule::steady(&steady)
        };
        let guard = MeasurementGuard::new(
            &opts.measurement,
            d.config.ts,
            p,
            Some(&steady.innovation_sd()),
        )?;
        let observer = Observer::new(&aug.a, &aug.b, &aug.c, &schedule)?;
        let qp = Hildreth::new(&d.mpc.omega, &d.constraints.m, opts.qp)?;
        let estimator = DisturbanceEstimator::new(
            d.plant.sys.a(),
            d.plant.sys.b(),
            &d.plant.h,
            &Mat::<f64>::identity(n, n),
            RlsSettings {
                forgetting: d.config.drc.lambda,
                initial_covariance: d.config.drc.p0,
            },
        )?;
        let feed_forward = FeedForward::from_gain(d.drc_gain.clone());
        let o = &d.config.observer;
        let fallback = RolloutFallback::new(
            d.plant.sys.a(),
            d.plant.sys.b(),
            d.plant.sys.c(),
            &d.plant.h,
            &aug.gamma,
            &d.constraints.umax,
            (o.qf_b, o.qf_i, o.rf),
        )?;
        let r = d.plant.h.ncols();
        let rows = d.constraints.nrows();
        Ok(RepetitiveMpc {
            ts: d.config.ts,
            m,
            p,
            n,
            nw,
            alpha: aug.gamma.coeffs.clone(),
            observer,
            k_eta: dm(&k_eta),
            psi: dm(&d.mpc.psi),
            lb0: dm(&d.mpc.basis[0]),
            constraints: d.constraints.clone(),
            m_rows: dm(&d.constraints.m),
            qp,
            estimator,
            feed_forward,
            fallback,
            repetitive: !aug.gamma.roots.is_empty(),
            guard,
            learn: true,
            in_fallback: false,
            calm_steps: 0,
            hold_steps: opts.hold_steps,
            since_exit: usize::MAX,
            violating_steps: 0,
            started: false,
            u_past: vec![0.0; nw * m],
            applied_past: vec![0.0; nw * m],
            pending_mpc: vec![0.0; m],
            pending_applied: vec![0.0; m],
            u_ff: vec![0.0; m],
            x_plant: vec![0.0; n],
            x_plant_new: vec![0.0; n],
            x_plant_past: vec![0.0; nw * n],
            d_hat: vec![0.0; r],
            stats: QpStats::default(),
            uf: DVector::zeros(m),
            eta: DVector::zeros(n_eta),
            f: DVector::zeros(n_eta),
            b: vec![0.0; rows],
            mx: DVector::zeros(rows),
            opts,
        })
    }

    /// Tell the controller the input actually applied in the last period (e.g. after actuator
    /// saturation), before the next [`Controller::step`]. It replaces the command in the
    /// internal-model filter state (`Gamma^-1` history), the observer input `Gamma(q^-1) u` and
    /// the RLS regression. Without this call the command itself is assumed applied.
    pub fn set_applied_input(&mut self, u: &[f64]) {
        for (i, &ui) in u.iter().enumerate().take(self.m) {
            self.pending_applied[i] = ui;
            self.pending_mpc[i] = ui - self.u_ff[i];
        }
    }

    /// QP statistics since the last reset.
    pub fn qp_stats(&self) -> QpStats {
        self.stats
    }

    /// The observer state `X_hat(k)`.
    pub fn state_estimate(&self) -> &[f64] {
        self.observer.predicted()
    }

    /// Period `k-1` -> `k`: observer time update, internal-model histories, DRC.
    fn finish_previous_period(&mut self) {
        let m = self.m;
        // u_f(k-1) = Gamma(q^-1) u_applied(k-1) from the applied history (before the push)
        for i in 0..m {
            let mut v = self.pending_applied[i];
            for l in 1..=self.nw {
                v += self.alpha[l] * self.applied_past[(l - 1) * m + i];
            }
            self.uf[i] = v;
        }
        push_history(&mut self.applied_past, m, &self.pending_applied);
        push_history(&mut self.u_past, m, &self.pending_mpc);
        self.observer.propagate(self.uf.as_slice());
        if self.opts.saturation == SaturationHandling::Rollout {
            self.fallback.applied(&self.pending_applied);
        }
        if self.opts.drc {
            self.update_drc(self.learn);
        }
    }

    /// RLS on eq. (20) and the feed-forward `u_ff = -G d_hat`; with `learn` false (the period
    /// closed on a rejected sample: `x_hat(k)` is an open-loop prediction, its regression
    /// residual carries no information) the estimate and the feed-forward hold and only the
    /// state histories move on.
    fn update_drc(&mut self, learn: bool) {
        let n = self.n;
        // x_hat_plant(k) = x_f(k) - sum alpha_i x_hat_plant(k-i)
        let x_hat = self.observer.predicted();
        for (r, &xf) in x_hat.iter().enumerate().take(n) {
            let mut v = xf;
            for l in 1..=self.nw {
                v -= self.alpha[l] * self.x_plant_past[(l - 1) * n + r];
            }
            self.x_plant_new[r] = v;
        }
        if learn {
            let d_hat =
                self.estimator
                    .update(&self.x_plant_new, &self.x_plant, &self.pending_applied);
            self.d_hat.copy_from_slice(d_hat);
            self.feed_forward.apply(&self.d_hat, &mut self.u_ff);
        }
        self.x_plant.copy_from_slice(&self.x_plant_new);
        push_history(&mut self.x_plant_past, n, &self.x_plant_new);
    }

    /// The MPC move `eta` for the current `X_hat`; whether the unconstrained move violated a
    /// constraint. With `solve = false` (the fallback drives) the QP is skipped.
    fn solve_move(&mut self, solve: bool) -> bool {
        let x_hat = self.observer.predicted();
        gemv_slice(&mut self.eta, -1.0, &self.k_eta, x_hat);
        if !self.opts.constrained || self.b.is_empty() {
            return false;
        }
        self.constraints
            .fill_bounds(&self.u_past, &self.u_ff, &mut self.b);
        self.mx.gemv(1.0, &self.m_rows, &self.eta, 0.0);
        let violated = self
            .mx
            .iter()
            .zip(&self.b)
            .any(|(mx, b)| *mx > *b + 1e-12 * b.abs().max(1.0));
        if !violated || !solve {
            return violated;
        }
        self.stats.calls += 1;
        gemv_slice(&mut self.f, 1.0, &self.psi, self.observer.predicted());
        match self.qp.solve(self.f.as_slice(), &self.b) {
            Ok(sol) => {
                self.eta.as_mut_slice().copy_from_slice(&sol.x);
                if sol.status == QpStatus::NotConverged {
                    self.stats.not_converged += 1;
                }
            }
            // non-finite data (a diverged loop): keep the unconstrained move, flag it
            Err(_) => self.stats.not_converged += 1,
        }
        true
    }

    /// The measurement check's rejections since the last reset.
    pub fn rejections(&self) -> crate::measurement::RejectionStats {
        self.guard.stats()
    }

    /// Whether the rollout fallback drives the actuators now.
    pub fn fallback_active(&self) -> bool {
        self.in_fallback
    }

    /// Rollout hand-over logic for this step, given whether the MPC's move violated a
    /// constraint; true if the fallback drives the actuators. The hold backs off: a hand-over
    /// within one hold of the MPC taking over doubles the next hold (up to
    /// [`MAX_HOLD_DOUBLINGS`] times), a hand-over after a longer MPC spell resets it, so a
    /// persistent overload is not handed back and forth.
    fn select_fallback(&mut self, violated: bool) -> bool {
        if self.opts.saturation == SaturationHandling::Paper || !self.repetitive {
            return false;
        }
        self.since_exit = self.since_exit.saturating_add(1);
        if violated {
            self.calm_steps = 0;
            self.violating_steps += 1;
            if !self.in_fallback && self.violating_steps > self.opts.patience_steps {
                self.in_fallback = true;
                self.stats.fallback_entries += 1;
                self.hold_steps = if self.since_exit <= self.hold_steps {
                    (2 * self.hold_steps).min(self.opts.hold_steps << MAX_HOLD_DOUBLINGS)
                } else {
                    self.opts.hold_steps
                };
            }
        } else {
            self.violating_steps = self.violating_steps.saturating_sub(1);
            if self.in_fallback {
                self.calm_steps += 1;
                if self.calm_steps >= self.hold_steps {
                    self.in_fallback = false;
                    self.violating_steps = 0;
                    self.since_exit = 0;
                }
            }
        }
        self.in_fallback
    }
}

impl Controller for RepetitiveMpc {
    fn noutputs(&self) -> usize {
        self.p
    }
    fn ninputs(&self) -> usize {
        self.m
    }
    fn ts(&self) -> f64 {
        self.ts
    }

    fn reset(&mut self) {
        self.started = false;
        self.observer.reset();
        for v in [
            &mut self.u_past,
            &mut self.applied_past,
            &mut self.pending_mpc,
            &mut self.pending_applied,
            &mut self.u_ff,
            &mut self.x_plant_past,
        ] {
            v.fill(0.0);
        }
        self.x_plant.fill(0.0);
        self.d_hat.fill(0.0);
        self.fallback.reset();
        self.in_fallback = false;
        self.calm_steps = 0;
        self.hold_steps = self.opts.hold_steps;
        self.since_exit = usize::MAX;
        self.violating_steps = 0;
        self.stats = QpStats::default();
        self.qp.reset();
        self.estimator.reset();
        self.guard.reset();
        self.learn = true;
    }

    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        if self.started {
            self.finish_previous_period();
        }
        self.started = true;
        let (accepted, gain) = self.guard.observe(y, &mut self.observer);
        self.learn = accepted;
        let rollout = self.opts.saturation == SaturationHandling::Rollout;
        if rollout {
            self.fallback.measure(y, accepted);
        }
        let violated = self.solve_move(!(rollout && self.in_fallback));
        let use_fallback = rollout && self.select_fallback(violated);
        let m = self.m;
        if use_fallback {
            self.stats.fallback_steps += 1;
            let cmd = self.fallback.command();
            self.pending_applied[..m].copy_from_slice(&cmd[..m]);
        } else {
            self.uf.gemv(1.0, &self.lb0, &self.eta, 0.0);
            for i in 0..m {
                let mut v = self.uf[i];
                for l in 1..=self.nw {
                    v -= self.alpha[l] * self.u_past[(l - 1) * m + i];
                }
                self.pending_applied[i] = v + self.u_ff[i];
            }
        }
        for (i, ui) in u.iter_mut().enumerate().take(m) {
            self.pending_applied[i] = MeasurementGuard::finite(gain * self.pending_applied[i]);
            if rollout {
                let lim = self.constraints.umax[i];
                self.pending_applied[i] = self.pending_applied[i].clamp(-lim, lim);
            }
            self.pending_mpc[i] = self.pending_applied[i] - self.u_ff[i];
            *ui = self.pending_applied[i];
        }
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            output_error: self.guard.output_error(&self.observer),
            disturbance_estimate: if self.opts.drc {
                self.d_hat.first().copied()
            } else {
                None
            },
        }
    }
}
