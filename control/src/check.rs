//! Validation of matrix arguments shared by the offline constructors of the crate.

use faer::Mat;

/// A matrix argument is malformed: wrong shape, or a NaN/infinite entry. Every module error of
/// the crate wraps it, so the field name reaches the user.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatrixError {
    /// A matrix has the wrong shape for the others.
    #[error("`{field}` must be {expected}, found {found}")]
    Dimension {
        field: &'static str,
        expected: String,
        found: String,
    },
    /// A matrix entry is NaN or infinite.
    #[error("`{field}` has a non-finite entry at [{row}][{col}]")]
    NonFinite {
        field: &'static str,
        row: usize,
        col: usize,
    },
}

/// `m` is `rows x cols`.
pub(crate) fn shape(
    field: &'static str,
    m: &Mat<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), MatrixError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(MatrixError::Dimension {
            field,
            expected: format!("{rows} x {cols}"),
            found: format!("{} x {}", m.nrows(), m.ncols()),
        });
    }
    Ok(())
}

/// A slice has `len` entries.
pub(crate) fn length(field: &'static str, v: &[f64], len: usize) -> Result<(), MatrixError> {
    if v.len() != len {
        return Err(MatrixError::Dimension {
            field,
            expected: format!("{len} entries"),
            found: format!("{}", v.len()),
        });
    }
    Ok(())
}

/// Every entry of `m` is finite.
pub(crate) fn finite(field: &'static str, m: &Mat<f64>) -> Result<(), MatrixError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(MatrixError::NonFinite {
                    field,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// `||M - M'||_F / ||M||_F` (0 for the zero matrix).
pub(crate) fn relative_asymmetry(m: &Mat<f64>) -> f64 {
    let norm = m.norm_l2();
    if norm == 0.0 {
        return 0.0;
    }
    (m - m.transpose()).norm_l2() / norm
}

/// `(M + M') / 2`.
pub(crate) fn symmetrised(m: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}
