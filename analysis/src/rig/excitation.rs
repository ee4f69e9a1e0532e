//! Excitation signals: band-limited random noise periodic over the record, and random-phase
//! multisines (one period, repeated).
//!
//! The signal is built in the frequency domain: every DFT bin `k` of an `n`-sample record whose
//! frequency `k fs / n` lies in `(lo, hi]` ([`excites`]; and below Nyquist) gets an independent complex Gaussian
//! amplitude, every other bin zero; the inverse real FFT gives a Gaussian signal whose spectrum is
//! flat in the band and exactly zero outside it. Its period is the record, so it is also the exact
//! sample sequence of a continuous band-limited signal: [`super::response`] turns it into exact
//! samples of a continuous system's steady-state response. The result is scaled to the requested rms.

pub use avc_ident::band::Band;
use num_complex::Complex64;
use rand::Rng;
use rand_distr::StandardNormal;
use realfft::RealFftPlanner;

/// Why a band cannot be excited at a sampling rate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExcitationBandError {
    /// An empty band, or one reaching above the Nyquist frequency.
    #[error("excitation band {band}: need a positive width and an upper edge at most fs/2 = {nyquist} Hz")]
    Range { band: Band, nyquist: f64 },
    /// The band holds no measurable line (between the first line and Nyquist).
    #[error("excitation band {band}: no line between df = {df_hz} Hz and Nyquist")]
    NoLines { band: Band, df_hz: f64 },
}

/// Check an excitation band against a sampling rate: a positive width, at most `fs / 2`.
pub fn check_band(band: Band, fs: f64) -> Result<(), ExcitationBandError> {
    let nyquist = 0.5 * fs;
    if band.width() > 0.0 && band.hi_hz() <= nyquist {
        Ok(())
    } else {
        Err(ExcitationBandError::Range { band, nyquist })
    }
}

/// Whether `band` excites the frequency `f_hz`: `lo < f <= hi` (the lower edge is not excited,
/// so a band from 0 Hz leaves DC out).
pub fn excites(band: Band, f_hz: f64) -> bool {
    f_hz > band.lo_hz() && band.contains(f_hz)
}

/// `n` samples at `fs` of periodic Gaussian noise band-limited to `band`, with the given rms
/// (zero if the band holds no DFT bin).
pub fn band_limited_noise(n: usize, fs: f64, band: Band, rms: f64, rng: &mut impl Rng) -> Vec<f64> {
    let spectrum = band_bins(n, fs, band, |_| true)
        .map(|on| {
            if on {
                let re: f64 = rng.sample(StandardNormal);
                let im: f64 = rng.sample(StandardNormal);
                Complex64::new(re, im)
            } else {
                Complex64::ZERO
            }
        })
        .collect();
    synthesise(spectrum, n, rms)
}

/// The frequency grid of a multisine: every line of the band, or its odd lines only (the even
/// lines then show nonlinear distortion and noise; Pintelon & Schoukens 2012, §3.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    Full,
    Odd,
}

impl std::str::FromStr for Grid {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "full" => Ok(Self::Full),
            "odd" => Ok(Self::Odd),
            _ => Err(format!(
                "unknown multisine grid `{s}` (expected full or odd)"
            )),
        }
    }
}

/// Random-phase multisines for several inputs, one period of `n` samples: every grid line of the
/// band gets amplitude 1 and an independent uniform phase per input (Schroeder-free: a crest
/// factor of about 3.5 like Gaussian noise, Pintelon & Schoukens 2012, §5.2).
///
/// For `m` inputs measured in `B >= m` blocks, [`Multisine::period`] turns input `i`'s phase in
/// block `b` by `2 pi i b / B` at every line (the orthogonal multisines of Dobrowiecki et al.
/// 2006): the excitation matrix of every line is `diag(A) T` with the unitary DFT matrix `T`, as
/// well conditioned as it can be. The rotation keeps every line's amplitude, so every block of an
/// input has the same rms.
#[derive(Clone, Debug)]
pub struct Multisine {
    n: usize,
    spectra: Vec<Vec<Complex64>>,
}

impl Multisine {
    /// Multisines on `grid` within `band` for `inputs` inputs.
    pub fn new(
        n: usize,
        fs: f64,
        band: Band,
        grid: Grid,
        inputs: usize,
        rng: &mut impl Rng,
    ) -> Self {
        let on_grid = |k: usize| grid == Grid::Full || k % 2 == 1;
        let spectra = (0..inputs)
            .map(|_| {
                band_bins(n, fs, band, on_grid)
                    .map(|on| {
                        if on {
                            Complex64::from_polar(1.0, rng.random_range(0.0..std::f64::consts::TAU))
                        } else {
                            Complex64::ZERO
                        }
                    })
                    .collect()
            })
            .collect();
        Self { n, spectra }
    }

    /// One period of input `input` in block `block` of `blocks`, scaled to `rms`.
    pub fn period(&self, input: usize, block: usize, blocks: usize, rms: f64) -> Vec<f64> {
        let turn = Complex64::from_polar(
            1.0,
            std::f64::consts::TAU * (input * block) as f64 / blocks as f64,
        );
        let spectrum = self.spectra[input].iter().map(|x| x * turn).collect();
        synthesise(spectrum, self.n, rms)
    }
}

/// For every one-sided DFT bin of an `n`-sample record, whether it is excited: in `band`, not DC
/// or Nyquist, and `pick(k)`.
fn band_bins(
    n: usize,
    fs: f64,
    band: Band,
    pick: impl Fn(usize) -> bool,
) -> impl Iterator<Item = bool> {
    let bins = n / 2 + 1;
    (0..bins).map(move |k| {
        let f = k as f64 * fs / n as f64;
        let nyquist_bin = n % 2 == 0 && k == bins - 1;
        k > 0 && excites(band, f) && !nyquist_bin && pick(k)
    })
}

/// The real signal of a one-sided spectrum (inverse real FFT), scaled to `rms` (left at zero when
/// the spectrum is).
fn synthesise(mut spectrum: Vec<Complex64>, n: usize, rms: f64) -> Vec<f64> {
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
        let band = Band::new(100.0, 300.0).unwrap();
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
            if !excites(band, f) {
                assert!(z.norm() < 1e-10 * peak, "bin {k} ({f} Hz) = {z}");
            }
        }
        // same seed, same signal
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        assert_eq!(x, band_limited_noise(n, fs, band, 0.7, &mut rng));
    }

    /// Odd grid: only odd bins of the band carry a line, each of amplitude 1 before scaling; the
    /// blocks turn input i's phases by 2 pi i b / B and keep its rms.
    #[test]
    fn multisine_blocks_are_orthogonal_turns_of_one_odd_grid() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (n, fs) = (512, 512.0);
        let band = Band::new(10.0, 100.0).unwrap();
        let ms = Multisine::new(n, fs, band, Grid::Odd, 2, &mut rng);
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let spectrum = |x: Vec<f64>| {
            let (mut buf, mut spec) = (x, fft.make_output_vec());
            fft.process(&mut buf, &mut spec).unwrap();
            spec
        };
        let base = spectrum(ms.period(1, 0, 3, 0.5));
        let turned = spectrum(ms.period(1, 2, 3, 0.5));
        for (k, (a, b)) in base.iter().zip(&turned).enumerate() {
            let on = k % 2 == 1 && (11..=99).contains(&k);
            assert_eq!(a.norm() > 1e-9, on, "bin {k}");
            if on {
                let want = Complex64::from_polar(1.0, std::f64::consts::TAU * 2.0 / 3.0);
                assert!((b / a - want).norm() < 1e-12, "bin {k}");
            }
        }
        for b in 0..3 {
            let x = ms.period(0, b, 3, 0.5);
            let rms = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
            assert!((rms - 0.5).abs() < 1e-12);
        }
    }

    #[test]
    fn excitation_bands_are_checked_against_the_rate() {
        let band = |lo, hi| Band::new(lo, hi).unwrap();
        assert!(check_band(band(0.0, 1024.0), 2048.0).is_ok());
        for b in [band(0.0, 1100.0), band(300.0, 300.0), Band::ALL] {
            assert!(matches!(
                check_band(b, 2048.0),
                Err(ExcitationBandError::Range { .. })
            ));
        }
        assert!(!excites(band(100.0, 300.0), 100.0) && excites(band(100.0, 300.0), 300.0));
    }
}
