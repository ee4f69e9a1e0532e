//! The study of the paper end to end (`avc paper`): rig measurements -> FRFs and coherence ->
//! identification of the 6-state plant and the 12th-order disturbance model -> repetitive MPC
//! design -> every closed-loop scenario -> evaluation -> figures and tables.
//!
//! - [`stages`]: measure, identify, design;
//! - [`designs`]: the designs compared — the rig setting (the report's main design), the
//!   paper's printed settings, `avc tune`'s best design from control-rate multisine FRFs and its
//!   best with the repetitive internal model — each through every scenario (`scenarios`: one
//!   scenario with every controller, timed);
//! - [`model_figures`]: Figs. 3–5, the singular values, the pole map;
//! - [`figure_set`]: which figure shows what, under which file name;
//! - the figures of one scenario's runs come from [`crate::report`] (also `avc report`);
//! - [`summary`]: `summary.json` (deterministic) and `summary.md`, the paper's claims decided by
//!   computed comparisons, and `timing.json` (wall clock, the only non-deterministic output).
//!
//! [`run_paper`] reports progress through a callback `(stage, done, total)`; it writes every
//! file through [`avc_ident::fsio::write_atomic`]. Everything but `timing.json` is the same,
//! byte for byte, on every run: fixed seeds, no timestamps, ordered collections only (so
//! `timing.json` is the one file of `reports/paper/` git ignores).

pub mod designs;
mod error;
pub mod figure_set;
pub mod model_figures;
mod outcome;
mod scenarios;
pub mod stages;
pub mod summary;

use crate::experiments::{BaselineSettings, ExperimentContext, Scenario};
use designs::Compared;
pub use error::PaperError;
pub use outcome::ScenarioOutcome;
use scenarios::{run_one, Clock};
use stages::Setting;
use std::path::{Path, PathBuf};
pub use summary::{LoopStepTime, StageTime, Timing};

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

/// Progress callback: `(stage, done, total)`.
pub type Progress<'a> = &'a mut dyn FnMut(&str, usize, usize);

/// The result of [`run_paper`]: the files written and the measured times.
#[derive(Clone, Debug)]
pub struct PaperRun {
    pub files: Vec<PathBuf>,
    pub timing: Timing,
}

/// Run the whole study into `out` (created if needed): the stages of the module documentation,
/// then `summary.json`, `summary.md` and `timing.json`.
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

    progress("measure", 0, 1);
    let measured = stages::measure()?;
    progress("measure", 1, 1);
    clock.lap("measure");

    progress("identify", 0, 2);
    let plant = stages::identify(measured.plant.estimate.frf(), stages::PLANT)?;
    progress("identify", 1, 2);
    let dist = stages::identify(measured.disturbance.estimate.frf(), stages::DISTURBANCE)?;
    progress("identify", 2, 2);
    clock.lap("identify");

    progress("design", 0, 1);
    let rig = designs::hand_set(Setting::Rig, &measured.config, &plant, &dist)?;
    let designed = &rig.designed;
    progress("design", 1, 1);
    clock.lap("design");

    progress("baselines", 0, 2);
    let ctx = ExperimentContext::new(
        &measured.config,
        &designed.design,
        &BaselineSettings::default(),
    )?;
    // the baselines are tuned on first use: here, so that their time is this stage's
    ctx.pid()?;
    progress("baselines", 1, 2);
    ctx.lqg()?;
    progress("baselines", 2, 2);
    clock.lap("baselines");

    let outcomes = Scenario::ALL
        .iter()
        .map(|&s| run_one(&ctx, s, s.name(), &mut clock, progress))
        .collect::<Result<Vec<_>, _>>()?;

    // the other designs (module `designs`), through the same scenarios
    progress("printed: design", 0, 1);
    let mut candidates = vec![designs::hand_set(
        Setting::Printed,
        &measured.config,
        &plant,
        &dist,
    )?];
    progress("printed: design", 1, 1);
    progress("tuned: design", 0, 1);
    candidates.extend(designs::tuned(&measured.config, &dist)?);
    progress("tuned: design", 1, 1);
    clock.lap("alternative designs");
    let mut compared = Vec::new();
    for candidate in candidates {
        let name = candidate.choice.name();
        let alt = designs::context(&measured.config, &candidate.designed.design, &ctx)?;
        alt.lqg()?;
        clock.lap(&format!("{name}: baselines"));
        let outcomes = Scenario::ALL
            .iter()
            .map(|&s| {
                let label = format!("{name}: {}", s.name());
                run_one(&alt, s, &label, &mut clock, progress)
            })
            .collect::<Result<Vec<_>, _>>()?;
        compared.push(Compared {
            candidate,
            ctx: alt,
            outcomes,
        });
    }

    let mut files = Vec::new();
    if options.figures {
        let study = figure_set::Study {
            plant: &plant,
            dist: &dist,
            designed,
            outcomes: &outcomes,
            compared: &compared,
            amplifier_gain: measured.config.amplifier.gain,
        };
        figure_set::write_all(&study, out, &mut files, progress)?;
        clock.lap("figures");
    }

    progress("summary", 0, 1);
    let summary =
        summary::Summary::new(&measured, &plant, &dist, &rig, &ctx, &outcomes, &compared)?;
    files.extend(summary::write(&summary, out)?);
    progress("summary", 1, 1);
    clock.lap("summary");
    let timing = clock.timing;
    files.push(summary::write_timing(&timing, out)?);
    Ok(PaperRun { files, timing })
}
