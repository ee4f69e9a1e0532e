//! The measured side of a predicted loop, prepared once for a sample time: the lines, the
//! actuator FRF with the zero-order hold, the disturbance FRF (see [`super`] for the
//! conventions).

use super::PredictError;
use avc_control::design::RepetitiveDesign;
use avc_ident::frf::Frf;
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The channels of a loop: the measured outputs `y` (`p`), the actuators `u` (`m`) and the
/// disturbance inputs `d` (`r`), matched by name to the FRFs' `<output>/<input>` pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopChannels {
    pub outputs: Vec<String>,
    pub actuators: Vec<String>,
    pub disturbances: Vec<String>,
}

impl LoopChannels {
    /// A design's outputs, actuators and disturbance inputs.
    pub fn of_design(d: &RepetitiveDesign) -> Self {
        LoopChannels {
            outputs: d.plant.sys.outputs().to_vec(),
            actuators: d.plant.sys.inputs().to_vec(),
            disturbances: d.plant.disturbance_inputs.clone(),
        }
    }
}

/// How the FRFs of a loop were measured: whether the loop must add the DAC's hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sampling {
    /// By an analyser with its own generator: the continuous `G(j w)`; the loop multiplies the
    /// actuator FRF by the hold `Z(f)` ([`zero_order_hold`], alias terms neglected: what lies
    /// above the analyser's band is not seen).
    #[default]
    Analyser,
    /// By the controller's own DAQ at the control period with a ZOH drive (`avc rig measure
    /// --control-period`): the FRF of the sampled plant, hold, delays and aliasing in it already.
    ControlRate,
}

impl std::str::FromStr for Sampling {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "analyser" => Ok(Self::Analyser),
            "control-rate" => Ok(Self::ControlRate),
            _ => Err(format!(
                "unknown FRF sampling `{s}` (expected analyser or control-rate)"
            )),
        }
    }
}

/// Relative tolerance of two FRF grids' frequencies (of the larger of the frequency and 1 Hz).
const GRID_TOL: f64 = 1e-9;

/// The zero-order hold of the DAC at `f_hz` for period `ts`, without its alias terms:
/// `Z(f) = (1 - e^{-j w ts}) / (j w ts) = e^{-j pi f ts} sin(pi f ts) / (pi f ts)`.
pub fn zero_order_hold(f_hz: f64, ts: f64) -> Complex64 {
    let x = PI * f_hz * ts;
    let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
    Complex64::from_polar(sinc, -x)
}

/// The measured FRFs on the prediction lines, prepared for a sample time (design-independent:
/// build once, evaluate many designs with [`super::predict`]).
#[derive(Clone, Debug)]
pub struct MeasuredLoop {
    pub(super) ts: f64,
    pub(super) channels: LoopChannels,
    /// `z = e^{j 2 pi f ts}` per line.
    pub(super) z: Vec<Complex64>,
    /// `G_u(f) Z(f)` per line, `p x m` row-major.
    pub(super) gz: Vec<Complex64>,
    /// `G_d(f)` per line, `p x r` row-major.
    pub(super) gd: Vec<Complex64>,
    /// `G_d` as an FRF (the open-loop reference of the metrics).
    pub(super) open: Frf,
}

/// Row and column positions of `outputs` x `inputs` in `frf`, or the first missing pair.
fn pairs(
    frf: &Frf,
    which: &'static str,
    outputs: &[String],
    inputs: &[String],
) -> Result<(Vec<usize>, Vec<usize>), PredictError> {
    let find = |names: &[String], n: &str| names.iter().position(|x| x == n);
    let mut rows = Vec::new();
    let mut cols = Vec::new();
    for o in outputs {
        for i in inputs {
            match (find(frf.outputs(), o), find(frf.inputs(), i)) {
                (Some(r), Some(c)) => {
                    if !rows.contains(&r) {
                        rows.push(r);
                    }
                    if !cols.contains(&c) {
                        cols.push(c);
                    }
                }
                _ => {
                    let available = frf
                        .outputs()
                        .iter()
                        .flat_map(|y| frf.inputs().iter().map(move |u| format!("{y}/{u}")))
                        .collect::<Vec<_>>()
                        .join(", ");
                    return Err(PredictError::MissingChannel {
                        which,
                        pair: format!("{o}/{i}"),
                        available,
                    });
                }
            }
        }
    }
    Ok((rows, cols))
}

impl MeasuredLoop {
    /// Match the channels to the FRFs and prepare the lines for sample time `ts`, with the hold
    /// added for `Sampling::Analyser` FRFs.
    ///
    /// `plant` must hold every `output/actuator` pair; `disturbance` (or `plant` when `None`)
    /// every `output/disturbance` pair. The lines are those of `plant` below the Nyquist
    /// frequency `1 / (2 ts)`; `disturbance` must have each of them (to 1e-9 relative).
    pub fn new(
        plant: &Frf,
        disturbance: Option<&Frf>,
        channels: &LoopChannels,
        ts: f64,
        sampling: Sampling,
    ) -> Result<Self, PredictError> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(PredictError::BadSetting {
                field: "ts",
                problem: format!("must be finite and > 0, found {ts}"),
            });
        }
        for (what, list) in [
            ("outputs", &channels.outputs),
            ("actuators", &channels.actuators),
            ("disturbances", &channels.disturbances),
        ] {
            if list.is_empty() {
                return Err(PredictError::BadSetting {
                    field: "channels",
                    problem: format!("no {what}"),
                });
            }
        }
        let (dist, dist_name) = match disturbance {
            Some(d) => (d, "disturbance FRF"),
            None => (plant, "plant FRF (no disturbance FRF given)"),
        };
        let (ru, cu) = pairs(plant, "plant FRF", &channels.outputs, &channels.actuators)?;
        let (rd, cd) = pairs(dist, dist_name, &channels.outputs, &channels.disturbances)?;
        let nyquist = 0.5 / ts;
        let (p, m, r) = (ru.len(), cu.len(), cd.len());
        let mut freqs = Vec::new();
        let mut zs = Vec::new();
        let mut gz = Vec::new();
        let mut gd = Vec::new();
        let mut gd_mats = Vec::new();
        let dist_f = dist.freqs_hz();
        let mut j = 0;
        for (k, (&f, h)) in plant.freqs_hz().iter().zip(plant.h()).enumerate() {
            if f >= nyquist {
                break;
            }
            let tol = GRID_TOL * f.max(1.0);
            while j < dist_f.len() && dist_f[j] < f - tol {
                j += 1;
            }
            if j == dist_f.len() || (dist_f[j] - f).abs() > tol {
                return Err(PredictError::GridMismatch {
                    which: dist_name,
                    freq_hz: f,
                    index: k,
                });
            }
            let z = match sampling {
                Sampling::Analyser => zero_order_hold(f, ts),
                Sampling::ControlRate => Complex64::ONE,
            };
            for &row in &ru {
                for &col in &cu {
                    gz.push(h[(row, col)] * z);
                }
            }
            let hd = &dist.h()[j];
            for &row in &rd {
                for &col in &cd {
                    gd.push(hd[(row, col)]);
                }
            }
            gd_mats.push(Mat::from_fn(p, r, |a, b| hd[(rd[a], cd[b])]));
            freqs.push(f);
            zs.push(Complex64::from_polar(1.0, 2.0 * PI * f * ts));
        }
        if freqs.is_empty() {
            return Err(PredictError::NoLines {
                nyquist_hz: nyquist,
                ts,
            });
        }
        debug_assert_eq!(gz.len(), freqs.len() * p * m);
        let open = Frf::new(
            freqs,
            channels.outputs.clone(),
            channels.disturbances.clone(),
            gd_mats,
            None,
        )?;
        Ok(MeasuredLoop {
            ts,
            channels: channels.clone(),
            z: zs,
            gz,
            gd,
            open,
        })
    }

    /// [`MeasuredLoop::new`] for a design's channels and sample time.
    pub fn for_design(
        plant: &Frf,
        disturbance: Option<&Frf>,
        design: &RepetitiveDesign,
        sampling: Sampling,
    ) -> Result<Self, PredictError> {
        Self::new(
            plant,
            disturbance,
            &LoopChannels::of_design(design),
            design.config.ts,
            sampling,
        )
    }

    /// The prediction lines, Hz.
    pub fn freqs_hz(&self) -> &[f64] {
        self.open.freqs_hz()
    }

    /// The sample time the lines were prepared for.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// The channels.
    pub fn channels(&self) -> &LoopChannels {
        &self.channels
    }

    /// The measured disturbance FRF `G_d` on the lines (outputs x disturbances).
    pub fn open(&self) -> &Frf {
        &self.open
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::discretize::{c2d, Method};
    use avc_ident::lti::{Domain, StateSpace};

    /// The hold against the exact ZOH discretisation of a 50 Hz mode (displacement output,
    /// -40 dB/decade above it): `G_zoh(e^{j w ts}) = G(j w) Z(f)` up to the alias terms, about
    /// `(f / fs)^2` relative at the lines below 100 Hz (2 kHz sampling).
    #[test]
    fn hold_times_the_continuous_response_is_the_zoh_model_without_aliases() {
        let (ts, w0, zeta) = (5e-4, 2.0 * PI * 50.0, 0.01);
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -w0 * w0,
            (1, 1) => -2.0 * zeta * w0,
            _ => 0.0,
        });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { w0 * w0 } else { 0.0 });
        let c = Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
        let sys =
            StateSpace::with_default_names(Domain::Continuous, a, b, c, Mat::zeros(1, 1)).unwrap();
        let dsys = c2d(&sys, ts, Method::Zoh).unwrap();
        let freqs = [1.0, 10.0, 33.0, 49.0, 50.0, 61.0, 100.0];
        let g = sys.freqresp(&freqs).unwrap();
        let gz = dsys.freqresp(&freqs).unwrap();
        for ((f, g), gz) in freqs.iter().zip(&g).zip(&gz) {
            let approx = g[(0, 0)] * zero_order_hold(*f, ts);
            let e = (approx - gz[(0, 0)]).norm() / gz[(0, 0)].norm();
            assert!(
                e < 3.0 * (f * ts).powi(2) + 1e-9,
                "{f} Hz: relative {e:.2e}"
            );
        }
        assert_eq!(zero_order_hold(0.0, ts), Complex64::new(1.0, 0.0));
    }
}
