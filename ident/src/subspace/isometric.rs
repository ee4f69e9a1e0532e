//! The data's part orthogonal to the input block of Algorithm 2 in O(q N) work, by the isometric
//! Arnoldi process, where a Householder QR of `V` and its application to `T_G` take O(q^2 N).
//!
//! Real form: a complex N-vector x is the real 2N-vector `[Re x; Im x]` (real parts first: the
//! row order of the stacked rests does not change their R factor, and the split halves make
//! every loop here a plain vector loop) with the inner product `<x, y> = Re(x^H y)`; multiplication
//! by the points, `U = diag(z_k)`, `|z_k| = 1`, is an orthogonal map of that space. The columns
//! of `V` are the Krylov sequence `w, U w, ..., U^{q_w - 1} w` (w: the line weights), those of
//! `T_G` for output r and input j are `U^i t`, `t = w G[r, j]`.
//!
//! **Isometric Arnoldi** (Gragg, "Positive definite Toeplitz matrices, the Arnoldi process for
//! isometric operators, and Gaussian quadrature on the unit circle", J. Comput. Appl. Math. 46,
//! 1993; the Szegő recursion of orthogonal polynomials on the unit circle). With
//! `K_k = span{w, ..., U^{k-1} w}`, `v_k` the Arnoldi vectors (orthonormal, `K_{k+1} =
//! K_k + span{v_k}`) and `u_k` the unit vector along w orthogonalised against `U K_k`:
//! `K_{k+1} = U K_k + span{u_k}` (orthogonal sum) and `U v_k` is orthogonal to `U K_k`, so
//! `v_{k+1} ∝ U v_k - gamma_k u_k`, `u_{k+1} ∝ u_k - gamma_k U v_k`, `gamma_k = <U v_k, u_k>`:
//! two vectors per step instead of the k of a full Gram–Schmidt.
//!
//! **The rests** `r_i = P U^i t`, P the orthogonal projector onto the complement of `K_{q_w}`
//! (what the Householder path leaves in its lower rows, up to an orthogonal map). For x in that
//! complement, `U x` is orthogonal to `U K_{q_w - 1}`, so its part in `K_{q_w}` is along
//! `u = u_{q_w - 1}` alone; and of `U K_{q_w}` only `U v_{q_w - 1}` leaves `K_{q_w}`, by
//! `sigma v_{q_w}` (`sigma` the last normalisation). Hence
//! `r_{i+1} = U r_i - <U r_i, u> u + sigma <v_{q_w - 1}, U^i t> v_{q_w}`,
//! from `r_0 = P t` (modified Gram–Schmidt against each basis vector as it is made, so the
//! basis is never stored: five `2N` vectors are all the memory this path needs besides the
//! rests).
//!
//! **Where it is used.** Only where it gives the Householder answer to round-off: no step may
//! come near breakdown ([`BREAKDOWN`]), the last vector must stay orthogonal to the first
//! ([`ORTHOGONALITY`]; orthogonality is lost between the farthest vectors first), and `V`
//! itself must be well conditioned ([`MAX_CONDITION`]; `cond(V) = cond(R_V)`, `V = Q R_V`, with
//! `R_V` from the recurrence coefficients). On a short arc of the circle the monomials `z^i` are
//! numerically dependent: the Householder QR of `V` then removes a subspace partly fixed by
//! rounding, the two results differ while both annihilate `V`, and the Householder path (that
//! of the reference results) is taken.

use super::householder::{dot, slice_mut};
use faer::{Mat, MatMut};
use num_complex::Complex64;

/// A normalisation below this (the vectors are unit vectors) counts as breakdown.
pub const BREAKDOWN: f64 = 1e-3;

/// Largest `|<v_{q_w}, v_0>|` accepted.
pub const ORTHOGONALITY: f64 = 1e-12;

/// Largest condition number of `V` for which the structured path is used.
pub const MAX_CONDITION: f64 = 1e8;

/// The `2N` vectors [`basis`] works in.
pub(super) const BUFFERS: usize = 5;

/// What the rests' recurrence needs of the basis of `K_{q_w}`.
pub(super) struct Basis<'a> {
    /// `v_{q_w - 1}`.
    last: &'a [f64],
    /// `v_{q_w}`.
    next: &'a [f64],
    /// `u_{q_w - 1}`.
    back: &'a [f64],
    /// `||U v_{q_w - 1} - gamma u_{q_w - 1}||`.
    sigma: f64,
}

/// The points, real and imaginary parts apart.
pub(super) struct Points {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Points {
    pub(super) fn new(z: &[Complex64]) -> Self {
        let (re, im) = z.iter().map(|x| (x.re, x.im)).unzip();
        Self { re, im }
    }
}

/// `out = U x`.
fn rotate(z: &Points, x: &[f64], out: &mut [f64]) {
    let n = z.re.len();
    let (xr, xi) = x.split_at(n);
    let (or, oi) = out.split_at_mut(n);
    for k in 0..n {
        or[k] = xr[k] * z.re[k] - xi[k] * z.im[k];
        oi[k] = xr[k] * z.im[k] + xi[k] * z.re[k];
    }
}

/// `x <- U x`.
fn rotate_in_place(z: &Points, x: &mut [f64]) {
    let n = z.re.len();
    let (xr, xi) = x.split_at_mut(n);
    for k in 0..n {
        let (re, im) = (xr[k], xi[k]);
        xr[k] = re * z.re[k] - im * z.im[k];
        xi[k] = re * z.im[k] + im * z.re[k];
    }
}

fn scale(x: &mut [f64], s: f64) {
    for xi in x {
        *xi *= s;
    }
}

/// `x -= c v`.
fn axpy(x: &mut [f64], c: f64, v: &[f64]) {
    for (xi, vi) in x.iter_mut().zip(v) {
        *xi -= c * vi;
    }
}

/// `x / ||x||`, returning the norm.
fn normalize(x: &mut [f64]) -> f64 {
    let norm = dot(x, x).sqrt();
    scale(x, 1.0 / norm);
    norm
}

/// The isometric Arnoldi process on `w` (the weights) to `q_w` vectors in `buffers`
/// ([`BUFFERS`] `x 2N`), each of `starts` projected onto the complement of `K_{q_w}` on the
/// way; `None` where the structured path does not apply (see the module documentation; the
/// starts are then unspecified).
pub(super) fn basis<'a>(
    z: &Points,
    w: impl Iterator<Item = f64>,
    qw: usize,
    buffers: &'a mut [f64],
    starts: &mut [&mut [f64]],
) -> Option<Basis<'a>> {
    let n = z.re.len();
    let rows = 2 * n;
    let (mut v, rest) = buffers.split_at_mut(rows);
    let (mut vn, rest) = rest.split_at_mut(rows);
    let (u, rest) = rest.split_at_mut(rows);
    let (y, rest) = rest.split_at_mut(rows);
    let v0 = &mut rest[..rows];
    // v_0 = u_0 = w / ||w||.
    for (vk, wk) in v.iter_mut().zip(w) {
        *vk = wk;
    }
    v[n..].fill(0.0);
    let norm = normalize(v);
    if !(norm > 0.0 && norm.is_finite()) {
        return None;
    }
    u.copy_from_slice(v);
    v0.copy_from_slice(v);
    // (gamma_k, sigma_k, sigma'_k) per step, for cond(V).
    let mut coef = Vec::with_capacity(qw);
    let mut sigma = 0.0;
    for k in 0..qw {
        for r in starts.iter_mut() {
            let c = dot(r, v);
            axpy(r, c, v);
        }
        rotate(z, v, y);
        let gamma = dot(y, u);
        vn.copy_from_slice(y);
        axpy(vn, gamma, u);
        sigma = normalize(vn);
        if sigma.is_nan() || sigma <= BREAKDOWN {
            return None;
        }
        if k + 1 == qw {
            // u_{q_w} is not needed (nor its normalisation).
            coef.push((gamma, sigma, 1.0));
            break;
        }
        axpy(u, gamma, y);
        let sigma_u = normalize(u);
        if sigma_u.is_nan() || sigma_u <= BREAKDOWN {
            return None;
        }
        coef.push((gamma, sigma, sigma_u));
        std::mem::swap(&mut v, &mut vn);
    }
    let skew = dot(vn, v0).abs();
    let condition = vandermonde_condition(&coef);
    if skew.is_nan() || skew > ORTHOGONALITY || condition.is_nan() || condition > MAX_CONDITION {
        return None;
    }
    Some(Basis {
        last: v,
        next: vn,
        back: u,
        sigma,
    })
}

/// `cond(V)` from the recurrence coefficients `(gamma_k, sigma_k, sigma'_k)`: in the basis,
/// `U v_k` has the coordinates `h_k = gamma_k a_k + sigma_k e_{k+1}` and `u_{k+1}` has
/// `a_{k+1} = (a_k - gamma_k h_k) / sigma'_k` (`a_0 = e_0`); `R_V`'s first column is `e_0`
/// (up to `||w||`) and `R_V[:, i+1] = H R_V[:, i]`.
fn vandermonde_condition(coef: &[(f64, f64, f64)]) -> f64 {
    let qw = coef.len();
    let mut h = Mat::<f64>::zeros(qw, qw);
    let mut a = vec![0.0; qw];
    a[0] = 1.0;
    for (k, &(gamma, sigma, sigma_u)) in coef.iter().enumerate() {
        for i in 0..=k {
            h[(i, k)] = gamma * a[i];
        }
        if k + 1 < qw {
            h[(k + 1, k)] = sigma;
            for i in 0..=k + 1 {
                a[i] = (a[i] - gamma * h[(i, k)]) / sigma_u;
            }
        }
    }
    let mut r = Mat::<f64>::zeros(qw, qw);
    r[(0, 0)] = 1.0;
    for i in 1..qw {
        let next = &h * r.col(i - 1);
        r.col_mut(i).copy_from(&next);
    }
    match r.singular_values() {
        Ok(s) if s.last().is_some_and(|&lo| lo > 0.0) => s[0] / s[qw - 1],
        _ => f64::INFINITY,
    }
}

impl Basis<'_> {
    /// The rests `r_1 .. r_{q-1}` of the sequence `U^i t` into the columns `first + i * stride`
    /// of `out` (`2N` rows), whose column `first` holds `r_0` (the start projected by
    /// [`basis`]); `t` (overwritten) and `y` are `2N` long.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn rests(
        &self,
        z: &Points,
        t: &mut [f64],
        y: &mut [f64],
        mut out: MatMut<'_, f64>,
        first: usize,
        stride: usize,
        q: usize,
    ) {
        for i in 1..q {
            let kappa = self.sigma * dot(self.last, t);
            let (prev, cur) = (first + (i - 1) * stride, first + i * stride);
            rotate(z, slice_mut(out.as_mut().col_mut(prev)), y);
            let c = dot(y, self.back);
            let r = slice_mut(out.as_mut().col_mut(cur));
            for (((ri, yi), ui), ni) in r.iter_mut().zip(y.iter()).zip(self.back).zip(self.next) {
                *ri = yi - c * ui + kappa * ni;
            }
            rotate_in_place(z, t);
        }
    }
}
