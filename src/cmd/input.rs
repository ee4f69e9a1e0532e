//! The input-file arguments shared by the commands that read measurements (`avc frf`,
//! `identify`, `analyze`, `convert`): the format, the CSV delimiter, how to read a MAT
//! numeric matrix, and the band of lines kept (`--fmin`/`--fmax`).

use avc_ident::band::Band;
use avc_ident::import::{channel_name, Delimiter, Format, RecordOptions};
use avc_ident::record::TimeRecord;

/// `--format`: the input format, by extension unless given.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct FormatArg {
    /// Input format: auto (by extension: .csv, .uff/.unv, .mat, .tdms), csv, uff, mat or tdms.
    #[arg(long, default_value = "auto")]
    pub format: Format,
}

/// `--delimiter`: the CSV field separator.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct CsvArg {
    /// CSV field separator: auto (detected from the header row), comma, tab or semicolon.
    /// Quoted fields are read either way; decimal commas are refused with a hint.
    #[arg(long, default_value = "auto")]
    pub delimiter: Delimiter,
}

impl CsvArg {
    /// The record reader's options: this delimiter and the MAT settings.
    pub fn record_options(&self, mat: &MatArgs) -> RecordOptions {
        RecordOptions {
            delimiter: self.delimiter,
            ..mat.options()
        }
    }
}

/// `--fmin`/`--fmax`: the band of lines a command uses (`avc frf`, `impact`, `identify`,
/// `predict`), checked once as a [`Band`] before any file is read.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct BandArgs {
    /// Lowest frequency of the band, Hz (default 0).
    #[arg(long)]
    pub fmin: Option<f64>,
    /// Highest frequency of the band, Hz (default: up to the last line).
    #[arg(long)]
    pub fmax: Option<f64>,
}

impl BandArgs {
    /// The band (an omitted `--fmax`: open above), or the one-line reason it is refused.
    pub fn band(&self) -> Result<Band, String> {
        Band::from_limits(self.fmin, self.fmax).map_err(|e| format!("--fmin/--fmax: {e}"))
    }
}

/// How a time record is made of a MAT file (ignored for CSV and UFF).
#[derive(clap::Args, Clone, Debug)]
pub struct MatArgs {
    /// MAT: the variable to read (default: the only dSPACE struct or 2-D numeric matrix);
    /// TDMS: the group whose channels make the record (default: every numeric channel).
    #[arg(long)]
    pub variable: Option<String>,
    /// MAT numeric matrix: 1-based column holding the time in seconds.
    #[arg(long)]
    pub time_column: Option<usize>,
    /// MAT numeric matrix without a time column, TDMS without `wf_increment`: the sample
    /// rate in Hz.
    #[arg(long)]
    pub fs: Option<f64>,
}

impl MatArgs {
    /// The reader's options.
    pub fn options(&self) -> RecordOptions {
        RecordOptions {
            variable: self.variable.clone(),
            time_column: self.time_column,
            fs_hz: self.fs,
            ..RecordOptions::default()
        }
    }
}

/// The record's names for channels given on the command line: a name as it is, and a TDMS
/// `group/channel` as the record names it (`group_channel` when two groups share the channel
/// name, else `channel`; `avc_ident::tdms::record_from_tdms`).
pub fn record_channels(rec: &TimeRecord, wanted: &[String]) -> Vec<String> {
    let has = |n: &str| rec.names().iter().any(|r| r == n);
    wanted
        .iter()
        .map(|w| match w.rsplit_once('/') {
            Some((_, channel)) if !has(w) => {
                let joined = channel_name(w);
                if has(&joined) {
                    joined
                } else {
                    channel_name(channel)
                }
            }
            _ => w.clone(),
        })
        .collect()
}
