//! Per-channel discrete PID baseline with derivative filter and anti-windup (issue 7).
//!
//! Each actuator channel `i` reads one measured output `e = y[output_i]` (regulation to zero)
//! and commands, with `w` the unsaturated controller output,
//!
//! ```text
//! s(k)  = s(k-1) + Ki Ts e(k)                                  (rectangular integral, incl. e(k))
//! D(k)  = alpha D(k-1) + (1 - alpha) (e(k) - e(k-1)) / Ts,      alpha = Tf / (Tf + Ts)
//! w(k)  = Kp e(k) + s(k) + Kd D(k),      u_i(k) = clamp(-w(k), -u_max, u_max)
//! ```
//!
//! `D` is the backward difference passed through the first-order low-pass `1 / (Tf s + 1)`
//! (backward Euler); `Tf = 0` gives the raw difference, so with `Tf = 0` and no saturation the
//! law is exactly the reference's `u_i = -(Kp y + Ki sum(y) Ts + Kd dy/Ts)` (REFERENCE.md
//! section 7). `e(-1) = 0`, `s(-1) = 0`, `D(-1) = 0`.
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
//! test: the PID has no model): through a rejected sample the integral, the derivative state
//! and the command hold, the command multiplied by the check's gain (it ramps to 0 through a
//! long gap); the first accepted sample after a gap restarts the difference `e(k) - e(k-1)`
//! from itself, so the re-entry has no derivative kick.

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
    /// Saturation limit `|u| <= u_max` in volts (`f64::INFINITY`: none).
    pub u_max: f64,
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
        }
        let state = vec![ChannelState::default(); settings.channels.len()];
        let guard =
            MeasurementGuard::new(&settings.measurement, settings.ts, settings.noutputs, None)?;
        Ok(Self {
            settings,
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
        for ((c, s), ui) in self
            .settings
            .channels
            .iter()
            .zip(self.state.iter_mut())
            .zip(u.iter_mut())
        {
            if !accepted {
                *ui = gain * s.command;
                continue;
            }
            let e = y[c.output];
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
        let mut s = PidSettings::reference_default();
        s.anti_windup = AntiWindup::BackCalculation { tracking_time: 0.0 };
        assert_eq!(Pid::new(s).unwrap_err(), PidError::TrackingTime(0.0));
    }
}
