//! [`Summary`]: everything `summary.json` holds.

use super::claims::Claim;
use super::comparison::{design_comparison, DesignComparison};
use super::sections::{
    baseline_summary, ident_summary, sig, BaselineSummary, DesignSummary, IdentSummary,
    ScenarioSummary, TruthMode,
};
use crate::experiments::{ExperimentContext, ExperimentError};
use crate::paper::designs::{Candidate, Compared};
use crate::paper::figure_set::FIGURES;
use crate::paper::outcome::ScenarioOutcome;
use crate::paper::stages::{IdentifiedModel, Measured};
use serde::Serialize;

/// Everything `summary.json` holds (module documentation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub format: &'static str,
    pub truth_modes: Vec<TruthMode>,
    pub identification: Vec<IdentSummary>,
    pub design: DesignSummary,
    pub baselines: BaselineSummary,
    pub scenarios: Vec<ScenarioSummary>,
    pub claims: Vec<Claim>,
    /// The rig setting (the design above), the paper's printed settings and the tuned design,
    /// each through every scenario ([`crate::paper::designs`]).
    pub designs: Vec<DesignComparison>,
    /// The figure files (PNG and SVG of each stem).
    pub figures: Vec<String>,
}

impl Summary {
    /// Collect the summary of a finished study.
    pub fn new(
        measured: &Measured,
        plant: &IdentifiedModel,
        dist: &IdentifiedModel,
        rig: &Candidate,
        ctx: &ExperimentContext,
        outcomes: &[ScenarioOutcome],
        compared: &[Compared],
    ) -> Result<Self, ExperimentError> {
        let truth: Vec<TruthMode> = measured
            .truth
            .natural_frequencies_hz()
            .iter()
            .zip(&measured.truth.zeta)
            .map(|(f, z)| TruthMode {
                freq_hz: sig(*f),
                zeta: sig(*z),
            })
            .collect();
        // the rig setting is the report's main design: its comparison entry holds the numbers
        let main = design_comparison(rig, ctx, outcomes)?;
        let (design, scenarios, claims) = (
            main.summary.clone(),
            main.scenarios.clone(),
            main.claims.clone(),
        );
        let mut designs = vec![main];
        for c in compared {
            designs.push(design_comparison(&c.candidate, &c.ctx, &c.outcomes)?);
        }
        Ok(Summary {
            format: "avc-paper-summary-4",
            identification: vec![ident_summary(plant, &truth), ident_summary(dist, &truth)],
            truth_modes: truth,
            design,
            baselines: baseline_summary(ctx)?,
            claims,
            scenarios,
            designs,
            figures: FIGURES
                .iter()
                .flat_map(|f| [format!("{}.png", f.stem), format!("{}.svg", f.stem)])
                .collect(),
        })
    }

    /// The pretty JSON text (fixed field order, trailing newline).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("the summary serialises");
        s.push('\n');
        s
    }
}
