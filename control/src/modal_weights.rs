//! Mode-dependent weighting (paper section 4: "the modal realisation ... frequency-dependent
//! (mode-dependent) weighting matrices"; Gawronski, *Dynamics and Control of Structures*, 1998,
//! ch. 5: weights per modal coordinate pair).
//!
//! The weights are defined through the **spectral projectors** of the discrete plant, so they do
//! not depend on the coordinates the plant was identified in: for an eigenvalue pair
//! `(lambda, conj(lambda))` of `A` with right eigenvector `v` and left eigenvector `w`
//! (`w^T A = lambda w^T`, `w^T v = 1`), `Pi = 2 Re(v w^T)` is the real projector onto the mode's
//! invariant plane, and `y_i = C Pi x` is the mode's share of the output (`sum_i y_i = y` over
//! every mode, real poles included).
//!
//! - **Controller** ([`output_weight`]): the MPC stage weight becomes
//!   `Qbar = q (C_aug^T C_aug + sum_i w_i E_i^T E_i)`, `E_i = [C Pi_i, 0]` on the augmented state
//!   `[x_f; y(k-1); ...]`: an extra weight `w_i q` on mode i's share of the filtered output
//!   (`w_i = 0`: the paper's `Qbar = q C_aug^T C_aug`).
//! - **Observer** ([`process_noise`]): `Qf += sum_i v_i (Pi_i B)(Pi_i B)^T` in the `x_f` block:
//!   input-shaped process noise that enters mode i only, so the predictor is faster on the modes
//!   given a larger `v_i`.
//!
//! Modes are the oscillatory pairs (`Im lambda > 0`) of the plant, ordered by increasing
//! angle `|arg lambda|` (rad per sample; the frequency is `|arg lambda| / (2 pi ts)`); real poles
//! carry no weight.

use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// Why the modal weights cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalWeightError {
    /// More weights than the plant has oscillatory modes.
    #[error("{what}: {given} mode weights for a plant with {modes} oscillatory modes")]
    TooManyWeights {
        what: &'static str,
        given: usize,
        modes: usize,
    },
    /// A weight is negative or not finite.
    #[error("{what}: mode weight {index} is {value} (must be finite and >= 0)")]
    BadWeight {
        what: &'static str,
        index: usize,
        value: f64,
    },
    /// The plant's eigenvectors are not independent (a defective A).
    #[error("the plant matrix has no full set of eigenvectors (modal projectors undefined)")]
    Defective,
}

/// One oscillatory mode of the discrete plant: its frequency and real spectral projector.
#[derive(Clone, Debug)]
pub struct ModeProjector {
    /// `|arg lambda|`, rad per sample (`/ (2 pi ts)`: Hz).
    pub angle: f64,
    /// `Pi = 2 Re(v w^T)` (n x n).
    pub projector: Mat<f64>,
}

/// The oscillatory modes of the discrete `a` by increasing frequency.
pub fn mode_projectors(a: &Mat<f64>) -> Result<Vec<ModeProjector>, ModalWeightError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let evd = a.eigen().map_err(|_| ModalWeightError::Defective)?;
    let v = evd.U().to_owned();
    // left eigenvectors: rows of V^-1
    let vc = v.clone();
    let lu = vc.partial_piv_lu();
    let w = lu.solve(Mat::<Complex64>::identity(n, n));
    let check = &w * &v;
    for i in 0..n {
        for j in 0..n {
            let want = if i == j { 1.0 } else { 0.0 };
            let e = (check[(i, j)] - want).norm();
            if e.is_nan() || e >= 1e-6 {
                return Err(ModalWeightError::Defective);
            }
        }
    }
    let mut modes: Vec<ModeProjector> = (0..n)
        .filter(|&i| {
            let l = evd.S()[i];
            l.im > 1e-12 * l.norm().max(1e-300)
        })
        .map(|i| {
            let l: Complex64 = evd.S()[i];
            ModeProjector {
                angle: l.arg().abs(),
                projector: Mat::from_fn(n, n, |r, c| 2.0 * (v[(r, i)] * w[(i, c)]).re),
            }
        })
        .collect();
    modes.sort_by(|x, y| x.angle.total_cmp(&y.angle));
    Ok(modes)
}

fn check_weights(
    what: &'static str,
    weights: &[f64],
    modes: usize,
) -> Result<(), ModalWeightError> {
    if weights.len() > modes {
        return Err(ModalWeightError::TooManyWeights {
            what,
            given: weights.len(),
            modes,
        });
    }
    if let Some((index, &value)) = weights
        .iter()
        .enumerate()
        .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
    {
        return Err(ModalWeightError::BadWeight { what, index, value });
    }
    Ok(())
}

/// `sum_i w_i G_i` in the leading block of an `n_aug` square matrix, `G_i = gram(modes[i])`
/// (n x n); `weights[i]` belongs to `modes[i]`, missing weights are 0.
fn weighted_sum(
    modes: &[ModeProjector],
    weights: &[f64],
    n_aug: usize,
    gram: impl Fn(&ModeProjector) -> Mat<f64>,
) -> Mat<f64> {
    let mut q = Mat::<f64>::zeros(n_aug, n_aug);
    for (m, &w) in modes.iter().zip(weights).filter(|(_, w)| **w != 0.0) {
        let g = gram(m);
        for i in 0..g.nrows() {
            for j in 0..g.ncols() {
                q[(i, j)] += w * g[(i, j)];
            }
        }
    }
    q
}

/// `sum_i w_i E_i^T E_i` with `E_i = [C Pi_i, 0]` on an augmented state of `n_aug` entries whose
/// first `n` are the plant's (module documentation). `weights[i]` belongs to `modes[i]`; missing
/// weights are 0.
pub fn output_weight(
    c: &Mat<f64>,
    modes: &[ModeProjector],
    weights: &[f64],
    n_aug: usize,
) -> Result<Mat<f64>, ModalWeightError> {
    check_weights("mpc.mode_weights", weights, modes.len())?;
    Ok(weighted_sum(modes, weights, n_aug, |m| {
        let e = c * &m.projector;
        e.transpose() * &e
    }))
}

/// `sum_i v_i (Pi_i B)(Pi_i B)^T` in the first `n` rows and columns of an `n_aug` square matrix
/// (module documentation).
pub fn process_noise(
    b: &Mat<f64>,
    modes: &[ModeProjector],
    weights: &[f64],
    n_aug: usize,
) -> Result<Mat<f64>, ModalWeightError> {
    check_weights("observer.mode_weights", weights, modes.len())?;
    Ok(weighted_sum(modes, weights, n_aug, |m| {
        let pb = &m.projector * b;
        &pb * pb.transpose()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two decoupled discrete oscillators in rotated coordinates.
    fn plant() -> (Mat<f64>, Mat<f64>, f64) {
        let ts = 1e-3;
        let block = |f: f64, r: f64| {
            let th = 2.0 * std::f64::consts::PI * f * ts;
            [[r * th.cos(), r * th.sin()], [-r * th.sin(), r * th.cos()]]
        };
        let (b1, b2) = (block(80.0, 0.99), block(20.0, 0.995));
        let a0 = Mat::from_fn(4, 4, |i, j| match (i / 2, j / 2) {
            (0, 0) => b1[i][j],
            (1, 1) => b2[i - 2][j - 2],
            _ => 0.0,
        });
        let t = Mat::from_fn(4, 4, |i, j| {
            if i == j {
                2.0
            } else {
                0.3 * (i + 2 * j) as f64 / 7.0
            }
        });
        let a = &t * &a0 * t.partial_piv_lu().solve(Mat::<f64>::identity(4, 4));
        (a, t, ts)
    }

    #[test]
    fn projectors_sum_to_identity_commute_with_a_and_are_sorted() {
        let (a, _, ts) = plant();
        let modes = mode_projectors(&a).unwrap();
        assert_eq!(modes.len(), 2);
        let hz = |m: &ModeProjector| m.angle / (2.0 * std::f64::consts::PI * ts);
        assert!((hz(&modes[0]) - 20.0).abs() < 1e-9 && (hz(&modes[1]) - 80.0).abs() < 1e-9);
        let sum = &modes[0].projector + &modes[1].projector;
        let pa = &modes[0].projector * &a - &a * &modes[0].projector;
        let p2 = &modes[1].projector * &modes[1].projector - &modes[1].projector;
        for i in 0..4 {
            for j in 0..4 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((sum[(i, j)] - id).abs() < 1e-10);
                assert!(pa[(i, j)].abs() < 1e-10 && p2[(i, j)].abs() < 1e-10);
            }
        }
    }

    #[test]
    fn weights_act_on_one_mode_only_and_bad_weights_are_named() {
        let (a, _, _) = plant();
        let modes = mode_projectors(&a).unwrap();
        let c = Mat::from_fn(1, 4, |_, j| [1.0, -0.5, 0.25, 2.0][j]);
        let q = output_weight(&c, &modes, &[0.0, 3.0], 6).unwrap();
        assert_eq!((q.nrows(), q.ncols()), (6, 6));
        // a state in mode 1's plane costs nothing extra
        let x = &modes[0].projector * Mat::from_fn(4, 1, |i, _| [1.0, 2.0, -1.0, 0.5][i]);
        let mut cost = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                cost += x[(i, 0)] * q[(i, j)] * x[(j, 0)];
            }
        }
        assert!(cost.abs() < 1e-10);
        assert!(matches!(
            output_weight(&c, &modes, &[1.0, 1.0, 1.0], 4),
            Err(ModalWeightError::TooManyWeights { .. })
        ));
        assert!(matches!(
            process_noise(&c.transpose().to_owned(), &modes, &[-1.0], 4),
            Err(ModalWeightError::BadWeight { .. })
        ));
    }
}
