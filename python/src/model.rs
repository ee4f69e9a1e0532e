//! Models: `avc.identify` (as `avc identify`), `avc.load_model` and the `avc.Model` class.

use crate::arrays::{lines_to_py, mat_to_py, matrix, names, vec_to_py, vector};
use crate::error::{avc_msg, OrAvc};
use crate::spectra::frf_from_arrays;
use avc_ident::band::Band;
use avc_ident::identify::{coherence_weights, identify as identify_frf, std_weights, Target};
use avc_ident::lti::{Domain, StateSpace};
use avc_ident::model_io::{model_to_json, read_model, write_model};
use avc_ident::refine::{refine as refine_ml, RefineOptions};
use avc_ident::subspace::fit::fit_report;
use avc_ident::subspace::order::DEFAULT_REL_TOL;
use avc_ident::subspace::{Feedthrough, Options, Order, Stability};
use num_complex::Complex64;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A state-space model ``x' = A x + B u, y = C x + D u`` (continuous, ``ts`` None) or
/// ``x(k+1) = A x(k) + B u(k)`` (discrete, ``ts`` seconds), with channel names: the project's
/// model JSON (``save``, ``avc.load_model``).
///
/// ``Model(a, b, c, d, ts=None, inputs=None, outputs=None)`` builds one from arrays.
#[pyclass(module = "avc", name = "Model", frozen)]
#[derive(Clone)]
pub struct PyModel {
    pub sys: StateSpace,
    /// Singular values of the subspace step relative to the first (identified models only).
    singular_values: Option<Vec<f64>>,
    /// Relative FRF error on the identification data, overall (identified models only).
    #[pyo3(get)]
    fit: Option<f64>,
}

impl PyModel {
    pub fn new(sys: StateSpace) -> Self {
        PyModel {
            sys,
            singular_values: None,
            fit: None,
        }
    }
}

/// A model argument: a ``Model`` or the path of a model JSON.
pub fn model_arg(x: &Bound<'_, PyAny>, what: &str) -> PyResult<StateSpace> {
    if let Ok(m) = x.downcast::<PyModel>() {
        return Ok(m.get().sys.clone());
    }
    let path: PathBuf = x.extract().map_err(|_| {
        avc_msg(format!(
            "{what}: expected an avc.Model or a model JSON path"
        ))
    })?;
    read_model(&path).or_avc("")
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (a, b, c, d, ts=None, inputs=None, outputs=None))]
    fn py_new(
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
        c: &Bound<'_, PyAny>,
        d: &Bound<'_, PyAny>,
        ts: Option<f64>,
        inputs: Option<Vec<String>>,
        outputs: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let (a, b, c, d) = (
            matrix(a, "a")?,
            matrix(b, "b")?,
            matrix(c, "c")?,
            matrix(d, "d")?,
        );
        let domain = match ts {
            None => Domain::Continuous,
            Some(ts) => Domain::Discrete { ts },
        };
        let (m, p) = (b.ncols(), c.nrows());
        let sys = StateSpace::new(
            domain,
            a,
            b,
            c,
            d,
            names(inputs, "u", m),
            names(outputs, "y", p),
        )
        .or_avc("")?;
        Ok(Self::new(sys))
    }
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, self.sys.a())
    }
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, self.sys.b())
    }
    #[getter]
    fn c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, self.sys.c())
    }
    #[getter]
    fn d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, self.sys.d())
    }
    /// Sample time in seconds, None for a continuous model.
    #[getter]
    fn ts(&self) -> Option<f64> {
        self.sys.ts()
    }
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.sys.inputs().to_vec()
    }
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.sys.outputs().to_vec()
    }
    /// Singular values of the subspace step relative to sigma_1 (identified models), or None.
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.singular_values.as_deref().map(|s| vec_to_py(py, s))
    }
    /// The poles (continuous s or discrete z), complex.
    fn poles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        Ok(vec_to_py(py, &self.sys.poles().or_avc("")?))
    }
    /// The modes as rows ``(frequency Hz, damping ratio)`` by increasing frequency: one row per
    /// complex pair and per real pole (damping +1 stable, -1 unstable); discrete poles mapped
    /// through ``s = ln(z) / ts``.
    ///
    /// Example::
    ///
    ///     for f_hz, zeta in model.modes():
    ///         print(f"{f_hz:8.3f} Hz  {100 * zeta:.3f} %")
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let modes = self.sys.modes().or_avc("")?;
        Ok(Array2::from_shape_fn((modes.len(), 2), |(i, j)| {
            if j == 0 {
                modes[i].freq_hz
            } else {
                modes[i].zeta
            }
        })
        .into_pyarray(py))
    }
    /// The frequency response at ``f`` Hz, complex, shape (lines, outputs, inputs).
    fn freqresp<'py>(
        &self,
        py: Python<'py>,
        f: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<Complex64>>> {
        let f = vector(f, "f")?;
        let h = py.allow_threads(|| self.sys.freqresp(&f)).or_avc("")?;
        Ok(lines_to_py(py, &h))
    }
    /// Write the model JSON (ARCHITECTURE.md "Model JSON"), atomically.
    #[pyo3(signature = (path, description=None))]
    fn save(&self, path: PathBuf, description: Option<&str>) -> PyResult<()> {
        write_model(&self.sys, &path, description).or_avc("")
    }
    /// The model JSON as a string.
    fn to_json(&self) -> String {
        model_to_json(&self.sys, None)
    }
    fn __repr__(&self) -> String {
        format!(
            "Model({} states, {} inputs {:?}, {} outputs {:?}, {})",
            self.sys.nstates(),
            self.sys.ninputs(),
            self.sys.inputs(),
            self.sys.noutputs(),
            self.sys.outputs(),
            match self.sys.ts() {
                None => "continuous".to_string(),
                Some(ts) => format!("discrete, ts = {ts} s"),
            }
        )
    }
}

/// Read a model JSON (``avc identify``'s output, ``datasets/appendix_a/plant.json``).
#[pyfunction]
fn load_model(path: PathBuf) -> PyResult<PyModel> {
    Ok(PyModel::new(read_model(&path).or_avc("")?))
}

fn order(x: &Bound<'_, PyAny>) -> PyResult<Order> {
    if let Ok(n) = x.extract::<usize>() {
        return Ok(Order::Fixed(n));
    }
    match x.extract::<String>() {
        Ok(s) if s == "auto" => Ok(Order::Auto {
            rel_tol: DEFAULT_REL_TOL,
        }),
        _ => Err(avc_msg(format!(
            "order: expected a positive integer or `auto`, found `{x}`"
        ))),
    }
}

/// Identify a state-space model from an FRF (``avc identify``): the McKelvey–Akcay–Ljung
/// frequency-domain subspace method (continuous through the bilinear map, or discrete with
/// ``ts``), real modal form, optionally refined by frequency-domain maximum likelihood.
///
/// Args:
///     f: frequencies in Hz (lines,); h: the FRF (lines, outputs, inputs) complex.
///     order: the model order, or "auto" (largest singular-value gap).
///     domain: "continuous" or "discrete" (needs ts).
///     fmin, fmax: the band used, Hz.
///     q: block rows; alpha: bilinear scaling rad/s; d_zero: fix D = 0.
///     stable: "reflect" (mirror unstable poles), "shift" or "none".
///     weight: "none", "coherence" (needs coherence) or "std" (needs std).
///     refine: None or "ml"; exp_decay: 1/s of an exponential window to remove.
///     inputs, outputs: channel names of the model (default u0.., y0..).
///
/// Returns:
///     Model (``.fit`` the relative FRF error, ``.singular_values``).
///
/// Example::
///
///     f, h, coh = avc.read_frf("datasets/rig/plant_frf.csv")
///     plant = avc.identify(f, h, 6, fmin=1.0, fmax=250.0, d_zero=True,
///                          inputs=["piezo1", "piezo2", "shaker"], outputs=["ldv"])
///     plant.modes()   # rows (Hz, damping ratio): 16.1, 77.1, 209.6 Hz
#[pyfunction]
#[pyo3(signature = (f, h, order, domain="continuous", ts=None, fmin=None, fmax=None, q=None,
    alpha=None, d_zero=false, stable="reflect", weight="none", coherence=None, std=None,
    refine=None, exp_decay=None, inputs=None, outputs=None))]
#[allow(clippy::too_many_arguments)]
fn identify(
    py: Python<'_>,
    f: &Bound<'_, PyAny>,
    h: &Bound<'_, PyAny>,
    order: &Bound<'_, PyAny>,
    domain: &str,
    ts: Option<f64>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    q: Option<usize>,
    alpha: Option<f64>,
    d_zero: bool,
    stable: &str,
    weight: &str,
    coherence: Option<&Bound<'_, PyAny>>,
    std: Option<&Bound<'_, PyAny>>,
    refine: Option<&str>,
    exp_decay: Option<f64>,
    inputs: Option<Vec<String>>,
    outputs: Option<Vec<String>>,
) -> PyResult<PyModel> {
    let band = Band::from_limits(fmin, fmax).or_avc("fmin/fmax")?;
    let frf = frf_from_arrays(f, h, coherence, std, outputs, inputs)?
        .band(band)
        .or_avc("")?;
    let target = match (domain, ts) {
        ("continuous", None) => Target::Continuous { alpha },
        ("continuous", Some(_)) => return Err(avc_msg("ts is only for domain=\"discrete\"")),
        ("discrete", None) => return Err(avc_msg("domain=\"discrete\" needs ts")),
        ("discrete", Some(_)) if alpha.is_some() => {
            return Err(avc_msg("alpha is only for domain=\"continuous\""))
        }
        ("discrete", Some(ts)) => Target::Discrete { ts },
        (other, _) => {
            return Err(avc_msg(format!(
                "domain: expected \"continuous\" or \"discrete\", found `{other}`"
            )))
        }
    };
    let options = Options {
        order: self::order(order)?,
        q,
        feedthrough: if d_zero {
            Feedthrough::Zero
        } else {
            Feedthrough::Estimate
        },
        stability: match stable {
            "reflect" => Stability::Reflect,
            "shift" => Stability::Shift,
            "none" => Stability::None,
            other => {
                return Err(avc_msg(format!(
                    "stable: expected reflect, shift or none, found `{other}`"
                )))
            }
        },
    };
    let weights = match weight {
        "none" => None,
        "coherence" => Some(
            coherence_weights(&frf)
                .ok_or_else(|| avc_msg("weight=\"coherence\": no coherence given"))?,
        ),
        "std" => Some(std_weights(&frf).or_avc("weight=\"std\"")?),
        other => {
            return Err(avc_msg(format!(
                "weight: expected none, coherence or std, found `{other}`"
            )))
        }
    };
    let ml = match refine {
        None => false,
        Some("ml") => true,
        Some(other) => {
            return Err(avc_msg(format!(
                "refine: expected None or \"ml\", found `{other}`"
            )))
        }
    };
    if let Some(rate) = exp_decay {
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(avc_msg(format!(
                "exp_decay must be finite and >= 0, found {rate}"
            )));
        }
    }
    py.allow_threads(|| {
        let found = identify_frf(&frf, target, &options, weights.as_deref()).or_avc("")?;
        let mut model = found.model;
        if ml {
            let std = (weight == "std").then(|| frf.std()).flatten();
            let options = RefineOptions {
                estimate_d: !d_zero,
                ..RefineOptions::default()
            };
            model = refine_ml(&model, frf.freqs_hz(), frf.h(), std, &options)
                .or_avc("refine=\"ml\"")?
                .model;
        }
        if let Some(rate) = exp_decay {
            model = model.shifted(rate).or_avc("")?;
        }
        let fit = if ml || exp_decay.is_some() {
            fit_report(&model, frf.freqs_hz(), frf.h()).or_avc("")?
        } else {
            found.fit
        };
        let s1 = found.id.singular_values.first().copied().unwrap_or(1.0);
        Ok(PyModel {
            sys: model,
            singular_values: Some(found.id.singular_values.iter().map(|s| s / s1).collect()),
            fit: Some(fit.overall),
        })
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(load_model, m)?)?;
    Ok(())
}
