//! FRF from periodic excitation (multisines): no window and no leakage, the noise of every line
//! from the spread between periods (Pintelon & Schoukens, *System Identification*, 2nd ed. 2012,
//! §2.4–2.5 and §7.2.1; for several inputs the orthogonal multisines of Dobrowiecki, Schoukens &
//! Guillaume, IEEE TIM 55(5), 2006).
//!
//! **Record layout.** The record is `B` blocks of equal length, each a whole number of periods of
//! `N` samples: the first `T` periods of every block (the transient after the excitation changed)
//! are dropped, the other `P >= 2` are used. Within a block every input repeats one period; between
//! blocks the inputs change (for `m` inputs at least `B = m` blocks with linearly independent
//! excitations, e.g. `U_i,b(k) = A_i(k) e^{j 2 pi i b / m}`).
//!
//! **Spectra.** `X_b,p(k) = sum_t x(t) e^{-j 2 pi k t / N}` over period `p` of block `b` (no
//! window, no scaling). At an excited line the steady-state response is exactly periodic, so
//! `Y_b,p(k) = G(k) U_b(k) + V_b,p(k)` with the noise `V` alone varying from period to period.
//!
//! **Estimate** (per line, eq. 2-35 and its MIMO form 7-9): with the period means `Ubar_b`, `Ybar_b`
//! stacked as `Ubar` (`m x B`) and `Ybar` (`p x B`), `G = Ybar Ubar^H (Ubar Ubar^H)^{-1}` (for
//! `B = m`: `Ybar Ubar^{-1}`).
//!
//! **Noise.** The sample variance of one period's output DFT, pooled over blocks,
//! `sigma_i^2(k) = sum_b sum_p |Y_i,b,p - Ybar_i,b|^2 / (B (P - 1))`, gives
//! `var(G_ij(k)) = sigma_i^2(k) / P [(Ubar Ubar^H)^{-1}]_jj` (the complex variance `E|G^ - G|^2`;
//! independent circular noise, the excitation recorded as generated; a measured excitation with
//! noise adds an errors-in-variables bias of order `1 / (P SNR_u^2)`).
//!
//! **Lines.** The lines of `[fmin, fmax]` (DC never) whose excitation power `tr(Ubar Ubar^H)` is at
//! least [`EXCITED_FLOOR`] of the largest of all lines up to Nyquist: the unexcited lines of an odd or sparse grid drop out and
//! their count is reported. A kept line with an input direction excited below `1e-10` of the mean
//! power is singular (a named error: the blocks' excitations are not independent there).

use crate::band::Band;
use crate::frf::{Frf, FrfError};
use crate::linalg::solve_complex_in_place;
use crate::record::{RecordError, TimeRecord};
use faer::Mat;
use num_complex::Complex64;
use realfft::RealFftPlanner;

/// A line is excited when its excitation power is at least this fraction of the largest (-60 dB).
pub const EXCITED_FLOOR: f64 = 1e-6;

/// Why a periodic estimate cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeriodicError {
    #[error("period must be at least 2 samples, found {0}")]
    BadPeriod(usize),
    #[error("{inputs} excitation(s) need at least as many blocks, found {blocks}")]
    TooFewBlocks { blocks: usize, inputs: usize },
    #[error(
        "record of {len} samples is not {blocks} block(s) of whole periods of {period} samples"
    )]
    NotWholePeriods {
        len: usize,
        period: usize,
        blocks: usize,
    },
    #[error("each block holds {periods} period(s); after {transient} transient period(s) at least 2 must remain for the noise estimate")]
    TooFewPeriods { periods: usize, transient: usize },
    #[error("no excited line in {band} (df = {df_hz} Hz)")]
    NoExcitedLines { band: Band, df_hz: f64 },
    #[error("the blocks' excitations are not independent at {freq_hz} Hz (an input not excited there, or blocks repeating the same excitation)")]
    Singular { freq_hz: f64 },
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Frf(#[from] FrfError),
}

/// How the record is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PeriodicConfig {
    /// Samples per period `N` (the line spacing is `fs / N`).
    pub period: usize,
    /// Blocks `B` (at least the number of excitations).
    pub blocks: usize,
    /// Periods dropped at the start of every block.
    pub transient_periods: usize,
}

/// A periodic FRF and what it was made with.
#[derive(Debug, Clone)]
pub struct PeriodicEstimate {
    /// The FRF on the excited lines with the standard deviation of every line ([`Frf::std`]),
    /// no coherence.
    pub frf: Frf,
    /// Periods used per block `P`.
    pub periods: usize,
    /// Blocks `B`.
    pub blocks: usize,
    /// Lines of the band left out as not excited.
    pub unexcited_lines: usize,
    /// Noise standard deviation of one period's output DFT relative to the rms of the mean output
    /// DFT over the kept lines, `[output][line]`.
    pub relative_noise: Vec<Vec<f64>>,
    /// Line spacing `fs / N` in Hz.
    pub df_hz: f64,
}

/// Estimate the FRF from `excitations` to `responses` of `rec` on the excited lines with
/// their frequency inside `band` (DC left out; [`Band::ALL`]: every line). Module documentation:
/// layout and formulas.
pub fn estimate_frf_periodic(
    rec: &TimeRecord,
    excitations: &[&str],
    responses: &[&str],
    config: &PeriodicConfig,
    band: Band,
) -> Result<PeriodicEstimate, PeriodicError> {
    let channels = rec.pair_channels(excitations, responses)?;
    let (m, q) = (excitations.len(), responses.len());
    let (n, nb) = (config.period, config.blocks);
    if n < 2 {
        return Err(PeriodicError::BadPeriod(n));
    }
    if nb < m.max(1) {
        return Err(PeriodicError::TooFewBlocks {
            blocks: nb,
            inputs: m,
        });
    }
    let len = rec.len();
    if len % nb != 0 || (len / nb) % n != 0 || len == 0 {
        return Err(PeriodicError::NotWholePeriods {
            len,
            period: n,
            blocks: nb,
        });
    }
    let per_block = len / nb / n;
    if per_block < config.transient_periods + 2 {
        return Err(PeriodicError::TooFewPeriods {
            periods: per_block,
            transient: config.transient_periods,
        });
    }
    let np = per_block - config.transient_periods;
    let df_hz = rec.fs_hz() / n as f64;
    let last = n / 2;
    let bins = band.bins(df_hz, last);
    let no_lines = || PeriodicError::NoExcitedLines { band, df_hz };
    if bins.is_empty() {
        return Err(no_lines());
    }
    let spectra = PeriodSpectra::new(&channels, n, nb, per_block, config.transient_periods);
    let power: Vec<f64> = (0..=last)
        .map(|k| {
            (0..m)
                .flat_map(|i| (0..nb).map(move |b| (i, b)))
                .map(|(i, b)| spectra.mean(i, b, k).norm_sqr())
                .sum()
        })
        .collect();
    let floor = EXCITED_FLOOR * power[1..].iter().copied().fold(0.0, f64::max);
    let kept: Vec<usize> = bins
        .clone()
        .filter(|&k| power[k] > 0.0 && power[k] >= floor)
        .collect();
    if kept.is_empty() {
        return Err(no_lines());
    }
    let mut a = vec![Complex64::ZERO; m * m];
    let mut z = vec![Complex64::ZERO; m * (q + m)];
    let (mut h, mut std) = (
        Vec::with_capacity(kept.len()),
        Vec::with_capacity(kept.len()),
    );
    let mut noise = vec![Vec::with_capacity(kept.len()); q];
    for &k in &kept {
        let freq_hz = k as f64 * df_hz;
        // a = Ubar Ubar^H, z = [Ubar Ybar^H | I].
        for i in 0..m {
            for j in 0..m {
                a[i * m + j] = (0..nb)
                    .map(|b| spectra.mean(i, b, k) * spectra.mean(j, b, k).conj())
                    .sum();
            }
            for o in 0..q {
                z[i * (q + m) + o] = (0..nb)
                    .map(|b| spectra.mean(i, b, k) * spectra.mean(m + o, b, k).conj())
                    .sum();
            }
            for j in 0..m {
                z[i * (q + m) + q + j] = Complex64::from(f64::from(u8::from(i == j)));
            }
        }
        let mean_power = power[k] / m as f64;
        if !solve_complex_in_place(&mut a, m, &mut z, q + m)
            || (0..m).any(|j| z[j * (q + m) + q + j].re * mean_power > 1e10)
        {
            return Err(PeriodicError::Singular { freq_hz });
        }
        // z[:, :q] = (Ubar Ubar^H)^{-1} Ubar Ybar^H = G^H.
        h.push(Mat::from_fn(q, m, |o, j| z[j * (q + m) + o].conj()));
        let var: Vec<f64> = (0..q).map(|o| spectra.variance(m + o, k)).collect();
        std.push(Mat::from_fn(q, m, |o, j| {
            (var[o] / np as f64 * z[j * (q + m) + q + j].re).sqrt()
        }));
        for (v, s) in noise.iter_mut().zip(&var) {
            v.push(s.sqrt());
        }
    }
    for (o, v) in noise.iter_mut().enumerate() {
        let ms = kept
            .iter()
            .flat_map(|&k| (0..nb).map(move |b| (k, b)))
            .map(|(k, b)| spectra.mean(m + o, b, k).norm_sqr())
            .sum::<f64>()
            / (kept.len() * nb) as f64;
        let rms = ms.sqrt();
        v.iter_mut().for_each(|x| *x /= rms);
    }
    let owned = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    let frf = Frf::new(
        kept.iter().map(|&k| k as f64 * df_hz).collect(),
        owned(responses),
        owned(excitations),
        h,
        None,
    )?
    .with_std(std)?
    .with_units(rec.units_of(responses), rec.units_of(excitations))?;
    Ok(PeriodicEstimate {
        frf,
        periods: np,
        blocks: nb,
        unexcited_lines: bins.len() - kept.len(),
        relative_noise: noise,
        df_hz,
    })
}

/// Every used period's one-sided DFT, `[channel][block][period][line]`, and its means over the
/// periods.
struct PeriodSpectra {
    spectra: Vec<Vec<Vec<Vec<Complex64>>>>,
    means: Vec<Vec<Vec<Complex64>>>,
}

impl PeriodSpectra {
    fn new(
        channels: &[&[f64]],
        n: usize,
        blocks: usize,
        per_block: usize,
        transient: usize,
    ) -> Self {
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut input = fft.make_input_vec();
        let mut output = fft.make_output_vec();
        let mut scratch = fft.make_scratch_vec();
        let spectra: Vec<Vec<Vec<Vec<Complex64>>>> = channels
            .iter()
            .map(|x| {
                (0..blocks)
                    .map(|b| {
                        (transient..per_block)
                            .map(|p| {
                                let start = (b * per_block + p) * n;
                                input.copy_from_slice(&x[start..start + n]);
                                fft.process_with_scratch(&mut input, &mut output, &mut scratch)
                                    .expect("buffers are planned for this FFT length");
                                output.clone()
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let means = spectra
            .iter()
            .map(|channel| {
                channel
                    .iter()
                    .map(|periods| {
                        let scale = 1.0 / periods.len() as f64;
                        (0..=n / 2)
                            .map(|k| periods.iter().map(|s| s[k]).sum::<Complex64>() * scale)
                            .collect()
                    })
                    .collect()
            })
            .collect();
        Self { spectra, means }
    }

    /// Period mean of channel `c` in block `b` at line `k`.
    fn mean(&self, c: usize, b: usize, k: usize) -> Complex64 {
        self.means[c][b][k]
    }

    /// Pooled sample variance of one period's DFT of channel `c` at line `k`.
    fn variance(&self, c: usize, k: usize) -> f64 {
        let blocks = &self.spectra[c];
        let np = blocks[0].len();
        let ss: f64 = blocks
            .iter()
            .enumerate()
            .flat_map(|(b, periods)| periods.iter().map(move |s| s[k] - self.mean(c, b, k)))
            .map(|d| d.norm_sqr())
            .sum();
        ss / (blocks.len() * (np - 1)) as f64
    }
}

#[cfg(test)]
mod tests;
