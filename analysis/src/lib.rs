//! `avc-analysis`: experiments on the virtual rig or on recorded runs, evaluation and figures.
pub mod evaluate;
pub mod runs;
