//! Real modal (block-diagonal) form after Gawronski (*Dynamics and Control of Structures*, 1998, §2.2).
//!
//! Each complex pair `sigma +- j omega` becomes the block `[[sigma, omega], [-omega, sigma]]`
//! (the layout of the paper's Appendix A), each real pole a 1 x 1 block; blocks are sorted by
//! increasing natural frequency. Within a block the coordinates are scaled so that the block's rows
//! of B and columns of C have equal norms (Gawronski's "modal balancing"), which fixes the free
//! scale of the eigenvectors; the remaining freedom is a rotation inside each 2 x 2 block.

use crate::lti::{LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64;

/// The model in real modal form, with the transformation `x = T z` that produced it.
pub struct ModalForm {
    pub sys: StateSpace,
    pub t: Mat<f64>,
}

/// A diagonal block of the real modal form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Block {
    /// A real pole, a 1 x 1 block.
    Real(f64),
    /// The pair `re +- j im` (`im > 0`), the block `[[re, im], [-im, re]]`.
    Pair { re: f64, im: f64 },
}

impl Block {
    /// States of the block.
    pub fn width(&self) -> usize {
        match self {
            Self::Real(_) => 1,
            Self::Pair { .. } => 2,
        }
    }
}

/// The real modal basis `T` of `a` (`T^-1 A T` block diagonal) and its blocks, by increasing
/// natural frequency: a real eigenvector (its complex phase removed) per real pole, `[Re v, Im v]`
/// of the eigenvector of `re + j im` per pair (faer's unit eigenvectors, not balanced). An
/// eigenvalue whose imaginary part is within `1e-10` of the largest `|lambda|` counts as real.
/// Fails for a defective `a` (repeated poles without a full set of eigenvectors).
pub fn real_modal_basis(a: &Mat<f64>) -> Result<(Mat<f64>, Vec<Block>), LtiError> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Mat::zeros(0, 0), Vec::new()));
    }
    let evd = a.eigen().map_err(|_| LtiError::Eigen)?;
    let u = evd.U();
    let s = evd.S();
    let lambdas: Vec<Complex64> = (0..n).map(|i| s[i]).collect();
    let scale = lambdas
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .max(1e-300);
    let tol = 1e-10 * scale;
    // (|lambda|, index) for the representative of each block: real poles, and pairs with im > 0.
    let mut reps: Vec<(f64, usize)> = (0..n)
        .filter(|&i| lambdas[i].im > tol || lambdas[i].im.abs() <= tol)
        .map(|i| (lambdas[i].norm(), i))
        .collect();
    reps.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let mut t = Mat::<f64>::zeros(n, n);
    let mut blocks = Vec::with_capacity(reps.len());
    let mut col = 0;
    for &(_, i) in &reps {
        let v: Vec<Complex64> = (0..n).map(|r| u[(r, i)]).collect();
        let lambda = lambdas[i];
        let block = if lambda.im.abs() <= tol {
            Block::Real(lambda.re)
        } else {
            Block::Pair {
                re: lambda.re,
                im: lambda.im,
            }
        };
        if col + block.width() > n {
            return Err(LtiError::Singular(
                "modal decomposition found too many blocks".into(),
            ));
        }
        match block {
            Block::Real(_) => {
                // Remove the arbitrary complex phase of its eigenvector.
                let big = v.iter().fold(Complex64::new(0.0, 0.0), |a, &b| {
                    if b.norm() > a.norm() {
                        b
                    } else {
                        a
                    }
                });
                let ph = if big.norm() > 0.0 {
                    big.conj() / big.norm()
                } else {
                    Complex64::new(1.0, 0.0)
                };
                for r in 0..n {
                    t[(r, col)] = (v[r] * ph).re;
                }
            }
            Block::Pair { .. } => {
                for r in 0..n {
                    t[(r, col)] = v[r].re;
                    t[(r, col + 1)] = v[r].im;
                }
            }
        }
        col += block.width();
        blocks.push(block);
    }
    if col != n {
        return Err(LtiError::Singular(
            "A has repeated poles without a full set of eigenvectors; no modal form".into(),
        ));
    }
    Ok((t, blocks))
}

/// Transform to real modal form. Fails for a defective A (repeated poles without a full
/// set of eigenvectors), whose modal matrix is singular.
pub fn modal_form(sys: &StateSpace) -> Result<ModalForm, LtiError> {
    let n = sys.nstates();
    if n == 0 {
        return Ok(ModalForm {
            sys: sys.clone(),
            t: Mat::zeros(0, 0),
        });
    }
    let (t, blocks) = real_modal_basis(sys.a())?;
    let first = sys.transformed(&t)?;
    // Balance each block: z_block <- z_block * s with s = sqrt(|B_i| / |C_i|).
    let mut bal = Mat::<f64>::zeros(n, n);
    let mut col = 0;
    for block in &blocks {
        let w = block.width();
        let bn: f64 = (col..col + w)
            .flat_map(|r| (0..first.ninputs()).map(move |j| (r, j)))
            .map(|(r, j)| first.b()[(r, j)].powi(2))
            .sum::<f64>()
            .sqrt();
        let cn: f64 = (col..col + w)
            .flat_map(|r| (0..first.noutputs()).map(move |k| (k, r)))
            .map(|(k, r)| first.c()[(k, r)].powi(2))
            .sum::<f64>()
            .sqrt();
        let f = if bn > 0.0 && cn > 0.0 {
            (bn / cn).sqrt()
        } else {
            1.0
        };
        for r in col..col + w {
            bal[(r, r)] = f;
        }
        col += w;
    }
    let out = first.transformed(&bal)?;
    Ok(ModalForm {
        sys: out,
        t: &t * &bal,
    })
}
