//! The experiment bench, built once from the rig and the design: the rig's truth model at the
//! control rate, the simulator wiring, the unit of the design's commands and the scenario
//! amplitudes, and the controllers that need no tuning (open loop, the MPCs) or a given weight
//! (the LQG). The tuned baselines sit on top of it ([`super::context`]).
//!
//! **Units.** The truth model's patch inputs are amplifier inputs (DAQ volts, the amplifier gain
//! inside); the simulated plant takes the voltage *at the patches* instead (its patch columns of
//! `B` and `D` divided by the gain), so the recorded actuator channels and the manifest's `u_max`
//! are actuator volts with the paper's +-200 V limit. A design may be made on either unit: the
//! rig's identified plant (from `datasets/rig/plant_frf.csv`) has DAQ-volt inputs, the paper's
//! Appendix A plant actuator volts. [`command_scale`] tells them apart by comparing the design
//! plant's gain with the truth's, and every controller's command is multiplied by that scale
//! before the amplifier (a design in DAQ volts must then constrain its input to
//! `limit / gain` = 2 V, checked in [`Bench::new`]).

use super::error::ExperimentError;
use super::scenario::{
    paper_random_welch, Scenario, CHIRP_FRACTION, NOISE_SEED, PULSE_FRACTION, RANDOM_FRACTION,
    SATURATION_OVERLOAD,
};
use crate::rig::config::RigConfig;
use crate::rig::sampled::{sampled_truth, SampledTruth};
use crate::rig::truth::{ModalPerturbation, TruthModel, LDV, SHAKER};
use crate::signals::SampleGrid;
use crate::sim::{ClosedLoop, OpenLoop, Setup};
use avc_control::controller::{Controller, Telemetry};
use avc_control::design::RepetitiveDesign;
use avc_control::lqg::{Lqg, LqgSettings};
use avc_control::measurement::MeasurementCheck;
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions, SaturationHandling};
use avc_ident::lti::StateSpace;
use faer::Mat;

/// The shared set-up of the experiments (see the module documentation).
#[derive(Clone)]
pub struct Bench {
    pub(crate) rig: RigConfig,
    pub(crate) design: RepetitiveDesign,
    /// Truth model ZOH-discretised at the design's period; patch inputs in actuator volts.
    pub(crate) plant: StateSpace,
    pub(crate) setup: Setup,
    pub(crate) command_scale: f64,
    pub(crate) modes_hz: Vec<f64>,
    pub(crate) cancelling_force_n: f64,
    pub(crate) saturation_force_n: f64,
}

/// Headroom of the sensor range over the largest open-loop output of the bench's events.
pub const RANGE_MARGIN: f64 = 1.25;

/// The smallest range of the ladder `base x {1, 2, 5} x 10^k` (k >= 0; a vibrometer decoder's
/// ranges) that is at least `need`.
pub fn decoder_range(base: f64, need: f64) -> f64 {
    if !(need.is_finite() && base > 0.0 && base.is_finite()) {
        return if need <= base { base } else { f64::INFINITY };
    }
    let mut decade = base;
    loop {
        for step in [1.0, 2.0, 5.0] {
            if decade * step >= need {
                return decade * step;
            }
        }
        decade *= 10.0;
    }
}

/// Lines of the log grid on which [`command_scale`] compares gains.
const SCALE_LINES: usize = 40;

/// Actuator volts per unit of the design's command: 1 when the design plant's actuator gains
/// (to the measured output) are those of the truth in actuator volts, the amplifier gain when
/// they are the truth's in DAQ volts. Decided on the median of `log10(|G_design| / |G_truth|)`
/// over 40 log-spaced lines from 5 Hz to 250 Hz and every actuator; it must lie within one
/// decade of one of the two, or the design does not belong to this rig.
pub fn command_scale(
    design: &RepetitiveDesign,
    truth: &StateSpace,
    amplifier_gain: f64,
) -> Result<f64, ExperimentError> {
    let sys = &design.plant.sys;
    let freqs: Vec<f64> = (0..SCALE_LINES)
        .map(|k| 5.0 * 50f64.powf(k as f64 / (SCALE_LINES - 1) as f64))
        .collect();
    let gd = sys.freqresp(&freqs)?;
    let gt = truth.freqresp(&freqs)?;
    let yd = output_index(sys, LDV)?;
    let yt = output_index(truth, LDV)?;
    let mut logs = Vec::new();
    for (j, name) in sys.inputs().iter().enumerate() {
        let jt = truth
            .inputs()
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ExperimentError::UnknownChannel {
                what: "design actuator",
                name: name.clone(),
            })?;
        for (hd, ht) in gd.iter().zip(&gt) {
            let r = hd[(yd, j)].norm() / ht[(yt, jt)].norm();
            if r.is_finite() && r > 0.0 {
                logs.push(r.log10());
            }
        }
    }
    logs.sort_by(f64::total_cmp);
    let median = logs.get(logs.len() / 2).copied().unwrap_or(f64::NAN);
    if median.abs() < 1.0 {
        Ok(amplifier_gain)
    } else if (median + amplifier_gain.log10()).abs() < 1.0 {
        Ok(1.0)
    } else {
        Err(ExperimentError::Units {
            ratio: 10f64.powf(median),
            gain: amplifier_gain,
        })
    }
}

fn output_index(sys: &StateSpace, name: &str) -> Result<usize, ExperimentError> {
    sys.outputs()
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| ExperimentError::UnknownChannel {
            what: "output",
            name: name.into(),
        })
}

/// The shaker force (N) at which cancelling it at the LDV takes the whole limit at `f_hz`:
/// `u_max sum_i |G_yu_i| / |G_yd|` (module documentation of [`super::scenario`]); the smallest
/// over `freqs_hz`.
pub fn cancelling_force(
    plant: &StateSpace,
    actuators: &[String],
    u_max: f64,
    freqs_hz: &[f64],
) -> Result<f64, ExperimentError> {
    let y = output_index(plant, LDV)?;
    let col = |name: &str| {
        plant
            .inputs()
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ExperimentError::UnknownChannel {
                what: "input",
                name: name.into(),
            })
    };
    let d = col(SHAKER)?;
    let act = actuators
        .iter()
        .map(|a| col(a))
        .collect::<Result<Vec<_>, _>>()?;
    let g = plant.freqresp(freqs_hz)?;
    Ok(g.iter()
        .map(|h| u_max * act.iter().map(|&j| h[(y, j)].norm()).sum::<f64>() / h[(y, d)].norm())
        .fold(f64::INFINITY, f64::min))
}

/// A controller whose commands are multiplied by a fixed scale (design units -> actuator volts).
pub(crate) struct Scaled {
    pub(crate) inner: Box<dyn Controller>,
    pub(crate) scale: f64,
}

impl Controller for Scaled {
    fn noutputs(&self) -> usize {
        self.inner.noutputs()
    }
    fn ninputs(&self) -> usize {
        self.inner.ninputs()
    }
    fn ts(&self) -> f64 {
        self.inner.ts()
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        self.inner.step(y, u);
        for v in u.iter_mut() {
            *v *= self.scale;
        }
    }
    fn telemetry(&self) -> Telemetry {
        self.inner.telemetry()
    }
}

impl Bench {
    /// Build the bench: truth model of `rig` at the design's period (ZOH), the simulator
    /// wiring (the design's actuators and outputs, the shaker as disturbance, the rig's LDV and
    /// actuator noise with seed [`NOISE_SEED`], the output delay rounded to whole samples, the
    /// input and computation delays as whole samples plus a fraction in the delayed ZOH of the
    /// actuator inputs, the LDV's range, the amplifier slew rate, the
    /// amplifier limit), the command scale and the amplitudes.
    pub fn new(rig: &RigConfig, design: &RepetitiveDesign) -> Result<Self, ExperimentError> {
        let truth = TruthModel::new(rig)?;
        let ts = design.config.ts;
        let gain = rig.amplifier.gain;
        let u_max = rig.amplifier.limit_v;
        let command_scale = command_scale(design, &truth.sys, gain)?;
        for (i, &limit) in design.constraints.umax.iter().enumerate() {
            if design.constraints.horizon > 0 && limit * command_scale > u_max * (1.0 + 1e-9) {
                return Err(ExperimentError::ConstraintAboveLimit {
                    actuator: design.plant.sys.inputs()[i].clone(),
                    design_v: limit * command_scale,
                    limit_v: u_max,
                });
            }
        }
        let SampledTruth {
            plant,
            input_delay,
            output_delay,
        } = simulated_plant(rig, design, &truth)?;
        let noise = &rig.noise;
        let on = if noise.enabled { 1.0 } else { 0.0 };
        let setup = Setup {
            actuators: design.plant.sys.inputs().to_vec(),
            disturbances: vec![SHAKER.to_string()],
            measured: design.plant.sys.outputs().to_vec(),
            u_max,
            sensor_noise_rms: on * noise.ldv_m_s,
            input_noise_rms: on * noise.piezo_v * gain,
            seed: NOISE_SEED,
            output_delay,
            input_delay,
            output_range: rig
                .sensors
                .ldv_range_m_s
                .min(rig.daq.range_v / rig.sensors.ldv_v_per_m_s),
            slew_per_step: rig.amplifier.slew_v_per_us * 1e6 * ts,
        };
        // validate the wiring once
        ClosedLoop::new(&plant, setup.clone())?;
        let modes_hz: Vec<f64> = truth
            .natural_frequencies_hz()
            .into_iter()
            .filter(|f| *f < 800.0)
            .collect();
        let first = modes_hz.first().copied().unwrap_or(16.0);
        let cancelling_force_n = cancelling_force(&plant, &setup.actuators, u_max, &[first])?;
        let sweep = Scenario::Saturation.band_hz(1.0 / ts);
        let band: Vec<f64> = (0..=190)
            .map(|k| sweep.lo_hz() + sweep.width() * k as f64 / 190.0)
            .collect();
        let saturation_force_n =
            SATURATION_OVERLOAD * cancelling_force(&plant, &setup.actuators, u_max, &band)?;
        let mut bench = Bench {
            rig: rig.clone(),
            design: design.clone(),
            plant,
            setup,
            command_scale,
            modes_hz,
            cancelling_force_n,
            saturation_force_n,
        };
        bench.setup.output_range = bench.event_range()?;
        Ok(bench)
    }

    /// The measuring range of the sensors on this bench, m/s: the rig's, or, when the largest
    /// event the bench runs — the saturation scenario's open loop, twice the force the actuators
    /// can cancel — drives the output past it, the smallest range of the decoder's 1-2-5 ladder
    /// above the rig's ([`decoder_range`]) that holds [`RANGE_MARGIN`] times that peak. A lab
    /// switches the vibrometer's range for such a test; a sensor that clips through the event
    /// blinds every controller (the measurement check rejects samples at the range), and the
    /// open loop's clipped output would make every RMS ratio a ratio of clipped signals. The
    /// loop simulation has no converter quantisation and the sensor noise is in m/s, so only the
    /// clip moves; the other scenarios stay far inside either range.
    fn event_range(&self) -> Result<f64, ExperimentError> {
        let range = self.setup.output_range;
        if !range.is_finite() {
            return Ok(range);
        }
        let mut unclipped = self.clone();
        unclipped.setup.output_range = f64::INFINITY;
        let w = self.disturbance(Scenario::Saturation, None)?;
        let run = unclipped
            .closed_loop()?
            .run(self.open_loop().as_mut(), &[&w])?;
        let peak = self
            .setup
            .measured
            .iter()
            .filter_map(|name| run.channel(name))
            .flat_map(|c| c.iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        Ok(decoder_range(range, RANGE_MARGIN * peak))
    }

    /// The simulated plant of the rig with its modes perturbed ([`ModalPerturbation`]): the
    /// same states, channels, units and delays as [`Bench::plant`].
    pub fn perturbed_plant(
        &self,
        perturbation: ModalPerturbation,
    ) -> Result<StateSpace, ExperimentError> {
        let truth = TruthModel::perturbed(&self.rig, perturbation)?;
        Ok(simulated_plant(&self.rig, &self.design, &truth)?.plant)
    }

    /// This bench with the truth's modes perturbed ([`ModalPerturbation`]): the plant replaced,
    /// everything else (wiring, units, amplitudes of the nominal rig) kept.
    pub fn perturbed(&self, perturbation: ModalPerturbation) -> Result<Bench, ExperimentError> {
        Ok(Bench {
            plant: self.perturbed_plant(perturbation)?,
            ..self.clone()
        })
    }

    /// The design the MPC runs.
    pub fn design(&self) -> &RepetitiveDesign {
        &self.design
    }
    /// The simulated plant: the truth model at the control rate, actuator volts at the patches.
    pub fn plant(&self) -> &StateSpace {
        &self.plant
    }
    /// The simulator wiring (noise, delays, limit in actuator volts).
    pub fn setup(&self) -> &Setup {
        &self.setup
    }
    /// Actuator volts per unit of the design's command (1 or the amplifier gain).
    pub fn command_scale(&self) -> f64 {
        self.command_scale
    }
    /// The truth model's natural frequencies below 800 Hz (the manifest's `modes_hz`).
    pub fn modes_hz(&self) -> &[f64] {
        &self.modes_hz
    }
    /// Sample rate of the experiments, Hz.
    pub fn fs_hz(&self) -> f64 {
        1.0 / self.design.config.ts
    }

    /// The shaker amplitude of a scenario, N (peak; RMS for `random`): a fraction of the
    /// cancelling force at the first mode, or the overloaded saturation amplitude.
    pub fn amplitude(&self, scenario: Scenario) -> f64 {
        match scenario {
            Scenario::Pulse => PULSE_FRACTION * self.cancelling_force_n,
            Scenario::Chirp => CHIRP_FRACTION * self.cancelling_force_n,
            Scenario::Random => RANDOM_FRACTION * self.cancelling_force_n,
            Scenario::Saturation => self.saturation_force_n,
        }
    }

    /// The scenario's shaker force over `duration_s` seconds (its paper length when `None`).
    pub fn disturbance(
        &self,
        scenario: Scenario,
        duration_s: Option<f64>,
    ) -> Result<Vec<f64>, ExperimentError> {
        let fs = self.fs_hz();
        let grid = SampleGrid::new(fs, duration_s.unwrap_or(scenario.duration_s(fs)))?;
        Ok(scenario.disturbance(&grid, self.amplitude(scenario))?)
    }

    /// `inner`, its commands multiplied by the command scale (design units -> actuator volts).
    pub fn scaled(&self, inner: Box<dyn Controller>) -> Box<dyn Controller> {
        Box::new(Scaled {
            inner,
            scale: self.command_scale,
        })
    }

    /// The open loop (no control), commanding actuator volts.
    pub fn open_loop(&self) -> Box<dyn Controller> {
        let d = &self.design;
        self.scaled(Box::new(OpenLoop::new(
            d.plant.sys.ninputs(),
            d.plant.sys.noutputs(),
            d.config.ts,
        )))
    }

    /// The repetitive MPC of the design, with or without DRC, with the design's saturation
    /// handling or `saturation`, commanding actuator volts.
    pub fn mpc(
        &self,
        drc: bool,
        saturation: Option<SaturationHandling>,
    ) -> Result<Box<dyn Controller>, ExperimentError> {
        let d = &self.design;
        let defaults = RuntimeOptions::from_design(d);
        let opts = RuntimeOptions {
            drc,
            saturation: saturation.unwrap_or(defaults.saturation),
            measurement: self.measurement_check(),
            ..defaults
        };
        Ok(self.scaled(Box::new(RepetitiveMpc::new(d, opts)?)))
    }

    /// The LQG on the design model with output weight `q` (`Qy = q I`, `R = I`): process noise
    /// through the disturbance input `G = H` with the saturation force's variance, measurement
    /// noise the design observer's `Rf` (so that the estimator is no faster than the MPC's:
    /// the LDV's own noise would give an estimator that destabilises the unmodelled modes),
    /// clipped at the limit in design units.
    pub(crate) fn lqg_controller(&self, q: f64) -> Result<Lqg, ExperimentError> {
        let d = &self.design;
        let sys = &d.plant.sys;
        let (m, p, r) = (sys.ninputs(), sys.noutputs(), d.plant.h.ncols());
        let settings = LqgSettings {
            output_weight: Mat::<f64>::identity(p, p) * faer::Scale(q),
            input_weight: Mat::<f64>::identity(m, m),
            process_noise: Mat::<f64>::identity(r, r)
                * faer::Scale(self.saturation_force_n.powi(2)),
            measurement_noise: Mat::<f64>::identity(p, p) * faer::Scale(d.config.observer.rf),
            u_max: vec![self.setup.u_max / self.command_scale; m],
            form: Default::default(),
            measurement: self.measurement_check(),
        };
        Ok(Lqg::new(sys, &d.plant.h, &settings)?)
    }

    /// The measurement check of every controller on this bench: the design's `[measurement]`
    /// settings, the range the smaller of theirs and the rig's sensor range (the simulator
    /// clips the measured output there).
    pub fn measurement_check(&self) -> MeasurementCheck {
        let mut check = self.design.config.measurement.clone();
        let rig = Some(self.setup.output_range).filter(|r| r.is_finite());
        check.range = match (check.range, rig) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        check
    }

    /// The closed loop on the truth model.
    pub fn closed_loop(&self) -> Result<ClosedLoop, ExperimentError> {
        Ok(ClosedLoop::new(&self.plant, self.setup.clone())?)
    }

    /// The Welch plan of the closed-loop FRF measurement (the paper's, at this rate).
    pub fn welch(&self) -> avc_ident::spectral::WelchConfig {
        paper_random_welch(self.fs_hz())
    }
}

/// The truth model `truth` of `rig` as the simulator runs it: patch inputs in actuator volts,
/// sampled at the design's period with the rig's delays on the actuator inputs
/// ([`sampled_truth`]).
fn simulated_plant(
    rig: &RigConfig,
    design: &RepetitiveDesign,
    truth: &TruthModel,
) -> Result<SampledTruth, ExperimentError> {
    let patch_volts = actuator_volts(&truth.sys, rig.amplifier.gain)?;
    let delayed: Vec<usize> = design
        .plant
        .sys
        .inputs()
        .iter()
        .filter_map(|a| patch_volts.inputs().iter().position(|n| n == a))
        .collect();
    Ok(sampled_truth(
        rig,
        &patch_volts,
        design.config.ts,
        &delayed,
    )?)
}

/// `sys` with every input except the shaker rescaled from amplifier input to actuator volts
/// (columns of `B` and `D` divided by the amplifier gain).
fn actuator_volts(sys: &StateSpace, gain: f64) -> Result<StateSpace, ExperimentError> {
    let scale = |m: &Mat<f64>| {
        Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
            if sys.inputs()[j] == SHAKER {
                m[(i, j)]
            } else {
                m[(i, j)] / gain
            }
        })
    };
    Ok(StateSpace::new(
        sys.domain(),
        sys.a().clone(),
        scale(sys.b()),
        sys.c().clone(),
        scale(sys.d()),
        sys.inputs().to_vec(),
        sys.outputs().to_vec(),
    )?)
}
