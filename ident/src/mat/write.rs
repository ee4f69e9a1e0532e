//! MAT-file level 5 writer: the inverse of [`super::parse_mat`] for what it reads back, in the
//! layout MATLAB's `save -v6` writes (MathWorks, "MAT-File Format", 2013), uncompressed and
//! little-endian, readable by MATLAB, Octave and `scipy.io.loadmat`.
//!
//! A 128-byte header (text, 8 zero bytes of subsystem offset, version `0x0100`, `IM`), then
//! one `miMATRIX` element per variable: array flags (class, complex flag), dimensions
//! (`miINT32`), the name (`miINT8`, empty inside cells and structs), then per class: the real
//! and imaginary parts as `miDOUBLE` (every numeric array is written as `double`), UTF-16 code
//! units as `miUINT16` (char), the field-name length, the names padded with NULs and one
//! nameless matrix per element and field (struct), one nameless matrix per element (cell).
//! Every sub-element is padded to 8 bytes. Element data are column-major over the dimensions,
//! as in [`MatValue`].

use super::{MatFile, MatValue, MI_DOUBLE, MI_INT32, MI_INT8, MI_MATRIX, MI_UINT16, MI_UINT32};
use crate::fsio::WriteError;
use std::path::Path;

/// Why a [`MatFile`] cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum MatWriteError {
    /// A variable or field name is not a MATLAB identifier (a letter, then letters, digits and
    /// `_`, at most 63 characters).
    #[error("`{0}` is not a MATLAB name (a letter, then letters, digits or `_`, at most 63)")]
    BadName(String),
    /// The data do not fill the dimensions.
    #[error("variable `{name}`: {len} values for dimensions {dims:?}")]
    Shape {
        name: String,
        len: usize,
        dims: Vec<usize>,
    },
    /// A value the writer has no layout for (sparse, objects).
    #[error("variable `{0}`: unsupported array class")]
    Unsupported(String),
    /// An element larger than the format's 32-bit byte counts.
    #[error("variable `{0}`: larger than 4 GiB, the MAT v5 limit")]
    TooLarge(String),
    #[error(transparent)]
    Write(#[from] WriteError),
}

const MX_CELL: u32 = 1;
const MX_STRUCT: u32 = 2;
const MX_CHAR: u32 = 4;
const MX_DOUBLE: u32 = 6;
const COMPLEX_FLAG: u32 = 1 << 11;
/// Longest MATLAB identifier.
const MAX_NAME: usize = 63;

fn check_name(name: &str) -> Result<(), MatWriteError> {
    let mut chars = name.chars();
    let ok = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name.len() <= MAX_NAME;
    if ok {
        Ok(())
    } else {
        Err(MatWriteError::BadName(name.to_string()))
    }
}

/// The bytes of a MAT v5 file holding `file`'s variables in order.
pub fn mat_to_bytes(file: &MatFile) -> Result<Vec<u8>, MatWriteError> {
    let mut out = Vec::new();
    let mut text = b"MATLAB 5.0 MAT-file, Platform: avc, Created by: avc".to_vec();
    text.resize(116, b' ');
    out.extend_from_slice(&text);
    out.extend_from_slice(&[0; 8]);
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    for (name, value) in &file.variables {
        check_name(name)?;
        matrix(&mut out, name, name, value)?;
    }
    Ok(out)
}

/// Write `file` to `path` atomically ([`crate::fsio::write_atomic`]).
pub fn write_mat(path: &Path, file: &MatFile) -> Result<(), MatWriteError> {
    crate::fsio::write_atomic(path, &mat_to_bytes(file)?)?;
    Ok(())
}

/// Append one sub-element: tag, data, padding to 8 bytes.
fn element(out: &mut Vec<u8>, ty: u32, data: &[u8]) {
    out.extend_from_slice(&ty.to_le_bytes());
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out.resize(out.len().next_multiple_of(8), 0);
}

fn doubles(x: &[f64]) -> Vec<u8> {
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Append the `miMATRIX` of `value` named `name` (`""` inside cells and structs); `var` names
/// the top-level variable in errors.
fn matrix(out: &mut Vec<u8>, var: &str, name: &str, value: &MatValue) -> Result<(), MatWriteError> {
    let start = out.len();
    out.extend_from_slice(&MI_MATRIX.to_le_bytes());
    out.extend_from_slice(&[0; 4]); // byte count, set below
    let dims = value.dims();
    let count: usize = dims.iter().product();
    let shape = |len: usize| MatWriteError::Shape {
        name: var.to_string(),
        len,
        dims: dims.to_vec(),
    };
    let flags = |class: u32| [class.to_le_bytes(), [0; 4]].concat();
    let class = match value {
        MatValue::Numeric { im, .. } => MX_DOUBLE | if im.is_some() { COMPLEX_FLAG } else { 0 },
        MatValue::Char { .. } => MX_CHAR,
        MatValue::Struct { .. } => MX_STRUCT,
        MatValue::Cell { .. } => MX_CELL,
        MatValue::Unsupported { .. } => return Err(MatWriteError::Unsupported(var.to_string())),
    };
    element(out, MI_UINT32, &flags(class));
    let dim_bytes: Vec<u8> = dims
        .iter()
        .map(|&d| i32::try_from(d).map_err(|_| MatWriteError::TooLarge(var.to_string())))
        .collect::<Result<Vec<i32>, _>>()?
        .iter()
        .flat_map(|d| d.to_le_bytes())
        .collect();
    element(out, MI_INT32, &dim_bytes);
    element(out, MI_INT8, name.as_bytes());
    match value {
        MatValue::Numeric { re, im, .. } => {
            if re.len() != count || im.as_ref().is_some_and(|im| im.len() != count) {
                return Err(shape(re.len()));
            }
            element(out, MI_DOUBLE, &doubles(re));
            if let Some(im) = im {
                element(out, MI_DOUBLE, &doubles(im));
            }
        }
        MatValue::Char { text, .. } => {
            let units: Vec<u16> = text.encode_utf16().collect();
            if units.len() != count {
                return Err(shape(units.len()));
            }
            let bytes: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
            element(out, MI_UINT16, &bytes);
        }
        MatValue::Struct {
            fields, elements, ..
        } => {
            if elements.len() != count || elements.iter().any(|e| e.len() != fields.len()) {
                return Err(shape(elements.len()));
            }
            let width = fields.iter().map(|f| f.len()).max().unwrap_or(0) + 1;
            element(out, MI_INT32, &(width as i32).to_le_bytes());
            let mut names = Vec::with_capacity(width * fields.len());
            for f in fields {
                check_name(f)?;
                names.extend_from_slice(f.as_bytes());
                names.resize(names.len() + width - f.len(), 0);
            }
            element(out, MI_INT8, &names);
            for v in elements.iter().flatten() {
                matrix(out, var, "", v)?;
            }
        }
        MatValue::Cell { items, .. } => {
            if items.len() != count {
                return Err(shape(items.len()));
            }
            for v in items {
                matrix(out, var, "", v)?;
            }
        }
        MatValue::Unsupported { .. } => unreachable!("refused above"),
    }
    let len = u32::try_from(out.len() - start - 8)
        .map_err(|_| MatWriteError::TooLarge(var.to_string()))?;
    out[start + 4..start + 8].copy_from_slice(&len.to_le_bytes());
    Ok(())
}
