//! Shared helpers of the MPC integration tests: the Appendix A models and `mpc_reference.json`.
#![allow(dead_code)]

pub mod loop_sim;

use avc_control::internal_model::{AugmentedSystem, InternalModel, ModeSelection};
use avc_ident::discretize::{c2d, Method};
use avc_ident::lti::StateSpace;
use avc_ident::model_io::read_model;
use faer::Mat;
use num_complex::Complex64;
use serde_json::Value;
use std::path::PathBuf;

pub const TS: f64 = 500e-6;

fn dataset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../datasets/appendix_a")
        .join(name)
}

/// `tests/data/mpc_reference.json` (see tests/data/README.md).
pub fn reference() -> Value {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/mpc_reference.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The Appendix A plant discretised (ZOH, 500 us) with all three inputs.
pub fn plant_with_disturbance() -> StateSpace {
    c2d(
        &read_model(&dataset("plant.json")).unwrap(),
        TS,
        Method::Zoh,
    )
    .unwrap()
}

/// The discrete plant from the control inputs only.
pub fn plant() -> StateSpace {
    plant_with_disturbance()
        .select(&["piezo1", "piezo2"], &["ldv"])
        .unwrap()
}

pub fn disturbance() -> StateSpace {
    read_model(&dataset("disturbance.json")).unwrap()
}

pub fn internal_model(sel: &str) -> InternalModel {
    InternalModel::from_generator(&disturbance(), TS, &ModeSelection::parse(sel).unwrap()).unwrap()
}

pub fn augmented(sel: &str) -> AugmentedSystem {
    AugmentedSystem::new(&plant(), internal_model(sel)).unwrap()
}

pub fn mat(v: &Value) -> Mat<f64> {
    let rows = v.as_array().unwrap();
    let r = rows.len();
    let c = rows[0].as_array().unwrap().len();
    Mat::from_fn(r, c, |i, j| rows[i][j].as_f64().unwrap())
}

pub fn vec(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// `{"re": [...], "im": [...]}` as complex numbers.
pub fn complex(v: &Value) -> Vec<Complex64> {
    vec(&v["re"])
        .into_iter()
        .zip(vec(&v["im"]))
        .map(|(r, i)| Complex64::new(r, i))
        .collect()
}

pub fn max_abs_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut d: f64 = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            d = d.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    d
}

pub fn max_abs(a: &Mat<f64>) -> f64 {
    max_abs_diff(a, &Mat::zeros(a.nrows(), a.ncols()))
}
