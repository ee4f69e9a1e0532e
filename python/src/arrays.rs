//! numpy <-> Rust conversions with the shape checks that make a bad argument an `AvcError`.

use crate::error::avc_msg;
use faer::Mat;
use num_complex::Complex64;
use numpy::ndarray::{Array1, Array2, Array3, ArrayViewD};
use numpy::{Element, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;

/// `x` as a numpy array of `dtype` (`numpy.asarray`: lists, tuples, scalars and other dtypes
/// are converted), read through `f`.
pub fn with_array<'py, T: Element, R>(
    x: &Bound<'py, PyAny>,
    dtype: &str,
    what: &str,
    f: impl FnOnce(ArrayViewD<'_, T>) -> PyResult<R>,
) -> PyResult<R> {
    let np = x.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (x, dtype))
        .map_err(|e| avc_msg(format!("{what}: not a {dtype} array: {e}")))?;
    let a = a
        .downcast::<PyArrayDyn<T>>()
        .map_err(|e| avc_msg(format!("{what}: not a {dtype} array: {e}")))?;
    let r = a
        .try_readonly()
        .map_err(|e| avc_msg(format!("{what}: {e}")))?;
    f(r.as_array())
}

/// A real 1-D array (a scalar is one element).
pub fn vector(x: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    with_array::<f64, _>(x, "float64", what, |a| match a.ndim() {
        0 | 1 => Ok(a.iter().copied().collect()),
        n => Err(avc_msg(format!(
            "{what}: expected a 1-D array, found {n} dimensions"
        ))),
    })
}

/// Columns of a time-series array of shape `(n,)` (one channel) or `(n, k)`: `k` vectors of `n`.
pub fn columns(x: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Vec<f64>>> {
    with_array::<f64, _>(x, "float64", what, |a| match a.ndim() {
        1 => Ok(vec![a.iter().copied().collect()]),
        2 => Ok((0..a.shape()[1])
            .map(|j| (0..a.shape()[0]).map(|i| a[[i, j]]).collect())
            .collect()),
        n => Err(avc_msg(format!(
            "{what}: expected shape (samples,) or (samples, channels), found {n} dimensions"
        ))),
    })
}

/// A real matrix (2-D array; `rows`/`cols` checked when given).
pub fn matrix(x: &Bound<'_, PyAny>, what: &str) -> PyResult<Mat<f64>> {
    with_array::<f64, _>(x, "float64", what, |a| {
        if a.ndim() != 2 {
            return Err(avc_msg(format!(
                "{what}: expected a 2-D array, found {} dimensions",
                a.ndim()
            )));
        }
        Ok(Mat::from_fn(a.shape()[0], a.shape()[1], |i, j| a[[i, j]]))
    })
}

/// One `p x m` matrix per line from an array of shape `(lines, p, m)` (`(lines,)`: p = m = 1).
pub fn per_line<T: Element + Copy>(
    x: &Bound<'_, PyAny>,
    dtype: &str,
    what: &str,
) -> PyResult<Vec<Mat<T>>> {
    with_array::<T, _>(x, dtype, what, |a| match a.ndim() {
        1 => Ok(a.iter().map(|&v| Mat::from_fn(1, 1, |_, _| v)).collect()),
        3 => {
            let (l, p, m) = (a.shape()[0], a.shape()[1], a.shape()[2]);
            Ok((0..l)
                .map(|k| Mat::from_fn(p, m, |i, j| a[[k, i, j]]))
                .collect())
        }
        n => Err(avc_msg(format!(
            "{what}: expected shape (lines, outputs, inputs), found {n} dimensions"
        ))),
    })
}

/// `(lines, p, m)` numpy array of per-line matrices.
pub fn lines_to_py<'py, T: Element + Copy>(
    py: Python<'py>,
    m: &[Mat<T>],
) -> Bound<'py, PyArray3<T>> {
    let (p, q) = m.first().map_or((0, 0), |x| (x.nrows(), x.ncols()));
    Array3::from_shape_fn((m.len(), p, q), |(k, i, j)| m[k][(i, j)]).into_pyarray(py)
}

/// A faer matrix as a 2-D numpy array.
pub fn mat_to_py<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A slice as a 1-D numpy array.
pub fn vec_to_py<'py, T: Element + Copy>(py: Python<'py>, v: &[T]) -> Bound<'py, PyArray1<T>> {
    Array1::from_vec(v.to_vec()).into_pyarray(py)
}

/// Complex numbers as a 1-D numpy array.
pub fn complex_to_py<'py>(py: Python<'py>, v: &[Complex64]) -> Bound<'py, PyArray1<Complex64>> {
    vec_to_py(py, v)
}

/// Channel names: the given ones, or `<prefix><k>`.
pub fn names(given: Option<Vec<String>>, prefix: &str, count: usize) -> Vec<String> {
    given.unwrap_or_else(|| (0..count).map(|k| format!("{prefix}{k}")).collect())
}
