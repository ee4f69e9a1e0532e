//! FRFs and time records from any supported file: CSV (ARCHITECTURE.md formats), NI TDMS
//! (`.tdms`, time records), UFF dataset 58
//! (`.uff`, `.unv`; ASCII or binary) and MATLAB MAT v5 (`.mat`: time records, and FRFs in the
//! layout of [`mat::frf_to_mat`]), chosen by extension ([`Format::Auto`]) or explicitly; and the
//! matching writers for CSV, UFF and (FRFs) MAT v5.
//! Every output goes through [`crate::fsio::write_atomic`] and never replaces an input.

use crate::frf::{self, Frf, FrfFileError};
use crate::fsio::WriteError;
use crate::mat::{self, MatError, MatWriteError};
pub use crate::names::{channel_name, unique_names};
use crate::record::{self, RecordFileError, TimeRecord};
pub use crate::table::Delimiter;
use crate::tdms::{self, TdmsError};
use crate::uff::{self, Encoding, Precision, UffError};
use std::path::{Path, PathBuf};

/// A file format, or `Auto` to choose by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Auto,
    Csv,
    Uff,
    Mat,
    Tdms,
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(Format::Auto),
            "csv" => Ok(Format::Csv),
            "uff" | "unv" => Ok(Format::Uff),
            "mat" => Ok(Format::Mat),
            "tdms" => Ok(Format::Tdms),
            _ => Err(format!("unknown format `{s}` (auto, csv, uff, mat, tdms)")),
        }
    }
}

/// How to read a time record: the CSV delimiter, and how to make a record of a MAT numeric
/// matrix (ignored for other files).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecordOptions {
    /// CSV: the field separator, detected from the header row by default.
    pub delimiter: Delimiter,
    /// MAT: the variable to read, by default the only dSPACE struct or 2-D numeric matrix;
    /// TDMS: the group to read, by default every numeric channel.
    pub variable: Option<String>,
    /// 1-based column holding the time in seconds.
    pub time_column: Option<usize>,
    /// Sample rate in Hz when there is no time column (MAT) or no `wf_increment` (TDMS).
    pub fs_hz: Option<f64>,
}

/// What went wrong importing or exporting; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error(transparent)]
    Frf(#[from] FrfFileError),
    #[error(transparent)]
    Record(#[from] RecordFileError),
    #[error(transparent)]
    Uff(#[from] UffError),
    #[error(transparent)]
    Mat(#[from] MatError),
    #[error(transparent)]
    Tdms(#[from] TdmsError),
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("{path}: {source}")]
    MatWrite {
        path: PathBuf,
        #[source]
        source: MatWriteError,
    },
    /// The file was read but does not hold what was asked for.
    #[error("{path}: {msg}")]
    Content { path: PathBuf, msg: String },
    #[error("{path}: cannot tell the format from the extension (.csv, .uff, .unv, .mat, .tdms); give it explicitly")]
    UnknownExtension { path: PathBuf },
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// `format`, or the one the extension of `path` names.
pub fn resolve(path: &Path, format: Format) -> Result<Format, ImportError> {
    if format != Format::Auto {
        return Ok(format);
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("csv") => Ok(Format::Csv),
        Some("uff") | Some("unv") => Ok(Format::Uff),
        Some("mat") => Ok(Format::Mat),
        Some("tdms") => Ok(Format::Tdms),
        _ => Err(ImportError::UnknownExtension {
            path: path.to_path_buf(),
        }),
    }
}

/// What a file holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    Frf(Frf),
    Record(TimeRecord),
}

fn content(path: &Path) -> impl Fn(String) -> ImportError + '_ {
    move |msg| ImportError::Content {
        path: path.to_path_buf(),
        msg,
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, ImportError> {
    std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The text of a CSV file, refused with the byte offset when it is not UTF-8.
fn read_text(path: &Path) -> Result<String, ImportError> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        content(path)(format!(
            "not UTF-8 text (byte {}); save the CSV as UTF-8",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Read an FRF (CSV with fields separated by `delimiter`, or UFF).
pub fn read_frf(path: &Path, format: Format, delimiter: Delimiter) -> Result<Frf, ImportError> {
    match resolve(path, format)? {
        Format::Csv => Ok(frf::parse_frf_with(&read_text(path)?, path, delimiter)?),
        Format::Uff => {
            let f = uff::read_uff(path)?;
            uff::frf_from_records(&f.records).map_err(content(path))
        }
        Format::Tdms => Err(content(path)(
            "a TDMS file holds time records; FRFs are read from CSV, UFF or MAT".into(),
        )),
        _ => {
            let f = mat::read_mat(path)?;
            if !mat::holds_frf(&f) {
                return Err(content(path)(
                    "no FRF in this MAT file (variables `freq_hz` and `H` expected; time records are read by `avc frf`)".into(),
                ));
            }
            mat::frf_from_mat(&f).map_err(content(path))
        }
    }
}

/// Read a time record (CSV, UFF, TDMS or MAT with `opts`).
pub fn read_record(
    path: &Path,
    format: Format,
    opts: &RecordOptions,
) -> Result<TimeRecord, ImportError> {
    match resolve(path, format)? {
        Format::Csv => Ok(record::parse_record_with(
            &read_text(path)?,
            path,
            opts.delimiter,
        )?),
        Format::Uff => {
            let f = uff::read_uff(path)?;
            uff::record_from_records(&f.records).map_err(content(path))
        }
        Format::Tdms => {
            let f = tdms::read_tdms(path)?;
            tdms::record_from_tdms(&f, opts).map_err(content(path))
        }
        _ => {
            let f = mat::read_mat(path)?;
            mat::record_from_mat(&f, opts).map_err(content(path))
        }
    }
}

/// [`read_record`] for a record with gaps (a recorded lab run, a faulted simulation): `NaN`
/// samples of a CSV record are missing ones ([`record::read_record_with_gaps`]); UFF and MAT
/// records must be complete.
pub fn read_record_with_gaps(
    path: &Path,
    format: Format,
    opts: &RecordOptions,
) -> Result<TimeRecord, ImportError> {
    match resolve(path, format)? {
        Format::Csv => Ok(record::parse_record_with_gaps(
            &read_text(path)?,
            path,
            opts.delimiter,
        )?),
        _ => read_record(path, format, opts),
    }
}

/// Read whatever the file holds: an FRF (CSV with `freq_hz`, UFF with FRF records) or a time
/// record (CSV with `time_s`/`k`, UFF time responses, MAT).
pub fn read_data(path: &Path, format: Format, opts: &RecordOptions) -> Result<Data, ImportError> {
    match resolve(path, format)? {
        Format::Csv => {
            let text = read_text(path)?;
            let is_frf = crate::table::Table::parse_with(&text, opts.delimiter)
                .map(|t| t.header[0] == "freq_hz")
                .unwrap_or(false);
            if is_frf {
                Ok(Data::Frf(frf::parse_frf_with(&text, path, opts.delimiter)?))
            } else {
                Ok(Data::Record(record::parse_record_with(
                    &text,
                    path,
                    opts.delimiter,
                )?))
            }
        }
        Format::Uff => {
            let f = uff::read_uff(path)?;
            let has = |t| f.records.iter().any(|r| r.function == t);
            if has(uff::FunctionType::Frf) {
                uff::frf_from_records(&f.records)
                    .map(Data::Frf)
                    .map_err(content(path))
            } else if has(uff::FunctionType::Time) {
                uff::record_from_records(&f.records)
                    .map(Data::Record)
                    .map_err(content(path))
            } else {
                let codes: Vec<String> = f
                    .records
                    .iter()
                    .map(|r| r.function.code().to_string())
                    .collect();
                Err(content(path)(format!(
                    "neither an FRF (function type 4) nor a time response (type 1) among the datasets 58 (function types: {})",
                    codes.join(", ")
                )))
            }
        }
        Format::Tdms => read_record(path, Format::Tdms, opts).map(Data::Record),
        _ => {
            let f = mat::read_mat(path)?;
            if mat::holds_frf(&f) {
                mat::frf_from_mat(&f).map(Data::Frf)
            } else {
                mat::record_from_mat(&f, opts).map(Data::Record)
            }
            .map_err(content(path))
        }
    }
}

/// Write `data` to `path` as CSV, UFF (by `format` or extension; `encoding` for UFF, double
/// precision) or, for an FRF, MAT v5 ([`mat::frf_to_mat`]), refusing to replace any of `inputs`.
pub fn write_data(
    data: &Data,
    path: &Path,
    format: Format,
    encoding: Encoding,
    inputs: &[&Path],
) -> Result<(), ImportError> {
    crate::fsio::ensure_not_input(path, inputs)?;
    match (resolve(path, format)?, data) {
        (Format::Csv, Data::Frf(f)) => Ok(frf::write_frf(f, path, &[])?),
        (Format::Csv, Data::Record(r)) => Ok(record::write_record(r, path, &[])?),
        (Format::Uff, d) => {
            let records = match d {
                Data::Frf(f) => uff::frf_to_records(f, Precision::Double),
                Data::Record(r) => uff::record_to_records(r, Precision::Double),
            };
            Ok(uff::write_uff(path, &records, encoding)?)
        }
        (Format::Tdms, _) => Err(content(path)(
            "TDMS files are read, not written (write CSV, UFF or MAT)".into(),
        )),
        // MAT (resolve gives no `Auto`).
        (_, Data::Frf(f)) => {
            mat::write_mat(path, &mat::frf_to_mat(f)).map_err(|source| ImportError::MatWrite {
                path: path.to_path_buf(),
                source,
            })
        }
        (_, Data::Record(_)) => Err(content(path)(
            "time records are written as CSV or UFF; MAT files are written for FRFs".into(),
        )),
    }
}
