//! The paper's four experiments (Section 4) as disturbance signals for the shaker.
//!
//! | scenario | shaker force | length | paper |
//! |---|---|---|---|
//! | `pulse` | pulse train, period 5 s, 50 % duty, from 0.5 s | 10 s (two periods) | Figs 6–8 |
//! | `chirp` | linear chirp 1–250 Hz | 20 s | Figs 9–11 |
//! | `random` | band-limited Gaussian noise 0–800 Hz, seed [`RANDOM_SEED`] | 20 Welch averages of [`paper_random_welch`] (58.7 s at 2 kHz) | Figs 12–14 |
//! | `saturation` | linear chirp 6–25 Hz | 10 s | Figs 15–16 |
//!
//! **Amplitudes.** They are set relative to the *cancelling force* `F_c` of the rig: the shaker
//! amplitude at which cancelling the disturbance at the LDV takes the whole actuator limit. At a
//! frequency `f`, the cheapest input (in the max-norm) cancelling a unit shaker force at the
//! single output has `|u_i| = |G_yd(f)| / sum_i |G_yu_i(f)|` on every actuator (phases aligned),
//! so `F_c(f) = u_max sum_i |G_yu_i(f)| / |G_yd(f)|`, from the truth model. The nominal scenarios
//! use a fraction of `F_c` at the first mode (they stay in the linear range); the saturation
//! scenario uses [`SATURATION_OVERLOAD`] times the smallest `F_c` over its 6–25 Hz band, so any
//! controller that tries to cancel it needs more than the limit.

use crate::signals::{BandNoise, Chirp, PulseTrain, SampleGrid, SignalError, Sweep};
use avc_ident::band::Band;
use avc_ident::spectral::{Detrend, Overlap, WelchConfig};
use avc_ident::window::Window;

/// Seed of the random scenario's shaker noise.
pub const RANDOM_SEED: u64 = 7;
/// Seed of the simulator's sensor and actuator noise (every scenario).
pub const NOISE_SEED: u64 = 11;
/// Line spacing of the paper's FRF measurements (6400 lines over 800 Hz), Hz.
pub const PAPER_DF_HZ: f64 = 0.125;
/// Averages of the paper's closed-loop FRF measurement.
pub const PAPER_AVERAGES: usize = 20;
/// Pulse amplitude as a fraction of the cancelling force at the first mode.
pub const PULSE_FRACTION: f64 = 0.1;
/// Chirp amplitude as a fraction of the cancelling force at the first mode.
pub const CHIRP_FRACTION: f64 = 0.03;
/// Random-noise RMS as a fraction of the cancelling force at the first mode.
pub const RANDOM_FRACTION: f64 = 0.05;
/// Saturation chirp amplitude over the smallest cancelling force in its band.
pub const SATURATION_OVERLOAD: f64 = 2.0;

/// The paper's closed-loop FRF plan at sample rate `fs_hz`: Hann (periodic), segments of
/// `round(fs / 0.125 Hz)` samples (0.125 Hz lines, 6400 of them to 800 Hz), 66.67 % overlap
/// (`round(2 n / 3)` samples), segment mean removed.
pub fn paper_random_welch(fs_hz: f64) -> WelchConfig {
    WelchConfig {
        nperseg: (fs_hz / PAPER_DF_HZ).round() as usize,
        overlap: Overlap::Fraction(2.0 / 3.0),
        window: Window::Hann,
        detrend: Detrend::Constant,
    }
}

/// Samples of `averages` Welch segments of `config` (`n + (K - 1)(n - noverlap)`).
pub fn welch_record_len(config: &WelchConfig, averages: usize) -> usize {
    let n = config.nperseg;
    let noverlap = config.noverlap().unwrap_or(0);
    n + averages.saturating_sub(1) * (n - noverlap)
}

/// One of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Scenario {
    /// Pulse train (Figs 6–8).
    Pulse,
    /// Chirp 1–250 Hz (Figs 9–11).
    Chirp,
    /// Random 0–800 Hz, the closed-loop FRF measurement (Figs 12–14).
    Random,
    /// Chirp 6–25 Hz past the actuator limit (Figs 15–16).
    Saturation,
}

impl Scenario {
    /// Every scenario, in the paper's order.
    pub const ALL: [Scenario; 4] = [
        Scenario::Pulse,
        Scenario::Chirp,
        Scenario::Random,
        Scenario::Saturation,
    ];

    /// The name used on the command line and in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Pulse => "pulse",
            Scenario::Chirp => "chirp",
            Scenario::Random => "random",
            Scenario::Saturation => "saturation",
        }
    }

    /// The frequency band the scenario excites (for the pulse: up to the Nyquist frequency;
    /// open above when `fs_hz` is not a positive number).
    pub fn band_hz(self, fs_hz: f64) -> Band {
        match self {
            Scenario::Pulse => Band::new(0.0, 0.5 * fs_hz).unwrap_or(Band::ALL),
            Scenario::Chirp => Band::constant(1.0, 250.0),
            Scenario::Random => Band::constant(0.0, 800.0),
            Scenario::Saturation => Band::constant(6.0, 25.0),
        }
    }

    /// Length of the run in seconds at sample rate `fs_hz` (the random one: 20 paper averages).
    pub fn duration_s(self, fs_hz: f64) -> f64 {
        match self {
            Scenario::Pulse => 10.0,
            Scenario::Chirp => 20.0,
            Scenario::Random => {
                welch_record_len(&paper_random_welch(fs_hz), PAPER_AVERAGES) as f64 / fs_hz
            }
            Scenario::Saturation => 10.0,
        }
    }

    /// The sweep of a swept scenario (`chirp`, `saturation`: linear over its band, sweeping
    /// over the whole run) with peak `amplitude`; `None` for the others.
    pub fn chirp(self, fs_hz: f64, amplitude: f64) -> Option<Chirp> {
        let band = self.band_hz(fs_hz);
        matches!(self, Scenario::Chirp | Scenario::Saturation).then_some(Chirp {
            f0: band.lo_hz(),
            f1: band.hi_hz(),
            amplitude,
            sweep: Sweep::Linear,
        })
    }

    /// The shaker force (N) on `grid`, with amplitude `amplitude` (peak for the pulse and the
    /// chirps, RMS for the noise).
    pub fn disturbance(self, grid: &SampleGrid, amplitude: f64) -> Result<Vec<f64>, SignalError> {
        if let Some(chirp) = self.chirp(grid.fs(), amplitude) {
            return chirp.sample(grid);
        }
        let band = self.band_hz(grid.fs());
        if self == Scenario::Pulse {
            PulseTrain {
                period: 5.0,
                duty: 0.5,
                amplitude,
                delay: 0.5,
            }
            .sample(grid)
        } else {
            BandNoise {
                f0: band.lo_hz(),
                f1: band.hi_hz(),
                rms: amplitude,
                seed: RANDOM_SEED,
            }
            .sample(grid)
        }
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown scenario name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scenario `{0}` (expected pulse, chirp, random or saturation)")]
pub struct UnknownScenario(pub String);

impl std::str::FromStr for Scenario {
    type Err = UnknownScenario;
    fn from_str(s: &str) -> Result<Self, UnknownScenario> {
        Scenario::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| UnknownScenario(s.to_string()))
    }
}

/// A controller of the comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// No control (the reference run, `open`).
    Open,
    /// The repetitive MPC alone (the design with DRC switched off).
    Mpc,
    /// The repetitive MPC with the RLS disturbance feed-forward (paper section 2.6).
    MpcDrc,
    /// The tuned per-channel PID baseline.
    Pid,
    /// The clipped LQG baseline.
    Lqg,
    /// The repetitive MPC (no DRC) with the paper's saturation handling (first move
    /// constrained, nothing else; `control::mpc::rollout::SaturationHandling::Paper`), to show
    /// the limit cycle the default rollout fallback removes.
    MpcPaper,
}

impl ControllerKind {
    /// Every controller, in the paper's order.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Open,
        ControllerKind::Mpc,
        ControllerKind::MpcDrc,
        ControllerKind::Pid,
        ControllerKind::Lqg,
        ControllerKind::MpcPaper,
    ];

    /// The run name (`open`, `mpc`, `mpc-drc`, `pid`, `lqg`, `mpc-paper`).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Open => "open",
            ControllerKind::Mpc => "mpc",
            ControllerKind::MpcDrc => "mpc-drc",
            ControllerKind::Pid => "pid",
            ControllerKind::Lqg => "lqg",
            ControllerKind::MpcPaper => "mpc-paper",
        }
    }

    /// The name in figure legends (`open loop`, `MPC`, `MPC+DRC`, `PID`, `LQG (clipped)`,
    /// `MPC (paper's saturation handling)`).
    pub fn label(self) -> &'static str {
        match self {
            ControllerKind::Open => "open loop",
            ControllerKind::Mpc => "MPC",
            ControllerKind::MpcDrc => "MPC+DRC",
            ControllerKind::Pid => "PID",
            ControllerKind::Lqg => "LQG (clipped)",
            ControllerKind::MpcPaper => "MPC (paper's saturation handling)",
        }
    }

    /// The run names of `kinds`.
    pub fn names(kinds: &[ControllerKind]) -> Vec<&'static str> {
        kinds.iter().map(|k| k.name()).collect()
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown controller name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown controller `{0}` (expected open, mpc, mpc-drc, pid, lqg or mpc-paper)")]
pub struct UnknownController(pub String);

impl std::str::FromStr for ControllerKind {
    type Err = UnknownController;
    fn from_str(s: &str) -> Result<Self, UnknownController> {
        ControllerKind::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| UnknownController(s.to_string()))
    }
}
