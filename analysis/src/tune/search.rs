//! The coordinate-descent search of `avc tune` (module documentation of [`super`]).

use super::models::DesignModels;
use super::robust::robust_loops;
use super::settings::{DesignBands, TuneSettings};
use super::TuneError;
use crate::predict::{predict_design, MeasuredLoop, PredictSettings, Sampling};
use avc_control::design::{DesignConfig, DiscretePlant, RepetitiveDesign};
use avc_control::modal_weights::mode_projectors;
use avc_ident::frf::Frf;
use avc_ident::identify::Target;
use serde::Serialize;

/// `gamma` values tried (the prescribed degree of stability, eq. 18).
const GAMMAS: [f64; 6] = [0.95, 0.98, 0.99, 0.995, 0.998, 0.999];
/// Factors on the base configuration's `r_weight` (down to 1e-5: the former lower end 1e-3 was
/// where descents stopped on the short beams).
const R_SCALES: [f64; 11] = [
    1e-5, 1e-4, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0,
];
/// Observer measurement weights `rf` tried (the paper: 2e-4; down to 2e-12, below the base
/// process-noise weights: a third mode near the anti-aliasing corner needs an observer that
/// fast, rf 2e-9 on a 260 x 3.5 mm beam with its third mode at 693 Hz).
const RFS: [f64; 13] = [
    2.0, 2e-1, 2e-2, 2e-3, 2e-4, 2e-5, 2e-6, 2e-7, 2e-8, 2e-9, 2e-10, 2e-11, 2e-12,
];
/// Observer weights tried per target mode (factors on the base `qf_b`, [`Knobs::observer_weights`]):
/// a 0.40 m beam with a 15 g tip mass, its third mode at 243 Hz, went from +4.4 to +13.1 dB
/// there with 2e4.
const OBSERVER_WEIGHTS: [f64; 7] = [0.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6];
/// Output weights tried per design-plant mode ([`avc_control::modal_weights`]).
const MODE_WEIGHTS: [f64; 10] = [0.0, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8];
/// The pairs of settings (gamma 0, input weight 1, `rf` 2) a stalled descent moves together: the
/// observer's speed against the controller's gain and the degree of stability (one alone can
/// leave the waterbed bound, both together stay inside it).
const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];
/// Rounds of the reach search feeding a better design back to the main descent, at most (the
/// reach is asked once more after the last).
const REACH_ROUNDS: usize = 2;
/// Passes of the coordinate descent at most.
const MAX_PASSES: usize = 4;
/// The internal-model choice without an internal model (`Gamma = 1`).
pub const NO_INTERNAL_MODEL: &str = "none";
/// The internal-model choices: the paper's repetitive MPC and the MPC without it.
pub const INTERNAL_MODELS: [&str; 2] = ["first-mode", NO_INTERNAL_MODEL];
/// The violation of a design that meets the nominal bounds but not the robustness check (less
/// than a nominally unstable one's 100).
const ROBUST_VIOLATION: f64 = 50.0;
/// A target mode the best design attenuates by less than this (dB, the attenuation a design must
/// give each mode on the bench) is searched alone ([`Reach`]).
pub const REACH_DB: f64 = 6.0;

/// The settings the search moves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Knobs {
    /// Index into [`DesignModels::plants`].
    pub plant: usize,
    /// [`avc_control::internal_model::ModeSelection`] text.
    pub internal_model: String,
    pub gamma: f64,
    /// Factor on the base `r_weight`.
    pub r_scale: f64,
    pub rf: f64,
    /// Output weight per design-plant mode.
    pub mode_weights: Vec<f64>,
    /// Extra observer process noise per oscillatory mode of the (discrete) design plant, as
    /// factors on the base `qf_b` ([`avc_control::modal_weights::process_noise`]): the controller
    /// damps only what the observer follows, and a mode the base noise model excites little (a
    /// patch near its node) stays slow in the observer however the controller weighs it. All
    /// zero: the base configuration's `[observer] mode_weights` stay as they are.
    pub observer_weights: Vec<f64>,
    /// The entries of `observer_weights` the search moves: the modes nearest the target modes.
    #[serde(skip)]
    pub observer_modes: Vec<usize>,
}

impl Knobs {
    /// The design configuration of these knobs on `base`.
    pub fn config(&self, base: &DesignConfig) -> DesignConfig {
        let mut c = base.clone();
        c.internal_model = self.internal_model.clone();
        c.mpc.gamma = self.gamma;
        c.mpc.r_weight = base.mpc.r_weight * self.r_scale;
        c.mpc.mode_weights = self.mode_weights.clone();
        c.observer.rf = self.rf;
        if self.observer_weights.iter().any(|&f| f != 0.0) {
            c.observer.mode_weights = self
                .observer_weights
                .iter()
                .map(|f| f * base.observer.qf_b)
                .collect();
        }
        c
    }
}

/// The predicted performance of one candidate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    pub feasible: bool,
    /// How far from feasible (0 when feasible): dB above the amplification bound, plus
    /// `20 log10` of the margin shortfall, plus 100 when unstable.
    pub violation: f64,
    /// The smallest attenuation over the target modes (dB).
    pub min_attenuation_db: f64,
    /// Attenuation per target mode (dB).
    pub attenuation_db: Vec<f64>,
    /// The largest `|T| / |G_d|` over the judged band (dB) and its line.
    pub worst_db: f64,
    pub worst_hz: f64,
    /// `sigma_min(I - L)` over the lines.
    pub margin: f64,
    pub stable: bool,
    /// On how many of the perturbed loops ([`super::robust::ROBUST_CASES`]) the predicted loop
    /// is unstable: checked for a design meeting the nominal bounds when
    /// [`TuneSettings::robust`] asks, and for the best design of each internal model always;
    /// `None` when not checked.
    pub unstable_perturbed: Option<usize>,
    /// FRF RMS ratio closed / open over the judged band.
    pub rms_ratio: f64,
    /// Why the design could not be made, if it could not.
    pub failure: Option<String>,
}

impl Evaluation {
    fn failed(why: String) -> Self {
        Evaluation {
            feasible: false,
            violation: f64::INFINITY,
            min_attenuation_db: f64::NEG_INFINITY,
            attenuation_db: Vec::new(),
            worst_db: f64::INFINITY,
            worst_hz: f64::NAN,
            margin: 0.0,
            stable: false,
            unstable_perturbed: None,
            rms_ratio: f64::INFINITY,
            failure: Some(why),
        }
    }

    /// Strictly better than `other` (module documentation of [`super`]).
    pub fn better_than(&self, other: &Evaluation) -> bool {
        match (self.feasible, other.feasible) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => {
                let d = self.min_attenuation_db - other.min_attenuation_db;
                d > 1e-6 || (d.abs() <= 1e-6 && self.rms_ratio < other.rms_ratio - 1e-9)
            }
            (false, false) => self.violation < other.violation - 1e-9,
        }
    }
}

/// A tuned design with its knobs and predicted performance.
#[derive(Clone, Debug)]
pub struct Tuned {
    pub knobs: Knobs,
    pub design: RepetitiveDesign,
    pub evaluation: Evaluation,
}

/// A target mode the best design attenuates by less than [`REACH_DB`], and what a design could
/// give it alone: the same coordinate descent from the best design, maximising that mode's
/// attenuation under the same bounds. When even that stays below [`REACH_DB`] the mode is out of
/// reach of this bench (its actuators, its signal chain's phase lag, the bounds); otherwise the
/// best design traded it for the other modes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reach {
    pub mode_hz: f64,
    /// Its predicted attenuation in the best design (dB).
    pub attenuation_db: f64,
    /// The largest predicted attenuation of a feasible design maximising it alone (dB).
    pub alone_db: f64,
    /// Every target mode's predicted attenuation in that design (dB).
    pub alone_modes_db: Vec<f64>,
}

impl Reach {
    /// Even the search for this mode alone cannot lift it to [`REACH_DB`].
    pub fn out_of_reach(&self) -> bool {
        self.alone_db < REACH_DB
    }
}

/// The outcome of a tuning.
#[derive(Clone, Debug)]
pub struct TuneResult {
    pub models: DesignModels,
    /// The best design for each internal-model choice of [`INTERNAL_MODELS`] (`None`: no
    /// candidate of that choice could be designed).
    pub per_internal_model: Vec<(String, Option<Tuned>)>,
    /// Index into `per_internal_model` of the best of all.
    pub best: usize,
    /// Candidates evaluated.
    pub evaluations: usize,
    /// The target modes the best design attenuates by less than [`REACH_DB`], each searched
    /// alone.
    pub reach: Vec<Reach>,
}

impl TuneResult {
    /// The best design of all.
    pub fn best(&self) -> &Tuned {
        self.per_internal_model[self.best]
            .1
            .as_ref()
            .expect("the best choice has a design")
    }
}

/// Progress of a tuning: `(done, total)` of the current pass's estimate.
pub type TuneProgress<'a> = &'a (dyn Fn(usize, usize) + Sync);

struct Problem<'a> {
    models: &'a DesignModels,
    base: &'a DesignConfig,
    measured: &'a MeasuredLoop,
    /// The loops of the robustness check ([`super::robust::ROBUST_CASES`]).
    perturbed: &'a [MeasuredLoop],
    predict: &'a PredictSettings,
    settings: &'a TuneSettings,
    /// The target mode maximised alone ([`Reach`]); `None`: the smallest over all of them.
    focus: Option<usize>,
}

/// Where a descent is in the whole search, for the progress callback.
struct Sweeps<'a> {
    done: usize,
    total: usize,
    evaluations: usize,
    progress: TuneProgress<'a>,
}

impl Problem<'_> {
    fn design(&self, k: &Knobs) -> Result<RepetitiveDesign, String> {
        RepetitiveDesign::new(
            &self.models.plants[k.plant].model,
            &self.models.generator,
            &k.config(self.base),
        )
        .map_err(|e| e.to_string())
    }

    fn evaluate(&self, k: &Knobs) -> Evaluation {
        let design = match self.design(k) {
            Ok(d) => d,
            Err(e) => return Evaluation::failed(e),
        };
        let p = match predict_design(self.measured, &design, self.predict) {
            Ok(p) => p,
            Err(e) => return Evaluation::failed(e.to_string()),
        };
        let Some(pair) = p.pairs.first() else {
            return Evaluation::failed("no output/disturbance pair".into());
        };
        let attenuation_db: Vec<f64> = pair.modes.iter().map(|m| m.attenuation_db).collect();
        let min_attenuation_db = objective(&attenuation_db, self.focus);
        let s = self.settings;
        let margin = p.margin.sigma_min;
        let violation = (pair.worst.db - s.amplification_db).max(0.0)
            + if margin < s.margin {
                20.0 * (s.margin / margin.max(1e-12)).log10()
            } else {
                0.0
            }
            + if p.stable { 0.0 } else { 100.0 };
        let nominal = violation == 0.0 && min_attenuation_db.is_finite();
        let unstable_perturbed = (nominal && s.robust).then(|| self.unstable_perturbed(&design));
        // graded: the share of unstable perturbed loops, then the nominal margin's shortfall
        // from 1 (a loop farther from the critical point tolerates more)
        let not_robust = match unstable_perturbed {
            Some(n) if n > 0 => {
                ROBUST_VIOLATION * n as f64 / self.perturbed.len() as f64 + (1.0 - margin).max(0.0)
            }
            _ => 0.0,
        };
        let violation = violation + not_robust;
        Evaluation {
            feasible: nominal && not_robust == 0.0,
            violation,
            min_attenuation_db,
            attenuation_db,
            worst_db: pair.worst.db,
            worst_hz: pair.worst.freq_hz,
            margin,
            stable: p.stable,
            unstable_perturbed,
            rms_ratio: pair.band_rms_ratio,
            failure: None,
        }
    }

    /// On how many perturbed loops the loop of `design` is predicted unstable (or cannot be
    /// predicted).
    fn unstable_perturbed(&self, design: &RepetitiveDesign) -> usize {
        self.perturbed
            .iter()
            .filter(|m| !predict_design(m, design, self.predict).is_ok_and(|p| p.stable))
            .count()
    }

    /// Evaluate `list` on every available core, results in list order.
    fn evaluate_all(&self, list: &[Knobs]) -> Vec<Evaluation> {
        let workers = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
            .min(list.len().max(1));
        let chunk = list.len().div_ceil(workers.max(1)).max(1);
        std::thread::scope(|scope| {
            let handles: Vec<_> = list
                .chunks(chunk)
                .map(|part| {
                    scope.spawn(move || part.iter().map(|k| self.evaluate(k)).collect::<Vec<_>>())
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap_or_default())
                .collect::<Vec<Evaluation>>()
        })
    }

    /// Coordinate descent from `start` (module documentation of [`super`]): every value of one
    /// setting with the others fixed, the best kept, until a pass changes nothing.
    fn descend(&self, start: Knobs, sweeps: &mut Sweeps) -> (Knobs, Evaluation) {
        let mut cur_eval = self.evaluate(&start);
        let mut cur = start;
        sweeps.evaluations += 1;
        let dims = dimensions(&cur, self.settings);
        for _ in 0..MAX_PASSES {
            let mut changed = false;
            for dim in 0..dims {
                let list = neighbours(&cur, dim);
                changed |= self.take_best(list, &mut cur, &mut cur_eval, sweeps);
            }
            if !changed {
                // stalled on single settings: the pairs of the loop-wide settings, moved together
                for (d1, d2) in PAIRS {
                    let list: Vec<Knobs> = neighbours(&cur, d1)
                        .iter()
                        .flat_map(|k| neighbours(k, d2))
                        .collect();
                    changed |= self.take_best(list, &mut cur, &mut cur_eval, sweeps);
                }
            }
            if !changed {
                break;
            }
        }
        (cur, cur_eval)
    }
}

impl Problem<'_> {
    /// The design of `k` with its evaluation `e` and the perturbed-stability verdict; `None` when
    /// it cannot be designed.
    fn tuned(&self, k: &Knobs, e: &Evaluation) -> Option<Tuned> {
        let design = self.design(k).ok()?;
        let mut evaluation = e.clone();
        evaluation
            .unstable_perturbed
            .get_or_insert_with(|| self.unstable_perturbed(&design));
        Some(Tuned {
            knobs: k.clone(),
            design,
            evaluation,
        })
    }

    /// Evaluate the candidates of one sweep (those different from `cur`) and move `cur` to the
    /// best if it is better; true when it moved.
    fn take_best(
        &self,
        list: Vec<Knobs>,
        cur: &mut Knobs,
        cur_eval: &mut Evaluation,
        sweeps: &mut Sweeps,
    ) -> bool {
        let list: Vec<Knobs> = list.into_iter().filter(|k| k != cur).collect();
        let evals = self.evaluate_all(&list);
        sweeps.evaluations += list.len();
        let mut changed = false;
        for (k, e) in list.into_iter().zip(evals) {
            if e.better_than(cur_eval) {
                *cur = k;
                *cur_eval = e;
                changed = true;
            }
        }
        sweeps.done += 1;
        (sweeps.progress)(sweeps.done.min(sweeps.total), sweeps.total);
        changed
    }
}

/// The attenuation a search maximises: that of the `focus` mode ([`Reach`]), or the smallest.
fn objective(attenuation_db: &[f64], focus: Option<usize>) -> f64 {
    match focus {
        Some(j) => attenuation_db.get(j).copied().unwrap_or(f64::NEG_INFINITY),
        None => attenuation_db.iter().copied().fold(f64::INFINITY, f64::min),
    }
}

/// The settings a descent from `k` moves: gamma, the input weight, `rf` and, when the settings
/// allow, one output weight per design-plant mode and one observer weight per target mode.
fn dimensions(k: &Knobs, settings: &TuneSettings) -> usize {
    3 + if settings.mode_weights {
        k.mode_weights.len() + k.observer_modes.len()
    } else {
        0
    }
}

/// The sweeps of a descent from `k` at most.
fn sweeps_of(k: &Knobs, settings: &TuneSettings) -> usize {
    MAX_PASSES * (dimensions(k, settings) + PAIRS.len())
}

/// The values of setting `dim` around `k` (`dim` 0: gamma, 1: r_scale, 2: rf, then the output
/// weights, then the observer weights).
fn neighbours(k: &Knobs, dim: usize) -> Vec<Knobs> {
    let nm = k.mode_weights.len();
    let with = |f: &dyn Fn(&mut Knobs)| {
        let mut n = k.clone();
        f(&mut n);
        n
    };
    match dim {
        0 => GAMMAS.iter().map(|&g| with(&|n| n.gamma = g)).collect(),
        1 => R_SCALES.iter().map(|&r| with(&|n| n.r_scale = r)).collect(),
        2 => RFS.iter().map(|&r| with(&|n| n.rf = r)).collect(),
        d if d < 3 + nm => MODE_WEIGHTS
            .iter()
            .map(|&w| with(&|n| n.mode_weights[d - 3] = w))
            .collect(),
        d => {
            let i = k.observer_modes[d - 3 - nm];
            OBSERVER_WEIGHTS
                .iter()
                .map(|&w| with(&|n| n.observer_weights[i] = w))
                .collect()
        }
    }
}

/// The oscillatory modes of the discrete design plant `plant` (their count: the observer's mode
/// weights, [`avc_control::modal_weights::process_noise`]) and, for each target mode, the index
/// of the one nearest in frequency (ascending, no repeats).
fn observed_modes(plant: &DiscretePlant, ts: f64, targets_hz: &[f64]) -> (usize, Vec<usize>) {
    let Ok(modes) = mode_projectors(plant.sys.a()) else {
        return (0, Vec::new());
    };
    let hz: Vec<f64> = modes
        .iter()
        .map(|m| m.angle / (2.0 * std::f64::consts::PI * ts))
        .collect();
    let mut nearest: Vec<usize> = targets_hz
        .iter()
        .filter_map(|&t| {
            (0..hz.len()).min_by(|&a, &b| (hz[a] - t).abs().total_cmp(&(hz[b] - t).abs()))
        })
        .collect();
    nearest.sort_unstable();
    nearest.dedup();
    (hz.len(), nearest)
}

/// Search the design (module documentation of [`super`]) for the measured `plant` and
/// `disturbance` FRFs from `base`; `progress` is called after every sweep.
pub fn tune(
    plant: &Frf,
    disturbance: &Frf,
    base: &DesignConfig,
    settings: &TuneSettings,
    progress: TuneProgress<'_>,
) -> Result<TuneResult, TuneError> {
    settings.check()?;
    // the last line may fall short of the band's end by less than two line spacings
    let f = plant.freqs_hz();
    let plant_hz = f.last().copied().unwrap_or(0.0);
    let spacing = match f {
        [.., a, b] => b - a,
        _ => 0.0,
    };
    if plant_hz + 2.0 * spacing < settings.judged_hz.hi_hz() * (1.0 - 1e-9) {
        return Err(TuneError::BandNotMeasured {
            plant_hz,
            judged_hz: settings.judged_hz.hi_hz(),
        });
    }
    let plant_target = match settings.sampling {
        Sampling::Analyser => Target::Continuous { alpha: None },
        Sampling::ControlRate => Target::Discrete { ts: base.ts },
    };
    let models = DesignModels::identify(plant, disturbance, settings.target_modes, plant_target)?;
    // the measured loop depends only on the channels and the period, the same for every candidate
    let probe = RepetitiveDesign::new(
        &models.plants[0].model,
        &models.generator,
        &DesignConfig {
            internal_model: NO_INTERNAL_MODEL.into(),
            ..base.clone()
        },
    )?;
    let measured = MeasuredLoop::for_design(plant, Some(disturbance), &probe, settings.sampling)?;
    let whole = &models.plants[models.plants.len() - 1].model;
    let perturbed = robust_loops(plant, disturbance, whole, &probe, settings.sampling)?;
    let predict = PredictSettings {
        modes_hz: models.target_modes_hz.clone(),
        band_hz: settings.judged_hz,
        ..PredictSettings::default()
    };
    let problem = Problem {
        models: &models,
        base,
        measured: &measured,
        perturbed: &perturbed,
        predict: &predict,
        settings,
        focus: None,
    };
    let last = models.plants.len() - 1;
    let tried = |i: usize| match settings.design_bands {
        DesignBands::Target => i == 0,
        DesignBands::Whole => i == last,
        DesignBands::Both => true,
    };
    // the observer's modes of each design plant (the same for every internal model)
    let observed: Vec<(usize, Vec<usize>)> = models
        .plants
        .iter()
        .map(|p| {
            let d = DiscretePlant::new(&p.model, base.ts, &base.disturbance_inputs)?;
            Ok(observed_modes(&d, base.ts, &models.target_modes_hz))
        })
        .collect::<Result<_, TuneError>>()?;
    let starts: Vec<Knobs> = INTERNAL_MODELS
        .iter()
        .flat_map(|im| {
            models
                .plants
                .iter()
                .enumerate()
                .filter(|(i, _)| tried(*i))
                .map(|(i, p)| {
                    let count = observed[i].0;
                    Knobs {
                        plant: i,
                        internal_model: im.to_string(),
                        gamma: base.mpc.gamma,
                        r_scale: 1.0,
                        rf: base.observer.rf,
                        mode_weights: vec![0.0; p.model.nstates() / 2],
                        observer_weights: vec![0.0; count],
                        // moved only when a target mode is left below REACH_DB (below)
                        observer_modes: Vec::new(),
                    }
                })
        })
        .collect::<Vec<_>>();
    let mut sweeps = Sweeps {
        done: 0,
        // one descent per start, three with the robustness check (below)
        total: starts.iter().map(|k| sweeps_of(k, settings)).sum::<usize>()
            * if settings.robust { 3 } else { 1 },
        evaluations: 0,
        progress,
    };
    // the nominal optimum first; with the robustness check, the robust descent both on from it
    // (the robust design nearest to the nominal one) and from the start, the better kept: from
    // the nominal optimum the first move that makes the design robust can cost most of its
    // attenuation (the 380 x 3.5 mm beam: +14.8 / +3.8 / +4.0 dB predicted from it, +24.2 /
    // +10.8 / +11.6 from the start, both robust)
    let nominal_settings = TuneSettings {
        robust: false,
        ..settings.clone()
    };
    let nominal = Problem {
        settings: &nominal_settings,
        ..problem
    };
    let results: Vec<(Knobs, Evaluation)> = starts
        .into_iter()
        .map(|start| {
            let (k, e) = nominal.descend(start.clone(), &mut sweeps);
            if !settings.robust {
                (k, e)
            } else {
                let near = problem.descend(k, &mut sweeps);
                let fresh = problem.descend(start, &mut sweeps);
                if fresh.1.better_than(&near.1) {
                    fresh
                } else {
                    near
                }
            }
        })
        .collect();
    let mut per_internal_model = Vec::new();
    for im in INTERNAL_MODELS {
        let mut best: Option<&(Knobs, Evaluation)> = None;
        for r in results.iter().filter(|(k, _)| k.internal_model == im) {
            if best.is_none_or(|b| r.1.better_than(&b.1)) {
                best = Some(r);
            }
        }
        let tuned = match best {
            Some((k, e)) if e.failure.is_none() => problem.tuned(k, e),
            _ => None,
        };
        per_internal_model.push((im.to_string(), tuned));
    }
    let mut best: Option<usize> = None;
    for (i, (_, t)) in per_internal_model.iter().enumerate() {
        if let Some(t) = t {
            let beats = best.is_none_or(|b| {
                let other = per_internal_model[b].1.as_ref().expect("checked");
                t.evaluation.better_than(&other.evaluation)
            });
            if beats {
                best = Some(i);
            }
        }
    }
    let best = best.ok_or_else(|| {
        TuneError::NoDesign(
            results
                .iter()
                .find_map(|(_, e)| e.failure.clone())
                .unwrap_or_else(|| "no candidate".into()),
        )
    })?;
    let (im, chosen) = &per_internal_model[best];
    let e = &chosen
        .as_ref()
        .expect("the best choice has a design")
        .evaluation;
    if !e.feasible {
        return Err(TuneError::Infeasible {
            internal_model: im.clone(),
            worst_db: e.worst_db,
            worst_hz: e.worst_hz,
            margin: e.margin,
            stability: if e.stable { "stable" } else { "unstable" },
            max_db: settings.amplification_db,
            min_margin: settings.margin,
        });
    }
    let mut chosen = chosen.clone().expect("the best choice has a design");
    // a weak mode's own search can end on a design that is better for all target modes (the
    // max-min objective has ridges a coordinate descent does not cross): the main descent then
    // continues from it, and the reach is asked again, at most REACH_ROUNDS times
    let mut reach = Vec::new();
    for round in 0..=REACH_ROUNDS {
        let e = chosen.evaluation.clone();
        let weak: Vec<usize> = (0..e.attenuation_db.len())
            .filter(|&j| e.attenuation_db[j] < REACH_DB)
            .collect();
        let mut observing = chosen.knobs.clone();
        observing.observer_modes = observed[observing.plant].1.clone();
        sweeps.total = sweeps.done + weak.len() * sweeps_of(&observing, settings);
        let mut better: Option<(Knobs, Evaluation)> = None;
        reach = weak
            .into_iter()
            .map(|j| {
                let alone = Problem {
                    focus: Some(j),
                    ..problem
                };
                // the observer weights of the target modes join the search here: the mode may be
                // one the observer follows too slowly for the controller to damp
                let (k, a) = alone.descend(observing.clone(), &mut sweeps);
                // the same loop judged for all target modes (only the objective differs)
                let overall = Evaluation {
                    min_attenuation_db: objective(&a.attenuation_db, None),
                    ..a.clone()
                };
                if overall.better_than(better.as_ref().map_or(&e, |b| &b.1)) {
                    better = Some((k, overall));
                }
                Reach {
                    mode_hz: models.target_modes_hz[j],
                    attenuation_db: e.attenuation_db[j],
                    alone_db: if a.feasible {
                        a.attenuation_db[j]
                    } else {
                        e.attenuation_db[j]
                    },
                    alone_modes_db: a.attenuation_db,
                }
            })
            .collect();
        let Some((k, _)) = better.filter(|_| round < REACH_ROUNDS) else {
            break;
        };
        sweeps.total += sweeps_of(&k, settings);
        let (k, e) = problem.descend(k, &mut sweeps);
        match problem.tuned(&k, &e) {
            Some(t) => chosen = t,
            None => break,
        }
        per_internal_model[best].1 = Some(chosen.clone());
        reach.clear();
    }
    progress(sweeps.total, sweeps.total);
    let evaluations = sweeps.evaluations;
    Ok(TuneResult {
        models,
        per_internal_model,
        best,
        evaluations,
        reach,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tune::TuneError;
    use avc_ident::band::Band;
    use avc_ident::frf::read_frf;
    use std::path::Path;

    fn dataset(name: &str) -> Frf {
        read_frf(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../datasets/rig")
                .join(name),
        )
        .unwrap()
    }

    fn rig_base() -> DesignConfig {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/rig/design.toml");
        toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    /// Judged over what the embedded 0-250 Hz plant FRF covers.
    fn narrow() -> TuneSettings {
        TuneSettings {
            judged_hz: Band::constant(5.0, 250.0),
            ..TuneSettings::default()
        }
    }

    /// The embedded rig FRFs (plant 0-250 Hz, disturbance 0-800 Hz), judged over 5-250 Hz: the
    /// search finds a design that the prediction judges feasible and that attenuates each of the
    /// three modes, and reports the best with and without the internal model. (On the bench this
    /// design is not safe: the 0-250 Hz FRF cannot show the 416 and 688 Hz modes it excites; the
    /// README's pipeline measures the plant to 800 Hz.)
    #[test]
    fn the_rig_design_attenuates_every_target_mode_within_the_bounds() {
        let (plant, dist) = (dataset("plant_frf.csv"), dataset("disturbance_frf.csv"));
        let settings = narrow();
        let r = tune(&plant, &dist, &rig_base(), &settings, &|_, _| {}).unwrap();
        assert_eq!(r.models.target_modes_hz.len(), 3);
        for (got, want) in r.models.target_modes_hz.iter().zip([16.07, 77.14, 209.6]) {
            assert!((got / want - 1.0).abs() < 0.01, "{got} vs {want}");
        }
        assert_eq!(r.per_internal_model.len(), INTERNAL_MODELS.len());
        let best = r.best();
        let e = &best.evaluation;
        assert!(e.feasible && e.stable, "{e:?}");
        assert!(e.min_attenuation_db >= 6.0, "{e:?}");
        assert!(e.worst_db <= settings.amplification_db && e.margin >= settings.margin);
        // deterministic: the same search gives the same design
        let again = tune(&plant, &dist, &rig_base(), &settings, &|_, _| {}).unwrap();
        assert_eq!(again.best().knobs, best.knobs);
    }

    /// Every best design carries the robustness verdict; asked for, the search returns a
    /// design stable on every perturbed loop, from no fewer evaluations than the nominal one.
    #[test]
    fn the_robust_search_returns_a_design_stable_on_every_perturbed_loop() {
        let (plant, dist) = (dataset("plant_frf.csv"), dataset("disturbance_frf.csv"));
        let nominal = tune(&plant, &dist, &rig_base(), &narrow(), &|_, _| {}).unwrap();
        for (_, t) in &nominal.per_internal_model {
            assert!(t.as_ref().unwrap().evaluation.unstable_perturbed.is_some());
        }
        let settings = TuneSettings {
            robust: true,
            ..narrow()
        };
        let r = tune(&plant, &dist, &rig_base(), &settings, &|_, _| {}).unwrap();
        let e = &r.best().evaluation;
        assert!(e.feasible, "{e:?}");
        assert_eq!(e.unstable_perturbed, Some(0), "{e:?}");
        assert!(r.evaluations > nominal.evaluations);
    }

    /// Under a tight amplification bound the best design leaves a mode below `REACH_DB`; the
    /// search of that mode alone starts from the best design, so it never gives less, and the
    /// verdict follows from it.
    #[test]
    fn a_mode_below_the_reach_is_searched_alone() {
        let (plant, dist) = (dataset("plant_frf.csv"), dataset("disturbance_frf.csv"));
        let settings = TuneSettings {
            amplification_db: 0.5,
            ..narrow()
        };
        let r = tune(&plant, &dist, &rig_base(), &settings, &|_, _| {}).unwrap();
        let e = &r.best().evaluation;
        let weak = e.attenuation_db.iter().filter(|&&a| a < REACH_DB).count();
        assert!(weak > 0, "{e:?}");
        assert_eq!(r.reach.len(), weak);
        for m in &r.reach {
            assert!(m.alone_db >= m.attenuation_db - 1e-9, "{m:?}");
            assert_eq!(m.alone_modes_db.len(), e.attenuation_db.len());
            // a feasible design the reach found (it lifted the mode) that is better for all
            // target modes would have become the best and restarted the descent: none is
            if m.alone_db > m.attenuation_db + 1e-9 {
                let alone_min = m
                    .alone_modes_db
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
                assert!(alone_min <= e.min_attenuation_db + 1e-6, "{m:?} vs {e:?}");
            }
        }
    }

    /// The ablation settings: without mode weights every weight stays zero; with the target band
    /// only, the design plant is the target-band model; the names parse.
    #[test]
    fn mode_weights_and_design_bands_can_be_left_out() {
        let (plant, dist) = (dataset("plant_frf.csv"), dataset("disturbance_frf.csv"));
        let settings = TuneSettings {
            mode_weights: false,
            design_bands: DesignBands::Target,
            ..narrow()
        };
        let r = tune(&plant, &dist, &rig_base(), &settings, &|_, _| {}).unwrap();
        for (_, t) in &r.per_internal_model {
            let k = &t.as_ref().unwrap().knobs;
            assert_eq!(k.plant, 0);
            assert!(k.mode_weights.iter().all(|&w| w == 0.0), "{k:?}");
        }
        assert_eq!("whole".parse::<DesignBands>(), Ok(DesignBands::Whole));
        assert!("all".parse::<DesignBands>().is_err());
    }

    /// The observer weights are factors on the base `qf_b`; all zero leaves the paper's noise
    /// model (no mode weights at all).
    #[test]
    fn observer_weights_scale_the_base_process_noise() {
        let base = rig_base();
        let mut k = Knobs {
            plant: 0,
            internal_model: NO_INTERNAL_MODEL.into(),
            gamma: 0.95,
            r_scale: 1.0,
            rf: 2.0,
            mode_weights: vec![0.0; 3],
            observer_weights: vec![0.0; 3],
            observer_modes: vec![2],
        };
        assert!(k.config(&base).observer.mode_weights.is_empty());
        k.observer_weights[2] = 1e4;
        let w = k.config(&base).observer.mode_weights;
        assert_eq!(w, vec![0.0, 0.0, 1e4 * base.observer.qf_b]);
        // the search moves only the observed modes' entries
        let moved = neighbours(&k, 3 + 3);
        assert_eq!(moved.len(), OBSERVER_WEIGHTS.len());
        assert!(moved.iter().all(|n| n.observer_weights[..2] == [0.0, 0.0]));
    }

    #[test]
    fn bad_settings_short_frfs_and_missing_channels_are_named() {
        let (plant, dist) = (dataset("plant_frf.csv"), dataset("disturbance_frf.csv"));
        let bad = TuneSettings {
            target_modes: 0,
            ..narrow()
        };
        assert!(matches!(
            tune(&plant, &dist, &rig_base(), &bad, &|_, _| {}),
            Err(TuneError::BadSetting {
                field: "target_modes",
                ..
            })
        ));
        // a 0-250 Hz plant FRF judged up to 800 Hz: refused, not guessed
        assert!(matches!(
            tune(
                &plant,
                &dist,
                &rig_base(),
                &TuneSettings::default(),
                &|_, _| {}
            ),
            Err(TuneError::BandNotMeasured { .. })
        ));
        // the disturbance FRF as the plant FRF: no actuator columns
        assert!(matches!(
            tune(&dist, &dist, &rig_base(), &narrow(), &|_, _| {}),
            Err(TuneError::Predict(_)) | Err(TuneError::Design(_))
        ));
    }
}
