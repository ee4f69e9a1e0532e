//! The designs of [`crate::paper::designs`] side by side: each design's settings, its every
//! scenario's numbers and every claim decided on its runs (`summary.json` `designs`, the
//! "Designs compared" section of `summary.md`).

use super::claims::{claims, find, Claim};
use super::sections::{design_summary, scenario_summary, sig, DesignSummary, ScenarioSummary};
use crate::experiments::{ControllerKind, ExperimentContext, Scenario};
use crate::paper::designs::{Candidate, DesignSettings};
use crate::paper::outcome::ScenarioOutcome;
use serde::Serialize;
use std::fmt::Write as _;

/// One design's summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignComparison {
    /// `rig`, `printed`, `tuned` or `tuned-repetitive` ([`crate::paper::designs::DesignChoice`]).
    pub design: &'static str,
    pub label: &'static str,
    pub settings: DesignSettings,
    pub summary: DesignSummary,
    /// The LQG output weight matched to this design's MPC (its time at the limit in the
    /// saturation event).
    pub lqg_output_weight: f64,
    /// The LDV's measuring range of the bench (the decoder range that holds the saturation
    /// event, [`crate::experiments::Bench`]), m/s.
    pub ldv_range_m_s: f64,
    pub scenarios: Vec<ScenarioSummary>,
    pub claims: Vec<Claim>,
}

/// The summary of `candidate` run through `outcomes` on `ctx`.
pub(super) fn design_comparison(
    candidate: &Candidate,
    ctx: &ExperimentContext,
    outcomes: &[ScenarioOutcome],
) -> Result<DesignComparison, crate::experiments::ExperimentError> {
    let scenarios: Vec<ScenarioSummary> = outcomes.iter().map(scenario_summary).collect();
    let summary = design_summary(&candidate.designed);
    let claims = claims(&scenarios, &summary, ctx.setup().u_max);
    let mut settings = candidate.settings.clone();
    let round = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x = sig(*x));
    round(&mut settings.mode_weights);
    if let Some(p) = settings.predicted_attenuation_db.as_mut() {
        round(p);
    }
    if let Some(w) = settings.predicted_worst_db.as_mut() {
        w.iter_mut().for_each(|x| *x = sig(*x));
    }
    settings.gamma = sig(settings.gamma);
    settings.r_weight = sig(settings.r_weight);
    settings.rf = sig(settings.rf);
    Ok(DesignComparison {
        design: candidate.choice.name(),
        label: candidate.choice.label(),
        settings,
        summary,
        lqg_output_weight: sig(ctx.lqg()?.output_weight),
        ldv_range_m_s: sig(ctx.setup().output_range),
        scenarios,
        claims,
    })
}

/// `x` with 1 decimal, `-` when absent.
fn db(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:+.1}"))
}

fn ratio(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.3}"))
}

/// The "Designs compared" section of `summary.md`.
pub(super) fn comparison_markdown(w: &mut String, designs: &[DesignComparison]) {
    let _ = writeln!(
        w,
        "## Designs compared: the rig setting, the paper's printed settings, the tuned designs\n\n\
         The report above is the rig setting's. The paper's printed settings (Table 1, \
         `rf = 2e-4`) run on the same identified models; the tuned design is `avc tune`'s best, \
         searched from control-rate multisine FRFs (0–1000 Hz, the README's pipeline) without \
         the truth model, and, when that best has no internal model, the same search's best with \
         the repetitive internal model (the paper's method) beside it: only a design with one \
         has the saturation limit cycle the rollout remedy is for. Every design runs every \
         scenario with every controller (the PID gains are the rig setting's; the LQG is matched \
         to each design's MPC).\n"
    );
    let _ = writeln!(
        w,
        "| design | design plant | internal model | gamma | r_weight | rf | mode weights | full-loop radius (design model) | predicted by avc tune |\n|---|---|---|---|---|---|---|---|---|"
    );
    for d in designs {
        let s = &d.settings;
        let predicted = match (&s.predicted_attenuation_db, s.predicted_worst_db) {
            (Some(a), Some([wdb, whz])) => format!(
                "modes {} dB; worst {wdb:+.1} dB at {whz:.1} Hz",
                a.iter()
                    .map(|x| format!("{x:+.1}"))
                    .collect::<Vec<_>>()
                    .join(" / ")
            ),
            _ => "-".into(),
        };
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {:.4e} | {:.4e} | {} | {:.6} | {} |",
            d.label,
            s.plant_model,
            match d.summary.internal_model.join(", ") {
                m if m.is_empty() => "none".to_string(),
                m if m == s.internal_model => m,
                m => format!("{m} ({})", s.internal_model),
            },
            s.gamma,
            s.r_weight,
            s.rf,
            if s.mode_weights.is_empty() {
                "-".to_string()
            } else {
                format!("{:?}", s.mode_weights)
            },
            d.summary.full_loop_spectral_radius,
            predicted
        );
    }
    let _ = writeln!(
        w,
        "\nThe MPC of each design (random: attenuation of modes 1/2/3, the worst amplification, \
         FRF RMS over 0–800 Hz closed / open, time at the limit; pulse, chirp: output RMS closed \
         / open; saturation: the LDV range the bench measures the event on, output RMS closed / open of the MPC with the rollout remedy, of the paper's saturation handling and \
         of the clipped LQG, and the two MPCs' time at the limit):\n"
    );
    let _ = writeln!(
        w,
        "| design | random modes 1/2/3 (dB) | worst amplification | FRF RMS / open | at limit (s) | pulse RMS / open | chirp RMS / open | LDV range (m/s) | saturation: MPC / MPC-paper / LQG | MPC / MPC-paper at limit (s) |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for d in designs {
        let at = |s: Scenario, k: ControllerKind| find(&d.scenarios, s, k);
        let random = at(Scenario::Random, ControllerKind::Mpc);
        let modes = random.map_or_else(
            || "-".into(),
            |c| {
                c.attenuation
                    .iter()
                    .take(3)
                    .map(|m| db(m.attenuation_db))
                    .collect::<Vec<_>>()
                    .join(" / ")
            },
        );
        let worst = random.and_then(|c| c.worst_amplification).map_or_else(
            || "none".into(),
            |[a, b, x]| format!("{x:+.1} dB at {a:.0}–{b:.0} Hz"),
        );
        let rms = |s, k| at(s, k).and_then(|c| c.rms_ratio);
        let limit =
            |s, k| at(s, k).map_or_else(|| "-".into(), |c| format!("{:.3}", c.saturation_s));
        let _ = writeln!(
            w,
            "| {} | {modes} | {worst} | {} | {} | {} | {} | {} | {} / {} / {} | {} / {} |",
            d.label,
            ratio(random.and_then(|c| c.band_rms_ratio)),
            random.map_or_else(|| "-".into(), |c| format!("{:.3}", c.saturation_s)),
            ratio(rms(Scenario::Pulse, ControllerKind::Mpc)),
            ratio(rms(Scenario::Chirp, ControllerKind::Mpc)),
            d.ldv_range_m_s,
            ratio(rms(Scenario::Saturation, ControllerKind::Mpc)),
            ratio(rms(Scenario::Saturation, ControllerKind::MpcPaper)),
            ratio(rms(Scenario::Saturation, ControllerKind::Lqg)),
            limit(Scenario::Saturation, ControllerKind::Mpc),
            limit(Scenario::Saturation, ControllerKind::MpcPaper),
        );
    }
    let _ = writeln!(
        w,
        "\nThe paper's claims decided on each design's runs (`summary.json` `designs[].claims` \
         has the evidence):\n"
    );
    let _ = writeln!(
        w,
        "| claim | {} |\n|---|{}",
        designs
            .iter()
            .map(|d| d.label)
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(designs.len())
    );
    if let Some(first) = designs.first() {
        for (i, c) in first.claims.iter().enumerate() {
            let cells: Vec<&str> = designs
                .iter()
                .map(|d| match d.claims.get(i) {
                    Some(x) if x.reproduced => "yes",
                    Some(_) => "no",
                    None => "-",
                })
                .collect();
            let _ = writeln!(w, "| {} | {} |", c.claim, cells.join(" | "));
        }
    }
    let _ = writeln!(w);
}
