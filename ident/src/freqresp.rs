//! Fast evaluation of `G(x) = D + C (xI - A)^-1 B` at many complex points `x`.
//!
//! A is reduced once to upper Hessenberg form `A = Q H Q^T` by Householder reflections
//! (Golub & Van Loan, Alg. 7.4.2). Then `G(x) = D + (C Q) (xI - H)^-1 (Q^T B)`, and each
//! point needs only an O(n^2) Hessenberg elimination with partial pivoting.

use faer::{Mat, MatMut};
use num_complex::Complex64;

/// The matrices `(A, B, C, D)` of a state-space model `x' = A x + B u`, `y = C x + D u` (the
/// models of `crate::lti` implement it), all a [`Resolvent`] needs.
pub trait Realization {
    fn a(&self) -> &Mat<f64>;
    fn b(&self) -> &Mat<f64>;
    fn c(&self) -> &Mat<f64>;
    fn d(&self) -> &Mat<f64>;
}

/// Precomputed Hessenberg form of a model, evaluated at any point `x` by [`Resolvent::eval`].
/// `H` and `Q^T B` are kept row by row (`n` rows of `n` and of `m`), the layout the elimination
/// of [`Resolvent::eval_into`] walks.
pub struct Resolvent {
    n: usize,
    /// Upper Hessenberg `H`, row-major.
    h: Vec<f64>,
    cq: Mat<f64>,
    /// `Q^T B`, row-major.
    qtb: Vec<f64>,
    d: Mat<f64>,
}

/// Householder reduction: returns `(H, Q)` with `A = Q H Q^T`, H upper Hessenberg, Q orthogonal.
pub fn hessenberg(a: &Mat<f64>) -> (Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let mut h = a.clone();
    let mut q = crate::linalg::eye(n);
    let mut v = vec![0.0; n];
    for k in 0..n.saturating_sub(2) {
        let norm: f64 = (k + 1..n)
            .map(|i| h[(i, k)] * h[(i, k)])
            .sum::<f64>()
            .sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if h[(k + 1, k)] >= 0.0 { -norm } else { norm };
        for i in 0..n {
            v[i] = if i > k { h[(i, k)] } else { 0.0 };
        }
        v[k + 1] -= alpha;
        let vnorm2: f64 = v[k + 1..].iter().map(|x| x * x).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        // H <- P H P with P = I - 2 v v^T / (v^T v); Q <- Q P.
        for j in 0..n {
            let s: f64 = (k + 1..n).map(|i| v[i] * h[(i, j)]).sum::<f64>() * 2.0 / vnorm2;
            for i in k + 1..n {
                h[(i, j)] -= s * v[i];
            }
        }
        for i in 0..n {
            let s: f64 = (k + 1..n).map(|j| h[(i, j)] * v[j]).sum::<f64>() * 2.0 / vnorm2;
            for j in k + 1..n {
                h[(i, j)] -= s * v[j];
            }
            let s: f64 = (k + 1..n).map(|j| q[(i, j)] * v[j]).sum::<f64>() * 2.0 / vnorm2;
            for j in k + 1..n {
                q[(i, j)] -= s * v[j];
            }
        }
        for i in k + 2..n {
            h[(i, k)] = 0.0;
        }
    }
    (h, q)
}

impl Resolvent {
    /// Reduce the model's A to Hessenberg form and project B and C.
    pub fn new(sys: &impl Realization) -> Self {
        let (h, q) = hessenberg(sys.a());
        let n = h.nrows();
        let qtb = q.transpose() * sys.b();
        Self {
            n,
            h: (0..n * n).map(|k| h[(k / n, k % n)]).collect(),
            cq: sys.c() * &q,
            qtb: (0..n * qtb.ncols())
                .map(|k| qtb[(k / qtb.ncols(), k % qtb.ncols())])
                .collect(),
            d: sys.d().clone(),
        }
    }

    /// `D + C (xI - A)^-1 B`, or `None` if `xI - A` is singular.
    pub fn eval(&self, x: Complex64) -> Option<Mat<Complex64>> {
        let mut g = Mat::zeros(self.cq.nrows(), self.d.ncols());
        self.eval_into(x, &mut self.scratch(), g.as_mut())
            .then_some(g)
    }

    /// Working storage for [`Resolvent::eval_into`], reusable across points.
    pub fn scratch(&self) -> ResolventScratch {
        let zero = Complex64::new(0.0, 0.0);
        ResolventScratch {
            mtx: vec![zero; self.n * self.n],
            y: vec![zero; self.qtb.len()],
        }
    }

    /// [`Resolvent::eval`] into `g` (`p x m`) without allocating; `false` (and `g` unspecified)
    /// if `xI - A` is singular or the result is not finite. Gaussian elimination of the
    /// Hessenberg `xI - H` with partial pivoting between the two rows it touches per column
    /// (only the Hessenberg part of each row is filled and read: row `i` from column `i - 1`).
    pub fn eval_into(
        &self,
        x: Complex64,
        scratch: &mut ResolventScratch,
        mut g: MatMut<'_, Complex64>,
    ) -> bool {
        let n = self.n;
        let m = self.d.ncols();
        let p = self.cq.nrows();
        let ResolventScratch { mtx, y } = scratch;
        for i in 0..n {
            let from = i.saturating_sub(1);
            let (h, row) = (&self.h[i * n..(i + 1) * n], &mut mtx[i * n..(i + 1) * n]);
            for (r, &v) in row[from..].iter_mut().zip(&h[from..]) {
                *r = Complex64::new(-v, 0.0);
            }
            row[i] += x;
        }
        for (y, &b) in y.iter_mut().zip(&self.qtb) {
            *y = Complex64::new(b, 0.0);
        }
        let zero = Complex64::new(0.0, 0.0);
        for k in 0..n {
            if k + 1 < n {
                let (top, rest) = mtx[k * n..(k + 2) * n].split_at_mut(n);
                let (yk, yk1) = y[k * m..(k + 2) * m].split_at_mut(m);
                // |a| > |b| compared squared: the same pivots without a hypot per comparison.
                if rest[k].norm_sqr() > top[k].norm_sqr() {
                    top[k..].swap_with_slice(&mut rest[k..]);
                    yk.swap_with_slice(yk1);
                }
                let piv = top[k];
                if piv == zero || !piv.is_finite() {
                    return false;
                }
                let l = rest[k] / piv;
                if l != zero {
                    for (r, &t) in rest[k + 1..].iter_mut().zip(&top[k + 1..]) {
                        *r -= l * t;
                    }
                    for (r, &t) in yk1.iter_mut().zip(yk.iter()) {
                        *r -= l * t;
                    }
                }
            } else {
                let piv = mtx[k * n + k];
                if piv == zero || !piv.is_finite() {
                    return false;
                }
            }
        }
        for k in (0..n).rev() {
            let row = &mtx[k * n..(k + 1) * n];
            for j in 0..m {
                let mut s = y[k * m + j];
                for (i, &a) in row.iter().enumerate().skip(k + 1) {
                    s -= a * y[i * m + j];
                }
                y[k * m + j] = s / row[k];
            }
        }
        let mut finite = true;
        for j in 0..m {
            for i in 0..p {
                let mut s = Complex64::new(self.d[(i, j)], 0.0);
                for k in 0..n {
                    s += self.cq[(i, k)] * y[k * m + j];
                }
                finite &= s.is_finite();
                g[(i, j)] = s;
            }
        }
        finite
    }
}

/// Working storage of [`Resolvent::eval_into`] (`xI - H` and the right-hand sides), made by
/// [`Resolvent::scratch`].
pub struct ResolventScratch {
    /// `xI - H`, row-major.
    mtx: Vec<Complex64>,
    /// The right-hand sides `Q^T B`, then the solution, row-major.
    y: Vec<Complex64>,
}
