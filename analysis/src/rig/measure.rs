//! Measurement experiments on the rig: band-limited random or multisine excitation, a record of
//! the excitation and the sensors, and the FRF estimated from it like the paper's (section 3), or
//! leakage-free from whole periods.
//!
//! **Excitation and response.** [`Signal::Random`]: each driven input gets an independent
//! band-limited Gaussian signal ([`band_limited_noise`], rms from `[excitation]`) whose period is
//! the whole record, and the FRF is Welch H1 like the paper's. [`Signal::Multisine`]: the `m`
//! driven inputs get random-phase multisines of [`MULTISINE_PERIOD`] samples (the Welch plan's
//! 0.125 Hz lines) in `m` blocks with orthogonal phase turns ([`Multisine`]), each block
//! [`TRANSIENT_PERIODS`] + `periods` periods, and the FRF comes from the period averages
//! (`ident::periodic`: no window, no leakage, the standard deviation of every line). The record
//! is periodic as a whole, so the switch from the last block to the first is a transient like the
//! others. The truth model's response is synthesised as the exact continuous steady state
//! ([`periodic_response`]), not by time stepping: the DAQ's output samples are taken as the samples
//! of a band-limited continuous drive, so the measured FRF estimates the continuous `G(j w)` itself
//! (a zero-order-held drive would measure the ZOH-discretised model instead, 2.4 dB and 70 degrees
//! off at 800 Hz; the closed-loop simulation is where the hold belongs).
//!
//! **Hardware, in signal order** (each switchable in [`RigConfig`]):
//! 1. the piezo commands (DAQ volts) through the DAC (16 bits over +-10 V); the shaker force has its
//!    own generator and is taken as commanded;
//! 2. the amplifier limit (+-200 V at gain 100, i.e. +-2 V of command) clips the applied voltage;
//! 3. actuator input noise is added to every applied input (driven or not);
//! 4. the response to the applied inputs is delayed by the input, output and computation delays
//!    (the real-time processor generates the excitation, so its turnaround is in the FRF);
//! 5. sensor noise is added to `ldv`, `force`, `acc`, which are turned into volts by their
//!    sensitivities, digitised by the ADC and scaled back to m/s, N and m/s^2.
//!
//! The record holds the commands as the DAQ wrote them (the references of the FRF) and the measured
//! outputs. **Estimation** uses `ident::spectral` with the paper's plan ([`paper_welch`]): fs =
//! 2048 Hz, Hann, nperseg 16384 (6400 lines of 0.125 Hz), 66.67 % overlap = 10923 samples, N
//! averages need `16384 + (N - 1) 5461` samples (REFERENCE §4), multi-reference H1 when several
//! inputs are driven together.
//!
//! **Randomness.** One ChaCha8 generator per experiment seed: stream 0 draws the excitation, stream
//! 1 the noise, so the same seed always gives the same bytes.

use super::config::{RigConfig, Structure};
use super::excitation::{
    band_limited_noise, check_band, Band, ExcitationBandError, Grid, Multisine,
};
use super::hardware::{add_noise, Converter, Sensor};
use super::response::periodic_response;
use super::sampled::sampled_truth;
use super::truth::{TruthError, TruthModel, LDV, SHAKER};
use avc_ident::frf::Frf;
use avc_ident::lti::LtiError;
use avc_ident::periodic::{estimate_frf_periodic, PeriodicConfig, PeriodicError, PeriodicEstimate};
use avc_ident::record::{RecordError, TimeRecord};
use avc_ident::spectral::{
    estimate_frf, Detrend, Estimator, FrfEstimate, Overlap, SpectralError, WelchConfig,
};
use avc_ident::window::Window;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The paper's analyser rate: 2.56 x 800 Hz (B&K LAN-XI), Ts = 488.28125 us.
pub const FS_HZ: f64 = 2048.0;

/// The line spacing of every rig measurement, Hz (the paper's 6400 lines over 800 Hz).
pub const LINE_SPACING_HZ: f64 = 0.125;

/// Samples of one Welch segment or multisine period at `fs_hz`: `round(fs / 0.125 Hz)` (16384 at
/// the analyser's 2048 Hz, 16000 at a 2 kHz control rate).
pub fn line_period(fs_hz: f64) -> usize {
    (fs_hz / LINE_SPACING_HZ).round() as usize
}

/// The paper's Welch settings at `fs_hz`: Hann (periodic), [`line_period`] samples per segment
/// (df = 0.125 Hz), 66.67 % overlap (10923 samples at 2048 Hz), segment mean removed.
pub fn paper_welch(fs_hz: f64) -> WelchConfig {
    let nperseg = line_period(fs_hz);
    WelchConfig {
        nperseg,
        overlap: Overlap::Samples((2.0 * nperseg as f64 / 3.0).round() as usize),
        window: Window::Hann,
        detrend: Detrend::Constant,
    }
}

/// Which inputs an experiment drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExcitationPath {
    /// Every patch and the shaker together, with uncorrelated signals (multi-reference).
    Plant,
    /// The shaker alone (the patches inactive).
    Disturbance,
}

impl std::str::FromStr for ExcitationPath {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "plant" => Ok(Self::Plant),
            "disturbance" => Ok(Self::Disturbance),
            _ => Err(format!(
                "unknown path `{s}` (expected plant or disturbance)"
            )),
        }
    }
}

/// Multisine periods dropped at the start of every block: 8 s, over 5.9 time constants of the
/// first mode (16 Hz, zeta 0.73 %: 1.36 s), so the transient left is below -50 dB.
pub const TRANSIENT_PERIODS: usize = 1;

/// The excitation signal of an experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Signal {
    /// Band-limited Gaussian noise, Welch H1 with this many averages (sets the record length:
    /// `16384 + (N - 1) 5461` samples).
    Random { averages: usize },
    /// Random-phase multisines on a grid, this many periods used per block.
    Multisine { grid: Grid, periods: usize },
}

/// Who drives and samples an experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rate {
    /// The analyser at [`FS_HZ`] with its own generator: the continuous FRF `G(j w)` (a loop
    /// built on it must add the DAC's hold; what lies above 1024 Hz is not seen).
    Analyser,
    /// The controller's own DAQ at period `ts`: the commands held (ZOH) and delayed like the
    /// controller's ([`super::sampled`]), the record at `1 / ts`: the FRF of the sampled plant,
    /// hold, delays and aliasing included, up to the Nyquist frequency `1 / (2 ts)`.
    Control { ts: f64 },
}

impl Rate {
    /// The sample rate of the record, Hz.
    pub fn fs_hz(self) -> f64 {
        match self {
            Rate::Analyser => FS_HZ,
            Rate::Control { ts } => 1.0 / ts,
        }
    }
}

/// One measurement: what to drive, in which band, with which signal, sampled by whom, which
/// seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub path: ExcitationPath,
    pub band: Band,
    pub signal: Signal,
    pub rate: Rate,
    pub seed: u64,
}

/// Why an experiment cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    #[error(transparent)]
    Band(#[from] ExcitationBandError),
    #[error("averages must be at least 1")]
    ZeroAverages,
    #[error("a multisine needs at least 2 periods per block (for the noise estimate), found {0}")]
    TooFewPeriods(usize),
    #[error("control period must be finite and > 0 s, found {0}")]
    BadPeriod(f64),
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    #[error(transparent)]
    Truth(#[from] TruthError),
    #[error(transparent)]
    Lti(#[from] LtiError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Spectral(#[from] SpectralError),
}

/// The FRF estimate of a measurement, by signal.
#[derive(Debug, Clone)]
pub enum Estimate {
    Welch(FrfEstimate),
    Periodic(PeriodicEstimate),
}

impl Estimate {
    /// The measured FRF.
    pub fn frf(&self) -> &Frf {
        match self {
            Self::Welch(e) => &e.frf,
            Self::Periodic(e) => &e.frf,
        }
    }
}

/// A record and the FRF measured from it.
#[derive(Debug, Clone)]
pub struct Measurement {
    pub record: TimeRecord,
    pub estimate: Estimate,
}

impl Experiment {
    /// Samples of the record: `averages` segments of the paper's plan, or the multisine blocks
    /// (one per driven input) of `TRANSIENT_PERIODS + periods` periods.
    pub fn record_len(&self, driven: usize) -> usize {
        let fs = self.rate.fs_hz();
        match self.signal {
            Signal::Random { averages } => {
                let w = paper_welch(fs);
                let step = w.nperseg - w.noverlap().expect("the paper's plan is valid");
                w.nperseg + (averages.max(1) - 1) * step
            }
            Signal::Multisine { periods, .. } => {
                driven * (TRANSIENT_PERIODS + periods) * line_period(fs)
            }
        }
    }

    /// Names of the driven inputs of the truth model.
    pub fn driven<'a>(&self, truth: &'a TruthModel) -> Vec<&'a str> {
        let inputs = truth.sys.inputs().iter().map(String::as_str);
        match self.path {
            ExcitationPath::Plant => inputs.collect(),
            ExcitationPath::Disturbance => inputs.filter(|n| *n == SHAKER).collect(),
        }
    }

    /// Synthesise the record: channels = the truth model's inputs (commands as recorded), then
    /// its outputs (as measured).
    pub fn record(
        &self,
        truth: &TruthModel,
        config: &RigConfig,
    ) -> Result<TimeRecord, MeasureError> {
        if let Rate::Control { ts } = self.rate {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(MeasureError::BadPeriod(ts));
            }
        }
        let fs = self.rate.fs_hz();
        check_band(self.band, fs)?;
        match self.signal {
            Signal::Random { averages: 0 } => return Err(MeasureError::ZeroAverages),
            Signal::Multisine { periods, .. } if periods < 2 => {
                return Err(MeasureError::TooFewPeriods(periods))
            }
            _ => {}
        }
        let driven = self.driven(truth);
        let n = self.record_len(driven.len());
        let mut excitation_rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut noise_rng = ChaCha8Rng::seed_from_u64(self.seed);
        noise_rng.set_stream(1);
        let multisine = match self.signal {
            Signal::Multisine { grid, .. } => Some(Multisine::new(
                line_period(fs),
                fs,
                self.band,
                grid,
                driven.len(),
                &mut excitation_rng,
            )),
            Signal::Random { .. } => None,
        };
        let converter = Converter::new(&config.daq);
        let limit = config.piezo_input_limit_v();
        let noise = &config.noise;
        let mut commands = Vec::new();
        let mut applied = Vec::new();
        for name in truth.sys.inputs() {
            let shaker = name == SHAKER;
            let (rms, input_noise) = if shaker {
                (config.excitation.shaker_rms_n, noise.shaker_n)
            } else {
                (config.excitation.piezo_rms_v, noise.piezo_v)
            };
            let mut u = match (driven.iter().position(|d| d == name), &multisine) {
                (None, _) => vec![0.0; n],
                (Some(_), None) => band_limited_noise(n, fs, self.band, rms, &mut excitation_rng),
                (Some(i), Some(ms)) => {
                    let blocks = driven.len();
                    let per_block = n / blocks / line_period(fs);
                    (0..blocks)
                        .flat_map(|b| ms.period(i, b, blocks, rms).repeat(per_block))
                        .collect()
                }
            };
            if !shaker {
                u.iter_mut().for_each(|v| *v = converter.convert(*v));
            }
            let mut a: Vec<f64> = if shaker {
                u.clone()
            } else {
                u.iter().map(|v| v.clamp(-limit, limit)).collect()
            };
            if noise.enabled {
                add_noise(&mut a, input_noise, &mut noise_rng);
            }
            commands.push(u);
            applied.push(a);
        }
        let mut outputs = match self.rate {
            Rate::Analyser => {
                let delay =
                    config.delay.input_s + config.delay.output_s + config.delay.computation_s;
                periodic_response(&truth.sys, &applied, fs, delay)?
            }
            Rate::Control { ts } => {
                let actuators: Vec<usize> = (0..truth.sys.ninputs())
                    .filter(|&j| truth.sys.inputs()[j] != SHAKER)
                    .collect();
                let sampled = sampled_truth(config, &truth.sys, ts, &actuators)?;
                // A periodic record: the whole-sample input delay is a rotation.
                for &j in &actuators {
                    applied[j].rotate_right(sampled.input_delay % n.max(1));
                }
                let delay = sampled.output_delay as f64 * ts;
                periodic_response(&sampled.plant, &applied, fs, delay)?
            }
        };
        let s = &config.sensors;
        let sensor = |noise_rms: f64, volts_per_unit: f64| Sensor {
            noise_rms: if noise.enabled { noise_rms } else { 0.0 },
            volts_per_unit,
            converter,
        };
        let sensors = [
            sensor(noise.ldv_m_s, s.ldv_v_per_m_s),
            sensor(noise.force_n, s.force_v_per_n),
            sensor(noise.acc_m_s2, s.acc_v_per_m_s2),
        ];
        for (y, sensor) in outputs.iter_mut().zip(&sensors) {
            sensor.measure(y, &mut noise_rng);
        }
        let names = truth
            .sys
            .inputs()
            .iter()
            .chain(truth.sys.outputs())
            .cloned()
            .collect();
        commands.extend(outputs);
        Ok(TimeRecord::new(fs, 0.0, names, commands)?)
    }

    /// Run the experiment: the record, and the FRF from the driven inputs to the LDV on the
    /// lines of the band (the DC line, never excited, left out): Welch H1, or the periodic
    /// estimate of the multisine blocks.
    pub fn run(&self, config: &RigConfig) -> Result<Measurement, MeasureError> {
        let truth = TruthModel::new(config)?;
        let record = self.record(&truth, config)?;
        let driven = self.driven(&truth);
        let fs = self.rate.fs_hz();
        let df = fs / line_period(fs) as f64;
        // The Nyquist line is never excited.
        let no_lines = ExcitationBandError::NoLines {
            band: self.band,
            df_hz: df,
        };
        let lines = Band::new(df, 0.5 * fs - 0.5 * df)
            .ok()
            .and_then(|measurable| self.band.intersection(measurable))
            .ok_or(no_lines)?;
        let estimate = match self.signal {
            Signal::Random { .. } => Estimate::Welch(estimate_frf(
                &record,
                &driven,
                &[LDV],
                &paper_welch(fs),
                Estimator::H1,
                lines,
            )?),
            Signal::Multisine { .. } => {
                let layout = PeriodicConfig {
                    period: line_period(fs),
                    blocks: driven.len(),
                    transient_periods: TRANSIENT_PERIODS,
                };
                Estimate::Periodic(estimate_frf_periodic(
                    &record,
                    &driven,
                    &[LDV],
                    &layout,
                    lines,
                )?)
            }
        };
        Ok(Measurement { record, estimate })
    }
}

/// One line describing the rig and the experiment, for file comments.
pub fn describe(config: &RigConfig, e: &Experiment) -> String {
    let structure = match config.structure {
        Structure::Calibrated => "calibrated",
        Structure::Ideal => "ideal",
    };
    let path = match e.path {
        ExcitationPath::Plant => "plant",
        ExcitationPath::Disturbance => "disturbance",
    };
    let fs = e.rate.fs_hz();
    let n = line_period(fs);
    let signal = match e.signal {
        Signal::Random { averages } => {
            let noverlap = paper_welch(fs).noverlap().unwrap_or(0);
            format!(
                "{averages} averages, seed {}, fs {fs} Hz, Hann, nperseg {n}, noverlap {noverlap}, H1",
                e.seed
            )
        }
        Signal::Multisine { grid, periods } => format!(
            "multisine ({} grid), seed {}, fs {fs} Hz, period {n} samples, one block per driven \
             input of {TRANSIENT_PERIODS} + {periods} periods, periodic estimate",
            match grid {
                Grid::Full => "full",
                Grid::Odd => "odd",
            },
            e.seed
        ),
    };
    let rate = match e.rate {
        Rate::Analyser => String::new(),
        Rate::Control { ts } => format!(
            ", sampled by the controller's DAQ at ts {ts} s (ZOH drive, delays and aliasing in the FRF)"
        ),
    };
    format!(
        "avc rig measure: {structure} rig, path {path}, band {}:{} Hz, {signal}{rate}",
        e.band.lo_hz(),
        e.band.hi_hz()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::dataset::{DISTURBANCE, PLANT};

    /// `20 log10 |H / G|` of every line and pair, `[pair][line]` with pairs in input order.
    fn error_db(m: &Measurement, truth: &TruthModel) -> Vec<Vec<f64>> {
        let frf = m.estimate.frf();
        let inputs: Vec<&str> = frf.inputs().iter().map(String::as_str).collect();
        let g = truth
            .sys
            .select(&inputs, &[LDV])
            .unwrap()
            .freqresp(frf.freqs_hz())
            .unwrap();
        (0..inputs.len())
            .map(|j| {
                frf.h()
                    .iter()
                    .zip(&g)
                    .map(|(h, g)| 20.0 * (h[(0, j)] / g[(0, j)]).norm().log10())
                    .collect()
            })
            .collect()
    }

    fn line(frf: &avc_ident::frf::Frf, f: f64) -> usize {
        let df = frf.freqs_hz()[1] - frf.freqs_hz()[0];
        frf.freqs_hz()
            .iter()
            .position(|&x| (x - f).abs() <= 0.5 * df)
            .unwrap()
    }

    /// Shaker -> LDV, 0–800 Hz, 60 averages (the dataset's experiment): within 1 dB of the exact
    /// FRF wherever the coherence exceeds 0.99. At the first resonance (16.07 Hz, zeta = 0.73 %,
    /// half-power bandwidth 0.23 Hz, under two lines) the Hann window's leakage is real: H1 is
    /// about 20 % (1.8 dB) low there and the coherence drops to about 0.78, as in the reference
    /// (H1/G = 0.81, gamma^2 = 0.82 for the bare beam).
    #[test]
    fn disturbance_frf_matches_the_truth_where_coherent() {
        let config = RigConfig::default();
        let truth = TruthModel::new(&config).unwrap();
        let m = DISTURBANCE.run(&config).unwrap();
        let frf = m.estimate.frf();
        assert_eq!(frf.nfreqs(), 6400);
        let Estimate::Welch(welch) = &m.estimate else {
            panic!("random excitation gives a Welch estimate")
        };
        assert_eq!(welch.averages, 60);
        let err = &error_db(&m, &truth)[0];
        let coh = &welch.multiple_coherence[0];
        let coherent: Vec<usize> = (0..coh.len()).filter(|&k| coh[k] > 0.99).collect();
        assert!(
            coherent.len() > frf.nfreqs() / 2,
            "{} coherent lines",
            coherent.len()
        );
        let worst = coherent.iter().map(|&k| err[k].abs()).fold(0.0, f64::max);
        assert!(worst < 1.0, "worst error {worst} dB where coherent");
        let k1 = line(frf, truth.natural_frequencies_hz()[0]);
        assert!(
            coh[k1] < 0.9 && err[k1] < -1.0,
            "leakage at mode 1: {} dB, coherence {}",
            err[k1],
            coh[k1]
        );
    }

    /// Multi-reference H1, piezo1 + piezo2 + shaker -> LDV, 0–250 Hz: within 1 dB of the exact
    /// FRF on the lines where the multiple coherence exceeds 0.99 and the pair carries at least
    /// 20 % of the LDV's power (ordinary coherence > 0.2; a path that hardly reaches the output
    /// is measured through the other inputs' leakage and noise).
    #[test]
    fn plant_frf_matches_the_truth_where_coherent() {
        let config = RigConfig::default();
        let truth = TruthModel::new(&config).unwrap();
        let m = PLANT.run(&config).unwrap();
        let frf = m.estimate.frf();
        assert_eq!(frf.inputs(), ["piezo1", "piezo2", "shaker"]);
        assert_eq!(frf.nfreqs(), 2000);
        let err = error_db(&m, &truth);
        let Estimate::Welch(welch) = &m.estimate else {
            panic!("random excitation gives a Welch estimate")
        };
        let mult = &welch.multiple_coherence[0];
        let ordinary = frf.coherence().unwrap();
        for (j, e) in err.iter().enumerate() {
            let lines: Vec<usize> = (0..frf.nfreqs())
                .filter(|&k| mult[k] > 0.99 && ordinary[k][(0, j)] > 0.2)
                .collect();
            assert!(lines.len() > 150, "input {j}: {} lines", lines.len());
            let worst = lines.iter().map(|&k| e[k].abs()).fold(0.0, f64::max);
            assert!(worst < 1.0, "input {j}: worst {worst} dB");
        }
    }

    /// Multisines through the whole chain, piezo1 + piezo2 + shaker -> LDV over 0-800 Hz (three
    /// blocks of 1 + 4 periods): no leakage, so at the first three resonances every pair is within
    /// 0.1 dB of the exact FRF (0.03 dB seen; H1's 1.8 dB at mode 1 above), and the standard
    /// deviation is honest: the mean of `|H - G|^2 / std^2` over the lines follows F(2, 18) with
    /// mean 1.125 when the std is right (0.86-1.24 seen per pair).
    #[test]
    fn multisine_frf_is_leakage_free_and_its_std_honest() {
        let config = RigConfig::default();
        let truth = TruthModel::new(&config).unwrap();
        let e = Experiment {
            path: ExcitationPath::Plant,
            band: Band::new(0.0, 800.0).unwrap(),
            signal: Signal::Multisine {
                grid: Grid::Full,
                periods: 4,
            },
            rate: Rate::Analyser,
            seed: 1,
        };
        let m = e.run(&config).unwrap();
        assert_eq!(m.record.len(), 3 * 5 * 16384);
        let frf = m.estimate.frf();
        assert_eq!(frf.nfreqs(), 6400);
        let err = error_db(&m, &truth);
        let g = truth
            .sys
            .select(&["piezo1", "piezo2", "shaker"], &[LDV])
            .unwrap()
            .freqresp(frf.freqs_hz())
            .unwrap();
        let std = frf.std().unwrap();
        let tau = config.delay.input_s + config.delay.output_s + config.delay.computation_s;
        let delayed = |k: usize, j: usize| {
            g[k][(0, j)]
                * num_complex::Complex64::from_polar(
                    1.0,
                    -std::f64::consts::TAU * frf.freqs_hz()[k] * tau,
                )
        };
        for (j, e) in err.iter().enumerate() {
            for f in &truth.natural_frequencies_hz()[..3] {
                let k = line(frf, *f);
                assert!(e[k].abs() < 0.1, "input {j}, {f} Hz: {} dB", e[k]);
            }
            let z: f64 = (0..frf.nfreqs())
                .map(|k| (frf.h()[k][(0, j)] - delayed(k, j)).norm_sqr() / std[k][(0, j)].powi(2))
                .sum::<f64>()
                / frf.nfreqs() as f64;
            assert!(
                (0.7..1.6).contains(&z),
                "input {j}: mean normalised error {z}"
            );
        }
        let short = Experiment {
            signal: Signal::Multisine {
                grid: Grid::Odd,
                periods: 1,
            },
            ..e
        };
        assert!(matches!(
            short.run(&config),
            Err(MeasureError::TooFewPeriods(1))
        ));
    }

    fn quick(seed: u64) -> Experiment {
        Experiment {
            path: ExcitationPath::Disturbance,
            band: Band::new(20.0, 300.0).unwrap(),
            signal: Signal::Random { averages: 2 },
            rate: Rate::Analyser,
            seed,
        }
    }

    #[test]
    fn same_seed_same_record_other_seed_other_record() {
        let config = RigConfig::default();
        let truth = TruthModel::new(&config).unwrap();
        let a = quick(5).record(&truth, &config).unwrap();
        assert_eq!(a.len(), 16384 + 5461);
        assert_eq!(
            a.names(),
            ["piezo1", "piezo2", "shaker", "ldv", "force", "acc"]
        );
        assert_eq!(a, quick(5).record(&truth, &config).unwrap());
        assert_ne!(
            a.channels()[3],
            quick(6).record(&truth, &config).unwrap().channels()[3]
        );
    }

    /// Without noise and converters the record is the truth model's exact response; a delay
    /// shows as the phase `-2 pi f tau` of the measured FRF.
    #[test]
    fn ideal_hardware_and_delay() {
        let mut config = RigConfig::default();
        config.noise.enabled = false;
        config.daq.quantise = false;
        config.delay.input_s = 1e-3;
        config.delay.output_s = 0.4e-3;
        config.delay.computation_s = 0.1e-3;
        let truth = TruthModel::new(&config).unwrap();
        let e = Experiment {
            band: Band::new(100.0, 800.0).unwrap(),
            ..quick(1)
        };
        let m = e.run(&config).unwrap();
        let frf = m.estimate.frf();
        let g = truth.sys.select(&[SHAKER], &[LDV]).unwrap();
        for f in [250.0, 500.0, 750.0] {
            let k = line(frf, f);
            let gk = g.freqresp(&[frf.freqs_hz()[k]]).unwrap()[0][(0, 0)];
            let ratio = frf.h()[k][(0, 0)] / gk;
            let want = -2.0 * std::f64::consts::PI * frf.freqs_hz()[k] * 1.5e-3;
            let dphi = (ratio.arg() - want + std::f64::consts::PI)
                .rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            assert!(
                (ratio.norm() - 1.0).abs() < 0.02,
                "{f} Hz: |H/G| = {}",
                ratio.norm()
            );
            assert!(dphi.abs() < 0.02, "{f} Hz: phase error {dphi} rad");
        }
        // the patches are not driven on the disturbance path: their records are zero
        assert!(m
            .record
            .channel("piezo1")
            .unwrap()
            .iter()
            .all(|&v| v == 0.0));
    }

    #[test]
    fn bad_experiments_are_named_errors() {
        let config = RigConfig::default();
        let e = Experiment {
            signal: Signal::Random { averages: 0 },
            ..quick(1)
        };
        assert!(matches!(e.run(&config), Err(MeasureError::ZeroAverages)));
        let e = Experiment {
            band: Band::new(0.0, 2000.0).unwrap(),
            ..quick(1)
        };
        assert!(matches!(e.run(&config), Err(MeasureError::Band(_))));
        let e = Experiment {
            rate: Rate::Control { ts: -1.0 },
            ..quick(1)
        };
        assert!(matches!(e.run(&config), Err(MeasureError::BadPeriod(_))));
        assert!("plant".parse::<ExcitationPath>().is_ok());
        assert!("shaker".parse::<ExcitationPath>().is_err());
    }
}
