//! The bending modes of the beam with patches and shaker attachment, by Rayleigh–Ritz (assumed
//! modes; Meirovitch, *Fundamentals of Vibrations*, §8.14).
//!
//! Basis: the first `N` analytic cantilever modes `phi_i` ([`super::beam`]). In that basis the bare
//! beam has `K = diag(omega_i^2)` and `M = I`; the patches add `dEI int phi_i'' phi_j''` and
//! `dm' int phi_i phi_j` over their spans ([`Patch::add_to_ritz`]); the attachment adds
//! `k_band phi_i(x_s) phi_j(x_s)` to K and `m_sensor phi_i(x_s) phi_j(x_s)` to M. The generalised
//! eigenproblem `K v = lambda M v` is solved through the Cholesky factor `M = L L^T` as the
//! symmetric problem `(L^-1 K L^-T) u = lambda u`, `v = L^-T u`; the new modes
//! `psi_k(x) = sum_i v_ik phi_i(x)` are mass-normalised (`V^T M V = I`, `V^T K V = diag(omega_k^2)`).
//! The Ritz frequencies converge from above as the basis grows.

use super::beam::{Cantilever, CantileverMode, Derivative};
use super::patches::Patch;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// The point attachment of the shaker: a spring to ground and a point mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attachment {
    /// Position (m from the clamp).
    pub position: f64,
    /// Spring to ground (N/m).
    pub stiffness: f64,
    /// Point mass (kg).
    pub mass: f64,
}

/// Why the eigenproblem could not be solved (never for a validated configuration).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RitzError {
    #[error("the Ritz mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    #[error("the Ritz eigenproblem did not converge")]
    Eigen,
    #[error("the Ritz stiffness matrix has a non-positive eigenvalue {0}")]
    NotPositive(f64),
}

/// Mass-normalised modes `psi_k = sum_i v_ik phi_i`, sorted by frequency.
#[derive(Clone, Debug)]
pub struct RitzModes {
    basis: Vec<CantileverMode>,
    /// `basis x count` coefficients.
    coeff: Mat<f64>,
    /// Natural frequencies (rad/s).
    omega: Vec<f64>,
}

impl RitzModes {
    /// The lowest `count` modes of the beam with the given patches (their stiffness and mass)
    /// and attachment, in a basis of `basis` cantilever modes (`basis >= count >= 1`).
    pub fn compute(
        beam: &Cantilever,
        patches: &[Patch],
        attachment: Option<Attachment>,
        basis: usize,
        count: usize,
    ) -> Result<Self, RitzError> {
        let modes = beam.modes(basis);
        let n = basis;
        let mut k = vec![0.0; n * n];
        let mut m = vec![0.0; n * n];
        for (i, mode) in modes.iter().enumerate() {
            k[i * n + i] = mode.omega * mode.omega;
            m[i * n + i] = 1.0;
        }
        for p in patches {
            p.add_to_ritz(&modes, &mut k, &mut m);
        }
        if let Some(a) = attachment {
            let phi: Vec<f64> = modes
                .iter()
                .map(|md| md.eval(a.position, Derivative::Value))
                .collect();
            for i in 0..n {
                for j in 0..n {
                    k[i * n + j] += a.stiffness * phi[i] * phi[j];
                    m[i * n + j] += a.mass * phi[i] * phi[j];
                }
            }
        }
        let k = Mat::from_fn(n, n, |i, j| k[i * n + j]);
        let m = Mat::from_fn(n, n, |i, j| m[i * n + j]);
        let l = m
            .llt(Side::Lower)
            .map_err(|_| RitzError::MassNotPositiveDefinite)?
            .L()
            .to_owned();
        let lu = l.partial_piv_lu();
        let x = lu.solve(&k); // L^-1 K
        let s = lu.solve(x.transpose()); // L^-1 K L^-T (K symmetric)
        let s = Mat::from_fn(n, n, |i, j| 0.5 * (s[(i, j)] + s[(j, i)]));
        let evd = s
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| RitzError::Eigen)?;
        let u = evd.U();
        let lam = evd.S();
        let v = l.transpose().partial_piv_lu().solve(u); // L^-T U
        let mut omega = Vec::with_capacity(count);
        for kk in 0..count {
            let l = lam[kk];
            if l.is_nan() || l <= 0.0 {
                return Err(RitzError::NotPositive(l));
            }
            omega.push(l.sqrt());
        }
        // fix the sign of each mode: positive displacement at the free end
        let tip: Vec<f64> = modes
            .iter()
            .map(|md| md.eval(beam.length, Derivative::Value))
            .collect();
        let coeff = Mat::from_fn(n, count, |i, kk| {
            let t: f64 = (0..n).map(|r| v[(r, kk)] * tip[r]).sum();
            if t < 0.0 {
                -v[(i, kk)]
            } else {
                v[(i, kk)]
            }
        });
        Ok(Self {
            basis: modes,
            coeff,
            omega,
        })
    }

    /// Number of modes kept.
    pub fn count(&self) -> usize {
        self.omega.len()
    }

    /// Natural frequencies (rad/s), increasing.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// `psi_k(x)`, `psi_k'(x)` or `psi_k''(x)` of mode `k` (0-based).
    pub fn shape(&self, k: usize, x: f64, derivative: Derivative) -> f64 {
        self.basis
            .iter()
            .enumerate()
            .map(|(i, md)| self.coeff[(i, k)] * md.eval(x, derivative))
            .sum()
    }

    /// `psi_k(x)` (or a derivative) of every kept mode.
    pub fn shapes(&self, x: f64, derivative: Derivative) -> Vec<f64> {
        let phi: Vec<f64> = self.basis.iter().map(|md| md.eval(x, derivative)).collect();
        (0..self.count())
            .map(|k| (0..phi.len()).map(|i| self.coeff[(i, k)] * phi[i]).sum())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam() -> Cantilever {
        Cantilever::rectangular(0.44, 0.04, 0.003, 70e9, 2700.0)
    }

    #[test]
    fn without_additions_the_ritz_modes_are_the_cantilever_modes() {
        let b = beam();
        let r = RitzModes::compute(&b, &[], None, 12, 8).unwrap();
        for (k, w) in r.omega().iter().enumerate() {
            let want = b.mode(k + 1);
            assert!((w / want.omega - 1.0).abs() < 1e-13, "mode {}", k + 1);
            for x in [0.1, 0.3, 0.44] {
                let (got, exp) = (
                    r.shape(k, x, Derivative::Value),
                    want.eval(x, Derivative::Value),
                );
                assert!((got.abs() - exp.abs()).abs() < 1e-9 * exp.abs().max(1.0));
            }
        }
    }

    /// A tip mass on a cantilever: the exact first frequency solves
    /// `1 + cos bL cosh bL + (mu bL)(cos bL sinh bL - sin bL cosh bL) = 0`, `mu = m_tip / (m' L)`
    /// (Blevins, *Formulas for Natural Frequency and Mode Shape*, table 8-8).
    #[test]
    fn tip_mass_matches_the_exact_frequency_equation() {
        let b = beam();
        let mass = 0.2 * b.mass_per_length * b.length;
        let a = Attachment {
            position: b.length,
            stiffness: 0.0,
            mass,
        };
        let r = RitzModes::compute(&b, &[], Some(a), 40, 3).unwrap();
        let mu = 0.2;
        let f =
            |x: f64| 1.0 + x.cos() * x.cosh() + mu * x * (x.cos() * x.sinh() - x.sin() * x.cosh());
        // bisection for the first root
        let (mut lo, mut hi) = (1.0, 1.875);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(lo) * f(mid) <= 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        let bl = 0.5 * (lo + hi);
        let exact = bl * bl * (b.ei / (b.mass_per_length * b.length.powi(4))).sqrt();
        let err = r.omega()[0] / exact - 1.0;
        assert!((0.0..1e-4).contains(&err), "Ritz error {err}");
    }
}
