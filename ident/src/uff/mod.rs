//! Universal File Format (UFF) dataset 58, "function at nodal DOF", in its ASCII (58) and
//! binary (58b) forms — the export format of Bruel & Kjaer PULSE, Simcenter Testlab, LMS and
//! most modal-analysis software.
//!
//! A UFF file is a sequence of blocks, each framed by lines holding `-1` (right-aligned in six
//! columns). The line after the opening `-1` names the dataset (`58`, `58b`, `151`, `164`, ...);
//! datasets other than 58 are skipped and listed in [`UffFile::skipped`].
//!
//! Dataset 58 is eleven header records and a data record (record numbers as in the I-DEAS
//! specification):
//! - records 1–5: free ID lines (description, name, date, ...);
//! - record 6: function type, function ID, version, load case, and the response and reference
//!   DOF (10-character entity name, node, direction code);
//! - record 7: ordinate data type (2/4 = real single/double, 5/6 = complex single/double),
//!   number of points, abscissa spacing (1 even, 0 uneven), abscissa minimum and increment, z value;
//! - records 8–11: data characteristics of the abscissa, ordinate numerator, ordinate
//!   denominator and z axis (specific data type, unit exponents, axis label, units label);
//! - record 12: the values. ASCII: `6E13.5` for single precision, `4E20.12` for double
//!   (uneven double: `2(E13.5,E20.12)`, uneven complex double: `E13.5,2E20.12`), with the abscissa
//!   value before each ordinate when the spacing is uneven. Binary (58b): the same sequence as raw
//!   IEEE 754 numbers of the ordinate precision, in the byte order the 58b header line declares.
//!
//! The 58b header line is `58b`, byte order (1 little-, 2 big-endian), floating-point format
//! (2 = IEEE 754; the VAX and IBM formats are refused), number of ASCII header lines (11) and
//! number of data bytes. Tolerated quirks of real files: CR/LF line ends, a CR/LF between the
//! binary data and the closing `-1`, Fortran `D` exponents and fields glued without a blank
//! (`-1.0E+00-2.0E+00`), and a byte count that disagrees with the point count and data type
//! (the count and type are trusted; the closing `-1` may then follow either length).
//!
//! Declared sizes are checked against the bytes that remain before anything is allocated, so a
//! huge or truncated file is refused instead of exhausting memory.

mod ascii;
mod binary;
mod convert;
mod write;

pub use convert::{frf_from_records, frf_to_records, record_from_records, record_to_records};
pub use write::{uff_bytes, write_uff, Encoding};

use num_complex::Complex64;
use std::path::{Path, PathBuf};

/// What went wrong reading or writing a UFF file; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum UffError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A header field that cannot be read.
    #[error("{path}:{line}: dataset 58 record {record}, field `{field}`: {msg}")]
    Field {
        path: PathBuf,
        line: usize,
        record: usize,
        field: &'static str,
        msg: String,
    },
    /// A value in the data record that is not a number, or too many/few values.
    #[error("{path}:{line}: dataset 58 data: {msg}")]
    Data {
        path: PathBuf,
        line: usize,
        msg: String,
    },
    /// The file ends before what its headers declare.
    #[error("{path}: byte {offset}: truncated: {what} needs {needed} bytes, {available} remain")]
    Truncated {
        path: PathBuf,
        offset: usize,
        what: String,
        needed: u64,
        available: usize,
    },
    /// The block framing (`-1` lines) is broken.
    #[error("{path}:{line}: {msg}")]
    Framing {
        path: PathBuf,
        line: usize,
        msg: String,
    },
    /// The file is readable but holds no dataset 58.
    #[error("{path}: no dataset 58 (function at nodal DOF) in the file{skipped}")]
    NoFunctions { path: PathBuf, skipped: String },
    /// Something a UFF58 file cannot represent (writing).
    #[error("UFF58: {0}")]
    Unrepresentable(String),
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
}

/// Record 6, field 1: what the function is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FunctionType {
    General,
    Time,
    AutoSpectrum,
    CrossSpectrum,
    Frf,
    Transmissibility,
    Coherence,
    AutoCorrelation,
    CrossCorrelation,
    Psd,
    Esd,
    Spectrum,
    /// Any other code of the specification (probability density, orbit, MIF, ...).
    Other(i32),
}

impl FunctionType {
    /// From the record-6 code.
    pub fn from_code(code: i32) -> Self {
        match code {
            0 => Self::General,
            1 => Self::Time,
            2 => Self::AutoSpectrum,
            3 => Self::CrossSpectrum,
            4 => Self::Frf,
            5 => Self::Transmissibility,
            6 => Self::Coherence,
            7 => Self::AutoCorrelation,
            8 => Self::CrossCorrelation,
            9 => Self::Psd,
            10 => Self::Esd,
            12 => Self::Spectrum,
            c => Self::Other(c),
        }
    }

    /// The record-6 code.
    pub fn code(self) -> i32 {
        match self {
            Self::General => 0,
            Self::Time => 1,
            Self::AutoSpectrum => 2,
            Self::CrossSpectrum => 3,
            Self::Frf => 4,
            Self::Transmissibility => 5,
            Self::Coherence => 6,
            Self::AutoCorrelation => 7,
            Self::CrossCorrelation => 8,
            Self::Psd => 9,
            Self::Esd => 10,
            Self::Spectrum => 12,
            Self::Other(c) => c,
        }
    }
}

/// Precision of the ordinate (and, in binary files, of the abscissa values).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    Single,
    Double,
}

/// The abscissa: `start + k * step`, or one value per point.
#[derive(Clone, Debug, PartialEq)]
pub enum Abscissa {
    Even { start: f64, step: f64 },
    Uneven(Vec<f64>),
}

/// The ordinate values.
#[derive(Clone, Debug, PartialEq)]
pub enum Ordinate {
    Real(Vec<f64>),
    Complex(Vec<Complex64>),
}

impl Ordinate {
    /// Number of points.
    pub fn len(&self) -> usize {
        match self {
            Ordinate::Real(v) => v.len(),
            Ordinate::Complex(v) => v.len(),
        }
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A degree of freedom: entity name, node and direction code (0 scalar, ±1..±3 translations
/// X/Y/Z, ±4..±6 rotations).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Dof {
    pub entity: String,
    pub node: i32,
    pub direction: i32,
}

impl Dof {
    /// The channel name: the entity name when there is one (not blank, not `NONE`), otherwise
    /// node and direction, e.g. `1+Z`, `12-RY`, `7` (scalar).
    pub fn channel_name(&self) -> String {
        let e = self.entity.trim();
        if !e.is_empty() && !e.eq_ignore_ascii_case("NONE") {
            return e.to_string();
        }
        let dir = match self.direction {
            1 => "+X",
            2 => "+Y",
            3 => "+Z",
            -1 => "-X",
            -2 => "-Y",
            -3 => "-Z",
            4 => "+RX",
            5 => "+RY",
            6 => "+RZ",
            -4 => "-RX",
            -5 => "-RY",
            -6 => "-RZ",
            _ => "",
        };
        format!("{}{dir}", self.node)
    }
}

/// Records 8–11: the data characteristics of one axis.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct AxisInfo {
    /// Specific data type (17 time, 18 frequency, 12 acceleration, 13 excitation force, ...).
    pub data_type: i32,
    pub length_exp: i32,
    pub force_exp: i32,
    pub temperature_exp: i32,
    pub label: String,
    pub units: String,
}

/// One dataset 58: a function of one response and one reference DOF.
#[derive(Clone, Debug, PartialEq)]
pub struct Record58 {
    /// Records 1–5 (trailing blanks removed).
    pub id_lines: [String; 5],
    pub function: FunctionType,
    pub function_id: i32,
    pub version: i32,
    pub load_case: i32,
    pub response: Dof,
    pub reference: Dof,
    pub precision: Precision,
    pub abscissa: Abscissa,
    pub z_value: f64,
    /// Abscissa, ordinate numerator, ordinate denominator, z axis.
    pub axes: [AxisInfo; 4],
    pub ordinate: Ordinate,
}

impl Record58 {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.ordinate.len()
    }

    /// True when the record holds no point.
    pub fn is_empty(&self) -> bool {
        self.ordinate.is_empty()
    }

    /// The abscissa value of every point.
    pub fn abscissa_values(&self) -> Vec<f64> {
        match &self.abscissa {
            Abscissa::Even { start, step } => {
                (0..self.len()).map(|k| start + k as f64 * step).collect()
            }
            Abscissa::Uneven(x) => x.clone(),
        }
    }
}

/// A dataset the reader skipped (any number but 58).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    /// As written, e.g. `151`, `164`, `2411`.
    pub dataset: String,
    /// 1-based line of the dataset number.
    pub line: usize,
}

/// The datasets 58 of a file, in file order, and what was skipped.
#[derive(Clone, Debug, PartialEq)]
pub struct UffFile {
    pub records: Vec<Record58>,
    pub skipped: Vec<Skipped>,
}

/// Read a UFF file.
pub fn read_uff(path: &Path) -> Result<UffFile, UffError> {
    let bytes = std::fs::read(path).map_err(|source| UffError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_uff(&bytes, path)
}

/// Parse UFF bytes; `path` is used in messages only. Fails when no dataset 58 is present.
pub fn parse_uff(bytes: &[u8], path: &Path) -> Result<UffFile, UffError> {
    let mut cur = Cursor::new(bytes, path);
    let mut records = Vec::new();
    let mut skipped = Vec::new();
    // Blank lines between blocks are tolerated.
    while let Some(line) = cur.next_nonblank_line() {
        if line.trim() != "-1" {
            return Err(cur.framing(format!(
                "expected `-1` opening a dataset, found `{}`",
                excerpt(&line)
            )));
        }
        let Some(number_line) = cur.next_line() else {
            return Err(cur.framing("file ends after an opening `-1`".into()));
        };
        let number = number_line.split_whitespace().next().unwrap_or("");
        match number {
            "58" => records.push(ascii::read_record(&mut cur)?),
            "58b" => records.push(binary::read_record(&mut cur, &number_line)?),
            "-1" => {
                return Err(cur.framing("empty block: a dataset number must follow `-1`".into()))
            }
            other => {
                skipped.push(Skipped {
                    dataset: other.to_string(),
                    line: cur.line,
                });
                cur.skip_to_block_end()?;
            }
        }
    }
    if records.is_empty() {
        let skipped = if skipped.is_empty() {
            String::new()
        } else {
            let names: Vec<&str> = skipped.iter().map(|s| s.dataset.as_str()).collect();
            format!(" (skipped datasets: {})", names.join(", "))
        };
        return Err(UffError::NoFunctions {
            path: path.to_path_buf(),
            skipped,
        });
    }
    Ok(UffFile { records, skipped })
}

/// The first 40 characters of a line, for messages.
fn excerpt(s: &str) -> String {
    s.chars().take(40).collect()
}

/// A position in the file bytes with the 1-based number of the last line read.
pub(crate) struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    path: &'a Path,
}

impl<'a> Cursor<'a> {
    fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Cursor {
            bytes,
            pos: 0,
            line: 0,
            path,
        }
    }

    /// The next line without its CR/LF, decoded as Latin-1 (every byte is one character, so
    /// labels such as `g²/Hz` from Windows software survive); `None` at the end of the file.
    fn next_line(&mut self) -> Option<String> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        let mut raw = &rest[..end];
        if raw.last() == Some(&b'\r') {
            raw = &raw[..raw.len() - 1];
        }
        self.pos += (end + 1).min(rest.len());
        self.line += 1;
        Some(raw.iter().map(|&b| b as char).collect())
    }

    fn next_nonblank_line(&mut self) -> Option<String> {
        loop {
            let l = self.next_line()?;
            if !l.trim().is_empty() {
                return Some(l);
            }
        }
    }

    /// The next line or a framing error naming what was expected.
    fn expect_line(&mut self, what: &str) -> Result<String, UffError> {
        self.next_line()
            .ok_or_else(|| self.framing(format!("file ends before {what}")))
    }

    /// Skip the lines of a block up to and including its closing `-1`.
    fn skip_to_block_end(&mut self) -> Result<(), UffError> {
        let start = self.line;
        while let Some(l) = self.next_line() {
            if l.trim() == "-1" {
                return Ok(());
            }
        }
        Err(UffError::Framing {
            path: self.path.to_path_buf(),
            line: start,
            msg: "dataset has no closing `-1`".into(),
        })
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn framing(&self, msg: String) -> UffError {
        UffError::Framing {
            path: self.path.to_path_buf(),
            line: self.line,
            msg,
        }
    }

    fn field(&self, record: usize, field: &'static str, msg: String) -> UffError {
        UffError::Field {
            path: self.path.to_path_buf(),
            line: self.line,
            record,
            field,
            msg,
        }
    }

    fn data(&self, msg: String) -> UffError {
        UffError::Data {
            path: self.path.to_path_buf(),
            line: self.line,
            msg,
        }
    }

    fn truncated(&self, what: String, needed: u64) -> UffError {
        UffError::Truncated {
            path: self.path.to_path_buf(),
            offset: self.pos,
            what,
            needed,
            available: self.remaining(),
        }
    }
}

/// Record 7 as read, before the data record.
pub(crate) struct DataForm {
    precision: Precision,
    complex: bool,
    npts: usize,
    even: bool,
    start: f64,
    step: f64,
    z_value: f64,
}

impl DataForm {
    /// Numbers per point in the data record (abscissa value when uneven, then re [, im]).
    fn per_point(&self) -> usize {
        usize::from(!self.even) + if self.complex { 2 } else { 1 }
    }

    /// Total numbers in the data record, or `None` when that overflows.
    fn nvalues(&self) -> Option<usize> {
        self.npts.checked_mul(self.per_point())
    }
}

/// The header of a dataset 58 (records 1–11), shared by the ASCII and binary readers.
pub(crate) struct Header {
    id_lines: [String; 5],
    function: FunctionType,
    function_id: i32,
    version: i32,
    load_case: i32,
    response: Dof,
    reference: Dof,
    form: DataForm,
    axes: [AxisInfo; 4],
}

impl Header {
    /// Assemble the record from the data values (in file order).
    fn into_record(self, values: Vec<f64>) -> Record58 {
        let f = &self.form;
        let pp = f.per_point();
        let (abscissa, ordinate) = if f.even {
            (
                Abscissa::Even {
                    start: f.start,
                    step: f.step,
                },
                ordinate_from(&values, 0, pp, f.complex),
            )
        } else {
            (
                Abscissa::Uneven(values.iter().step_by(pp).copied().collect()),
                ordinate_from(&values, 1, pp, f.complex),
            )
        };
        Record58 {
            id_lines: self.id_lines,
            function: self.function,
            function_id: self.function_id,
            version: self.version,
            load_case: self.load_case,
            response: self.response,
            reference: self.reference,
            precision: self.form.precision,
            abscissa,
            z_value: self.form.z_value,
            axes: self.axes,
            ordinate,
        }
    }
}

fn ordinate_from(values: &[f64], offset: usize, pp: usize, complex: bool) -> Ordinate {
    let points = values.chunks_exact(pp);
    if complex {
        Ordinate::Complex(
            points
                .map(|p| Complex64::new(p[offset], p[offset + 1]))
                .collect(),
        )
    } else {
        Ordinate::Real(points.map(|p| p[offset]).collect())
    }
}

#[cfg(test)]
mod tests;
