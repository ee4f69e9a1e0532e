//! FRFs and time records: `avc.frf` (Welch H1/H2 or LPM, as `avc frf`), `avc.read_frf`,
//! `avc.write_frf`, `avc.read_record` and the `avc.Frf` result.

use crate::arrays::{columns, lines_to_py, names, per_line, vec_to_py, vector};
use crate::error::{avc_msg, OrAvc};
use avc_ident::band::Band;
use avc_ident::frf::Frf;
use avc_ident::import::{self, Format, RecordOptions};
use avc_ident::lpm::{estimate_frf_lpm, LpmConfig, DEFAULT_DEGREE};
use avc_ident::record::TimeRecord;
use avc_ident::spectral::{estimate_frf, Detrend, Estimator, Overlap, WelchConfig};
use avc_ident::table::Delimiter;
use avc_ident::window::Window;
use faer::Mat;
use num_complex::Complex64;
use numpy::{PyArray1, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// An estimated or read FRF: ``f`` (lines,) Hz, ``h`` (lines, outputs, inputs) complex,
/// ``coherence`` (same shape, or None), ``std`` (the standard deviation of every complex
/// estimate, or None), ``outputs`` and ``inputs`` (channel names).
#[pyclass(module = "avc", name = "Frf", frozen)]
pub struct PyFrf {
    pub frf: Frf,
    /// Welch averages (None for the LPM and for a file).
    #[pyo3(get)]
    averages: Option<usize>,
    /// Line spacing in Hz (None for a file).
    #[pyo3(get)]
    df: Option<f64>,
}

#[pymethods]
impl PyFrf {
    /// Frequencies in Hz, shape (lines,).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.frf.freqs_hz())
    }
    /// The FRF, complex, shape (lines, outputs, inputs).
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<Complex64>> {
        lines_to_py(py, self.frf.h())
    }
    /// Ordinary coherence per pair, shape (lines, outputs, inputs), or None (LPM).
    #[getter]
    fn coherence<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray3<f64>>> {
        self.frf.coherence().map(|c| lines_to_py(py, c))
    }
    /// Standard deviation of every complex estimate, shape (lines, outputs, inputs), or None.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray3<f64>>> {
        self.frf.std().map(|c| lines_to_py(py, c))
    }
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.frf.outputs().to_vec()
    }
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.frf.inputs().to_vec()
    }
    /// Write the FRF CSV (ARCHITECTURE.md "FRF CSV"), atomically.
    #[pyo3(signature = (path, comments=Vec::new()))]
    fn save(&self, path: PathBuf, comments: Vec<String>) -> PyResult<()> {
        let c: Vec<&str> = comments.iter().map(String::as_str).collect();
        avc_ident::frf::write_frf(&self.frf, &path, &c).or_avc("")
    }
    fn __repr__(&self) -> String {
        let f = self.frf.freqs_hz();
        format!(
            "Frf({} x {}, {} lines, {} .. {} Hz)",
            self.frf.noutputs(),
            self.frf.ninputs(),
            f.len(),
            f.first().copied().unwrap_or(f64::NAN),
            f.last().copied().unwrap_or(f64::NAN)
        )
    }
}

fn parse<T: std::str::FromStr>(s: &str, what: &str) -> PyResult<T>
where
    T::Err: std::fmt::Display,
{
    s.parse::<T>().map_err(|e| avc_msg(format!("{what}: {e}")))
}

/// A time record of the excitations `u` (n, m) and responses `y` (n, p) at `fs` Hz.
fn record(
    u: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    fs: f64,
    inputs: &[String],
    outputs: &[String],
) -> PyResult<TimeRecord> {
    if inputs.len() != u.len() || outputs.len() != y.len() {
        return Err(avc_msg(format!(
            "{} input names for {} columns of u, {} output names for {} columns of y",
            inputs.len(),
            u.len(),
            outputs.len(),
            y.len()
        )));
    }
    let names: Vec<String> = inputs.iter().chain(outputs).cloned().collect();
    TimeRecord::new(fs, 0.0, names, u.into_iter().chain(y).collect()).or_avc("")
}

/// Estimate the FRF from the excitations ``u`` to the responses ``y`` (``avc frf``).
///
/// Welch (``estimator="h1"`` or ``"h2"``): one-sided density spectra with scipy ``csd``
/// conventions (``window`` periodic Hann by default, ``nperseg`` samples per segment,
/// ``noverlap`` samples of overlap, default ``nperseg // 2``, ``detrend`` per segment), H1 =
/// S_yu S_uu^-1, the ordinary coherence and the standard deviation of H1 (Bendat & Piersol).
/// ``estimator="lpm"``: the Local Polynomial Method (Pintelon et al. 2010) on the DFT of the
/// whole record, every line, no window, the leakage removed, with ``.std``; the Welch settings
/// do not apply (``lpm_degree``, ``lpm_half_width`` do).
///
/// Args:
///     u: excitations, shape (samples,) or (samples, inputs).
///     y: responses, shape (samples,) or (samples, outputs).
///     fs: sample rate in Hz.
///     fmin, fmax: keep the lines in [fmin, fmax] Hz.
///     inputs, outputs: channel names (default u0.., y0..).
///
/// Returns:
///     Frf with .f (lines,), .h (lines, outputs, inputs), .coherence, .std.
///
/// Example::
///
///     import numpy as np, avc
///     rng = np.random.default_rng(1)
///     u = rng.standard_normal(8192)
///     y = np.convolve(u, [0.5, 0.3, 0.1])[:8192]
///     est = avc.frf(u, y, fs=1000.0, nperseg=1024)
///     est.h.shape   # (513, 1, 1)
#[pyfunction]
#[pyo3(signature = (u, y, fs, nperseg=16384, noverlap=None, window="hann", detrend="constant",
    estimator="h1", fmin=None, fmax=None, inputs=None, outputs=None, lpm_degree=DEFAULT_DEGREE,
    lpm_half_width=None))]
#[allow(clippy::too_many_arguments)]
fn frf(
    py: Python<'_>,
    u: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    fs: f64,
    nperseg: usize,
    noverlap: Option<usize>,
    window: &str,
    detrend: &str,
    estimator: &str,
    fmin: Option<f64>,
    fmax: Option<f64>,
    inputs: Option<Vec<String>>,
    outputs: Option<Vec<String>>,
    lpm_degree: usize,
    lpm_half_width: Option<usize>,
) -> PyResult<PyFrf> {
    let band = Band::from_limits(fmin, fmax).or_avc("fmin/fmax")?;
    let u = columns(u, "u")?;
    let y = columns(y, "y")?;
    let inputs = names(inputs, "u", u.len());
    let outputs = names(outputs, "y", y.len());
    let rec = record(u, y, fs, &inputs, &outputs)?;
    let exc: Vec<&str> = inputs.iter().map(String::as_str).collect();
    let resp: Vec<&str> = outputs.iter().map(String::as_str).collect();
    if estimator.eq_ignore_ascii_case("lpm") {
        let config = LpmConfig {
            degree: lpm_degree,
            half_width: lpm_half_width,
        };
        let est = py
            .allow_threads(|| estimate_frf_lpm(&rec, &exc, &resp, &config, band))
            .or_avc("")?;
        return Ok(PyFrf {
            frf: est.frf,
            averages: None,
            df: Some(est.df_hz),
        });
    }
    let estimator: Estimator = parse(estimator, "estimator")?;
    let config = WelchConfig {
        nperseg,
        overlap: Overlap::Samples(noverlap.unwrap_or(nperseg / 2)),
        window: parse::<Window>(window, "window")?,
        detrend: parse::<Detrend>(detrend, "detrend")?,
    };
    let est = py
        .allow_threads(|| estimate_frf(&rec, &exc, &resp, &config, estimator, band))
        .or_avc("")?;
    let frf = est.frf.with_std(est.std).or_avc("")?;
    Ok(PyFrf {
        frf,
        averages: Some(est.averages),
        df: Some(est.df_hz),
    })
}

/// Read an FRF file (CSV, UFF58 ``.uff``/``.unv``; ``format`` "auto" by extension, "csv" or
/// "uff") as ``(f, h, coherence)``: (lines,) Hz, (lines, outputs, inputs) complex, and the
/// coherence of the same shape or None. ``read_frf(path, full=True)`` returns the ``Frf``
/// (channel names, ``.std``).
///
/// Example::
///
///     f, h, coh = avc.read_frf("datasets/rig/plant_frf.csv")
#[pyfunction]
#[pyo3(signature = (path, format="auto", full=false))]
fn read_frf(py: Python<'_>, path: PathBuf, format: &str, full: bool) -> PyResult<PyObject> {
    let format: Format = parse(format, "format")?;
    let frf = py
        .allow_threads(|| import::read_frf(&path, format, Delimiter::Auto))
        .or_avc("")?;
    let frf = PyFrf {
        frf,
        averages: None,
        df: None,
    };
    if full {
        return Ok(Py::new(py, frf)?.into_any());
    }
    let t = (frf.f(py), frf.h(py), frf.coherence(py));
    Ok(t.into_pyobject(py)?.into_any().unbind())
}

/// Build an ``Frf`` from arrays (the same checks as a file: increasing frequencies, finite
/// values, valid unique names).
pub fn frf_from_arrays(
    f: &Bound<'_, PyAny>,
    h: &Bound<'_, PyAny>,
    coherence: Option<&Bound<'_, PyAny>>,
    std: Option<&Bound<'_, PyAny>>,
    outputs: Option<Vec<String>>,
    inputs: Option<Vec<String>>,
) -> PyResult<Frf> {
    let f = vector(f, "f")?;
    let h: Vec<Mat<Complex64>> = per_line(h, "complex128", "h")?;
    let (p, m) = h.first().map_or((0, 0), |x| (x.nrows(), x.ncols()));
    if h.len() != f.len() {
        return Err(avc_msg(format!(
            "h has {} lines, f has {}",
            h.len(),
            f.len()
        )));
    }
    let coherence = coherence
        .filter(|c| !c.is_none())
        .map(|c| per_line::<f64>(c, "float64", "coherence"))
        .transpose()?;
    let frf = Frf::new(
        f,
        names(outputs, "y", p),
        names(inputs, "u", m),
        h,
        coherence,
    )
    .or_avc("")?;
    match std.filter(|s| !s.is_none()) {
        Some(s) => frf
            .with_std(per_line::<f64>(s, "float64", "std")?)
            .or_avc(""),
        None => Ok(frf),
    }
}

/// Write an FRF CSV (ARCHITECTURE.md "FRF CSV": ``<y>/<u>.re``, ``.im``, ``.coh``, ``.std``),
/// atomically. ``h`` has shape (lines, outputs, inputs) (or (lines,) for one pair).
///
/// Example::
///
///     avc.write_frf("frf.csv", f, h, coh, outputs=["ldv"], inputs=["shaker"])
#[pyfunction]
#[pyo3(signature = (path, f, h, coherence=None, outputs=None, inputs=None, std=None, comments=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn write_frf(
    path: PathBuf,
    f: &Bound<'_, PyAny>,
    h: &Bound<'_, PyAny>,
    coherence: Option<&Bound<'_, PyAny>>,
    outputs: Option<Vec<String>>,
    inputs: Option<Vec<String>>,
    std: Option<&Bound<'_, PyAny>>,
    comments: Vec<String>,
) -> PyResult<()> {
    let frf = frf_from_arrays(f, h, coherence, std, outputs, inputs)?;
    let c: Vec<&str> = comments.iter().map(String::as_str).collect();
    avc_ident::frf::write_frf(&frf, &path, &c).or_avc("")
}

/// Read a time record (CSV with ``time_s`` or ``k`` + ``# fs_hz=``, UFF58 type 1, MAT v5
/// dSPACE struct or numeric matrix; ``format`` "auto" by extension, "csv", "uff" or "mat") as
/// ``(fs, channels)``: the sample rate in Hz and a dict name -> 1-D array, in file order.
/// ``variable``, ``time_column`` (1-based) and ``fs`` are those of ``avc frf`` for MAT files.
///
/// Example::
///
///     fs, ch = avc.read_record("datasets/rig/plant_record.csv")
///     ch["ldv"][:3]
#[pyfunction]
#[pyo3(signature = (path, format="auto", variable=None, time_column=None, fs=None))]
fn read_record<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: &str,
    variable: Option<String>,
    time_column: Option<usize>,
    fs: Option<f64>,
) -> PyResult<(f64, Bound<'py, PyDict>)> {
    let format: Format = parse(format, "format")?;
    let opts = RecordOptions {
        variable,
        time_column,
        fs_hz: fs,
        ..RecordOptions::default()
    };
    let rec = py
        .allow_threads(|| import::read_record(&path, format, &opts))
        .or_avc("")?;
    Ok((rec.fs_hz(), record_dict(py, &rec)?))
}

/// A time record's channels as a dict name -> 1-D array.
pub fn record_dict<'py>(py: Python<'py>, rec: &TimeRecord) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, data) in rec.names().iter().zip(rec.channels()) {
        d.set_item(name, vec_to_py(py, data))?;
    }
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFrf>()?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(read_frf, m)?)?;
    m.add_function(wrap_pyfunction!(write_frf, m)?)?;
    m.add_function(wrap_pyfunction!(read_record, m)?)?;
    Ok(())
}
