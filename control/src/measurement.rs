//! The measurement check every controller applies to each sample before it uses it (issue 17):
//! a laser vibrometer drops out on speckle (NaN or its "signal low" value), a decoder freezes,
//! a sensor leaves its range, a cable picks up a spike.
//!
//! [`MeasurementCheck`] (the `[measurement]` section of the design configuration) holds the
//! settings, [`MeasurementGuard`] applies them online (allocation-free). Per step `k`, the
//! sample `y(k)` is **rejected** when any output
//! 1. is not finite;
//! 2. is outside the sensor's range, `|y_i| >= range` (a clipping sensor reads its limit);
//! 3. has been bit-identical for `frozen_samples` consecutive samples (a live sensor has noise;
//!    the first `frozen_samples - 1` samples of a frozen stretch pass);
//! 4. where the controller has an observer, has an innovation `|e_i| > innovation_sigmas
//!    sqrt(max(S_ii, m_i))` with `S = C P C' + Rf` the steady innovation covariance of the
//!    observer and `m_i` the mean square of the innovations that passed (exponentially weighted
//!    over [`INNOVATION_WINDOW_S`], starting at `S_ii`). `S` is what the design assumes: a design
//!    tuned for a fast observer takes `Rf` far below the sensor's real noise, and a test on `S`
//!    alone then rejects ordinary samples at random (a tuned design with rf 2e-9 on a 255 mm
//!    beam: the intermittent open-loop steps read as +20 dB at 620 Hz at coherence 0.14 in the
//!    random test; with the test on `m` too, +2.8 dB, coherence 0.98, as predicted). This test
//!    applies only to a sample that follows an accepted one: after a gap the open-loop
//!    prediction has drifted and a large innovation is expected, and a shifted plant whose
//!    innovations all lie far out is then corrected every other sample instead of never.
//!
//! A rejected sample never reaches the controller's state: an observer predicts open loop
//! (`X_hat(k|k) = X_hat(k|k-1)`, zero innovation), an RLS estimate holds, a PID holds its
//! integral and its last command. The controller continues on that prediction through a
//! **short gap** (at most `short_gap` seconds of consecutive rejected samples); beyond it the
//! [`MeasurementGuard::gain`] on the command falls linearly to 0 over `ramp` seconds (safe: the
//! open-loop prediction is no longer trusted), and after the gap it rises back to 1 over `ramp`
//! seconds (bumpless re-entry). Commands are finite whatever the measurement
//! ([`MeasurementGuard::finite`]).

use crate::kalman::Observer;
use serde::{Deserialize, Serialize};

/// `[measurement]` of the design configuration: the settings of the measurement check (module
/// documentation). Every field optional in the TOML.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasurementCheck {
    /// Sensor range in the measured unit: `|y_i| >= range` is rejected. Default none (unknown:
    /// no range test); `avc simulate` puts the rig's sensor range here when it is smaller.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<f64>,
    /// Consecutive bit-identical samples that make an output frozen (0: no frozen test).
    /// Default 20 (10 ms at 2 kHz: white sensor noise never repeats a sample).
    pub frozen_samples: usize,
    /// Innovation test in standard deviations of the observer's steady innovation covariance
    /// (0: no innovation test). Default 50: generous, because model error, not noise,
    /// dominates the innovation on a real structure; on the virtual rig it rejects none of the
    /// MPC's samples in the pulse, random and overload scenarios.
    pub innovation_sigmas: f64,
    /// Longest gap (s) through which the controller continues on its open-loop prediction at
    /// full command. Default 0.1 s (1.6 periods of the rig's first mode).
    pub short_gap: f64,
    /// Time (s) over which the command falls to 0 after a short gap, and rises back after the
    /// gap. Default 0.1 s.
    pub ramp: f64,
}

impl Default for MeasurementCheck {
    fn default() -> Self {
        MeasurementCheck {
            range: None,
            frozen_samples: 20,
            innovation_sigmas: 50.0,
            short_gap: 0.1,
            ramp: 0.1,
        }
    }
}

impl MeasurementCheck {
    /// No test at all: every sample accepted (a controller's plain linear law, for comparisons
    /// with its transfer function).
    pub fn off() -> Self {
        MeasurementCheck {
            range: None,
            frozen_samples: 0,
            innovation_sigmas: 0.0,
            ..MeasurementCheck::default()
        }
    }

    /// The first setting out of its range.
    pub fn validate(&self) -> Result<(), MeasurementCheckError> {
        let bad = |field, problem, value| MeasurementCheckError {
            field,
            problem,
            value,
        };
        if let Some(range) = self.range.filter(|r| r.is_nan() || *r <= 0.0) {
            return Err(bad("range", "must be > 0", range));
        }
        if self.innovation_sigmas.is_nan() || self.innovation_sigmas < 0.0 {
            return Err(bad(
                "innovation_sigmas",
                "must be >= 0 (0: no innovation test)",
                self.innovation_sigmas,
            ));
        }
        for (field, value) in [("short_gap", self.short_gap), ("ramp", self.ramp)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(field, "must be finite and >= 0 s", value));
            }
        }
        Ok(())
    }
}

/// A [`MeasurementCheck`] setting is out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("measurement check `{field}`: {problem}, found {value}")]
pub struct MeasurementCheckError {
    pub field: &'static str,
    pub problem: &'static str,
    pub value: f64,
}

/// Why the samples were rejected since the last reset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RejectionStats {
    /// Samples with an output not finite.
    pub not_finite: u64,
    /// Samples with an output at or beyond the range.
    pub out_of_range: u64,
    /// Samples with a frozen output.
    pub frozen: u64,
    /// Samples whose innovation was far outside the observer's covariance.
    pub innovation: u64,
}

impl RejectionStats {
    /// Every rejected sample.
    pub fn total(&self) -> u64 {
        self.not_finite + self.out_of_range + self.frozen + self.innovation
    }
}

/// Time constant (s) of the mean square of the accepted innovations the innovation test also
/// scales by (module documentation, test 4).
pub const INNOVATION_WINDOW_S: f64 = 0.5;

/// The online check of one controller (module documentation): screen each sample, judge the
/// innovation, and the gain on the command. Allocation-free after construction.
#[derive(Clone, Debug)]
pub struct MeasurementGuard {
    range: f64,
    frozen_samples: usize,
    /// `innovation_sigmas^2`.
    sigmas_sq: f64,
    /// `S_ii` per output (empty: no innovation test).
    innovation_var: Vec<f64>,
    /// Per-step forgetting factor of `innovation_ms`.
    ms_decay: f64,
    short_gap_steps: usize,
    ramp_per_step: f64,
    // state
    /// Mean square of the accepted innovations per output.
    innovation_ms: Vec<f64>,
    last: Vec<f64>,
    repeats: Vec<usize>,
    gap: usize,
    gain: f64,
    accepted: bool,
    stats: RejectionStats,
}

impl MeasurementGuard {
    /// The check of `settings` on `p` outputs at sample time `ts`; `innovation_sd` the standard
    /// deviations `sqrt(S_ii)` of the observer's innovation (`None`: no observer, no
    /// innovation test).
    pub fn new(
        settings: &MeasurementCheck,
        ts: f64,
        p: usize,
        innovation_sd: Option<&[f64]>,
    ) -> Result<Self, MeasurementCheckError> {
        settings.validate()?;
        let innovation_var: Vec<f64> = match innovation_sd {
            Some(sd)
                if settings.innovation_sigmas > 0.0 && settings.innovation_sigmas.is_finite() =>
            {
                sd.iter().map(|s| s * s).collect()
            }
            _ => Vec::new(),
        };
        let ramp_steps = (settings.ramp / ts).round().max(1.0);
        Ok(MeasurementGuard {
            range: settings.range.unwrap_or(f64::INFINITY),
            frozen_samples: settings.frozen_samples,
            sigmas_sq: settings.innovation_sigmas * settings.innovation_sigmas,
            innovation_ms: innovation_var.clone(),
            innovation_var,
            ms_decay: (-ts / INNOVATION_WINDOW_S).exp(),
            short_gap_steps: (settings.short_gap / ts).round() as usize,
            ramp_per_step: 1.0 / ramp_steps,
            last: vec![f64::NAN; p],
            repeats: vec![0; p],
            gap: 0,
            gain: 1.0,
            accepted: true,
            stats: RejectionStats::default(),
        })
    }

    /// Back to the initial state (no history, gain 1, statistics cleared).
    pub fn reset(&mut self) {
        self.innovation_ms.copy_from_slice(&self.innovation_var);
        self.last.fill(f64::NAN);
        self.repeats.fill(0);
        self.gap = 0;
        self.gain = 1.0;
        self.accepted = true;
        self.stats = RejectionStats::default();
    }

    /// Tests 1-3 on the sample `y`; true if it may be used. Call once per step, before
    /// [`MeasurementGuard::innovation_ok`] and [`MeasurementGuard::conclude`].
    pub fn screen(&mut self, y: &[f64]) -> bool {
        let (mut finite, mut in_range, mut live) = (true, true, true);
        for ((&v, last), repeats) in y.iter().zip(&mut self.last).zip(&mut self.repeats) {
            *repeats = if v == *last { *repeats + 1 } else { 1 };
            *last = v;
            finite &= v.is_finite();
            in_range &= v.abs() < self.range;
            live &= self.frozen_samples == 0 || *repeats < self.frozen_samples;
        }
        let s = &mut self.stats;
        if !finite {
            s.not_finite += 1;
        } else if !in_range {
            s.out_of_range += 1;
        } else if !live {
            s.frozen += 1;
        }
        finite && in_range && live
    }

    /// Test 4 on the observer's innovation `e` of a screened sample: false if it lies far
    /// outside both the observer's covariance and the innovations accepted lately, and the
    /// previous sample was accepted. A sample that passes updates that mean square.
    pub fn innovation_ok(&mut self, e: &[f64]) -> bool {
        if self.innovation_var.is_empty() {
            return true;
        }
        let ok = !self.accepted
            || e.iter()
                .zip(self.innovation_var.iter().zip(&self.innovation_ms))
                .all(|(e, (v, m))| e * e <= self.sigmas_sq * v.max(*m));
        if ok {
            let a = self.ms_decay;
            for (m, e) in self.innovation_ms.iter_mut().zip(e) {
                *m = a * *m + (1.0 - a) * e * e;
            }
        } else {
            self.stats.innovation += 1;
        }
        ok
    }

    /// Close the step with its verdict: the gap count and the command gain move on. Returns
    /// the gain for this step's command.
    pub fn conclude(&mut self, accepted: bool) -> f64 {
        self.accepted = accepted;
        self.gap = if accepted { 0 } else { self.gap + 1 };
        let target = if self.gap > self.short_gap_steps {
            0.0
        } else {
            1.0
        };
        self.gain = if target >= self.gain {
            (self.gain + self.ramp_per_step).min(1.0)
        } else {
            (self.gain - self.ramp_per_step).max(0.0)
        };
        self.gain
    }

    /// One step of a controller with an observer: screen `y`, the observer's measurement
    /// update, the innovation test, the sample dropped from the observer when rejected
    /// ([`Observer::discard_measurement`]), the step concluded. Returns the verdict and the
    /// gain for this step's command.
    pub fn observe(&mut self, y: &[f64], observer: &mut Observer) -> (bool, f64) {
        let screened = self.screen(y);
        observer.measure(y);
        let accepted = screened && self.innovation_ok(observer.innovation());
        if !accepted {
            observer.discard_measurement();
        }
        (accepted, self.conclude(accepted))
    }

    /// The observer's output error of the first output for the telemetry; `None` when the
    /// last sample was rejected (the error is unknown).
    pub fn output_error(&self, observer: &Observer) -> Option<f64> {
        observer
            .innovation()
            .first()
            .copied()
            .filter(|_| self.accepted)
    }

    /// Whether the last concluded sample was accepted.
    pub fn accepted(&self) -> bool {
        self.accepted
    }

    /// The gain on the command of the last concluded step, in `[0, 1]`.
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// Consecutive rejected samples up to the last concluded step.
    pub fn gap(&self) -> usize {
        self.gap
    }

    /// The rejections since the last reset.
    pub fn stats(&self) -> RejectionStats {
        self.stats
    }

    /// `v` if finite, 0 otherwise: the last line of defence, so that no NaN reaches an output.
    #[inline]
    pub fn finite(v: f64) -> f64 {
        if v.is_finite() {
            v
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard(settings: MeasurementCheck) -> MeasurementGuard {
        MeasurementGuard::new(&settings, 1e-3, 1, Some(&[1.0])).unwrap()
    }

    fn step(g: &mut MeasurementGuard, y: f64, e: f64) -> (bool, f64) {
        let ok = g.screen(&[y]) && g.innovation_ok(&[e]);
        (ok, g.conclude(ok))
    }

    /// A design that assumes far less noise than the sensor has (sqrt(S) = 1e-3 against
    /// innovations of RMS about 1): the test follows the innovations accepted lately, so the
    /// ordinary samples pass after the first, and a spike far beyond them is still rejected.
    #[test]
    fn the_innovation_test_scales_with_the_innovations_seen() {
        let mut g = MeasurementGuard::new(
            &MeasurementCheck {
                innovation_sigmas: 5.0,
                ..MeasurementCheck::default()
            },
            1e-3,
            1,
            Some(&[1e-3]),
        )
        .unwrap();
        // a sawtooth of RMS about 1 (never bit-identical, so never frozen); every other sample
        // after a rejection passes untested, and those build the mean square up
        let e = |k: usize| ((k % 7) as f64 - 3.0) * 0.5 + 1e-6 * k as f64;
        let rejected = (0..4000)
            .filter(|&k| !step(&mut g, 0.01 * k as f64, e(k)).0)
            .count();
        let late = (4000..8000)
            .filter(|&k| !step(&mut g, 0.01 * k as f64, e(k)).0)
            .count();
        assert!(rejected < 40, "{rejected} of the first 4000 rejected");
        assert_eq!(late, 0);
        assert!(!step(&mut g, 100.0, 50.0).0, "a spike of 50 x the RMS");
    }

    #[test]
    fn each_test_rejects_its_fault() {
        let mut g = guard(MeasurementCheck {
            range: Some(1.0),
            frozen_samples: 3,
            innovation_sigmas: 5.0,
            ..MeasurementCheck::default()
        });
        assert_eq!(step(&mut g, 0.1, 0.0), (true, 1.0));
        assert!(!step(&mut g, f64::NAN, 0.0).0);
        assert!(!step(&mut g, 1.0, 0.0).0, "at the range");
        assert!(!step(&mut g, -2.0, 0.0).0, "beyond the range");
        assert!(step(&mut g, 0.2, 0.0).0);
        assert!(step(&mut g, 0.2, 0.0).0, "two equal samples are fine");
        assert!(!step(&mut g, 0.2, 0.0).0, "the third is frozen");
        assert!(
            step(&mut g, 0.3, 6.0).0,
            "no innovation test right after a gap"
        );
        assert!(
            !step(&mut g, 0.4, 6.0).0,
            "6 sigma after an accepted sample"
        );
        assert!(step(&mut g, 0.5, 1.0).0);
        let s = g.stats();
        assert_eq!(
            (s.not_finite, s.out_of_range, s.frozen, s.innovation),
            (1, 2, 1, 1)
        );
        assert_eq!(s.total(), 5);
    }

    #[test]
    fn long_gaps_ramp_to_zero_and_back() {
        // ts = 1 ms: short gap 10 steps, ramp 5 steps
        let mut g = guard(MeasurementCheck {
            short_gap: 0.01,
            ramp: 0.005,
            ..MeasurementCheck::default()
        });
        let mut gains: Vec<f64> = (0..20).map(|_| step(&mut g, f64::NAN, 0.0).1).collect();
        gains.extend((0..8).map(|k| step(&mut g, k as f64, 0.0).1));
        assert!(gains[..10].iter().all(|&v| v == 1.0), "{gains:?}");
        for (k, want) in [(10, 0.8), (11, 0.6), (13, 0.2), (14, 0.0), (19, 0.0)] {
            assert!((gains[k] - want).abs() < 1e-12, "step {k}: {gains:?}");
        }
        for (k, want) in [(20, 0.2), (23, 0.8), (24, 1.0), (27, 1.0)] {
            assert!((gains[k] - want).abs() < 1e-12, "step {k}: {gains:?}");
        }
    }

    #[test]
    fn off_accepts_everything_finite_and_settings_are_checked() {
        let mut g = MeasurementGuard::new(&MeasurementCheck::off(), 1e-3, 1, Some(&[1.0])).unwrap();
        for _ in 0..100 {
            assert!(step(&mut g, 5.0, 1e9).0);
        }
        let e = MeasurementGuard::new(
            &MeasurementCheck {
                ramp: -1.0,
                ..MeasurementCheck::default()
            },
            1e-3,
            1,
            None,
        )
        .unwrap_err();
        assert_eq!(e.field, "ramp");
        assert_eq!(MeasurementGuard::finite(f64::NAN), 0.0);
        assert_eq!(MeasurementGuard::finite(-3.0), -3.0);
    }
}
