//! Householder QR of tall matrices in place, blocked in the compact WY form (Schreiber & Van
//! Loan, "A storage-efficient WY representation for products of Householder transformations",
//! SIAM J. Sci. Stat. Comput. 10(1), 1989; Golub & Van Loan, *Matrix Computations*, 4th ed.,
//! §5.1.6, §5.2.3), for the factorisations of Algorithm 2 ([`super::arbitrary`]) and of the B, D
//! least squares ([`super::lsq`]).
//!
//! Conventions (LAPACK's `dgeqrf`/`dlarft`): reflector j is `H_j = I - tau_j v_j v_j^T` with
//! `v_j[j] = 1` and `v_j[i] = 0` above; it maps column j's tail to `beta_j e_j`,
//! `|beta_j| = ||x||`, `beta_j = -sign(x_j) ||x||`. The reflectors of a panel of columns
//! `c0..c0 + w` combine to `H_{c0} ... H_{c0+w-1} = I - V T V^T` (T upper triangular,
//! `T[., i] = -tau_i T[., ..i] V[.., ..i]^T v_i`). The panel is factored recursively
//! ([`factor_panel`]), the rest of the matrix updated with two products over the tall part per
//! panel (faer's matmul, [`reflect_rest`]). The column norms are plain sums of squares (scaled
//! only when they would over- or underflow).
//!
//! Why not faer's QR: it is rank-revealing (a column whose residual is below `16 (m - row) eps`
//! of its norm is skipped, about `4e-11` at 12 800 rows), which would clip the singular values
//! of `L22` under the round-off floor the order rule reads ([`super::order`]); this is the plain
//! Householder QR, as LAPACK's and the references'.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// Columns per panel (of 6, 8, 12, 16, 24 and 48, the fastest on the S case's `12802 x 48` rests and
/// within 10 % of the best on the other shapes of the benchmarks).
const PANEL: usize = 12;

/// The reflectors of a factored matrix, one `T` per panel (the vectors stay in the matrix).
pub(super) struct Reflectors {
    /// `(first column, T)` per panel.
    panels: Vec<(usize, Mat<f64>)>,
}

/// A contiguous column as a slice.
pub(super) fn slice_mut(col: faer::ColMut<'_, f64>) -> &mut [f64] {
    col.try_as_col_major_mut()
        .expect("contiguous column")
        .as_slice_mut()
}

/// `a . b`, four partial sums.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ac.zip(bc) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// `||x||_2`: the plain sum of squares, or faer's scaled norm where that over- or underflows.
fn norm(x: &[f64]) -> f64 {
    let s = dot(x, x);
    if s.is_finite() && s > f64::MIN_POSITIVE / f64::EPSILON {
        s.sqrt()
    } else if s == 0.0 {
        0.0
    } else {
        faer::ColRef::from_slice(x).norm_l2()
    }
}

/// Turn `x` into `[beta, v[1..]]` and return tau (0 when the tail is already zero).
fn make_reflector(x: &mut [f64]) -> f64 {
    let (head, tail) = x.split_first_mut().expect("non-empty column");
    let tail_norm = norm(tail);
    if tail_norm == 0.0 {
        return 0.0;
    }
    let alpha = *head;
    let beta = -alpha.signum() * alpha.hypot(tail_norm);
    let scale = 1.0 / (alpha - beta);
    for t in tail.iter_mut() {
        *t *= scale;
    }
    *head = beta;
    (beta - alpha) / beta
}

/// Factor the panel `p` (its first row is the head of its first reflector), the taus into
/// `tau`: one column is one reflector; a wider panel is its left half, that half's block
/// reflector applied to the right half, then the right half (Elmroth & Gustavson, "Applying
/// recursion to serial and parallel QR factorization leads to better performance", IBM J. Res.
/// Dev. 44(4), 2000), so that every update inside the panel is a matrix product.
fn factor_panel(mut p: MatMut<'_, f64>, tau: &mut [f64]) {
    let w = p.ncols();
    if w == 1 {
        tau[0] = make_reflector(slice_mut(p.col_mut(0)));
        return;
    }
    let h = w / 2;
    factor_panel(p.as_mut().get_mut(.., ..h), &mut tau[..h]);
    reflect_rest(p.as_mut(), h, &tau[..h]);
    factor_panel(p.get_mut(h.., h..), &mut tau[h..]);
}

/// The unit lower triangular top `w x w` block of the `V` of a factored panel (the rows below
/// are read in place).
fn top_of_v(p: MatRef<'_, f64>) -> Mat<f64> {
    let w = p.ncols();
    Mat::from_fn(w, w, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Less => 0.0,
        std::cmp::Ordering::Equal => 1.0,
        std::cmp::Ordering::Greater => p[(i, j)],
    })
}

/// For `m = [P | B]` with the panel `P` (its first `w` columns) factored: `T` of
/// `I - V T V^T` (LAPACK `dlarft`, forward, column-wise), returned, and `B <- (I - V T V^T)^T B`.
/// `V^T V` and `V^T B` are one product over the tall part, `V^T [P | B]`, so the reflectors are
/// read twice, not three times.
fn reflect_rest(m: MatMut<'_, f64>, w: usize, tau: &[f64]) -> Mat<f64> {
    let k = m.ncols() - w;
    let top = top_of_v(m.as_ref().get(.., ..w));
    // [V^T V | V^T B], the top w rows (V's unit triangle) first.
    let mut gx = Mat::<f64>::zeros(w, w + k);
    matmul(
        gx.as_mut().get_mut(.., ..w),
        Accum::Replace,
        top.transpose(),
        &top,
        1.0,
        Par::Seq,
    );
    matmul(
        gx.as_mut().get_mut(.., w..),
        Accum::Replace,
        top.transpose(),
        m.as_ref().get(..w, w..),
        1.0,
        Par::Seq,
    );
    let (_, tall) = m.as_ref().split_at_row(w);
    matmul(
        gx.as_mut(),
        Accum::Add,
        tall.get(.., ..w).transpose(),
        tall,
        1.0,
        Par::Seq,
    );
    let mut t = Mat::<f64>::zeros(w, w);
    for i in 0..w {
        for r in 0..i {
            let s: f64 = (r..i).map(|c| t[(r, c)] * gx[(c, i)]).sum();
            t[(r, i)] = -tau[i] * s;
        }
        t[(i, i)] = tau[i];
    }
    if k > 0 {
        let x = t.transpose() * gx.get(.., w..);
        let (panel, b) = m.split_at_col_mut(w);
        let (mut b_top, mut b_bottom) = b.split_at_row_mut(w);
        matmul(b_top.as_mut(), Accum::Add, &top, &x, -1.0, Par::Seq);
        matmul(
            b_bottom.as_mut(),
            Accum::Add,
            panel.as_ref().get(w.., ..),
            &x,
            -1.0,
            Par::Seq,
        );
    }
    t
}

/// `b <- (I - V T V^T)^T b`, V that of the factored panel `p` (as many rows as `b`).
fn apply_block(p: MatRef<'_, f64>, t: MatRef<'_, f64>, b: MatMut<'_, f64>) {
    let w = p.ncols();
    let top = top_of_v(p);
    let bottom = p.get(w.., ..);
    let (mut b_top, mut b_bottom) = b.split_at_row_mut(w);
    let mut x = top.transpose() * b_top.as_ref();
    matmul(
        x.as_mut(),
        Accum::Add,
        bottom.transpose(),
        b_bottom.as_ref(),
        1.0,
        Par::Seq,
    );
    let x = t.transpose() * &x;
    matmul(b_top.as_mut(), Accum::Add, &top, &x, -1.0, Par::Seq);
    matmul(b_bottom.as_mut(), Accum::Add, bottom, &x, -1.0, Par::Seq);
}

/// Householder QR of `a` (`rows >= cols`, contiguous columns) in place: R on and above the
/// diagonal, the reflector vectors below it.
pub(super) fn qr_in_place(mut a: MatMut<'_, f64>) -> Reflectors {
    let (rows, cols) = a.shape();
    assert!(rows >= cols, "QR of a wide matrix");
    let mut tau = [0.0; PANEL];
    let mut panels = Vec::new();
    let mut c0 = 0;
    while c0 < cols {
        let w = PANEL.min(cols - c0);
        let mut rest = a.as_mut().get_mut(c0.., c0..);
        factor_panel(rest.as_mut().get_mut(.., ..w), &mut tau[..w]);
        panels.push((c0, reflect_rest(rest, w, &tau[..w])));
        c0 += w;
    }
    Reflectors { panels }
}

impl Reflectors {
    /// `b <- Q^T b`, where `factored` is the matrix [`qr_in_place`] produced these reflectors
    /// in and `b` has as many rows.
    pub(super) fn apply_transpose(&self, factored: MatRef<'_, f64>, mut b: MatMut<'_, f64>) {
        let rows = factored.nrows();
        for (c0, t) in &self.panels {
            apply_block(
                factored.get(*c0.., *c0..*c0 + t.ncols()),
                t.as_ref(),
                b.as_mut().subrows_mut(*c0, rows - c0),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_definition() {
        // R^T R = A^T A and Q^T A = [R; 0] on a tall matrix with a zero column and a column
        // already reduced.
        let (rows, cols) = (53, 37);
        let a = Mat::from_fn(rows, cols, |i, j| match j {
            5 => 0.0,
            9 => f64::from(u8::from(i == 9)),
            _ => ((i * 7 + j * 13) % 17) as f64 - 8.0 + (i as f64 * 0.3 + j as f64).sin(),
        });
        let mut f = a.clone();
        let refl = qr_in_place(f.as_mut());
        let r = Mat::from_fn(cols, cols, |i, j| if i <= j { f[(i, j)] } else { 0.0 });
        let gram = a.transpose() * &a - r.transpose() * &r;
        let scale = (a.transpose() * &a).norm_max();
        assert!(gram.norm_max() < 1e-13 * scale, "{}", gram.norm_max());
        let mut qta = a.clone();
        refl.apply_transpose(f.as_ref(), qta.as_mut());
        for j in 0..cols {
            for i in 0..rows {
                let expected = if i <= j { r[(i, j)] } else { 0.0 };
                assert!((qta[(i, j)] - expected).abs() < 1e-12 * scale.sqrt());
            }
        }
    }
}
