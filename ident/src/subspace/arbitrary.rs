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
//! `L = R^T`, so only `R` is formed, never `Q`, and the zeros of the input part are skipped
//! ([`signal_subspace`]). The input part is removed in O(q N) by the isometric Arnoldi process
//! ([`super::isometric`]) where the points' Vandermonde matrix is well conditioned (the
//! continuous-time cases: the bilinear map spreads the band over the circle), otherwise by a
//! Householder QR of that matrix ([`super::householder`], O(q^2 N); short arcs).

use super::householder::{qr_in_place, slice_mut};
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
        for (pair, x) in slice_mut(col).chunks_exact_mut(2).zip(values) {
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

/// `R22` by the isometric Arnoldi path ([`super::isometric`]): the rests of every input's
/// `T_G` in the original coordinates (`2N` rows each), stacked over the inputs and factored;
/// `None` where that path does not apply.
fn r22_isometric(
    z: &[Complex64],
    data: &FrfData,
    q: usize,
    qw: usize,
    ws: &mut Workspace,
) -> Option<Mat<f64>> {
    use super::isometric::{basis, Points, BUFFERS};
    let (m, p) = (data.ninputs(), data.noutputs());
    let nl = z.len();
    let rows = 2 * nl;
    let qp = q * p;
    // The basis' buffers, a scratch vector, and t = w G[r, j] per (r, j) at r m + j; every
    // vector real parts first ([`super::isometric`]).
    let need = (BUFFERS + 1 + m * p) * rows;
    if ws.vectors.len() < need {
        ws.vectors.resize(need, 0.0);
    }
    let (buffers, rest) = ws.vectors[..need].split_at_mut(BUFFERS * rows);
    let (y, starts) = rest.split_at_mut(rows);
    for (rj, t) in starts.chunks_exact_mut(rows).enumerate() {
        let (r, j) = (rj / m, rj % m);
        let (re, im) = t.split_at_mut(nl);
        for k in 0..nl {
            let x = data.g[k][(r, j)] * data.weight(k);
            re[k] = x.re;
            im[k] = x.im;
        }
    }
    // At least q p rows, so that R22 is square (zero rows change nothing). Input j's rests in
    // rows j 2N .. (j + 1) 2N, column i p + r; column r starts as t and becomes r_0.
    let mut stacked = view(&mut ws.stacked, (rows * m).max(qp), qp);
    stacked.as_mut().get_mut(rows * m.., ..).fill(0.0);
    let points = Points::new(z);
    let basis = {
        // Column r's blocks j: the starts' order (r, j).
        let mut r0: Vec<&mut [f64]> = stacked
            .as_mut()
            .get_mut(.., ..p)
            .col_iter_mut()
            .flat_map(|c| slice_mut(c).chunks_exact_mut(rows).take(m))
            .collect();
        for (r0, t) in r0.iter_mut().zip(starts.chunks_exact(rows)) {
            r0.copy_from_slice(t);
        }
        basis(
            &points,
            (0..nl).map(|k| data.weight(k)),
            qw,
            buffers,
            &mut r0,
        )?
    };
    for (rj, t) in starts.chunks_exact_mut(rows).enumerate() {
        let (r, j) = (rj / m, rj % m);
        let block = stacked.as_mut().get_mut(j * rows..(j + 1) * rows, ..);
        basis.rests(&points, t, y, block, r, p, q);
    }
    Some(r_in_place(stacked))
}

/// `R22` by Householder QR: `V = Q_V R_V`, `Q_V^T` applied to every input's `T_G`, the rests
/// below the first `q_w` rows stacked and factored.
fn r22_householder(
    z: &[Complex64],
    data: &FrfData,
    q: usize,
    qw: usize,
    ws: &mut Workspace,
) -> Mat<f64> {
    let (m, p) = (data.ninputs(), data.noutputs());
    let nl = z.len();
    let qp = q * p;
    let mut v = view(&mut ws.vandermonde, 2 * nl, qw);
    // T_G^(1) | ... | T_G^(m); column (j, i, r) at j q p + i p + r.
    let mut tg = view(&mut ws.data, 2 * nl, m * qp);
    fill_data(z, data, q, v.as_mut(), tg.as_mut());
    let reflectors = qr_in_place(v.as_mut());
    reflectors.apply_transpose(v.as_ref(), tg.as_mut());
    let skip = qw;
    let rest = 2 * nl - skip;
    if m == 1 && rest >= qp {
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
    }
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
    let floor = super::order::round_off_floor(2 * nl * m, qw * m + q * p);
    let r22 = match r22_isometric(z, data, q, qw, ws) {
        Some(r22) => r22,
        None => r22_householder(z, data, q, qw, ws),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Two outputs, two inputs, three lightly damped modes, weighted lines at the angles given.
    struct Case {
        z: Vec<Complex64>,
        g: Vec<Mat<Complex64>>,
        w: Vec<f64>,
        f: Vec<f64>,
    }

    impl Case {
        fn new(theta: impl Iterator<Item = f64>) -> Self {
            let z: Vec<Complex64> = theta.map(|t| Complex64::from_polar(1.0, t)).collect();
            let poles = [(0.995, 0.4), (0.99, 1.1), (0.985, 2.0)];
            let g = z
                .iter()
                .map(|&zk| {
                    Mat::from_fn(2, 2, |r, j| {
                        poles
                            .iter()
                            .enumerate()
                            .map(|(i, &(rho, angle))| {
                                let pole = Complex64::from_polar(rho, angle);
                                let res =
                                    Complex64::new(1.0 + (r + 2 * j + i) as f64, 0.5 * i as f64);
                                res / (zk - pole) + res.conj() / (zk - pole.conj())
                            })
                            .sum()
                    })
                })
                .collect();
            let w = (0..z.len()).map(|k| 1.0 + 0.5 * (k as f64).sin()).collect();
            let f = vec![0.0; z.len()];
            Self { z, g, w, f }
        }

        fn data(&self) -> FrfData<'_> {
            FrfData {
                freqs_hz: &self.f,
                g: &self.g,
                weights: Some(&self.w),
            }
        }
    }

    fn gram(r: &Mat<f64>) -> Mat<f64> {
        r.transpose() * r
    }

    #[test]
    fn isometric_r22_is_the_householder_one() {
        // A wide arc (as the bilinear map gives the continuous-time cases): the structured
        // path applies and agrees to round-off, with and without D.
        let case = Case::new((0..900).map(|k| 0.01 + 0.0033 * k as f64));
        let mut ws = Workspace::new();
        for (q, qw) in [(12, 11), (12, 12), (20, 19)] {
            let fast = r22_isometric(&case.z, &case.data(), q, qw, &mut ws)
                .expect("structured path applies");
            let slow = r22_householder(&case.z, &case.data(), q, qw, &mut ws);
            let (a, b) = (gram(&fast), gram(&slow));
            let err = (&a - &b).norm_max() / b.norm_max();
            assert!(err < 1e-11, "q {q}, q_w {qw}: relative error {err:e}");
        }
    }

    #[test]
    fn short_arc_falls_back_to_householder() {
        // 0..pi/4 (0-250 Hz at 2 kHz): V's monomials are numerically dependent at q = 24.
        let case = Case::new((0..501).map(|k| k as f64 * std::f64::consts::FRAC_PI_4 / 500.0));
        assert!(r22_isometric(&case.z, &case.data(), 24, 23, &mut Workspace::new()).is_none());
    }
}
