//! `avc convert`: FRFs and time records between CSV, UFF58 (ASCII or binary) and from MAT.

use super::input::{CsvArg, FormatArg, MatArgs};
use super::CmdResult;
use avc_ident::import::{read_data, write_data, Data, Format};
use avc_ident::uff::Encoding;
use std::path::PathBuf;

/// Convert an FRF or a time record between CSV and UFF dataset 58 (and read MAT recordings).
///
/// The formats follow the extensions (.csv, .uff/.unv, .mat) unless given.
/// Examples: `avc convert plant_frf.csv plant_frf.uff --binary`,
/// `avc convert run.mat run.csv --fs 1024`.
#[derive(clap::Args)]
pub struct Args {
    /// Input file (.csv, .uff, .unv, .mat).
    input: PathBuf,
    /// Output file (.csv, .uff, .unv).
    output: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    csv: CsvArg,
    /// Output format: auto, csv, uff.
    #[arg(long, default_value = "auto")]
    to: Format,
    /// Write UFF as binary 58b (little-endian doubles) instead of ASCII.
    #[arg(long)]
    binary: bool,
    #[command(flatten)]
    mat: MatArgs,
}

pub fn run(a: Args) -> CmdResult {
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
