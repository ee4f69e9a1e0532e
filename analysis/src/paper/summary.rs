//! `summary.json`, `summary.md` and `timing.json` of `avc paper`.
//!
//! [`Summary`] holds every number of the study that does not depend on the wall clock, each
//! rounded to 7 significant digits ([`sig`]) so that the file reads well and is stable; it is
//! written as pretty JSON in a fixed field order (`summary.json`, byte-identical on rerun).
//! `summary.md` renders the same numbers as tables and appends the measured times; `timing.json`
//! holds the times alone.
//!
//! **The paper's claims** ([`Claim`]) are each decided by a comparison of computed numbers, with
//! the thresholds below; the evidence string shows the numbers compared:
//! 1. MPC and MPC+DRC attenuate the first three modes: attenuation >= [`ATTENUATED_DB`] at each
//!    (random scenario, closed-loop FRF peaks; a mode the scenario does not excite has no
//!    attenuation and fails the claim);
//! 2. MPC+DRC attenuates more than MPC in the nominal band: its band RMS ratio over
//!    [`NOMINAL_BAND_HZ`] is smaller than the MPC's and below 1 (random scenario);
//! 3. PID leaves mode 2 nearly undamped (attenuation < [`NEARLY_UNDAMPED_DB`]) and is worse
//!    than the open loop somewhere above 400 Hz (an amplification band of more than 1 dB,
//!    [`crate::evaluate::AnalyzeSettings::amplification_db`], reaching above 400 Hz);
//! 4. in the saturation event the MPCs' commands stay within the limit (|u_cmd| <= u_max)
//!    while the clipped LQG, spending as long at the limit, attenuates less (larger output RMS
//!    ratio than either MPC).
//! 5. the closed-loop FRF measurements are coherent away from resonances and anti-resonances
//!    (paper Fig. 13): in the random scenario every controller's coherence exceeds
//!    [`COHERENCE_REQUIRED`] on every line [`crate::evaluate::away_lines`] keeps in 1–800 Hz
//!    ([`ControllerSummary::coherence_away`] has the numbers per band).

use super::figure_set::FIGURES;
use super::scenario_figures::COMMAND_SUFFIX;
use super::stages::{Designed, IdentifiedModel, Measured};
use super::{PaperError, ScenarioOutcome};
use crate::evaluate::{
    band_rms_ratio, AwayCoherence, RunResult, AWAY_BANDS_HZ, COHERENCE_REQUIRED, SAT_TOL,
};
use crate::experiments::{ExperimentContext, ExperimentError, Scenario};
use avc_ident::fsio::write_atomic;
use avc_ident::subspace::fit::to_db;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A mode counts as attenuated when its peak drops by at least this much, dB.
pub const ATTENUATED_DB: f64 = 1.0;
/// A mode counts as nearly undamped when its peak drops by less than this, dB.
pub const NEARLY_UNDAMPED_DB: f64 = 3.0;
/// The nominal band of the plant model, Hz.
pub const NOMINAL_BAND_HZ: (f64, f64) = (1.0, 250.0);
/// Amplification bands kept per controller in the summary (the worst ones).
pub const WORST_BANDS: usize = 5;
/// Spillover is looked for above this frequency, Hz.
pub const SPILLOVER_ABOVE_HZ: f64 = 400.0;

/// `x` rounded to 7 significant digits (NaN and infinities unchanged).
pub fn sig(x: f64) -> f64 {
    if x.is_finite() {
        format!("{x:.6e}").parse().unwrap_or(x)
    } else {
        x
    }
}

/// An identified mode beside the nearest mode of the truth model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeMatch {
    pub freq_hz: f64,
    pub zeta: f64,
    pub truth_freq_hz: f64,
    pub truth_zeta: f64,
    /// `100 (f - f_truth) / f_truth`.
    pub freq_error_pct: f64,
}

/// Fit of one channel, relative FRF error in dB (`20 log10 e`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelFit {
    pub channel: String,
    pub error_db: f64,
}

/// One identification.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IdentSummary {
    pub model: &'static str,
    pub order: usize,
    pub block_rows: usize,
    pub band_hz: (f64, f64),
    pub lines: usize,
    /// `sigma_order / sigma_(order+1)`: the gap behind the order choice.
    pub singular_value_gap: f64,
    pub modes: Vec<ModeMatch>,
    pub fit: Vec<ChannelFit>,
    pub fit_overall_db: f64,
}

/// A discrete pole `[re, im]` with its modulus.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pole {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
}

/// The repetitive MPC design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignSummary {
    pub ts_s: f64,
    pub internal_model: Vec<String>,
    pub augmented_states: usize,
    pub decision_variables: usize,
    pub conventional_decision_variables: usize,
    pub mpc_spectral_radius: f64,
    pub lqr_spectral_radius: f64,
    pub gain_error_vs_lqr: f64,
    pub eigenvalue_distance_vs_lqr: f64,
    pub observer_spectral_radius: f64,
    /// Eigenvalues of `A_aug - Kf C_aug`, decreasing modulus.
    pub kalman_poles: Vec<Pole>,
    pub full_loop_spectral_radius: f64,
    /// First-move constraint per input, design units (DAQ volts: the amplifier gain inside).
    pub u_max_design: Vec<f64>,
}

/// The baselines and the scenario amplitudes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BaselineSummary {
    /// `[Kp, Ki, Kd]` per actuator (design units: actuator volts per m/s).
    pub pid_gains: Vec<[f64; 3]>,
    /// Pulse-test output RMS of the tuned PID over the open loop's.
    pub pid_cost_ratio: Option<f64>,
    pub lqg_output_weight: f64,
    pub lqg_target_saturation_s: Option<f64>,
    pub lqg_saturation_s: Option<f64>,
    /// Shaker amplitude per scenario, N (peak; RMS for random).
    pub amplitudes_n: Vec<(String, f64)>,
}

/// Attenuation of one mode, dB (positive = reduction); `None` (null, `-`) for a mode the
/// scenario does not excite ([`crate::evaluate::mode_excited`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeDb {
    pub mode_hz: f64,
    pub attenuation_db: Option<f64>,
}

/// One controller in one scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSummary {
    pub controller: String,
    pub output_rms: f64,
    /// Output RMS over the open loop's (time domain).
    pub rms_ratio: Option<f64>,
    /// Closed/open FRF energy ratio over the scenario's excitation band
    /// ([`ScenarioSummary::judged_band_hz`]).
    pub band_rms_ratio: Option<f64>,
    /// The same over [`NOMINAL_BAND_HZ`], when the scenario excites all of it.
    pub nominal_band_rms_ratio: Option<f64>,
    pub attenuation: Vec<ModeDb>,
    /// Longest time at the limit over the actuators, s.
    pub saturation_s: f64,
    /// Largest applied |v| over the actuators, V.
    pub max_applied_v: f64,
    /// Largest commanded |u| over the actuators (before the amplifier), V.
    pub max_command_v: f64,
    /// Number of bands where the closed loop exceeds the open loop by more than 1 dB.
    pub amplification_band_count: usize,
    /// The [`WORST_BANDS`] worst of them, `[start Hz, end Hz, worst dB]`, by frequency.
    pub amplification_bands: Vec<[f64; 3]>,
    /// Bands reaching above [`SPILLOVER_ABOVE_HZ`]: how many, and the worst amplification, dB.
    pub spillover_bands: usize,
    pub spillover_worst_db: Option<f64>,
    /// Random scenario only: the closed-loop FRF's coherence away from resonances and
    /// anti-resonances per band ([`crate::evaluate::coherence_away`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub coherence_away: Vec<AwayCoherence>,
}

/// One scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioSummary {
    pub scenario: String,
    pub fs_hz: f64,
    pub duration_s: f64,
    pub frf_nperseg: usize,
    pub frf_averages: usize,
    /// The band the FRF ratios are judged over: the excitation band within the FRF band, Hz.
    pub judged_band_hz: (f64, f64),
    pub controllers: Vec<ControllerSummary>,
}

/// One of the paper's claims and whether the run reproduced it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    pub claim: &'static str,
    pub reproduced: bool,
    /// The numbers compared.
    pub evidence: String,
}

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
    /// The figure files (PNG and SVG of each stem).
    pub figures: Vec<String>,
}

/// A truth-model mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TruthMode {
    pub freq_hz: f64,
    pub zeta: f64,
}

fn ident_summary(m: &IdentifiedModel, truth: &[TruthMode]) -> IdentSummary {
    let modes = m
        .model
        .modes()
        .unwrap_or_default()
        .into_iter()
        .filter(|md| !md.real)
        .map(|md| {
            let t = truth
                .iter()
                .min_by(|a, b| {
                    (a.freq_hz - md.freq_hz)
                        .abs()
                        .total_cmp(&(b.freq_hz - md.freq_hz).abs())
                })
                .cloned()
                .unwrap_or(TruthMode {
                    freq_hz: f64::NAN,
                    zeta: f64::NAN,
                });
            ModeMatch {
                freq_hz: sig(md.freq_hz),
                zeta: sig(md.zeta),
                truth_freq_hz: t.freq_hz,
                truth_zeta: t.zeta,
                freq_error_pct: sig(100.0 * (md.freq_hz - t.freq_hz) / t.freq_hz),
            }
        })
        .collect();
    let f = m.frf.freqs_hz();
    let sv = &m.id.singular_values;
    let fit = m
        .frf
        .inputs()
        .iter()
        .enumerate()
        .map(|(j, u)| ChannelFit {
            channel: format!("{}/{u}", m.frf.outputs()[0]),
            error_db: sig(to_db(m.fit.per_channel[(0, j)])),
        })
        .collect();
    IdentSummary {
        model: m.spec.which,
        order: m.id.order,
        block_rows: m.id.q,
        band_hz: (sig(f[0]), sig(f[f.len() - 1])),
        lines: f.len(),
        singular_value_gap: sig(sv[m.id.order - 1] / sv[m.id.order]),
        modes,
        fit,
        fit_overall_db: sig(to_db(m.fit.overall)),
    }
}

fn design_summary(d: &Designed) -> DesignSummary {
    let d = &d.design;
    let rho = |z: &[num_complex::Complex64]| sig(z.iter().fold(0.0, |r, z| r.max(z.norm())));
    DesignSummary {
        ts_s: d.config.ts,
        internal_model: d.aug.gamma.modes.clone(),
        augmented_states: d.aug.nstates(),
        decision_variables: d.mpc.decision_variables(),
        conventional_decision_variables: d.mpc.settings.horizon * d.aug.ninputs(),
        mpc_spectral_radius: rho(&d.mpc.eigenvalues),
        lqr_spectral_radius: rho(&d.mpc.lqr_eigenvalues),
        gain_error_vs_lqr: sig(d.mpc.gain_error_vs_lqr()),
        eigenvalue_distance_vs_lqr: sig(d.mpc.eigenvalue_distance_vs_lqr()),
        observer_spectral_radius: rho(&d.observer_eigenvalues),
        kalman_poles: d
            .observer_eigenvalues
            .iter()
            .map(|z| Pole {
                re: sig(z.re),
                im: sig(z.im),
                modulus: sig(z.norm()),
            })
            .collect(),
        full_loop_spectral_radius: sig(d.full_loop_radius),
        u_max_design: d.constraints.umax.clone(),
    }
}

fn baseline_summary(ctx: &ExperimentContext) -> Result<BaselineSummary, ExperimentError> {
    let lqg = ctx.lqg()?;
    let pid = ctx.pid()?;
    Ok(BaselineSummary {
        pid_gains: pid
            .settings
            .channels
            .iter()
            .map(|c| [sig(c.kp), sig(c.ki), sig(c.kd)])
            .collect(),
        pid_cost_ratio: pid.cost_ratio.map(sig),
        lqg_output_weight: sig(lqg.output_weight),
        lqg_target_saturation_s: lqg.target_saturation_s.map(sig),
        lqg_saturation_s: lqg.saturation_s.map(sig),
        amplitudes_n: Scenario::ALL
            .iter()
            .map(|s| (s.name().to_string(), sig(ctx.amplitude(*s))))
            .collect(),
    })
}

/// Largest |x| of the channels `names` of a run (0 when none is present).
fn max_abs(o: &ScenarioOutcome, controller: &str, names: &[String]) -> f64 {
    o.set.run(controller).map_or(0.0, |r| {
        names
            .iter()
            .filter_map(|n| r.channel(n).ok())
            .flat_map(|c| c.iter())
            .fold(0.0, |m, v| m.max(v.abs()))
    })
}

fn controller_summary(o: &ScenarioOutcome, r: &RunResult) -> ControllerSummary {
    let m = &o.set.manifest;
    let frf = |name: &str| {
        o.closed
            .iter()
            .find(|(c, _)| c == name)
            .map(|(_, e)| &e.frf)
    };
    let (lo, hi) = o.results.judged_band_hz;
    let excites_nominal = lo <= NOMINAL_BAND_HZ.0 && hi >= NOMINAL_BAND_HZ.1;
    let nominal = match (frf("open"), frf(&r.controller)) {
        (Some(open), Some(closed)) if r.controller != "open" && excites_nominal => band_rms_ratio(
            open,
            closed,
            &m.output,
            &m.disturbance,
            NOMINAL_BAND_HZ.0,
            NOMINAL_BAND_HZ.1,
        )
        .ok(),
        _ => None,
    };
    let v = r.versus_open.as_ref();
    let commands: Vec<String> = m
        .actuators
        .iter()
        .map(|a| format!("{a}{COMMAND_SUFFIX}"))
        .collect();
    let bands = v.map_or(&[][..], |v| &v.amplification_bands[..]);
    let spill: Vec<_> = bands
        .iter()
        .filter(|b| b.end_hz > SPILLOVER_ABOVE_HZ)
        .collect();
    let mut by_worst: Vec<_> = bands.iter().collect();
    by_worst.sort_by(|a, b| b.worst_db.total_cmp(&a.worst_db));
    by_worst.truncate(WORST_BANDS);
    by_worst.sort_by(|a, b| a.start_hz.total_cmp(&b.start_hz));
    let worst = by_worst
        .iter()
        .map(|b| [sig(b.start_hz), sig(b.end_hz), sig(b.worst_db)])
        .collect();
    ControllerSummary {
        controller: r.controller.clone(),
        output_rms: sig(r.output_rms),
        rms_ratio: v.map(|v| sig(v.rms_ratio)),
        band_rms_ratio: v.map(|v| sig(v.band_rms_ratio)),
        nominal_band_rms_ratio: nominal.map(sig),
        attenuation: v.map_or_else(Vec::new, |v| {
            v.modes
                .iter()
                .map(|md| ModeDb {
                    mode_hz: sig(md.freq_hz),
                    attenuation_db: md.attenuation_db().map(sig),
                })
                .collect()
        }),
        saturation_s: sig(r
            .actuators
            .iter()
            .map(|a| a.saturation.time_s)
            .fold(0.0, f64::max)),
        max_applied_v: sig(r
            .actuators
            .iter()
            .map(|a| a.saturation.max_abs)
            .fold(0.0, f64::max)),
        max_command_v: sig(max_abs(o, &r.controller, &commands)),
        amplification_band_count: bands.len(),
        amplification_bands: worst,
        spillover_bands: spill.len(),
        spillover_worst_db: spill.iter().map(|b| b.worst_db).reduce(f64::max).map(sig),
        coherence_away: coherence_away_summary(o, r),
    }
}

/// The rounded [`RunResult::coherence_away`] of a random-scenario run (empty otherwise: the
/// transient scenarios do not excite the whole band).
fn coherence_away_summary(o: &ScenarioOutcome, r: &RunResult) -> Vec<AwayCoherence> {
    if o.scenario != Scenario::Random {
        return Vec::new();
    }
    r.coherence_away
        .iter()
        .map(|b| AwayCoherence {
            fraction_above_0_9: sig(b.fraction_above_0_9),
            min: sig(b.min),
            min_hz: sig(b.min_hz),
            median: sig(b.median),
            ..*b
        })
        .collect()
}

fn scenario_summary(o: &ScenarioOutcome) -> ScenarioSummary {
    let r = &o.results;
    let len = o.set.runs.first().map_or(0, |(_, rec)| rec.len());
    ScenarioSummary {
        scenario: r.scenario.clone(),
        fs_hz: r.fs_hz,
        duration_s: sig(len as f64 / r.fs_hz),
        frf_nperseg: r.nperseg,
        frf_averages: r.averages,
        judged_band_hz: (sig(r.judged_band_hz.0), sig(r.judged_band_hz.1)),
        controllers: r
            .runs
            .iter()
            .map(|run| controller_summary(o, run))
            .collect(),
    }
}

fn find<'a>(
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

fn fmt_db(c: &ControllerSummary, modes: usize) -> String {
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
fn coherence_claim(scenarios: &[ScenarioSummary]) -> Claim {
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

impl Summary {
    /// Collect the summary of a finished study.
    pub fn new(
        measured: &Measured,
        plant: &IdentifiedModel,
        dist: &IdentifiedModel,
        designed: &Designed,
        ctx: &ExperimentContext,
        outcomes: &[ScenarioOutcome],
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
        let scenarios: Vec<ScenarioSummary> = outcomes.iter().map(scenario_summary).collect();
        let u_max = ctx.setup().u_max;
        Ok(Summary {
            format: "avc-paper-summary-1",
            identification: vec![ident_summary(plant, &truth), ident_summary(dist, &truth)],
            truth_modes: truth,
            design: design_summary(designed),
            baselines: baseline_summary(ctx)?,
            claims: claims(&scenarios, u_max),
            scenarios,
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

    /// The markdown report: the same numbers as tables, then the measured times.
    pub fn to_markdown(&self, timing: &Timing) -> String {
        let mut s = String::new();
        let w = &mut s;
        let _ = writeln!(w, "# avc paper: summary\n");
        let _ = writeln!(
            w,
            "Produced by `cargo run --release -- paper`. Every number below comes from the run; \
             `summary.json` holds the same numbers (and is byte-identical on rerun).\n"
        );
        let _ = writeln!(w, "## The paper's claims\n");
        let _ = writeln!(w, "| claim | reproduced | evidence |\n|---|---|---|");
        for c in &self.claims {
            let _ = writeln!(
                w,
                "| {} | **{}** | {} |",
                cell(c.claim),
                if c.reproduced { "yes" } else { "no" },
                cell(&c.evidence)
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
                id.band_hz.0,
                id.band_hz.1,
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
            "PID [Kp, Ki, Kd] per actuator: {}; pulse-test RMS over open loop {}. LQG output \
             weight {:.4e}, time at the limit {} s (target, the MPC's: {} s). Shaker amplitudes: {}.\n",
            b.pid_gains
                .iter()
                .map(|g| format!("[{:.4e}, {:.4e}, {:.4e}]", g[0], g[1], g[2]))
                .collect::<Vec<_>>()
                .join(", "),
            opt(b.pid_cost_ratio),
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
            NOMINAL_BAND_HZ.0, NOMINAL_BAND_HZ.1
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
                sc.judged_band_hz.0,
                sc.judged_band_hz.1
            );
            let _ = writeln!(
                w,
                "| controller | output RMS | RMS / open | FRF RMS / open (excited band) | FRF RMS / open ({}–{} Hz) | at limit (s) | max applied (V) | max command (V) | {} |",
                NOMINAL_BAND_HZ.0,
                NOMINAL_BAND_HZ.1,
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
        let _ = writeln!(w, "## Wall time (this machine; not in summary.json)\n");
        let _ = writeln!(w, "| stage | seconds |\n|---|---|");
        for t in &timing.stages {
            let _ = writeln!(w, "| {} | {:.2} |", t.stage, t.seconds);
        }
        let _ = writeln!(
            w,
            "\nMean wall time of one closed-loop step (truth-model update, noise and the \
             controller's step), microseconds:\n"
        );
        let _ = writeln!(
            w,
            "| scenario | controller | steps | µs per step |\n|---|---|---|---|"
        );
        for t in &timing.loop_steps {
            let _ = writeln!(
                w,
                "| {} | {} | {} | {:.2} |",
                t.scenario, t.controller, t.steps, t.mean_us
            );
        }
        let _ = writeln!(w, "\n## Figures\n");
        for f in FIGURES {
            let _ = writeln!(w, "- `{}.png` / `.svg`: {}", f.stem, f.title);
        }
        s
    }
}

/// A markdown table cell: `|` escaped.
/// The coherence table of the random scenario ([`ControllerSummary::coherence_away`]).
fn coherence_markdown(w: &mut String, scenarios: &[ScenarioSummary]) {
    let Some(random) = scenarios.iter().find(|s| s.scenario == "random") else {
        return;
    };
    let _ = writeln!(
        w,
        "## Coherence of the closed-loop FRFs (random)\n\nShaker -> LDV, on the lines away from \
         resonances and anti-resonances (|H| within 3 dB of its local median over +-5 %, and 2 \
         lines from any line that is not): share above {COHERENCE_REQUIRED}, smallest (at Hz), \
         median; away lines / lines.\n"
    );
    let bands: Vec<String> = AWAY_BANDS_HZ
        .iter()
        .map(|(a, b)| format!("{a}–{b} Hz"))
        .collect();
    let _ = writeln!(w, "| controller | {} |", bands.join(" | "));
    let _ = writeln!(w, "|---|{}", "---|".repeat(bands.len()));
    for c in &random.controllers {
        let cells: Vec<String> = AWAY_BANDS_HZ
            .iter()
            .map(|&(a, b)| {
                c.coherence_away
                    .iter()
                    .find(|x| (x.start_hz, x.end_hz) == (a, b))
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

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn fmt2(x: f64) -> String {
    format!("{x:.1}")
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.4}"))
}

/// Wall time of one stage, s.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

/// Mean wall time of one closed-loop step of one run (plant, noise and controller), µs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopStepTime {
    pub scenario: String,
    pub controller: String,
    pub steps: usize,
    pub mean_us: f64,
}

/// What `timing.json` holds: the only wall-clock numbers of the study.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    pub stages: Vec<StageTime>,
    pub loop_steps: Vec<LoopStepTime>,
}

/// Write `summary.json` and `summary.md` into `out`.
pub fn write(summary: &Summary, timing: &Timing, out: &Path) -> Result<Vec<PathBuf>, PaperError> {
    let json = out.join("summary.json");
    let md = out.join("summary.md");
    write_atomic(&json, summary.to_json().as_bytes())?;
    write_atomic(&md, summary.to_markdown(timing).as_bytes())?;
    Ok(vec![json, md])
}

/// Write `timing.json` into `out`.
pub fn write_timing(timing: &Timing, out: &Path) -> Result<PathBuf, PaperError> {
    let path = out.join("timing.json");
    let mut s = serde_json::to_string_pretty(timing).expect("the timing serialises");
    s.push('\n');
    write_atomic(&path, s.as_bytes())?;
    Ok(path)
}
