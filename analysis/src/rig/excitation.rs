//! Band-limited random excitation, periodic over the record.
//!
//! The signal is built in the frequency domain: every DFT bin `k` of an `n`-sample record whose
//! frequency `k fs / n` lies in `(f0, f1]` (and below Nyquist) gets an independent complex Gaussian
//! amplitude, every other bin zero; the inverse real FFT gives a Gaussian signal whose spectrum is
//! flat in the band and exactly zero outside it. Its period is the record, so it is also the exact
//! sample sequence of a continuous band-limited signal: [`super::response`] turns it into exact
//! samples of a continuous system's steady-state response. The result is scaled to the requested rms.

use num_complex::Complex64;
use rand::Rng;
use rand_distr::StandardNormal;
use realfft::RealFftPlanner;

/// A frequency band `(f0, f1]` in Hz (DC is never excited).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub f0: f64,
    pub f1: f64,
}

/// Why a band cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BandError {
    #[error("band `{0}`: expected F0:F1 in Hz")]
    Syntax(String),
    #[error("band {f0}:{f1} Hz: need 0 <= f0 < f1 <= fs/2 = {nyquist} Hz")]
    Range { f0: f64, f1: f64, nyquist: f64 },
}

impl Band {
    /// Parse `F0:F1` (Hz), e.g. `0:800`.
    pub fn parse(text: &str) -> Result<Self, BandError> {
        let syntax = || BandError::Syntax(text.to_string());
        let (a, b) = text.split_once(':').ok_or_else(syntax)?;
        let f0 = a.trim().parse::<f64>().map_err(|_| syntax())?;
        let f1 = b.trim().parse::<f64>().map_err(|_| syntax())?;
        Ok(Self { f0, f1 })
    }

    /// Check the band against a sampling rate.
    pub fn check(&self, fs: f64) -> Result<(), BandError> {
        let nyquist = 0.5 * fs;
        if self.f0.is_finite()
            && self.f1.is_finite()
            && 0.0 <= self.f0
            && self.f0 < self.f1
            && self.f1 <= nyquist
        {
            Ok(())
        } else {
            Err(BandError::Range {
                f0: self.f0,
                f1: self.f1,
                nyquist,
            })
        }
    }

    /// True if `f` (Hz) is excited.
    pub fn contains(&self, f: f64) -> bool {
        f > self.f0 && f <= self.f1
    }
}

/// `n` samples at `fs` of periodic Gaussian noise band-limited to `band`, with the given rms
/// (zero if the band holds no DFT bin).
pub fn band_limited_noise(n: usize, fs: f64, band: Band, rms: f64, rng: &mut impl Rng) -> Vec<f64> {
    let bins = n / 2 + 1;
    let mut spectrum = vec![Complex64::new(0.0, 0.0); bins];
    for (k, x) in spectrum.iter_mut().enumerate().skip(1) {
        let f = k as f64 * fs / n as f64;
        let nyquist_bin = n % 2 == 0 && k == bins - 1;
        if band.contains(f) && !nyquist_bin {
            let re: f64 = rng.sample(StandardNormal);
            let im: f64 = rng.sample(StandardNormal);
            *x = Complex64::new(re, im);
        }
    }
    let mut out = vec![0.0; n];
    RealFftPlanner::<f64>::new()
        .plan_fft_inverse(n)
        .process(&mut spectrum, &mut out)
        .expect("DC and Nyquist bins are real");
    let actual = (out.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    if actual > 0.0 {
        out.iter_mut().for_each(|v| *v *= rms / actual);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn spectrum_is_confined_to_the_band_and_rms_is_exact() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let (n, fs) = (4096, 2048.0);
        let band = Band {
            f0: 100.0,
            f1: 300.0,
        };
        let x = band_limited_noise(n, fs, band, 0.7, &mut rng);
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        assert!((rms - 0.7).abs() < 1e-12);
        let mut buf = x.clone();
        let mut spec = vec![Complex64::new(0.0, 0.0); n / 2 + 1];
        RealFftPlanner::<f64>::new()
            .plan_fft_forward(n)
            .process(&mut buf, &mut spec)
            .unwrap();
        let peak = spec.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for (k, z) in spec.iter().enumerate() {
            let f = k as f64 * fs / n as f64;
            if !band.contains(f) {
                assert!(z.norm() < 1e-10 * peak, "bin {k} ({f} Hz) = {z}");
            }
        }
        // same seed, same signal
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        assert_eq!(x, band_limited_noise(n, fs, band, 0.7, &mut rng));
    }

    #[test]
    fn bands_are_parsed_and_checked() {
        assert_eq!(Band::parse("0:800").unwrap(), Band { f0: 0.0, f1: 800.0 });
        assert!(matches!(Band::parse("800"), Err(BandError::Syntax(_))));
        assert!(matches!(Band::parse("a:b"), Err(BandError::Syntax(_))));
        assert!(Band {
            f0: 0.0,
            f1: 1024.0
        }
        .check(2048.0)
        .is_ok());
        for (f0, f1) in [(0.0, 1100.0), (300.0, 200.0), (-1.0, 10.0)] {
            assert!(matches!(
                Band { f0, f1 }.check(2048.0),
                Err(BandError::Range { .. })
            ));
        }
    }
}
