//! The design models `avc tune` searches over, identified from the measured FRFs alone.

use super::TuneError;
use crate::paper::stages::{disturbance_generator, identify, identify_as, IdentSpec, StageError};
use avc_ident::band::Band;
use avc_ident::frf::Frf;
use avc_ident::identify::Target;
use avc_ident::lti::StateSpace;

/// Half-width of the window a resonance must dominate, relative to its frequency.
const PEAK_WINDOW: f64 = 0.03;
/// Half-width of the window whose median a resonance must exceed, relative.
const MEDIAN_WINDOW: f64 = 0.15;
/// How far (dB) a resonance must rise above that median.
const PROMINENCE_DB: f64 = 10.0;
/// The lowest line identification uses (Hz): the patches have no static path to the velocity.
const FMIN_HZ: f64 = 1.0;

/// The resonances of an FRF in `band` (ascending; never below 1 Hz): the lines where the sum of
/// `|H|` over every channel pair is the largest within +-3 % and at least 10 dB above its median
/// over +-15 %. The same rule serves every beam: no frequency of this rig is built in.
pub fn resonances(frf: &Frf, band: Band) -> Vec<f64> {
    let f = frf.freqs_hz();
    let mag: Vec<f64> = frf
        .h()
        .iter()
        .map(|h| {
            (0..h.nrows())
                .flat_map(|i| (0..h.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| h[(i, j)].norm())
                .sum()
        })
        .collect();
    let range = |fc: f64, rel: f64| {
        let a = f.partition_point(|&x| x < fc * (1.0 - rel));
        let b = f.partition_point(|&x| x <= fc * (1.0 + rel));
        a..b
    };
    let mut out = Vec::new();
    for (k, &fk) in f.iter().enumerate() {
        if fk < FMIN_HZ || !band.contains(fk) || !mag[k].is_finite() {
            continue;
        }
        let peak = range(fk, PEAK_WINDOW);
        if peak.clone().any(|j| mag[j] > mag[k]) {
            continue;
        }
        let mut around: Vec<f64> = mag[range(fk, MEDIAN_WINDOW)].to_vec();
        around.sort_by(f64::total_cmp);
        let median = around[around.len() / 2];
        if mag[k] >= median * 10f64.powf(PROMINENCE_DB / 20.0) {
            out.push(fk);
        }
    }
    out
}

/// One identified design plant.
#[derive(Clone, Debug)]
pub struct PlantModel {
    /// `0-250 Hz, 6 states`-like label.
    pub label: String,
    /// Band of the fit.
    pub band: Band,
    /// Continuous (or discrete at the control period, from a control-rate FRF), the FRF's
    /// channels.
    pub model: StateSpace,
    /// Relative FRF error of the fit (all channels).
    pub fit: f64,
}

/// The models of a tuning: design-plant candidates and the disturbance generator.
#[derive(Clone, Debug)]
pub struct DesignModels {
    pub plants: Vec<PlantModel>,
    /// The disturbance generator (eq. 2) from the disturbance FRF.
    pub generator: StateSpace,
    /// The target resonances (the modes the search maximises), Hz.
    pub target_modes_hz: Vec<f64>,
    /// Every resonance of the plant FRF, Hz.
    pub plant_modes_hz: Vec<f64>,
}

impl DesignModels {
    /// Identify the candidates (module documentation of [`super`]): the plant on the target
    /// band (up to halfway between the last target resonance and the next, or the last line) and
    /// on the whole plant FRF, `2 n` states for the `n` resonances of each, in the domain
    /// `plant_target`; the generator (continuous: only its modes matter) with `2 n` states for
    /// the disturbance FRF's resonances.
    pub fn identify(
        plant: &Frf,
        disturbance: &Frf,
        target_modes: usize,
        plant_target: Target,
    ) -> Result<Self, TuneError> {
        let plant_hi = plant.freqs_hz().last().copied().unwrap_or(0.0);
        let plant_modes_hz = resonances(plant, Band::ALL);
        if plant_modes_hz.is_empty() {
            return Err(TuneError::NoResonance {
                lo: FMIN_HZ,
                hi: plant_hi,
            });
        }
        let n_target = target_modes.min(plant_modes_hz.len());
        let target_modes_hz = plant_modes_hz[..n_target].to_vec();
        let target_hi = match plant_modes_hz.get(n_target) {
            Some(next) => 0.5 * (plant_modes_hz[n_target - 1] + next),
            None => plant_hi,
        };
        let mut plants = Vec::new();
        for (hi, n) in [(target_hi, n_target), (plant_hi, plant_modes_hz.len())] {
            if plants
                .iter()
                .any(|p: &PlantModel| p.model.nstates() == 2 * n)
            {
                continue;
            }
            let band = Band::new(FMIN_HZ, hi)?;
            let spec = IdentSpec {
                which: "plant",
                order: 2 * n,
                band,
            };
            let id = identify_as(plant, spec, plant_target)?;
            plants.push(PlantModel {
                label: format!("{FMIN_HZ}-{hi:.0} Hz, {} states", 2 * n),
                band,
                model: id.model,
                fit: id.fit.overall,
            });
        }
        let dist_hi = disturbance.freqs_hz().last().copied().unwrap_or(0.0);
        let dist_modes = resonances(disturbance, Band::ALL).len().max(1);
        let path = identify(
            disturbance,
            IdentSpec {
                which: "disturbance",
                order: 2 * dist_modes,
                band: Band::new(FMIN_HZ, dist_hi)?,
            },
        )?;
        let generator = disturbance_generator(&path.model).map_err(|source| {
            TuneError::Stage(StageError::Model {
                which: "disturbance generator",
                source,
            })
        })?;
        Ok(DesignModels {
            plants,
            generator,
            target_modes_hz,
            plant_modes_hz,
        })
    }
}
