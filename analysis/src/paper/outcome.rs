//! One scenario's runs with what was computed from them.

use crate::evaluate::Results;
use crate::experiments::Scenario;
use crate::runs::RunSet;
use avc_ident::spectral::FrfEstimate;

/// One scenario's runs and what was computed from them.
pub struct ScenarioOutcome {
    pub scenario: Scenario,
    pub set: RunSet,
    pub results: Results,
    /// Closed-loop FRF disturbance -> output per run ([`closed_loop_frfs`]).
    pub closed: Vec<(String, FrfEstimate)>,
    /// Controller FRF output -> actuators per run but `open` ([`controller_frfs`]).
    pub controller: Vec<(String, FrfEstimate)>,
}

impl ScenarioOutcome {
    /// The scenario's outcome in `all`.
    pub fn find(all: &[ScenarioOutcome], scenario: Scenario) -> Option<&ScenarioOutcome> {
        all.iter().find(|o| o.scenario == scenario)
    }
}
