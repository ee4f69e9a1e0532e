//! Shared test fixtures: the reference subset in `tests/data/control_core_reference.json`
//! and the paper's augmented system (eq. 6) built from it.
#![allow(dead_code)] // each integration test uses a different part of the fixtures

use faer::Mat;
use num_complex::Complex64;
use serde_json::Value;

pub fn reference() -> Value {
    let text = include_str!("../../data/control_core_reference.json");
    serde_json::from_str(text).expect("reference JSON parses")
}

pub fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

pub fn mat_of(v: &Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(vec_of).collect();
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

pub fn complex_of(v: &Value) -> Vec<Complex64> {
    let re = vec_of(&v["re"]);
    let im = vec_of(&v["im"]);
    re.into_iter()
        .zip(im)
        .map(|(r, i)| Complex64::new(r, i))
        .collect()
}

/// The augmented system of the paper's eq. (6) for `x(k+1) = A x + B u`, `y = C x` and
/// `Gamma(q^-1) = 1 + sum alpha_i q^-i` (`gamma = [1, alpha_1, ..., alpha_nw]`):
/// `X = [x_f; y(k-1); ...; y(k-nw)]`.
pub struct Augmented {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
}

pub fn augmented(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, gamma: &[f64]) -> Augmented {
    let n = a.nrows();
    let m = b.ncols();
    let p = c.nrows();
    let nw = gamma.len() - 1;
    let na = n + p * nw;
    let mut aa = Mat::<f64>::zeros(na, na);
    let mut ca = Mat::<f64>::zeros(p, na);
    for i in 0..n {
        for j in 0..n {
            aa[(i, j)] = a[(i, j)];
        }
    }
    for r in 0..p {
        for j in 0..n {
            aa[(n + r, j)] = c[(r, j)];
            ca[(r, j)] = c[(r, j)];
        }
        for (l, alpha) in gamma[1..].iter().enumerate() {
            aa[(n + r, n + l * p + r)] = -alpha;
            ca[(r, n + l * p + r)] = -alpha;
        }
    }
    for l in 1..nw {
        for r in 0..p {
            aa[(n + l * p + r, n + (l - 1) * p + r)] = 1.0;
        }
    }
    let mut ba = Mat::<f64>::zeros(na, m);
    for i in 0..n {
        for j in 0..m {
            ba[(i, j)] = b[(i, j)];
        }
    }
    Augmented {
        a: aa,
        b: ba,
        c: ca,
    }
}

/// The paper's design model (Appendix A, ZOH at 500 us) augmented with the named internal model.
pub fn paper_augmented(reference: &Value, internal_model: &str) -> Augmented {
    let model = &reference["model"];
    augmented(
        &mat_of(&model["Ad"]),
        &mat_of(&model["Bd"]),
        &mat_of(&model["Cd"]),
        &vec_of(&reference["gamma"][internal_model]),
    )
}

/// `||X - Y||_F / ||Y||_F`.
pub fn rel_err(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    (x - y).norm_l2() / y.norm_l2()
}

/// Largest distance between two eigenvalue sets, matched greedily (each reference value to the
/// nearest unused computed one).
pub fn eig_distance(computed: &[Complex64], reference: &[Complex64]) -> f64 {
    assert_eq!(computed.len(), reference.len());
    let mut used = vec![false; computed.len()];
    let mut worst = 0.0f64;
    for r in reference {
        let (idx, d) = computed
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, c)| (i, (c - r).norm()))
            .min_by(|x, y| x.1.partial_cmp(&y.1).unwrap())
            .unwrap();
        used[idx] = true;
        worst = worst.max(d);
    }
    worst
}
