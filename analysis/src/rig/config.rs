//! The rig's configuration file (TOML), its defaults and its validation.
//!
//! Every field has a default, so an empty file (or no file) is the calibrated rig of the paper's
//! test bench (see the [`super`] module documentation for the calibration). Units are SI and named
//! in the field names (`_m`, `_pa`, `_kg_m3`, `_v`, ...). Unknown fields are refused: they are most
//! likely typos. [`RigConfig::default_toml`] writes the full default file with every field.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which structure the truth model describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Structure {
    /// The bare cantilever plus the patches' stiffness and mass and the shaker attachment (rubber
    /// band as a spring to ground, sensors as a point mass): the rig resembling the paper's bench.
    Calibrated,
    /// The bare uniform cantilever (patches act but add no stiffness or mass; no attachment): the
    /// analytic reference.
    Ideal,
}

/// The host beam (aluminium, clamped at x = 0, free at x = length).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeamConfig {
    pub length_m: f64,
    pub width_m: f64,
    pub thickness_m: f64,
    pub youngs_modulus_pa: f64,
    pub density_kg_m3: f64,
}

/// The modal model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModesConfig {
    /// Bending modes kept in the truth model (2 states each).
    pub count: usize,
    /// Analytic cantilever modes used as the Rayleigh–Ritz basis (>= `count`).
    pub basis: usize,
    /// Damping ratios of the first modes (dimensionless, 0 < zeta < 1).
    pub damping: Vec<f64>,
    /// Damping ratio of every mode beyond the `damping` list.
    pub damping_rest: f64,
}

/// One piezo patch bonded on the beam surface; its voltage acts as a bending-moment pair at its ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatchConfig {
    /// Input channel name (letters, digits, `_`, `-`).
    pub name: String,
    /// Distance of the patch start from the clamp (m).
    pub start_m: f64,
    /// Active length (m).
    pub length_m: f64,
    /// Effective laminate width (m).
    pub width_m: f64,
    /// Effective laminate thickness (m).
    pub thickness_m: f64,
    /// Effective laminate Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Effective laminate density (kg/m^3).
    pub density_kg_m3: f64,
    /// Moment per patch volt, k_p (N m / V).
    pub coupling_nm_per_v: f64,
}

/// The piezo amplifier (PI E-500): DAQ volts to patch volts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AmplifierConfig {
    /// Patch volts per DAQ volt.
    pub gain: f64,
    /// Patch voltage limit (V), symmetric.
    pub limit_v: f64,
    /// Small-signal -3 dB bandwidth into the patch capacitance (Hz): a first-order pole in the
    /// truth model (`inf`: none).
    pub bandwidth_hz: f64,
    /// Slew rate at the patch (V/us): the output current limit over the patch capacitance. The
    /// closed-loop simulation limits the change of the applied voltage per sample to
    /// `slew ts` (`inf`: none).
    pub slew_v_per_us: f64,
}

/// The anti-aliasing filter in front of the ADC on every sampled sensor channel (`ldv`, `force`,
/// `acc`): a Butterworth low-pass (unity DC gain) in the truth model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntiAliasingConfig {
    pub enabled: bool,
    /// Filter order (1..=8).
    pub order: usize,
    /// -3 dB cut-off (Hz).
    pub cutoff_hz: f64,
}

/// The shaker and its attachment near the tip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShakerConfig {
    /// Attachment point (m from the clamp).
    pub position_m: f64,
    /// Rubber band stiffness (N/m), a spring between the beam and the (motionless) armature.
    pub band_stiffness_n_m: f64,
    /// Force sensor and accelerometer, a point mass at the attachment (kg).
    pub sensor_mass_kg: f64,
}

/// The measured channels: positions and sensitivities (the DAQ digitises volts).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsConfig {
    /// Laser spot of the vibrometer (m from the clamp).
    pub ldv_position_m: f64,
    /// Vibrometer output (V per m/s).
    pub ldv_v_per_m_s: f64,
    /// Force sensor output (V per N).
    pub force_v_per_n: f64,
    /// Accelerometer output (V per m/s^2).
    pub acc_v_per_m_s2: f64,
    /// The vibrometer decoder's output low-pass (Hz, second-order Butterworth; `inf`: none).
    pub ldv_lowpass_hz: f64,
    /// The decoder's measuring range (m/s, symmetric): its output clips there (and at the DAQ
    /// range, whichever is smaller).
    pub ldv_range_m_s: f64,
}

/// The data-acquisition converters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DaqConfig {
    /// Quantise the converters' samples (and clip them to the range).
    pub quantise: bool,
    /// Converter range, +- volts.
    pub range_v: f64,
    /// Converter resolution (bits, 2..=32).
    pub bits: u32,
}

/// White Gaussian noise, rms values in channel units; drawn from the experiment's seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseConfig {
    pub enabled: bool,
    /// Vibrometer noise (m/s rms).
    pub ldv_m_s: f64,
    /// Force sensor noise (N rms).
    pub force_n: f64,
    /// Accelerometer noise (m/s^2 rms).
    pub acc_m_s2: f64,
    /// Actuator input noise at each patch amplifier input (DAQ V rms).
    pub piezo_v: f64,
    /// Actuator input noise of the shaker force (N rms).
    pub shaker_n: f64,
}

/// Pure delays of the hardware (s): commands reach the actuators `input_s` late, the sensors'
/// samples are `output_s` old, and the real-time processor writes each command `computation_s`
/// after the sample instant at which it read the sensors (its turnaround time; the excitation
/// signals it generates in a measurement are written with the same lag).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DelayConfig {
    pub input_s: f64,
    pub output_s: f64,
    pub computation_s: f64,
}

/// Excitation levels of the measurement experiments (rms of the band-limited random signals).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationConfig {
    /// Each patch amplifier input (DAQ V rms).
    pub piezo_rms_v: f64,
    /// Shaker force (N rms).
    pub shaker_rms_n: f64,
}

/// The whole rig.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RigConfig {
    pub structure: Structure,
    pub beam: BeamConfig,
    pub modes: ModesConfig,
    pub patches: Vec<PatchConfig>,
    pub amplifier: AmplifierConfig,
    pub shaker: ShakerConfig,
    pub sensors: SensorsConfig,
    pub anti_aliasing: AntiAliasingConfig,
    pub daq: DaqConfig,
    pub noise: NoiseConfig,
    pub delay: DelayConfig,
    pub excitation: ExcitationConfig,
}

impl Default for BeamConfig {
    /// The paper's beam: 440 x 40 x 3 mm aluminium, E = 70 GPa, rho = 2700 kg/m^3.
    fn default() -> Self {
        Self {
            length_m: 0.440,
            width_m: 0.040,
            thickness_m: 0.003,
            youngs_modulus_pa: 70e9,
            density_kg_m3: 2700.0,
        }
    }
}

impl Default for ModesConfig {
    /// Ten modes (the tenth is near 3.2 kHz: every mode to 1.5 kHz with a factor two of margin),
    /// a 40-mode Ritz basis, and the damping of the paper's Appendix A plant for modes 1–3
    /// (0.73 %, 0.35 %, 0.94 %), 0.5 % beyond.
    fn default() -> Self {
        Self {
            count: 10,
            basis: 40,
            damping: vec![0.0073, 0.0035, 0.0094],
            damping_rest: 0.005,
        }
    }
}

impl PatchConfig {
    /// A DuraAct P-876.A15 patch (61 mm active length) with the calibrated effective laminate.
    fn duraact(name: &str, start_m: f64) -> Self {
        Self {
            name: name.into(),
            start_m,
            length_m: 0.061,
            width_m: 0.035,
            thickness_m: 0.0008,
            youngs_modulus_pa: 35.1e9,
            density_kg_m3: 7740.0,
            coupling_nm_per_v: 5.86e-4,
        }
    }
}

impl Default for AmplifierConfig {
    fn default() -> Self {
        Self {
            gain: 100.0,
            limit_v: 200.0,
            bandwidth_hz: 5000.0,
            slew_v_per_us: 5.0,
        }
    }
}

impl Default for AntiAliasingConfig {
    /// Fourth-order Butterworth at 800 Hz: the analyser convention fs / 2.56 at the 2048 Hz
    /// measurement rate, and -31 dB at the first mode above the control rate's 1 kHz Nyquist
    /// frequency (1944 Hz), which would otherwise fold to 56 Hz. A plug-in filter module of the
    /// kind a bench puts between the vibrometer and a DAQ board without its own anti-aliasing.
    fn default() -> Self {
        Self {
            enabled: true,
            order: 4,
            cutoff_hz: 800.0,
        }
    }
}

impl Default for ShakerConfig {
    fn default() -> Self {
        Self {
            position_m: 0.430,
            band_stiffness_n_m: 111.0,
            sensor_mass_kg: 2.69e-3,
        }
    }
}

impl Default for SensorsConfig {
    /// LDV at the free end, 20 mm/s per volt (a VH-1000-D range: +-0.2 m/s over the +-10 V DAQ);
    /// B&K 8230-001 force sensor (22.5 mV/N) and B&K 4507 accelerometer (100 mV/g). The decoder's
    /// output filter: a digital-decoder vibrometer of this class passes some 20 kHz (a second-order
    /// low-pass at 20 kHz stands for it: 0.7 degree of phase at 250 Hz).
    fn default() -> Self {
        Self {
            ldv_position_m: 0.440,
            ldv_v_per_m_s: 50.0,
            force_v_per_n: 0.0225,
            acc_v_per_m_s2: 0.1 / 9.80665,
            ldv_lowpass_hz: 20_000.0,
            ldv_range_m_s: 0.2,
        }
    }
}

impl Default for DaqConfig {
    /// 16 bits over +-10 V (dSPACE DS2004/DS2102).
    fn default() -> Self {
        Self {
            quantise: true,
            range_v: 10.0,
            bits: 16,
        }
    }
}

impl Default for NoiseConfig {
    /// Sensor noise of the order of the 16-bit quantisation of each channel (LDV 2 um/s against a
    /// 6.1 um/s step; white at 2 kHz that is 0.063 um/s/sqrt(Hz), the low end of a laser
    /// vibrometer's noise floor). Actuator input noise 90 uV rms at each amplifier input: the
    /// 16-bit DAC's quantisation noise `q / sqrt(12)` = 88 uV (q = 20 V / 2^16), with a piezo
    /// amplifier's own output noise referred to its input (of order 1 mV rms at the output, e.g.
    /// 0.7 mV for a PiezoDrive PD200: 10 uV at gain 100) added in quadrature; 9 mV rms at the
    /// patch. (The closed-loop simulation does not quantise its commands, so there it stands for
    /// the DAC; the measurement experiments quantise them and add it on top.)
    fn default() -> Self {
        Self {
            enabled: true,
            ldv_m_s: 2e-6,
            force_n: 1e-4,
            acc_m_s2: 1e-3,
            piezo_v: 9e-5,
            shaker_n: 1e-4,
        }
    }
}

impl Default for DelayConfig {
    /// No transport delays; a computation (turnaround) time of 100 us, a fifth of the paper's
    /// 500 us period: reading two ADC channels, the observer, the MPC with its QP and writing two
    /// DAC channels on a DS1005-class board.
    fn default() -> Self {
        Self {
            input_s: 0.0,
            output_s: 0.0,
            computation_s: 100e-6,
        }
    }
}

impl Default for ExcitationConfig {
    /// 0.1 V rms at the amplifier inputs (10 V rms on the patches, far below the +-200 V limit)
    /// and 0.01 N rms of shaker force: tip velocities of about 15 mm/s rms (within the LDV's
    /// +-0.2 m/s), with the patches' and the shaker's shares of the tip response of the same
    /// order in the plant experiment, so that every path of the multi-reference H1 is well measured.
    fn default() -> Self {
        Self {
            piezo_rms_v: 0.1,
            shaker_rms_n: 0.01,
        }
    }
}

impl Default for RigConfig {
    /// The calibrated rig with the paper's two patches, at 20 mm from the clamp and 80 mm further.
    fn default() -> Self {
        Self {
            structure: Structure::Calibrated,
            beam: BeamConfig::default(),
            modes: ModesConfig::default(),
            patches: vec![
                PatchConfig::duraact("piezo1", 0.020),
                PatchConfig::duraact("piezo2", 0.100),
            ],
            amplifier: AmplifierConfig::default(),
            shaker: ShakerConfig::default(),
            sensors: SensorsConfig::default(),
            anti_aliasing: AntiAliasingConfig::default(),
            daq: DaqConfig::default(),
            noise: NoiseConfig::default(),
            delay: DelayConfig::default(),
            excitation: ExcitationConfig::default(),
        }
    }
}

/// What is wrong with one field of a configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error("must be finite and > 0, found {0}")]
    NotPositive(f64),
    #[error("must be finite and >= 0, found {0}")]
    Negative(f64),
    #[error("must be at least 1 (no modes, no model)")]
    ZeroModes,
    #[error("the Ritz basis ({basis} modes) must hold at least the {count} kept modes")]
    BasisTooSmall { basis: usize, count: usize },
    #[error("damping ratio must be in (0, 1), found {0}")]
    Damping(f64),
    #[error("patch [{start}, {end}] m lies outside the beam [0, {length}] m")]
    PatchOutside { start: f64, end: f64, length: f64 },
    #[error("patch overlaps patch `{0}`")]
    PatchesOverlap(String),
    #[error("point {position} m lies outside the beam [0, {length}] m")]
    PointOutside { position: f64, length: f64 },
    #[error("name `{0}` must be unique letters, digits, `_` or `-` and not `shaker`")]
    BadName(String),
    #[error("must be between 2 and 32, found {0}")]
    Bits(u32),
    #[error("filter order must be between 1 and 8, found {0}")]
    FilterOrder(usize),
}

/// Why a configuration file cannot be used; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: field `{field}`: {problem}")]
    Invalid {
        path: PathBuf,
        field: String,
        #[source]
        problem: Problem,
    },
}

impl RigConfig {
    /// Parse and validate TOML text; `path` only names the origin in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let config: RigConfig = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| line_column(text, s.start))
                .unwrap_or((1, 1));
            ConfigError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().to_string(),
            }
        })?;
        config
            .validate()
            .map_err(|(field, problem)| ConfigError::Invalid {
                path: path.to_path_buf(),
                field,
                problem,
            })?;
        Ok(config)
    }

    /// Read, parse and validate a TOML file.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// The default configuration as a complete TOML file.
    pub fn default_toml() -> String {
        toml::to_string(&Self::default()).expect("the default configuration serialises")
    }

    /// The first invalid field and what is wrong with it.
    pub fn validate(&self) -> Result<(), (String, Problem)> {
        let length = self.beam.length_m;
        let b = &self.beam;
        positive("beam.length_m", b.length_m)?;
        positive("beam.width_m", b.width_m)?;
        positive("beam.thickness_m", b.thickness_m)?;
        positive("beam.youngs_modulus_pa", b.youngs_modulus_pa)?;
        positive("beam.density_kg_m3", b.density_kg_m3)?;
        let m = &self.modes;
        if m.count == 0 {
            return Err(("modes.count".into(), Problem::ZeroModes));
        }
        if m.basis < m.count {
            return Err((
                "modes.basis".into(),
                Problem::BasisTooSmall {
                    basis: m.basis,
                    count: m.count,
                },
            ));
        }
        for (i, &z) in m.damping.iter().enumerate() {
            damping(&format!("modes.damping[{i}]"), z)?;
        }
        damping("modes.damping_rest", m.damping_rest)?;
        for (i, p) in self.patches.iter().enumerate() {
            let f = |name: &str| format!("patches[{i}].{name}");
            let valid_name = !p.name.is_empty()
                && p.name != "shaker"
                && p.name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                && !self.patches[..i].iter().any(|q| q.name == p.name);
            if !valid_name {
                return Err((f("name"), Problem::BadName(p.name.clone())));
            }
            nonnegative(&f("start_m"), p.start_m)?;
            positive(&f("length_m"), p.length_m)?;
            positive(&f("width_m"), p.width_m)?;
            positive(&f("thickness_m"), p.thickness_m)?;
            positive(&f("youngs_modulus_pa"), p.youngs_modulus_pa)?;
            positive(&f("density_kg_m3"), p.density_kg_m3)?;
            if !p.coupling_nm_per_v.is_finite() {
                return Err((
                    f("coupling_nm_per_v"),
                    Problem::NotPositive(p.coupling_nm_per_v),
                ));
            }
            let end = p.start_m + p.length_m;
            if end > length {
                return Err((
                    f("start_m"),
                    Problem::PatchOutside {
                        start: p.start_m,
                        end,
                        length,
                    },
                ));
            }
            if let Some(q) = self.patches[..i]
                .iter()
                .find(|q| p.start_m < q.start_m + q.length_m && q.start_m < end)
            {
                return Err((f("start_m"), Problem::PatchesOverlap(q.name.clone())));
            }
        }
        positive("amplifier.gain", self.amplifier.gain)?;
        positive("amplifier.limit_v", self.amplifier.limit_v)?;
        positive_or_inf("amplifier.bandwidth_hz", self.amplifier.bandwidth_hz)?;
        positive_or_inf("amplifier.slew_v_per_us", self.amplifier.slew_v_per_us)?;
        let aa = &self.anti_aliasing;
        if !(1..=8).contains(&aa.order) {
            return Err(("anti_aliasing.order".into(), Problem::FilterOrder(aa.order)));
        }
        positive("anti_aliasing.cutoff_hz", aa.cutoff_hz)?;
        on_beam("shaker.position_m", self.shaker.position_m, length)?;
        nonnegative("shaker.band_stiffness_n_m", self.shaker.band_stiffness_n_m)?;
        nonnegative("shaker.sensor_mass_kg", self.shaker.sensor_mass_kg)?;
        let s = &self.sensors;
        on_beam("sensors.ldv_position_m", s.ldv_position_m, length)?;
        positive("sensors.ldv_v_per_m_s", s.ldv_v_per_m_s)?;
        positive("sensors.force_v_per_n", s.force_v_per_n)?;
        positive("sensors.acc_v_per_m_s2", s.acc_v_per_m_s2)?;
        positive_or_inf("sensors.ldv_lowpass_hz", s.ldv_lowpass_hz)?;
        positive_or_inf("sensors.ldv_range_m_s", s.ldv_range_m_s)?;
        positive("daq.range_v", self.daq.range_v)?;
        if !(2..=32).contains(&self.daq.bits) {
            return Err(("daq.bits".into(), Problem::Bits(self.daq.bits)));
        }
        let n = &self.noise;
        nonnegative("noise.ldv_m_s", n.ldv_m_s)?;
        nonnegative("noise.force_n", n.force_n)?;
        nonnegative("noise.acc_m_s2", n.acc_m_s2)?;
        nonnegative("noise.piezo_v", n.piezo_v)?;
        nonnegative("noise.shaker_n", n.shaker_n)?;
        nonnegative("delay.input_s", self.delay.input_s)?;
        nonnegative("delay.output_s", self.delay.output_s)?;
        nonnegative("delay.computation_s", self.delay.computation_s)?;
        nonnegative("excitation.piezo_rms_v", self.excitation.piezo_rms_v)?;
        nonnegative("excitation.shaker_rms_n", self.excitation.shaker_rms_n)?;
        Ok(())
    }

    /// The largest amplifier input (DAQ V) that keeps the patches within their voltage limit.
    pub fn piezo_input_limit_v(&self) -> f64 {
        self.amplifier.limit_v / self.amplifier.gain
    }
}

fn positive(field: &str, v: f64) -> Result<(), (String, Problem)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((field.into(), Problem::NotPositive(v)))
    }
}

fn positive_or_inf(field: &str, v: f64) -> Result<(), (String, Problem)> {
    if v == f64::INFINITY {
        Ok(())
    } else {
        positive(field, v)
    }
}

fn nonnegative(field: &str, v: f64) -> Result<(), (String, Problem)> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((field.into(), Problem::Negative(v)))
    }
}

fn damping(field: &str, z: f64) -> Result<(), (String, Problem)> {
    if z > 0.0 && z < 1.0 {
        Ok(())
    } else {
        Err((field.into(), Problem::Damping(z)))
    }
}

fn on_beam(field: &str, x: f64, length: f64) -> Result<(), (String, Problem)> {
    if (0.0..=length).contains(&x) {
        Ok(())
    } else {
        Err((
            field.into(),
            Problem::PointOutside {
                position: x,
                length,
            },
        ))
    }
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn invalid(text: &str) -> (String, Problem) {
        match RigConfig::parse(text, Path::new("rig.toml")) {
            Err(ConfigError::Invalid { field, problem, .. }) => (field, problem),
            other => panic!("expected an invalid field, got {other:?}"),
        }
    }

    #[test]
    fn empty_file_is_the_default_and_default_toml_round_trips() {
        let c = RigConfig::parse("", Path::new("rig.toml")).unwrap();
        assert_eq!(c, RigConfig::default());
        let text = RigConfig::default_toml();
        assert_eq!(RigConfig::parse(&text, Path::new("d.toml")).unwrap(), c);
    }

    #[test]
    fn partial_sections_keep_the_other_defaults() {
        let c = RigConfig::parse(
            "structure = \"ideal\"\n[modes]\ncount = 6\n",
            Path::new("rig.toml"),
        )
        .unwrap();
        assert_eq!(c.structure, Structure::Ideal);
        assert_eq!(c.modes.count, 6);
        assert_eq!(c.modes.basis, 40);
        assert_eq!(c.beam, BeamConfig::default());
    }

    #[test]
    fn bad_values_are_named_errors() {
        let (f, p) = invalid("[beam]\nlength_m = -0.44\n");
        assert_eq!(f, "beam.length_m");
        assert_eq!(p, Problem::NotPositive(-0.44));
        let (f, p) = invalid("[modes]\ncount = 0\n");
        assert_eq!((f.as_str(), p), ("modes.count", Problem::ZeroModes));
        let (f, p) = invalid("[modes]\ncount = 50\n");
        assert_eq!(f, "modes.basis");
        assert!(matches!(
            p,
            Problem::BasisTooSmall {
                basis: 40,
                count: 50
            }
        ));
        let (f, p) = invalid("[modes]\ndamping = [0.01, 0.0]\n");
        assert_eq!((f.as_str(), p), ("modes.damping[1]", Problem::Damping(0.0)));
        let (f, p) = invalid("[shaker]\nposition_m = 0.5\n");
        assert_eq!(f, "shaker.position_m");
        assert!(matches!(p, Problem::PointOutside { .. }));
        let (f, p) = invalid("[daq]\nbits = 1\n");
        assert_eq!((f.as_str(), p), ("daq.bits", Problem::Bits(1)));
        let (f, _) = invalid("[noise]\nldv_m_s = -1e-5\n");
        assert_eq!(f, "noise.ldv_m_s");
    }

    fn patch(name: &str, start: f64) -> String {
        format!(
            "[[patches]]\nname = \"{name}\"\nstart_m = {start}\nlength_m = 0.061\nwidth_m = 0.035\n\
             thickness_m = 0.0008\nyoungs_modulus_pa = 35e9\ndensity_kg_m3 = 7740\n\
             coupling_nm_per_v = 5.86e-4\n"
        )
    }

    #[test]
    fn patches_must_lie_on_the_beam_apart_and_be_named_uniquely() {
        let (f, p) = invalid(&patch("p1", 0.40));
        assert_eq!(f, "patches[0].start_m");
        assert!(matches!(p, Problem::PatchOutside { .. }));
        let (f, p) = invalid(&format!("{}{}", patch("p1", 0.02), patch("p2", 0.05)));
        assert_eq!(f, "patches[1].start_m");
        assert_eq!(p, Problem::PatchesOverlap("p1".into()));
        let (f, p) = invalid(&format!("{}{}", patch("p1", 0.02), patch("p1", 0.2)));
        assert_eq!(
            (f.as_str(), p),
            ("patches[1].name", Problem::BadName("p1".into()))
        );
        let (f, _) = invalid(&patch("shaker", 0.02));
        assert_eq!(f, "patches[0].name");
        let (f, _) = invalid(&patch("p1", -0.01));
        assert_eq!(f, "patches[0].start_m");
    }

    #[test]
    fn syntax_errors_and_unknown_fields_carry_line_and_column() {
        let e = RigConfig::parse(
            "[beam]\nlength_m = 0.44\nlenght_m = 1\n",
            Path::new("r.toml"),
        )
        .unwrap_err();
        match e {
            ConfigError::Syntax { line, message, .. } => {
                assert_eq!(line, 3);
                assert!(message.contains("lenght_m"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        let e = RigConfig::parse("[beam\n", Path::new("r.toml")).unwrap_err();
        assert!(matches!(e, ConfigError::Syntax { line: 1, .. }), "{e}");
        assert!(e.to_string().starts_with("r.toml:1:"), "{e}");
    }
}
