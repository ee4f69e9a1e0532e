//! The paper's claims, each decided by a comparison of computed numbers (module
//! documentation of [`super`]).

use super::sections::{ControllerSummary, ScenarioSummary, NOMINAL_BAND_HZ, SPILLOVER_ABOVE_HZ};
use crate::evaluate::{AwayCoherence, AWAY_BANDS_HZ, COHERENCE_REQUIRED, SAT_TOL};
use serde::Serialize;

/// A mode counts as attenuated when its peak drops by at least this much, dB.
pub const ATTENUATED_DB: f64 = 1.0;
/// A mode counts as nearly undamped when its peak drops by less than this, dB.
pub const NEARLY_UNDAMPED_DB: f64 = 3.0;

/// One of the paper's claims and whether the run reproduced it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    pub claim: &'static str,
    pub reproduced: bool,
    /// The numbers compared.
    pub evidence: String,
}

pub(super) fn find<'a>(
    scenarios: &'a [ScenarioSummary],
    scenario: &str,
    controller: &str,
) -> Option<&'a ControllerSummary> {
    scenarios
        .iter()
        .find(|s| s.scenario == scenario)?
        .controllers
        .iter()
        .find(|c| c.controller == controller)
}

pub(super) fn fmt_db(c: &ControllerSummary, modes: usize) -> String {
    c.attenuation
        .iter()
        .take(modes)
        .map(|m| {
            m.attenuation_db
                .map_or_else(|| "-".into(), |db| format!("{db:.1}"))
        })
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The four claims of the module documentation, decided on `scenarios`.
pub fn claims(scenarios: &[ScenarioSummary], u_max: f64) -> Vec<Claim> {
    let missing = |claim| Claim {
        claim,
        reproduced: false,
        evidence: "not evaluated: a run is missing".into(),
    };
    let mut out = Vec::new();

    let c1 = "MPC and MPC+DRC attenuate the first three modes";
    out.push(
        match (
            find(scenarios, "random", "mpc"),
            find(scenarios, "random", "mpc-drc"),
        ) {
            (Some(a), Some(b)) => {
                let ok = |c: &ControllerSummary| {
                    c.attenuation.len() >= 3
                        && c.attenuation[..3]
                            .iter()
                            .all(|m| m.attenuation_db.is_some_and(|db| db >= ATTENUATED_DB))
                };
                Claim {
                    claim: c1,
                    reproduced: ok(a) && ok(b),
                    evidence: format!(
                        "random, modes 1/2/3 (dB, >= {ATTENUATED_DB} needed): MPC {}, MPC+DRC {}",
                        fmt_db(a, 3),
                        fmt_db(b, 3)
                    ),
                }
            }
            _ => missing(c1),
        },
    );

    let c2 = "MPC+DRC attenuates more than MPC in the nominal band";
    out.push(
        match (
            find(scenarios, "random", "mpc").and_then(|c| c.nominal_band_rms_ratio),
            find(scenarios, "random", "mpc-drc").and_then(|c| c.nominal_band_rms_ratio),
        ) {
            (Some(a), Some(b)) => Claim {
                claim: c2,
                reproduced: b < a && b < 1.0,
                evidence: format!(
                    "random, closed/open FRF RMS over {}-{} Hz: MPC+DRC {b:.4} vs MPC {a:.4}",
                    NOMINAL_BAND_HZ.0, NOMINAL_BAND_HZ.1
                ),
            },
            _ => missing(c2),
        },
    );

    let c3 = "PID leaves mode 2 nearly undamped and is worse than open loop somewhere above 400 Hz";
    out.push(match find(scenarios, "random", "pid") {
        Some(p)
            if p.attenuation
                .get(1)
                .is_some_and(|m| m.attenuation_db.is_some()) =>
        {
            let mode2 = p.attenuation[1].attenuation_db.unwrap_or(f64::NAN);
            Claim {
                claim: c3,
                reproduced: mode2 < NEARLY_UNDAMPED_DB && p.spillover_bands > 0,
                evidence: format!(
                    "random: PID mode 2 attenuation {mode2:.1} dB (< {NEARLY_UNDAMPED_DB} needed); \
                     {} amplification band(s) > 1 dB reaching above {SPILLOVER_ABOVE_HZ} Hz{}",
                    p.spillover_bands,
                    p.spillover_worst_db
                        .map_or_else(String::new, |w| format!(" (worst {w:+.1} dB)"))
                ),
            }
        }
        _ => missing(c3),
    });

    let c4 =
        "In the saturation event the MPCs keep |u| <= 200 V while the clipped LQG attenuates less";
    out.push(
        match (
            find(scenarios, "saturation", "mpc"),
            find(scenarios, "saturation", "mpc-drc"),
            find(scenarios, "saturation", "lqg"),
        ) {
            (Some(a), Some(b), Some(l)) => {
                let within = |c: &ControllerSummary| c.max_command_v <= u_max * (1.0 + SAT_TOL);
                let ratio = |c: &ControllerSummary| c.rms_ratio.unwrap_or(f64::NAN);
                let less = ratio(l) > ratio(a) && ratio(l) > ratio(b);
                Claim {
                    claim: c4,
                    reproduced: within(a) && within(b) && less,
                    evidence: format!(
                        "saturation: max |u_cmd| MPC {:.1} V, MPC+DRC {:.1} V, LQG {:.1} V \
                         (limit {u_max} V); output RMS / open: LQG {:.4}, MPC {:.4}, MPC+DRC {:.4}; \
                         time at the limit LQG {:.3} s, MPC {:.3} s",
                        a.max_command_v,
                        b.max_command_v,
                        l.max_command_v,
                        ratio(l),
                        ratio(a),
                        ratio(b),
                        l.saturation_s,
                        a.saturation_s
                    ),
                }
            }
            _ => missing(c4),
        },
    );
    out.push(coherence_claim(scenarios));
    out
}

/// Claim 5 of the module documentation.
pub(super) fn coherence_claim(scenarios: &[ScenarioSummary]) -> Claim {
    let claim = "The closed-loop FRF measurements are coherent (> 0.9) away from resonances and anti-resonances";
    let whole = |c: &ControllerSummary| {
        c.coherence_away
            .iter()
            .find(|b| (b.start_hz, b.end_hz) == AWAY_BANDS_HZ[0])
            .copied()
    };
    let random = scenarios.iter().find(|s| s.scenario == "random");
    let rows: Vec<(String, AwayCoherence)> = random
        .map(|s| {
            s.controllers
                .iter()
                .filter_map(|c| whole(c).map(|b| (c.controller.clone(), b)))
                .collect()
        })
        .unwrap_or_default();
    if rows.is_empty() || rows.len() < random.map_or(0, |s| s.controllers.len()) {
        return Claim {
            claim,
            reproduced: false,
            evidence: "not evaluated: a run is missing".into(),
        };
    }
    Claim {
        claim,
        reproduced: rows.iter().all(|(_, b)| b.min > COHERENCE_REQUIRED),
        evidence: format!(
            "random, {}-{} Hz, lines away from resonances and anti-resonances: smallest \
             coherence (at Hz) / share above {COHERENCE_REQUIRED}: {}",
            AWAY_BANDS_HZ[0].0,
            AWAY_BANDS_HZ[0].1,
            rows.iter()
                .map(|(c, b)| format!(
                    "{c} {:.3} ({:.1}) / {:.1} %",
                    b.min,
                    b.min_hz,
                    100.0 * b.fraction_above_0_9
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
