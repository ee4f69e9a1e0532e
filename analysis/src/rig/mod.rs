//! The virtual smart-beam rig: a physical model of the paper's test bench (Oveisi et al., section 3).
//!
//! - [`config`]: the TOML configuration with the bench's defaults and named errors;
//! - [`beam`]: the analytic Euler–Bernoulli cantilever modes (cancellation-free form);
//! - [`patches`]: piezo patches (added stiffness and mass, bending-moment actuation);
//! - [`chain`]: the signal chain around the structure (amplifier, decoder, anti-aliasing);
//! - [`channels`]: the channel names of the truth model (shared by `chain` and `truth`);
//! - [`ritz`]: the modes of the beam with patches and shaker attachment (Rayleigh–Ritz);
//! - [`truth`]: the continuous truth model as a `StateSpace` (inputs patches + shaker, outputs
//!   LDV, force, acceleration);
//! - [`sampled`]: the truth as the controller's DAQ sees it at the control period (hold, delays,
//!   aliasing);
//! - [`excitation`]: periodic band-limited random signals and random-phase multisines;
//! - [`response`]: exact samples of a system's steady-state response to them;
//! - [`hardware`]: converters, sensors, noise;
//! - [`measure`]: FRF experiments like the paper's (record + Welch H1) or with multisines, by an
//!   analyser or at the control rate;
//! - [`dataset`]: the embedded `datasets/rig/` files.
//!
//! # Calibration of the defaults
//!
//! The bare 440 x 40 x 3 mm aluminium cantilever has 12.75 / 79.88 / 223.65 / 438.27 / 724.50 Hz,
//! 21 % below the paper's first mode and 3.6 % / 6.7 % above the next two (Appendix A plant:
//! 16.08 / 77.13 / 209.61 Hz). Two physical additions explain the difference: the patches (stiffer
//! and heavier than the beam strip they cover) and the shaker attachment near the tip (rubber band
//! as a spring to ground, force sensor and accelerometer as a point mass). Four effective parameters,
//! the patch laminate's modulus and density (thickness 0.8 mm and width 35 mm fixed at the
//! P-876.A15's outline) and the band stiffness and sensor mass, were fitted (Rayleigh–Ritz, 40
//! basis modes, numpy least squares) to the plant's three frequencies and rounded:
//!
//! | parameter | value |
//! |---|---|
//! | patch laminate E, rho | 35.1 GPa, 7740 kg/m^3 (adds 51 % EI and 67 % mass per length over the 61 mm spans) |
//! | band stiffness | 111 N/m at x = 430 mm |
//! | sensor mass | 2.69 g at x = 430 mm |
//!
//! The resulting first five modes, beside the paper (the test `calibrated_rig_resembles_the_paper_bench`):
//!
//! | mode | rig (Hz) | paper plant (Appendix A) | paper disturbance model S |
//! |---|---|---|---|
//! | 1 | 16.07 | 16.08 | 16.53 |
//! | 2 | 77.14 | 77.13 | 77.17 |
//! | 3 | 209.6 | 209.61 | 210.09 |
//! | 4 | 416.5 | — | 413.81 |
//! | 5 | 688.2 | — | 681.19 |
//!
//! The frequencies are those of the 40-mode Ritz basis the fit used (the default `modes.basis`). The
//! Ritz estimate converges from above about as 1/basis, because the curvature jumps at the patch
//! ends are outside the span of the cantilever modes: 80 / 160 / 240 basis modes lower mode 1 by
//! 0.06 / 0.09 / 0.11 % and mode 3 by 0.04 / 0.07 / 0.08 %; the default is calibrated as it stands.
//!
//! Modes 4 and 5 are predictions (0.6 % and 1.0 % above S). Damping defaults to Appendix A's
//! identified ratios for modes 1–3 (0.73 %, 0.35 %, 0.94 %) and 0.5 % above. The patch coupling
//! k_p = 5.86e-4 N m per patch volt, with the amplifier gain 100, makes piezo -> LDV gains at the first
//! two resonances of the order of Appendix A's (within a factor 2). The fit is a hypothesis about the
//! bench, not a measurement: `structure = "ideal"` gives the bare cantilever for analytic checks.

pub mod beam;
pub mod chain;
pub mod channels;
pub mod config;
pub mod dataset;
pub mod excitation;
pub mod hardware;
pub mod measure;
pub mod patches;
pub mod response;
pub mod ritz;
pub mod sampled;
pub mod truth;
