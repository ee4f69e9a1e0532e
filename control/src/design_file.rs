//! Reading a design JSON written by `avc design` ([`RepetitiveDesign::to_json`]).
//!
//! The file stores the models it was made from (`sources.plant`, `sources.disturbance`, in the
//! model JSON format) and the configuration (`settings`); [`parse_design`] rebuilds the design
//! from them with [`RepetitiveDesign::new`] (deterministic) and checks that the rebuilt MPC gain
//! `mpc.k`, Kalman gain `kalman.predictor_gain` and augmented `A` (`augmented.a`) agree with the
//! stored ones to [`AGREEMENT_TOL`] (relative to the largest entry): a file edited by hand, or
//! written by another version of the design code, is refused rather than silently redesigned.

use crate::design::{DesignConfig, DesignError, RepetitiveDesign};
use avc_ident::model_io::{parse_model, ModelFileError};
use faer::Mat;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Largest relative difference accepted between a stored and a rebuilt matrix.
pub const AGREEMENT_TOL: f64 = 1e-8;

/// The design file format this reader understands.
pub const FORMAT: &str = "avc-design-1";

/// Why a design file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DesignFileError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: malformed design JSON: {msg}")]
    Json {
        path: PathBuf,
        line: usize,
        column: usize,
        msg: String,
    },
    #[error("{path}: field `format`: expected \"{FORMAT}\", found \"{found}\"")]
    Format { path: PathBuf, found: String },
    #[error("{path}: no field `sources` (written by an older `avc design`; run it again)")]
    NoSources { path: PathBuf },
    #[error("{path}: field `sources.{field}`: {source}")]
    Model {
        path: PathBuf,
        field: &'static str,
        #[source]
        source: Box<ModelFileError>,
    },
    #[error("{path}: the stored models and settings do not give a design: {source}")]
    Design {
        path: PathBuf,
        #[source]
        source: Box<DesignError>,
    },
    #[error(
        "{path}: field `{field}`: the stored matrix differs from the rebuilt one by {rel_error:e} \
         (relative; tolerance {AGREEMENT_TOL:e})"
    )]
    Mismatch {
        path: PathBuf,
        field: &'static str,
        rel_error: f64,
    },
}

#[derive(Deserialize)]
struct Stored {
    format: String,
    settings: DesignConfig,
    sources: Option<StoredSources>,
    augmented: StoredAug,
    mpc: StoredMpc,
    kalman: StoredKalman,
}
#[derive(Deserialize)]
struct StoredSources {
    plant: serde_json::Value,
    disturbance: serde_json::Value,
}
#[derive(Deserialize)]
struct StoredAug {
    a: Vec<Vec<f64>>,
}
#[derive(Deserialize)]
struct StoredMpc {
    k: Vec<Vec<f64>>,
}
#[derive(Deserialize)]
struct StoredKalman {
    predictor_gain: Vec<Vec<f64>>,
}

/// `max |stored - m| / max(1e-300, max |m|)`, or infinity when the shapes differ.
fn rel_difference(stored: &[Vec<f64>], m: &Mat<f64>) -> f64 {
    if stored.len() != m.nrows() || stored.iter().any(|r| r.len() != m.ncols()) {
        return f64::INFINITY;
    }
    let scale = m.norm_max().max(1e-300);
    let mut worst = 0.0f64;
    for (i, row) in stored.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            worst = worst.max((v - m[(i, j)]).abs() / scale);
        }
    }
    worst
}

/// Rebuild a design from the JSON text of a design file; `path` names it in errors.
pub fn parse_design(text: &str, path: &Path) -> Result<RepetitiveDesign, DesignFileError> {
    let p = || path.to_path_buf();
    let stored: Stored = serde_json::from_str(text).map_err(|e| DesignFileError::Json {
        path: p(),
        line: e.line(),
        column: e.column(),
        msg: e.to_string(),
    })?;
    if stored.format != FORMAT {
        return Err(DesignFileError::Format {
            path: p(),
            found: stored.format,
        });
    }
    let sources = stored
        .sources
        .ok_or_else(|| DesignFileError::NoSources { path: p() })?;
    let model = |field: &'static str, v: &serde_json::Value| {
        parse_model(&v.to_string(), path).map_err(|source| DesignFileError::Model {
            path: p(),
            field,
            source: Box::new(source),
        })
    };
    let plant = model("plant", &sources.plant)?;
    let disturbance = model("disturbance", &sources.disturbance)?;
    let design =
        RepetitiveDesign::new(&plant, &disturbance, &stored.settings).map_err(|source| {
            DesignFileError::Design {
                path: p(),
                source: Box::new(source),
            }
        })?;
    for (field, s, m) in [
        ("augmented.a", &stored.augmented.a, &design.aug.a),
        ("mpc.k", &stored.mpc.k, &design.mpc.k),
        (
            "kalman.predictor_gain",
            &stored.kalman.predictor_gain,
            &design.kalman_gain,
        ),
    ] {
        let rel_error = rel_difference(s, m);
        if rel_error.is_nan() || rel_error > AGREEMENT_TOL {
            return Err(DesignFileError::Mismatch {
                path: p(),
                field,
                rel_error,
            });
        }
    }
    Ok(design)
}

/// Read and rebuild a design file (see [`parse_design`]).
pub fn read_design(path: &Path) -> Result<RepetitiveDesign, DesignFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| DesignFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_design(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::model_io::read_model;

    fn design() -> RepetitiveDesign {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/appendix_a");
        let plant = read_model(&root.join("plant.json")).unwrap();
        let dist = read_model(&root.join("disturbance.json")).unwrap();
        RepetitiveDesign::new(&plant, &dist, &DesignConfig::default()).unwrap()
    }

    #[test]
    fn a_written_design_reads_back_and_edits_are_refused() {
        let d = design();
        let text = d.to_json();
        let path = Path::new("design.json");
        let back = parse_design(&text, path).unwrap();
        assert_eq!(back.to_json(), text, "rebuilt design writes the same bytes");
        // a hand-edited gain is refused, naming the field
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["mpc"]["k"][0][0] = serde_json::json!(v["mpc"]["k"][0][0].as_f64().unwrap() * 1.01);
        assert!(matches!(
            parse_design(&v.to_string(), path),
            Err(DesignFileError::Mismatch { field: "mpc.k", .. })
        ));
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v.as_object_mut().unwrap().remove("sources");
        assert!(matches!(
            parse_design(&v.to_string(), path),
            Err(DesignFileError::NoSources { .. })
        ));
        v["format"] = serde_json::json!("avc-design-0");
        assert!(matches!(
            parse_design(&v.to_string(), path),
            Err(DesignFileError::Format { .. })
        ));
        assert!(matches!(
            parse_design("{", path),
            Err(DesignFileError::Json { line: 1, .. })
        ));
        assert!(matches!(
            read_design(Path::new("/nonexistent/design.json")),
            Err(DesignFileError::Io { .. })
        ));
    }
}
