//! One module per subcommand; each exposes `Args` (clap) and `run(Args) -> CmdResult`.

pub mod analyze;
pub mod c2d;
pub mod completions;
pub mod convert;
pub mod design;
pub mod frf;
pub mod identify;
pub mod impact;
pub mod input;
pub mod inspect;
mod inspect_data;
pub mod paper;
pub mod predict;
pub mod report;
pub mod rig;
pub mod robustness;
pub mod simulate;
pub mod tune;

/// Every subcommand returns this; `main` prints the error on one line and exits 2.
pub type CmdResult = Result<(), Box<dyn std::error::Error>>;
