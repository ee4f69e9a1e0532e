//! How the baselines are tuned: reproducible, deterministic procedures, seconds in release.
//!
//! **PID** ([`tune_pid`], paper Remark 3: "tune the PID to its best first"). Per actuator channel
//! `u_i = -(Kp_i y + Ki_i int y + Kd_i D y)` on the measured output (`control::pid`, derivative
//! filter `Tf` = [`PID_DERIVATIVE_FILTER_S`], clamping anti-windup, limit = the amplifier's in
//! design units). The six gains minimise the output RMS of the *pulse test on the design model*
//! (the first period of the pulse scenario, 5.5 s, noise-free, with the limit), subject to a
//! strictly stable linear loop (spectral radius of plant + PID < 1 - [`PID_STABILITY_MARGIN`]).
//! Search: a compass (coordinate pattern) search from no control, steps initially half the gain
//! scales `Kp0 = u_max / max|y_open|`, `Ki0 = Kp0 w_1`, `Kd0 = Kp0 / w_1` (`w_1` the design
//! plant's first mode); each sweep tries `+-step` on every gain in order and keeps any
//! improvement; a sweep without one halves the steps; it stops after [`PID_HALVINGS`] halvings.
//!
//! **LQG** ([`tune_lqg`], paper Figs 15–16: "LQG tuned so that both spend the same time in
//! saturation"). `control::lqg` on the design model with `Qy = q I`, `R = I`, the design's
//! observer noise model ([`Bench::lqg_controller`]), clipped at the limit. The output weight `q` is found by bisection on `log10 q` so that the LQG's time in
//! saturation in the saturation scenario (on the truth model, as run) equals the repetitive
//! MPC's (without DRC): the bracket `[10^0, 10^12]` is widened by 4 decades until it holds the
//! target (a weight whose Riccati equation fails counts as saturating all the time), then halved [`LQG_BISECTIONS`] times (or until the times agree to one sample).
//! Time in saturation is the largest over the actuators ([`crate::evaluate::saturation`]).

use super::bench::Bench;
use super::error::ExperimentError;
use super::scenario::Scenario;
use crate::evaluate::saturation;
use crate::sim::{Role, Run};
use avc_control::pid::{AntiWindup, Pid, PidChannel, PidSettings};
use avc_control::riccati::eigenvalues_by_modulus;
use avc_ident::lti::StateSpace;
use faer::Mat;

/// Time constant of the PID's derivative filter, s (a first-order low-pass at 500 Hz).
pub const PID_DERIVATIVE_FILTER_S: f64 = 1.0 / (2.0 * std::f64::consts::PI * 500.0);
/// Required stability margin of the linear PID loop (spectral radius < 1 - margin).
pub const PID_STABILITY_MARGIN: f64 = 1e-6;
/// Step halvings of the PID pattern search.
pub const PID_HALVINGS: usize = 10;
/// Bisection steps of the LQG weight search.
pub const LQG_BISECTIONS: usize = 30;
/// Decades of the LQG weight scan, `q = 10^0 .. 10^LQG_DECADES`.
pub const LQG_DECADES: usize = 12;
/// Length of the PID pulse test, s (the first pulse period plus its 0.5 s delay).
pub const PID_TEST_S: f64 = 5.5;

/// The PID baseline and how it came about.
#[derive(Clone, Debug, PartialEq)]
pub struct PidTuning {
    /// The gains in use (design units).
    pub settings: PidSettings,
    /// Output RMS of the pulse test on the design model over the open loop's (`None`: fixed).
    pub cost_ratio: Option<f64>,
    /// Pulse tests simulated by the search.
    pub evaluations: usize,
}

impl PidTuning {
    pub(crate) fn fixed(settings: PidSettings) -> Self {
        Self {
            settings,
            cost_ratio: None,
            evaluations: 0,
        }
    }
}

/// The LQG baseline's weight and how it came about.
#[derive(Clone, Debug, PartialEq)]
pub struct LqgTuning {
    /// Output weight `q` (`Qy = q I`, `R = I`).
    pub output_weight: f64,
    /// Time in saturation of the MPC that was matched, s (`None`: fixed weight).
    pub target_saturation_s: Option<f64>,
    /// The LQG's time in saturation at `output_weight`, s.
    pub saturation_s: Option<f64>,
    /// Saturation-scenario runs simulated by the search.
    pub evaluations: usize,
}

impl LqgTuning {
    pub(crate) fn fixed(q: f64) -> Self {
        Self {
            output_weight: q,
            target_saturation_s: None,
            saturation_s: None,
            evaluations: 0,
        }
    }
}

/// Eigenvalues this close to `z = 1` are left out of [`pid_loop_radius`].
pub const INTEGRATOR_TOL: f64 = 1e-7;

/// Spectral radius of the linear loop of the discrete plant `(A, B, C)` with the PID of
/// `control::pid` on output 0 (every channel reads it), state `[x; ts sum e; e(k-1); D(k-1)]`.
/// The eigenvalue at `z = 1` (within [`INTEGRATOR_TOL`]) is left out: on a velocity output the
/// plant's zero at `z = 1` cancels the integrator, and a constant integral with the static
/// deflection it causes is an equilibrium of the loop, not a growing mode.
pub fn pid_loop_radius(plant: &StateSpace, pid: &PidSettings) -> Result<f64, ExperimentError> {
    let (a, b, c) = (plant.a(), plant.b(), plant.c());
    let n = plant.nstates();
    let dim = n + 3;
    let ts = pid.ts;
    let mut u = Mat::<f64>::zeros(pid.channels.len(), dim);
    for (i, ch) in pid.channels.iter().enumerate() {
        let alpha = ch.derivative_filter / (ch.derivative_filter + ts);
        let beta = (1.0 - alpha) / ts;
        for j in 0..n {
            u[(i, j)] = -(ch.kp + ch.ki * ts + ch.kd * beta) * c[(ch.output, j)];
        }
        u[(i, n)] = -ch.ki;
        u[(i, n + 1)] = ch.kd * beta;
        u[(i, n + 2)] = -ch.kd * alpha;
    }
    let bu = b * &u;
    let ch0 = pid.channels.first().ok_or(ExperimentError::Tuning(
        "the PID has no channel".to_string(),
    ))?;
    let alpha = ch0.derivative_filter / (ch0.derivative_filter + ts);
    let beta = (1.0 - alpha) / ts;
    let mut t = Mat::<f64>::zeros(dim, dim);
    for r in 0..n {
        for col in 0..dim {
            t[(r, col)] = bu[(r, col)] + if col < n { a[(r, col)] } else { 0.0 };
        }
    }
    for j in 0..n {
        let cj = c[(ch0.output, j)];
        t[(n, j)] = ts * cj;
        t[(n + 1, j)] = cj;
        t[(n + 2, j)] = beta * cj;
    }
    t[(n, n)] = 1.0;
    t[(n + 2, n + 1)] = -beta;
    t[(n + 2, n + 2)] = alpha;
    let eig = eigenvalues_by_modulus(&t)
        .map_err(|e| ExperimentError::Tuning(format!("PID loop eigenvalues: {e}")))?;
    Ok(eig
        .iter()
        .filter(|z| (*z - num_complex::Complex64::new(1.0, 0.0)).norm() > INTEGRATOR_TOL)
        .fold(0.0, |r, z| r.max(z.norm())))
}

fn output_rms(run: &Run) -> f64 {
    let y = run
        .with_role(Role::Output)
        .next()
        .map(|c| c.data.as_slice())
        .unwrap_or(&[]);
    (y.iter().map(|v| v * v).sum::<f64>() / y.len().max(1) as f64).sqrt()
}

/// Tune the PID on the pulse test (the module documentation states the procedure).
pub fn tune_pid(ctx: &Bench) -> Result<PidTuning, ExperimentError> {
    let sim = ctx.closed_loop()?;
    let w = ctx.disturbance(Scenario::Pulse, Some(PID_TEST_S))?;
    let setup = ctx.setup();
    let u_max = setup.u_max / ctx.command_scale;
    let ts = ctx.design.config.ts;
    let (m, p) = (setup.actuators.len(), setup.measured.len());
    // the loop the PID closes, in design units: truth actuators -> measured outputs
    let act: Vec<&str> = setup.actuators.iter().map(String::as_str).collect();
    let meas: Vec<&str> = setup.measured.iter().map(String::as_str).collect();
    let seen = ctx.plant.select(&act, &meas)?;
    let seen = StateSpace::new(
        seen.domain(),
        seen.a().clone(),
        seen.b() * faer::Scale(ctx.command_scale),
        seen.c().clone(),
        seen.d() * faer::Scale(ctx.command_scale),
        seen.inputs().to_vec(),
        seen.outputs().to_vec(),
    )?;
    let mut open_loop = ctx.open_loop();
    let open = sim.run(open_loop.as_mut(), &[&w])?;
    let open_rms = output_rms(&open);
    let peak = open
        .with_role(Role::Output)
        .next()
        .map_or(0.0, |c| c.data.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    if !(open_rms > 0.0 && peak > 0.0) {
        return Err(ExperimentError::Tuning(
            "the pulse test does not move the output".to_string(),
        ));
    }
    let w1 = 2.0 * std::f64::consts::PI * ctx.modes_hz.first().copied().unwrap_or(16.0);
    let kp0 = u_max / peak;
    let scales = [kp0, kp0 * w1, kp0 / w1];
    let settings_of = |x: &[f64]| PidSettings {
        ts,
        noutputs: p,
        channels: (0..m)
            .map(|i| PidChannel {
                output: 0,
                kp: x[3 * i],
                ki: x[3 * i + 1],
                kd: x[3 * i + 2],
                derivative_filter: PID_DERIVATIVE_FILTER_S,
                u_max,
            })
            .collect(),
        anti_windup: AntiWindup::Clamping,
        measurement: ctx.measurement_check(),
    };
    let mut evaluations = 0usize;
    let mut cost = |x: &[f64]| -> Result<f64, ExperimentError> {
        let s = settings_of(x);
        if pid_loop_radius(&seen, &s)? >= 1.0 - PID_STABILITY_MARGIN {
            return Ok(f64::INFINITY);
        }
        evaluations += 1;
        let mut pid = ctx.scaled(Box::new(Pid::new(s)?));
        let run = sim.run(pid.as_mut(), &[&w])?;
        let c = output_rms(&run) / open_rms;
        Ok(if c.is_finite() { c } else { f64::INFINITY })
    };
    let mut x = vec![0.0; 3 * m];
    let mut best = cost(&x)?;
    let mut steps: Vec<f64> = (0..3 * m).map(|j| 0.5 * scales[j % 3]).collect();
    let mut halvings = 0;
    while halvings < PID_HALVINGS {
        let mut improved = false;
        for j in 0..x.len() {
            for sign in [1.0, -1.0] {
                let mut trial = x.clone();
                trial[j] += sign * steps[j];
                let c = cost(&trial)?;
                if c < best {
                    best = c;
                    x = trial;
                    improved = true;
                    break;
                }
            }
        }
        if !improved {
            halvings += 1;
            for s in &mut steps {
                *s *= 0.5;
            }
        }
    }
    Ok(PidTuning {
        settings: settings_of(&x),
        cost_ratio: Some(best),
        evaluations,
    })
}

/// Largest time in saturation over the actuators of a run, s.
pub fn saturation_time(run: &Run, u_max: f64) -> Result<f64, ExperimentError> {
    let fs = 1.0 / run.ts();
    run.with_role(Role::Applied)
        .map(|c| Ok(saturation(&c.data, u_max, fs)?.time_s))
        .try_fold(0.0f64, |m, t: Result<f64, ExperimentError>| Ok(m.max(t?)))
}

/// Tune the LQG weight by bisection on the MPC's time in saturation (module documentation).
pub fn tune_lqg(ctx: &Bench) -> Result<LqgTuning, ExperimentError> {
    let sim = ctx.closed_loop()?;
    let w = ctx.disturbance(Scenario::Saturation, None)?;
    let u_max = ctx.setup.u_max;
    let mut mpc = ctx.mpc(false, None)?;
    let target = saturation_time(&sim.run(mpc.as_mut(), &[&w])?, u_max)?;
    let mut evaluations = 0usize;
    let mut time_at = |log_q: f64| -> Result<f64, ExperimentError> {
        evaluations += 1;
        // a weight the Riccati solver cannot handle counts as too aggressive
        let Ok(lqg) = ctx.lqg_controller(10f64.powf(log_q)) else {
            return Ok(f64::INFINITY);
        };
        let mut c = ctx.scaled(Box::new(lqg));
        saturation_time(&sim.run(c.as_mut(), &[&w])?, u_max)
    };
    // scan: one run per decade; the first decade where the time crosses the target brackets it
    let grid: Vec<f64> = (0..=LQG_DECADES).map(|k| k as f64).collect();
    let times = grid
        .iter()
        .map(|&lq| time_at(lq))
        .collect::<Result<Vec<_>, _>>()?;
    let (mut best_q, mut best_t) = grid
        .iter()
        .zip(&times)
        .map(|(q, t)| (*q, *t))
        .min_by(|a, b| (a.1 - target).abs().total_cmp(&(b.1 - target).abs()))
        .unwrap_or((0.0, f64::INFINITY));
    if let Some(k) = (1..grid.len()).find(|&k| times[k - 1] < target && times[k] >= target) {
        let (mut lo, mut hi) = (grid[k - 1], grid[k]);
        let sample = ctx.design.config.ts;
        for _ in 0..LQG_BISECTIONS {
            if (best_t - target).abs() < 0.5 * sample {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let t = time_at(mid)?;
            if (t - target).abs() < (best_t - target).abs() {
                best_q = mid;
                best_t = t;
            }
            if t < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }
    Ok(LqgTuning {
        output_weight: 10f64.powf(best_q),
        target_saturation_s: Some(target),
        saturation_s: Some(best_t),
        evaluations,
    })
}
