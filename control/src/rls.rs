//! Recursive least-squares disturbance estimation and its feed-forward (paper section 2.6).
//!
//! Regression (eq. 20): `z(k) = x_hat(k+1) - A x_hat(k) - B u(k) = H d(k) + v(k)`, with
//! `z` in R^n, the disturbance `d` in R^r and the regression noise covariance `Rv`.
//!
//! Estimator: exponentially weighted least squares in information form (D. Simon, *Optimal State
//! Estimation*, Wiley 2006, section 3.3, with a forgetting factor `lambda` in (0, 1]):
//!
//! ```text
//! Y(k) = lambda Y(k-1) + H' Rv^-1 H,                 Y(-1) = P0^-1 I,
//! d_hat(k) = d_hat(k-1) + Y(k)^-1 H' Rv^-1 (z(k) - H d_hat(k-1)),   d_hat(-1) = 0,
//! ```
//!
//! i.e. `d_hat(k)` minimises `sum_j lambda^(k-j) |z(j) - H d|^2_{Rv^-1} + lambda^(k+1) |d|^2 / P0`.
//! The information form needs only an r x r solve per sample (r = 1 on the paper's rig), where
//! the covariance form would invert an n x n matrix. REFERENCE.md section 9 item 18 fixes the
//! details the paper leaves open: `lambda = 0.7`, `Rv = I`, `P0 = 1e6`.
//!
//! Feed-forward: the estimate enters the control channel through `u_ff = -G d_hat` with
//! `G = (B'B)^-1 B'H`, the least-squares fit `B G ~ H`: `B u_ff` cancels the part of `H d` that
//! lies in range(B) (the sign the paper leaves implicit; REFERENCE.md section 9 item 18). That fit
//! depends on the state coordinates; [`FeedForward::weighted`] makes it in a metric `W` instead
//! (the observability Gramian: the output energy of what is left, coordinate-free).

use crate::check::{self, MatrixError};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Why an estimator or feed-forward cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RlsError {
    /// A matrix argument is malformed.
    #[error("rls: {0}")]
    Matrix(#[from] MatrixError),
    /// The forgetting factor is outside (0, 1].
    #[error("rls: forgetting factor must be in (0, 1], found {0}")]
    Forgetting(f64),
    /// The initial covariance is not a finite positive number.
    #[error("rls: initial covariance must be finite and > 0, found {0}")]
    InitialCovariance(f64),
    /// `Rv` is not symmetric positive definite.
    #[error("rls: `rv` is not symmetric positive definite")]
    NoiseCovariance,
    /// A matrix that must have full column rank does not (`H' Rv^-1 H` or `B'B` singular):
    /// the disturbance is not identifiable, or the feed-forward is not defined.
    #[error("rls: `{0}` does not have full column rank")]
    RankDeficient(&'static str),
}

/// Tuning of [`Rls`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RlsSettings {
    /// Forgetting factor `lambda` in (0, 1] (1: ordinary growing-memory least squares).
    pub forgetting: f64,
    /// Initial covariance `P0` (the prior is `d ~ N(0, P0 I)`).
    pub initial_covariance: f64,
}

impl Default for RlsSettings {
    /// The reference's reading of section 2.6: `lambda = 0.7`, `P0 = 1e6`.
    fn default() -> Self {
        Self {
            forgetting: 0.7,
            initial_covariance: 1e6,
        }
    }
}

/// Information-form RLS for `z = H d + v` (allocation-free [`Rls::update`]).
#[derive(Clone, Debug)]
pub struct Rls {
    settings: RlsSettings,
    nz: usize,
    r: usize,
    /// `H`, row-major nz x r.
    h: Vec<f64>,
    /// `H' Rv^-1`, row-major r x nz.
    ht_rinv: Vec<f64>,
    /// `H' Rv^-1 H`, row-major r x r.
    ht_rinv_h: Vec<f64>,
    /// Information matrix `Y(k)`, row-major r x r.
    info: Vec<f64>,
    /// Cholesky workspace (r x r) and right-hand side (r).
    factor: Vec<f64>,
    rhs: Vec<f64>,
    estimate: Vec<f64>,
}

impl Rls {
    /// An estimator for `z = H d + v`, `H` nz x r with full column rank, `Rv` nz x nz
    /// symmetric positive definite.
    pub fn new(h: &Mat<f64>, rv: &Mat<f64>, settings: RlsSettings) -> Result<Self, RlsError> {
        let nz = h.nrows();
        let r = h.ncols();
        check::shape("rv", rv, nz, nz)?;
        check::finite("h", h)?;
        check::finite("rv", rv)?;
        if !(settings.forgetting > 0.0 && settings.forgetting <= 1.0) {
            return Err(RlsError::Forgetting(settings.forgetting));
        }
        let p0 = settings.initial_covariance;
        if !(p0.is_finite() && p0 > 0.0) {
            return Err(RlsError::InitialCovariance(p0));
        }
        if check::relative_asymmetry(rv) > 1e-12 {
            return Err(RlsError::NoiseCovariance);
        }
        let rv_llt = rv.llt(Side::Lower).map_err(|_| RlsError::NoiseCovariance)?;
        let rinv_h = rv_llt.solve(h);
        let ht_rinv_h = check::symmetrised(&(h.transpose() * &rinv_h));
        if ht_rinv_h.llt(Side::Lower).is_err() {
            return Err(RlsError::RankDeficient("h"));
        }
        let ht_rinv = rinv_h.transpose().to_owned();
        let mut rls = Self {
            settings,
            nz,
            r,
            h: row_major(h),
            ht_rinv: row_major(&ht_rinv),
            ht_rinv_h: row_major(&ht_rinv_h),
            info: vec![0.0; r * r],
            factor: vec![0.0; r * r],
            rhs: vec![0.0; r],
            estimate: vec![0.0; r],
        };
        rls.reset();
        Ok(rls)
    }

    /// Length of the regression vector `z`.
    pub fn nregressors(&self) -> usize {
        self.nz
    }

    /// Number of estimated disturbances `r`.
    pub fn ndisturbances(&self) -> usize {
        self.r
    }

    /// Back to `d_hat = 0`, `Y = P0^-1 I`.
    pub fn reset(&mut self) {
        let r = self.r;
        self.estimate.fill(0.0);
        self.info.fill(0.0);
        for i in 0..r {
            self.info[i * r + i] = 1.0 / self.settings.initial_covariance;
        }
    }

    /// The current estimate `d_hat(k)`.
    pub fn estimate(&self) -> &[f64] {
        &self.estimate
    }

    /// Take `z(k)` (nz entries), return `d_hat(k)`. Allocates nothing.
    pub fn update(&mut self, z: &[f64]) -> &[f64] {
        debug_assert_eq!(z.len(), self.nz);
        let (r, nz) = (self.r, self.nz);
        let lambda = self.settings.forgetting;
        for (y, g) in self.info.iter_mut().zip(&self.ht_rinv_h) {
            *y = lambda * *y + g;
        }
        // rhs = H' Rv^-1 (z - H d_hat).
        self.rhs.fill(0.0);
        for (i, (hrow, zi)) in self.h.chunks_exact(r).zip(z).enumerate() {
            let resid = zi
                - hrow
                    .iter()
                    .zip(&self.estimate)
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            for (j, rj) in self.rhs.iter_mut().enumerate() {
                *rj += self.ht_rinv[j * nz + i] * resid;
            }
        }
        self.factor.copy_from_slice(&self.info);
        cholesky_solve(&mut self.factor, r, &mut self.rhs);
        for (d, step) in self.estimate.iter_mut().zip(&self.rhs) {
            *d += step;
        }
        &self.estimate
    }
}

/// The regression of eq. (20) feeding an [`Rls`]: `z = x_hat(k+1) - A x_hat(k) - B u(k)`.
#[derive(Clone, Debug)]
pub struct DisturbanceEstimator {
    rls: Rls,
    n: usize,
    /// `A`, row-major n x n; `B`, row-major n x m.
    a: Vec<f64>,
    b: Vec<f64>,
    m: usize,
    z: Vec<f64>,
}

impl DisturbanceEstimator {
    /// For the plant `x(k+1) = A x + B u + H d` (A n x n, B n x m, H n x r), `Rv` n x n.
    pub fn new(
        a: &Mat<f64>,
        b: &Mat<f64>,
        h: &Mat<f64>,
        rv: &Mat<f64>,
        settings: RlsSettings,
    ) -> Result<Self, RlsError> {
        let n = a.nrows();
        check::shape("a", a, n, n)?;
        check::shape("b", b, n, b.ncols())?;
        check::shape("h", h, n, h.ncols())?;
        check::finite("a", a)?;
        check::finite("b", b)?;
        Ok(Self {
            rls: Rls::new(h, rv, settings)?,
            n,
            a: row_major(a),
            b: row_major(b),
            m: b.ncols(),
            z: vec![0.0; n],
        })
    }

    /// The estimator behind the regression.
    pub fn rls(&self) -> &Rls {
        &self.rls
    }

    /// Back to `d_hat = 0`.
    pub fn reset(&mut self) {
        self.rls.reset();
    }

    /// Take `x_hat(k+1)`, `x_hat(k)` (n each) and the applied `u(k)` (m), return `d_hat(k)`.
    /// Allocates nothing.
    pub fn update(&mut self, x_next: &[f64], x: &[f64], u: &[f64]) -> &[f64] {
        debug_assert!(x_next.len() == self.n && x.len() == self.n && u.len() == self.m);
        let (n, m) = (self.n, self.m);
        for (i, zi) in self.z.iter_mut().enumerate() {
            let ax: f64 = self.a[i * n..(i + 1) * n]
                .iter()
                .zip(x)
                .map(|(p, q)| p * q)
                .sum();
            let bu: f64 = self.b[i * m..(i + 1) * m]
                .iter()
                .zip(u)
                .map(|(p, q)| p * q)
                .sum();
            *zi = x_next[i] - ax - bu;
        }
        self.rls.update(&self.z)
    }
}

/// The disturbance feed-forward `u_ff = -G d_hat`, `G = (B'B)^-1 B'H` (paper section 2.6).
#[derive(Clone, Debug)]
pub struct FeedForward {
    gain: Mat<f64>,
    /// `G`, row-major m x r.
    g: Vec<f64>,
}

impl FeedForward {
    /// The paper's `G = (B'B)^-1 B'H` for B n x m (full column rank) and H n x r: the fit `B G ~ H`
    /// in the Euclidean metric of the state coordinates.
    pub fn new(b: &Mat<f64>, h: &Mat<f64>) -> Result<Self, RlsError> {
        Self::weighted(b, h, &Mat::identity(b.nrows(), b.nrows()))
    }

    /// `G = (B'WB)^-1 B'WH`: the fit `B G ~ H` in the metric `W` (symmetric, positive
    /// semidefinite, `B'WB` nonsingular). With the observability Gramian
    /// ([`crate::gramian::observability_gramian`]) it minimises the output energy of the
    /// residual `(H - B G) d`, whatever the state coordinates.
    pub fn weighted(b: &Mat<f64>, h: &Mat<f64>, w: &Mat<f64>) -> Result<Self, RlsError> {
        let n = b.nrows();
        check::shape("h", h, n, h.ncols())?;
        check::shape("w", w, n, n)?;
        check::finite("b", b)?;
        check::finite("h", h)?;
        check::finite("w", w)?;
        let wb = w * b;
        let btwb = check::symmetrised(&(b.transpose() * &wb));
        let llt = btwb
            .llt(Side::Lower)
            .map_err(|_| RlsError::RankDeficient("b"))?;
        let gain = llt.solve(wb.transpose() * h);
        Ok(Self::from_gain(gain))
    }

    /// A feed-forward with a given gain `G` (m x r).
    pub fn from_gain(gain: Mat<f64>) -> Self {
        let g = row_major(&gain);
        Self { gain, g }
    }

    /// `G` (m x r).
    pub fn gain(&self) -> &Mat<f64> {
        &self.gain
    }

    /// `u_ff = -G d_hat` into `u_ff` (m entries). Allocates nothing.
    pub fn apply(&self, d_hat: &[f64], u_ff: &mut [f64]) {
        let r = self.gain.ncols();
        debug_assert!(d_hat.len() == r && u_ff.len() == self.gain.nrows());
        for (i, ui) in u_ff.iter_mut().enumerate() {
            *ui = -self.g[i * r..(i + 1) * r]
                .iter()
                .zip(d_hat)
                .map(|(p, q)| p * q)
                .sum::<f64>();
        }
    }
}

fn row_major(a: &Mat<f64>) -> Vec<f64> {
    (0..a.nrows())
        .flat_map(|i| (0..a.ncols()).map(move |j| a[(i, j)]))
        .collect()
}

/// Solve `S x = rhs` in place for a small symmetric positive definite `S` (row-major r x r,
/// overwritten by its Cholesky factor). `S` is a sum of a positive definite prior and positive
/// semidefinite terms, so the pivots are positive.
fn cholesky_solve(s: &mut [f64], r: usize, rhs: &mut [f64]) {
    for j in 0..r {
        let mut d = s[j * r + j];
        for k in 0..j {
            d -= s[j * r + k] * s[j * r + k];
        }
        let d = d.sqrt();
        s[j * r + j] = d;
        for i in j + 1..r {
            let mut v = s[i * r + j];
            for k in 0..j {
                v -= s[i * r + k] * s[j * r + k];
            }
            s[i * r + j] = v / d;
        }
    }
    for i in 0..r {
        let mut v = rhs[i];
        for k in 0..i {
            v -= s[i * r + k] * rhs[k];
        }
        rhs[i] = v / s[i * r + i];
    }
    for i in (0..r).rev() {
        let mut v = rhs[i];
        for k in i + 1..r {
            v -= s[k * r + i] * rhs[k];
        }
        rhs[i] = v / s[i * r + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gramian::observability_gramian;

    /// The paper's gain changes with the state coordinates (`x = T z`: `B -> T^-1 B`,
    /// `H -> T^-1 H`), the Gramian-weighted one does not (`W -> T' W T`).
    #[test]
    fn the_output_metric_gain_is_coordinate_free() {
        let a = Mat::from_fn(4, 4, |i, j| {
            [
                [0.99, 0.1, 0.0, 0.0],
                [-0.1, 0.99, 0.0, 0.0],
                [0.0, 0.0, 0.9, 0.3],
                [0.0, 0.0, -0.3, 0.9],
            ][i][j]
        });
        let b = Mat::from_fn(4, 2, |i, j| {
            [[1.0, 0.0], [0.0, 0.5], [0.2, 1.0], [0.0, 0.3]][i][j]
        });
        let h = Mat::from_fn(4, 1, |i, _| [0.3, 1.0, 0.5, -0.2][i]);
        let c = Mat::from_fn(1, 4, |_, j| [1.0, 0.0, 0.5, 0.1][j]);
        let t = Mat::from_fn(4, 4, |i, j| {
            if i == j {
                [1.0, 1.0, 10.0, 0.1][i]
            } else {
                0.0
            }
        });
        let t_inv = Mat::from_fn(4, 4, |i, j| if i == j { 1.0 / t[(i, i)] } else { 0.0 });
        let (bz, hz) = (&t_inv * &b, &t_inv * &h);
        let (az, cz) = (&t_inv * &a * &t, &c * &t);
        let paper = |b: &Mat<f64>, h: &Mat<f64>| FeedForward::new(b, h).unwrap().gain().clone();
        let output = |a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, h: &Mat<f64>| {
            let w = observability_gramian(a, c).unwrap();
            FeedForward::weighted(b, h, &w).unwrap().gain().clone()
        };
        let (g, gz) = (output(&a, &b, &c, &h), output(&az, &bz, &cz, &hz));
        assert!((&g - &gz).norm_l2() < 1e-9 * g.norm_l2(), "{g:?} vs {gz:?}");
        let (p, pz) = (paper(&b, &h), paper(&bz, &hz));
        assert!((&p - &pz).norm_l2() > 0.1 * p.norm_l2(), "{p:?} vs {pz:?}");
        // W = I is the paper's fit.
        let i4 = Mat::<f64>::identity(4, 4);
        let pw = FeedForward::weighted(&b, &h, &i4).unwrap().gain().clone();
        assert!((&pw - &p).norm_l2() < 1e-14 * p.norm_l2());
    }

    #[test]
    fn two_dimensional_estimate_recovers_a_constant_disturbance() {
        // z = H d exactly, d = [1, -2]: the estimate converges to d (r = 2 exercises the
        // Cholesky solve).
        let h = Mat::from_fn(3, 2, |i, j| [[1.0, 0.5], [0.0, 2.0], [1.0, -1.0]][i][j]);
        let mut rls = Rls::new(&h, &Mat::identity(3, 3), RlsSettings::default()).unwrap();
        let z = [1.0 - 1.0, -4.0, 3.0];
        for _ in 0..60 {
            rls.update(&z);
        }
        assert!(
            (rls.estimate()[0] - 1.0).abs() < 1e-12,
            "{:?}",
            rls.estimate()
        );
        assert!((rls.estimate()[1] + 2.0).abs() < 1e-12);
    }

    #[test]
    fn bad_settings_are_named_errors() {
        let h = Mat::from_fn(2, 1, |i, _| i as f64 + 1.0);
        let rv = Mat::identity(2, 2);
        let s = |forgetting, initial_covariance| RlsSettings {
            forgetting,
            initial_covariance,
        };
        assert_eq!(
            Rls::new(&h, &rv, s(0.0, 1.0)).unwrap_err(),
            RlsError::Forgetting(0.0)
        );
        assert_eq!(
            Rls::new(&h, &rv, s(0.5, -1.0)).unwrap_err(),
            RlsError::InitialCovariance(-1.0)
        );
        assert_eq!(
            Rls::new(&Mat::zeros(2, 1), &rv, s(0.5, 1.0)).unwrap_err(),
            RlsError::RankDeficient("h")
        );
        assert_eq!(
            FeedForward::new(&Mat::zeros(2, 1), &h).unwrap_err(),
            RlsError::RankDeficient("b")
        );
    }
}
