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

/// States the whole-band plant may take beyond `2 n` for its `n` resonances: the signal chain
/// (anti-aliasing filter, hold, delay) and the modes the sampling folds into the band need
/// states of their own, and a resonance the picker misses (a folded one, a weak one) too.
pub const MAX_EXTRA_STATES: usize = 8;
/// The whole-band order is the lowest whose relative fit error is within this factor of the
/// smallest among `2 n ..= 2 n + MAX_EXTRA_STATES` (6 dB).
pub const FIT_FACTOR: f64 = 2.0;

/// The design plant of `order` states identified on `band`.
fn identify_plant(
    plant: &Frf,
    band: Band,
    order: usize,
    target: Target,
) -> Result<PlantModel, TuneError> {
    let spec = IdentSpec {
        which: "plant",
        order,
        band,
    };
    let id = identify_as(plant, spec, target)?;
    Ok(PlantModel {
        label: format!("{}-{:.0} Hz, {order} states", band.lo_hz(), band.hi_hz()),
        band,
        model: id.model,
        fit: id.fit.overall,
    })
}

/// The whole-band design plant: `2 n` states for the `n` resonances picked, or more when the
/// fit says so (the lowest order of `2 n ..= 2 n + MAX_EXTRA_STATES` whose fit error is within
/// [`FIT_FACTOR`] of the best; orders the data cannot support end the scan). On the default rig
/// measured at the control rate: 12 states fit to -16.5 dB, 14 to -36.4 dB, 16 to -50.0 dB.
fn whole_band_plant(
    plant: &Frf,
    band: Band,
    states: usize,
    target: Target,
) -> Result<PlantModel, TuneError> {
    let mut fits = vec![identify_plant(plant, band, states, target)?];
    for extra in (2..=MAX_EXTRA_STATES).step_by(2) {
        match identify_plant(plant, band, states + extra, target) {
            Ok(p) => fits.push(p),
            Err(_) => break,
        }
    }
    let best = fits.iter().map(|p| p.fit).fold(f64::INFINITY, f64::min);
    let chosen = fits
        .iter()
        .position(|p| p.fit <= FIT_FACTOR * best)
        .unwrap_or(0);
    Ok(fits.swap_remove(chosen))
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
    /// band (up to halfway between the last target resonance and the next, or the last line),
    /// `2 n` states for its `n` resonances, and on the whole plant FRF by fit
    /// ([`whole_band_plant`]), in the domain `plant_target`; the generator (continuous: only its modes matter) with `2 n` states for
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
        let target_band = Band::new(FMIN_HZ, target_hi)?;
        let mut plants = vec![identify_plant(
            plant,
            target_band,
            2 * n_target,
            plant_target,
        )?];
        let whole = whole_band_plant(
            plant,
            Band::new(FMIN_HZ, plant_hi)?,
            2 * plant_modes_hz.len(),
            plant_target,
        )?;
        if whole.model.nstates() != plants[0].model.nstates() {
            plants.push(whole);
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

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::lti::Domain;
    use faer::Mat;
    use std::f64::consts::PI;

    /// Two light modes (20 Hz, 90 Hz, 1 %) behind a second-order low-pass at 250 Hz (damping
    /// 0.6, the kind of element a signal chain adds): six states, two resonances.
    fn modes_behind_a_filter() -> StateSpace {
        let mut a = Mat::<f64>::zeros(6, 6);
        let mut c = Mat::<f64>::zeros(1, 6);
        for (k, hz) in [20.0, 90.0].into_iter().enumerate() {
            let w = 2.0 * PI * hz;
            a[(2 * k, 2 * k + 1)] = 1.0;
            a[(2 * k + 1, 2 * k)] = -w * w;
            a[(2 * k + 1, 2 * k + 1)] = -0.02 * w;
            a[(2 * k + 1, 4)] = 1.0 + k as f64;
            c[(0, 2 * k + 1)] = 1.0;
        }
        let wf = 2.0 * PI * 250.0;
        a[(4, 5)] = 1.0;
        a[(5, 4)] = -wf * wf;
        a[(5, 5)] = -1.2 * wf;
        let b = Mat::from_fn(6, 1, |i, _| if i == 5 { wf * wf } else { 0.0 });
        StateSpace::new(
            Domain::Continuous,
            a,
            b,
            c,
            Mat::zeros(1, 1),
            vec!["u".into()],
            vec!["y".into()],
        )
        .unwrap()
    }

    /// The picker finds the two resonances (4 states), the fit asks for the filter's two more.
    #[test]
    fn the_whole_band_order_follows_the_fit_not_the_resonance_count() {
        let sys = modes_behind_a_filter();
        let f: Vec<f64> = (2..=1600).map(|k| 0.25 * k as f64).collect();
        let frf = Frf::new(
            f.clone(),
            vec!["y".into()],
            vec!["u".into()],
            sys.freqresp(&f).unwrap(),
            None,
        )
        .unwrap();
        let found = resonances(&frf, Band::ALL);
        assert_eq!(found.len(), 2, "{found:?}");
        let band = Band::new(FMIN_HZ, 400.0).unwrap();
        let target = Target::Continuous { alpha: None };
        let by_count = identify_plant(&frf, band, 4, target).unwrap();
        let chosen = whole_band_plant(&frf, band, 4, target).unwrap();
        assert_eq!(chosen.model.nstates(), 6, "{}", chosen.label);
        assert!(
            chosen.fit < 1e-6 && by_count.fit > 1e-3,
            "{} vs {}",
            chosen.fit,
            by_count.fit
        );
    }
}
