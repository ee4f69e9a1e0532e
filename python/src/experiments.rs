//! The virtual rig's experiments and their evaluation: `avc.simulate` (as `avc simulate`),
//! `avc.read_runs` and `avc.analyze` (as `avc analyze`), and the `avc.Runs` class.

use crate::design::design_arg;
use crate::error::{avc_msg, OrAvc};
use crate::spectra::record_dict;
use avc_analysis::evaluate::{evaluate_runs, write_results, AnalyzeSettings};
use avc_analysis::experiments::{
    run_scenario_for, BaselineSettings, ControllerKind, ExperimentContext, Scenario,
};
use avc_analysis::rig::config::RigConfig;
use avc_analysis::runs::{read_runs as read_runs_dir, write_runs, RunSet};
use avc_ident::import::{Format, RecordOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A runs directory in memory (ARCHITECTURE.md "Runs directory"): the manifest and one time
/// record per controller. ``runs["mpc"]`` is a dict channel -> array (``shaker``, the applied
/// ``piezo1``, ``piezo2``, the commands ``piezo1_cmd``, ..., the measured ``ldv``,
/// ``output_error``, ``d_estimate``). From ``simulate``: ``command_scale`` (actuator volts per
/// design unit: the recorded ``<actuator>_cmd`` is the controller's command times it) and
/// ``output_delay`` (whole samples between the sensor and the controller: the controller read
/// ``ldv[k - output_delay]`` at step k, 0 before the start).
#[pyclass(module = "avc", name = "Runs", frozen)]
pub struct PyRuns {
    set: RunSet,
    #[pyo3(get)]
    command_scale: Option<f64>,
    #[pyo3(get)]
    output_delay: Option<usize>,
}

#[pymethods]
impl PyRuns {
    /// The manifest as a dict.
    #[getter]
    fn manifest<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.set.manifest).map_err(|e| avc_msg(e.to_string()))?;
        py.import("json")?.call_method1("loads", (json,))
    }
    /// Controller names, in manifest order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.set.runs.iter().map(|(c, _)| c.clone()).collect()
    }
    /// Sample rate in Hz of the first run.
    #[getter]
    fn fs(&self) -> Option<f64> {
        self.set.runs.first().map(|(_, r)| r.fs_hz())
    }
    /// The run of one controller as a dict channel -> 1-D array.
    fn __getitem__<'py>(&self, py: Python<'py>, controller: &str) -> PyResult<Bound<'py, PyDict>> {
        let rec = self.set.run(controller).ok_or_else(|| {
            pyo3::exceptions::PyKeyError::new_err(format!(
                "no run `{controller}` (the runs: {})",
                self.controllers().join(", ")
            ))
        })?;
        record_dict(py, rec)
    }
    fn __len__(&self) -> usize {
        self.set.runs.len()
    }
    fn __contains__(&self, controller: &str) -> bool {
        self.set.run(controller).is_some()
    }
    /// Write the runs directory (``manifest.json`` + ``<controller>.csv``).
    fn save(&self, dir: PathBuf) -> PyResult<()> {
        write_runs(&self.set, &dir).or_avc("")
    }
    fn __repr__(&self) -> String {
        format!(
            "Runs({}: {})",
            self.set.manifest.scenario,
            self.controllers().join(", ")
        )
    }
}

/// Run one of the paper's experiments on the virtual rig's truth model (``avc simulate``):
/// every controller in turn, seeded noise, the 200 V amplifier limit.
///
/// Args:
///     design: a Design or a design JSON path.
///     scenario: "pulse", "chirp", "random" or "saturation".
///     controllers: from "open", "mpc", "mpc-drc", "pid", "lqg", "mpc-paper".
///     rig: a rig TOML path (default: the embedded rig, ``datasets/rig/rig.toml``).
///     duration: seconds instead of the scenario's length.
///     out: also write the runs directory there.
///
/// Returns:
///     Runs.
///
/// Example::
///
///     runs = avc.simulate(design, "pulse", ["open", "mpc"], duration=2.0)
///     runs["mpc"]["ldv"]
#[pyfunction]
#[pyo3(signature = (design, scenario, controllers=vec!["open".to_string(), "mpc".to_string(),
    "mpc-drc".to_string(), "pid".to_string(), "lqg".to_string()], rig=None, duration=None, out=None))]
fn simulate(
    py: Python<'_>,
    design: &Bound<'_, PyAny>,
    scenario: &str,
    controllers: Vec<String>,
    rig: Option<PathBuf>,
    duration: Option<f64>,
    out: Option<PathBuf>,
) -> PyResult<PyRuns> {
    let scenario: Scenario = scenario.parse().or_avc("")?;
    let kinds = controllers
        .iter()
        .map(|c| c.parse::<ControllerKind>())
        .collect::<Result<Vec<_>, _>>()
        .or_avc("")?;
    let design = design_arg(py, design)?;
    py.allow_threads(|| {
        let rig = match &rig {
            Some(p) => RigConfig::read(p).or_avc("")?,
            None => RigConfig::default(),
        };
        let ctx = ExperimentContext::new(&rig, &design, &BaselineSettings::default()).or_avc("")?;
        let set = run_scenario_for(&ctx, scenario, duration, &kinds, &mut |_, _| {}).or_avc("")?;
        if let Some(dir) = &out {
            write_runs(&set, dir).or_avc("")?;
        }
        Ok(PyRuns {
            set,
            command_scale: Some(ctx.command_scale()),
            output_delay: Some(ctx.setup().output_delay),
        })
    })
}

/// Read a runs directory (simulated or recorded; ``format`` of the run files "auto", "csv",
/// "uff" or "mat").
#[pyfunction]
#[pyo3(signature = (path, format="auto"))]
fn read_runs(py: Python<'_>, path: PathBuf, format: &str) -> PyResult<PyRuns> {
    let format: Format = format
        .parse()
        .map_err(|e| avc_msg(format!("format: {e}")))?;
    let set = py
        .allow_threads(|| read_runs_dir(&path, format, &RecordOptions::default()))
        .or_avc("")?;
    Ok(PyRuns {
        set,
        command_scale: None,
        output_delay: None,
    })
}

/// Evaluate the runs of one scenario (``avc analyze``): output RMS and its ratio to the open
/// loop, saturation, observer error, closed-loop FRF, attenuation per mode, band RMS ratio,
/// amplifying bands. Returns RESULTS.json as a dict (and writes it to ``out`` when given).
///
/// Args:
///     runs: a Runs or a runs directory path.
///     nperseg: Welch segment length (default: the largest power of two giving 8 averages).
///
/// Example::
///
///     res = avc.analyze(runs)
///     [(r["controller"], r["output_rms"]) for r in res["runs"]]
#[pyfunction]
#[pyo3(signature = (runs, nperseg=None, mode_window=AnalyzeSettings::default().mode_window,
    amplification_db=AnalyzeSettings::default().amplification_db, out=None))]
fn analyze<'py>(
    py: Python<'py>,
    runs: &Bound<'py, PyAny>,
    nperseg: Option<usize>,
    mode_window: f64,
    amplification_db: f64,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = AnalyzeSettings {
        nperseg,
        mode_window,
        amplification_db,
    };
    let owned;
    let (set, name) = if let Ok(r) = runs.downcast::<PyRuns>() {
        (&r.get().set, String::new())
    } else {
        let path: PathBuf = runs
            .extract()
            .map_err(|_| avc_msg("runs: expected an avc.Runs or a runs directory path"))?;
        owned = read_runs(py, path.clone(), "auto")?;
        (&owned.set, path.display().to_string())
    };
    let json = py.allow_threads(|| {
        let results = evaluate_runs(set, &settings).or_avc(&name)?;
        if let Some(p) = &out {
            write_results(&results, p).or_avc("")?;
        }
        serde_json::to_string(&results).map_err(|e| avc_msg(e.to_string()))
    })?;
    py.import("json")?.call_method1("loads", (json,))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRuns>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(read_runs, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    Ok(())
}
