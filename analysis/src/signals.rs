//! Excitation signals for the experiments: pulse train, linear and logarithmic chirp,
//! band-limited random noise.
//!
//! Every signal is sampled on a [`SampleGrid`]: `n = round(duration * fs)` samples at
//! `t_k = k / fs`, `k = 0..n`. Random signals take an explicit seed (ChaCha8 via
//! `seed_from_u64`) and are bit-for-bit reproducible: the same parameters and seed give the same
//! `Vec<f64>` on every run and every machine (the FFT used is rustfft's portable scalar one, no
//! runtime choice of SIMD path).

use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rustfft::FftPlannerScalar;
use std::f64::consts::PI;

/// Why a signal cannot be generated from the given parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The sample rate is not a finite positive number.
    #[error("sample rate must be finite and > 0 Hz, found {0}")]
    BadSampleRate(f64),
    /// The duration is not finite and positive, or gives no sample at all.
    #[error("duration must be finite and give at least 2 samples, found {0} s")]
    BadDuration(f64),
    /// A scalar parameter is out of its range.
    #[error("field `{field}`: {problem}, found {value}")]
    BadParameter {
        field: &'static str,
        problem: &'static str,
        value: f64,
    },
    /// The frequency band is empty, reversed, or above the Nyquist frequency.
    #[error("band [{f0}, {f1}] Hz must satisfy {lower} f0 < f1 <= fs/2 = {nyquist} Hz")]
    BadBand {
        f0: f64,
        f1: f64,
        nyquist: f64,
        lower: &'static str,
    },
}

/// Uniform sampling of `[0, duration)` at `fs` samples per second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleGrid {
    fs: f64,
    len: usize,
}

impl SampleGrid {
    /// `round(duration * fs)` samples at rate `fs` (Hz); at least 2 samples.
    pub fn new(fs: f64, duration: f64) -> Result<Self, SignalError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(SignalError::BadSampleRate(fs));
        }
        let n = duration * fs;
        if !(duration.is_finite() && duration > 0.0 && n.round() >= 2.0 && n < 1e12) {
            return Err(SignalError::BadDuration(duration));
        }
        Ok(Self {
            fs,
            len: n.round() as usize,
        })
    }
    /// Sample rate in Hz.
    pub fn fs(&self) -> f64 {
        self.fs
    }
    /// Number of samples (at least 2).
    pub fn samples(&self) -> usize {
        self.len
    }
    /// Duration `len / fs` in seconds (the sweep time of a chirp).
    pub fn duration(&self) -> f64 {
        self.len as f64 / self.fs
    }
    /// Time of sample `k`, `k / fs` seconds.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.fs
    }
    /// Nyquist frequency `fs / 2` in Hz.
    pub fn nyquist(&self) -> f64 {
        0.5 * self.fs
    }
}

fn positive(field: &'static str, value: f64) -> Result<f64, SignalError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SignalError::BadParameter {
            field,
            problem: "must be finite and > 0",
            value,
        })
    }
}

fn finite(field: &'static str, value: f64) -> Result<f64, SignalError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SignalError::BadParameter {
            field,
            problem: "must be finite",
            value,
        })
    }
}

/// A rectangular pulse train: `amplitude` during the first `duty * period` seconds of every
/// period that starts at or after `delay`, 0 otherwise (paper section 4: period 5 s, 50 % duty).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseTrain {
    /// Period in seconds (> 0).
    pub period: f64,
    /// Fraction of the period during which the pulse is on, in (0, 1].
    pub duty: f64,
    /// Level while on (signal units, e.g. volts to the shaker amplifier).
    pub amplitude: f64,
    /// Start of the first pulse in seconds (>= 0); the signal is 0 before it.
    pub delay: f64,
}

impl PulseTrain {
    /// `x(t) = amplitude` if `t >= delay` and `(t - delay) mod period < duty * period`, else 0.
    pub fn sample(&self, grid: &SampleGrid) -> Result<Vec<f64>, SignalError> {
        let period = positive("period", self.period)?;
        if !(self.duty > 0.0 && self.duty <= 1.0) {
            return Err(SignalError::BadParameter {
                field: "duty",
                problem: "must be in (0, 1]",
                value: self.duty,
            });
        }
        let amplitude = finite("amplitude", self.amplitude)?;
        let delay = finite("delay", self.delay)?;
        if delay < 0.0 {
            return Err(SignalError::BadParameter {
                field: "delay",
                problem: "must be >= 0",
                value: delay,
            });
        }
        let on = self.duty * period;
        Ok((0..grid.samples())
            .map(|k| {
                let t = grid.time(k) - delay;
                if t >= 0.0 && t.rem_euclid(period) < on {
                    amplitude
                } else {
                    0.0
                }
            })
            .collect())
    }
}

/// How a chirp's instantaneous frequency moves from `f0` to `f1` over the sweep time `T`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// `f(t) = f0 + (f1 - f0) t / T`.
    Linear,
    /// `f(t) = f0 (f1 / f0)^(t / T)` (constant time per octave; needs `f0 > 0`).
    Logarithmic,
}

/// A phase-continuous swept sine `x(t) = amplitude * sin(phi(t))` over the whole grid.
///
/// `phi(t) = 2 pi integral_0^t f(s) ds` with `T` = the grid's duration:
/// - linear: `phi(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 T))`;
/// - logarithmic: `phi(t) = 2 pi f0 T (k^(t/T) - 1) / ln k`, `k = f1 / f0`.
///
/// The instantaneous frequency `phi'(t) / 2 pi` is `f(t)` of [`Sweep`]; `phi(0) = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chirp {
    /// Start frequency in Hz (>= 0, > 0 for a logarithmic sweep).
    pub f0: f64,
    /// End frequency in Hz (> f0, <= fs / 2).
    pub f1: f64,
    /// Peak amplitude (signal units).
    pub amplitude: f64,
    /// Linear or logarithmic sweep.
    pub sweep: Sweep,
}

impl Chirp {
    /// Instantaneous frequency in Hz at time `t` of a sweep lasting `sweep_time` seconds.
    pub fn frequency(&self, t: f64, sweep_time: f64) -> f64 {
        let r = t / sweep_time;
        match self.sweep {
            Sweep::Linear => self.f0 + (self.f1 - self.f0) * r,
            Sweep::Logarithmic => self.f0 * (self.f1 / self.f0).powf(r),
        }
    }

    /// Phase `phi(t)` in radians (formulas in the type's documentation).
    fn phase(&self, t: f64, sweep_time: f64) -> f64 {
        match self.sweep {
            Sweep::Linear => {
                2.0 * PI * (self.f0 * t + 0.5 * (self.f1 - self.f0) * t * t / sweep_time)
            }
            Sweep::Logarithmic => {
                let ln_k = (self.f1 / self.f0).ln();
                2.0 * PI * self.f0 * sweep_time * (ln_k * t / sweep_time).exp_m1() / ln_k
            }
        }
    }

    /// The sampled chirp, sweeping over the grid's whole duration.
    pub fn sample(&self, grid: &SampleGrid) -> Result<Vec<f64>, SignalError> {
        let (lower, f0_ok) = match self.sweep {
            Sweep::Linear => ("0 <=", self.f0 >= 0.0),
            Sweep::Logarithmic => ("0 <", self.f0 > 0.0),
        };
        check_band(self.f0, self.f1, grid, lower, f0_ok)?;
        let amplitude = finite("amplitude", self.amplitude)?;
        let t_sweep = grid.duration();
        Ok((0..grid.samples())
            .map(|k| amplitude * self.phase(grid.time(k), t_sweep).sin())
            .collect())
    }
}

fn check_band(
    f0: f64,
    f1: f64,
    grid: &SampleGrid,
    lower: &'static str,
    f0_ok: bool,
) -> Result<(), SignalError> {
    let nyquist = grid.nyquist();
    if f0_ok && f0.is_finite() && f1.is_finite() && f0 < f1 && f1 <= nyquist {
        Ok(())
    } else {
        Err(SignalError::BadBand {
            f0,
            f1,
            nyquist,
            lower,
        })
    }
}

/// Gaussian noise with its spectrum confined to `[f0, f1]`, scaled to a given RMS.
///
/// Construction (FFT-domain shaping): `n` samples of seeded white Gaussian noise
/// (`ChaCha8Rng::seed_from_u64(seed)`, `rand_distr::StandardNormal`) are transformed with an
/// `n`-point DFT; every bin whose frequency `|f_k|` (`f_k = k fs / n`, mirrored above `n / 2`)
/// lies outside `[f0, f1]` is set to zero, and so is the DC bin (the signal has zero mean);
/// the inverse DFT is scaled so that the signal's RMS over the grid equals `rms`.
///
/// The result is one period of a periodic signal whose DFT over the full record has no energy
/// outside the band (up to rounding). A Welch estimate on shorter segments sees the usual window
/// leakage of the segment window, not of the generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandNoise {
    /// Lower band edge in Hz (>= 0).
    pub f0: f64,
    /// Upper band edge in Hz (> f0, <= fs / 2).
    pub f1: f64,
    /// RMS of the generated signal (signal units, > 0).
    pub rms: f64,
    /// Seed of the ChaCha8 generator.
    pub seed: u64,
}

impl BandNoise {
    /// The sampled noise (see the type's documentation for the construction).
    pub fn sample(&self, grid: &SampleGrid) -> Result<Vec<f64>, SignalError> {
        check_band(self.f0, self.f1, grid, "0 <=", self.f0 >= 0.0)?;
        let rms = positive("rms", self.rms)?;
        let n = grid.samples();
        let df = grid.fs() / n as f64;
        let in_band = |k: usize| {
            let f = k.min(n - k) as f64 * df;
            k != 0 && f >= self.f0 && f <= self.f1
        };
        if !(1..n).any(in_band) {
            return Err(SignalError::BadBand {
                f0: self.f0,
                f1: self.f1,
                nyquist: grid.nyquist(),
                lower: "a band holding one DFT line (fs/n) at least,",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut spectrum: Vec<Complex64> = (0..n)
            .map(|_| Complex64::new(rng.sample(StandardNormal), 0.0))
            .collect();
        let mut planner = FftPlannerScalar::new();
        planner.plan_fft_forward(n).process(&mut spectrum);
        for (k, bin) in spectrum.iter_mut().enumerate() {
            if !in_band(k) {
                *bin = Complex64::new(0.0, 0.0);
            }
        }
        planner.plan_fft_inverse(n).process(&mut spectrum);
        let mut x: Vec<f64> = spectrum.iter().map(|c| c.re).collect();
        let actual = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let scale = rms / actual;
        x.iter_mut().for_each(|v| *v *= scale);
        Ok(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(fs: f64, duration: f64) -> SampleGrid {
        SampleGrid::new(fs, duration).unwrap()
    }

    /// Local frequency from the number of sign changes in `[t - w/2, t + w/2]`.
    fn zero_crossing_frequency(x: &[f64], g: &SampleGrid, t: f64, w: f64) -> f64 {
        let k0 = ((t - 0.5 * w) * g.fs()) as usize;
        let k1 = ((t + 0.5 * w) * g.fs()) as usize;
        let crossings = x[k0..k1]
            .windows(2)
            .filter(|p| (p[0] < 0.0) != (p[1] < 0.0))
            .count();
        crossings as f64 / (2.0 * (k1 - k0) as f64 / g.fs())
    }

    #[test]
    fn pulse_train_levels_and_timing() {
        let g = grid(1000.0, 12.0);
        let p = PulseTrain {
            period: 5.0,
            duty: 0.5,
            amplitude: 2.0,
            delay: 1.0,
        };
        let x = p.sample(&g).unwrap();
        assert_eq!(x.len(), 12000);
        assert_eq!(x[999], 0.0);
        assert_eq!(x[1000], 2.0);
        assert_eq!(x[3499], 2.0);
        assert_eq!(x[3500], 0.0);
        assert_eq!(x[6000], 2.0);
        let on = x.iter().filter(|&&v| v != 0.0).count();
        assert_eq!(on, 2500 + 2500 + 1000); // the third pulse is cut by the end at 12 s
    }

    #[test]
    fn chirp_instantaneous_frequency_follows_the_law() {
        let g = grid(20_000.0, 4.0);
        for sweep in [Sweep::Linear, Sweep::Logarithmic] {
            let c = Chirp {
                f0: 10.0,
                f1: 250.0,
                amplitude: 1.5,
                sweep,
            };
            let x = c.sample(&g).unwrap();
            assert!(x.iter().all(|v| v.abs() <= 1.5));
            for t in [0.5, 1.5, 2.5, 3.5] {
                let expect = c.frequency(t, g.duration());
                let seen = zero_crossing_frequency(&x, &g, t, 0.2);
                assert!(
                    (seen - expect).abs() < 0.03 * expect + 5.0 / 0.4,
                    "{sweep:?} t={t}: {seen} Hz vs {expect} Hz"
                );
            }
        }
    }

    #[test]
    fn chirp_phase_is_continuous_and_matches_numerical_integral() {
        let g = grid(10_000.0, 2.0);
        let c = Chirp {
            f0: 6.0,
            f1: 25.0,
            amplitude: 1.0,
            sweep: Sweep::Logarithmic,
        };
        // trapezoidal integral of 2 pi f(t) against the closed form
        let mut phi = 0.0;
        let dt = 1.0 / g.fs();
        for k in 1..g.samples() {
            let (t0, t1) = (g.time(k - 1), g.time(k));
            phi += PI * (c.frequency(t0, 2.0) + c.frequency(t1, 2.0)) * dt;
            assert!((phi - c.phase(t1, 2.0)).abs() < 1e-5);
        }
    }

    #[test]
    fn band_noise_has_no_energy_outside_the_band() {
        let g = grid(2000.0, 8.0);
        let b = BandNoise {
            f0: 50.0,
            f1: 300.0,
            rms: 0.7,
            seed: 7,
        };
        let x = b.sample(&g).unwrap();
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        assert!((rms - 0.7).abs() < 1e-12);
        let mut s: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        FftPlannerScalar::new()
            .plan_fft_forward(s.len())
            .process(&mut s);
        let n = s.len();
        let (mut inside, mut outside) = (0.0, 0.0);
        for (k, c) in s.iter().enumerate() {
            let f = k.min(n - k) as f64 * g.fs() / n as f64;
            if (50.0..=300.0).contains(&f) {
                inside += c.norm_sqr();
            } else {
                outside += c.norm_sqr();
            }
        }
        assert!(
            outside / inside < 1e-24,
            "out-of-band ratio {}",
            outside / inside
        );
        // and the band is actually filled: both halves carry energy comparable in size
        let half = |lo: f64, hi: f64| -> f64 {
            s.iter()
                .enumerate()
                .filter(|(k, _)| {
                    let f = *k as f64 * g.fs() / n as f64;
                    f >= lo && f < hi
                })
                .map(|(_, c)| c.norm_sqr())
                .sum()
        };
        let ratio = half(50.0, 175.0) / half(175.0, 300.0);
        assert!((0.8..1.25).contains(&ratio), "band halves ratio {ratio}");
    }

    #[test]
    fn band_noise_is_reproducible_from_its_seed() {
        let g = grid(2000.0, 1.0);
        let b = BandNoise {
            f0: 0.0,
            f1: 800.0,
            rms: 1.0,
            seed: 42,
        };
        let x1 = b.sample(&g).unwrap();
        let x2 = b.sample(&g).unwrap();
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x1), bits(&x2));
        let x3 = BandNoise { seed: 43, ..b }.sample(&g).unwrap();
        let differing = x1.iter().zip(&x3).filter(|(a, b)| a != b).count();
        assert!(differing > x1.len() * 99 / 100);
    }

    #[test]
    fn bad_parameters_are_named_errors() {
        assert_eq!(
            SampleGrid::new(0.0, 1.0),
            Err(SignalError::BadSampleRate(0.0))
        );
        assert!(matches!(
            SampleGrid::new(100.0, 0.001),
            Err(SignalError::BadDuration(_))
        ));
        let g = grid(1000.0, 1.0);
        let c = Chirp {
            f0: 0.0,
            f1: 100.0,
            amplitude: 1.0,
            sweep: Sweep::Logarithmic,
        };
        assert!(matches!(c.sample(&g), Err(SignalError::BadBand { .. })));
        let c = Chirp {
            f1: 600.0,
            sweep: Sweep::Linear,
            ..c
        };
        assert!(matches!(c.sample(&g), Err(SignalError::BadBand { .. })));
        let p = PulseTrain {
            period: 5.0,
            duty: 1.5,
            amplitude: 1.0,
            delay: 0.0,
        };
        assert!(matches!(
            p.sample(&g),
            Err(SignalError::BadParameter { field: "duty", .. })
        ));
        let b = BandNoise {
            f0: 100.2,
            f1: 100.8,
            rms: 1.0,
            seed: 1,
        };
        assert!(matches!(b.sample(&g), Err(SignalError::BadBand { .. })));
    }
}
