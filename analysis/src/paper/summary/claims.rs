//! The paper's claims, each decided by a comparison of computed numbers (module
//! documentation of [`super`]).

use super::sections::{
    ControllerSummary, DesignSummary, ScenarioSummary, BEYOND_MODEL_BAND_HZ, FIRST_MODE_ZOOM_HZ,
    NOMINAL_BAND_HZ, SPILLOVER_ABOVE_HZ, UPPER_BAND_HZ,
};
use crate::evaluate::{AwayCoherence, AWAY_BANDS_HZ, COHERENCE_REQUIRED, SAT_TOL};
use crate::experiments::ControllerKind;
use crate::experiments::ControllerKind as K;
use crate::experiments::Scenario;
use serde::Serialize;

/// A mode counts as attenuated when its peak drops by at least this much, dB.
pub const ATTENUATED_DB: f64 = 1.0;
/// A mode counts as nearly undamped when its peak drops by less than this, dB.
pub const NEARLY_UNDAMPED_DB: f64 = 3.0;
/// The paper's largest control effort in the chirp test (Fig. 10: "restricted to maximum
/// 140 V"), V at the actuator.
pub const CHIRP_EFFORT_V: f64 = 140.0;
/// The paper's reduction of the optimisation variables by the Laguerre parameterisation, %.
pub const FEWER_VARIABLES_PCT: f64 = 75.0;
/// Coherence "close to one" (Fig. 13's 14–18 Hz subplot): the smallest over the band.
pub const CLOSE_TO_ONE: f64 = 0.9;
/// A controller FRF peak lies "at" a mode when within this relative distance of it.
pub const PEAK_AT_MODE: f64 = 0.15;

/// One of the paper's claims and whether the run reproduced it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    pub claim: &'static str,
    pub reproduced: bool,
    /// The numbers compared.
    pub evidence: String,
    /// Where this run departs from the paper's setting (a remedy, a tuning), what the paper's
    /// own setting gives; `None` where the run uses the paper's setting.
    pub paper_setting: Option<String>,
}

impl Claim {
    fn new(claim: &'static str, reproduced: bool, evidence: String) -> Self {
        Claim {
            claim,
            reproduced,
            evidence,
            paper_setting: None,
        }
    }
}

/// The summary of one controller in one scenario.
pub(super) fn find(
    scenarios: &[ScenarioSummary],
    scenario: Scenario,
    controller: ControllerKind,
) -> Option<&ControllerSummary> {
    scenarios
        .iter()
        .find(|s| s.scenario == scenario.name())?
        .controllers
        .iter()
        .find(|c| c.controller == controller.name())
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

/// The claims of the module documentation, decided on `scenarios` and the design.
pub fn claims(scenarios: &[ScenarioSummary], design: &DesignSummary, u_max: f64) -> Vec<Claim> {
    let missing = |claim| Claim::new(claim, false, "not evaluated: a run is missing".into());
    let mut out = Vec::new();

    let c1 = "MPC and MPC+DRC attenuate the first three modes";
    out.push(
        match (
            find(scenarios, Scenario::Random, K::Mpc),
            find(scenarios, Scenario::Random, K::MpcDrc),
        ) {
            (Some(a), Some(b)) => {
                let ok = |c: &ControllerSummary| {
                    c.attenuation.len() >= 3
                        && c.attenuation[..3]
                            .iter()
                            .all(|m| m.attenuation_db.is_some_and(|db| db >= ATTENUATED_DB))
                };
                Claim::new(
                    c1,
                    ok(a) && ok(b),
                    format!(
                        "random, modes 1/2/3 (dB, >= {ATTENUATED_DB} needed): MPC {}, MPC+DRC {}",
                        fmt_db(a, 3),
                        fmt_db(b, 3)
                    ),
                )
            }
            _ => missing(c1),
        },
    );

    let c2 = "MPC+DRC attenuates more than MPC in the nominal band";
    out.push(
        match (
            find(scenarios, Scenario::Random, K::Mpc).and_then(|c| c.nominal_band_rms_ratio),
            find(scenarios, Scenario::Random, K::MpcDrc).and_then(|c| c.nominal_band_rms_ratio),
        ) {
            (Some(a), Some(b)) => Claim::new(
                c2,
                b < a && b < 1.0,
                format!(
                    "random, closed/open FRF RMS over {}-{} Hz: MPC+DRC {b:.4} vs MPC {a:.4}",
                    NOMINAL_BAND_HZ.lo_hz(),
                    NOMINAL_BAND_HZ.hi_hz()
                ),
            ),
            _ => missing(c2),
        },
    );

    let c3 = "PID leaves mode 2 nearly undamped and is worse than open loop somewhere above 400 Hz";
    out.push(match find(scenarios, Scenario::Random, K::Pid) {
        Some(p)
            if p.attenuation
                .get(1)
                .is_some_and(|m| m.attenuation_db.is_some()) =>
        {
            let mode2 = p.attenuation[1].attenuation_db.unwrap_or(f64::NAN);
            Claim::new(
                c3,
                mode2 < NEARLY_UNDAMPED_DB && p.spillover_bands > 0,
                format!(
                    "random: PID mode 2 attenuation {mode2:.1} dB (< {NEARLY_UNDAMPED_DB} needed); \
                     {} amplification band(s) > 1 dB reaching above {SPILLOVER_ABOVE_HZ} Hz{}",
                    p.spillover_bands,
                    p.spillover_worst_db
                        .map_or_else(String::new, |w| format!(" (worst {w:+.1} dB)"))
                ),
            )
        }
        _ => missing(c3),
    });

    let c4 =
        "In the saturation event the MPCs keep |u| <= 200 V while the clipped LQG attenuates less";
    out.push(
        match (
            find(scenarios, Scenario::Saturation, K::Mpc),
            find(scenarios, Scenario::Saturation, K::MpcDrc),
            find(scenarios, Scenario::Saturation, K::Lqg),
        ) {
            (Some(a), Some(b), Some(l)) => {
                let within = |c: &ControllerSummary| c.max_command_v <= u_max * (1.0 + SAT_TOL);
                let ratio = |c: &ControllerSummary| c.rms_ratio.unwrap_or(f64::NAN);
                let less = ratio(l) > ratio(a) && ratio(l) > ratio(b);
                let paper = find(scenarios, Scenario::Saturation, K::MpcPaper).map(|p| {
                    let remedy = if design.internal_model.is_empty() {
                        "this design has no internal model, so no limit cycle and no hand-over: \
                         its MPC keeps the clamped QP move"
                    } else {
                        "the MPCs here use the rollout fallback under saturation"
                    };
                    format!(
                        "{remedy}; with the \
                         paper's own formulation (first-move QP only, `mpc-paper`) the output \
                         RMS is {:.4} x open against the clipped LQG's {:.4}: {} (time at the \
                         limit {:.3} s, max |u_cmd| {:.1} V)",
                        ratio(p),
                        ratio(l),
                        match (ratio(p) < ratio(l), less) {
                            (true, true) => "the claim holds with it too",
                            (true, false) => "the claim holds with it, not with the remedy",
                            (false, true) => "the claim does not hold with it, only with the remedy",
                            (false, false) => "the claim does not hold with it either",
                        },
                        p.saturation_s,
                        p.max_command_v
                    )
                });
                Claim {
                    claim: c4,
                    reproduced: within(a) && within(b) && less,
                    paper_setting: paper,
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
    out.extend(further_claims(scenarios, design));
    out
}

/// Claims 6–12 of the module documentation.
fn further_claims(scenarios: &[ScenarioSummary], design: &DesignSummary) -> Vec<Claim> {
    let missing = |claim| Claim::new(claim, false, "not evaluated: a run is missing".into());
    let mut out = Vec::new();

    let c = "MPC beats PID at the fundamental (pulse, Fig. 6)";
    let first = |c: &ControllerSummary| c.attenuation.first().and_then(|m| m.attenuation_db);
    out.push(
        match (
            find(scenarios, Scenario::Pulse, K::Mpc),
            find(scenarios, Scenario::Pulse, K::Pid),
        ) {
            (Some(m), Some(p)) => match (first(m), first(p)) {
                (Some(am), Some(ap)) => Claim::new(
                    c,
                    am > ap,
                    format!(
                        "pulse, mode 1 attenuation MPC {am:+.1} dB vs PID {ap:+.1} dB; output RMS \
                         / open MPC {} vs PID {}",
                        opt4(m.rms_ratio),
                        opt4(p.rms_ratio)
                    ),
                ),
                _ => missing(c),
            },
            _ => missing(c),
        },
    );

    let c = "MPC beats PID at the higher frequencies (chirp, Fig. 9)";
    out.push(
        match (
            find(scenarios, Scenario::Chirp, K::Mpc).and_then(|c| c.upper_band_rms_ratio),
            find(scenarios, Scenario::Chirp, K::MpcDrc).and_then(|c| c.upper_band_rms_ratio),
            find(scenarios, Scenario::Chirp, K::Pid).and_then(|c| c.upper_band_rms_ratio),
        ) {
            (Some(m), Some(d), Some(p)) => Claim::new(
                c,
                m < p && d < p,
                format!(
                    "chirp, closed/open FRF RMS over {}-{} Hz: MPC {m:.4}, MPC+DRC {d:.4} vs PID \
                     {p:.4}",
                    UPPER_BAND_HZ.lo_hz(),
                    UPPER_BAND_HZ.hi_hz()
                ),
            ),
            _ => missing(c),
        },
    );

    let c = "The MPCs' control efforts stay below 140 V in the chirp test (Fig. 10)";
    out.push(
        match (
            find(scenarios, Scenario::Chirp, K::Mpc),
            find(scenarios, Scenario::Chirp, K::MpcDrc),
        ) {
            (Some(m), Some(d)) => Claim::new(
                c,
                m.max_applied_v <= CHIRP_EFFORT_V && d.max_applied_v <= CHIRP_EFFORT_V,
                format!(
                    "chirp, largest applied |u| at the actuator: MPC {:.1} V, MPC+DRC {:.1} V \
                     (<= {CHIRP_EFFORT_V} V needed)",
                    m.max_applied_v, d.max_applied_v
                ),
            ),
            _ => missing(c),
        },
    );

    let c = "The Laguerre parameterisation needs 75 % fewer decision variables";
    let fewer = 100.0
        * (1.0 - design.decision_variables as f64 / design.conventional_decision_variables as f64);
    out.push(Claim::new(
        c,
        (fewer - FEWER_VARIABLES_PCT).abs() < 0.5,
        format!(
            "{} Laguerre coefficients vs N m = {} moves: {fewer:.1} % fewer",
            design.decision_variables, design.conventional_decision_variables
        ),
    ));

    let c = "The MPCs' closed-loop coherence is close to 1 at 14-18 Hz, the PID's is not (Fig. 13)";
    let zoom =
        |name: K| find(scenarios, Scenario::Random, name).and_then(|c| c.first_mode_coherence);
    out.push(match (zoom(K::Mpc), zoom(K::MpcDrc), zoom(K::Pid)) {
        (Some(m), Some(d), Some(p)) => Claim::new(
            c,
            m[0] >= CLOSE_TO_ONE && d[0] >= CLOSE_TO_ONE && p[0] < m[0].min(d[0]),
            format!(
                "random, {}-{} Hz, smallest / median coherence: MPC {:.3} / {:.3}, MPC+DRC {:.3} \
                 / {:.3}, PID {:.3} / {:.3} (MPCs >= {CLOSE_TO_ONE} and PID lower needed)",
                FIRST_MODE_ZOOM_HZ.lo_hz(),
                FIRST_MODE_ZOOM_HZ.hi_hz(),
                m[0],
                m[1],
                d[0],
                d[1],
                p[0],
                p[1]
            ),
        ),
        _ => missing(c),
    });

    let c = "The MPC acts at the first two modes (the two peaks of its FRF, Fig. 14)";
    let random = find(scenarios, Scenario::Random, K::Mpc);
    out.push(match random {
        Some(m) if m.attenuation.len() >= 2 && !m.controller_peaks_hz.is_empty() => {
            let modes = [m.attenuation[0].mode_hz, m.attenuation[1].mode_hz];
            let at = |f: f64, mode: f64| (f / mode - 1.0).abs() <= PEAK_AT_MODE;
            let peaks = &m.controller_peaks_hz;
            let ok = peaks.len() == 2 && modes.iter().all(|&md| peaks.iter().any(|&f| at(f, md)));
            Claim::new(
                c,
                ok,
                format!(
                    "random, MPC controller FRF ldv -> actuators (coherent lines, {}-{} Hz): \
                     largest peaks at {} Hz; modes {:.1} and {:.1} Hz (within {:.0} % needed)",
                    NOMINAL_BAND_HZ.lo_hz(),
                    NOMINAL_BAND_HZ.hi_hz(),
                    peaks
                        .iter()
                        .map(|f| format!("{f:.1}"))
                        .collect::<Vec<_>>()
                        .join(" and "),
                    modes[0],
                    modes[1],
                    100.0 * PEAK_AT_MODE
                ),
            )
        }
        _ => missing(c),
    });

    let c = "The MPCs attenuate beyond the plant model's band (250-800 Hz)";
    out.push(
        match (
            find(scenarios, Scenario::Random, K::Mpc).and_then(|c| c.beyond_model_band_rms_ratio),
            find(scenarios, Scenario::Random, K::MpcDrc)
                .and_then(|c| c.beyond_model_band_rms_ratio),
        ) {
            (Some(m), Some(d)) => Claim::new(
                c,
                m < 1.0 && d < 1.0,
                format!(
                    "random, closed/open FRF RMS over {}-{} Hz: MPC {m:.4}, MPC+DRC {d:.4} (< 1 \
                     needed)",
                    BEYOND_MODEL_BAND_HZ.lo_hz(),
                    BEYOND_MODEL_BAND_HZ.hi_hz()
                ),
            ),
            _ => missing(c),
        },
    );
    out
}

fn opt4(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.4}"))
}

/// Claim 5 of the module documentation.
pub(super) fn coherence_claim(scenarios: &[ScenarioSummary]) -> Claim {
    let claim = "The closed-loop FRF measurements are coherent (> 0.9) away from resonances and anti-resonances";
    let whole = |c: &ControllerSummary| {
        c.coherence_away
            .iter()
            .find(|b| {
                (b.start_hz, b.end_hz) == (AWAY_BANDS_HZ[0].lo_hz(), AWAY_BANDS_HZ[0].hi_hz())
            })
            .copied()
    };
    let random = scenarios
        .iter()
        .find(|s| s.scenario == Scenario::Random.name());
    let rows: Vec<(String, AwayCoherence)> = random
        .map(|s| {
            s.controllers
                .iter()
                .filter_map(|c| whole(c).map(|b| (c.controller.clone(), b)))
                .collect()
        })
        .unwrap_or_default();
    if rows.is_empty() || rows.len() < random.map_or(0, |s| s.controllers.len()) {
        return Claim::new(claim, false, "not evaluated: a run is missing".into());
    }
    Claim::new(
        claim,
        rows.iter().all(|(_, b)| b.min > COHERENCE_REQUIRED),
        format!(
            "random, {}-{} Hz, lines away from resonances and anti-resonances: smallest \
             coherence (at Hz) / share above {COHERENCE_REQUIRED}: {}",
            AWAY_BANDS_HZ[0].lo_hz(),
            AWAY_BANDS_HZ[0].hi_hz(),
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
    )
}
