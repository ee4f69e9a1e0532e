//! The repetitive MPC: `avc.design` (as `avc design`), `avc.load_design`, the `avc.Design` and
//! its real-time `avc.Controller` (the Rust `RepetitiveMpc::step`, allocation-free).

use crate::arrays::{complex_to_py, mat_to_py, vec_to_py};
use crate::error::{avc_msg, OrAvc};
use crate::model::{model_arg, PyModel};
use avc_control::controller::Controller;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_control::design_file::read_design;
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions, SaturationHandling};
use avc_ident::fsio::write_atomic;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat};
use std::path::PathBuf;

/// The design settings: None (the paper's defaults), a dict (the keys of a design TOML, e.g.
/// ``{"mpc": {"r_weight": 30.0}, "constraints": {"umax": [2.0]}}``) or a TOML path.
fn config_arg(py: Python<'_>, x: Option<&Bound<'_, PyAny>>) -> PyResult<DesignConfig> {
    let Some(x) = x.filter(|x| !x.is_none()) else {
        return Ok(DesignConfig::default());
    };
    if x.downcast::<PyDict>().is_ok() {
        let json: String = py.import("json")?.call_method1("dumps", (x,))?.extract()?;
        return serde_json::from_str(&json).map_err(|e| avc_msg(format!("config: {e}")));
    }
    let path: PathBuf = x
        .extract()
        .map_err(|_| avc_msg("config: expected None, a dict or a TOML path"))?;
    DesignConfig::read(&path).or_avc("")
}

/// A repetitive Laguerre MPC design (``avc design``): the numbers of the design JSON and
/// ``controller()``, the real-time controller.
#[pyclass(module = "avc", name = "Design", frozen)]
pub struct PyDesign {
    pub design: RepetitiveDesign,
}

#[pymethods]
impl PyDesign {
    /// Sample time in seconds.
    #[getter]
    fn ts(&self) -> f64 {
        self.design.config.ts
    }
    /// Actuator names (the controller's command order).
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.design.plant.sys.inputs().to_vec()
    }
    /// Measured outputs (the controller's measurement order).
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.design.plant.sys.outputs().to_vec()
    }
    /// The internal model's modes (Gamma), e.g. ``["osc103.86"]``.
    #[getter]
    fn internal_model(&self) -> Vec<String> {
        self.design.aug.gamma.modes.clone()
    }
    /// Unconstrained MPC gain K (inputs x augmented states).
    #[getter]
    fn gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, &self.design.mpc.k)
    }
    /// Steady Kalman predictor gain (augmented states x outputs).
    #[getter]
    fn kalman_gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, &self.design.kalman_gain)
    }
    /// Eigenvalues of A_aug - B_aug K (the unconstrained MPC), complex.
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        complex_to_py(py, &self.design.mpc.eigenvalues)
    }
    /// Eigenvalues of the reference gamma-LQR, complex.
    #[getter]
    fn lqr_eigenvalues<'py>(
        &self,
        py: Python<'py>,
    ) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        complex_to_py(py, &self.design.mpc.lqr_eigenvalues)
    }
    /// Eigenvalues of the observer A_aug - Kf C_aug, complex.
    #[getter]
    fn observer_eigenvalues<'py>(
        &self,
        py: Python<'py>,
    ) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        complex_to_py(py, &self.design.observer_eigenvalues)
    }
    /// Spectral radius of the complete loop (plant + Kalman + Gamma^-1 filter).
    #[getter]
    fn full_loop_radius(&self) -> f64 {
        self.design.full_loop_radius
    }
    /// Laguerre decision variables of the MPC.
    #[getter]
    fn decision_variables(&self) -> usize {
        self.design.mpc.decision_variables()
    }
    /// The settings used, as a dict (the keys of a design TOML).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json =
            serde_json::to_string(&self.design.config).map_err(|e| avc_msg(e.to_string()))?;
        py.import("json")?.call_method1("loads", (json,))
    }
    /// The discrete design plant (actuator inputs) the controller was designed on.
    #[getter]
    fn plant(&self) -> PyModel {
        PyModel::new(self.design.plant.sys.clone())
    }
    /// The design JSON (ARCHITECTURE.md "Design JSON").
    fn to_json(&self) -> String {
        self.design.to_json()
    }
    /// Write the design JSON (``avc simulate --design`` reads it), atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        write_atomic(&path, self.design.to_json().as_bytes()).or_avc("")
    }
    /// The real-time repetitive MPC of this design: the Rust ``RepetitiveMpc`` whose ``step``
    /// allocates nothing.
    ///
    /// Args:
    ///     drc: feed the RLS disturbance estimate forward (MPC+DRC); default the design's
    ///         ``drc.enabled``. ``avc simulate``'s ``mpc`` is ``drc=False``, ``mpc-drc``
    ///         ``drc=True``.
    ///     saturation: "rollout" or "paper" (default the design's ``saturation.handling``).
    ///
    /// Example::
    ///
    ///     ctl = design.controller(drc=False)
    ///     u = ctl.step([0.001])   # measured outputs -> actuator commands (design units)
    #[pyo3(signature = (drc=None, saturation=None))]
    fn controller(&self, drc: Option<bool>, saturation: Option<&str>) -> PyResult<PyController> {
        let d = &self.design;
        let defaults = RuntimeOptions::from_design(d);
        let saturation = match saturation {
            None => defaults.saturation,
            Some("rollout") => SaturationHandling::Rollout,
            Some("paper") => SaturationHandling::Paper,
            Some(other) => {
                return Err(avc_msg(format!(
                    "saturation: expected \"rollout\" or \"paper\", found `{other}`"
                )))
            }
        };
        let opts = RuntimeOptions {
            drc: drc.unwrap_or(defaults.drc),
            saturation,
            ..defaults
        };
        let mpc = RepetitiveMpc::new(d, opts).or_avc("controller")?;
        Ok(PyController {
            y: vec![0.0; mpc.noutputs()],
            mpc,
        })
    }
    fn __repr__(&self) -> String {
        format!(
            "Design({} -> {}, ts = {} s, internal model {:?}, {} augmented states)",
            self.design.plant.sys.outputs().join(","),
            self.design.plant.sys.inputs().join(","),
            self.design.config.ts,
            self.design.aug.gamma.modes,
            self.design.aug.nstates()
        )
    }
}

/// The real-time repetitive MPC (``Design.controller()``): call ``step`` once per sample
/// period ``ts`` with the measured outputs; it returns the actuator commands in the design's
/// input unit. ``step_into(y, out)`` writes them into a float64 array instead (no allocation
/// at all). ``reset()`` returns to the initial state.
#[pyclass(module = "avc", name = "Controller")]
pub struct PyController {
    mpc: RepetitiveMpc,
    /// Measurement buffer for a `y` that is not a contiguous float64 array.
    y: Vec<f64>,
}

impl PyController {
    /// Run one step on `y` (a float64 array, a float or a sequence of floats) into `out`.
    fn step_with(&mut self, y: &Bound<'_, PyAny>, out: &mut [f64]) -> PyResult<()> {
        let p = self.y.len();
        if let Ok(a) = y.downcast::<PyArray1<f64>>() {
            if a.len() != p {
                return Err(avc_msg(format!(
                    "y: expected {p} measurements, found {}",
                    a.len()
                )));
            }
            if let Ok(r) = a.try_readonly() {
                if let Ok(s) = r.as_slice() {
                    self.mpc.step(s, out);
                    return Ok(());
                }
            }
        }
        if let Ok(v) = y.downcast::<PyFloat>() {
            if p != 1 {
                return Err(avc_msg(format!("y: expected {p} measurements, found 1")));
            }
            self.y[0] = v.value();
        } else {
            let mut k = 0;
            for item in y.try_iter().map_err(|_| {
                avc_msg(format!(
                    "y: expected {p} measurements (a float or a sequence)"
                ))
            })? {
                let v: f64 = item?.extract()?;
                if k < p {
                    self.y[k] = v;
                }
                k += 1;
            }
            if k != p {
                return Err(avc_msg(format!("y: expected {p} measurements, found {k}")));
            }
        }
        self.mpc.step(&self.y, out);
        Ok(())
    }
}

#[pymethods]
impl PyController {
    /// One control period: the measured outputs ``y`` (a float for one output, a sequence or a
    /// float64 array of ``noutputs``) -> the actuator commands (a new float64 array of
    /// ``ninputs``, design units).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let out = PyArray1::<f64>::zeros(py, self.mpc.ninputs(), false);
        {
            let mut w = out.readwrite();
            let s = w.as_slice_mut().map_err(|e| avc_msg(e.to_string()))?;
            self.step_with(y, s)?;
        }
        Ok(out)
    }
    /// ``step`` writing the commands into ``out`` (a float64 array of ``ninputs``).
    fn step_into(&mut self, y: &Bound<'_, PyAny>, out: &Bound<'_, PyArray1<f64>>) -> PyResult<()> {
        let mut w = out
            .try_readwrite()
            .map_err(|e| avc_msg(format!("out: {e}")))?;
        let s = w.as_slice_mut().map_err(|e| avc_msg(format!("out: {e}")))?;
        if s.len() != self.mpc.ninputs() {
            return Err(avc_msg(format!(
                "out: expected {} elements, found {}",
                self.mpc.ninputs(),
                s.len()
            )));
        }
        self.step_with(y, s)
    }
    /// Back to the initial state (observer, input history, QP warm start, RLS estimate).
    fn reset(&mut self) {
        self.mpc.reset();
    }
    /// Tell the controller the input really applied in the last period (after saturation),
    /// before the next ``step``.
    fn set_applied_input(&mut self, u: &Bound<'_, PyAny>) -> PyResult<()> {
        let u = crate::arrays::vector(u, "u")?;
        if u.len() != self.mpc.ninputs() {
            return Err(avc_msg(format!(
                "u: expected {} elements, found {}",
                self.mpc.ninputs(),
                u.len()
            )));
        }
        self.mpc.set_applied_input(&u);
        Ok(())
    }
    /// ``(output_error, disturbance_estimate)`` of the last step (None where not defined).
    fn telemetry(&self) -> (Option<f64>, Option<f64>) {
        let t = self.mpc.telemetry();
        (t.output_error, t.disturbance_estimate)
    }
    /// The observer state estimate X_hat(k).
    fn state_estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.mpc.state_estimate())
    }
    #[getter]
    fn ninputs(&self) -> usize {
        self.mpc.ninputs()
    }
    #[getter]
    fn noutputs(&self) -> usize {
        self.mpc.noutputs()
    }
    #[getter]
    fn ts(&self) -> f64 {
        self.mpc.ts()
    }
}

/// Design the repetitive Laguerre MPC (+ DRC) of the paper (``avc design``).
///
/// Args:
///     plant: a Model or a model JSON path; inputs = actuators and the disturbance input(s)
///         (``disturbance_inputs`` of the config, default ``shaker``).
///     disturbance: the disturbance generator (its A is S of eq. 2), Model or path.
///     config: None (the paper's defaults), a dict or a design TOML path.
///
/// Example::
///
///     d = avc.design("datasets/appendix_a/plant.json", "datasets/appendix_a/disturbance.json")
///     ctl = d.controller()
#[pyfunction]
#[pyo3(signature = (plant, disturbance, config=None))]
fn design(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    disturbance: &Bound<'_, PyAny>,
    config: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyDesign> {
    let config = config_arg(py, config)?;
    let plant = model_arg(plant, "plant")?;
    let dist = model_arg(disturbance, "disturbance")?;
    let design = py
        .allow_threads(|| RepetitiveDesign::new(&plant, &dist, &config))
        .or_avc("")?;
    Ok(PyDesign { design })
}

/// Read a design JSON written by ``avc design`` or ``Design.save`` (rebuilt from its stored
/// models and settings, and checked).
#[pyfunction]
fn load_design(py: Python<'_>, path: PathBuf) -> PyResult<PyDesign> {
    let design = py.allow_threads(|| read_design(&path)).or_avc("")?;
    Ok(PyDesign { design })
}

/// The design argument of `simulate`: a `Design` or a design JSON path.
pub fn design_arg(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<RepetitiveDesign> {
    if let Ok(d) = x.downcast::<PyDesign>() {
        return Ok(d.get().design.clone());
    }
    let path: PathBuf = x
        .extract()
        .map_err(|_| avc_msg("design: expected an avc.Design or a design JSON path"))?;
    py.allow_threads(|| read_design(&path)).or_avc("")
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDesign>()?;
    m.add_class::<PyController>()?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(load_design, m)?)?;
    Ok(())
}
