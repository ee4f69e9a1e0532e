//! Transmission zeros of one input/output channel of a state-space model.
//!
//! For `G(s) = c (sI - A)^-1 b + d`: with `d != 0` the zeros are the eigenvalues of `A - b c / d`.
//! With `d = 0` and relative degree `r` (the first `k` with `c A^(k-1) b != 0`), the feedback
//! `u = -(c A^(r-1) b)^-1 c A^r x` that holds `y = 0` gives `A_0 = (I - b (c A^(r-1) b)^-1 c
//! A^(r-1)) A`; the subspace `ker [c; c A; ...; c A^(r-1)]` is `A_0`-invariant and the
//! eigenvalues of `A_0` on it are the `n - r` zeros (the zero dynamics of the Byrnes–Isidori
//! normal form; Isidori, *Nonlinear Control Systems*, 3rd ed. 1995, §4.3, linear case). An
//! orthonormal basis `Z` of that kernel (SVD) gives the zeros as `eig(Z^T A_0 Z)`. The same
//! formulas hold for discrete models (zeros in z).

use crate::lti::{LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64;

/// The finite zeros of the channel `output`/`input` (indices), sorted by increasing modulus;
/// empty when `G = 0`.
pub fn channel_zeros(
    sys: &StateSpace,
    output: usize,
    input: usize,
) -> Result<Vec<Complex64>, LtiError> {
    let n = sys.nstates();
    let a = sys.a();
    let b = sys.b().get(.., input..input + 1).to_owned();
    let c = sys.c().get(output..output + 1, ..).to_owned();
    let d = sys.d()[(output, input)];
    let scale_a = crate::linalg::norm1(a).max(f64::MIN_POSITIVE);
    let (bn, cn) = (crate::linalg::norm_fro(&b), crate::linalg::norm_fro(&c));
    let eig = |m: &Mat<f64>| -> Result<Vec<Complex64>, LtiError> {
        if m.nrows() == 0 {
            return Ok(Vec::new());
        }
        let ev = m.eigenvalues().map_err(|_| LtiError::Eigen)?;
        let mut ev: Vec<Complex64> = ev.into_iter().map(|z| Complex64::new(z.re, z.im)).collect();
        ev.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
        Ok(ev)
    };
    if d.abs() > 1e-14 * (bn * cn / scale_a).max(f64::MIN_POSITIVE) {
        let m = a - (&b * &c) * faer::Scale(1.0 / d);
        return eig(&m);
    }
    // Markov parameters c A^(k-1) b: find the relative degree.
    let mut rows: Vec<Mat<f64>> = Vec::new();
    let mut cak = c.clone();
    let mut r = None;
    for k in 1..=n {
        let markov = (&cak * &b)[(0, 0)];
        rows.push(cak.clone());
        if markov.abs() > 1e-12 * bn * crate::linalg::norm_fro(&cak).max(f64::MIN_POSITIVE) {
            r = Some((k, markov));
            break;
        }
        cak = &cak * a;
    }
    let Some((r, markov)) = r else {
        return Ok(Vec::new());
    };
    // A_0 = (I - b (c A^(r-1) b)^-1 c A^(r-1)) A.
    let last = rows[r - 1].clone();
    let proj = crate::linalg::eye(n) - (&b * &last) * faer::Scale(1.0 / markov);
    let a0 = &proj * a;
    let t = Mat::from_fn(r, n, |i, j| rows[i][(0, j)]);
    // Kernel of t: the right singular vectors beyond its rank r.
    let svd = t.svd().map_err(|_| LtiError::Eigen)?;
    let v = svd.V();
    let z = v.get(.., r..).to_owned();
    let reduced = z.transpose() * &a0 * &z;
    eig(&reduced)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Domain;

    /// `G(s) = (s^2 + 2 s + 5) / ((s + 1)(s + 2)(s + 3))` in controllable form: zeros `-1 +- 2j`.
    #[test]
    fn zeros_of_a_known_transfer_function() {
        // Denominator s^3 + 6 s^2 + 11 s + 6.
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 1) | (1, 2) => 1.0,
            (2, 0) => -6.0,
            (2, 1) => -11.0,
            (2, 2) => -6.0,
            _ => 0.0,
        });
        let b = Mat::from_fn(3, 1, |i, _| if i == 2 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(1, 3, |_, j| [5.0, 2.0, 1.0][j]);
        let sys = StateSpace::with_default_names(
            Domain::Continuous,
            a.clone(),
            b.clone(),
            c.clone(),
            Mat::zeros(1, 1),
        )
        .unwrap();
        let z = channel_zeros(&sys, 0, 0).unwrap();
        assert_eq!(z.len(), 2);
        for zi in &z {
            assert!(
                (zi.re + 1.0).abs() < 1e-10 && (zi.im.abs() - 2.0).abs() < 1e-10,
                "{zi}"
            );
        }
        // Relative degree 2: c = [1, 1, 0] gives one zero at -1.
        let c2 = Mat::from_fn(1, 3, |_, j| [1.0, 1.0, 0.0][j]);
        let sys2 = StateSpace::with_default_names(
            Domain::Continuous,
            a.clone(),
            b.clone(),
            c2,
            Mat::zeros(1, 1),
        )
        .unwrap();
        let z = channel_zeros(&sys2, 0, 0).unwrap();
        assert_eq!(z.len(), 1);
        assert!((z[0] + 1.0).norm() < 1e-10, "{:?}", z);
        // With d = 1: zeros of s^3 + 7 s^2 + 13 s + 11 (G + 1 = (den + num) / den).
        let sys3 = StateSpace::with_default_names(
            Domain::Continuous,
            a,
            b,
            c,
            Mat::from_fn(1, 1, |_, _| 1.0),
        )
        .unwrap();
        for zi in channel_zeros(&sys3, 0, 0).unwrap() {
            let p = zi * zi * zi + 7.0 * zi * zi + 13.0 * zi + 11.0;
            assert!(p.norm() < 1e-9, "{zi}: {p}");
        }
    }
}
