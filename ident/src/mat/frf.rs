//! An [`Frf`] as MAT variables, in MATLAB's conventions: `freq_hz` (n x 1), `H` (n x p x m
//! complex, `H(k, i, j)` the response of output `i` to input `j` at line `k`), `coherence`
//! and `std` (n x p x m real, when the FRF has them), `outputs` (1 x p) and `inputs` (1 x m)
//! cell arrays of names. [`frf_to_mat`] and [`frf_from_mat`] are inverses.

use super::{MatFile, MatValue};
use crate::frf::Frf;
use faer::Mat;
use num_complex::Complex64;

/// `n x p x m` column-major values of one real quantity per line.
fn stack(lines: &[Mat<f64>], n: usize, p: usize, m: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(n * p * m);
    for j in 0..m {
        for i in 0..p {
            v.extend(lines.iter().map(|x| x[(i, j)]));
        }
    }
    v
}

/// The MAT variables of `frf` (see the module documentation).
pub fn frf_to_mat(frf: &Frf) -> MatFile {
    let (n, p, m) = (frf.nfreqs(), frf.noutputs(), frf.ninputs());
    let dims = vec![n, p, m];
    let part = |f: fn(&Complex64) -> f64| {
        let parts: Vec<Mat<f64>> = frf
            .h()
            .iter()
            .map(|h| Mat::from_fn(p, m, |i, j| f(&h[(i, j)])))
            .collect();
        stack(&parts, n, p, m)
    };
    let mut variables = vec![
        (
            "freq_hz".to_string(),
            MatValue::real(vec![n, 1], frf.freqs_hz().to_vec()),
        ),
        (
            "H".to_string(),
            MatValue::Numeric {
                class: super::NumericClass::Double,
                dims: dims.clone(),
                re: part(|z| z.re),
                im: Some(part(|z| z.im)),
            },
        ),
    ];
    if let Some(c) = frf.coherence() {
        variables.push((
            "coherence".into(),
            MatValue::real(dims.clone(), stack(c, n, p, m)),
        ));
    }
    if let Some(s) = frf.std() {
        variables.push(("std".into(), MatValue::real(dims, stack(s, n, p, m))));
    }
    variables.push(("outputs".into(), MatValue::names(frf.outputs())));
    variables.push(("inputs".into(), MatValue::names(frf.inputs())));
    MatFile { variables }
}

/// Whether the file holds an FRF (`freq_hz` and `H`).
pub fn holds_frf(f: &MatFile) -> bool {
    f.get("freq_hz").is_some() && f.get("H").is_some()
}

/// A numeric array's dimensions padded with trailing ones to three, its real and imaginary parts.
type Cube<'a> = ([usize; 3], &'a [f64], Option<&'a [f64]>);

fn cube<'a>(f: &'a MatFile, name: &str) -> Result<Cube<'a>, String> {
    match f.get(name) {
        Some(MatValue::Numeric { dims, re, im, .. }) if dims.len() <= 3 => {
            let d = |k: usize| dims.get(k).copied().unwrap_or(1);
            Ok(([d(0), d(1), d(2)], re, im.as_deref()))
        }
        Some(_) => Err(format!(
            "`{name}` is not a numeric array of at most 3 dimensions"
        )),
        None => Err(format!("no variable `{name}`")),
    }
}

fn name_list(f: &MatFile, name: &str, len: usize) -> Result<Vec<String>, String> {
    let bad = || format!("`{name}` is not a cell array of {len} names");
    match f.get(name) {
        Some(MatValue::Cell { items, .. }) if items.len() == len => items
            .iter()
            .map(|v| v.as_text().map(str::to_string).ok_or_else(bad))
            .collect(),
        _ => Err(bad()),
    }
}

/// The FRF of a file written by [`frf_to_mat`] (or by MATLAB in the same layout).
pub fn frf_from_mat(f: &MatFile) -> Result<Frf, String> {
    let ([n, one, _], freqs, _) = cube(f, "freq_hz")?;
    let freqs = if one == 1 || n == 1 {
        freqs.to_vec()
    } else {
        return Err("`freq_hz` is not a vector".into());
    };
    let ([nh, p, m], re, im) = cube(f, "H")?;
    if nh != freqs.len() {
        return Err(format!("`H` has {nh} lines, `freq_hz` {}", freqs.len()));
    }
    let at = |k: usize, i: usize, j: usize| k + nh * (i + p * j);
    let h = (0..nh)
        .map(|k| {
            Mat::from_fn(p, m, |i, j| {
                Complex64::new(re[at(k, i, j)], im.map_or(0.0, |im| im[at(k, i, j)]))
            })
        })
        .collect();
    let lines = |name: &str| -> Result<Option<Vec<Mat<f64>>>, String> {
        if f.get(name).is_none() {
            return Ok(None);
        }
        let (d, v, _) = cube(f, name)?;
        if d != [nh, p, m] {
            return Err(format!("`{name}` is {d:?}, `H` is {:?}", [nh, p, m]));
        }
        Ok(Some(
            (0..nh)
                .map(|k| Mat::from_fn(p, m, |i, j| v[at(k, i, j)]))
                .collect(),
        ))
    };
    let frf = Frf::new(
        freqs,
        name_list(f, "outputs", p)?,
        name_list(f, "inputs", m)?,
        h,
        lines("coherence")?,
    )
    .map_err(|e| e.to_string())?;
    match lines("std")? {
        Some(s) => frf.with_std(s).map_err(|e| e.to_string()),
        None => Ok(frf),
    }
}
