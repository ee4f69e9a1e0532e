//! `avc-analysis`: experiments on the virtual rig or on recorded runs, evaluation and figures.
//!
//! - [`rig`]: the virtual smart-beam rig (truth model, hardware, measurement experiments).

pub mod rig;
