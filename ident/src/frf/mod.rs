//! Frequency response functions and their CSV file (ARCHITECTURE.md, "FRF CSV").
//!
//! An [`Frf`] holds, on strictly increasing frequencies `f_k` (Hz, finite, >= 0), one complex
//! `p x m` matrix `H[k]` per line (row = output, column = input, `H[k][(i, j)]` = response of
//! output `i` to input `j`), the channel names and optionally the ordinary coherence of every pair.
//! Phase convention: `H = Y / U` for `y(t) = Re(H e^{+j 2 pi f t})`, so a pure delay `tau` gives
//! `H = e^{-j 2 pi f tau}` (negative phase slope).
//!
//! File: `#` comment lines, a header `freq_hz,<y>/<u>.re,<y>/<u>.im,...` and one row per line.
//! A pair is given either as `.re` and `.im`, or as `.mag` (linear) or `.mag_db` (20 log10) with
//! `.phase_deg`; optionally `.coh` and `.std`. Coherence is kept as written: values above 1 or
//! NaN (lines with no excitation) are allowed and reported by [`Frf::coherence_warnings`]; the
//! response itself must be finite. `.std` is the standard deviation of the complex estimate,
//! `sqrt(E|H^ - E H^|^2)` in the response's units (from [`crate::lpm`] or
//! [`crate::spectral::welch_std`]); it must be `>= 0` or `inf` (a line with no information).
//! [`frf_to_csv`] writes the re/im form with shortest round-trip decimals. Units
//! ([`crate::units`]): `# output_unit.<y>=<unit>` and `# input_unit.<u>=<unit>` comments, one
//! per channel whose unit is known; files without them read with every unit unknown.

use crate::band::Band;
use crate::fsio::WriteError;
use crate::table::{push_f64, Delimiter, Table, TableError};
use crate::units::{self, Unit};
use faer::Mat;
use num_complex::Complex64;
use std::path::{Path, PathBuf};

/// Why an FRF is not acceptable, or an operation on it is not defined.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfError {
    /// Frequencies are not finite, negative, or not strictly increasing.
    #[error("field `freqs_hz`: entry {index} ({value} Hz) {problem}")]
    BadFrequency {
        index: usize,
        value: f64,
        problem: &'static str,
    },
    /// A name list is invalid (empty, bad characters, duplicate, wrong count).
    #[error("field `{field}`: {problem}")]
    BadNames {
        field: &'static str,
        problem: String,
    },
    /// A matrix or list has the wrong size.
    #[error("field `{field}`: expected {expected}, found {found}")]
    Dimension {
        field: &'static str,
        expected: String,
        found: String,
    },
    /// A response value is NaN or infinite.
    #[error("response {output}/{input} at {freq_hz} Hz is not finite")]
    NonFinite {
        output: String,
        input: String,
        freq_hz: f64,
    },
    /// A standard deviation is NaN or negative.
    #[error("std {output}/{input} at {freq_hz} Hz is {value} (must be >= 0 or inf)")]
    BadStd {
        output: String,
        input: String,
        freq_hz: f64,
        value: f64,
    },
    /// A requested channel does not exist.
    #[error("unknown {kind} `{name}` (the FRF has: {available})")]
    UnknownChannel {
        kind: &'static str,
        name: String,
        available: String,
    },
    /// A band holds no line of the FRF.
    #[error("no line in the band {band} (the FRF spans {first} to {last} Hz)")]
    EmptyBand { band: Band, first: f64, last: f64 },
}

/// A pair whose coherence holds values outside [0, 1] or NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct CoherenceWarning {
    pub output: String,
    pub input: String,
    /// Number of lines with coherence > 1.
    pub above_one: usize,
    /// Number of lines with NaN (or otherwise non-finite or negative) coherence.
    pub invalid: usize,
    /// The largest finite value.
    pub max: f64,
}

impl std::fmt::Display for CoherenceWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "coherence {}/{}: {} line(s) above 1 (max {}), {} line(s) NaN or outside [0, 1]",
            self.output, self.input, self.above_one, self.max, self.invalid
        )
    }
}

/// A MIMO frequency response on a frequency grid, with optional ordinary coherence.
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    freqs_hz: Vec<f64>,
    outputs: Vec<String>,
    inputs: Vec<String>,
    h: Vec<Mat<Complex64>>,
    coherence: Option<Vec<Mat<f64>>>,
    std: Option<Vec<Mat<f64>>>,
    /// The unit of every output and of every input (`None`: not known).
    output_units: Vec<Option<Unit>>,
    input_units: Vec<Option<Unit>>,
}

fn names_error(e: crate::lti::LtiError) -> FrfError {
    match e {
        crate::lti::LtiError::BadNames { field, problem } => FrfError::BadNames { field, problem },
        other => FrfError::BadNames {
            field: "names",
            problem: other.to_string(),
        },
    }
}

impl Frf {
    /// Build and validate: frequencies finite, >= 0, strictly increasing; names valid and
    /// unique; one `p x m` finite matrix per line; coherence (if any) one `p x m` real matrix
    /// per line, any values.
    pub fn new(
        freqs_hz: Vec<f64>,
        outputs: Vec<String>,
        inputs: Vec<String>,
        h: Vec<Mat<Complex64>>,
        coherence: Option<Vec<Mat<f64>>>,
    ) -> Result<Frf, FrfError> {
        for (i, &f) in freqs_hz.iter().enumerate() {
            let problem = if !f.is_finite() {
                Some("is not finite")
            } else if f < 0.0 {
                Some("is negative")
            } else if i > 0 && f <= freqs_hz[i - 1] {
                Some("does not increase")
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(FrfError::BadFrequency {
                    index: i,
                    value: f,
                    problem,
                });
            }
        }
        let (p, m) = (outputs.len(), inputs.len());
        crate::lti::validate_names("outputs", &outputs, p).map_err(names_error)?;
        crate::lti::validate_names("inputs", &inputs, m).map_err(names_error)?;
        let dim = |field, expected: String, found: String| FrfError::Dimension {
            field,
            expected,
            found,
        };
        if h.len() != freqs_hz.len() {
            return Err(dim(
                "h",
                format!("{} matrices", freqs_hz.len()),
                h.len().to_string(),
            ));
        }
        for (k, hk) in h.iter().enumerate() {
            if hk.nrows() != p || hk.ncols() != m {
                return Err(dim(
                    "h",
                    format!("{p} x {m} at line {k}"),
                    format!("{} x {}", hk.nrows(), hk.ncols()),
                ));
            }
            for j in 0..m {
                for i in 0..p {
                    let v = hk[(i, j)];
                    if !(v.re.is_finite() && v.im.is_finite()) {
                        return Err(FrfError::NonFinite {
                            output: outputs[i].clone(),
                            input: inputs[j].clone(),
                            freq_hz: freqs_hz[k],
                        });
                    }
                }
            }
        }
        if let Some(c) = &coherence {
            if c.len() != freqs_hz.len() {
                return Err(dim(
                    "coherence",
                    format!("{} matrices", freqs_hz.len()),
                    c.len().to_string(),
                ));
            }
            if let Some((k, ck)) = c
                .iter()
                .enumerate()
                .find(|(_, ck)| ck.nrows() != p || ck.ncols() != m)
            {
                return Err(dim(
                    "coherence",
                    format!("{p} x {m} at line {k}"),
                    format!("{} x {}", ck.nrows(), ck.ncols()),
                ));
            }
        }
        Ok(Frf {
            freqs_hz,
            outputs,
            inputs,
            h,
            coherence,
            std: None,
            output_units: vec![None; p],
            input_units: vec![None; m],
        })
    }

    /// The same FRF with the standard deviation of every line and pair (`p x m` per line, each
    /// `>= 0` or `+inf`; see the module documentation).
    pub fn with_std(mut self, std: Vec<Mat<f64>>) -> Result<Frf, FrfError> {
        let (p, m) = (self.noutputs(), self.ninputs());
        if std.len() != self.nfreqs() {
            return Err(FrfError::Dimension {
                field: "std",
                expected: format!("{} matrices", self.nfreqs()),
                found: std.len().to_string(),
            });
        }
        for (k, sk) in std.iter().enumerate() {
            if sk.nrows() != p || sk.ncols() != m {
                return Err(FrfError::Dimension {
                    field: "std",
                    expected: format!("{p} x {m} at line {k}"),
                    found: format!("{} x {}", sk.nrows(), sk.ncols()),
                });
            }
            for j in 0..m {
                for i in 0..p {
                    let v = sk[(i, j)];
                    if v.is_nan() || v < 0.0 {
                        return Err(FrfError::BadStd {
                            output: self.outputs[i].clone(),
                            input: self.inputs[j].clone(),
                            freq_hz: self.freqs_hz[k],
                            value: v,
                        });
                    }
                }
            }
        }
        self.std = Some(std);
        Ok(self)
    }

    /// The same FRF with the unit of every output and every input (`None`: not known).
    pub fn with_units(
        mut self,
        outputs: Vec<Option<Unit>>,
        inputs: Vec<Option<Unit>>,
    ) -> Result<Frf, FrfError> {
        for (field, units, n) in [
            ("output_units", &outputs, self.noutputs()),
            ("input_units", &inputs, self.ninputs()),
        ] {
            if units.len() != n {
                return Err(FrfError::Dimension {
                    field,
                    expected: format!("{n} units"),
                    found: units.len().to_string(),
                });
            }
        }
        self.output_units = outputs;
        self.input_units = inputs;
        Ok(self)
    }

    /// Frequencies in Hz.
    pub fn freqs_hz(&self) -> &[f64] {
        &self.freqs_hz
    }
    /// Output names (rows of every `H[k]`).
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }
    /// Input names (columns of every `H[k]`).
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// One `p x m` matrix per line.
    pub fn h(&self) -> &[Mat<Complex64>] {
        &self.h
    }
    /// Ordinary coherence per pair and line, as given.
    pub fn coherence(&self) -> Option<&[Mat<f64>]> {
        self.coherence.as_deref()
    }
    /// Standard deviation of the complex estimate per pair and line, when known.
    pub fn std(&self) -> Option<&[Mat<f64>]> {
        self.std.as_deref()
    }
    /// The unit of every output, when known.
    pub fn output_units(&self) -> &[Option<Unit>] {
        &self.output_units
    }
    /// The unit of every input, when known.
    pub fn input_units(&self) -> &[Option<Unit>] {
        &self.input_units
    }
    /// The unit of `H[k][(i, j)]`, output over input (e.g. `m/s / V`), when both are known.
    pub fn pair_unit(&self, i: usize, j: usize) -> Option<String> {
        units::ratio(self.output_units[i].as_ref(), self.input_units[j].as_ref())
    }
    /// Number of frequency lines.
    pub fn nfreqs(&self) -> usize {
        self.freqs_hz.len()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.outputs.len()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.inputs.len()
    }

    /// Keep only the named inputs and outputs, in the order given.
    pub fn select(&self, inputs: &[&str], outputs: &[&str]) -> Result<Frf, FrfError> {
        let find = |kind, names: &[String], wanted: &[&str]| {
            crate::lti::find_channels(names, wanted).map_err(|u| FrfError::UnknownChannel {
                kind,
                name: u.name,
                available: u.available,
            })
        };
        let iu = find("input", &self.inputs, inputs)?;
        let iy = find("output", &self.outputs, outputs)?;
        let h = self
            .h
            .iter()
            .map(|hk| Mat::from_fn(iy.len(), iu.len(), |i, j| hk[(iy[i], iu[j])]))
            .collect();
        let pick = |c: &Vec<Mat<f64>>| -> Vec<Mat<f64>> {
            c.iter()
                .map(|ck| Mat::from_fn(iy.len(), iu.len(), |i, j| ck[(iy[i], iu[j])]))
                .collect()
        };
        let mut out = Frf::new(
            self.freqs_hz.clone(),
            iy.iter().map(|&i| self.outputs[i].clone()).collect(),
            iu.iter().map(|&j| self.inputs[j].clone()).collect(),
            h,
            self.coherence.as_ref().map(pick),
        )?;
        out.std = self.std.as_ref().map(pick);
        out.output_units = iy.iter().map(|&i| self.output_units[i].clone()).collect();
        out.input_units = iu.iter().map(|&j| self.input_units[j].clone()).collect();
        Ok(out)
    }

    /// The band from the first line to the last (`None` without lines).
    pub fn span(&self) -> Option<Band> {
        let (first, last) = (self.freqs_hz.first()?, self.freqs_hz.last()?);
        Band::new(*first, *last).ok()
    }

    /// The lines inside `band` (both edges included); a band without a line is an error.
    pub fn band(&self, band: Band) -> Result<Frf, FrfError> {
        let std::ops::Range { start: lo, end: hi } = band.lines(&self.freqs_hz);
        if lo >= hi {
            return Err(FrfError::EmptyBand {
                band,
                first: self.freqs_hz.first().copied().unwrap_or(f64::NAN),
                last: self.freqs_hz.last().copied().unwrap_or(f64::NAN),
            });
        }
        Ok(Frf {
            freqs_hz: self.freqs_hz[lo..hi].to_vec(),
            outputs: self.outputs.clone(),
            inputs: self.inputs.clone(),
            h: self.h[lo..hi].to_vec(),
            coherence: self.coherence.as_ref().map(|c| c[lo..hi].to_vec()),
            std: self.std.as_ref().map(|c| c[lo..hi].to_vec()),
            output_units: self.output_units.clone(),
            input_units: self.input_units.clone(),
        })
    }

    /// Pairs whose coherence has values above 1 or NaN/negative values (empty when clean or
    /// when there is no coherence). For the caller to print; nothing is refused.
    pub fn coherence_warnings(&self) -> Vec<CoherenceWarning> {
        let Some(c) = &self.coherence else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for j in 0..self.ninputs() {
            for i in 0..self.noutputs() {
                let (mut above_one, mut invalid, mut max) = (0, 0, f64::NEG_INFINITY);
                for ck in c {
                    let v = ck[(i, j)];
                    if v.is_finite() {
                        max = max.max(v);
                    }
                    if v > 1.0 {
                        above_one += 1;
                    } else if v.is_nan() || v < 0.0 {
                        invalid += 1;
                    }
                }
                if above_one + invalid > 0 {
                    out.push(CoherenceWarning {
                        output: self.outputs[i].clone(),
                        input: self.inputs[j].clone(),
                        above_one,
                        invalid,
                        max,
                    });
                }
            }
        }
        out
    }
}

/// What went wrong reading or writing an FRF file; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum FrfFileError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Malformed CSV (wrong width, not a number, no header).
    #[error("{path}:{}:{}: {}", .source.line, .source.column, .source.msg)]
    Syntax { path: PathBuf, source: TableError },
    /// A header field or a value does not fit the FRF format.
    #[error("{path}:{line}:{column}: column `{field}`: {msg}")]
    Format {
        path: PathBuf,
        line: usize,
        column: usize,
        field: String,
        msg: String,
    },
    /// The columns do not make a valid FRF.
    #[error("{path}: {source}")]
    Frf {
        path: PathBuf,
        #[source]
        source: FrfError,
    },
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// Read an FRF CSV file (either form); see the module documentation.
pub fn read_frf(path: &Path) -> Result<Frf, FrfFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| FrfFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_frf(&text, path)
}

/// The columns of one output/input pair in the file (0-based column indices).
#[derive(Default)]
struct PairColumns {
    re: Option<usize>,
    im: Option<usize>,
    mag: Option<usize>,
    mag_db: Option<usize>,
    phase_deg: Option<usize>,
    coh: Option<usize>,
    std: Option<usize>,
}

/// Parse FRF CSV text, detecting the delimiter; `path` is used in error messages only.
pub fn parse_frf(text: &str, path: &Path) -> Result<Frf, FrfFileError> {
    parse_frf_with(text, path, Delimiter::Auto)
}

/// Parse FRF CSV text with fields separated by `delimiter` ([`crate::table`]).
pub fn parse_frf_with(text: &str, path: &Path, delimiter: Delimiter) -> Result<Frf, FrfFileError> {
    let t = Table::parse_with(text, delimiter).map_err(|source| FrfFileError::Syntax {
        path: path.to_path_buf(),
        source,
    })?;
    let format = |line: usize, column: usize, field: &str, msg: String| FrfFileError::Format {
        path: path.to_path_buf(),
        line,
        column,
        field: field.to_string(),
        msg,
    };
    let hl = t.header_line;
    if t.header[0] != "freq_hz" {
        return Err(format(
            hl,
            1,
            &t.header[0],
            "the first column must be `freq_hz`".into(),
        ));
    }
    let (mut outputs, mut inputs): (Vec<String>, Vec<String>) = (Vec::new(), Vec::new());
    let mut pairs: Vec<((usize, usize), PairColumns)> = Vec::new();
    for (c, field) in t.header.iter().enumerate().skip(1) {
        let bad = |msg: &str| format(hl, c + 1, field, msg.to_string());
        let (pair, kind) = field
            .rsplit_once('.')
            .ok_or_else(|| bad("expected `<y>/<u>.<re|im|mag|mag_db|phase_deg|coh|std>`"))?;
        let (y, u) = pair
            .split_once('/')
            .ok_or_else(|| bad("expected `<output>/<input>` before the suffix"))?;
        let index = |names: &mut Vec<String>, n: &str| match names.iter().position(|x| x == n) {
            Some(i) => i,
            None => {
                names.push(n.to_string());
                names.len() - 1
            }
        };
        let key = (index(&mut outputs, y), index(&mut inputs, u));
        let k = match pairs.iter().position(|(q, _)| *q == key) {
            Some(k) => k,
            None => {
                pairs.push((key, PairColumns::default()));
                pairs.len() - 1
            }
        };
        let pc = &mut pairs[k].1;
        let slot = match kind {
            "re" => &mut pc.re,
            "im" => &mut pc.im,
            "mag" => &mut pc.mag,
            "mag_db" => &mut pc.mag_db,
            "phase_deg" => &mut pc.phase_deg,
            "coh" => &mut pc.coh,
            "std" => &mut pc.std,
            _ => {
                return Err(bad(
                    "unknown suffix (re, im, mag, mag_db, phase_deg, coh, std)",
                ))
            }
        };
        if slot.replace(c).is_some() {
            return Err(bad("duplicated column"));
        }
    }
    let (p, m) = (outputs.len(), inputs.len());
    let nf = t.row_lines.len();
    let mut h = vec![Mat::<Complex64>::zeros(p, m); nf];
    let with_coh = pairs.iter().filter(|(_, pc)| pc.coh.is_some()).count();
    let mut coherence = (with_coh > 0).then(|| vec![Mat::<f64>::zeros(p, m); nf]);
    let with_std = pairs.iter().filter(|(_, pc)| pc.std.is_some()).count();
    let mut std = (with_std > 0).then(|| vec![Mat::<f64>::zeros(p, m); nf]);
    for i in 0..p {
        for j in 0..m {
            let name = format!("{}/{}", outputs[i], inputs[j]);
            let Some((_, pc)) = pairs.iter().find(|(q, _)| *q == (i, j)) else {
                return Err(format(
                    hl,
                    1,
                    &name,
                    "pair missing: every output needs a column set for every input".into(),
                ));
            };
            let col = |c: usize| &t.columns[c];
            match (pc.re, pc.im, pc.mag, pc.mag_db, pc.phase_deg) {
                (Some(re), Some(im), None, None, None) => {
                    for (hk, (&a, &b)) in h.iter_mut().zip(col(re).iter().zip(col(im))) {
                        hk[(i, j)] = Complex64::new(a, b);
                    }
                }
                (None, None, Some(mg), None, Some(ph)) | (None, None, None, Some(mg), Some(ph)) => {
                    let db = pc.mag_db.is_some();
                    for (hk, (&g, &phi)) in h.iter_mut().zip(col(mg).iter().zip(col(ph))) {
                        let a = if db { 10f64.powf(g / 20.0) } else { g };
                        hk[(i, j)] = Complex64::from_polar(a, phi.to_radians());
                    }
                }
                _ => {
                    return Err(format(
                        hl,
                        1,
                        &name,
                        "give exactly `.re` + `.im`, or `.mag` or `.mag_db` + `.phase_deg`".into(),
                    ))
                }
            }
            if let Some(coh) = &mut coherence {
                let Some(c) = pc.coh else {
                    return Err(format(
                        hl,
                        1,
                        &format!("{name}.coh"),
                        "coherence is given for some pairs but not this one".into(),
                    ));
                };
                for (ck, &v) in coh.iter_mut().zip(&t.columns[c]) {
                    ck[(i, j)] = v;
                }
            }
            if let Some(sd) = &mut std {
                let Some(c) = pc.std else {
                    return Err(format(
                        hl,
                        1,
                        &format!("{name}.std"),
                        "std is given for some pairs but not this one".into(),
                    ));
                };
                for (k, (sk, &v)) in sd.iter_mut().zip(&t.columns[c]).enumerate() {
                    if v.is_nan() || v < 0.0 {
                        return Err(format(
                            t.row_lines[k],
                            c + 1,
                            &t.header[c],
                            format!("std {v} must be >= 0 or inf"),
                        ));
                    }
                    sk[(i, j)] = v;
                }
            }
        }
    }
    // Non-finite response values: name the line and column.
    for (c, field) in t.header.iter().enumerate() {
        if field.ends_with(".coh") || field.ends_with(".std") {
            continue;
        }
        if let Some(k) = t.columns[c].iter().position(|v| !v.is_finite()) {
            return Err(format(
                t.row_lines[k],
                c + 1,
                field,
                format!("value {} is not finite", t.columns[c][k]),
            ));
        }
    }
    let unit_comments = |prefix| {
        let names = if prefix == OUTPUT_UNIT {
            &outputs
        } else {
            &inputs
        };
        units::from_comments(&t.comments, prefix, names).map_err(|(line, msg)| {
            FrfFileError::Format {
                path: path.to_path_buf(),
                line,
                column: 1,
                field: format!("# {prefix}"),
                msg,
            }
        })
    };
    let (output_units, input_units) = (unit_comments(OUTPUT_UNIT)?, unit_comments(INPUT_UNIT)?);
    let frf = Frf::new(t.columns[0].clone(), outputs, inputs, h, coherence);
    let frf = match (frf, std) {
        (Ok(f), Some(sd)) => f.with_std(sd),
        (f, _) => f,
    }
    .and_then(|f| f.with_units(output_units, input_units));
    frf.map_err(|source| match source {
        FrfError::BadFrequency {
            index,
            value,
            problem,
        } => format(
            t.row_lines[index],
            1,
            "freq_hz",
            format!("{value} Hz {problem}"),
        ),
        source => FrfFileError::Frf {
            path: path.to_path_buf(),
            source,
        },
    })
}

/// The comment key prefix of an output's unit (`# output_unit.<name>=<unit>`, [`crate::units`]).
const OUTPUT_UNIT: &str = "output_unit";
/// The comment key prefix of an input's unit (`# input_unit.<name>=<unit>`).
const INPUT_UNIT: &str = "input_unit";

/// The FRF as CSV text in the re/im form (pairs ordered output-major), `.coh` and `.std` when
/// present.
/// `comments` become `# ` lines before the header, followed by the known units
/// (`# output_unit.<y>=...`, `# input_unit.<u>=...`).
pub fn frf_to_csv(frf: &Frf, comments: &[&str]) -> String {
    let (p, m) = (frf.noutputs(), frf.ninputs());
    let per_pair = 2 + usize::from(frf.coherence.is_some()) + usize::from(frf.std.is_some());
    let mut s = String::with_capacity(24 * (1 + per_pair * p * m) * (frf.nfreqs() + 2));
    let unit_lines = [
        units::to_comments(OUTPUT_UNIT, &frf.outputs, &frf.output_units),
        units::to_comments(INPUT_UNIT, &frf.inputs, &frf.input_units),
    ]
    .concat();
    let unit_lines = unit_lines.iter().map(String::as_str);
    for c in comments.iter().copied().chain(unit_lines) {
        for l in c.lines() {
            s.push_str("# ");
            s.push_str(l);
            s.push('\n');
        }
    }
    s.push_str("freq_hz");
    for y in &frf.outputs {
        for u in &frf.inputs {
            s.push_str(&format!(",{y}/{u}.re,{y}/{u}.im"));
            if frf.coherence.is_some() {
                s.push_str(&format!(",{y}/{u}.coh"));
            }
            if frf.std.is_some() {
                s.push_str(&format!(",{y}/{u}.std"));
            }
        }
    }
    s.push('\n');
    for (k, &f) in frf.freqs_hz.iter().enumerate() {
        push_f64(&mut s, f);
        for i in 0..p {
            for j in 0..m {
                let v = frf.h[k][(i, j)];
                s.push(',');
                push_f64(&mut s, v.re);
                s.push(',');
                push_f64(&mut s, v.im);
                for c in [&frf.coherence, &frf.std].into_iter().flatten() {
                    s.push(',');
                    push_f64(&mut s, c[k][(i, j)]);
                }
            }
        }
        s.push('\n');
    }
    s
}

/// Write an FRF file atomically (see [`frf_to_csv`]).
pub fn write_frf(frf: &Frf, path: &Path, comments: &[&str]) -> Result<(), FrfFileError> {
    crate::fsio::write_atomic(path, frf_to_csv(frf, comments).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests;
