//! Why the study failed.

use super::stages;
use crate::evaluate::EvalError;
use crate::experiments::ExperimentError;
use crate::figures::FigureError;
use avc_ident::fsio::WriteError;
use std::path::PathBuf;

/// Why the study failed.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error(transparent)]
    Stage(#[from] stages::StageError),
    #[error("tuned design: {0}")]
    Tune(#[from] crate::tune::TuneError),
    #[error("experiments: {0}")]
    Experiment(#[from] ExperimentError),
    #[error("evaluation of `{scenario}`: {source}")]
    Eval {
        scenario: &'static str,
        #[source]
        source: EvalError,
    },
    #[error("figure `{stem}`: {source}")]
    Figure {
        stem: &'static str,
        #[source]
        source: FigureError,
    },
    #[error("{path}: cannot create the directory: {source}")]
    Dir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Write(#[from] WriteError),
}
