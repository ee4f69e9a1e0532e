//! The model JSON file (ARCHITECTURE.md, "Model JSON"):
//! `{"domain": "continuous"|"discrete", "ts": null|seconds, "a": [[..]], "b": [[..]], "c": [[..]],
//! "d": [[..]], "inputs": [..], "outputs": [..]}`, row-major nested arrays. A disturbance generator
//! has no inputs (`b` with 0 columns, `d` as `[]` or empty rows). An optional `description` string
//! is kept for provenance; any other field is refused (it would most likely be a typo).

use crate::linalg::{mat_from_rows, mat_to_rows};
use crate::lti::{Domain, LtiError, StateSpace};
use std::path::{Path, PathBuf};

/// What went wrong reading or writing a model file; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: malformed model JSON: {msg}")]
    Json {
        path: PathBuf,
        line: usize,
        column: usize,
        msg: String,
    },
    #[error("{path}: field `{field}`: {msg}")]
    Field {
        path: PathBuf,
        field: String,
        msg: String,
    },
    #[error("{path}: {source}")]
    Model {
        path: PathBuf,
        #[source]
        source: LtiError,
    },
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
}

/// The serialised form, one-to-one with the JSON.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    domain: String,
    #[serde(default)]
    ts: Option<f64>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    #[serde(default)]
    inputs: Option<Vec<String>>,
    #[serde(default)]
    outputs: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    description: Option<String>,
}

fn check_rows(
    field: &str,
    rows: &[Vec<f64>],
    nrows: usize,
    ncols: usize,
) -> Result<(), (String, String)> {
    // An all-empty matrix may be written as [] when it has no columns.
    if ncols == 0 && rows.is_empty() {
        return Ok(());
    }
    if rows.len() != nrows {
        return Err((
            field.into(),
            format!("expected {nrows} rows, found {}", rows.len()),
        ));
    }
    for (i, r) in rows.iter().enumerate() {
        if r.len() != ncols {
            return Err((
                format!("{field}[{i}]"),
                format!("expected {ncols} entries, found {}", r.len()),
            ));
        }
    }
    Ok(())
}

/// Parse a model from JSON text; `path` is used in error messages only.
pub fn parse_model(text: &str, path: &Path) -> Result<StateSpace, ModelFileError> {
    let f: ModelFile = serde_json::from_str(text).map_err(|e| ModelFileError::Json {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        msg: e.to_string(),
    })?;
    let field = |field: &str, msg: String| ModelFileError::Field {
        path: path.to_path_buf(),
        field: field.to_string(),
        msg,
    };
    let domain = match (f.domain.as_str(), f.ts) {
        ("continuous", None) => Domain::Continuous,
        ("continuous", Some(_)) => {
            return Err(field(
                "ts",
                "a continuous model has no sample time (use null)".into(),
            ))
        }
        ("discrete", Some(ts)) => Domain::Discrete { ts },
        ("discrete", None) => {
            return Err(field(
                "ts",
                "a discrete model needs its sample time in seconds".into(),
            ))
        }
        (other, _) => {
            return Err(field(
                "domain",
                format!("expected \"continuous\" or \"discrete\", found \"{other}\""),
            ))
        }
    };
    let n = f.a.len();
    let m = match &f.inputs {
        Some(v) => v.len(),
        None => f.b.first().map(|r| r.len()).unwrap_or(0),
    };
    let p = match &f.outputs {
        Some(v) => v.len(),
        None => f.c.len(),
    };
    let check = check_rows("a", &f.a, n, n)
        .and_then(|_| check_rows("b", &f.b, n, m))
        .and_then(|_| check_rows("c", &f.c, p, n))
        .and_then(|_| check_rows("d", &f.d, p, m));
    if let Err((fld, msg)) = check {
        return Err(field(&fld, msg));
    }
    let pad = |rows: &[Vec<f64>], nr: usize, nc: usize| {
        if rows.is_empty() {
            faer::Mat::zeros(nr, nc)
        } else {
            mat_from_rows(rows, nc)
        }
    };
    let inputs = f
        .inputs
        .unwrap_or_else(|| (1..=m).map(|i| format!("u{i}")).collect());
    let outputs = f
        .outputs
        .unwrap_or_else(|| (1..=p).map(|i| format!("y{i}")).collect());
    StateSpace::new(
        domain,
        pad(&f.a, n, n),
        pad(&f.b, n, m),
        pad(&f.c, p, n),
        pad(&f.d, p, m),
        inputs,
        outputs,
    )
    .map_err(|source| ModelFileError::Model {
        path: path.to_path_buf(),
        source,
    })
}

/// Read a model file.
pub fn read_model(path: &Path) -> Result<StateSpace, ModelFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| ModelFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_model(&text, path)
}

/// The model as pretty JSON text (shortest round-trip decimal for every entry).
pub fn model_to_json(sys: &StateSpace, description: Option<&str>) -> String {
    let (domain, ts) = match sys.domain() {
        Domain::Continuous => ("continuous", None),
        Domain::Discrete { ts } => ("discrete", Some(ts)),
    };
    let f = ModelFile {
        domain: domain.into(),
        ts,
        a: mat_to_rows(sys.a()),
        b: mat_to_rows(sys.b()),
        c: mat_to_rows(sys.c()),
        d: mat_to_rows(sys.d()),
        inputs: Some(sys.inputs().to_vec()),
        outputs: Some(sys.outputs().to_vec()),
        description: description.map(str::to_string),
    };
    let mut s = serde_json::to_string_pretty(&f).expect("model serialisation cannot fail");
    s.push('\n');
    s
}

/// Write a model file atomically.
pub fn write_model(
    sys: &StateSpace,
    path: &Path,
    description: Option<&str>,
) -> Result<(), ModelFileError> {
    crate::fsio::write_atomic(path, model_to_json(sys, description).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("m.json")
    }

    #[test]
    fn round_trip_and_errors() {
        let txt = r#"{"domain":"continuous","ts":null,"a":[[-1,2],[-2,-1]],"b":[[1],[0]],"c":[[0,1]],"d":[[0]],"inputs":["u"],"outputs":["y"]}"#;
        let s = parse_model(txt, p()).unwrap();
        let back = parse_model(&model_to_json(&s, None), p()).unwrap();
        assert_eq!(back.a()[(0, 1)], 2.0);
        let e = parse_model(
            r#"{"domain":"continuous","a":[[1,2],[3]],"b":[[1],[0]],"c":[[0,1]],"d":[[0]]}"#,
            p(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("field `a[1]`"), "{e}");
        let e = parse_model(
            r#"{"domain":"continuous","a":[[1]],"b":[[1]],"c":[[NaN]],"d":[[0]]}"#,
            p(),
        )
        .unwrap_err();
        assert!(matches!(e, ModelFileError::Json { line: 1, .. }), "{e}");
        let e = parse_model(
            r#"{"domain":"discrete","a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            p(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("field `ts`"), "{e}");
        let e = parse_model(
            r#"{"domain":"continuous","a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]],"outptus":["y"]}"#,
            p(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("outptus"), "{e}");
        let e = parse_model(
            r#"{"domain":"continuous","a":[[1e999]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            p(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("m.json"), "{e}");
        // A generator with no inputs.
        let g = parse_model(r#"{"domain":"continuous","a":[[0,1],[-1,0]],"b":[[],[]],"c":[[1,0]],"d":[],"inputs":[],"outputs":["d"]}"#, p()).unwrap();
        assert_eq!((g.ninputs(), g.noutputs()), (0, 1));
    }
}
