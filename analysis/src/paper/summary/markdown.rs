//! `summary.md`: the numbers of [`Summary`] as tables (no wall-clock number: those go to
//! `timing.json` and the terminal, so the committed report stays the same on every machine).

use super::comparison::comparison_markdown;
use super::document::Summary;
use super::sections::{ScenarioSummary, NOMINAL_BAND_HZ};
use crate::evaluate::{AWAY_BANDS_HZ, COHERENCE_REQUIRED};
use crate::experiments::Scenario;
use crate::paper::figure_set::FIGURES;
use std::fmt::Write as _;

impl Summary {
    /// The markdown report: the same numbers as tables (byte-identical on rerun).
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let w = &mut s;
        let _ = writeln!(w, "# avc paper: summary\n");
        let _ = writeln!(
            w,
            "Produced by `cargo run --release -- paper`. Every number below comes from the run; \
             `summary.json` holds the same numbers; both are byte-identical on rerun (the wall \
             times go to the terminal and `timing.json`, outside git).\n"
        );
        let _ = writeln!(w, "## The paper's claims\n");
        let _ = writeln!(
            w,
            "| claim | reproduced | evidence | the paper's own setting, where this run departs from it |\n|---|---|---|---|"
        );
        for c in &self.claims {
            let _ = writeln!(
                w,
                "| {} | **{}** | {} | {} |",
                cell(c.claim),
                if c.reproduced { "yes" } else { "no" },
                cell(&c.evidence),
                c.paper_setting.as_deref().map_or_else(|| "-".into(), cell)
            );
        }
        let _ = writeln!(w, "\n## Identification (virtual rig measurements)\n");
        for id in &self.identification {
            let _ = writeln!(
                w,
                "**{}**: order {}, {} block rows, {} lines {}–{} Hz, singular-value gap \
                 sigma_{}/sigma_{} = {:.1}; fit (relative FRF error) {} dB overall ({}).\n",
                id.model,
                id.order,
                id.block_rows,
                id.lines,
                id.band_hz.lo_hz(),
                id.band_hz.hi_hz(),
                id.order,
                id.order + 1,
                id.singular_value_gap,
                fmt2(id.fit_overall_db),
                id.fit
                    .iter()
                    .map(|f| format!("{} {} dB", f.channel, fmt2(f.error_db)))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let _ = writeln!(
                w,
                "| mode (Hz) | damping (%) | truth (Hz) | truth damping (%) | frequency error (%) |\n|---|---|---|---|---|"
            );
            for m in &id.modes {
                let _ = writeln!(
                    w,
                    "| {:.3} | {:.3} | {:.3} | {:.3} | {:+.3} |",
                    m.freq_hz,
                    100.0 * m.zeta,
                    m.truth_freq_hz,
                    100.0 * m.truth_zeta,
                    m.freq_error_pct
                );
            }
            let _ = writeln!(w);
        }
        let d = &self.design;
        let _ = writeln!(w, "## Repetitive MPC design\n");
        let _ = writeln!(
            w,
            "ts = {} s; internal model {} ({} augmented states); {} decision variables \
             (Laguerre) vs {} (conventional N m); spectral radius of A_aug - B_aug K {:.6} \
             (gamma-LQR {:.6}, gain error {:.2e}, eigenvalue distance {:.2e}); Kalman predictor \
             A_aug - Kf C_aug {:.6}; complete loop {:.7}; first-move constraints |u| <= {:?} (design units, DAQ volts).\n",
            d.ts_s,
            d.internal_model.join(", "),
            d.augmented_states,
            d.decision_variables,
            d.conventional_decision_variables,
            d.mpc_spectral_radius,
            d.lqr_spectral_radius,
            d.gain_error_vs_lqr,
            d.eigenvalue_distance_vs_lqr,
            d.observer_spectral_radius,
            d.full_loop_spectral_radius,
            d.u_max_design
        );
        let _ = writeln!(
            w,
            "Kalman poles (z): {}.\n",
            d.kalman_poles
                .iter()
                .map(|p| format!("{:.4}{:+.4}j", p.re, p.im))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let b = &self.baselines;
        let _ = writeln!(w, "## Baselines and amplitudes\n");
        let _ = writeln!(
            w,
            "PID [Kp, Ki, Kd] per actuator: {}; roll-off per actuator: {}; pulse-test RMS over \
             open loop {}; its loop on the truth: spectral radius {:.8} (the integrators' \
             equilibrium at z = 1 left out), worst amplification {:+.1} dB at {:.1} Hz. LQG output \
             weight {:.4e}, time at the limit {} s (target, the MPC's: {} s). Shaker amplitudes: {}.\n",
            b.pid_gains
                .iter()
                .map(|g| format!("[{:.4e}, {:.4e}, {:.4e}]", g[0], g[1], g[2]))
                .collect::<Vec<_>>()
                .join(", "),
            b.pid_rolloff_hz
                .iter()
                .map(|f| f.map_or("none".to_string(), |f| format!("{f} Hz")))
                .collect::<Vec<_>>()
                .join(", "),
            opt(b.pid_cost_ratio),
            b.pid_truth_radius,
            b.pid_truth_worst_db,
            b.pid_truth_worst_hz,
            b.lqg_output_weight,
            opt(b.lqg_saturation_s),
            opt(b.lqg_target_saturation_s),
            b.amplitudes_n
                .iter()
                .map(|(s, a)| format!("{s} {a:.4} N"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(w, "## Scenarios\n");
        let _ = writeln!(
            w,
            "Attenuation per mode (dB, positive = reduction) and the FRF ratios are judged only \
             where the scenario's disturbance excites (`avc analyze`, the manifest's \
             `excitation_hz`): `-` marks a mode outside the excited band, where the closed/open \
             ratio would be a ratio of noise; the {}–{} Hz ratio is given for the scenarios that \
             excite all of that band.\n",
            NOMINAL_BAND_HZ.lo_hz(),
            NOMINAL_BAND_HZ.hi_hz()
        );
        for sc in &self.scenarios {
            let modes: Vec<String> = sc
                .controllers
                .iter()
                .find(|c| !c.attenuation.is_empty())
                .map(|c| {
                    c.attenuation
                        .iter()
                        .map(|m| format!("{:.1} Hz (dB)", m.mode_hz))
                        .collect()
                })
                .unwrap_or_default();
            let _ = writeln!(
                w,
                "### {} ({} s at {} Hz; closed-loop FRF: {} samples per segment, {} averages; \
                 judged over the excited band {}–{} Hz)\n",
                sc.scenario,
                sc.duration_s,
                sc.fs_hz,
                sc.frf_nperseg,
                sc.frf_averages,
                sc.judged_band_hz.lo_hz(),
                sc.judged_band_hz.hi_hz()
            );
            let _ = writeln!(
                w,
                "| controller | output RMS | RMS / open | FRF RMS / open (excited band) | FRF RMS / open ({}–{} Hz) | at limit (s) | max applied (V) | max command (V) | {} |",
                NOMINAL_BAND_HZ.lo_hz(),
                NOMINAL_BAND_HZ.hi_hz(),
                modes.join(" | ")
            );
            let _ = writeln!(w, "|{}", "---|".repeat(8 + modes.len()));
            for c in &sc.controllers {
                let att: Vec<String> = if c.attenuation.is_empty() {
                    vec!["-".into(); modes.len()]
                } else {
                    c.attenuation
                        .iter()
                        .map(|m| {
                            m.attenuation_db
                                .map_or_else(|| "-".into(), |db| format!("{db:+.1}"))
                        })
                        .collect()
                };
                let _ = writeln!(
                    w,
                    "| {} | {:.4e} | {} | {} | {} | {:.3} | {:.1} | {:.1} | {} |",
                    c.controller,
                    c.output_rms,
                    opt(c.rms_ratio),
                    opt(c.band_rms_ratio),
                    opt(c.nominal_band_rms_ratio),
                    c.saturation_s,
                    c.max_applied_v,
                    c.max_command_v,
                    att.join(" | ")
                );
            }
            let _ = writeln!(w);
        }
        coherence_markdown(w, &self.scenarios);
        worst_amplification_markdown(w, &self.scenarios);
        comparison_markdown(w, &self.designs);
        let _ = writeln!(w, "## Figures\n");
        for f in FIGURES {
            let _ = writeln!(w, "- `{}.png` / `.svg`: {}", f.stem, f.title);
        }
        s
    }
}

/// The worst amplification of every controller in every scenario
/// ([`super::sections::ControllerSummary::worst_amplification`]).
fn worst_amplification_markdown(w: &mut String, scenarios: &[ScenarioSummary]) {
    let _ = writeln!(
        w,
        "## Worst amplification (closed over open loop, within each scenario's excited band)\n\n\
         The largest excess of the closed-loop FRF over the open loop's, dB, and the band (Hz) \
         where the closed loop exceeds the open loop by more than 1 dB around it; `none` when \
         it never does.\n"
    );
    let names: Vec<&str> = scenarios
        .iter()
        .flat_map(|s| s.controllers.iter().map(|c| c.controller.as_str()))
        .filter(|c| *c != "open")
        .fold(Vec::new(), |mut v, c| {
            if !v.contains(&c) {
                v.push(c);
            }
            v
        });
    let _ = writeln!(
        w,
        "| controller | {} |\n|---|{}",
        scenarios
            .iter()
            .map(|s| s.scenario.as_str())
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(scenarios.len())
    );
    for name in names {
        let cells: Vec<String> = scenarios
            .iter()
            .map(|s| {
                s.controllers
                    .iter()
                    .find(|c| c.controller == name)
                    .map_or_else(
                        || "-".to_string(),
                        |c| {
                            c.worst_amplification.map_or_else(
                                || "none".to_string(),
                                |[a, b, db]| format!("{db:+.1} dB at {a:.1}–{b:.1} Hz"),
                            )
                        },
                    )
            })
            .collect();
        let _ = writeln!(w, "| {name} | {} |", cells.join(" | "));
    }
    let _ = writeln!(w);
}

/// A markdown table cell: `|` escaped.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The coherence table of the random scenario ([`ControllerSummary::coherence_away`]).
fn coherence_markdown(w: &mut String, scenarios: &[ScenarioSummary]) {
    let Some(random) = scenarios
        .iter()
        .find(|s| s.scenario == Scenario::Random.name())
    else {
        return;
    };
    let _ = writeln!(
        w,
        "## Coherence of the closed-loop FRFs (random)\n\nShaker -> LDV, on the lines away from \
         resonances and anti-resonances (|H| within 3 dB of its local median over +-5 %, and 2 \
         lines from any line that is not): share above {COHERENCE_REQUIRED}, smallest (at Hz), \
         median; away lines / lines.\n"
    );
    let bands: Vec<String> = AWAY_BANDS_HZ.iter().map(|b| b.to_string()).collect();
    let _ = writeln!(w, "| controller | {} |", bands.join(" | "));
    let _ = writeln!(w, "|---|{}", "---|".repeat(bands.len()));
    for c in &random.controllers {
        let cells: Vec<String> = AWAY_BANDS_HZ
            .iter()
            .map(|b| {
                c.coherence_away
                    .iter()
                    .find(|x| (x.start_hz, x.end_hz) == (b.lo_hz(), b.hi_hz()))
                    .map_or_else(
                        || "-".to_string(),
                        |x| {
                            format!(
                                "{:.1} %, {:.3} ({:.1}), {:.3}; {}/{}",
                                100.0 * x.fraction_above_0_9,
                                x.min,
                                x.min_hz,
                                x.median,
                                x.away_lines,
                                x.lines
                            )
                        },
                    )
            })
            .collect();
        let _ = writeln!(w, "| {} | {} |", c.controller, cells.join(" | "));
    }
    let _ = writeln!(w);
}

fn fmt2(x: f64) -> String {
    format!("{x:.1}")
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.4}"))
}
