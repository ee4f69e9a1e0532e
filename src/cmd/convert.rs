//! `avc convert`: FRFs and time records between CSV, UFF58 (ASCII or binary) and MAT v5 (FRFs
//! written, records read), and a design JSON to MAT v5 for Simulink/dSPACE.

use super::input::{CsvArg, FormatArg, MatArgs};
use super::CmdResult;
use avc_control::design_file::read_design;
use avc_control::design_mat::design_to_mat;
use avc_ident::fsio::ensure_not_input;
use avc_ident::import::{read_data, resolve, write_data, Data, Format};
use avc_ident::mat::write_mat;
use avc_ident::uff::Encoding;
use std::path::PathBuf;

/// Convert an FRF or a time record between CSV, UFF dataset 58 and MAT v5, or a design to MAT.
///
/// The formats follow the extensions (.csv, .uff/.unv, .mat, .json) unless given. An FRF
/// written as MAT holds `freq_hz` (n x 1), `H` (n x p x m complex), `coherence` and `std`
/// (n x p x m, when known), `outputs` and `inputs` (cell arrays of names). A design JSON
/// (`avc design`) becomes the unconstrained controller K(z) as `A`, `B`, `C`, `D`, `ts`
/// (`u = K y`), `y_names`, `u_names`, and the MPC's `Kmpc`, `Kf`, `A_aug`, `B_aug`, `C_aug`,
/// `gamma`, `Omega`, `Psi`, `Lb0`, `umax`, `rate`, `Nc`, `Mu`, `F`, `M`, `drc_gain`.
/// Examples: `avc convert plant_frf.csv plant_frf.uff --binary`,
/// `avc convert run.mat run.csv --fs 1024`, `avc convert plant_frf.csv plant_frf.mat`,
/// `avc convert design.json controller.mat`.
#[derive(clap::Args)]
pub struct Args {
    /// Input file (.csv, .uff, .unv, .mat; .json: a design).
    input: PathBuf,
    /// Output file (.csv, .uff, .unv, .mat).
    output: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    csv: CsvArg,
    /// Output format: auto, csv, uff, mat.
    #[arg(long, default_value = "auto")]
    to: Format,
    /// Write UFF as binary 58b (little-endian doubles) instead of ASCII.
    #[arg(long)]
    binary: bool,
    #[command(flatten)]
    mat: MatArgs,
}

pub fn run(a: Args) -> CmdResult {
    let is_json = a
        .input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_json {
        return design(&a);
    }
    let data = read_data(&a.input, a.format.format, &a.csv.record_options(&a.mat))?;
    let encoding = if a.binary {
        Encoding::Binary
    } else {
        Encoding::Ascii
    };
    write_data(&data, &a.output, a.to, encoding, &[&a.input])?;
    match &data {
        Data::Frf(f) => println!(
            "wrote {}: FRF, {} outputs x {} inputs, {} lines",
            a.output.display(),
            f.noutputs(),
            f.ninputs(),
            f.nfreqs()
        ),
        Data::Record(r) => println!(
            "wrote {}: time record, {} channels ({}), {} samples at {} Hz",
            a.output.display(),
            r.names().len(),
            r.names().join(", "),
            r.len(),
            r.fs_hz()
        ),
    }
    Ok(())
}

/// A design JSON to MAT v5 (the output must be `.mat`).
fn design(a: &Args) -> CmdResult {
    ensure_not_input(&a.output, &[&a.input])?;
    if resolve(&a.output, a.to)? != Format::Mat {
        return Err(format!(
            "{}: a design is written as MAT (.mat or --to mat)",
            a.output.display()
        )
        .into());
    }
    let d = read_design(&a.input)?;
    let mat = design_to_mat(&d)?;
    write_mat(&a.output, &mat).map_err(|e| format!("{}: {e}", a.output.display()))?;
    let dims = |name: &str| mat.get(name).map_or(vec![], |v| v.dims().to_vec());
    let (a_dims, b_dims, c_dims) = (dims("A"), dims("B"), dims("C"));
    println!(
        "wrote {}: controller K(z), {} states, {} measured outputs -> {} commands, ts {} s; MPC gain, observer and constraints",
        a.output.display(),
        a_dims[0],
        b_dims[1],
        c_dims[0],
        d.config.ts
    );
    Ok(())
}
