//! The end-to-end tests of the `avc` command line, one module per subcommand or subject, in
//! one test binary; `common` holds what they share.

mod analyze;
#[path = "../common/mod.rs"]
mod common;
mod completions;
mod dialects;
mod frf;
mod identify;
mod impact;
mod import;
mod lpm_refine;
mod malformed_inputs;
mod mat_out;
mod mat_v73;
mod models;
mod paper_current;
mod predict;
mod report;
mod rig;
mod simulate;
mod tdms;
mod tune;
