//! The Local Polynomial Method (LPM): a leakage-free FRF and its noise variance from one record,
//! without a window (Pintelon, Schoukens, Vandersteen & Barbé, "Estimation of nonparametric noise
//! and FRF models for multivariable systems — Part I: Theory", MSSP 24(3), 2010, 573–595, §3;
//! Pintelon & Schoukens, *System Identification*, 2nd ed. 2012, §7.2.2).
//!
//! **Model.** With the DFT of the whole record `X(k) = sum_t x(t) e^{-j 2 pi k t / N}` (no
//! window, no scaling: the FRF and its relative uncertainty do not depend on it), every line obeys
//! `Y(k) = G(k) U(k) + T(k) + V(k)` exactly, where `T(k)` is the transient (leakage) term of the
//! system and of the noise filter (a smooth function of `k`) and `V(k)` the output noise. Around
//! line `k`, over the `2n + 1` lines `k + r`, `G` and `T` are replaced by polynomials of degree R
//! in `r`: `G(k + r) = G(k) + sum_s g_s r^s`, `T(k + r) = T(k) + sum_s t_s r^s` (eq. 9). The
//! `(R + 1)(m + 1)` unknown coefficients per output come from linear least squares over the
//! window; `G(k)` is the constant term, so leakage never enters the estimate, to the order
//! `O((n / N)^(R + 1))` of the polynomial approximation.
//!
//! **Noise.** The residuals of the local fit estimate `V`: `sigma_V,i^2(k) = ||y_i - Phi theta_i||^2 /
//! q` with `q = 2n + 1 - (R + 1)(m + 1)` degrees of freedom (eq. 16), and the FRF's variance is
//! `var(G_ij(k)) = sigma_V,i^2(k) [(Phi^H Phi)^{-1}]_jj` (eq. 19; the complex variance `E|G^ -
//! E G^|^2`, circular noise). Neighbouring lines share most of their window, so their estimates are
//! correlated over about `2n + 1` lines.
//!
//! **Defaults.** Degree `R = 2` (the paper's choice); half-width `n` the smallest with `q >= m + 1`
//! degrees of freedom, `n = ceil(((R + 2)(m + 1) - 1) / 2)`: the local system is over-determined
//! and the noise variance has `m + 1` complex degrees of freedom (3 inputs: `n = 8`, 17 lines; 2
//! inputs: `n = 6`, 13 lines; 1 input: `n = 4`, 9 lines).
//!
//! **Windows at the edges.** The lines used are those of the band `[fmin, fmax]` (the DC line is
//! never used: offsets and drifts live there). A window never reaches outside the band — outside an
//! excited band `U = 0` and the local problem is singular — so near the band edges it is shifted
//! inward and `r` runs asymmetrically (the estimate is still the polynomial's value at `r = 0`).
//!
//! **Conditioning.** The regressors use `r / n` (in `[-2, 2]`) and every input divided by its rms
//! over the window; the normal equations (at most 12 x 12 for 3 inputs) are solved by Cholesky, a
//! pivot below `1e-10` of the diagonal's scale (no excitation in the window) is a named error.

use crate::band::Band;
use crate::frf::{Frf, FrfError};
use crate::record::{RecordError, TimeRecord};
use faer::Mat;
use num_complex::Complex64;
use realfft::RealFftPlanner;

/// The default polynomial degree R.
pub const DEFAULT_DEGREE: usize = 2;

/// The largest polynomial degree accepted.
pub const MAX_DEGREE: usize = 6;

/// Why an LPM estimate cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LpmError {
    #[error("LPM half-width must be at least 1, found 0")]
    ZeroHalfWidth,
    #[error("LPM degree {0} is above the largest supported, {MAX_DEGREE}")]
    DegreeTooHigh(usize),
    #[error("LPM with degree {degree} and half-width {half_width} for {inputs} input(s) has {dof} degrees of freedom: the window of {window} lines must hold more than the {unknowns} local unknowns (raise --lpm-half-width or lower --lpm-degree)")]
    Underdetermined {
        degree: usize,
        half_width: usize,
        inputs: usize,
        window: usize,
        unknowns: usize,
        dof: i64,
    },
    #[error("too few lines for the local polynomial: the band {band} holds {lines} DFT line(s) of the record (df = {df_hz} Hz), the LPM window needs {needed}")]
    TooFewLines {
        lines: usize,
        needed: usize,
        band: Band,
        df_hz: f64,
    },
    #[error("the local polynomial problem is singular at {freq_hz} Hz (no excitation in its window? restrict the band with --fmin/--fmax to the excited lines)")]
    Singular { freq_hz: f64 },
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Frf(#[from] FrfError),
}

/// LPM settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LpmConfig {
    /// Polynomial degree R of `G` and `T` over the window.
    pub degree: usize,
    /// Half-width n (window of `2n + 1` lines); `None`: the default of the module documentation.
    pub half_width: Option<usize>,
}

impl Default for LpmConfig {
    fn default() -> Self {
        Self {
            degree: DEFAULT_DEGREE,
            half_width: None,
        }
    }
}

impl LpmConfig {
    /// Unknowns per output of the local problem, `(R + 1)(m + 1)`.
    pub fn unknowns(&self, inputs: usize) -> usize {
        (self.degree + 1) * (inputs + 1)
    }

    /// The half-width used for `inputs` inputs: as given, or the smallest with `q >= m + 1`.
    pub fn half_width_for(&self, inputs: usize) -> usize {
        self.half_width
            .unwrap_or((self.degree + 2) * (inputs + 1) / 2)
    }

    /// Degrees of freedom of the noise estimate `q = 2n + 1 - (R + 1)(m + 1)`, checked `>= 1`.
    pub fn dof(&self, inputs: usize) -> Result<usize, LpmError> {
        if self.degree > MAX_DEGREE {
            return Err(LpmError::DegreeTooHigh(self.degree));
        }
        let n = self.half_width_for(inputs);
        if n == 0 {
            return Err(LpmError::ZeroHalfWidth);
        }
        let unknowns = self.unknowns(inputs);
        let dof = (2 * n + 1) as i64 - unknowns as i64;
        if dof < 1 {
            return Err(LpmError::Underdetermined {
                degree: self.degree,
                half_width: n,
                inputs,
                window: 2 * n + 1,
                unknowns,
                dof,
            });
        }
        Ok(dof as usize)
    }
}

/// An LPM FRF and what it was made with.
#[derive(Debug, Clone)]
pub struct LpmEstimate {
    /// The FRF (outputs = responses, inputs = excitations), with the standard deviation of every
    /// line ([`Frf::std`]) and no coherence.
    pub frf: Frf,
    /// Noise standard deviation of every response's DFT `sigma_V` relative to the rms of the
    /// response's DFT over the band, `[output][line]` (a noise-to-signal ratio per line).
    pub relative_noise: Vec<Vec<f64>>,
    /// Half-width n used.
    pub half_width: usize,
    /// Degree R used.
    pub degree: usize,
    /// Degrees of freedom q of the noise estimate.
    pub dof: usize,
    /// Line spacing `fs / N` in Hz.
    pub df_hz: f64,
}

/// The one-sided DFT `X(k)`, `k = 0 ..= N/2`, of every channel (module conventions).
fn spectra(channels: &[&[f64]]) -> Vec<Vec<Complex64>> {
    let n = channels[0].len();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = fft.make_input_vec();
    let mut scratch = fft.make_scratch_vec();
    channels
        .iter()
        .map(|x| {
            input.copy_from_slice(x);
            let mut out = fft.make_output_vec();
            fft.process_with_scratch(&mut input, &mut out, &mut scratch)
                .expect("buffers are planned for this FFT length");
            out
        })
        .collect()
}

/// Estimate the FRF from `excitations` to `responses` of `rec` by the LPM, on the DFT lines of
/// the whole record inside `band` (DC left out; [`Band::ALL`]: every line).
pub fn estimate_frf_lpm(
    rec: &TimeRecord,
    excitations: &[&str],
    responses: &[&str],
    config: &LpmConfig,
    band: Band,
) -> Result<LpmEstimate, LpmError> {
    let channels = rec.pair_channels(excitations, responses)?;
    let (m, p) = (excitations.len(), responses.len());
    let dof = config.dof(m)?;
    let half = config.half_width_for(m);
    let len = rec.len();
    let df_hz = rec.fs_hz() / len as f64;
    let last = len / 2;
    let bins = band.bins(df_hz, last);
    let (lo, lines) = (bins.start, bins.len());
    let hi = bins.end - 1;
    let window = 2 * half + 1;
    if lines < window {
        return Err(LpmError::TooFewLines {
            lines,
            needed: window,
            band,
            df_hz,
        });
    }
    let x = spectra(&channels);
    let (u, y) = x.split_at(m);
    let mut solver = LocalSolver::new(config.degree, half, m, p);
    let mut h = Vec::with_capacity(lines);
    let mut std = Vec::with_capacity(lines);
    let mut noise = vec![Vec::with_capacity(lines); p];
    for k in lo..=hi {
        let start = k.saturating_sub(half).clamp(lo, hi + 1 - window);
        let fit = solver.solve(u, y, start, k).ok_or(LpmError::Singular {
            freq_hz: k as f64 * df_hz,
        })?;
        h.push(Mat::from_fn(p, m, |i, j| fit.g[i * m + j]));
        std.push(Mat::from_fn(p, m, |i, j| {
            (fit.noise_var[i] * fit.inv_diag[j]).sqrt()
        }));
        for (o, v) in noise.iter_mut().zip(fit.noise_var) {
            o.push(v.sqrt());
        }
    }
    for (o, yo) in noise.iter_mut().zip(y) {
        let ms = yo[lo..=hi].iter().map(|v| v.norm_sqr()).sum::<f64>() / lines as f64;
        let rms = ms.sqrt();
        o.iter_mut().for_each(|v| *v /= rms);
    }
    let owned = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    let frf = Frf::new(
        (lo..=hi).map(|k| k as f64 * df_hz).collect(),
        owned(responses),
        owned(excitations),
        h,
        None,
    )?
    .with_std(std)?
    .with_units(rec.units_of(responses), rec.units_of(excitations))?;
    Ok(LpmEstimate {
        frf,
        relative_noise: noise,
        half_width: half,
        degree: config.degree,
        dof,
        df_hz,
    })
}

/// One local fit: `G(k)` row-major `p x m`, the noise variance per output, and the diagonal of
/// `(Phi^H Phi)^{-1}` for the inputs (in the inputs' own units).
struct LocalFit<'a> {
    g: &'a [Complex64],
    noise_var: &'a [f64],
    inv_diag: &'a [f64],
}

/// The buffers of the local least-squares problem, reused for every line.
struct LocalSolver {
    degree: usize,
    half: usize,
    m: usize,
    p: usize,
    /// Regressor `Phi`, row-major `L x u` (`L = 2n + 1`, `u = (R + 1)(m + 1)`).
    phi: Vec<Complex64>,
    /// Gram matrix `Phi^H Phi`, then its Cholesky factor (lower, row-major `u x u`).
    gram: Vec<Complex64>,
    /// `conj(L)^-1 Phi^H y_i`, `p x u`.
    theta: Vec<Complex64>,
    /// Scratch: the last m unknowns, or a column of an inverse.
    work: Vec<Complex64>,
    /// Input scales (1 / rms over the window).
    scale: Vec<f64>,
    /// Power moments of the window ([`LocalSolver::solve`]).
    moments: Vec<Complex64>,
    g: Vec<Complex64>,
    noise_var: Vec<f64>,
    inv_diag: Vec<f64>,
}

impl LocalSolver {
    fn new(degree: usize, half: usize, m: usize, p: usize) -> Self {
        let l = 2 * half + 1;
        let nu = (degree + 1) * (m + 1);
        Self {
            degree,
            half,
            m,
            p,
            phi: vec![Complex64::ZERO; l * nu],
            gram: vec![Complex64::ZERO; nu * nu],
            theta: vec![Complex64::ZERO; p * nu],
            work: vec![Complex64::ZERO; m],
            scale: vec![0.0; m],
            moments: vec![Complex64::ZERO; (2 * degree + 1) * (1 + m + m * (m + 1) / 2)],
            g: vec![Complex64::ZERO; p * m],
            noise_var: vec![0.0; p],
            inv_diag: vec![0.0; m],
        }
    }

    /// Fit the window of lines `start .. start + 2n + 1` and evaluate at line `k`; `None` when
    /// the normal equations are singular.
    ///
    /// Columns of `Phi`: the transient powers `x^0 .. x^R` (`x = r / n`), then the inputs times
    /// `x^s` for `s = R .. 1`, and last the inputs themselves (`s = 0`), whose coefficients are
    /// `G(k)`. With the Cholesky factor `M = Phi^H Phi = L L^H` and `z = L^-1 Phi^H y`, only the
    /// last `m` unknowns are back-substituted, the residual is `||y||^2 - ||z||^2` (the
    /// least-squares projection) and `[M^-1]_jj` of the last `m` unknowns needs only the inverse of
    /// the bottom-right `m x m` block of L.
    fn solve(
        &mut self,
        u: &[Vec<Complex64>],
        y: &[Vec<Complex64>],
        start: usize,
        k: usize,
    ) -> Option<LocalFit<'_>> {
        let (m, p, deg) = (self.m, self.p, self.degree);
        let l = 2 * self.half + 1;
        let nu = (deg + 1) * (m + 1);
        let inv_n = 1.0 / self.half as f64;
        for (j, s) in self.scale.iter_mut().enumerate() {
            let ms = u[j][start..start + l]
                .iter()
                .map(|v| v.norm_sqr())
                .sum::<f64>()
                / l as f64;
            *s = if ms > 0.0 { 1.0 / ms.sqrt() } else { 0.0 };
        }
        for t in 0..l {
            let x = ((start + t) as f64 - k as f64) * inv_n;
            let row = &mut self.phi[t * nu..(t + 1) * nu];
            let mut pw = 1.0;
            for s in 0..=deg {
                row[s] = Complex64::new(pw, 0.0);
                // Block of power s: columns deg + 1 + (deg - s) m ...
                let base = deg + 1 + (deg - s) * m;
                for j in 0..m {
                    row[base + j] = u[j][start + t] * (self.scale[j] * pw);
                }
                pw *= x;
            }
        }
        // Lower triangle of conj(M), M = Phi^H Phi: gram[a][b] = sum_t phi_ta conj(phi_tb), from
        // the power moments of the window (every entry is a moment of order s + s' <= 2R):
        // p_q = sum x^q, a_jq = sum x^q u_j, b_jiq = sum x^q u_j conj(u_i) (inputs scaled).
        let nq = 2 * deg + 1;
        self.moments.iter_mut().for_each(|v| *v = Complex64::ZERO);
        let npairs = m * (m + 1) / 2;
        for t in 0..l {
            let x = ((start + t) as f64 - k as f64) * inv_n;
            let mut xs = [0.0; 2 * MAX_DEGREE + 1];
            let mut pw = 1.0;
            for v in xs.iter_mut().take(nq) {
                *v = pw;
                pw *= x;
            }
            let xs = &xs[..nq];
            for (v, &p) in self.moments[..nq].iter_mut().zip(xs) {
                v.re += p;
            }
            let mut pair = 0;
            for j in 0..m {
                let uj = u[j][start + t] * self.scale[j];
                let aj = &mut self.moments[nq * (1 + j)..nq * (2 + j)];
                for (v, &p) in aj.iter_mut().zip(xs) {
                    *v += uj * p;
                }
                for (ui, si) in u.iter().zip(&self.scale).take(j + 1) {
                    let prod = uj * (ui[start + t] * si).conj();
                    let off = nq * (1 + m + pair);
                    for (v, &p) in self.moments[off..off + nq].iter_mut().zip(xs) {
                        *v += prod * p;
                    }
                    pair += 1;
                }
            }
        }
        debug_assert_eq!(self.moments.len(), nq * (1 + m + npairs));
        // Column c: transient power c (c <= deg), or input j at power s.
        let kind = |c: usize| -> (Option<usize>, usize) {
            if c <= deg {
                (None, c)
            } else {
                let r = c - deg - 1;
                (Some(r % m), deg - r / m)
            }
        };
        let pair_index = |j: usize, i: usize| j * (j + 1) / 2 + i;
        for a in 0..nu {
            let (ja, sa) = kind(a);
            for b in 0..=a {
                let (jb, sb) = kind(b);
                let q = sa + sb;
                self.gram[a * nu + b] = match (ja, jb) {
                    (None, None) => self.moments[q],
                    (Some(j), None) => self.moments[nq * (1 + j) + q],
                    (None, Some(j)) => self.moments[nq * (1 + j) + q].conj(),
                    (Some(j), Some(i)) if i <= j => {
                        self.moments[nq * (1 + m + pair_index(j, i)) + q]
                    }
                    (Some(j), Some(i)) => self.moments[nq * (1 + m + pair_index(i, j)) + q].conj(),
                };
            }
        }
        let scale = (0..nu)
            .map(|a| self.gram[a * nu + a].re)
            .fold(0.0, f64::max);
        // conj(M) = L L^H, so M = conj(L) L^T: the factor of M is conj(L).
        if !cholesky_in_place(&mut self.gram, nu, 1e-10 * scale) {
            return None;
        }
        let lf = &self.gram;
        let first = nu - m;
        for (i, yi) in y.iter().enumerate().take(p) {
            // z = conj(L)^-1 Phi^H y.
            let z = &mut self.theta[i * nu..(i + 1) * nu];
            let mut yy = 0.0;
            for v in z.iter_mut() {
                *v = Complex64::ZERO;
            }
            for t in 0..l {
                let yt = yi[start + t];
                yy += yt.norm_sqr();
                let row = &self.phi[t * nu..(t + 1) * nu];
                for (v, ph) in z.iter_mut().zip(row) {
                    *v += ph.conj() * yt;
                }
            }
            for a in 0..nu {
                let mut acc = z[a];
                for c in 0..a {
                    acc -= lf[a * nu + c].conj() * z[c];
                }
                z[a] = acc / lf[a * nu + a].re;
            }
            let zz: f64 = z.iter().map(|v| v.norm_sqr()).sum();
            self.noise_var[i] = (yy - zz).max(0.0) / (l - nu) as f64;
            // Back-substitute L^T theta = z for the last m unknowns only.
            for a in (first..nu).rev() {
                let mut acc = z[a];
                for c in a + 1..nu {
                    acc -= lf[c * nu + a] * self.work[c - first];
                }
                self.work[a - first] = acc / lf[a * nu + a].re;
            }
            for j in 0..m {
                self.g[i * m + j] = self.work[j] * self.scale[j];
            }
        }
        // [M^-1]_jj = sum_c |[B^-1]_cj|^2 with B the bottom-right m x m block of conj(L).
        for j in 0..m {
            // Column j of B^-1 by forward substitution of e_j.
            let col = &mut self.work[..m];
            col.iter_mut().for_each(|v| *v = Complex64::ZERO);
            let mut sum = 0.0;
            for a in j..m {
                let mut acc = if a == j {
                    Complex64::ONE
                } else {
                    Complex64::ZERO
                };
                for c in j..a {
                    acc -= lf[(first + a) * nu + first + c].conj() * col[c];
                }
                col[a] = acc / lf[(first + a) * nu + first + a].re;
                sum += col[a].norm_sqr();
            }
            self.inv_diag[j] = sum * self.scale[j] * self.scale[j];
        }
        Some(LocalFit {
            g: &self.g,
            noise_var: &self.noise_var,
            inv_diag: &self.inv_diag,
        })
    }
}

/// Cholesky `M = L L^H` in place for a Hermitian positive definite `M` given by its lower
/// triangle (row-major `n x n`); false when a pivot is below `tol` or not finite.
fn cholesky_in_place(a: &mut [Complex64], n: usize, tol: f64) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j].re;
        for c in 0..j {
            d -= a[j * n + c].norm_sqr();
        }
        if !(d > tol && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = Complex64::new(d, 0.0);
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for c in 0..j {
                s -= a[i * n + c] * a[j * n + c].conj();
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_filters::{resonance, Filter};
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    /// Two inputs, one output: `y = G1 u1 + G2 u2 + noise`, a one-shot record (not periodic).
    fn record(n: usize, noise: f64, seed: u64) -> (TimeRecord, [Filter; 2]) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut white =
            |n: usize| -> Vec<f64> { (0..n).map(|_| rng.sample(StandardNormal)).collect() };
        let (u1, u2) = (white(n), white(n));
        let g = [resonance(0.05, 0.98, 0.1), resonance(0.12, 0.97, 0.2)];
        let (y1, y2) = (g[0].run(&u1), g[1].run(&u2));
        let e = white(n);
        let y = (0..n).map(|t| y1[t] + y2[t] + noise * e[t]).collect();
        let names = ["u1", "u2", "y"].map(String::from).to_vec();
        (
            TimeRecord::new(1.0, 0.0, names, vec![u1, u2, y]).unwrap(),
            g,
        )
    }

    #[test]
    fn default_half_width_leaves_m_plus_one_degrees_of_freedom() {
        let c = LpmConfig::default();
        assert_eq!((c.half_width_for(3), c.dof(3).unwrap()), (8, 5));
        assert_eq!((c.half_width_for(2), c.dof(2).unwrap()), (6, 4));
        assert_eq!((c.half_width_for(1), c.dof(1).unwrap()), (4, 3));
        let tight = LpmConfig {
            degree: 2,
            half_width: Some(4),
        };
        assert!(matches!(
            tight.dof(2),
            Err(LpmError::Underdetermined { dof: 0, .. })
        ));
    }

    /// Noise-free, with a transient: the LPM recovers G to the polynomial's accuracy, the plain
    /// DFT ratio does not (leakage).
    #[test]
    fn removes_the_transient_on_noise_free_data() {
        let n = 16384;
        let (rec, g) = record(n, 0.0, 7);
        let est = estimate_frf_lpm(
            &rec,
            &["u1", "u2"],
            &["y"],
            &LpmConfig::default(),
            Band::ALL,
        )
        .unwrap();
        let frf = &est.frf;
        assert_eq!(frf.nfreqs(), n / 2);
        // Error relative to the line's largest |G_j|: near G1's resonance its polynomial misfit
        // leaks into the (20 times smaller) G2.
        let mut worst: f64 = 0.0;
        for (f, hk) in frf.freqs_hz().iter().zip(frf.h()) {
            let t: Vec<Complex64> = g.iter().map(|gj| gj.g(*f)).collect();
            let big = t.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (j, tj) in t.iter().enumerate() {
                worst = worst.max((hk[(0, j)] - tj).norm() / big);
            }
        }
        assert!(worst < 1e-3, "worst relative error {worst}");
        // The std of noise-free data is small against |G| (the polynomial's misfit only).
        let sd = frf.std().unwrap();
        let rel = frf
            .h()
            .iter()
            .zip(sd)
            .map(|(h, s)| s[(0, 0)] / h[(0, 0)].norm())
            .fold(0.0, f64::max);
        assert!(rel < 1e-2, "{rel}");
    }

    /// With white output noise the predicted variance matches the actual error: `sum |G^ - G|^2 /
    /// sum var` over the lines is near 1 (within 10 %; about 16000 correlated lines). (The mean of
    /// `|G^ - G|^2 / var` would be `q / (q - 1)`: the inverse of a variance estimated with q
    /// complex degrees of freedom is biased.)
    #[test]
    fn the_standard_deviation_matches_the_error() {
        let n = 16384;
        let (rec, g) = record(n, 0.05, 11);
        let est = estimate_frf_lpm(
            &rec,
            &["u1", "u2"],
            &["y"],
            &LpmConfig::default(),
            Band::new(0.01, 0.49).unwrap(),
        )
        .unwrap();
        let frf = &est.frf;
        let (mut err, mut var) = (0.0, 0.0);
        for ((f, hk), sk) in frf.freqs_hz().iter().zip(frf.h()).zip(frf.std().unwrap()) {
            for (j, gj) in g.iter().enumerate() {
                err += (hk[(0, j)] - gj.g(*f)).norm_sqr();
                var += sk[(0, j)].powi(2);
            }
        }
        let ratio = err / var;
        assert!(
            (ratio - 1.0).abs() < 0.1,
            "error / predicted variance {ratio}"
        );
        assert!(est.relative_noise[0]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0));
    }

    #[test]
    fn bad_inputs_are_named_errors() {
        let (rec, _) = record(256, 0.0, 1);
        let c = LpmConfig::default();
        let e = estimate_frf_lpm(
            &rec,
            &["u1", "u2"],
            &["y"],
            &c,
            Band::new(0.1, 0.1 + 5.0 / 256.0).unwrap(),
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                LpmError::TooFewLines {
                    lines: 5,
                    needed: 13,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("too few lines"));
        let e = estimate_frf_lpm(&rec, &["u1"], &["u1"], &c, Band::ALL).unwrap_err();
        assert_eq!(
            e,
            LpmError::Record(RecordError::DuplicatedChannel("u1".into()))
        );
        let zero = TimeRecord::new(
            1.0,
            0.0,
            vec!["u".into(), "y".into()],
            vec![vec![0.0; 256], vec![1.0; 256]],
        )
        .unwrap();
        let e = estimate_frf_lpm(&zero, &["u"], &["y"], &c, Band::ALL).unwrap_err();
        assert!(matches!(e, LpmError::Singular { .. }), "{e}");
    }
}
