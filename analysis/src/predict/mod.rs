//! The linear closed loop predicted from measured FRFs (`avc predict`), and the exact loop on
//! the rig's truth model.
//!
//! **The measured loop** ([`predict`]). Per line `f` below the Nyquist frequency of the
//! controller's period `Ts`, with the measured actuator FRF `G_u(f)` (`p x m`, outputs x
//! actuators) and disturbance FRF `G_d(f)` (`p x r`), the controller's `K(e^{j 2 pi f Ts})`
//! (`m x p`, [`avc_control::linear`], feedback sign included: `u = K y`) and the DAC's hold
//! `Z(f)` ([`zero_order_hold`]):
//!
//! ```text
//! L(f) = G_u(f) Z(f) K(f),   T(f) = (I - L(f))^-1 G_d(f)
//! ```
//!
//! `T` is the closed-loop disturbance -> output FRF in the units of `G_d`; `|T| / |G_d|` per
//! pair is what the loop changes (for one output the sensitivity `|(1 - L)^-1|`).
//!
//! *Why `Z`*: the rig's FRFs are the continuous `G(j w)` (`rig::measure` synthesises the exact
//! steady state of a band-limited drive), while in the loop the DAC holds each command for a
//! period, as in the simulator's ZOH discretisation (`analysis::sim`). The ZOH model's response
//! is `sum_k G(j w_k) Z(w_k)` over the aliases `w_k = w + k 2 pi / Ts`; only the `k = 0` term
//! is kept (alias terms neglected: they need the plant above the Nyquist frequency, which the
//! FRF does not measure; on the rig they are the truth's modes above 1 kHz folding into the
//! band). Delays of the bench are in the measured FRF already (`rig::measure` delays the
//! response by the input plus output delay), and `K` has the timing of
//! [`avc_control::controller::Controller::step`] (the sensor sampled before the command goes
//! out, as in the simulator), so nothing else is added. The disturbance path needs no hold:
//! `T / G_d` does not depend on how the disturbance is applied.
//!
//! **Metrics** (per output/disturbance pair, [`evaluate`] logic on `G_d` as the open loop and
//! `T` as the closed loop): attenuation at each mode (open-loop peak within `+-mode_window`,
//! closed-loop peak over the mode's basin), the bands where `|T| / |G_d|` exceeds
//! `amplification_db` with the worst value and its line, the FRF RMS ratio over a band.
//!
//! **Stability from the measured loop** (generalised Nyquist, [`nyquist`]): with `P` the
//! controller's poles outside the unit circle (the plant is taken as stable: its FRF was
//! measured), the closed loop has `Z = P - W` poles outside, `W` the counter-clockwise
//! encirclements of the origin by `det(I - L(e^{j theta}))` for `theta` from 0 to 2 pi (twice
//! the winding over 0..pi, by conjugate symmetry). The measured lines cover only part of
//! 0..pi: [`Outside`] says what is assumed between 0 Hz and the first line and between the last
//! line and the Nyquist frequency (the design model's loop, or no loop at all). The **margin** is
//! the smallest singular value of the return difference `I - L` over the measured lines (1 with
//! no loop; a small value is a near-critical line).
//!
//! **Truth** ([`truth`]): the rig's truth model discretised at `Ts` exactly as the simulator
//! runs it (ZOH, delays, command unit) and closed with the realisation of `K`: eigenvalues,
//! spectral radius and the closed-loop FRF, with the same metrics.

pub mod figure;
pub mod measured;
mod metrics;
pub mod nyquist;
pub mod truth;

pub use measured::{zero_order_hold, LoopChannels, MeasuredLoop, Sampling};
pub use metrics::{PairMetrics, PredictedBand, Worst};
pub use nyquist::Nyquist;
pub use truth::{truth_closed_loop, truth_loop, TruthLoop};

use crate::evaluate::EvalError;
use crate::experiments::error::ExperimentError;
use avc_control::design::RepetitiveDesign;
use avc_control::linear::{LinearController, LinearError};
use avc_ident::band::Band;
use avc_ident::frf::{Frf, FrfError};
use avc_ident::lti::{LtiError, StateSpace};
use avc_ident::pole_residue::PoleResidue;
use faer::Mat;
use num_complex::Complex64;
use serde::Serialize;

/// Why a prediction cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum PredictError {
    /// An FRF lacks a channel pair the loop needs.
    #[error("{which} has no channel {pair} (it has: {available})")]
    MissingChannel {
        which: &'static str,
        pair: String,
        available: String,
    },
    /// The disturbance FRF lacks a line of the plant FRF.
    #[error(
        "{which} has no line at {freq_hz} Hz (line {index} of the plant FRF): the grids must match"
    )]
    GridMismatch {
        which: &'static str,
        freq_hz: f64,
        index: usize,
    },
    /// No plant FRF line lies below the controller's Nyquist frequency.
    #[error(
        "the plant FRF has no line below the Nyquist frequency {nyquist_hz} Hz of ts = {ts} s"
    )]
    NoLines { nyquist_hz: f64, ts: f64 },
    /// The controller runs at another period than the measured loop was prepared for.
    #[error("the controller runs at ts = {controller} s, the measured loop was prepared for {measured} s")]
    SampleTime { measured: f64, controller: f64 },
    /// The controller's size differs from the loop's channels.
    #[error("the controller is {found}, the loop needs {expected} (actuators x outputs)")]
    ControllerShape { expected: String, found: String },
    /// A setting is out of range or not finite.
    #[error("setting `{field}`: {problem}")]
    BadSetting {
        field: &'static str,
        problem: String,
    },
    /// `I - L` is singular at a line, or the controller has a pole on it.
    #[error(
        "the loop is singular at {freq_hz} Hz (a controller pole on the line, or det(I - L) = 0)"
    )]
    SingularLoop { freq_hz: f64 },
    /// A predicted response is NaN or infinite.
    #[error("the predicted {what} is not finite at {freq_hz} Hz")]
    NonFinite { what: &'static str, freq_hz: f64 },
    /// The controller cannot be formed.
    #[error("{0}")]
    Linear(#[from] LinearError),
    /// A model operation failed.
    #[error("model: {0}")]
    Lti(#[from] LtiError),
    /// An FRF could not be formed.
    #[error("FRF: {0}")]
    Frf(#[from] FrfError),
    /// A metric could not be computed.
    #[error("evaluation: {0}")]
    Eval(#[from] EvalError),
    /// The rig's truth loop could not be set up.
    #[error("rig: {0}")]
    Rig(#[from] ExperimentError),
}

/// What the metrics judge.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredictSettings {
    /// Modes (Hz) whose attenuation is reported; each must lie within the lines.
    pub modes_hz: Vec<f64>,
    /// Half-width of the open-loop peak search around each mode, relative.
    pub mode_window: f64,
    /// `|T| / |G_d|` above this (dB) is reported as an amplification band.
    pub amplification_db: f64,
    /// Band of the amplification bands and the RMS ratio, Hz (clipped to the lines; open above:
    /// up to the last line).
    pub band_hz: Band,
}

impl Default for PredictSettings {
    /// No modes, window 5 % and 0 dB (`avc analyze`'s window; every amplification), the whole band.
    fn default() -> Self {
        PredictSettings {
            modes_hz: Vec::new(),
            mode_window: crate::evaluate::AnalyzeSettings::default().mode_window,
            amplification_db: 0.0,
            band_hz: Band::ALL,
        }
    }
}

impl PredictSettings {
    fn check(&self) -> Result<(), PredictError> {
        let bad = |field, problem: String| Err(PredictError::BadSetting { field, problem });
        if let Some(f) = self.modes_hz.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
            return bad(
                "modes_hz",
                format!("every mode must be finite and > 0, found {f}"),
            );
        }
        if !(self.mode_window.is_finite() && self.mode_window > 0.0 && self.mode_window < 1.0) {
            return bad(
                "mode_window",
                format!("must lie in (0, 1), found {}", self.mode_window),
            );
        }
        if !self.amplification_db.is_finite() {
            return bad(
                "amplification_db",
                format!("must be finite, found {}", self.amplification_db),
            );
        }
        if self.band_hz.width() <= 0.0 {
            return bad(
                "band_hz",
                format!("must have a positive width, found {}", self.band_hz),
            );
        }
        Ok(())
    }
}

/// The oscillatory modes of a model (Hz, ascending) inside `band`: the default modes of a
/// prediction (the design plant's, identified from the measured FRF).
pub fn model_modes_hz(sys: &StateSpace, band: Band) -> Result<Vec<f64>, LtiError> {
    let mut f: Vec<f64> = sys
        .modes()?
        .into_iter()
        .filter(|m| !m.real && m.zeta < 1.0 && band.contains(m.freq_hz))
        .map(|m| m.freq_hz)
        .collect();
    f.sort_by(f64::total_cmp);
    Ok(f)
}

/// What is assumed of the loop outside the measured lines, for the Nyquist count.
#[derive(Clone, Copy, Debug)]
pub enum Outside<'a> {
    /// The loop of this discrete model (actuators -> outputs at the controller's period, e.g.
    /// the design plant), on lines of the measured spacing from 0 Hz to the first line and
    /// from the last line to the Nyquist frequency.
    Model(&'a StateSpace),
    /// No loop (`L = 0`, `det(I - L) = 1`) at 0 Hz and at the Nyquist frequency, joined to the
    /// measured lines by straight segments.
    NoLoop,
}

/// The smallest `sigma_min(I - L)` over the lines and where.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Margin {
    pub sigma_min: f64,
    pub freq_hz: f64,
}

/// The predicted loop (see the module documentation).
#[derive(Clone, Debug, Serialize)]
pub struct Prediction {
    /// The controller's sample time, s.
    pub ts: f64,
    /// First and last line, Hz, and their number.
    pub lines_hz: (f64, f64),
    pub lines: usize,
    /// Metrics per output/disturbance pair.
    pub pairs: Vec<PairMetrics>,
    /// The return-difference margin over the lines.
    pub margin: Margin,
    /// The generalised Nyquist count.
    pub nyquist: Nyquist,
    /// Closed loop stable by the Nyquist count (no pole outside the unit circle).
    pub stable: bool,
    /// The closed-loop FRF `T` (outputs x disturbances) on the lines.
    #[serde(skip)]
    pub closed: Frf,
    /// `sigma_min(I - L)` per line.
    #[serde(skip)]
    pub sigma_min: Vec<f64>,
}

/// Workspace and arithmetic of one line: `I - L` with `L = Gz K`, its determinant, smallest
/// singular value and `(I - L)^-1 G_d`.
struct LineLoop {
    p: usize,
    m: usize,
    r: usize,
    k: Vec<Complex64>,
}

impl LineLoop {
    fn new(p: usize, m: usize, r: usize) -> Self {
        LineLoop {
            p,
            m,
            r,
            k: vec![Complex64::default(); m * p],
        }
    }

    /// `(det(I - L), sigma_min(I - L))`, and `T = (I - L)^-1 gd` into `t` (`p x r`, row-major)
    /// when `gd` is given. `gz` is `p x m`, `self.k` holds `K` (`m x p`), both row-major.
    fn eval(
        &self,
        gz: &[Complex64],
        gd: Option<(&[Complex64], &mut [Complex64])>,
    ) -> (Complex64, f64) {
        let (p, m, r) = (self.p, self.m, self.r);
        let one = Complex64::new(1.0, 0.0);
        if p == 1 {
            let l: Complex64 = (0..m).map(|j| gz[j] * self.k[j]).sum();
            let f = one - l;
            if let Some((gd, t)) = gd {
                for c in 0..r {
                    t[c] = gd[c] / f;
                }
            }
            return (f, f.norm());
        }
        let rd = Mat::<Complex64>::from_fn(p, p, |i, c| {
            let l: Complex64 = (0..m).map(|j| gz[i * m + j] * self.k[j * p + c]).sum();
            if i == c {
                one - l
            } else {
                -l
            }
        });
        let det = rd.determinant();
        let sigma = rd
            .singular_values()
            .map(|s| s.into_iter().fold(f64::INFINITY, f64::min))
            .unwrap_or(f64::NAN);
        if let Some((gd, t)) = gd {
            use faer::linalg::solvers::Solve;
            let rhs = Mat::<Complex64>::from_fn(p, r, |i, c| gd[i * r + c]);
            let x = rd.partial_piv_lu().solve(&rhs);
            for i in 0..p {
                for c in 0..r {
                    t[i * r + c] = x[(i, c)];
                }
            }
        }
        (det, sigma)
    }
}

/// The loop predicted from the measured FRFs for `controller` (see the module documentation),
/// with `outside` for the Nyquist count beyond the lines.
pub fn predict(
    measured: &MeasuredLoop,
    controller: &LinearController,
    outside: Outside<'_>,
    settings: &PredictSettings,
) -> Result<Prediction, PredictError> {
    settings.check()?;
    let ch = &measured.channels;
    let (p, m, r) = (ch.outputs.len(), ch.actuators.len(), ch.disturbances.len());
    if controller.shape() != (m, p) {
        let (km, kp) = controller.shape();
        return Err(PredictError::ControllerShape {
            expected: format!("{m} x {p}"),
            found: format!("{km} x {kp}"),
        });
    }
    let ts = controller.ts();
    if (ts - measured.ts).abs() > 1e-12 * ts {
        return Err(PredictError::SampleTime {
            measured: measured.ts,
            controller: ts,
        });
    }
    let freqs = measured.freqs_hz();
    let n = freqs.len();
    let mut line = LineLoop::new(p, m, r);
    let mut det = Vec::with_capacity(n);
    let mut sigma_min = Vec::with_capacity(n);
    let mut t = vec![Complex64::default(); p * r];
    let mut closed = Vec::with_capacity(n);
    for (k, &z) in measured.z.iter().enumerate() {
        if !controller.response_into(z, &mut line.k) {
            return Err(PredictError::SingularLoop { freq_hz: freqs[k] });
        }
        let gz = &measured.gz[k * p * m..(k + 1) * p * m];
        let gd = &measured.gd[k * p * r..(k + 1) * p * r];
        let (f, s) = line.eval(gz, Some((gd, &mut t)));
        if f.norm_sqr() == 0.0 || !s.is_finite() {
            return Err(PredictError::SingularLoop { freq_hz: freqs[k] });
        }
        if let Some(_bad) = t.iter().find(|v| !v.is_finite()) {
            return Err(PredictError::NonFinite {
                what: "closed-loop FRF",
                freq_hz: freqs[k],
            });
        }
        det.push(f);
        sigma_min.push(s);
        closed.push(Mat::from_fn(p, r, |i, c| t[i * r + c]));
    }
    let margin = sigma_min
        .iter()
        .zip(freqs)
        .fold(None, |best: Option<Margin>, (&s, &f)| match best {
            Some(b) if b.sigma_min <= s => Some(b),
            _ => Some(Margin {
                sigma_min: s,
                freq_hz: f,
            }),
        })
        .expect("at least one line");
    let one = Complex64::new(1.0, 0.0);
    let (below, above) = match outside {
        Outside::Model(model) => {
            let (lo, hi) = extension_lines(freqs, ts);
            (
                model_loop(model, controller, &lo, &mut line)?,
                model_loop(model, controller, &hi, &mut line)?,
            )
        }
        Outside::NoLoop => (vec![(0.0, one)], vec![(0.5 / ts, one)]),
    };
    let measured_points = freqs.iter().copied().zip(det.iter().copied());
    let nyquist = Nyquist::count(
        below
            .iter()
            .copied()
            .chain(measured_points)
            .chain(above.iter().copied()),
        controller.unstable_poles(),
        matches!(outside, Outside::Model(_)),
    );
    let closed = Frf::new(
        freqs.to_vec(),
        ch.outputs.clone(),
        ch.disturbances.clone(),
        closed,
        None,
    )?;
    let pairs = metrics::pair_metrics(&measured.open, &closed, settings)?;
    Ok(Prediction {
        ts,
        lines_hz: (freqs[0], freqs[n - 1]),
        lines: n,
        pairs,
        margin,
        stable: nyquist.stable(),
        nyquist,
        closed,
        sigma_min,
    })
}

/// The lines of the measured spacing (the median step) from 0 Hz up to, not including, the
/// first line, and after the last line up to the Nyquist frequency (included).
fn extension_lines(freqs: &[f64], ts: f64) -> (Vec<f64>, Vec<f64>) {
    let nyquist = 0.5 / ts;
    let mut steps: Vec<f64> = freqs.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let df = steps
        .get(steps.len() / 2)
        .copied()
        .unwrap_or(nyquist / 1000.0)
        .max(nyquist * 1e-6);
    let first = freqs[0];
    let last = freqs[freqs.len() - 1];
    let below_count = (first / df).ceil() as usize;
    let below: Vec<f64> = (0..below_count)
        .map(|i| i as f64 * df)
        .filter(|&f| f < first)
        .collect();
    let above_count = ((nyquist - last) / df).floor() as usize;
    let mut above: Vec<f64> = (1..=above_count).map(|i| last + i as f64 * df).collect();
    if above.last().is_none_or(|&f| f < nyquist) && last < nyquist {
        above.push(nyquist);
    }
    (below, above)
}

/// `(f, det(I - G K))` of a discrete model `G` at the lines `freqs`.
fn model_loop(
    model: &StateSpace,
    controller: &LinearController,
    freqs: &[f64],
    line: &mut LineLoop,
) -> Result<Vec<(f64, Complex64)>, PredictError> {
    let (p, m) = (line.p, line.m);
    if model.noutputs() != p || model.ninputs() != m {
        return Err(PredictError::ControllerShape {
            expected: format!("a {p} x {m} model outside the lines"),
            found: format!("{} x {}", model.noutputs(), model.ninputs()),
        });
    }
    let ts = controller.ts();
    let g = PoleResidue::new(model)?;
    let mut gz = vec![Complex64::default(); p * m];
    freqs
        .iter()
        .map(|&f| {
            let z = Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * f * ts);
            if !(controller.response_into(z, &mut line.k) && g.eval_into(z, &mut gz)) {
                return Err(PredictError::SingularLoop { freq_hz: f });
            }
            Ok((f, line.eval(&gz, None).0))
        })
        .collect()
}

/// [`predict`] for the unconstrained repetitive MPC of a design, the design plant assumed
/// outside the lines.
pub fn predict_design(
    measured: &MeasuredLoop,
    design: &RepetitiveDesign,
    settings: &PredictSettings,
) -> Result<Prediction, PredictError> {
    let k = LinearController::repetitive_mpc(design)?;
    predict(measured, &k, Outside::Model(&design.plant.sys), settings)
}
