//! `avc-analysis`: experiments on the virtual rig or on recorded runs, evaluation and figures.

pub mod figures;
pub mod signals;
pub mod sim;
pub mod evaluate;
pub mod runs;
//!
//! - [`rig`]: the virtual smart-beam rig (truth model, hardware, measurement experiments).

pub mod rig;
