//! `avc` for Python: the workbench's FRF estimators, identifier, repetitive MPC and virtual rig
//! over numpy arrays (pyo3 + maturin). Every function calls the library the CLI calls; errors
//! raise `avc.AvcError` with the CLI's one-line message; the long calls release the GIL.
//!
//! - [`error`]: `avc.AvcError` and the conversion of every library error;
//! - [`arrays`]: numpy <-> faer/Vec conversions with shape checks;
//! - [`spectra`]: `frf`, `read_frf`, `write_frf`, `read_record` and the `Frf` result;
//! - [`model`]: `identify`, `load_model` and the `Model` class;
//! - [`design`]: `design`, `load_design`, the `Design` and its real-time `Controller`;
//! - [`experiments`]: `simulate` (the virtual rig's scenarios) and `analyze`.

mod arrays;
mod design;
mod error;
mod experiments;
mod model;
mod spectra;

use pyo3::prelude::*;

/// avc: active vibration control — Welch/LPM FRFs, frequency-domain subspace identification,
/// the repetitive Laguerre MPC and the virtual smart-beam rig, on numpy arrays.
///
/// Example::
///
///     import avc
///     f, h, coh = avc.read_frf("datasets/rig/plant_frf.csv")
///     model = avc.identify(f, h, 6, fmin=1.0, fmax=250.0, d_zero=True)
///     print(model.modes())
#[pymodule]
fn avc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AvcError", m.py().get_type::<error::AvcError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    spectra::register(m)?;
    model::register(m)?;
    design::register(m)?;
    experiments::register(m)?;
    Ok(())
}
