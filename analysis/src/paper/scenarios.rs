//! One scenario of the study simulated with every controller and evaluated ([`run_one`]),
//! each run timed ([`Clock`]); the same for every design [`super::designs`] compares.

use super::error::PaperError;
use super::outcome::ScenarioOutcome;
use super::summary::{LoopStepTime, StageTime, Timing};
use crate::evaluate::{controller_frfs, evaluate, AnalyzeSettings};
use crate::experiments::{run_scenario, ControllerKind, ExperimentContext, Scenario};
use std::time::Instant;

/// The wall times of the stages and of every run.
pub(super) struct Clock {
    pub(super) timing: Timing,
    start: Instant,
}

impl Clock {
    pub(super) fn new() -> Self {
        Clock {
            timing: Timing::default(),
            start: Instant::now(),
        }
    }
    pub(super) fn lap(&mut self, stage: &str) {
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

/// Simulate one scenario with every controller, timing each run, and evaluate it; `label` names
/// it in the progress and the times (the scenario's name, prefixed by the design's for an
/// alternative design).
pub(super) fn run_one(
    ctx: &ExperimentContext,
    scenario: Scenario,
    label: &str,
    clock: &mut Clock,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<ScenarioOutcome, PaperError> {
    let name = scenario.name();
    let kinds = ControllerKind::ALL;
    let steps = ctx.disturbance(scenario, None)?.len();
    let mut last = Instant::now();
    let mut per_run = Vec::with_capacity(kinds.len());
    progress(label, 0, kinds.len() + 1);
    let set = run_scenario(ctx, scenario, &kinds, &mut |done, total| {
        let now = Instant::now();
        per_run.push((now - last).as_secs_f64());
        last = now;
        progress(label, done, total + 1);
    })?;
    for (kind, seconds) in kinds.iter().zip(per_run) {
        clock.timing.loop_steps.push(LoopStepTime {
            scenario: label.to_string(),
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
    progress(label, kinds.len() + 1, kinds.len() + 1);
    clock.lap(label);
    Ok(ScenarioOutcome {
        scenario,
        set,
        results: evaluation.results,
        closed: evaluation.closed,
        controller,
    })
}
