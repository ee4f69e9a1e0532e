//! Data windows for Welch averaging, computed exactly as scipy's `get_window(name, n)`.
//!
//! The cosine-sum windows are `w[k] = sum_i a_i cos(i * phi_k)` with `phi_k` the `M` points of
//! `linspace(-pi, pi, M)` (scipy's `general_cosine`). The **periodic** form, the default for
//! spectral analysis (scipy `fftbins=True`), takes `M = n + 1` and drops the last point, so
//! Hann is `0.5 - 0.5 cos(2 pi k / n)`; the **symmetric** form (MATLAB/Octave `hann(n)`) takes
//! `M = n`.
//!
//! Window correction: the density scaling of [`crate::spectral`] divides by `fs * sum w^2`, so a
//! broadband (noise) level is correct for every window. A sinusoid's amplitude is read
//! correctly only after dividing by the coherent gain `sum w / n` (Hann 0.5, Hamming 0.54,
//! flat-top 0.2156, rectangular 1); the equivalent noise bandwidth
//! `n * sum w^2 / (sum w)^2` (in bins: Hann 1.5, Hamming 1.36, flat-top 3.77, rectangular 1) is
//! given by [`enbw_bins`].

use std::f64::consts::PI;

/// The window families.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    /// Periodic Hann, `a = [0.5, 0.5]` (scipy `'hann'`).
    Hann,
    /// Symmetric Hann (MATLAB/Octave `hann(n)`, scipy `get_window('hann', n, fftbins=False)`).
    HannSymmetric,
    /// Periodic Hamming, `a = [0.54, 0.46]`.
    Hamming,
    /// Periodic flat-top (scipy's five-term coefficients, after D'Antona and Ferrero 2006).
    FlatTop,
    /// All ones (scipy `'boxcar'`).
    Rectangular,
}

const HANN: &[f64] = &[0.5, 0.5];
const HAMMING: &[f64] = &[0.54, 0.46];
const FLATTOP: &[f64] = &[
    0.21557895,
    0.41663158,
    0.277263158,
    0.083578947,
    0.006947368,
];

impl std::str::FromStr for Window {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "hann" | "hanning" => Ok(Window::Hann),
            "hann-symmetric" => Ok(Window::HannSymmetric),
            "hamming" => Ok(Window::Hamming),
            "flattop" | "flat-top" => Ok(Window::FlatTop),
            "rectangular" | "boxcar" | "none" => Ok(Window::Rectangular),
            _ => Err(format!(
                "unknown window `{s}` (expected hann, hann-symmetric, hamming, flattop or rectangular)"
            )),
        }
    }
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Window::Hann => "hann",
            Window::HannSymmetric => "hann-symmetric",
            Window::Hamming => "hamming",
            Window::FlatTop => "flattop",
            Window::Rectangular => "rectangular",
        })
    }
}

impl Window {
    /// The `n` window samples.
    pub fn samples(self, n: usize) -> Vec<f64> {
        match self {
            Window::Hann => periodic(HANN, n),
            Window::HannSymmetric => general_cosine(HANN, n),
            Window::Hamming => periodic(HAMMING, n),
            Window::FlatTop => periodic(FLATTOP, n),
            Window::Rectangular => vec![1.0; n],
        }
    }
}

fn periodic(a: &[f64], n: usize) -> Vec<f64> {
    let mut w = general_cosine(a, n + 1);
    w.truncate(n);
    w
}

/// scipy `general_cosine(m, a, sym=True)`; a single point is `[1]` as in scipy.
fn general_cosine(a: &[f64], m: usize) -> Vec<f64> {
    if m <= 1 {
        return vec![1.0; m];
    }
    // numpy linspace(-pi, pi, m): start + k * step, the last point exactly pi.
    let step = 2.0 * PI / (m - 1) as f64;
    (0..m)
        .map(|k| {
            let phi = if k == m - 1 {
                PI
            } else {
                -PI + k as f64 * step
            };
            a.iter()
                .enumerate()
                .map(|(i, &ai)| ai * (i as f64 * phi).cos())
                .sum()
        })
        .collect()
}

/// Equivalent noise bandwidth in bins, `n * sum w^2 / (sum w)^2`.
pub fn enbw_bins(w: &[f64]) -> f64 {
    let s1: f64 = w.iter().sum();
    let s2: f64 = w.iter().map(|v| v * v).sum();
    w.len() as f64 * s2 / (s1 * s1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hann_periodic_and_symmetric() {
        let n = 16;
        let w = Window::Hann.samples(n);
        for (k, v) in w.iter().enumerate() {
            let e = 0.5 - 0.5 * (2.0 * PI * k as f64 / n as f64).cos();
            assert!((v - e).abs() < 1e-15, "{k}: {v} vs {e}");
        }
        let s = Window::HannSymmetric.samples(n);
        assert!(s[0].abs() < 1e-16 && s[n - 1].abs() < 1e-16);
        for (a, b) in s.iter().zip(s.iter().rev()) {
            assert!((a - b).abs() < 1e-15);
        }
        assert!((enbw_bins(&Window::Hann.samples(1024)) - 1.5).abs() < 1e-12);
        assert_eq!(Window::Rectangular.samples(3), [1.0; 3]);
        assert_eq!(Window::HannSymmetric.samples(1), [1.0]);
    }

    #[test]
    fn matches_scipy_get_window() {
        // scipy.signal.get_window(name, 8) printed with repr().
        let hamming = [
            0.08000000000000007,
            0.21473088065418822,
            0.54,
            0.865269119345812,
            1.0,
            0.865269119345812,
            0.54,
            0.21473088065418822,
        ];
        let flattop = [
            -0.0004210510000000013,
            -0.026872193286334545,
            -0.05473684,
            0.4441353572863345,
            1.000000003,
            0.4441353572863345,
            -0.05473684,
            -0.026872193286334545,
        ];
        for (w, e) in [(Window::Hamming, hamming), (Window::FlatTop, flattop)] {
            for (a, b) in w.samples(8).iter().zip(e) {
                assert!((a - b).abs() < 1e-15, "{w}: {a} vs {b}");
            }
        }
        assert_eq!("flat-top".parse::<Window>(), Ok(Window::FlatTop));
        assert!("kaiser".parse::<Window>().is_err());
    }
}
