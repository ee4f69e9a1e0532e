//! Small dense helpers shared by the offline numerics of this crate.
//!
//! Heavy factorisations (SVD, QR, eigen) come from `faer`; what lives here is the
//! glue: building matrices from nested rows, identity, norms, and the small complex solves of the
//! per-line FRF estimators.

use faer::Mat;
use num_complex::Complex64;

/// A matrix from row-major nested rows. The caller has checked that all rows have `ncols` entries.
pub fn mat_from_rows(rows: &[Vec<f64>], ncols: usize) -> Mat<f64> {
    Mat::from_fn(rows.len(), ncols, |i, j| rows[i][j])
}

/// Row-major nested rows of a matrix (the model-file layout).
pub fn mat_to_rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The `n x n` identity.
pub fn eye(n: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 })
}

/// Induced 1-norm (maximum absolute column sum).
pub fn norm1(m: &Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Frobenius norm.
pub fn norm_fro(m: &Mat<f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s += m[(i, j)] * m[(i, j)];
        }
    }
    s.sqrt()
}

/// Solve `a z = b` in place (`a` n x n, `b` n x r, both row-major; `z` overwrites `b`) by
/// Gaussian elimination with partial pivoting. False when a pivot is zero or not finite.
pub fn solve_complex_in_place(
    a: &mut [Complex64],
    n: usize,
    b: &mut [Complex64],
    r: usize,
) -> bool {
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i * n + col].norm().total_cmp(&a[j * n + col].norm()))
            .unwrap_or(col);
        let pv = a[piv * n + col];
        if pv.norm() == 0.0 || !pv.norm().is_finite() {
            return false;
        }
        if piv != col {
            for j in 0..n {
                a.swap(piv * n + j, col * n + j);
            }
            for j in 0..r {
                b.swap(piv * r + j, col * r + j);
            }
        }
        for i in col + 1..n {
            let f = a[i * n + col] / pv;
            for j in col..n {
                let t = a[col * n + j];
                a[i * n + j] -= f * t;
            }
            for j in 0..r {
                let t = b[col * r + j];
                b[i * r + j] -= f * t;
            }
        }
    }
    for col in (0..n).rev() {
        for j in 0..r {
            let mut s = b[col * r + j];
            for c in col + 1..n {
                s -= a[col * n + c] * b[c * r + j];
            }
            b[col * r + j] = s / a[col * n + col];
        }
    }
    b.iter().all(|v| v.re.is_finite() && v.im.is_finite())
}
