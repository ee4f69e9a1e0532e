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
//! ([`factor_panel`]), the rest of the matrix updated with two products per panel (faer's
//! matmul).
//! The column norms are plain sums of squares (scaled only when they would over- or underflow):
//! faer's always-scaled norm is most of the cost of its QR on these tall matrices.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// Columns per panel.
const PANEL: usize = 32;

/// The reflectors of a factored matrix, one `T` per panel (the vectors stay in the matrix).
pub(super) struct Reflectors {
    /// `(first column, T)` per panel.
    panels: Vec<(usize, Mat<f64>)>,
}

fn slice_mut(col: faer::ColMut<'_, f64>) -> &mut [f64] {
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

/// Columns below which a panel is factored column by column.
const LEAF: usize = 4;

/// Factor the panel `p` (its first row is the head of its first reflector), the taus into
/// `tau`: column by column (updating the later columns) up to [`LEAF`] columns, else the left
/// half, its block reflector applied to the right half, then the right half (Elmroth &
/// Gustavson's recursion, so that most of the panel work is matrix products).
fn factor_panel(mut p: MatMut<'_, f64>, tau: &mut [f64]) {
    let w = p.ncols();
    if w > LEAF {
        let h = w / 2;
        let (mut left, right) = p.as_mut().split_at_col_mut(h);
        factor_panel(left.as_mut(), &mut tau[..h]);
        let t = block_t(left.as_ref(), &tau[..h]);
        apply_block(left.as_ref(), t.as_ref(), right);
        factor_panel(p.get_mut(h.., h..), &mut tau[h..]);
        return;
    }
    for (c, tau_c) in tau.iter_mut().enumerate() {
        let (left, right) = p.as_mut().split_at_col_mut(c + 1);
        let x = &mut slice_mut(left.col_mut(c))[c..];
        *tau_c = make_reflector(x);
        if *tau_c == 0.0 {
            continue;
        }
        let v = &x[1..];
        for y in right.col_iter_mut() {
            let y = &mut slice_mut(y)[c..];
            let s = *tau_c * (y[0] + dot(v, &y[1..]));
            y[0] -= s;
            for (yi, vi) in y[1..].iter_mut().zip(v) {
                *yi -= s * vi;
            }
        }
    }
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

/// `T` of `I - V T V^T` from the factored panel `p` and the taus (LAPACK `dlarft`, forward,
/// column-wise, with `V^T V` as one product).
fn block_t(p: MatRef<'_, f64>, tau: &[f64]) -> Mat<f64> {
    let w = p.ncols();
    let top = top_of_v(p);
    let bottom = p.get(w.., ..);
    let mut g = top.transpose() * &top;
    matmul(
        g.as_mut(),
        Accum::Add,
        bottom.transpose(),
        bottom,
        1.0,
        Par::Seq,
    );
    let mut t = Mat::<f64>::zeros(w, w);
    for i in 0..w {
        for r in 0..i {
            let s: f64 = (r..i).map(|k| t[(r, k)] * g[(k, i)]).sum();
            t[(r, i)] = -tau[i] * s;
        }
        t[(i, i)] = tau[i];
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
    let mut tau = vec![0.0; PANEL];
    let mut panels = Vec::new();
    let mut c0 = 0;
    while c0 < cols {
        let w = PANEL.min(cols - c0);
        let (_, right) = a.as_mut().split_at_col_mut(c0);
        let (panel, trailing) = right.split_at_col_mut(w);
        let mut panel = panel.subrows_mut(c0, rows - c0);
        factor_panel(panel.as_mut(), &mut tau[..w]);
        let t = block_t(panel.as_ref(), &tau[..w]);
        if trailing.ncols() > 0 {
            apply_block(
                panel.as_ref(),
                t.as_ref(),
                trailing.subrows_mut(c0, rows - c0),
            );
        }
        panels.push((c0, t));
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
