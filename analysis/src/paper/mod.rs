//! The study of the paper end to end (`avc paper`): rig measurements -> FRFs and coherence ->
//! identification of the 6-state plant and the 12th-order disturbance model -> repetitive MPC
//! design -> every closed-loop scenario -> evaluation -> figures and tables.
//!
//! - [`stages`]: measure, identify, design;
//! - [`model_figures`]: Figs. 3–5, the singular values, the pole map;
//! - [`scenario_figures`]: the figures of one scenario's runs (also `avc report`);
//! - [`summary`]: `summary.json` (deterministic) and `summary.md`, the paper's claims decided by
//!   computed comparisons, and `timing.json` (wall clock, the only non-deterministic output).
//!
//! [`run_paper`] reports progress through a callback `(stage, done, total)`; it writes every
//! file through [`avc_ident::fsio::write_atomic`]. Everything but `timing.json` (and the
//! timing section of `summary.md`) is the same, byte for byte, on every run: fixed seeds, no
//! timestamps, ordered collections only.

pub mod model_figures;
pub mod scenario_figures;
pub mod stages;
pub mod summary;

use crate::figures::{Figure, FigureError};
use avc_ident::fsio::WriteError;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why the study failed.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error(transparent)]
    Stage(#[from] stages::StageError),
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

/// What [`run_paper`] does besides computing the numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaperOptions {
    /// Draw and write the figures (the summary is the same without them).
    pub figures: bool,
}

impl Default for PaperOptions {
    fn default() -> Self {
        PaperOptions { figures: true }
    }
}

/// Wall time of one stage.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

/// The stages in order, each with its number of steps (the progress callback's `total`).
pub const STAGES: [&str; 4] = ["measure", "identify", "design", "figures"];

/// Progress callback: `(stage, done, total)`.
pub type Progress<'a> = &'a mut dyn FnMut(&str, usize, usize);

/// The result of [`run_paper`]: the files written and the stage times.
#[derive(Clone, Debug)]
pub struct PaperRun {
    pub files: Vec<PathBuf>,
    pub times: Vec<StageTime>,
}

struct Clock {
    times: Vec<StageTime>,
    start: Instant,
}

impl Clock {
    fn new() -> Self {
        Clock {
            times: Vec::new(),
            start: Instant::now(),
        }
    }
    fn lap(&mut self, stage: &str) {
        let now = Instant::now();
        self.times.push(StageTime {
            stage: stage.to_string(),
            seconds: (now - self.start).as_secs_f64(),
        });
        self.start = now;
    }
}

fn save(
    fig: Result<Figure, FigureError>,
    out: &Path,
    stem: &'static str,
    files: &mut Vec<PathBuf>,
) -> Result<(), PaperError> {
    let f = fig
        .and_then(|f| f.save(&out.join(stem)))
        .map_err(|source| PaperError::Figure { stem, source })?;
    files.push(f.png);
    files.push(f.svg);
    Ok(())
}

/// Run the whole study into `out` (created if needed).
pub fn run_paper(
    out: &Path,
    options: &PaperOptions,
    progress: Progress,
) -> Result<PaperRun, PaperError> {
    std::fs::create_dir_all(out).map_err(|source| PaperError::Dir {
        path: out.to_path_buf(),
        source,
    })?;
    let mut clock = Clock::new();
    let mut files = Vec::new();

    progress("measure", 0, 1);
    let measured = stages::measure()?;
    progress("measure", 1, 1);
    clock.lap("measure");

    progress("identify", 0, 2);
    let plant = stages::identify(&measured.plant.estimate.frf, stages::PLANT)?;
    progress("identify", 1, 2);
    let dist = stages::identify(&measured.disturbance.estimate.frf, stages::DISTURBANCE)?;
    progress("identify", 2, 2);
    clock.lap("identify");

    progress("design", 0, 1);
    let designed = stages::design(&plant.model, &dist.model)?;
    progress("design", 1, 1);
    clock.lap("design");

    if options.figures {
        let total = 6;
        progress("figures", 0, total);
        let figs: [(&'static str, Result<Figure, FigureError>); 6] = [
            (
                "fig03_plant_frf",
                model_figures::model_frf_figure(
                    "Fig. 3: plant FRF, measured vs identified (6 states)",
                    &plant,
                ),
            ),
            (
                "fig04_disturbance_frf",
                model_figures::model_frf_figure(
                    "Fig. 4: disturbance path, measured vs identified (12 states)",
                    &dist,
                ),
            ),
            (
                "fig05_disturbance_coherence",
                model_figures::measurement_coherence_figure(
                    "Fig. 5: coherence of the disturbance-path measurement",
                    &dist,
                ),
            ),
            (
                "order_plant_singular_values",
                model_figures::order_figure(
                    "Plant: singular values of the subspace step (order 6)",
                    &plant,
                ),
            ),
            (
                "order_disturbance_singular_values",
                model_figures::order_figure(
                    "Disturbance path: singular values of the subspace step (order 12)",
                    &dist,
                ),
            ),
            (
                "poles_mpc_vs_lqr",
                model_figures::pole_figure(
                    "Closed-loop poles: Laguerre MPC vs gamma-LQR",
                    &designed,
                ),
            ),
        ];
        for (i, (stem, fig)) in figs.into_iter().enumerate() {
            save(fig, out, stem, &mut files)?;
            progress("figures", i + 1, total);
        }
        clock.lap("figures");
    }
    Ok(PaperRun {
        files,
        times: clock.times,
    })
}
