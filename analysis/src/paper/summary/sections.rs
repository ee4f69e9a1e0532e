//! The sections of `summary.json`: identification, design, baselines, and per scenario and
//! controller the numbers of the evaluation, rounded ([`sig`]).

use crate::evaluate::{band_rms_ratio, AwayCoherence, RunResult};
use crate::experiments::tuning::pid_loop;
use crate::experiments::{ExperimentContext, ExperimentError, Scenario};
use crate::paper::outcome::ScenarioOutcome;
use crate::paper::stages::{Designed, IdentifiedModel};
use crate::runs::command_channel;
use avc_ident::band::Band;
use avc_ident::spectral::FrfEstimate;
use avc_ident::subspace::fit::to_db;
use serde::Serialize;

/// The nominal band of the plant model, Hz.
pub const NOMINAL_BAND_HZ: Band = Band::constant(1.0, 250.0);
/// Amplification bands kept per controller in the summary (the worst ones).
pub const WORST_BANDS: usize = 5;
/// The "higher frequencies" of the chirp comparison (paper: "the advantage of the repetitive
/// MPC to the PID is revealed in the higher frequencies"): from above the first mode's basin to
/// the end of the nominal band, Hz.
pub const UPPER_BAND_HZ: Band = Band::constant(40.0, 250.0);
/// Above the plant model's band: where "the nominal plant model is not valid", Hz.
pub const BEYOND_MODEL_BAND_HZ: Band = Band::constant(250.0, 800.0);
/// The band of the paper's coherence subplot (Fig. 13) around the first mode, Hz.
pub const FIRST_MODE_ZOOM_HZ: Band = Band::constant(14.0, 18.0);
/// Controller FRF lines below this coherence are not searched for peaks (as in Fig. 14).
pub const CONTROLLER_PEAK_MIN_COHERENCE: f64 = 0.7;
/// A second controller FRF peak lies at least this factor away from the first.
pub const PEAK_SEPARATION: f64 = 1.3;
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

/// [`sig`] of both edges (rounding keeps their order; an open band stays as it is).
fn sig_band(b: Band) -> Band {
    Band::new(sig(b.lo_hz()), sig(b.hi_hz())).unwrap_or(b)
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
    pub band_hz: Band,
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
    /// Cut-off of the PID's roll-off per actuator, Hz (`None`: none).
    pub pid_rolloff_hz: Vec<Option<f64>>,
    /// The PID's loop on the truth: spectral radius without the integrators' equilibrium, and
    /// the worst amplification `|T| / |G_d|`, dB, at its line, Hz
    /// (`experiments::tuning::pid_loop`).
    pub pid_truth_radius: f64,
    pub pid_truth_worst_db: f64,
    pub pid_truth_worst_hz: f64,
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
    /// The FRF RMS ratio over [`UPPER_BAND_HZ`], when the scenario excites all of it.
    pub upper_band_rms_ratio: Option<f64>,
    /// The FRF RMS ratio over [`BEYOND_MODEL_BAND_HZ`], when the scenario excites all of it.
    pub beyond_model_band_rms_ratio: Option<f64>,
    /// The worst amplification over the excited band: `[start Hz, end Hz, worst dB]` of the
    /// amplifying band that holds it; `None` when the closed loop never exceeds the open loop
    /// by more than 1 dB.
    pub worst_amplification: Option<[f64; 3]>,
    /// Random scenario: smallest and median coherence of the closed-loop FRF over
    /// [`FIRST_MODE_ZOOM_HZ`] (the paper's Fig. 13 subplot).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_mode_coherence: Option<[f64; 2]>,
    /// Random scenario: the frequencies of the two largest peaks of the controller FRF (output
    /// -> actuators, the norm over the actuators) in the nominal band, on lines with coherence
    /// >= [`CONTROLLER_PEAK_MIN_COHERENCE`], the second at least [`PEAK_SEPARATION`] away.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub controller_peaks_hz: Vec<f64>,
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
    pub judged_band_hz: Band,
    pub controllers: Vec<ControllerSummary>,
}

/// A truth-model mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TruthMode {
    pub freq_hz: f64,
    pub zeta: f64,
}

pub(super) fn ident_summary(m: &IdentifiedModel, truth: &[TruthMode]) -> IdentSummary {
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
        band_hz: m.frf.span().map_or(m.spec.band, sig_band),
        lines: f.len(),
        singular_value_gap: sig(sv[m.id.order - 1] / sv[m.id.order]),
        modes,
        fit,
        fit_overall_db: sig(to_db(m.fit.overall)),
    }
}

pub(super) fn design_summary(d: &Designed) -> DesignSummary {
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

pub(super) fn baseline_summary(
    ctx: &ExperimentContext,
) -> Result<BaselineSummary, ExperimentError> {
    let lqg = ctx.lqg()?;
    let pid = ctx.pid()?;
    let truth = match pid.truth {
        Some(t) => t,
        None => pid_loop(ctx, &pid.settings)?,
    };
    Ok(BaselineSummary {
        pid_gains: pid
            .settings
            .channels
            .iter()
            .map(|c| [sig(c.kp), sig(c.ki), sig(c.kd)])
            .collect(),
        pid_cost_ratio: pid.cost_ratio.map(sig),
        pid_rolloff_hz: pid.settings.channels.iter().map(|c| c.rolloff_hz).collect(),
        pid_truth_radius: sig(truth.radius),
        pid_truth_worst_db: sig(truth.worst_db),
        pid_truth_worst_hz: sig(truth.worst_hz),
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
pub(super) fn max_abs(o: &ScenarioOutcome, controller: &str, names: &[String]) -> f64 {
    o.set.run(controller).map_or(0.0, |r| {
        names
            .iter()
            .filter_map(|n| r.channel(n).ok())
            .flat_map(|c| c.iter())
            .fold(0.0, |m, v| m.max(v.abs()))
    })
}

pub(super) fn controller_summary(o: &ScenarioOutcome, r: &RunResult) -> ControllerSummary {
    let m = &o.set.manifest;
    let frf = |name: &str| {
        o.closed
            .iter()
            .find(|(c, _)| c == name)
            .map(|(_, e)| &e.frf)
    };
    let judged = o.results.judged_band_hz;
    // over `band` when the judged band holds all of it
    let ratio_over = |band: Band| match (frf("open"), frf(&r.controller)) {
        (Some(open), Some(closed))
            if r.controller != "open" && judged.intersection(band) == Some(band) =>
        {
            band_rms_ratio(open, closed, &m.output, &m.disturbance, band)
                .ok()
                .map(sig)
        }
        _ => None,
    };
    let nominal = ratio_over(NOMINAL_BAND_HZ);
    let random = o.scenario == Scenario::Random;
    let first_mode_coherence = o
        .closed
        .iter()
        .find(|(c, _)| *c == r.controller)
        .filter(|_| random)
        .and_then(|(_, e)| coherence_in(e, FIRST_MODE_ZOOM_HZ));
    let controller_peaks_hz = o
        .controller
        .iter()
        .find(|(c, _)| *c == r.controller)
        .filter(|_| random)
        .map_or_else(Vec::new, |(_, e)| controller_peaks(e, NOMINAL_BAND_HZ));
    let v = r.versus_open.as_ref();
    let commands: Vec<String> = m.actuators.iter().map(|a| command_channel(a)).collect();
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
        nominal_band_rms_ratio: nominal,
        upper_band_rms_ratio: ratio_over(UPPER_BAND_HZ),
        beyond_model_band_rms_ratio: ratio_over(BEYOND_MODEL_BAND_HZ),
        worst_amplification: bands
            .iter()
            .max_by(|a, b| a.worst_db.total_cmp(&b.worst_db))
            .map(|b| [sig(b.start_hz), sig(b.end_hz), sig(b.worst_db)]),
        first_mode_coherence,
        controller_peaks_hz,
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

/// Smallest and median coherence (first pair) of `est` over the lines in `band` (rounded).
pub(super) fn coherence_in(est: &FrfEstimate, band: Band) -> Option<[f64; 2]> {
    let f = est.frf.freqs_hz();
    let mut c: Vec<f64> = (0..f.len())
        .filter(|&k| band.contains(f[k]))
        .map(|k| est.multiple_coherence[0][k])
        .filter(|v| v.is_finite())
        .collect();
    c.sort_by(f64::total_cmp);
    Some([sig(*c.first()?), sig(c[c.len() / 2])])
}

/// The two largest peaks of a controller FRF within `band` (field docs of
/// [`ControllerSummary::controller_peaks_hz`]), rounded, by decreasing height.
pub(super) fn controller_peaks(est: &FrfEstimate, band: Band) -> Vec<f64> {
    let f = est.frf.freqs_hz();
    let lines: Vec<(f64, f64)> = (0..f.len())
        .filter(|&k| {
            band.contains(f[k])
                && est
                    .multiple_coherence
                    .iter()
                    .all(|c| c[k] >= CONTROLLER_PEAK_MIN_COHERENCE)
        })
        .map(|k| {
            let h = &est.frf.h()[k];
            let norm = (0..h.nrows())
                .map(|i| h[(i, 0)].norm_sqr())
                .sum::<f64>()
                .sqrt();
            (f[k], norm)
        })
        .collect();
    let largest = |keep: &dyn Fn(f64) -> bool| {
        lines
            .iter()
            .filter(|(f, _)| keep(*f))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|p| p.0)
    };
    let Some(first) = largest(&|_| true) else {
        return Vec::new();
    };
    let second = largest(&|f| f > first * PEAK_SEPARATION || f < first / PEAK_SEPARATION);
    std::iter::once(first).chain(second).map(sig).collect()
}

/// The rounded [`RunResult::coherence_away`] of a random-scenario run (empty otherwise: the
/// transient scenarios do not excite the whole band).
pub(super) fn coherence_away_summary(o: &ScenarioOutcome, r: &RunResult) -> Vec<AwayCoherence> {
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

pub(super) fn scenario_summary(o: &ScenarioOutcome) -> ScenarioSummary {
    let r = &o.results;
    let len = o.set.runs.first().map_or(0, |(_, rec)| rec.len());
    ScenarioSummary {
        scenario: r.scenario.clone(),
        fs_hz: r.fs_hz,
        duration_s: sig(len as f64 / r.fs_hz),
        frf_nperseg: r.nperseg,
        frf_averages: r.averages,
        judged_band_hz: sig_band(r.judged_band_hz),
        controllers: r
            .runs
            .iter()
            .map(|run| controller_summary(o, run))
            .collect(),
    }
}
