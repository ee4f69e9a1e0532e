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
pub struct Resolvent {
    h: Mat<f64>,
    cq: Mat<f64>,
    qtb: Mat<f64>,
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
        Self {
            cq: sys.c() * &q,
            qtb: q.transpose() * sys.b(),
            h,
            d: sys.d().clone(),
        }
    }

    /// `D + C (xI - A)^-1 B`, or `None` if `xI - A` is singular.
    pub fn eval(&self, x: Complex64) -> Option<Mat<Complex64>> {
        let mut g = Mat::zeros(self.cq.nrows(), self.qtb.ncols());
        self.eval_into(x, &mut self.scratch(), g.as_mut())
            .then_some(g)
    }

    /// Working storage for [`Resolvent::eval_into`], reusable across points.
    pub fn scratch(&self) -> ResolventScratch {
        let n = self.h.nrows();
        ResolventScratch {
            mtx: Mat::zeros(n, n),
            y: Mat::zeros(n, self.qtb.ncols()),
        }
    }

    /// [`Resolvent::eval`] into `g` (`p x m`) without allocating; `false` (and `g` unspecified)
    /// if `xI - A` is singular or the result is not finite. Gaussian elimination of the
    /// Hessenberg `xI - H` with partial pivoting between the two rows it touches per column.
    pub fn eval_into(
        &self,
        x: Complex64,
        scratch: &mut ResolventScratch,
        mut g: MatMut<'_, Complex64>,
    ) -> bool {
        let n = self.h.nrows();
        let m = self.qtb.ncols();
        let p = self.cq.nrows();
        let ResolventScratch { mtx, y } = scratch;
        for j in 0..n {
            for i in 0..n {
                let v = Complex64::new(-self.h[(i, j)], 0.0);
                mtx[(i, j)] = if i == j { v + x } else { v };
            }
        }
        for j in 0..m {
            for i in 0..n {
                y[(i, j)] = Complex64::new(self.qtb[(i, j)], 0.0);
            }
        }
        let zero = Complex64::new(0.0, 0.0);
        for k in 0..n {
            // |a| > |b| compared squared: the same pivots without a hypot per comparison.
            if k + 1 < n && mtx[(k + 1, k)].norm_sqr() > mtx[(k, k)].norm_sqr() {
                for j in k..n {
                    let t = mtx[(k, j)];
                    mtx[(k, j)] = mtx[(k + 1, j)];
                    mtx[(k + 1, j)] = t;
                }
                for j in 0..m {
                    let t = y[(k, j)];
                    y[(k, j)] = y[(k + 1, j)];
                    y[(k + 1, j)] = t;
                }
            }
            let piv = mtx[(k, k)];
            if piv == zero || !piv.is_finite() {
                return false;
            }
            if k + 1 < n {
                let l = mtx[(k + 1, k)] / piv;
                if l != zero {
                    for j in k + 1..n {
                        let t = mtx[(k, j)];
                        mtx[(k + 1, j)] -= l * t;
                    }
                    for j in 0..m {
                        let t = y[(k, j)];
                        y[(k + 1, j)] -= l * t;
                    }
                }
            }
        }
        for j in 0..m {
            for k in (0..n).rev() {
                let mut s = y[(k, j)];
                for i in k + 1..n {
                    s -= mtx[(k, i)] * y[(i, j)];
                }
                y[(k, j)] = s / mtx[(k, k)];
            }
        }
        let mut finite = true;
        for j in 0..m {
            for i in 0..p {
                let mut s = Complex64::new(self.d[(i, j)], 0.0);
                for k in 0..n {
                    s += self.cq[(i, k)] * y[(k, j)];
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
    mtx: Mat<Complex64>,
    y: Mat<Complex64>,
}
