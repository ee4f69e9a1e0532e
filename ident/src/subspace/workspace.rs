//! Reusable storage for the large matrices of one identification: the real-form data of
//! Algorithm 2 (`V`, `T_G` and the stacked rests, or the isometric path's vectors; MAL96 eqs.
//! (30)–(33); [`super::arbitrary`]) and the regressor of the B, D least squares (MAL96 eq.
//! (19); [`super::lsq`]).
//!
//! For 6401 lines and q = 48 these are about 10 MB. Allocated afresh on every call, their pages
//! are faulted in (and zeroed by the kernel) each time; a [`Workspace`] kept between calls (an
//! order scan, a design search, a benchmark) grows once to the largest size asked for and is
//! then reused. The contents between calls are unspecified: every user writes what it reads.

use faer::MatMut;

/// Buffers for [`super::identify_continuous_in`] and [`super::identify_discrete_in`]; one
/// field per matrix, so that several can be borrowed at once.
#[derive(Debug, Default)]
pub struct Workspace {
    /// `V`, `2N x q_w` (Householder path).
    pub(super) vandermonde: Vec<f64>,
    /// `T_G`, `2N x m q p` (Householder path).
    pub(super) data: Vec<f64>,
    /// The rests of `T_G` stacked over the inputs, `(2N - q_w) m x q p` (Householder path) or
    /// `2N m x q p` (isometric path).
    pub(super) stacked: Vec<f64>,
    /// The isometric path's `2N` vectors: the basis' buffers, a scratch vector and the starts
    /// `w G[r, j]`, `(BUFFERS + 1 + m p) x 2N`.
    pub(super) vectors: Vec<f64>,
    /// The B, D regressor `Phi`, `2 N p x (n + p)`.
    pub(super) regressor: Vec<f64>,
    /// The B, D right-hand side, `2 N p x m`.
    pub(super) rhs: Vec<f64>,
}

impl Workspace {
    /// An empty workspace; it grows on first use.
    pub fn new() -> Self {
        Self::default()
    }
}

/// A `rows x cols` column-major view of `buf`, grown if needed (contents unspecified).
pub(super) fn view(buf: &mut Vec<f64>, rows: usize, cols: usize) -> MatMut<'_, f64> {
    let len = rows * cols;
    if buf.len() < len {
        buf.resize(len, 0.0);
    }
    MatMut::from_column_major_slice_mut(&mut buf[..len], rows, cols)
}
