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
//! `L = R^T`, so only `R` is formed (Householder, [`super::householder`]), never `Q`; the zeros of the input part
//! are skipped ([`signal_subspace`]).

use super::householder::qr_in_place;
use super::workspace::{view, Workspace};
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

/// The real-form blocks of line k in rows `2k` (real part) and `2k + 1` (imaginary part):
/// `v[., i] = w_k z_k^i` for `i < q_w` (`2N x q_w`) and `tg[., j q p + i p + r] = w_k z_k^i
/// G_k[r, j]` for `i < q` (`2N x m q p`), the powers by repeated multiplication. Written column
/// by column (both are column-major).
fn fill_data(
    z: &[Complex64],
    data: &FrfData,
    q: usize,
    mut v: faer::MatMut<'_, f64>,
    mut tg: faer::MatMut<'_, f64>,
) {
    let (m, p) = (data.ninputs(), data.noutputs());
    let (qw, qp) = (v.ncols(), q * p);
    let write = |col: faer::ColMut<'_, f64>, values: &mut dyn Iterator<Item = Complex64>| {
        let col = col.try_as_col_major_mut().expect("contiguous column");
        for (pair, x) in col.as_slice_mut().chunks_exact_mut(2).zip(values) {
            pair[0] = x.re;
            pair[1] = x.im;
        }
    };
    // `w_k z_k^i` for the current block row i.
    let mut zi: Vec<Complex64> = (0..z.len())
        .map(|k| Complex64::new(data.weight(k), 0.0))
        .collect();
    for i in 0..q {
        if i < qw {
            write(v.as_mut().col_mut(i), &mut zi.iter().copied());
        }
        for j in 0..m {
            for r in 0..p {
                let col = tg.as_mut().col_mut(j * qp + i * p + r);
                write(
                    col,
                    &mut zi.iter().zip(data.g).map(|(&x, gk)| x * gk[(r, j)]),
                );
            }
        }
        for (x, &zk) in zi.iter_mut().zip(z) {
            *x *= zk;
        }
    }
}

/// The R factor (`ncols x ncols`) of a tall matrix, factored in place.
fn r_in_place(mut a: faer::MatMut<'_, f64>) -> Mat<f64> {
    qr_in_place(a.as_mut());
    let cols = a.ncols();
    Mat::from_fn(cols, cols, |i, j| if i <= j { a[(i, j)] } else { 0.0 })
}

/// The signal subspace from the `L22` block: `L22 = R22^T`, so its left singular vectors are the
/// right singular vectors of `R22`.
///
/// The real-form transpose `T = [Re; Im] [𝒲; 𝒢]^T` has a row pair per line and input; grouped
/// by input j (a row permutation, which leaves R unchanged) it is `[I_m ⊗ V | T_G]`: every input
/// shares the same Vandermonde block `V` (`2N x q_w`, rows `w_k [Re; Im] z_k^i`, `i < q_w`), and
/// `T_G^(j)` holds `w_k z_k^i G_k[r, j]`. Without `keep_d` the last block row of `𝒲` is dropped
/// (`q_w = q - 1`: D = 0 makes `Γ_q`'s last block column vanish). So one Householder QR
/// `V = Q_V R_V` serves all inputs: `Q_V^T T_G^(j)` has its first `q_w` rows in `R12` and the rest
/// in the part orthogonal to the inputs, and `R22` is the R factor of those rests stacked over j
/// (`(2N - q_w) m x q p`). This is the QR of T with its zeros skipped: about
/// `4 N q_w^2 + 8 N q_w q p m + 4 N m (q p)^2` flops instead of `4 N m (q_w m + q p)^2`.
pub fn signal_subspace(
    z: &[Complex64],
    data: &FrfData,
    q: usize,
    keep_d: bool,
    ws: &mut Workspace,
) -> Result<Subspace, SubspaceError> {
    let (m, p) = (data.ninputs(), data.noutputs());
    let nl = z.len();
    let qw = if keep_d { q } else { q - 1 };
    let qp = q * p;
    let floor = super::order::round_off_floor(2 * nl * m, qw * m + qp);
    let mut v = view(&mut ws.vandermonde, 2 * nl, qw);
    // T_G^(1) | ... | T_G^(m); column (j, i, r) at j q p + i p + r.
    let mut tg = view(&mut ws.data, 2 * nl, m * qp);
    fill_data(z, data, q, v.as_mut(), tg.as_mut());
    let reflectors = qr_in_place(v.as_mut());
    reflectors.apply_transpose(v.as_ref(), tg.as_mut());
    let skip = qw;
    let rest = 2 * nl - skip;
    let r22 = if m == 1 && rest >= qp {
        r_in_place(tg.get_mut(skip.., ..))
    } else {
        // At least q p rows, so that R22 is square (zero rows change nothing).
        let mut y = view(&mut ws.stacked, (rest * m).max(qp), qp);
        y.as_mut().get_mut(rest * m.., ..).fill(0.0);
        for j in 0..m {
            y.as_mut()
                .get_mut(j * rest..(j + 1) * rest, ..)
                .copy_from(tg.as_ref().get(skip.., j * qp..(j + 1) * qp));
        }
        r_in_place(y.as_mut())
    };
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
