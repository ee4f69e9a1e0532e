//! MAL96 Algorithm 2: the signal subspace from FRF data at arbitrary points `z_k` on the unit
//! circle.
//!
//! With `W_q(z) = [1, z, ..., z^{q-1}]^T`, every line satisfies (MAL96 eq. (26))
//! `W_q(z) ⊗ G(z) = O_q (zI - A)^-1 B + Γ_q (W_q(z) ⊗ I_m)`, where `O_q = [C; CA; ...; CA^{q-1}]`
//! and `Γ_q` is lower block-Toeplitz (D on the diagonal, `C A^{i-j-1} B` below). Stacking the
//! lines column-wise, `𝒢 = [W_q(z_k) ⊗ G_k]_k` (`qp x Nm`) and `𝒲 = [W_q(z_k) ⊗ I_m]_k`
//! (`qm x Nm`), in real form `[Re, Im]` (`2Nm` columns), each line's columns multiplied by its
//! weight. The LQ factorisation `[𝒲; 𝒢] = [[L11, 0], [L21, L22]] Q^T` removes the input part; the
//! left singular vectors of `L22` belonging to the n largest singular values span the range of
//! `O_q` (MAL96 eqs. (30)–(33)). The LQ is computed as the QR factorisation of the transpose,
//! `L = R^T`, so only `R` is formed (Householder, faer), never `Q`.

use super::{FrfData, SubspaceError};
use faer::Mat;
use num_complex::Complex64;

/// An orthonormal basis of the candidate observability range (columns ordered by decreasing
/// singular value) and the singular values.
pub struct Subspace {
    /// `q p x q p`, orthonormal columns; the first n span the estimate of `range(O_q)`.
    pub basis: Mat<f64>,
    pub singular_values: Vec<f64>,
    /// Relative round-off level of the singular values ([`super::order::round_off_floor`]).
    pub floor: f64,
}

/// The real-form transpose `[𝒲; 𝒢]^T` (`2 N m` rows), line k's rows scaled by its weight.
/// Block row i of both parts holds `z^i`. Without `keep_d` the last block row of `𝒲` is
/// dropped (D = 0 known, so `Γ_q`'s last block column vanishes).
pub fn stacked_transpose(z: &[Complex64], data: &FrfData, q: usize, keep_d: bool) -> Mat<f64> {
    let (m, p) = (data.ninputs(), data.noutputs());
    let qw = if keep_d { q } else { q - 1 };
    let ncols = qw * m + q * p;
    let mut t = Mat::<f64>::zeros(2 * z.len() * m, ncols);
    let mut zp = vec![Complex64::new(0.0, 0.0); q];
    for (k, (&zk, gk)) in z.iter().zip(data.g).enumerate() {
        let w = data.weight(k);
        let mut acc = Complex64::new(w, 0.0);
        for zi in zp.iter_mut() {
            *zi = acc;
            acc *= zk;
        }
        for j in 0..m {
            let row = 2 * (k * m + j);
            for (i, zi) in zp.iter().enumerate().take(qw) {
                t[(row, i * m + j)] = zi.re;
                t[(row + 1, i * m + j)] = zi.im;
            }
            for (i, zi) in zp.iter().enumerate() {
                for r in 0..p {
                    let v = zi * gk[(r, j)];
                    let col = qw * m + i * p + r;
                    t[(row, col)] = v.re;
                    t[(row + 1, col)] = v.im;
                }
            }
        }
    }
    t
}

/// The signal subspace from the `L22` block: `L22 = R22^T`, so its left singular vectors are the
/// right singular vectors of `R22`.
pub fn signal_subspace(
    z: &[Complex64],
    data: &FrfData,
    q: usize,
    keep_d: bool,
) -> Result<Subspace, SubspaceError> {
    let t = stacked_transpose(z, data, q, keep_d);
    let p = data.noutputs();
    let k0 = t.ncols() - q * p;
    let floor = super::order::round_off_floor(t.nrows(), t.ncols());
    let qr = t.qr();
    let r = qr.thin_R();
    let r22 = r.get(k0.., k0..).to_owned();
    let svd = r22
        .svd()
        .map_err(|_| SubspaceError::Numerical("SVD of L22 did not converge".into()))?;
    let s = svd.S().column_vector();
    Ok(Subspace {
        basis: svd.V().to_owned(),
        singular_values: (0..s.nrows()).map(|i| s[i]).collect(),
        floor,
    })
}
