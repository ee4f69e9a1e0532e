//! MAL96 Algorithm 1: the signal subspace from an equidistant discrete FRF.
//!
//! Data `G_k = G(exp(j omega_k))`, `omega_k = pi k / M`, `k = 0..=M`. Extended to the full circle
//! by `G_{2M-k} = conj(G_k)`, the inverse DFT (MAL96 eq. (12))
//! `h_i = (1 / 2M) sum_{k=0}^{2M-1} G_k exp(+j 2 pi i k / 2M)`
//! gives the aliased Markov parameters `h_i = C A^{i-1} (I - A^{2M})^-1 B` (i >= 1), so the block
//! Hankel matrix `H_qr = [h_{i+j-1}]` (`qp x rm`, `q + r <= 2M`) has rank n exactly for finite M
//! (MAL96 eq. (14)). Its left singular vectors for the n largest singular values span the range
//! of the extended observability matrix. The IDFT is one real inverse FFT per channel
//! (`realfft`); the SVD of `H` is taken through the QR factorisation of `H^T` (only R is formed).

use super::arbitrary::Subspace;
use super::SubspaceError;
use faer::Mat;
use num_complex::Complex64;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Check `omega_k = pi k / M` for `k = 0..=M` (to 1e-9 of the spacing).
pub fn check_grid(omegas: &[f64], freqs_hz: &[f64]) -> Result<(), SubspaceError> {
    let big_m = omegas.len().saturating_sub(1);
    if big_m == 0 {
        return Err(SubspaceError::TooFewFrequencies {
            lines: omegas.len(),
            needed: 3,
            order: 0,
            q: 0,
        });
    }
    let step = PI / big_m as f64;
    for (k, &w) in omegas.iter().enumerate() {
        let expected = step * k as f64;
        if (w - expected).abs() > 1e-9 * step {
            return Err(SubspaceError::NotEquidistant {
                line: k,
                value: freqs_hz[k],
                expected: freqs_hz[big_m] * k as f64 / big_m as f64,
            });
        }
    }
    Ok(())
}

/// Aliased Markov parameters `h_0..h_{2M-1}` (each `p x m`, real), one inverse real FFT of length
/// 2M per channel. The imaginary parts at DC and Nyquist do not enter (they would only add an
/// imaginary part to `h_i`).
pub fn markov_parameters(g: &[Mat<Complex64>]) -> Result<Vec<Mat<f64>>, SubspaceError> {
    let big_m = g.len() - 1;
    let (p, m) = (g[0].nrows(), g[0].ncols());
    let n2 = 2 * big_m;
    let mut planner = RealFftPlanner::<f64>::new();
    let c2r = planner.plan_fft_inverse(n2);
    let mut spec = c2r.make_input_vec();
    let mut out = c2r.make_output_vec();
    let mut h = vec![Mat::<f64>::zeros(p, m); n2];
    for j in 0..m {
        for r in 0..p {
            for (k, s) in spec.iter_mut().enumerate() {
                *s = g[k][(r, j)];
            }
            spec[0].im = 0.0;
            spec[big_m].im = 0.0;
            c2r.process(&mut spec, &mut out)
                .map_err(|e| SubspaceError::Numerical(format!("inverse FFT: {e}")))?;
            for (i, hi) in h.iter_mut().enumerate() {
                hi[(r, j)] = out[i] / n2 as f64;
            }
        }
    }
    Ok(h)
}

/// The signal subspace of `H_qr = [h_{i+j-1}]`, `i = 1..q`, `j = 1..r`.
pub fn signal_subspace(
    g: &[Mat<Complex64>],
    q: usize,
    r: usize,
) -> Result<Subspace, SubspaceError> {
    let h = markov_parameters(g)?;
    let (p, m) = (g[0].nrows(), g[0].ncols());
    // H^T: row (j m + l), column (i p + o) holds h_{i+j+1}[o, l] (0-based i, j).
    let ht = Mat::<f64>::from_fn(r * m, q * p, |row, col| {
        let (j, l) = (row / m, row % m);
        let (i, o) = (col / p, col % p);
        h[i + j + 1][(o, l)]
    });
    let rfac = if ht.nrows() >= ht.ncols() {
        ht.qr().thin_R().to_owned()
    } else {
        ht.transpose().to_owned()
    };
    let svd = rfac.svd().map_err(|_| {
        SubspaceError::Numerical("SVD of the block Hankel matrix did not converge".into())
    })?;
    let s = svd.S().column_vector();
    let basis = if ht.nrows() >= ht.ncols() {
        svd.V().to_owned()
    } else {
        svd.U().to_owned()
    };
    Ok(Subspace {
        basis,
        singular_values: (0..s.nrows()).map(|i| s[i]).collect(),
        floor: super::order::round_off_floor(ht.nrows(), ht.ncols()),
    })
}
