//! Per-channel discrete PID baseline with a roll-off filter, derivative filter and anti-windup
//! (issues 7 and 17).
//!
//! Each actuator channel `i` reads one measured output `y = y[output_i]` (regulation to zero),
//! passes it through its optional **roll-off** `e = F(q) y` and commands, with `w` the
//! unsaturated controller output,
//!
//! ```text
//! s(k)  = s(k-1) + Ki Ts e(k)                                  (rectangular integral, incl. e(k))
//! D(k)  = alpha D(k-1) + (1 - alpha) (e(k) - e(k-1)) / Ts,      alpha = Tf / (Tf + Ts)
//! w(k)  = Kp e(k) + s(k) + Kd D(k),      u_i(k) = clamp(-w(k), -u_max, u_max)
//! ```
//!
//! `D` is the backward difference passed through the first-order low-pass `1 / (Tf s + 1)`
//! (backward Euler); `Tf = 0` gives the raw difference, so with `Tf = 0`, no roll-off and no
//! saturation the law is exactly the reference's `u_i = -(Kp y + Ki sum(y) Ts + Kd dy/Ts)`
//! (REFERENCE.md section 7). `e(-1) = 0`, `s(-1) = 0`, `D(-1) = 0`.
//!
//! **Roll-off** ([`Rolloff`]): the measurement filter of a commissioned PID, which keeps the
//! loop gain off the unmodelled modes above the band it controls (the second-order filter
//! `1 / (1 + s Tf + (s Tf)^2 / 2)` of the measured signal in Astrom and Hagglund, *Advanced PID
//! Control*, 2006). Here the second-order Butterworth low-pass at the cut-off
//! `f_c`, `F(s) = w_c^2 / (s^2 + sqrt(2) w_c s + w_c^2)`, `w_c = 2 pi f_c` (Astrom and
//! Hagglund's form with `Tf = sqrt(2) / w_c`), discretised by the bilinear (Tustin) transform
//! prewarped at `f_c` (`s = (w_c / k) (1 - z^-1) / (1 + z^-1)`, `k = tan(w_c Ts / 2)`, so that
//! `|F| = 1/sqrt(2)` exactly at `f_c` and `F(1) = 1`):
//!
//! ```text
//! F(z) = b0 (1 + 2 z^-1 + z^-2) / (1 + a1 z^-1 + a2 z^-2),   a0 = 1 + sqrt(2) k + k^2,
//! b0 = k^2 / a0,   a1 = 2 (k^2 - 1) / a0,   a2 = (1 - sqrt(2) k + k^2) / a0
//! ```
//!
//! run in the transposed direct form II (`e = b0 y + z1`, `z1 <- b1 y - a1 e + z2`,
//! `z2 <- b2 y - a2 e`, zero initial state). The filter sits before the whole PID, so the
//! integral, the difference and the anti-windup all act on the filtered signal `e`.
//!
//! Anti-windup ([`AntiWindup`]), with `w_sat = -u_i` the output actually delivered:
//! - `Clamping` (conditional integration): when the command saturates and this sample's
//!   integral increment points further into saturation (`Ki Ts e (w - w_sat) > 0`), the
//!   increment is undone, so `s` never grows while saturated;
//! - `BackCalculation { tracking_time: Tt }`: `s <- s + (Ts / Tt) (w_sat - w)` after every sample
//!   (Astrom and Hagglund, *PID Controllers*, 1995, section 3.5), which bleeds the integral
//!   back towards the value that just reaches the limit, with time constant `Tt`.
//!
//! Every sample goes through the measurement check ([`crate::measurement`]; no innovation
//! test: the PID has no model): through a rejected sample the roll-off, the integral, the
//! derivative state and the command hold, the command multiplied by the check's gain (it ramps
//! to 0 through a long gap); the first accepted sample after a gap restarts the roll-off at its
//! steady state for that sample (`e = y`) and the difference `e(k) - e(k-1)` from it, so the
//! re-entry has neither a filter transient nor a derivative kick.

use crate::controller::{Controller, Telemetry};
use crate::measurement::{MeasurementCheck, MeasurementCheckError, MeasurementGuard};

/// Why a PID configuration is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PidError {
    /// No channel was given.
    #[error("pid: at least one channel is needed")]
    NoChannels,
    /// A parameter is not finite, or out of its range.
    #[error("pid: channel {channel}: `{field}` {problem}, found {value}")]
    Parameter {
        channel: usize,
        field: &'static str,
        problem: &'static str,
        value: f64,
    },
    /// A channel reads an output that does not exist.
    #[error("pid: channel {channel} reads output {output}, but there are {noutputs} outputs")]
    Output {
        channel: usize,
        output: usize,
        noutputs: usize,
    },
    /// The sample time is not finite and > 0.
    #[error("pid: sample time must be finite and > 0, found {0}")]
    SampleTime(f64),
    /// The tracking time of back-calculation is not finite and > 0.
    #[error("pid: back-calculation tracking time must be finite and > 0, found {0}")]
    TrackingTime(f64),
    /// The measurement check's settings.
    #[error("pid: {0}")]
    Measurement(#[from] MeasurementCheckError),
}

/// One actuator channel's gains and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidChannel {
    /// Index of the measured output this channel acts on.
    pub output: usize,
    /// Proportional gain `Kp` (volts per output unit).
    pub kp: f64,
    /// Integral gain `Ki` (volts per output unit per second).
    pub ki: f64,
    /// Derivative gain `Kd` (volt seconds per output unit).
    pub kd: f64,
    /// Derivative filter time constant `Tf` in seconds (0: no filter).
    pub derivative_filter: f64,
    /// Cut-off of the roll-off on the measurement, Hz (`None`: no roll-off); finite, > 0 and
    /// below the Nyquist frequency `1 / (2 Ts)`.
    pub rolloff_hz: Option<f64>,
    /// Saturation limit `|u| <= u_max` in volts (`f64::INFINITY`: none).
    pub u_max: f64,
}

/// The discrete roll-off of one channel (module documentation): the coefficients of
/// `F(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`, Tustin prewarped at the cut-off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rolloff {
    /// `[b0, b1, b2]`.
    pub b: [f64; 3],
    /// `[a1, a2]`.
    pub a: [f64; 2],
}

impl Rolloff {
    /// The second-order Butterworth low-pass at `cutoff_hz`, sampled at `ts` (no check: the
    /// settings are validated by [`Pid::new`]).
    pub fn butterworth(cutoff_hz: f64, ts: f64) -> Self {
        let k = (std::f64::consts::PI * cutoff_hz * ts).tan();
        let r2k = std::f64::consts::SQRT_2 * k;
        let a0 = 1.0 + r2k + k * k;
        let b0 = k * k / a0;
        Rolloff {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) / a0, (1.0 - r2k + k * k) / a0],
        }
    }

    /// One sample `y` through the filter with state `z` (transposed direct form II).
    fn step(&self, z: &mut [f64; 2], y: f64) -> f64 {
        let e = self.b[0] * y + z[0];
        z[0] = self.b[1] * y - self.a[0] * e + z[1];
        z[1] = self.b[2] * y - self.a[1] * e;
        e
    }

    /// The state `z` at which a constant input `y` passes unchanged (`F(1) = 1`).
    fn settle(&self, z: &mut [f64; 2], y: f64) {
        z[1] = (self.b[2] - self.a[1]) * y;
        z[0] = (self.b[1] - self.a[0]) * y + z[1];
    }

    /// The transposed direct form II as a state space `(A, B, C, D)`, state `[z1, z2]`:
    /// `A = [[-a1, 1], [-a2, 0]]`, `B = [b1 - a1 b0; b2 - a2 b0]`, `C = [1, 0]`, `D = b0`.
    pub fn realisation(&self) -> ([[f64; 2]; 2], [f64; 2], [f64; 2], f64) {
        let ([b0, b1, b2], [a1, a2]) = (self.b, self.a);
        (
            [[-a1, 1.0], [-a2, 0.0]],
            [b1 - a1 * b0, b2 - a2 * b0],
            [1.0, 0.0],
            b0,
        )
    }
}

/// Integrator anti-windup scheme (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AntiWindup {
    /// Conditional integration.
    Clamping,
    /// Back-calculation with tracking time `Tt` in seconds.
    BackCalculation { tracking_time: f64 },
}

/// A full PID configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct PidSettings {
    /// Sample time in seconds.
    pub ts: f64,
    /// Number of measured outputs the controller reads.
    pub noutputs: usize,
    /// One entry per actuator.
    pub channels: Vec<PidChannel>,
    /// Anti-windup scheme for all channels.
    pub anti_windup: AntiWindup,
    /// The check of each measurement sample.
    pub measurement: MeasurementCheck,
}

impl PidSettings {
    /// The reference's PID for the paper's rig (REFERENCE.md section 7; the paper gives none):
    /// both actuators on the single output, tuned there to minimise
    /// `10 ||T_dy||^2 + 3e-3 ||T_du||^2` with closed-loop radius <= 0.9995, at `Ts = 500 us`:
    /// `[Kp, Ki, Kd] = [20.13776374, -382.4991903, -0.04959303012]` and
    /// `[33.14166049, 87.73757442, -0.03688609383]`; no derivative filter, `|u| <= 200 V`,
    /// clamping anti-windup. A starting point: the pulse-test tuning of issue 7 replaces it.
    pub fn reference_default() -> Self {
        let channel = |kp, ki, kd| PidChannel {
            output: 0,
            kp,
            ki,
            kd,
            derivative_filter: 0.0,
            rolloff_hz: None,
            u_max: 200.0,
        };
        Self {
            ts: 5e-4,
            noutputs: 1,
            channels: vec![
                channel(20.13776374, -382.4991903, -0.04959303012),
                channel(33.14166049, 87.73757442, -0.03688609383),
            ],
            anti_windup: AntiWindup::Clamping,
            measurement: MeasurementCheck::default(),
        }
    }
}

/// Per-channel state.
#[derive(Clone, Copy, Debug, Default)]
struct ChannelState {
    /// The roll-off's state `[z1, z2]` (unused without a roll-off).
    filter: [f64; 2],
    integral: f64,
    derivative: f64,
    previous: f64,
    /// The last command before the check's gain, held through rejected samples.
    command: f64,
}

/// The running PID controller (allocation-free [`Controller::step`]).
#[derive(Clone, Debug)]
pub struct Pid {
    settings: PidSettings,
    /// Each channel's discrete roll-off, computed once.
    rolloffs: Vec<Option<Rolloff>>,
    state: Vec<ChannelState>,
    guard: MeasurementGuard,
}

impl Pid {
    /// A validated controller.
    pub fn new(settings: PidSettings) -> Result<Self, PidError> {
        if !(settings.ts.is_finite() && settings.ts > 0.0) {
            return Err(PidError::SampleTime(settings.ts));
        }
        if settings.channels.is_empty() {
            return Err(PidError::NoChannels);
        }
        if let AntiWindup::BackCalculation { tracking_time } = settings.anti_windup {
            if !(tracking_time.is_finite() && tracking_time > 0.0) {
                return Err(PidError::TrackingTime(tracking_time));
            }
        }
        for (channel, c) in settings.channels.iter().enumerate() {
            if c.output >= settings.noutputs {
                return Err(PidError::Output {
                    channel,
                    output: c.output,
                    noutputs: settings.noutputs,
                });
            }
            let bad = |field, problem, value| PidError::Parameter {
                channel,
                field,
                problem,
                value,
            };
            for (field, v) in [("kp", c.kp), ("ki", c.ki), ("kd", c.kd)] {
                if !v.is_finite() {
                    return Err(bad(field, "must be finite", v));
                }
            }
            if !(c.derivative_filter.is_finite() && c.derivative_filter >= 0.0) {
                return Err(bad(
                    "derivative_filter",
                    "must be finite and >= 0",
                    c.derivative_filter,
                ));
            }
            if c.u_max.is_nan() || c.u_max <= 0.0 {
                return Err(bad("u_max", "must be > 0", c.u_max));
            }
            if let Some(f) = c.rolloff_hz {
                if !(f.is_finite() && f > 0.0 && f < 0.5 / settings.ts) {
                    return Err(bad(
                        "rolloff_hz",
                        "must be finite, > 0 and below the Nyquist frequency",
                        f,
                    ));
                }
            }
        }
        let rolloffs = settings
            .channels
            .iter()
            .map(|c| c.rolloff_hz.map(|f| Rolloff::butterworth(f, settings.ts)))
            .collect();
        let state = vec![ChannelState::default(); settings.channels.len()];
        let guard =
            MeasurementGuard::new(&settings.measurement, settings.ts, settings.noutputs, None)?;
        Ok(Self {
            settings,
            rolloffs,
            state,
            guard,
        })
    }

    /// The configuration in use.
    pub fn settings(&self) -> &PidSettings {
        &self.settings
    }
}

impl Controller for Pid {
    fn noutputs(&self) -> usize {
        self.settings.noutputs
    }

    fn ninputs(&self) -> usize {
        self.settings.channels.len()
    }

    fn ts(&self) -> f64 {
        self.settings.ts
    }

    fn reset(&mut self) {
        self.state.fill(ChannelState::default());
        self.guard.reset();
    }

    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        let ts = self.settings.ts;
        let after_gap = self.guard.gap() > 0;
        let accepted = self.guard.screen(y);
        let gain = self.guard.conclude(accepted);
        for (((c, f), s), ui) in self
            .settings
            .channels
            .iter()
            .zip(&self.rolloffs)
            .zip(self.state.iter_mut())
            .zip(u.iter_mut())
        {
            if !accepted {
                *ui = gain * s.command;
                continue;
            }
            let raw = y[c.output];
            if after_gap {
                if let Some(f) = f {
                    f.settle(&mut s.filter, raw);
                }
            }
            let e = f.map_or(raw, |f| f.step(&mut s.filter, raw));
            if after_gap {
                s.previous = e;
            }
            let increment = c.ki * ts * e;
            s.integral += increment;
            let alpha = c.derivative_filter / (c.derivative_filter + ts);
            s.derivative = alpha * s.derivative + (1.0 - alpha) * (e - s.previous) / ts;
            s.previous = e;
            let w = c.kp * e + s.integral + c.kd * s.derivative;
            let w_sat = w.clamp(-c.u_max, c.u_max);
            match self.settings.anti_windup {
                AntiWindup::Clamping => {
                    if increment * (w - w_sat) > 0.0 {
                        s.integral -= increment;
                    }
                }
                AntiWindup::BackCalculation { tracking_time } => {
                    s.integral += ts / tracking_time * (w_sat - w);
                }
            }
            s.command = -w_sat;
            *ui = gain * s.command;
        }
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn single(ki: f64, anti_windup: AntiWindup) -> Pid {
        Pid::new(PidSettings {
            ts: 0.01,
            noutputs: 1,
            channels: vec![PidChannel {
                output: 0,
                kp: 1.0,
                ki,
                kd: 0.0,
                derivative_filter: 0.0,
                rolloff_hz: None,
                u_max: 1.0,
            }],
            anti_windup,
            // constant errors on purpose: no frozen-sensor test
            measurement: MeasurementCheck::off(),
        })
        .unwrap()
    }

    #[test]
    fn reference_law_without_saturation_or_filter() {
        let mut settings = PidSettings::reference_default();
        for c in &mut settings.channels {
            c.u_max = f64::INFINITY;
        }
        let mut pid = Pid::new(settings.clone()).unwrap();
        let ys: Vec<f64> = (0..50).map(|k| (0.37 * k as f64).sin() * 1e-3).collect();
        let ts = settings.ts;
        let mut u = [0.0; 2];
        let mut sum = 0.0;
        let mut prev = 0.0;
        for &y in &ys {
            pid.step(&[y], &mut u);
            sum += y;
            for (i, c) in settings.channels.iter().enumerate() {
                let expected = -(c.kp * y + c.ki * sum * ts + c.kd * (y - prev) / ts);
                assert!((u[i] - expected).abs() < 1e-12 * (1.0 + expected.abs()));
            }
            prev = y;
        }
    }

    #[test]
    fn clamping_freezes_the_integral_in_saturation() {
        let mut pid = single(10.0, AntiWindup::Clamping);
        let mut u = [0.0];
        for _ in 0..1000 {
            pid.step(&[5.0], &mut u);
            assert_eq!(u[0], -1.0);
        }
        // The integral did not wind up: once e = 0 the command leaves the limit at once.
        pid.step(&[0.0], &mut u);
        assert!(u[0].abs() < 1.0, "u = {}", u[0]);
    }

    #[test]
    fn back_calculation_bounds_the_integral() {
        let mut pid = single(
            10.0,
            AntiWindup::BackCalculation {
                tracking_time: 0.05,
            },
        );
        let mut u = [0.0];
        for _ in 0..1000 {
            pid.step(&[5.0], &mut u);
        }
        // Steady state: the increment Ki Ts e is bled off by (Ts/Tt)(w - w_sat), so
        // w - w_sat = Ki e Tt = 2.5 with w = Kp e + (s + Ki Ts e).
        let s = pid.state[0].integral;
        assert!((5.0 + (s + 0.5) - 1.0 - 2.5).abs() < 1e-9, "s = {s}");
        // Without anti-windup s would be 1000 * 0.5 = 500.
        let mut plain = single(10.0, AntiWindup::BackCalculation { tracking_time: 1e9 });
        for _ in 0..1000 {
            plain.step(&[5.0], &mut u);
        }
        assert!(plain.state[0].integral > 499.0);
    }

    #[test]
    fn derivative_filter_is_a_first_order_lag() {
        let mut pid = Pid::new(PidSettings {
            ts: 0.01,
            noutputs: 1,
            channels: vec![PidChannel {
                output: 0,
                kp: 0.0,
                ki: 0.0,
                kd: 1.0,
                derivative_filter: 0.04,
                rolloff_hz: None,
                u_max: f64::INFINITY,
            }],
            anti_windup: AntiWindup::Clamping,
            measurement: MeasurementCheck::default(),
        })
        .unwrap();
        // A unit-slope ramp e = k Ts (from e(-1) = 0 = e(0)): D(k) = 1 - alpha^k, alpha = 0.8.
        let mut u = [0.0];
        for k in 0..20 {
            pid.step(&[k as f64 * 0.01], &mut u);
            let expected = 1.0 - 0.8f64.powi(k);
            assert!((-u[0] - expected).abs() < 1e-12, "k = {k}");
        }
    }

    /// A proportional-only channel behind a roll-off at 100 Hz, sampled at 2 kHz.
    fn rolled_off(measurement: MeasurementCheck) -> Pid {
        Pid::new(PidSettings {
            ts: 5e-4,
            noutputs: 1,
            channels: vec![PidChannel {
                output: 0,
                kp: 1.0,
                ki: 0.0,
                kd: 0.0,
                derivative_filter: 0.0,
                rolloff_hz: Some(100.0),
                u_max: f64::INFINITY,
            }],
            anti_windup: AntiWindup::Clamping,
            measurement,
        })
        .unwrap()
    }

    #[test]
    fn rolloff_is_the_prewarped_butterworth() {
        let (fc, ts) = (100.0, 5e-4);
        let f = Rolloff::butterworth(fc, ts);
        let at = |hz: f64| {
            let zi = num_complex::Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * hz * ts);
            (f.b[0] + f.b[1] * zi + f.b[2] * zi * zi) / (1.0 + f.a[0] * zi + f.a[1] * zi * zi)
        };
        assert!((at(0.0).norm() - 1.0).abs() < 1e-12);
        assert!((at(fc).norm() - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        // -40 dB per decade above the cut-off; the Tustin zero at Nyquist
        assert!(at(1000.0).norm() < 1e-12 && at(416.0).norm() < 0.06);
        // a constant passes unchanged (the measurement is bit-identical: frozen test off)
        let mut pid = rolled_off(MeasurementCheck::off());
        let mut u = [0.0];
        for _ in 0..400 {
            pid.step(&[2.0], &mut u);
        }
        assert!((u[0] + 2.0).abs() < 1e-9, "u = {}", u[0]);
    }

    #[test]
    fn rolloff_restarts_at_the_sample_after_a_gap() {
        let mut pid = rolled_off(MeasurementCheck::default());
        let mut u = [0.0];
        for k in 0..200 {
            pid.step(&[(0.3 * k as f64).sin()], &mut u);
        }
        for _ in 0..10 {
            pid.step(&[f64::NAN], &mut u);
            assert!(u[0].is_finite());
        }
        // the first sample after the gap passes the filter unchanged, then it filters again
        pid.step(&[0.5], &mut u);
        assert!((u[0] + 0.5).abs() < 1e-12, "u = {}", u[0]);
        pid.step(&[0.7], &mut u);
        assert!((u[0] + 0.5).abs() > 1e-6 && (u[0] + 0.7).abs() > 1e-6);
    }

    #[test]
    fn bad_settings_are_named_errors() {
        let mut s = PidSettings::reference_default();
        s.channels[1].output = 1;
        assert!(matches!(
            Pid::new(s).unwrap_err(),
            PidError::Output { channel: 1, .. }
        ));
        let mut s = PidSettings::reference_default();
        s.channels[0].kd = f64::NAN;
        assert!(matches!(
            Pid::new(s).unwrap_err(),
            PidError::Parameter { field: "kd", .. }
        ));
        for f in [0.0, 1000.0, f64::INFINITY] {
            let mut s = PidSettings::reference_default();
            s.channels[0].rolloff_hz = Some(f);
            assert!(matches!(
                Pid::new(s).unwrap_err(),
                PidError::Parameter {
                    field: "rolloff_hz",
                    ..
                }
            ));
        }
        let mut s = PidSettings::reference_default();
        s.anti_windup = AntiWindup::BackCalculation { tracking_time: 0.0 };
        assert_eq!(Pid::new(s).unwrap_err(), PidError::TrackingTime(0.0));
    }
}
