//! Time records: uniformly sampled, named channels, and their CSV file (ARCHITECTURE.md,
//! "Time-record CSV").
//!
//! File layout: optional `#` comment lines, a header row, one row per sample. The first column is
//! either
//! - `time_s`: sample times in seconds, strictly increasing and uniform. The rate is derived
//!   from the column, `fs = (n - 1) / (t_last - t_first)`; every time must lie within
//!   [`TIME_TOLERANCE`] sample periods of the uniform grid `t_first + i / fs`, otherwise the
//!   first line that breaks it is named. A `# fs_hz=...` comment, when present, must agree with
//!   the column (same tolerance over the record) and then gives the exact rate; or
//! - `k`: an integer sample index (consecutive, increasing by one), with the rate given by a
//!   `# fs_hz=...` comment; the start time is `k_first / fs`.
//!
//! A `# unit.<channel>=<unit>` comment gives a channel's unit ([`crate::units`]; none: unknown).
//! The remaining columns are channels, named with letters, digits, `_` and `-`. Every sample must
//! be finite, except in a record *with gaps* ([`TimeRecord::with_gaps`], [`parse_record_with_gaps`]:
//! a recorded lab run or a faulted simulation), where `NaN` marks a missing sample (a sensor
//! dropout, telemetry not available); infinite samples are refused there too. [`record_to_csv`] writes `# fs_hz=`, the `time_s` column `t0 + i / fs` and the
//! channels, each value as the shortest round-trip decimal: reading the file back gives the same
//! record, and the same record always gives the same bytes.

use crate::fsio::WriteError;
use crate::table::{push_f64, Delimiter, Table, TableError};
use crate::units::{self, Unit};
use std::path::{Path, PathBuf};

/// Largest deviation of a time stamp from the uniform grid, in sample periods.
pub const TIME_TOLERANCE: f64 = 0.01;

/// Why a record is not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// The sample rate is not finite and > 0.
    #[error("sample rate must be finite and > 0 Hz, found {0}")]
    BadSampleRate(f64),
    /// The start time is not finite.
    #[error("start time must be finite, found {0}")]
    BadStartTime(f64),
    /// A record needs at least one channel.
    #[error("a record needs at least one channel")]
    NoChannels,
    /// The name list and the data disagree, or a name is invalid or duplicated.
    #[error("channel names: {problem}")]
    BadNames { problem: String },
    /// A channel has another length than the first one.
    #[error("channel `{channel}` has {len} samples, `{first}` has {expected}")]
    LengthMismatch {
        channel: String,
        len: usize,
        first: String,
        expected: usize,
    },
    /// A sample is NaN or infinite.
    #[error("channel `{channel}`: sample {index} is not finite ({value})")]
    NonFinite {
        channel: String,
        index: usize,
        value: f64,
    },
    /// An estimate needs at least one excitation and one response.
    #[error("at least one excitation and one response are needed")]
    NoPairs,
    /// A channel is named twice among the excitations and responses of an estimate.
    #[error("channel `{0}` is named more than once among excitations and responses")]
    DuplicatedChannel(String),
    /// A requested channel does not exist.
    #[error("unknown channel `{name}` (the record has: {available})")]
    UnknownChannel { name: String, available: String },
}

/// A uniformly sampled multichannel record.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeRecord {
    fs_hz: f64,
    t0_s: f64,
    names: Vec<String>,
    data: Vec<Vec<f64>>,
    /// The unit of every channel (`None`: not known).
    units: Vec<Option<Unit>>,
}

impl TimeRecord {
    /// A record sampled at `fs_hz` starting at `t0_s`, one sample vector per named channel.
    /// Checks: rate finite and > 0, start finite, at least one channel, names valid and unique
    /// (one per channel), equal lengths, finite samples.
    pub fn new(
        fs_hz: f64,
        t0_s: f64,
        names: Vec<String>,
        data: Vec<Vec<f64>>,
    ) -> Result<TimeRecord, RecordError> {
        Self::checked(fs_hz, t0_s, names, data, false)
    }

    /// [`TimeRecord::new`] for a record with gaps: `NaN` samples are missing ones and
    /// allowed, infinite samples are refused.
    pub fn with_gaps(
        fs_hz: f64,
        t0_s: f64,
        names: Vec<String>,
        data: Vec<Vec<f64>>,
    ) -> Result<TimeRecord, RecordError> {
        Self::checked(fs_hz, t0_s, names, data, true)
    }

    fn checked(
        fs_hz: f64,
        t0_s: f64,
        names: Vec<String>,
        data: Vec<Vec<f64>>,
        gaps: bool,
    ) -> Result<TimeRecord, RecordError> {
        if !(fs_hz.is_finite() && fs_hz > 0.0) {
            return Err(RecordError::BadSampleRate(fs_hz));
        }
        if !t0_s.is_finite() {
            return Err(RecordError::BadStartTime(t0_s));
        }
        if data.is_empty() {
            return Err(RecordError::NoChannels);
        }
        crate::lti::validate_names("channels", &names, data.len()).map_err(|e| {
            RecordError::BadNames {
                problem: match e {
                    crate::lti::LtiError::BadNames { problem, .. } => problem,
                    other => other.to_string(),
                },
            }
        })?;
        let n = data[0].len();
        for (name, x) in names.iter().zip(&data) {
            if x.len() != n {
                return Err(RecordError::LengthMismatch {
                    channel: name.clone(),
                    len: x.len(),
                    first: names[0].clone(),
                    expected: n,
                });
            }
            if let Some(index) = x
                .iter()
                .position(|v| !(v.is_finite() || gaps && v.is_nan()))
            {
                return Err(RecordError::NonFinite {
                    channel: name.clone(),
                    index,
                    value: x[index],
                });
            }
        }
        Ok(TimeRecord {
            fs_hz,
            t0_s,
            units: vec![None; names.len()],
            names,
            data,
        })
    }

    /// The same record with the unit of every channel (`None`: not known), one per channel.
    pub fn with_units(mut self, units: Vec<Option<Unit>>) -> Result<TimeRecord, RecordError> {
        if units.len() != self.names.len() {
            return Err(RecordError::BadNames {
                problem: format!("{} units for {} channels", units.len(), self.names.len()),
            });
        }
        self.units = units;
        Ok(self)
    }

    /// The unit of every channel, in the order of [`names`](Self::names).
    pub fn units(&self) -> &[Option<Unit>] {
        &self.units
    }

    /// The units of the named channels (`None` for a channel not in the record): an FRF
    /// estimated from the record gets its responses' and excitations' units.
    pub fn units_of(&self, names: &[&str]) -> Vec<Option<Unit>> {
        names
            .iter()
            .map(|n| {
                let i = self.names.iter().position(|x| x == n)?;
                self.units[i].clone()
            })
            .collect()
    }

    /// Sample rate in Hz.
    pub fn fs_hz(&self) -> f64 {
        self.fs_hz
    }

    /// Time of the first sample in seconds.
    pub fn t0_s(&self) -> f64 {
        self.t0_s
    }

    /// Channel names, in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of samples per channel.
    pub fn len(&self) -> usize {
        self.data[0].len()
    }

    /// True when the channels hold no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// All channels, in the order of [`names`](Self::names).
    pub fn channels(&self) -> &[Vec<f64>] {
        &self.data
    }

    /// The samples of the named channel.
    pub fn channel(&self, name: &str) -> Result<&[f64], RecordError> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.data[i].as_slice())
            .ok_or_else(|| RecordError::UnknownChannel {
                name: name.to_string(),
                available: self.names.join(", "),
            })
    }

    /// The samples of the excitations, then of the responses, of an FRF estimate: at least one
    /// of each, every name known and used once.
    pub fn pair_channels(
        &self,
        excitations: &[&str],
        responses: &[&str],
    ) -> Result<Vec<&[f64]>, RecordError> {
        if excitations.is_empty() || responses.is_empty() {
            return Err(RecordError::NoPairs);
        }
        let names: Vec<&str> = excitations.iter().chain(responses).copied().collect();
        if let Some(i) = (1..names.len()).find(|&i| names[..i].contains(&names[i])) {
            return Err(RecordError::DuplicatedChannel(names[i].to_string()));
        }
        names.iter().map(|n| self.channel(n)).collect()
    }
}

/// What went wrong reading or writing a time-record file; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordFileError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Malformed CSV (wrong width, not a number, no header).
    #[error("{path}:{}:{}: {}", .source.line, .source.column, .source.msg)]
    Syntax { path: PathBuf, source: TableError },
    /// The header, a time stamp, the sample index or the `# fs_hz` comment is wrong.
    #[error("{path}:{line}:{column}: {msg}")]
    Format {
        path: PathBuf,
        line: usize,
        column: usize,
        msg: String,
    },
    /// A sample is NaN or infinite.
    #[error("{path}:{line}:{column}: channel `{channel}`: sample is not finite ({value})")]
    NonFinite {
        path: PathBuf,
        line: usize,
        column: usize,
        channel: String,
        value: f64,
    },
    /// The columns do not make a valid record (names, no channels).
    #[error("{path}: {source}")]
    Record {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// Read a time-record CSV file.
pub fn read_record(path: &Path) -> Result<TimeRecord, RecordFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| RecordFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_record(&text, path)
}

/// Read a time-record CSV file with gaps (`NaN` samples allowed, [`TimeRecord::with_gaps`]).
pub fn read_record_with_gaps(path: &Path) -> Result<TimeRecord, RecordFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| RecordFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_record_with_gaps(&text, path, Delimiter::Auto)
}

/// Parse time-record CSV text, detecting the delimiter; `path` is used in error messages only.
pub fn parse_record(text: &str, path: &Path) -> Result<TimeRecord, RecordFileError> {
    parse_record_with(text, path, Delimiter::Auto)
}

/// Parse time-record CSV text with fields separated by `delimiter` ([`crate::table`]).
pub fn parse_record_with(
    text: &str,
    path: &Path,
    delimiter: Delimiter,
) -> Result<TimeRecord, RecordFileError> {
    parse(text, path, delimiter, false)
}

/// [`parse_record_with`] for a record with gaps (`NaN` samples allowed; the time column must
/// still be complete).
pub fn parse_record_with_gaps(
    text: &str,
    path: &Path,
    delimiter: Delimiter,
) -> Result<TimeRecord, RecordFileError> {
    parse(text, path, delimiter, true)
}

fn parse(
    text: &str,
    path: &Path,
    delimiter: Delimiter,
    gaps: bool,
) -> Result<TimeRecord, RecordFileError> {
    let mut t = Table::parse_with(text, delimiter).map_err(|source| RecordFileError::Syntax {
        path: path.to_path_buf(),
        source,
    })?;
    let format = |line: usize, column: usize, msg: String| RecordFileError::Format {
        path: path.to_path_buf(),
        line,
        column,
        msg,
    };
    let fs_meta = match t.meta("fs_hz") {
        None => None,
        Some((line, v)) => match v.parse::<f64>() {
            Ok(fs) if fs.is_finite() && fs > 0.0 => Some(fs),
            _ => {
                return Err(format(
                    line,
                    1,
                    format!("`# fs_hz={v}`: expected a finite rate > 0 in Hz"),
                ))
            }
        },
    };
    let first = t.header[0].as_str();
    let n = t.row_lines.len();
    if n == 0 {
        return Err(format(t.header_line, 1, "no data rows".into()));
    }
    // Non-finite samples: name the line and column before anything else looks at the values.
    for (c, col) in t.columns.iter().enumerate() {
        let missing_ok = gaps && c > 0;
        if let Some(i) = col
            .iter()
            .position(|v| !(v.is_finite() || missing_ok && v.is_nan()))
        {
            return Err(RecordFileError::NonFinite {
                path: path.to_path_buf(),
                line: t.row_lines[i],
                column: c + 1,
                channel: t.header[c].clone(),
                value: col[i],
            });
        }
    }
    let (fs_hz, t0_s) = match first {
        "time_s" => {
            let time = &t.columns[0];
            let derived = check_time_column(time, &t.row_lines)
                .map_err(|(line, msg)| format(line, 1, msg))?;
            let fs = match (fs_meta, derived) {
                (Some(fs), Some(d)) => {
                    // The comment may round the rate differently; it must describe the same grid.
                    let drift = (n - 1) as f64 * (fs / d - 1.0).abs();
                    if drift > TIME_TOLERANCE {
                        let line = t.meta("fs_hz").map(|(l, _)| l).unwrap_or(1);
                        return Err(format(
                            line,
                            1,
                            format!("`# fs_hz={fs}` disagrees with the time_s column ({d} Hz)"),
                        ));
                    }
                    fs
                }
                (Some(fs), None) => fs,
                (None, Some(d)) => d,
                (None, None) => {
                    return Err(format(
                        t.header_line,
                        1,
                        "one sample cannot give the sample rate; add a `# fs_hz=...` comment"
                            .into(),
                    ))
                }
            };
            (fs, time[0])
        }
        "k" => {
            let Some(fs) = fs_meta else {
                return Err(format(
                    t.header_line,
                    1,
                    "a `k` index column needs the rate in a `# fs_hz=...` comment".into(),
                ));
            };
            let k = &t.columns[0];
            for (i, &v) in k.iter().enumerate() {
                let expected = k[0] + i as f64;
                if v.fract() != 0.0 || v != expected {
                    return Err(format(
                        t.row_lines[i],
                        1,
                        format!("sample index {v}: expected consecutive integers, {expected} here"),
                    ));
                }
            }
            (fs, k[0] / fs)
        }
        other => {
            return Err(format(
                t.header_line,
                1,
                format!("first column must be `time_s` or `k`, found `{other}`"),
            ))
        }
    };
    let names = t.header.split_off(1);
    let units = units::from_comments(&t.comments, UNIT, &names)
        .map_err(|(line, msg)| format(line, 1, msg))?;
    let data = t.columns.split_off(1);
    TimeRecord::checked(fs_hz, t0_s, names, data, gaps)
        .and_then(|r| r.with_units(units))
        .map_err(|source| RecordFileError::Record {
            path: path.to_path_buf(),
            source,
        })
}

/// The comment key prefix of a channel's unit (`# unit.<name>=<unit>`, [`crate::units`]).
const UNIT: &str = "unit";

/// Check that `time` is strictly increasing and uniform; return the derived rate (None for a
/// single sample) or the line and message of the first offending row.
fn check_time_column(time: &[f64], lines: &[usize]) -> Result<Option<f64>, (usize, String)> {
    for i in 1..time.len() {
        if time[i] <= time[i - 1] {
            return Err((
                lines[i],
                format!(
                    "time_s {} does not increase (previous row: {})",
                    time[i],
                    time[i - 1]
                ),
            ));
        }
    }
    let n = time.len();
    if n < 2 {
        return Ok(None);
    }
    let fs = (n - 1) as f64 / (time[n - 1] - time[0]);
    let dt = 1.0 / fs;
    for (i, &ti) in time.iter().enumerate() {
        let expected = time[0] + i as f64 * dt;
        if (ti - expected).abs() > TIME_TOLERANCE * dt {
            return Err((
                lines[i],
                format!(
                    "time_s {ti} is off the uniform grid (expected {expected}, sample period {dt} s)"
                ),
            ));
        }
    }
    Ok(Some(fs))
}

/// The record as CSV text: `comments`, the known units (`# unit.<name>=...`), `# fs_hz=`,
/// header `time_s,<names>`, one row per sample.
pub fn record_to_csv(rec: &TimeRecord, comments: &[&str]) -> String {
    let mut s = String::with_capacity(24 * (rec.names.len() + 1) * (rec.len() + 2));
    let unit_lines = units::to_comments(UNIT, &rec.names, &rec.units);
    for c in comments
        .iter()
        .copied()
        .chain(unit_lines.iter().map(String::as_str))
    {
        for l in c.lines() {
            s.push_str("# ");
            s.push_str(l);
            s.push('\n');
        }
    }
    s.push_str("# fs_hz=");
    push_f64(&mut s, rec.fs_hz);
    s.push_str("\ntime_s");
    for n in &rec.names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for i in 0..rec.len() {
        push_f64(&mut s, rec.t0_s + i as f64 / rec.fs_hz);
        for x in &rec.data {
            s.push(',');
            push_f64(&mut s, x[i]);
        }
        s.push('\n');
    }
    s
}

/// Write a record file atomically (see [`record_to_csv`]); `comments` become `# ` lines.
pub fn write_record(
    rec: &TimeRecord,
    path: &Path,
    comments: &[&str],
) -> Result<(), RecordFileError> {
    crate::fsio::write_atomic(path, record_to_csv(rec, comments).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("r.csv")
    }

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn constructor_validates() {
        let ok = TimeRecord::new(
            10.0,
            0.0,
            names(&["a", "b"]),
            vec![vec![1.0; 3], vec![2.0; 3]],
        );
        let r = ok.unwrap();
        assert_eq!(r.channel("b").unwrap(), [2.0; 3]);
        assert!(matches!(
            r.channel("c"),
            Err(RecordError::UnknownChannel { .. })
        ));
        let e = TimeRecord::new(10.0, 0.0, names(&["a", "a"]), vec![vec![1.0], vec![2.0]]);
        assert!(matches!(e, Err(RecordError::BadNames { .. })), "{e:?}");
        let e = TimeRecord::new(10.0, 0.0, names(&["a", "b c"]), vec![vec![1.0], vec![2.0]]);
        assert!(matches!(e, Err(RecordError::BadNames { .. })), "{e:?}");
        let e = TimeRecord::new(10.0, 0.0, names(&["a", "b"]), vec![vec![1.0], vec![]]);
        assert!(
            matches!(e, Err(RecordError::LengthMismatch { .. })),
            "{e:?}"
        );
        let e = TimeRecord::new(10.0, 0.0, names(&["a"]), vec![vec![1.0, f64::NAN]]);
        assert!(
            matches!(e, Err(RecordError::NonFinite { index: 1, .. })),
            "{e:?}"
        );
        let e = TimeRecord::new(0.0, 0.0, names(&["a"]), vec![vec![1.0]]);
        assert!(matches!(e, Err(RecordError::BadSampleRate(_))), "{e:?}");
        let e = TimeRecord::new(1.0, 0.0, vec![], vec![]);
        assert!(matches!(e, Err(RecordError::NoChannels)), "{e:?}");
    }

    #[test]
    fn round_trip_is_exact_and_deterministic() {
        let x: Vec<f64> = (0..50).map(|i| (i as f64 * 0.37).sin() / 3.0).collect();
        let y: Vec<f64> = (0..50).map(|i| (i as f64 * 1e-7).exp() * 1e-9).collect();
        let r = TimeRecord::new(2048.0 / 3.0, 1.25, names(&["shaker", "ldv"]), vec![x, y]).unwrap();
        let text = record_to_csv(&r, &["made by a test"]);
        assert!(text.starts_with("# made by a test\n# fs_hz="), "{text}");
        let back = parse_record(&text, p()).unwrap();
        assert_eq!(back, r);
        assert_eq!(record_to_csv(&back, &["made by a test"]), text);
    }

    #[test]
    fn derives_rate_from_time_column_or_index() {
        let r = parse_record("# note\ntime_s,a\n0,1\n0.5,2\n1.0,3\n", p()).unwrap();
        assert_eq!(r.fs_hz(), 2.0);
        let r = parse_record("# fs_hz=4\nk,a,b\n8,1,2\n9,3,4\n", p()).unwrap();
        assert_eq!((r.fs_hz(), r.t0_s(), r.len()), (4.0, 2.0, 2));
        // Times printed with few digits still sit on the grid.
        let r = parse_record("time_s,a\n0,0\n0.000488,0\n0.000977,0\n0.001465,0\n", p()).unwrap();
        assert!((r.fs_hz() - 2048.0).abs() < 1.0);
    }

    fn err(text: &str) -> String {
        parse_record(text, p()).unwrap_err().to_string()
    }

    #[test]
    fn bad_files_name_the_place() {
        let e = err("time_s,a\n0,1\n1,2\n1,3\n");
        assert!(
            e.starts_with("r.csv:4:1:") && e.contains("does not increase"),
            "{e}"
        );
        let e = err("time_s,a\n0,1\n1,2\n2.5,3\n3,4\n");
        assert!(
            e.starts_with("r.csv:4:1:") && e.contains("uniform grid"),
            "{e}"
        );
        let e = err("time_s,a,b\n0,1,2\n1,NaN,3\n");
        assert!(e.starts_with("r.csv:3:2:") && e.contains("`a`"), "{e}");
        let e = err("time_s,a\n0,1\n1,inf\n");
        assert!(e.starts_with("r.csv:3:2:"), "{e}");
        let e = err("k,a\n0,1\n");
        assert!(e.contains("fs_hz"), "{e}");
        let e = err("# fs_hz=2\nk,a\n0,1\n2,1\n");
        assert!(e.starts_with("r.csv:4:1:"), "{e}");
        let e = err("# fs_hz=-1\nk,a\n0,1\n");
        assert!(e.starts_with("r.csv:1:1:"), "{e}");
        let e = err("# fs_hz=3\ntime_s,a\n0,1\n0.5,1\n1,1\n");
        assert!(e.contains("disagrees"), "{e}");
        let e = err("t,a\n0,1\n");
        assert!(e.contains("`time_s` or `k`"), "{e}");
        let e = err("time_s,a,a\n0,1,1\n1,1,1\n");
        assert!(e.contains("duplicated name `a`"), "{e}");
        let e = err("time_s\n0\n1\n");
        assert!(e.contains("at least one channel"), "{e}");
        let e = err("time_s,a\n");
        assert!(e.contains("no data rows"), "{e}");
        let e = err("time_s,a\n0,1\n1,x\n");
        assert!(e.starts_with("r.csv:3:2:"), "{e}");
    }
}
