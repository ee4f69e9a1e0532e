//! Discrete Laguerre networks (Wang 2009, section 3.2; the paper's eq. 13-16).
//!
//! The network of pole `a` (0 <= a < 1) and `N` terms is the state-space recursion
//! `L(k+1) = A_l L(k)` with `L(0) = sqrt(1 - a^2) [1, -a, a^2, ..., (-a)^{N-1}]^T` and
//! `A_l` lower triangular: `a` on the diagonal, `(-a)^{i-j-1} (1 - a^2)` below it (Wang's `lagd`).
//! Its z-transforms are `sqrt(1-a^2) z/(z-a) ((1-az)/(z-a))^{i-1}`; the paper's eq. (13) prints
//! the strictly proper `sqrt(1-a^2)/(z-a) ...`, whose `l_i(0) = 0` would make the first move zero
//! (REFERENCE §9 item 6), so Wang's network is used. The functions are orthonormal over
//! `k = 0..inf` (eq. 15).

/// Why a Laguerre network cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LaguerreError {
    /// The pole must lie in [0, 1).
    #[error("Laguerre pole a = {0} must satisfy 0 <= a < 1")]
    BadPole(f64),
    /// At least one term is needed.
    #[error("a Laguerre network needs at least one term")]
    NoTerms,
}

/// One input's Laguerre network.
#[derive(Clone, Debug, PartialEq)]
pub struct Laguerre {
    pole: f64,
    /// Row-major `N x N`.
    al: Vec<f64>,
    l0: Vec<f64>,
}

impl Laguerre {
    /// Network of pole `a` with `terms` functions.
    pub fn new(a: f64, terms: usize) -> Result<Self, LaguerreError> {
        if !(a.is_finite() && (0.0..1.0).contains(&a)) {
            return Err(LaguerreError::BadPole(a));
        }
        if terms == 0 {
            return Err(LaguerreError::NoTerms);
        }
        let beta = 1.0 - a * a;
        let l0 = (0..terms)
            .map(|i| beta.sqrt() * (-a).powi(i as i32))
            .collect();
        let mut al = vec![0.0; terms * terms];
        for i in 0..terms {
            al[i * terms + i] = a;
            for j in 0..i {
                al[i * terms + j] = (-a).powi((i - j - 1) as i32) * beta;
            }
        }
        Ok(Laguerre { pole: a, al, l0 })
    }

    /// The pole a.
    pub fn pole(&self) -> f64 {
        self.pole
    }
    /// Number of terms N.
    pub fn terms(&self) -> usize {
        self.l0.len()
    }
    /// `L(0)`.
    pub fn l0(&self) -> &[f64] {
        &self.l0
    }
    /// Entry `(i, j)` of `A_l`.
    pub fn al(&self, i: usize, j: usize) -> f64 {
        self.al[i * self.terms() + j]
    }

    /// `L(0), L(1), ..., L(len-1)`: row k holds the N function values at sample k.
    pub fn sequence(&self, len: usize) -> Vec<Vec<f64>> {
        let n = self.terms();
        let mut out: Vec<Vec<f64>> = Vec::with_capacity(len);
        let mut cur = self.l0.clone();
        for _ in 0..len {
            let next = (0..n)
                .map(|i| (0..n).map(|j| self.al(i, j) * cur[j]).sum())
                .collect();
            out.push(std::mem::replace(&mut cur, next));
        }
        out
    }
}
