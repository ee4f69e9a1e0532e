//! [`evaluate_runs`]: every number of [`super`] applied to a whole runs directory, and the
//! closed-loop and controller FRFs it is computed from.

use super::bands::{amplification_bands, band_rms_ratio, judged_band};
use super::coherence::{coherence_away, coherence_summary};
use super::error::EvalError;
use super::gaps::{fault_intervals, judged, outside_faults};
use super::metrics::{rms, saturation, stats};
use super::modes::judge_modes;
use super::results::{
    ActuatorUse, AmplificationBand, Results, RunResult, VersusOpen, RESULTS_FORMAT,
};
use super::settings::{welch_plan, AnalyzeSettings};
use crate::runs::{RunSet, OBSERVER_ERROR_CHANNEL, OPEN_LOOP};
use avc_ident::band::Band;
use avc_ident::record::TimeRecord;
use avc_ident::spectral::{estimate_frf, Estimator, FrfEstimate, WelchConfig};

/// What [`evaluate`] computed: the numbers, and the closed-loop FRFs and the Welch plan they
/// came from (for the figures: nothing needs to estimate them again).
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub results: Results,
    /// The Welch plan of the closed-loop FRFs (also the one of the controller FRFs,
    /// [`controller_frfs`]).
    pub plan: WelchConfig,
    /// [`closed_loop_frfs`] of every run, in manifest order.
    pub closed: Vec<(String, FrfEstimate)>,
}

/// [`evaluate`]'s numbers alone (RESULTS.json of `avc analyze`).
pub fn evaluate_runs(set: &RunSet, settings: &AnalyzeSettings) -> Result<Results, EvalError> {
    evaluate(set, settings).map(|e| e.results)
}

/// Evaluate every run of `set` (paper Section 4): output RMS, actuator saturation, observer error,
/// closed-loop FRF disturbance -> output with coherence and, against the `open` run when the set
/// has one, the RMS ratio, the attenuation per excited mode, the band RMS ratio and the amplifying
/// bands within the excitation band (module docs). The time-domain numbers leave out the
/// manifest's fault intervals and the missing samples, the FRFs the segments holding one
/// ([`super::gaps`]); each run reports how many samples and segments that left out.
pub fn evaluate(set: &RunSet, settings: &AnalyzeSettings) -> Result<Evaluation, EvalError> {
    let m = &set.manifest;
    let (first, shortest) = match (
        set.runs.first(),
        set.runs.iter().map(|(_, r)| r.len()).min(),
    ) {
        (Some((_, r)), Some(n)) => (r, n),
        _ => return Err(EvalError::Empty("the run set has no runs".into())),
    };
    let fs = first.fs_hz();
    let config = welch_plan(shortest, settings)?;
    let nperseg = config.nperseg;
    let closed = closed_loop_frfs(set, &config)?;
    let frfs: Vec<&FrfEstimate> = closed.iter().map(|(_, e)| e).collect();
    let faults = fault_intervals(m)?;
    let keep: Vec<Vec<bool>> = set
        .runs
        .iter()
        .map(|(_, rec)| outside_faults(rec, &faults))
        .collect();
    let output_of = |(c, rec): &(String, TimeRecord), keep: &[bool]| {
        Ok::<_, EvalError>(judged(channel_of(rec, c, &m.output)?, keep))
    };
    let open = set
        .runs
        .iter()
        .zip(&frfs)
        .zip(&keep)
        .find(|((run, _), _)| run.0 == OPEN_LOOP)
        .map(|((run, est), keep)| Ok::<_, EvalError>((rms(&output_of(run, keep)?)?, &est.frf)))
        .transpose()?;
    let band_hz = frfs[0]
        .frf
        .span()
        .ok_or_else(|| EvalError::Empty("the closed-loop FRF holds no line".into()))?;
    let judged_band_hz = judged_band(band_hz, m.excitation_hz)?;
    let runs = set
        .runs
        .iter()
        .zip(&frfs)
        .zip(&keep)
        .map(|((run, est), keep)| {
            let (c, rec) = run;
            let output = output_of(run, keep)?;
            let output_rms = rms(&output)?;
            let actuators = m
                .actuators
                .iter()
                .map(|a| {
                    Ok(ActuatorUse {
                        actuator: a.clone(),
                        saturation: saturation(&judged(channel_of(rec, c, a)?, keep), m.u_max, fs)?,
                    })
                })
                .collect::<Result<Vec<_>, EvalError>>()?;
            let observer_error = rec
                .channel(OBSERVER_ERROR_CHANNEL)
                .ok()
                .map(|e| judged(e, keep))
                .filter(|e| !e.is_empty())
                .map(|e| stats(&e))
                .transpose()?;
            let versus_open = match open {
                Some((open_rms, open_frf)) if c != OPEN_LOOP => Some(VersusOpen {
                    rms_ratio: output_rms / open_rms,
                    band_rms_ratio: band_rms_ratio(
                        open_frf,
                        &est.frf,
                        &m.output,
                        &m.disturbance,
                        judged_band_hz,
                    )?,
                    modes: judge_modes(
                        open_frf,
                        &est.frf,
                        &m.output,
                        &m.disturbance,
                        &m.modes_hz,
                        settings.mode_window,
                        m.excitation_hz,
                    )?,
                    amplification_bands: amplification_bands(
                        open_frf,
                        &est.frf,
                        &m.output,
                        &m.disturbance,
                        settings.amplification_db,
                        judged_band_hz,
                    )?
                    .into_iter()
                    .map(|(band, worst_db)| AmplificationBand {
                        start_hz: band.lo_hz(),
                        end_hz: band.hi_hz(),
                        worst_db,
                    })
                    .collect(),
                }),
                _ => None,
            };
            Ok(RunResult {
                controller: c.clone(),
                output_rms,
                actuators,
                observer_error,
                coherence: coherence_summary(est)?,
                coherence_away: coherence_away(est),
                versus_open,
                excluded_samples: rec.len() - output.len(),
                dropped_segments: est.dropped_segments,
            })
        })
        .collect::<Result<Vec<_>, EvalError>>()?;
    let results = Results {
        format: RESULTS_FORMAT.to_string(),
        scenario: m.scenario.clone(),
        disturbance: m.disturbance.clone(),
        output: m.output.clone(),
        u_max: m.u_max,
        fs_hz: fs,
        nperseg,
        noverlap: frfs[0].noverlap,
        df_hz: frfs[0].df_hz,
        averages: frfs.iter().map(|e| e.averages).min().unwrap_or(0),
        band_hz,
        excitation_hz: m.excitation_hz,
        judged_band_hz,
        faults,
        runs,
    };
    Ok(Evaluation {
        results,
        plan: config,
        closed,
    })
}

/// The closed-loop FRF disturbance -> output of every run (paper Figs 12–13): Welch H1 with
/// `config` over the whole band, with the coherence, in manifest order. [`evaluate_runs`] uses
/// it with Hann, 2/3 overlap and its segment length; the paper's plan is
/// [`crate::experiments::scenario::paper_random_welch`].
pub fn closed_loop_frfs(
    set: &RunSet,
    config: &WelchConfig,
) -> Result<Vec<(String, FrfEstimate)>, EvalError> {
    let m = &set.manifest;
    run_frfs(
        set.runs.iter(),
        &[m.disturbance.as_str()],
        &[m.output.as_str()],
        config,
        Estimator::H1,
    )
}

/// The controller's own FRF from the measured output to each actuator voltage (paper Fig 14,
/// spillover): Welch H2 (`S_uu / S_uy` per actuator: unbiased by noise on the actuator side, which
/// the actuator input noise is) with `config`,
/// one per run except [`OPEN_LOOP`], in manifest order. Excitation = the output channel,
/// responses = the manifest's actuator channels (applied volts), so recorded lab runs work too.
pub fn controller_frfs(
    set: &RunSet,
    config: &WelchConfig,
) -> Result<Vec<(String, FrfEstimate)>, EvalError> {
    let m = &set.manifest;
    let actuators: Vec<&str> = m.actuators.iter().map(String::as_str).collect();
    run_frfs(
        set.runs.iter().filter(|(c, _)| c != OPEN_LOOP),
        &[m.output.as_str()],
        &actuators,
        config,
        Estimator::H2,
    )
}

/// The Welch FRF `excitation -> responses` of each run, named by its controller.
fn run_frfs<'a>(
    runs: impl Iterator<Item = &'a (String, TimeRecord)>,
    excitation: &[&str],
    responses: &[&str],
    config: &WelchConfig,
    estimator: Estimator,
) -> Result<Vec<(String, FrfEstimate)>, EvalError> {
    runs.map(|(c, rec)| {
        estimate_frf(rec, excitation, responses, config, estimator, Band::ALL)
            .map(|e| (c.clone(), e))
            .map_err(|source| EvalError::Spectral {
                controller: c.clone(),
                source,
            })
    })
    .collect()
}

/// A channel the manifest names (present when the set came from [`crate::runs::read_runs`]).
fn channel_of<'a>(
    rec: &'a TimeRecord,
    controller: &str,
    name: &str,
) -> Result<&'a [f64], EvalError> {
    rec.channel(name).map_err(|_| EvalError::MissingRunChannel {
        controller: controller.into(),
        channel: name.into(),
    })
}
