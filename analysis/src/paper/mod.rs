//! The study of the paper end to end (`avc paper`): rig measurements -> FRFs and coherence ->
//! identification of the 6-state plant and the 12th-order disturbance model -> repetitive MPC
//! design -> every closed-loop scenario -> evaluation -> figures and tables.
//!
//! - [`stages`]: measure, identify, design;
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

mod error;
pub mod figure_set;
pub mod model_figures;
mod outcome;
pub mod stages;
pub mod summary;

use crate::evaluate::{controller_frfs, evaluate, AnalyzeSettings};
use crate::experiments::{
    run_scenario, BaselineSettings, ControllerKind, ExperimentContext, Scenario,
};
pub use error::PaperError;
pub use outcome::ScenarioOutcome;
use std::path::{Path, PathBuf};
use std::time::Instant;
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

struct Clock {
    timing: Timing,
    start: Instant,
}

impl Clock {
    fn new() -> Self {
        Clock {
            timing: Timing::default(),
            start: Instant::now(),
        }
    }
    fn lap(&mut self, stage: &str) {
        let now = Instant::now();
        self.timing.stages.push(StageTime {
            stage: stage.to_string(),
            seconds: (now - self.start).as_secs_f64(),
        });
        self.start = now;
    }
}

/// The Welch plan of a scenario's closed-loop FRFs: the paper's (0.125 Hz lines) for `random`,
/// the automatic one ([`crate::evaluate::auto_nperseg`]) for the shorter transient scenarios.
fn analyze_settings(ctx: &ExperimentContext, scenario: Scenario) -> AnalyzeSettings {
    AnalyzeSettings {
        nperseg: (scenario == Scenario::Random).then(|| ctx.welch().nperseg),
        ..AnalyzeSettings::default()
    }
}

/// Simulate one scenario with every controller, timing each run, and evaluate it.
fn run_one(
    ctx: &ExperimentContext,
    scenario: Scenario,
    clock: &mut Clock,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<ScenarioOutcome, PaperError> {
    let name = scenario.name();
    let kinds = ControllerKind::ALL;
    let steps = ctx.disturbance(scenario, None)?.len();
    let mut last = Instant::now();
    let mut per_run = Vec::with_capacity(kinds.len());
    progress(name, 0, kinds.len() + 1);
    let set = run_scenario(ctx, scenario, &kinds, &mut |done, total| {
        let now = Instant::now();
        per_run.push((now - last).as_secs_f64());
        last = now;
        progress(name, done, total + 1);
    })?;
    for (kind, seconds) in kinds.iter().zip(per_run) {
        clock.timing.loop_steps.push(LoopStepTime {
            scenario: name.to_string(),
            controller: kind.name().to_string(),
            steps,
            mean_us: 1e6 * seconds / steps.max(1) as f64,
        });
    }
    let eval = |source| PaperError::Eval {
        scenario: name,
        source,
    };
    let settings = analyze_settings(ctx, scenario);
    let evaluation = evaluate(&set, &settings).map_err(eval)?;
    let controller = controller_frfs(&set, &evaluation.plan).map_err(eval)?;
    progress(name, kinds.len() + 1, kinds.len() + 1);
    clock.lap(name);
    Ok(ScenarioOutcome {
        scenario,
        set,
        results: evaluation.results,
        closed: evaluation.closed,
        controller,
    })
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
    let designed = stages::design(&measured.config, &plant.model, &dist.model)?;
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
        .map(|&s| run_one(&ctx, s, &mut clock, progress))
        .collect::<Result<Vec<_>, _>>()?;

    let mut files = Vec::new();
    if options.figures {
        let study = figure_set::Study {
            plant: &plant,
            dist: &dist,
            designed: &designed,
            outcomes: &outcomes,
            amplifier_gain: measured.config.amplifier.gain,
        };
        figure_set::write_all(&study, out, &mut files, progress)?;
        clock.lap("figures");
    }

    progress("summary", 0, 1);
    let summary = summary::Summary::new(&measured, &plant, &dist, &designed, &ctx, &outcomes)?;
    files.extend(summary::write(&summary, out)?);
    progress("summary", 1, 1);
    clock.lap("summary");
    let timing = clock.timing;
    files.push(summary::write_timing(&timing, out)?);
    Ok(PaperRun { files, timing })
}
