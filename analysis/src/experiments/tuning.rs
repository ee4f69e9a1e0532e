//! How the baselines are tuned: reproducible, deterministic procedures, seconds in release.
//!
//! **PID** ([`tune_pid`], paper Remark 3: "tune the PID to its best first"; the paper tunes
//! "each of the input channels separately"). Per actuator channel
//! `u_i = -(Kp_i e + Ki_i int e + Kd_i D e)`, `e = F(q) y` the measured output behind the
//! roll-off `F` (`control::pid`: second-order Butterworth at [`PID_ROLLOFF_HZ`], Tustin
//! prewarped; derivative filter `Tf` = [`PID_DERIVATIVE_FILTER_S`], clamping anti-windup, limit
//! = the amplifier's in design units). The six gains minimise the output RMS of the *pulse test
//! on the rig* (the bench's truth loop: the first period of the pulse scenario, 5.5 s, with the
//! limit), subject to the two limits a commissioned PID meets on the rig ([`pid_loop`], the
//! loop of `avc predict --rig`: truth ZOH, delays, command scale):
//! - a stable loop with a margin: spectral radius `<= 1 - ` [`PID_STABILITY_MARGIN`] (the
//!   integrators' equilibrium at `z = 1` left out, [`PidLoop::radius`]), so every transient
//!   decays within a second and a run settles;
//! - no spillover: `|T| / |G_d| <= ` [`PID_MAX_AMPLIFICATION_DB`] at every line (a modulus
//!   margin of 0.5), at the unmodelled modes above the band (416, 688 Hz on the default rig)
//!   as anywhere.
//!
//! A gain set outside a limit is never simulated: it costs more than any admissible one, the
//! more the further outside (`PidLoop::violation`), so the search first moves into the limits
//! (from the open loop, which may itself decay too slowly) and then minimises the RMS; no
//! admissible set found is a named error. The roll-off's cut-off is
//! a commissioning choice, not searched: above the band the pulse test excites (modes 1 and 2
//! of the default rig, 16 and 77 Hz) and well below the first unmodelled mode (416 Hz, where it
//! attenuates 18 dB); `analysis/examples/pid_rolloff.rs` compares cut-offs and no roll-off.
//! Search: a compass (coordinate pattern) search from no control, steps initially half the gain
//! scales `Kp0 = u_max / max|y_open|`, `Ki0 = Kp0 w_1`, `Kd0 = Kp0 / w_1` (`w_1` the truth's
//! first mode); each sweep tries `+-step` on every gain in order and keeps any improvement; a
//! sweep without one halves the steps; it stops after [`PID_HALVINGS`] halvings.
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
use crate::predict::truth::truth_closed_loop;
use crate::sim::{Role, Run};
use avc_control::linear::LinearController;
use avc_control::pid::{AntiWindup, Pid, PidChannel, PidSettings};
use avc_control::riccati::eigenvalues_by_modulus;

/// Time constant of the PID's derivative filter, s (a first-order low-pass at 500 Hz).
pub const PID_DERIVATIVE_FILTER_S: f64 = 1.0 / (2.0 * std::f64::consts::PI * 500.0);
/// Cut-off of the PID's roll-off on the measurement, Hz (`control::pid::Rolloff`).
pub const PID_ROLLOFF_HZ: f64 = 150.0;
/// Required stability margin of the PID's loop on the truth: radius `<= 1 - margin`
/// ([`PidLoop::radius`]; 5e-4 is a decay time of at most 1 s at 2 kHz).
pub const PID_STABILITY_MARGIN: f64 = 5e-4;
/// Largest amplification `|T| / |G_d|` the PID's loop may cause at any line, dB (6 dB: the
/// sensitivity peak `|S| <= 2` of a modulus margin of 0.5).
pub const PID_MAX_AMPLIFICATION_DB: f64 = 6.0;
/// Spacing of the lines of the PID's spillover check, Hz ([`pid_loop`] adds the lightly damped
/// closed-loop modes' own frequencies).
pub const PID_CHECK_STEP_HZ: f64 = 0.5;
/// The cost of gains outside the loop limits: this plus their [`PidLoop::violation`], above any
/// pulse-test RMS ratio of admissible gains, so that the search moves from inadmissible gains
/// (the open loop itself, when its slowest mode decays slower than the margin) towards the
/// limits before it minimises the RMS.
const INADMISSIBLE: f64 = 1e6;
/// Eigenvalues this close to `z = 1` are the integrators' equilibrium ([`PidLoop::radius`]).
pub const INTEGRATOR_TOL: f64 = 1e-6;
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
    /// Output RMS of the pulse test on the rig over the open loop's (`None`: fixed).
    pub cost_ratio: Option<f64>,
    /// Pulse tests simulated by the search.
    pub evaluations: usize,
    /// The tuned loop on the truth (`None`: fixed gains, not checked).
    pub truth: Option<PidLoop>,
}

impl PidTuning {
    /// Given gains, not tuned.
    pub fn fixed_gains(settings: PidSettings) -> Self {
        Self {
            settings,
            cost_ratio: None,
            evaluations: 0,
            truth: None,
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

/// The PID's loop on the rig's truth model as the simulator runs it
/// ([`crate::predict::truth_closed_loop`]: ZOH, delays, command scale; no noise, no limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidLoop {
    /// Largest eigenvalue modulus of the loop with the integrators' equilibrium left out: up
    /// to one eigenvalue per channel within [`INTEGRATOR_TOL`] of `z = 1`. On a velocity output
    /// the plant's zero at `z = 1` cancels each integrator, and a constant integral with the
    /// static deflection it causes is an equilibrium of the loop, not a growing mode.
    pub radius: f64,
    /// Largest eigenvalue modulus of the whole loop (the integrators' included).
    pub full_radius: f64,
    /// Largest closed- over open-loop magnitude `|T| / |G_d|` (disturbance -> measured output)
    /// on the check lines, dB, and its line, Hz.
    pub worst_db: f64,
    pub worst_hz: f64,
}

impl PidLoop {
    /// How far the loop lies outside the limits of the tuning, 0 inside both:
    /// `max(0, radius - (1 - m)) / m + max(0, worst_db - A) / A` with `m` =
    /// [`PID_STABILITY_MARGIN`] and `A` = [`PID_MAX_AMPLIFICATION_DB`].
    pub fn violation(&self) -> f64 {
        let m = PID_STABILITY_MARGIN;
        let a = PID_MAX_AMPLIFICATION_DB;
        (self.radius - (1.0 - m)).max(0.0) / m + (self.worst_db - a).max(0.0) / a
    }

    /// Inside both limits of the tuning: `radius <= 1 - PID_STABILITY_MARGIN` and
    /// `worst_db <= PID_MAX_AMPLIFICATION_DB`.
    pub fn admissible(&self) -> bool {
        self.violation() == 0.0
    }
}

/// The loop of `pid` (design units) on the truth of `ctx` ([`PidLoop`]). The check lines: every
/// [`PID_CHECK_STEP_HZ`] from one step to the Nyquist frequency, and the frequency of every
/// closed-loop eigenvalue with modulus above 0.99 (a lightly damped closed-loop mode peaks
/// there, narrower than the grid).
pub fn pid_loop(ctx: &Bench, pid: &PidSettings) -> Result<PidLoop, ExperimentError> {
    let setup = ctx.setup();
    let loop_error = |e: &dyn std::fmt::Display| {
        ExperimentError::Tuning(format!("the PID's loop on the truth: {e}"))
    };
    let k = LinearController::pid(pid, &setup.measured, &setup.actuators)
        .map_err(|e| loop_error(&e))?;
    let (closed, open) = truth_closed_loop(ctx, &k).map_err(|e| loop_error(&e))?;
    let mut eig = eigenvalues_by_modulus(closed.a()).map_err(|e| loop_error(&e))?;
    let full_radius = eig.first().map_or(0.0, |z| z.norm());
    let ts = 1.0 / ctx.fs_hz();
    let nyquist = 0.5 / ts;
    let count = (nyquist / PID_CHECK_STEP_HZ).floor() as usize;
    let mut lines: Vec<f64> = (1..=count).map(|k| k as f64 * PID_CHECK_STEP_HZ).collect();
    lines.extend(
        eig.iter()
            .filter(|z| z.norm() > 0.99 && z.im > 0.0)
            .map(|z| z.arg() / (2.0 * std::f64::consts::PI * ts)),
    );
    let one = num_complex::Complex64::new(1.0, 0.0);
    eig.sort_by(|a, b| (a - one).norm().total_cmp(&(b - one).norm()));
    let integrators = eig
        .iter()
        .take(pid.channels.len())
        .take_while(|z| (*z - one).norm() <= INTEGRATOR_TOL)
        .count();
    let radius = eig[integrators..]
        .iter()
        .fold(0.0f64, |r, z| r.max(z.norm()));
    let (mut worst_db, mut worst_hz) = (f64::NEG_INFINITY, f64::NAN);
    let (t, g) = (closed.freqresp(&lines)?, open.freqresp(&lines)?);
    for ((t, g), &f) in t.iter().zip(&g).zip(&lines) {
        for i in 0..t.nrows() {
            for j in 0..t.ncols() {
                let db = 20.0 * (t[(i, j)].norm() / g[(i, j)].norm()).log10();
                // NaN (0 / 0) counts as the worst
                let db = if db.is_nan() { f64::INFINITY } else { db };
                if db > worst_db {
                    worst_db = db;
                    worst_hz = f;
                }
            }
        }
    }
    Ok(PidLoop {
        radius,
        full_radius,
        worst_db,
        worst_hz,
    })
}

fn output_rms(run: &Run) -> f64 {
    let y = run
        .with_role(Role::Output)
        .next()
        .map(|c| c.data.as_slice())
        .unwrap_or(&[]);
    (y.iter().map(|v| v * v).sum::<f64>() / y.len().max(1) as f64).sqrt()
}

/// Tune the PID on the pulse test (the module documentation states the procedure), with the
/// roll-off at [`PID_ROLLOFF_HZ`].
pub fn tune_pid(ctx: &Bench) -> Result<PidTuning, ExperimentError> {
    tune_pid_with(ctx, Some(PID_ROLLOFF_HZ))
}

/// [`tune_pid`] with the roll-off at `rolloff_hz` (`None`: without one).
pub fn tune_pid_with(ctx: &Bench, rolloff_hz: Option<f64>) -> Result<PidTuning, ExperimentError> {
    let sim = ctx.closed_loop()?;
    let w = ctx.disturbance(Scenario::Pulse, Some(PID_TEST_S))?;
    let setup = ctx.setup();
    let u_max = setup.u_max / ctx.command_scale;
    let ts = ctx.design.config.ts;
    let (m, p) = (setup.actuators.len(), setup.measured.len());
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
                rolloff_hz,
                u_max,
            })
            .collect(),
        anti_windup: AntiWindup::Clamping,
        measurement: ctx.measurement_check(),
    };
    let mut evaluations = 0usize;
    let mut cost = |x: &[f64]| -> Result<f64, ExperimentError> {
        let s = settings_of(x);
        let violation = pid_loop(ctx, &s)?.violation();
        if violation > 0.0 {
            return Ok(INADMISSIBLE + violation);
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
    if best >= INADMISSIBLE {
        return Err(ExperimentError::Tuning(format!(
            "no PID gains inside the loop limits found (radius <= {}, amplification <= {} dB; \
             closest: {:.3e} over)",
            1.0 - PID_STABILITY_MARGIN,
            PID_MAX_AMPLIFICATION_DB,
            best - INADMISSIBLE
        )));
    }
    let settings = settings_of(&x);
    let truth = pid_loop(ctx, &settings)?;
    Ok(PidTuning {
        settings,
        cost_ratio: Some(best),
        evaluations,
        truth: Some(truth),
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
