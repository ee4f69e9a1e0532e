//! Welch spectral estimation: cross-spectral matrices, H1/H2 FRF estimators, coherence.
//!
//! Conventions (identical to scipy `csd(x, y, fs, window, nperseg, noverlap, detrend,
//! scaling='density')`, Welch 1967; REFERENCE.md §4):
//! - **Segments** of `nperseg` samples start at `k * step`, `step = nperseg - noverlap`,
//!   `k = 0 .. K-1` with `K = (N - noverlap) / step` (integer division): the tail that does not
//!   fill a segment is dropped, nothing is padded. An overlap given as a fraction becomes
//!   `noverlap = round(fraction * nperseg)` (ties to even, as Python's `round`): 66.67 % of
//!   16384 is 10923.
//! - **Detrend** per segment before windowing: none, constant (the segment mean, scipy's
//!   default) or linear (least-squares line).
//! - **Cross spectrum** `P_ab(f_k) = c * mean_segments conj(X_a[k]) X_b[k]` — conjugate on the
//!   *first* argument, `X = rfft(w * segment)`, `c = 1 / (fs * sum w^2)` (density, units²/Hz).
//!   One-sided: bins `1 .. nperseg/2 - 1` are doubled, DC and (for even `nperseg`) Nyquist are not.
//!   Frequencies `f_k = k fs / nperseg`, `k = 0 ..= nperseg/2`.
//! - **Matrices** in the notation `S_ab = E[a b^H]` (column vectors `x` of the m excitations,
//!   `y` of the p responses): `S_xx[i][j] = P_{x_j x_i}`, `S_yx[o][i] = P_{x_i y_o}`, so for
//!   SISO `S_yx = P_xy` of scipy.
//! - **H1** `= S_yx S_xx^{-1}` (minimises output noise; for SISO `P_xy / P_xx`); **H2**
//!   `= S_yy S_xy^{-1}` (minimises input noise; SISO `P_yy / P_yx`), defined for one
//!   excitation (per response) or a square system. Both follow `y = H x` with the phase of
//!   `e^{+j 2 pi f t}`: a pure delay gives a negative phase slope.
//! - **Ordinary coherence** per pair `|P_xy|^2 / (P_xx P_yy)`; **multiple coherence** per
//!   output `Re(s^H P_xx^{-1} s) / P_yy` with `s[i] = P_{x_i y}` (Bendat & Piersol, ch. 7).
//! - **Standard deviation of H1** ([`welch_std`]): the random error of a least-squares spectral
//!   estimate (Bendat & Piersol, *Random Data*, 4th ed. 2010, ch. 9: for one input
//!   `eps[|H|] = sqrt(1 - g^2) / (|g| sqrt(2 n_d))`, the same in radians for the phase), as the
//!   complex standard deviation `sqrt(E|H^ - H|^2) = sqrt((1 - g^2_{y:x}) P_yy [P_xx^{-1}]_jj / n_d)`
//!   (for one input `|H| sqrt((1 - g^2) / (g^2 n_d))`, i.e. `sqrt 2 eps |H|`), with the multiple
//!   coherence `g^2_{y:x}` for several inputs. `n_d` is the number of *independent* averages:
//!   overlapping segments are correlated, so `n_d = K / (1 + 2 sum_{l=1}^{K-1} (1 - l/K) rho_l^2)`
//!   with `rho_l = sum_t w_t w_{t + l S} / sum_t w_t^2` (Welch 1967, eq. (11); Hann at 50 %
//!   overlap: `rho_1 = 1/6`, so `n_d` is about `K / 1.06`) ([`Welch::independent_averages`]).

use crate::band::Band;
use crate::frf::{Frf, FrfError};
use crate::record::{RecordError, TimeRecord};
use crate::window::Window;
use faer::Mat;
use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Why a spectral estimate cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectralError {
    #[error("sample rate must be finite and > 0 Hz, found {0}")]
    BadSampleRate(f64),
    #[error("nperseg must be at least 2, found {0}")]
    BadSegmentLength(usize),
    #[error("overlap fraction must lie in [0, 1), found {0}")]
    BadOverlapFraction(f64),
    #[error("noverlap {noverlap} must be smaller than nperseg {nperseg}")]
    OverlapTooLarge { noverlap: usize, nperseg: usize },
    #[error("record of {len} samples is shorter than one segment of {nperseg}")]
    RecordTooShort { len: usize, nperseg: usize },
    #[error("at least one channel is needed")]
    NoChannels,
    #[error("every one of the {segments} segments holds a missing (NaN) sample: no complete segment to average")]
    NoCompleteSegment { segments: usize },
    #[error("channel {index} has {len} samples, channel 0 has {expected}")]
    LengthMismatch {
        index: usize,
        len: usize,
        expected: usize,
    },
    #[error("at least one excitation and one response are needed")]
    NoPairs,
    #[error("H2 needs one excitation or as many responses as excitations (m = {m}, p = {p})")]
    H2NotSquare { m: usize, p: usize },
    #[error("the spectral matrix to invert is singular at {freq_hz} Hz (no excitation there? restrict the band with --fmin/--fmax)")]
    Singular { freq_hz: f64 },
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Frf(#[from] FrfError),
}

/// Per-segment detrending (scipy `detrend=False | 'constant' | 'linear'`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detrend {
    None,
    Constant,
    Linear,
}

impl std::str::FromStr for Detrend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" | "false" => Ok(Detrend::None),
            "constant" | "mean" => Ok(Detrend::Constant),
            "linear" => Ok(Detrend::Linear),
            _ => Err(format!(
                "unknown detrend `{s}` (expected none, constant or linear)"
            )),
        }
    }
}

/// Segment overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Overlap {
    /// A fraction in [0, 1) of the segment; `noverlap = round(fraction * nperseg)`.
    Fraction(f64),
    /// A number of samples, smaller than the segment.
    Samples(usize),
}

/// Welch settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchConfig {
    pub nperseg: usize,
    pub overlap: Overlap,
    pub window: Window,
    pub detrend: Detrend,
}

impl WelchConfig {
    /// The overlap in samples, validated.
    pub fn noverlap(&self) -> Result<usize, SpectralError> {
        if self.nperseg < 2 {
            return Err(SpectralError::BadSegmentLength(self.nperseg));
        }
        let noverlap = match self.overlap {
            Overlap::Fraction(f) if (0.0..1.0).contains(&f) => {
                (f * self.nperseg as f64).round_ties_even() as usize
            }
            Overlap::Fraction(f) => return Err(SpectralError::BadOverlapFraction(f)),
            Overlap::Samples(n) => n,
        };
        if noverlap >= self.nperseg {
            return Err(SpectralError::OverlapTooLarge {
                noverlap,
                nperseg: self.nperseg,
            });
        }
        Ok(noverlap)
    }
}

/// A Welch estimator planned for one segment length: the real FFT, the window and all
/// per-segment buffers are made once and reused for every segment and every call.
pub struct Welch {
    fs_hz: f64,
    nperseg: usize,
    noverlap: usize,
    detrend: Detrend,
    window: Vec<f64>,
    /// `1 / (fs * sum w^2)`.
    scale: f64,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    scratch: Vec<Complex64>,
    /// One spectrum per channel of the current segment.
    spectra: Vec<Vec<Complex64>>,
}

impl Welch {
    /// Plan for records sampled at `fs_hz`.
    pub fn new(fs_hz: f64, config: &WelchConfig) -> Result<Welch, SpectralError> {
        if !(fs_hz.is_finite() && fs_hz > 0.0) {
            return Err(SpectralError::BadSampleRate(fs_hz));
        }
        let noverlap = config.noverlap()?;
        let window = config.window.samples(config.nperseg);
        let scale = 1.0 / (fs_hz * window.iter().map(|w| w * w).sum::<f64>());
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(config.nperseg);
        Ok(Welch {
            fs_hz,
            nperseg: config.nperseg,
            noverlap,
            detrend: config.detrend,
            window,
            scale,
            input: fft.make_input_vec(),
            scratch: fft.make_scratch_vec(),
            spectra: Vec::new(),
            fft,
        })
    }

    /// Overlap in samples.
    pub fn noverlap(&self) -> usize {
        self.noverlap
    }

    /// Segment length.
    pub fn nperseg(&self) -> usize {
        self.nperseg
    }

    /// Frequency resolution `fs / nperseg` in Hz (computed as numpy's `rfftfreq`).
    pub fn df_hz(&self) -> f64 {
        1.0 / (self.nperseg as f64 * (1.0 / self.fs_hz))
    }

    /// The window samples in use.
    pub fn window(&self) -> &[f64] {
        &self.window
    }

    /// The number of independent averages `n_d` of `K` overlapping segments (module documentation).
    pub fn independent_averages(&self, k: usize) -> f64 {
        let step = self.nperseg - self.noverlap;
        let energy: f64 = self.window.iter().map(|w| w * w).sum();
        let mut denom = 1.0;
        for l in 1..k {
            let shift = l * step;
            if shift >= self.nperseg {
                break;
            }
            let rho: f64 = self.window[..self.nperseg - shift]
                .iter()
                .zip(&self.window[shift..])
                .map(|(a, b)| a * b)
                .sum::<f64>()
                / energy;
            denom += 2.0 * (1.0 - l as f64 / k as f64) * rho * rho;
        }
        k as f64 / denom
    }

    /// Number of averaged segments for a record of `len` samples.
    pub fn nsegments(&self, len: usize) -> Result<usize, SpectralError> {
        if len < self.nperseg {
            return Err(SpectralError::RecordTooShort {
                len,
                nperseg: self.nperseg,
            });
        }
        Ok((len - self.noverlap) / (self.nperseg - self.noverlap))
    }

    /// The one-sided cross-spectral matrix of all `channels` (equal lengths): every
    /// `P_ab = csd(channels[a], channels[b])` of the module conventions. A segment in which any
    /// channel has a non-finite sample (a missing one, `NaN`, in a record with gaps) is left
    /// out of the average ([`CrossSpectra::dropped`] counts them); none left is an error.
    pub fn cross_spectra(&mut self, channels: &[&[f64]]) -> Result<CrossSpectra, SpectralError> {
        let n = channels.len();
        if n == 0 {
            return Err(SpectralError::NoChannels);
        }
        let len = channels[0].len();
        if let Some((index, c)) = channels.iter().enumerate().find(|(_, c)| c.len() != len) {
            return Err(SpectralError::LengthMismatch {
                index,
                len: c.len(),
                expected: len,
            });
        }
        let nseg = self.nsegments(len)?;
        let nf = self.nperseg / 2 + 1;
        let step = self.nperseg - self.noverlap;
        self.spectra.resize_with(n, || vec![Complex64::ZERO; nf]);
        let mut acc = vec![Complex64::ZERO; n * (n + 1) / 2 * nf];
        let mut dropped = 0;
        for s in 0..nseg {
            let start = s * step;
            let complete = channels
                .iter()
                .all(|x| x[start..start + self.nperseg].iter().all(|v| v.is_finite()));
            if !complete {
                dropped += 1;
                continue;
            }
            for (c, x) in channels.iter().enumerate() {
                self.segment_spectrum(&x[start..start + self.nperseg], c);
            }
            let mut pair = 0;
            for a in 0..n {
                for b in a..n {
                    let (xa, xb) = (&self.spectra[a], &self.spectra[b]);
                    for ((p, u), v) in acc[pair * nf..(pair + 1) * nf].iter_mut().zip(xa).zip(xb) {
                        *p += u.conj() * v;
                    }
                    pair += 1;
                }
            }
        }
        if dropped == nseg {
            return Err(SpectralError::NoCompleteSegment { segments: nseg });
        }
        // Density scaling, mean over segments, one-sided doubling (not DC, not Nyquist).
        let c = self.scale / (nseg - dropped) as f64;
        let last_doubled = if self.nperseg % 2 == 0 { nf - 1 } else { nf };
        for block in acc.chunks_exact_mut(nf) {
            for (k, p) in block.iter_mut().enumerate() {
                *p *= if k >= 1 && k < last_doubled {
                    2.0 * c
                } else {
                    c
                };
            }
        }
        Ok(CrossSpectra {
            freqs_hz: (0..nf).map(|k| k as f64 * self.df_hz()).collect(),
            nchannels: n,
            data: acc,
            averages: nseg - dropped,
            dropped,
        })
    }

    /// Detrend, window and transform one segment into `self.spectra[c]`.
    fn segment_spectrum(&mut self, seg: &[f64], c: usize) {
        let n = seg.len() as f64;
        let (offset, slope) = match self.detrend {
            Detrend::None => (0.0, 0.0),
            Detrend::Constant => (seg.iter().sum::<f64>() / n, 0.0),
            Detrend::Linear => {
                // Least-squares line a + b (i - ibar) with ibar = (n - 1) / 2.
                let ibar = (n - 1.0) / 2.0;
                let mean = seg.iter().sum::<f64>() / n;
                let sxy: f64 = seg
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (i as f64 - ibar) * (v - mean))
                    .sum();
                let slope = sxy / (n * (n * n - 1.0) / 12.0);
                (mean - slope * ibar, slope)
            }
        };
        for (i, ((d, &v), &w)) in self.input.iter_mut().zip(seg).zip(&self.window).enumerate() {
            *d = (v - offset - slope * i as f64) * w;
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.spectra[c], &mut self.scratch)
            .expect("buffers are planned for this FFT length");
    }
}

/// One-sided cross-spectral densities of `n` channels on `f_k`, `P_ab = csd(a, b)` (module
/// conventions); stored for `a <= b`, `P_ba = conj(P_ab)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossSpectra {
    freqs_hz: Vec<f64>,
    nchannels: usize,
    /// Pair-major: pair (a, b), a <= b, then frequency.
    data: Vec<Complex64>,
    averages: usize,
    dropped: usize,
}

impl CrossSpectra {
    /// Frequencies in Hz.
    pub fn freqs_hz(&self) -> &[f64] {
        &self.freqs_hz
    }
    /// Number of averaged segments.
    pub fn averages(&self) -> usize {
        self.averages
    }
    /// Number of segments left out for a missing sample.
    pub fn dropped(&self) -> usize {
        self.dropped
    }
    /// Number of channels.
    pub fn nchannels(&self) -> usize {
        self.nchannels
    }

    fn pair_index(&self, a: usize, b: usize) -> usize {
        // Pairs (a, b) with a <= b in row order: row a starts after sum_{r<a} (n - r).
        a * (2 * self.nchannels - a + 1) / 2 + (b - a)
    }

    /// `P_ab(f_k) = csd(channel a, channel b)`.
    pub fn get(&self, a: usize, b: usize, k: usize) -> Complex64 {
        let nf = self.freqs_hz.len();
        if a <= b {
            self.data[self.pair_index(a, b) * nf + k]
        } else {
            self.data[self.pair_index(b, a) * nf + k].conj()
        }
    }

    /// The auto spectrum `P_aa(f_k)` (real, >= 0).
    pub fn auto(&self, a: usize, k: usize) -> f64 {
        self.get(a, a, k).re
    }

    /// Only the lines inside `band`.
    pub fn band(&self, band: Band) -> Result<CrossSpectra, SpectralError> {
        let std::ops::Range { start: lo, end: hi } = band.lines(&self.freqs_hz);
        if lo >= hi {
            return Err(FrfError::EmptyBand {
                band,
                first: self.freqs_hz[0],
                last: self.freqs_hz[self.freqs_hz.len() - 1],
            }
            .into());
        }
        let nf = self.freqs_hz.len();
        let data = self
            .data
            .chunks_exact(nf)
            .flat_map(|block| block[lo..hi].iter().copied())
            .collect();
        Ok(CrossSpectra {
            freqs_hz: self.freqs_hz[lo..hi].to_vec(),
            nchannels: self.nchannels,
            data,
            averages: self.averages,
            dropped: self.dropped,
        })
    }

    /// H1 `= S_yx S_xx^{-1}` at every line, `p x m` (channel indices `x` excitations, `y`
    /// responses); solved as `H^T = P_xx^{-1} P_xy` with `P_xx[i][j] = P_{x_i x_j}`.
    pub fn h1(&self, x: &[usize], y: &[usize]) -> Result<Vec<Mat<Complex64>>, SpectralError> {
        self.solve_lines(x.len(), y.len(), |k, a, b| {
            // a: P_xx (m x m); b: P_xy (m x p).
            for (i, &xi) in x.iter().enumerate() {
                for (j, &xj) in x.iter().enumerate() {
                    a[i * x.len() + j] = self.get(xi, xj, k);
                }
                for (o, &yo) in y.iter().enumerate() {
                    b[i * y.len() + o] = self.get(xi, yo, k);
                }
            }
        })
    }

    /// H2 `= S_yy S_xy^{-1}`: per response for one excitation (`P_yy / P_yx`), or the matrix
    /// form for as many responses as excitations; solved as `H^T = P_yx^{-1} P_yy` with
    /// `P_yx[o][i] = P_{y_o x_i}` and `P_yy[o][q] = P_{y_o y_q}`.
    pub fn h2(&self, x: &[usize], y: &[usize]) -> Result<Vec<Mat<Complex64>>, SpectralError> {
        let (m, p) = (x.len(), y.len());
        if m == 1 && p > 1 {
            // One 1 x 1 problem per response.
            let cols = y
                .iter()
                .map(|&yo| self.h2(x, &[yo]))
                .collect::<Result<Vec<_>, _>>()?;
            return Ok((0..self.freqs_hz.len())
                .map(|k| Mat::from_fn(p, 1, |o, _| cols[o][k][(0, 0)]))
                .collect());
        }
        if m != p {
            return Err(SpectralError::H2NotSquare { m, p });
        }
        self.solve_lines(m, p, |k, a, b| {
            for (o, &yo) in y.iter().enumerate() {
                for (i, &xi) in x.iter().enumerate() {
                    a[o * m + i] = self.get(yo, xi, k);
                }
                for (q, &yq) in y.iter().enumerate() {
                    b[o * p + q] = self.get(yo, yq, k);
                }
            }
        })
    }

    /// At every line, fill `a` (m x m) and `b` (m x p) row-major, solve `a z = b` and return
    /// `H = z^T` (p x m).
    fn solve_lines(
        &self,
        m: usize,
        p: usize,
        fill: impl Fn(usize, &mut [Complex64], &mut [Complex64]),
    ) -> Result<Vec<Mat<Complex64>>, SpectralError> {
        if m == 0 || p == 0 {
            return Err(SpectralError::NoPairs);
        }
        let mut a = vec![Complex64::ZERO; m * m];
        let mut b = vec![Complex64::ZERO; m * p];
        let mut out = Vec::with_capacity(self.freqs_hz.len());
        for (k, &f) in self.freqs_hz.iter().enumerate() {
            fill(k, &mut a, &mut b);
            if !crate::linalg::solve_complex_in_place(&mut a, m, &mut b, p) {
                return Err(SpectralError::Singular { freq_hz: f });
            }
            out.push(Mat::from_fn(p, m, |o, i| b[i * p + o]));
        }
        Ok(out)
    }

    /// Ordinary coherence `|P_xy|^2 / (P_xx P_yy)` of every response/excitation pair, `p x m`.
    pub fn coherence(&self, x: &[usize], y: &[usize]) -> Vec<Mat<f64>> {
        (0..self.freqs_hz.len())
            .map(|k| {
                Mat::from_fn(y.len(), x.len(), |o, i| {
                    self.get(x[i], y[o], k).norm_sqr() / (self.auto(x[i], k) * self.auto(y[o], k))
                })
            })
            .collect()
    }

    /// Multiple coherence of every response, `Re(s^H P_xx^{-1} s) / P_yy` with `s[i] = P_{x_i y}`;
    /// `h1` is [`h1`](Self::h1) of the same channels (row `o` of `H1` is `P_xx^{-1} s` transposed).
    /// Indexed `[output][line]`.
    pub fn multiple_coherence(
        &self,
        x: &[usize],
        y: &[usize],
        h1: &[Mat<Complex64>],
    ) -> Vec<Vec<f64>> {
        y.iter()
            .enumerate()
            .map(|(o, &yo)| {
                (0..self.freqs_hz.len())
                    .map(|k| {
                        let num: f64 = x
                            .iter()
                            .enumerate()
                            .map(|(i, &xi)| (self.get(xi, yo, k).conj() * h1[k][(o, i)]).re)
                            .sum();
                        num / self.auto(yo, k)
                    })
                    .collect()
            })
            .collect()
    }
}

/// The standard deviation of every H1 line and pair (module documentation, Bendat & Piersol ch. 9):
/// `sqrt((1 - g^2_{y_o:x}) P_{y_o y_o} [P_xx^{-1}]_{ii} / n_d)`, `p x m` per line; `mc` is the
/// multiple coherence `[output][line]` of [`CrossSpectra::multiple_coherence`] and `n_d` the
/// independent averages. A line whose `P_xx` cannot be inverted gets `inf`.
pub fn welch_std(
    cs: &CrossSpectra,
    x: &[usize],
    y: &[usize],
    mc: &[Vec<f64>],
    n_d: f64,
) -> Vec<Mat<f64>> {
    let m = x.len();
    let mut a = vec![Complex64::ZERO; m * m];
    let mut inv = vec![Complex64::ZERO; m * m];
    (0..cs.freqs_hz().len())
        .map(|k| {
            for (i, &xi) in x.iter().enumerate() {
                for (j, &xj) in x.iter().enumerate() {
                    a[i * m + j] = cs.get(xi, xj, k);
                    inv[i * m + j] = if i == j {
                        Complex64::ONE
                    } else {
                        Complex64::ZERO
                    };
                }
            }
            let ok = crate::linalg::solve_complex_in_place(&mut a, m, &mut inv, m);
            Mat::from_fn(y.len(), m, |o, i| {
                let residual = (1.0 - mc[o][k]).max(0.0) * cs.auto(y[o], k);
                let v = residual * inv[i * m + i].re / n_d;
                if ok && v.is_finite() {
                    v.max(0.0).sqrt()
                } else {
                    f64::INFINITY
                }
            })
        })
        .collect()
}

/// Which FRF estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimator {
    /// `S_yx S_xx^{-1}`: unbiased under output noise (the usual choice).
    H1,
    /// `S_yy S_xy^{-1}`: unbiased under input noise; better at resonances.
    H2,
}

impl std::str::FromStr for Estimator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "h1" | "H1" => Ok(Estimator::H1),
            "h2" | "H2" => Ok(Estimator::H2),
            _ => Err(format!("unknown estimator `{s}` (expected h1 or h2)")),
        }
    }
}

/// An FRF estimated from a record, with what was averaged.
#[derive(Debug, Clone)]
pub struct FrfEstimate {
    /// The FRF (outputs = responses, inputs = excitations) with the ordinary coherence per pair.
    pub frf: Frf,
    /// Multiple coherence `[output][line]` (equals the ordinary coherence for one excitation).
    pub multiple_coherence: Vec<Vec<f64>>,
    /// Number of averaged segments.
    pub averages: usize,
    /// Segments left out because they hold a missing (`NaN`) sample ([`Welch::cross_spectra`]).
    pub dropped_segments: usize,
    /// Overlap in samples.
    pub noverlap: usize,
    /// Resolution in Hz.
    pub df_hz: f64,
    /// Independent averages `n_d` of the overlapping segments ([`Welch::independent_averages`]).
    pub independent_averages: f64,
    /// The standard deviation of H1 per line ([`welch_std`]; for H2 too as an approximation: the
    /// two agree where the coherence is high). Attach it with [`Frf::with_std`].
    pub std: Vec<Mat<f64>>,
}

/// Estimate the FRF from `excitations` to `responses` of `rec` (names unique across both lists)
/// on the lines inside `band` ([`Band::ALL`]: every line).
pub fn estimate_frf(
    rec: &TimeRecord,
    excitations: &[&str],
    responses: &[&str],
    config: &WelchConfig,
    estimator: Estimator,
    band: Band,
) -> Result<FrfEstimate, SpectralError> {
    let channels = rec.pair_channels(excitations, responses)?;
    let mut welch = Welch::new(rec.fs_hz(), config)?;
    let cs = welch.cross_spectra(&channels)?.band(band)?;
    let m = excitations.len();
    let x: Vec<usize> = (0..m).collect();
    let y: Vec<usize> = (m..channels.len()).collect();
    let h1 = cs.h1(&x, &y)?;
    let multiple_coherence = cs.multiple_coherence(&x, &y, &h1);
    let h = match estimator {
        Estimator::H1 => h1,
        Estimator::H2 => cs.h2(&x, &y)?,
    };
    let owned = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    let frf = Frf::new(
        cs.freqs_hz().to_vec(),
        owned(responses),
        owned(excitations),
        h,
        Some(cs.coherence(&x, &y)),
    )?
    .with_units(rec.units_of(responses), rec.units_of(excitations))?;
    let independent_averages = welch.independent_averages(cs.averages());
    let std = welch_std(&cs, &x, &y, &multiple_coherence, independent_averages);
    Ok(FrfEstimate {
        std,
        frf,
        multiple_coherence,
        averages: cs.averages(),
        dropped_segments: cs.dropped(),
        noverlap: welch.noverlap(),
        df_hz: welch.df_hz(),
        independent_averages,
    })
}
