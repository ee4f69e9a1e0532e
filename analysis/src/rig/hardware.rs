//! The measurement hardware between the experiment and the truth model: converters, noise,
//! amplifier limit.
//!
//! - [`Converter`]: a `bits`-bit converter over `+-range` volts, mid-tread rounding to the step
//!   `2 range / 2^bits` and clipping to the codes `-2^(bits-1) ..= 2^(bits-1) - 1` (two's complement);
//!   a pass-through when quantisation is off.
//! - [`Sensor`]: a physical quantity plus white Gaussian noise, turned into volts by the sensor's
//!   sensitivity, digitised by the converter and scaled back to physical units.

use super::config::DaqConfig;
use rand::Rng;
use rand_distr::StandardNormal;

/// A DAQ converter channel (ADC or DAC).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Converter {
    /// Quantisation step (V), `None` for an ideal converter.
    step: Option<f64>,
    min_code: f64,
    max_code: f64,
}

impl Converter {
    pub fn new(daq: &DaqConfig) -> Self {
        let half = 2f64.powi(daq.bits as i32 - 1);
        Self {
            step: daq.quantise.then(|| daq.range_v / half),
            min_code: -half,
            max_code: half - 1.0,
        }
    }

    /// The converted value of `v` volts.
    pub fn convert(&self, v: f64) -> f64 {
        match self.step {
            Some(step) => (v / step).round().clamp(self.min_code, self.max_code) * step,
            None => v,
        }
    }
}

/// One measured channel: noise in physical units, sensitivity in volts per unit, a converter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensor {
    pub noise_rms: f64,
    pub volts_per_unit: f64,
    pub converter: Converter,
}

impl Sensor {
    /// Measure the samples `x` in place: add noise, digitise, return to physical units.
    pub fn measure(&self, x: &mut [f64], rng: &mut impl Rng) {
        for v in x.iter_mut() {
            let noise: f64 = rng.sample(StandardNormal);
            let volts = (*v + self.noise_rms * noise) * self.volts_per_unit;
            *v = self.converter.convert(volts) / self.volts_per_unit;
        }
    }
}

/// Add white Gaussian noise of the given rms to `x`.
pub fn add_noise(x: &mut [f64], rms: f64, rng: &mut impl Rng) {
    for v in x.iter_mut() {
        let n: f64 = rng.sample(StandardNormal);
        *v += rms * n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_converter_rounds_and_clips() {
        let c = Converter::new(&DaqConfig::default());
        let step = 10.0 / 32768.0;
        assert_eq!(c.convert(0.0), 0.0);
        assert_eq!(c.convert(0.4 * step), 0.0);
        assert_eq!(c.convert(0.6 * step), step);
        assert_eq!(c.convert(-1.0), (-1.0 / step).round() * step);
        assert_eq!(c.convert(12.0), 10.0 - step);
        assert_eq!(c.convert(-12.0), -10.0);
        let ideal = Converter::new(&DaqConfig {
            quantise: false,
            ..DaqConfig::default()
        });
        assert_eq!(ideal.convert(12.345), 12.345);
    }

    #[test]
    fn quantisation_error_is_within_half_a_step() {
        let c = Converter::new(&DaqConfig::default());
        let step = 10.0 / 32768.0;
        for i in 0..1000 {
            let v = -9.0 + 0.018 * i as f64 + 1e-7 * i as f64;
            assert!((c.convert(v) - v).abs() <= 0.5 * step + 1e-15);
        }
    }
}
