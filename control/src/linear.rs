//! The linear controllers as discrete state-space models `K(z)` from the measured outputs `y`
//! (`p`) to the actuator commands `u` (`m`): what a controller does while no constraint is
//! active, for closed-loop prediction from measured FRFs and for exact loop analysis.
//!
//! **Conventions.** `u(k) = K(q) y(k)`: `K` carries the feedback sign (the loop is
//! `y = G_d d + G_u u`, `u = K y`, so the return difference is `I - G_u K`). The timing is that
//! of [`crate::controller::Controller::step`]: `u(k)` is computed from `y(k)` and earlier
//! samples and held until the next step; `D_K != 0` means `y(k)` reaches `u(k)` in the same
//! step (PID, LQG in the current-estimate form), `D_K = 0` that it does not (the repetitive
//! MPC and the predicted-form LQG act on `X_hat(k|k-1)`).
//!
//! **Repetitive MPC** ([`LinearController::repetitive_mpc`]), the unconstrained law of
//! [`crate::mpc::controller::RepetitiveMpc`] with the steady Kalman gain and no DRC, i.e. the
//! loop of [`crate::design::full_loop_matrix`] seen from `y`:
//! `X_hat(k+1) = A_aug X_hat + B_aug u_f + Kf (y - C_aug X_hat)`, `u_f(k) = -K X_hat(k)`
//! (eq. 8 and the first Laguerre move, eq. 16-18), `u(k) = u_f(k) - sum_i alpha_i u(k-i)`
//! (the `Gamma^-1` filter, eq. 3). Without constraints `Gamma(q^-1) u = u_f` exactly, so the
//! observer sees `u_f` and `X_hat(k+1) = (A_aug - B_aug K - Kf C_aug) X_hat(k) + Kf y(k)`:
//! `K(z) = -Gamma(z^-1)^-1 K (zI - A_aug + B_aug K + Kf C_aug)^-1 Kf`, one scalar filter on
//! every command after a `n_aug`-state core. State of the realisation:
//! `[X_hat(k|k-1); u(k-1); ...; u(k-n_w)]`.
//!
//! **PID** ([`LinearController::pid`]): per channel, unsaturated,
//! `u_i = -(Kp + Ki Ts / (1 - z^-1) + Kd (1 - a)/Ts (1 - z^-1) / (1 - a z^-1)) F_i(z) y_j`,
//! `a = Tf / (Tf + Ts)`, `F_i` the channel's roll-off (the Tustin Butterworth of
//! [`crate::pid::Rolloff`], 1 without one); state `[z1, z2]` of each roll-off, then
//! `[s(k-1), D(k-1), e_i(k-1)]` per channel ([`crate::pid`]).
//!
//! **LQG** ([`LinearController::lqg`]): `x_hat(k+1) = A x_hat + B u + Kp (y - C x_hat)` with
//! `u = -K x_hat(k|k-1)` (predicted) or `u = -K (x_hat + F (y - C x_hat))` (current,
//! [`crate::lqg::EstimateForm`]), unclipped.
//!
//! The frequency response `K(e^{j w Ts})` is evaluated from the core's pole–residue form
//! ([`avc_ident::pole_residue`]) divided by the scalar `Gamma(e^{-j w Ts})`, allocation-free
//! per line ([`LinearController::response_into`]).

use crate::design::RepetitiveDesign;
use crate::lqg::{EstimateForm, LqgDesign};
use crate::pid::{Pid, PidError, PidSettings, Rolloff};
use avc_ident::connect::{series, ConnectError};
use avc_ident::lti::{Domain, LtiError, StateSpace};
use avc_ident::pole_residue::PoleResidue;
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Why a linear controller cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// The state-space model is malformed, or its eigenvalues could not be computed.
    #[error("linear controller: {0}")]
    Model(#[from] LtiError),
    /// The PID settings are invalid.
    #[error("{0}")]
    Pid(#[from] PidError),
    /// The series connection of a controller's parts failed.
    #[error("linear controller: {0}")]
    Connect(#[from] ConnectError),
    /// The channel names do not match the controller's size.
    #[error("linear controller: {what}: expected {expected} names, found {found}")]
    Names {
        what: &'static str,
        expected: usize,
        found: usize,
    },
}

/// A discrete linear controller `K(z)` (see the module documentation): its realisation, its
/// poles and a fast frequency response.
pub struct LinearController {
    sys: StateSpace,
    core: PoleResidue,
    /// `[1, alpha_1, ..., alpha_nw]` of the scalar output filter `Gamma(q^-1)^-1` (`[1]`: none).
    filter: Vec<f64>,
    /// Eigenvalues of the realisation's state matrix: the core's and the filter's roots.
    poles: Vec<Complex64>,
}

impl LinearController {
    /// The unconstrained repetitive MPC of a design (steady Kalman gain, no DRC).
    pub fn repetitive_mpc(d: &RepetitiveDesign) -> Result<Self, LinearError> {
        let aug = &d.aug;
        let k = &d.mpc.k;
        let kf = &d.kalman_gain;
        let acl = &aug.a - &aug.b * k - kf * &aug.c;
        let ts = d.config.ts;
        let m = k.nrows();
        let core = StateSpace::new(
            Domain::Discrete { ts },
            acl,
            kf.clone(),
            -k,
            Mat::zeros(m, kf.ncols()),
            d.plant.sys.outputs().to_vec(),
            d.plant.sys.inputs().to_vec(),
        )?;
        Self::with_filter(core, aug.gamma.coeffs.clone(), &aug.gamma.roots)
    }

    /// The unsaturated PID of `settings`, reading the outputs `outputs` (as many as
    /// `settings.noutputs`) and commanding `actuators` (one per channel): the bank of the
    /// channels' roll-offs (`p` measured outputs -> `m` filtered signals) in series with the
    /// bank of their PID laws (channel `i` on filtered signal `i`).
    pub fn pid(
        settings: &PidSettings,
        outputs: &[String],
        actuators: &[String],
    ) -> Result<Self, LinearError> {
        Pid::new(settings.clone())?;
        let (p, m) = (settings.noutputs, settings.channels.len());
        names("outputs", outputs, p)?;
        names("actuators", actuators, m)?;
        let ts = settings.ts;
        let filtered: Vec<String> = (0..m)
            .map(|i| format!("{}_filtered", actuators[i]))
            .collect();
        let rolloffs = rolloff_bank(settings, outputs, &filtered)?;
        let n = 3 * m;
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, m);
        let mut c = Mat::<f64>::zeros(m, n);
        let mut dm = Mat::<f64>::zeros(m, m);
        for (i, ch) in settings.channels.iter().enumerate() {
            let alpha = ch.derivative_filter / (ch.derivative_filter + ts);
            let g = (1.0 - alpha) / ts;
            let (s, dd, e) = (3 * i, 3 * i + 1, 3 * i + 2);
            // s(k) = s(k-1) + Ki Ts e, D(k) = a D(k-1) + g (e - e(k-1)), e(k-1) <- e
            a[(s, s)] = 1.0;
            a[(dd, dd)] = alpha;
            a[(dd, e)] = -g;
            b[(s, i)] = ch.ki * ts;
            b[(dd, i)] = g;
            b[(e, i)] = 1.0;
            // u = -(Kp e + s(k) + Kd D(k))
            c[(i, s)] = -1.0;
            c[(i, dd)] = -ch.kd * alpha;
            c[(i, e)] = ch.kd * g;
            dm[(i, i)] = -(ch.kp + ch.ki * ts + ch.kd * g);
        }
        let laws = StateSpace::new(
            Domain::Discrete { ts },
            a,
            b,
            c,
            dm,
            filtered,
            actuators.to_vec(),
        )?;
        Self::with_filter(series(&rolloffs, &laws)?, vec![1.0], &[])
    }

    /// The unclipped LQG of `design` on `plant` (discrete, `D = 0`, the model it was designed
    /// on) in the estimate form `form`.
    pub fn lqg(
        plant: &StateSpace,
        design: &LqgDesign,
        form: EstimateForm,
    ) -> Result<Self, LinearError> {
        let Domain::Discrete { ts } = plant.domain() else {
            return Err(LtiError::WrongDomain {
                operation: "LinearController::lqg",
                needed: "discrete",
            }
            .into());
        };
        let (a, b, c) = (plant.a(), plant.b(), plant.c());
        let n = a.nrows();
        let k = &design.regulator.k;
        let kp = &design.estimator.gains.predictor;
        let f = match form {
            EstimateForm::Current => design.estimator.gains.filter.clone(),
            EstimateForm::Predicted => Mat::zeros(n, c.nrows()),
        };
        let ck = -(k * (Mat::<f64>::identity(n, n) - &f * c));
        let dk = -(k * &f);
        let ak = a - kp * c + b * &ck;
        let bk = kp + b * &dk;
        let sys = StateSpace::new(
            Domain::Discrete { ts },
            ak,
            bk,
            ck,
            dk,
            plant.outputs().to_vec(),
            plant.inputs().to_vec(),
        )?;
        Self::with_filter(sys, vec![1.0], &[])
    }

    /// `core` followed by `Gamma(q^-1)^-1` on every output, with the filter's roots given.
    fn with_filter(
        core: StateSpace,
        filter: Vec<f64>,
        filter_roots: &[Complex64],
    ) -> Result<Self, LinearError> {
        let sys = series_filter(&core, &filter)?;
        let fast = PoleResidue::new(&core)?;
        let mut poles: Vec<Complex64> = fast.poles().to_vec();
        for _ in 0..core.noutputs() {
            poles.extend_from_slice(filter_roots);
        }
        poles.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
        Ok(Self {
            sys,
            core: fast,
            filter,
            poles,
        })
    }

    /// The realisation (discrete; inputs = the measured outputs, outputs = the actuators).
    pub fn state_space(&self) -> &StateSpace {
        &self.sys
    }

    /// Sample time in seconds.
    pub fn ts(&self) -> f64 {
        self.sys.ts().expect("a discrete realisation")
    }

    /// Number of actuator commands `m` and measured outputs `p` (`K` is `m x p`).
    pub fn shape(&self) -> (usize, usize) {
        (self.sys.noutputs(), self.sys.ninputs())
    }

    /// The controller's poles (eigenvalues of the realisation), by decreasing modulus.
    pub fn poles(&self) -> &[Complex64] {
        &self.poles
    }

    /// Poles outside the unit circle, `|z| > 1` (the `P` of the Nyquist criterion).
    pub fn unstable_poles(&self) -> usize {
        self.poles.iter().filter(|z| z.norm() > 1.0).count()
    }

    /// `K(z)` at a point `z` of the unit circle (`z = e^{j 2 pi f Ts}`) into `out` (row-major
    /// `m x p`); false when `z` is a pole. Allocation-free.
    pub fn response_into(&self, z: Complex64, out: &mut [Complex64]) -> bool {
        if !self.core.eval_into(z, out) {
            return false;
        }
        if self.filter.len() > 1 {
            // Gamma(z^-1) = sum_i alpha_i z^-i, |z| = 1
            let zi = z.conj();
            let mut g = Complex64::new(0.0, 0.0);
            let mut w = Complex64::new(1.0, 0.0);
            for &a in &self.filter {
                g += a * w;
                w *= zi;
            }
            if g.norm_sqr() == 0.0 {
                return false;
            }
            let inv = g.inv();
            out.iter_mut().for_each(|v| *v *= inv);
        }
        out.iter().all(|v| v.is_finite())
    }

    /// `K(e^{j 2 pi f Ts})` at each frequency (Hz), `m x p` each; an error at a pole.
    pub fn frequency_response(&self, freqs_hz: &[f64]) -> Result<Vec<Mat<Complex64>>, LtiError> {
        let (m, p) = self.shape();
        let ts = self.ts();
        let mut buf = vec![Complex64::default(); m * p];
        freqs_hz
            .iter()
            .map(|&f| {
                if !self.response_into(Complex64::from_polar(1.0, 2.0 * PI * f * ts), &mut buf) {
                    return Err(LtiError::Singular(format!(
                        "frequency {f} Hz coincides with a controller pole"
                    )));
                }
                Ok(Mat::from_fn(m, p, |i, j| buf[i * p + j]))
            })
            .collect()
    }
}

/// The channels' roll-offs as one model from the measured outputs to one filtered signal per
/// channel ([`crate::pid::Rolloff::realisation`]; a channel without one passes its output).
fn rolloff_bank(
    settings: &PidSettings,
    outputs: &[String],
    filtered: &[String],
) -> Result<StateSpace, LtiError> {
    let ts = settings.ts;
    let filters: Vec<Option<Rolloff>> = settings
        .channels
        .iter()
        .map(|c| c.rolloff_hz.map(|f| Rolloff::butterworth(f, ts)))
        .collect();
    let n = 2 * filters.iter().flatten().count();
    let (p, m) = (settings.noutputs, settings.channels.len());
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, p);
    let mut c = Mat::<f64>::zeros(m, n);
    let mut d = Mat::<f64>::zeros(m, p);
    let mut at = 0;
    for (i, (ch, f)) in settings.channels.iter().zip(&filters).enumerate() {
        let Some(f) = f else {
            d[(i, ch.output)] = 1.0;
            continue;
        };
        let (fa, fb, fc, fd) = f.realisation();
        for r in 0..2 {
            for col in 0..2 {
                a[(at + r, at + col)] = fa[r][col];
            }
            b[(at + r, ch.output)] = fb[r];
            c[(i, at + r)] = fc[r];
        }
        d[(i, ch.output)] = fd;
        at += 2;
    }
    StateSpace::new(
        Domain::Discrete { ts },
        a,
        b,
        c,
        d,
        outputs.to_vec(),
        filtered.to_vec(),
    )
}

fn names(what: &'static str, list: &[String], expected: usize) -> Result<(), LinearError> {
    if list.len() == expected {
        Ok(())
    } else {
        Err(LinearError::Names {
            what,
            expected,
            found: list.len(),
        })
    }
}

/// `core` (`m` outputs) followed by `u(k) = v(k) - sum_i alpha_i u(k-i)` on each output, with
/// the state `[x_core; u(k-1); ...; u(k-nw)]`.
fn series_filter(core: &StateSpace, filter: &[f64]) -> Result<StateSpace, LtiError> {
    let nw = filter.len().saturating_sub(1);
    if nw == 0 {
        return Ok(core.clone());
    }
    let (nc, m, p) = (core.nstates(), core.noutputs(), core.ninputs());
    let n = nc + nw * m;
    // u = Cu x + Du y
    let mut cu = Mat::<f64>::zeros(m, n);
    for i in 0..m {
        for j in 0..nc {
            cu[(i, j)] = core.c()[(i, j)];
        }
        for l in 1..=nw {
            cu[(i, nc + (l - 1) * m + i)] = -filter[l];
        }
    }
    let du = core.d().clone();
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, p);
    for r in 0..nc {
        for c in 0..nc {
            a[(r, c)] = core.a()[(r, c)];
        }
        for c in 0..p {
            b[(r, c)] = core.b()[(r, c)];
        }
    }
    for i in 0..m {
        for c in 0..n {
            a[(nc + i, c)] = cu[(i, c)];
        }
        for c in 0..p {
            b[(nc + i, c)] = du[(i, c)];
        }
    }
    for l in 1..nw {
        for i in 0..m {
            a[(nc + l * m + i, nc + (l - 1) * m + i)] = 1.0;
        }
    }
    StateSpace::new(
        core.domain(),
        a,
        b,
        cu,
        du,
        core.inputs().to_vec(),
        core.outputs().to_vec(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Controller;
    use crate::design::{full_loop_matrix, DesignConfig};
    use crate::lqg::{Lqg, LqgSettings};
    use crate::measurement::MeasurementCheck;
    use crate::mpc::controller::{RepetitiveMpc, RuntimeOptions, SaturationHandling};
    use crate::pid::{AntiWindup, PidChannel};
    use avc_ident::model_io::read_model;
    use std::path::Path;

    /// `x(k+1) = A x + B y`, `u = C x + D y` stepped on `y`.
    fn step_all(sys: &StateSpace, ys: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = sys.nstates();
        let mut x = vec![0.0; n];
        ys.iter()
            .map(|y| {
                let u: Vec<f64> = (0..sys.noutputs())
                    .map(|i| {
                        (0..n).map(|j| sys.c()[(i, j)] * x[j]).sum::<f64>()
                            + (0..y.len()).map(|j| sys.d()[(i, j)] * y[j]).sum::<f64>()
                    })
                    .collect();
                x = (0..n)
                    .map(|i| {
                        (0..n).map(|j| sys.a()[(i, j)] * x[j]).sum::<f64>()
                            + (0..y.len()).map(|j| sys.b()[(i, j)] * y[j]).sum::<f64>()
                    })
                    .collect();
                u
            })
            .collect()
    }

    /// The online controller's commands for the measurements `ys`.
    fn online(c: &mut dyn Controller, ys: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let mut u = vec![0.0; c.ninputs()];
        ys.iter()
            .map(|y| {
                c.step(y, &mut u);
                u.clone()
            })
            .collect()
    }

    /// A deterministic, broadband measurement sequence (a sum of incommensurate tones).
    fn measurements(len: usize, p: usize, scale: f64) -> Vec<Vec<f64>> {
        (0..len)
            .map(|k| {
                (0..p)
                    .map(|i| {
                        let t = k as f64;
                        scale
                            * ((0.0931 * t + i as f64).sin()
                                + 0.5 * (0.61 * t).cos()
                                + 0.3 * (2.17 * t + 0.4).sin())
                    })
                    .collect()
            })
            .collect()
    }

    fn appendix_a_design(config: &DesignConfig) -> RepetitiveDesign {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/appendix_a");
        let plant = read_model(&root.join("plant.json")).unwrap();
        let dist = read_model(&root.join("disturbance.json")).unwrap();
        RepetitiveDesign::new(&plant, &dist, config).unwrap()
    }

    fn max_rel_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
        let scale = b
            .iter()
            .flatten()
            .fold(0.0f64, |s, v| s.max(v.abs()))
            .max(1e-300);
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
            / scale
    }

    /// The realisation stepped on a measurement sequence gives the online MPC's commands
    /// (steady observer, no DRC, constraints off, the paper's saturation handling: no clamping)
    /// to 1e-10 of their largest magnitude, for the paper's 2-state internal model and the full
    /// 12-state one (whose controller is itself unstable, two poles at |z| = 1.18: a short run;
    /// 1e-9 there, the online controller recomputes `u_f = Gamma(q^-1) u` from the command
    /// history, whose 12th-order sum cancels about three digits: 1.7e-10 seen).
    #[test]
    fn mpc_realisation_steps_like_the_online_controller() {
        for (internal_model, steps, unstable, tol) in
            [("osc103.86", 3000, 0, 1e-10), ("full", 300, 2, 1e-9)]
        {
            let config = DesignConfig {
                internal_model: internal_model.into(),
                ..DesignConfig::default()
            };
            let d = appendix_a_design(&config);
            let k = LinearController::repetitive_mpc(&d).unwrap();
            assert_eq!(k.unstable_poles(), unstable, "{internal_model}");
            let ys = measurements(steps, 1, 1e-3);
            let want: Vec<Vec<f64>> = {
                let opts = RuntimeOptions {
                    drc: false,
                    time_varying_observer: false,
                    constrained: false,
                    saturation: SaturationHandling::Paper,
                    measurement: MeasurementCheck::off(),
                    ..RuntimeOptions::from_design(&d)
                };
                online(&mut RepetitiveMpc::new(&d, opts).unwrap(), &ys)
            };
            let got = step_all(k.state_space(), &ys);
            let e = max_rel_diff(&got, &want);
            assert!(e < tol, "{internal_model}: relative difference {e:.3e}");
            // the commands are not trivially small
            assert!(want.iter().flatten().any(|v| v.abs() > 1e-3));
        }
    }

    /// With the plant, `K(z)` closes the loop of `full_loop_matrix`: the same eigenvalues.
    #[test]
    fn mpc_loop_with_the_design_plant_has_the_full_loop_eigenvalues() {
        let d = appendix_a_design(&DesignConfig::default());
        let k = LinearController::repetitive_mpc(&d).unwrap();
        let (g, ks) = (&d.plant.sys, k.state_space());
        let (n, nk) = (g.nstates(), ks.nstates());
        // x+ = A x + B u, xi+ = Ak xi + Bk C x, u = Ck xi (Dk = 0)
        let mut t = Mat::<f64>::zeros(n + nk, n + nk);
        let bck = g.b() * ks.c();
        let bkc = ks.b() * g.c();
        for r in 0..n + nk {
            for c in 0..n + nk {
                t[(r, c)] = match (r < n, c < n) {
                    (true, true) => g.a()[(r, c)],
                    (true, false) => bck[(r, c - n)],
                    (false, true) => bkc[(r - n, c)],
                    (false, false) => ks.a()[(r - n, c - n)],
                };
            }
        }
        let radius = |m: &Mat<f64>| {
            m.eigenvalues()
                .unwrap()
                .iter()
                .fold(0.0f64, |r, z| r.max(z.norm()))
        };
        let full = full_loop_matrix(g, &d.aug, &d.mpc.k, &d.kalman_gain);
        assert_eq!(full.nrows(), t.nrows());
        let (a, b) = (radius(&t), radius(&full));
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        assert!(
            (a - d.full_loop_radius).abs() < 1e-6,
            "{a} vs {}",
            d.full_loop_radius
        );
    }

    /// The frequency response (core pole–residue form over the scalar Gamma) against the
    /// realisation's Hessenberg response: the two agree to 1e-7 relative (3e-9 seen; the
    /// 10-state realisation with the lightly damped `Gamma^-1` is the less well-conditioned).
    #[test]
    fn frequency_response_matches_the_realisation() {
        let d = appendix_a_design(&DesignConfig::default());
        let k = LinearController::repetitive_mpc(&d).unwrap();
        let freqs: Vec<f64> = (1..400).map(|i| i as f64 * 2.5).collect();
        let fast = k.frequency_response(&freqs).unwrap();
        let slow = k.state_space().freqresp(&freqs).unwrap();
        for (a, b) in fast.iter().zip(&slow) {
            for i in 0..a.nrows() {
                for j in 0..a.ncols() {
                    let e = (a[(i, j)] - b[(i, j)]).norm();
                    assert!(
                        e <= 1e-7 * b[(i, j)].norm(),
                        "{}: {} vs {}",
                        e,
                        a[(i, j)],
                        b[(i, j)]
                    );
                }
            }
        }
        assert_eq!(k.shape(), (2, 1));
        assert_eq!(k.poles().len(), k.state_space().nstates());
    }

    /// PID and LQG realisations step like the online controllers (far from their limits); the
    /// PID with a roll-off on one channel and none on the other.
    #[test]
    fn pid_and_lqg_realisations_step_like_the_controllers() {
        let ys = measurements(2000, 1, 1e-4);
        let run = |c: &mut dyn Controller| online(c, &ys);
        let settings = PidSettings {
            ts: 5e-4,
            noutputs: 1,
            channels: vec![
                PidChannel {
                    output: 0,
                    kp: 20.0,
                    ki: -380.0,
                    kd: -0.05,
                    derivative_filter: 2e-4,
                    rolloff_hz: Some(150.0),
                    u_max: f64::INFINITY,
                },
                PidChannel {
                    output: 0,
                    kp: 33.0,
                    ki: 88.0,
                    kd: -0.04,
                    derivative_filter: 0.0,
                    rolloff_hz: None,
                    u_max: f64::INFINITY,
                },
            ],
            anti_windup: AntiWindup::Clamping,
            measurement: MeasurementCheck::off(),
        };
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let k = LinearController::pid(&settings, &names(&["ldv"]), &names(&["p1", "p2"])).unwrap();
        let want = run(&mut Pid::new(settings).unwrap());
        let e = max_rel_diff(&step_all(k.state_space(), &ys), &want);
        assert!(e < 1e-10, "pid: {e:.3e}");

        let d = appendix_a_design(&DesignConfig::default());
        let plant = &d.plant.sys;
        for form in [EstimateForm::Current, EstimateForm::Predicted] {
            let s = LqgSettings {
                output_weight: Mat::<f64>::identity(1, 1) * faer::Scale(1e4),
                input_weight: Mat::<f64>::identity(2, 2),
                process_noise: Mat::<f64>::identity(1, 1),
                measurement_noise: Mat::<f64>::identity(1, 1) * faer::Scale(1e-6),
                u_max: vec![1e12; 2],
                form,
                measurement: MeasurementCheck::off(),
            };
            let mut lqg = Lqg::new(plant, &d.plant.h, &s).unwrap();
            let k = LinearController::lqg(plant, lqg.design(), form).unwrap();
            let want = run(&mut lqg);
            let e = max_rel_diff(&step_all(k.state_space(), &ys), &want);
            assert!(e < 1e-10, "lqg {form:?}: {e:.3e}");
        }
    }
}
