//! `avc c2d`: discretise a continuous model file.

use super::CmdResult;
use avc_ident::discretize::{c2d, Method};
use avc_ident::model_io::{read_model, write_model};
use std::path::PathBuf;

/// Discretise a continuous-time model (zero-order hold or Tustin).
///
/// Example: `avc c2d datasets/appendix_a/plant.json --ts 500e-6 --method zoh -o plant_d.json`
#[derive(clap::Args)]
pub struct Args {
    /// Continuous model JSON.
    model: PathBuf,
    /// Sample time in seconds.
    #[arg(long)]
    ts: f64,
    /// zoh (exact for piecewise-constant inputs) or tustin (bilinear).
    #[arg(long, default_value = "zoh")]
    method: Method,
    /// Output model JSON.
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(a: Args) -> CmdResult {
    let sys = read_model(&a.model)?;
    avc_ident::fsio::ensure_not_input(&a.out, &[&a.model])?;
    let d = c2d(&sys, a.ts, a.method).map_err(|e| format!("{}: {e}", a.model.display()))?;
    let desc = format!(
        "{:?} discretisation of {} at ts = {} s",
        a.method,
        a.model.display(),
        a.ts
    );
    write_model(&d, &a.out, Some(&desc))?;
    println!(
        "wrote {} ({} states, ts = {} s, {:?})",
        a.out.display(),
        d.nstates(),
        a.ts,
        a.method
    );
    Ok(())
}
