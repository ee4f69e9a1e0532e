//! Writing the figures of `avc report`, and why it can fail.

use crate::figures::{Figure, FigureError};
use std::path::{Path, PathBuf};

/// Why `avc report` cannot draw a runs directory.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Eval(#[from] crate::evaluate::EvalError),
    #[error("figure `{stem}`: {source}")]
    Figure {
        stem: &'static str,
        #[source]
        source: FigureError,
    },
}

/// Write each figure as `<out>/<stem>.png` and `.svg` ([`Figure::save`]); the files written, or
/// the first figure that could not be drawn or written.
pub(crate) fn save_figures(
    figs: impl IntoIterator<Item = (&'static str, Result<Figure, FigureError>)>,
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    for (stem, fig) in figs {
        let saved = fig
            .and_then(|f| f.save(&out.join(stem)))
            .map_err(|source| ReportError::Figure { stem, source })?;
        files.push(saved.png);
        files.push(saved.svg);
    }
    Ok(files)
}
