//! Axis ticks: round linear steps with clean labels, decades (and their minor lines) on
//! logarithmic axes.

use super::spec::{Axis, Scale};

/// Major ticks, minor grid lines and the label text of a tick, for one axis in chart coordinates.
pub(super) struct Ticks {
    pub(super) major: Vec<f64>,
    pub(super) minor: Vec<f64>,
    pub(super) decimals: usize,
    pub(super) log: bool,
    /// Labels of the ticks 0, 1, .. of a categorical axis.
    pub(super) categories: Vec<String>,
}

impl Ticks {
    pub(super) fn new(axis: &Axis, (lo, hi): (f64, f64)) -> Self {
        if !axis.categories.is_empty() {
            return Self {
                major: (0..axis.categories.len()).map(|k| k as f64).collect(),
                minor: Vec::new(),
                decimals: 0,
                log: false,
                categories: axis.categories.clone(),
            };
        }
        match axis.scale {
            Scale::Log => Self::log(lo, hi),
            Scale::Linear => Self::linear(lo, hi, axis.step),
        }
    }

    pub(super) fn linear(lo: f64, hi: f64, step: Option<f64>) -> Self {
        let (step, minor_div) = match step {
            Some(s) => (s, 2.0),
            None => {
                let raw = (hi - lo) / 6.0;
                let mag = 10f64.powf(raw.log10().floor());
                let (m, div) = [(1.0, 5.0), (2.0, 4.0), (2.5, 5.0), (5.0, 5.0), (10.0, 5.0)]
                    .into_iter()
                    .find(|(m, _)| m * mag >= raw)
                    .unwrap_or((10.0, 5.0));
                (m * mag, div)
            }
        };
        let grid = |s: f64| -> Vec<f64> {
            let (k0, k1) = ((lo / s).ceil() as i64, (hi / s).floor() as i64);
            (k0..=k1).map(|k| k as f64 * s).collect()
        };
        let exponent = (step.log10() + 1e-9).floor();
        let mantissa = step / 10f64.powf(exponent);
        let decimals = (-exponent).max(0.0) as usize + usize::from((mantissa - 2.5).abs() < 1e-9);
        Self {
            major: grid(step),
            minor: grid(step / minor_div),
            decimals,
            log: false,
            categories: Vec::new(),
        }
    }

    pub(super) fn log(lo: f64, hi: f64) -> Self {
        let (d0, d1) = (lo.floor() as i32, hi.ceil() as i32);
        let within = |v: &f64| *v >= lo - 1e-9 && *v <= hi + 1e-9;
        let at = |mantissas: &[f64]| -> Vec<f64> {
            (d0..=d1)
                .flat_map(|d| mantissas.iter().map(move |m| m.log10() + d as f64))
                .filter(within)
                .collect()
        };
        let decades = at(&[1.0]);
        let major = if decades.len() >= 2 {
            decades
        } else {
            at(&[1.0, 2.0, 5.0])
        };
        let minor = at(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        Self {
            major,
            minor,
            decimals: 0,
            log: true,
            categories: Vec::new(),
        }
    }

    pub(super) fn label(&self, v: f64) -> String {
        if !self.categories.is_empty() {
            let k = v.round().max(0.0) as usize;
            self.categories.get(k).cloned().unwrap_or_default()
        } else if self.log {
            let x = 10f64.powf(v);
            if (1.0..1e6).contains(&x) {
                format!("{}", x.round())
            } else if (1e-4..1.0).contains(&x) {
                let digits = (-x.log10().floor()) as usize;
                format!("{:.*}", digits, x)
            } else {
                format!("1e{}", v.round())
            }
        } else {
            let s = format!("{:.*}", self.decimals, v);
            // no "-0"
            if s.trim_start_matches('-')
                .chars()
                .all(|c| c == '0' || c == '.')
            {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        }
    }
}
