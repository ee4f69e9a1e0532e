//! `avc-analysis`: experiments on the virtual rig or on recorded runs, evaluation and figures.
//!
//! - [`rig`]: the virtual smart-beam rig (truth model, hardware, measurement experiments);
//! - [`signals`]: seeded excitation signals (pulse train, chirps, band-limited noise);
//! - [`sim`]: the closed-loop simulator (plant, controller, noise, actuator limit);
//! - [`runs`]: the runs directory (manifest + one time record per controller);
//! - [`evaluate`]: attenuation per mode, RMS ratios, saturation, observer error;
//! - [`experiments`]: the paper's scenarios and baselines on the virtual rig -> runs;
//! - [`predict`]: the closed loop predicted from measured FRFs, and exactly on the truth model;
//! - [`tune`]: the design searched from measured FRFs (`avc tune`);
//! - [`robustness`]: the designs on the truth with shifted modes and scaled damping (`avc robustness`);
//! - [`figures`]: paper-style figure primitives (PNG + SVG, embedded font);
//! - [`report`]: the figures of a runs directory and of a RESULTS.json (`avc report`);
//! - [`paper`]: the whole study of the paper in one call (`avc paper`).

pub mod evaluate;
pub mod experiments;
pub mod figures;
pub mod paper;
pub mod predict;
pub mod report;
pub mod rig;
pub mod robustness;
pub mod runs;
pub mod signals;
pub mod sim;
pub mod tune;
