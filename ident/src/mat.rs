//! MATLAB MAT-file level 5 (v5, v6, v7) reader: numeric, char, struct and cell arrays; the
//! writer is [`mat_to_bytes`] / [`write_mat`], the FRF layout [`frf_to_mat`] / [`frf_from_mat`].
//!
//! Layout (MathWorks, "MAT-File Format", 2013): a 128-byte header (116 bytes of text, 8 bytes
//! of subsystem offset, version 0x0100, endian indicator `IM` little / `MI` big), then data
//! elements. Each element has an 8-byte tag (type, byte count) or, when the upper half of the
//! first word is nonzero, a 4-byte "small data element" tag with up to 4 bytes of data. Elements
//! are padded to 8 bytes, except `miCOMPRESSED` (zlib stream, inflated with `miniz_oxide`).
//! A `miMATRIX` holds array flags (class, complex flag), dimensions, the name, then per class:
//! real and imaginary parts (numeric), UTF-16/UTF-8 code units (char), field names and
//! per-element, per-field matrices (struct), or one matrix per element (cell). Every element is
//! stored column-major; numbers of every storage type are widened to `f64`.
//!
//! Version 7.3 files (HDF5 containers) are read by `v73` through a pure-Rust HDF5 reader:
//! numeric and char arrays and 1 x 1 structs (see there). Sparse arrays,
//! objects and function handles are reported as [`MatValue::Unsupported`]. Declared sizes are
//! checked against the bytes present, the inflated size is capped, and nesting is limited, so a
//! hostile file neither exhausts memory nor the stack.

mod frf;
mod record;
mod v73;
mod write;

pub use frf::{frf_from_mat, frf_to_mat, holds_frf};
pub use record::record_from_mat;
use std::path::{Path, PathBuf};
pub use write::{mat_to_bytes, write_mat, MatWriteError};

/// What went wrong reading a MAT file; always names the file, with a byte offset where it applies.
#[derive(Debug, thiserror::Error)]
pub enum MatError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a MAT v5 file: {msg}")]
    NotMat { path: PathBuf, msg: String },
    /// A v7.3 header without the HDF5 signature at byte 512.
    #[error("{path}: a MATLAB v7.3 header without its HDF5 part at byte 512 (truncated?)")]
    V73 { path: PathBuf },
    #[error("{path}: byte {offset}: {msg}")]
    Malformed {
        path: PathBuf,
        offset: usize,
        msg: String,
    },
}

/// Numeric storage class of a MATLAB array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumericClass {
    Double,
    Single,
    Int8,
    Uint8,
    Int16,
    Uint16,
    Int32,
    Uint32,
    Int64,
    Uint64,
}

/// One MATLAB array. Element data are column-major over `dims`.
#[derive(Clone, Debug, PartialEq)]
pub enum MatValue {
    Numeric {
        class: NumericClass,
        dims: Vec<usize>,
        re: Vec<f64>,
        im: Option<Vec<f64>>,
    },
    Char {
        dims: Vec<usize>,
        /// The characters, column-major (a row vector reads as its text).
        text: String,
    },
    Struct {
        dims: Vec<usize>,
        fields: Vec<String>,
        /// `elements[e][f]`: field `f` of element `e`.
        elements: Vec<Vec<MatValue>>,
    },
    Cell {
        dims: Vec<usize>,
        items: Vec<MatValue>,
    },
    /// Sparse, object, function handle, ...: the class code of the array flags.
    Unsupported { class: u8 },
}

impl MatValue {
    /// A real `double` array of `dims` (column-major `re`).
    pub fn real(dims: Vec<usize>, re: Vec<f64>) -> MatValue {
        MatValue::Numeric {
            class: NumericClass::Double,
            dims,
            re,
            im: None,
        }
    }

    /// A real `double` matrix.
    pub fn matrix(m: &faer::Mat<f64>) -> MatValue {
        let (r, c) = (m.nrows(), m.ncols());
        let re = (0..c)
            .flat_map(|j| (0..r).map(move |i| m[(i, j)]))
            .collect();
        MatValue::real(vec![r, c], re)
    }

    /// A `1 x n` char array.
    pub fn text(s: &str) -> MatValue {
        MatValue::Char {
            dims: vec![1, s.encode_utf16().count()],
            text: s.to_string(),
        }
    }

    /// A `1 x n` cell array of char arrays (channel names).
    pub fn names(v: &[String]) -> MatValue {
        MatValue::Cell {
            dims: vec![1, v.len()],
            items: v.iter().map(|s| MatValue::text(s)).collect(),
        }
    }

    /// Field `name` of struct element `index`.
    pub fn field(&self, index: usize, name: &str) -> Option<&MatValue> {
        match self {
            MatValue::Struct {
                fields, elements, ..
            } => {
                let f = fields.iter().position(|f| f == name)?;
                elements.get(index).map(|e| &e[f])
            }
            _ => None,
        }
    }

    /// The text of a char array.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            MatValue::Char { text, .. } => Some(text),
            _ => None,
        }
    }

    /// Dimensions of any array (empty for unsupported classes).
    pub fn dims(&self) -> &[usize] {
        match self {
            MatValue::Numeric { dims, .. }
            | MatValue::Char { dims, .. }
            | MatValue::Struct { dims, .. }
            | MatValue::Cell { dims, .. } => dims,
            MatValue::Unsupported { .. } => &[],
        }
    }
}

/// The variables of a MAT file in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct MatFile {
    pub variables: Vec<(String, MatValue)>,
}

impl MatFile {
    /// The variable called `name`.
    pub fn get(&self, name: &str) -> Option<&MatValue> {
        self.variables
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }
}

/// Read a MAT file.
pub fn read_mat(path: &Path) -> Result<MatFile, MatError> {
    let bytes = std::fs::read(path).map_err(|source| MatError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_mat(&bytes, path)
}

/// Largest inflated size of one compressed variable (1 GiB).
const MAX_INFLATED: usize = 1 << 30;
/// Deepest nesting of cells and structs.
const MAX_DEPTH: usize = 32;

const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;
const MI_UTF32: u32 = 18;

/// Parse MAT bytes; `path` is used in messages only.
pub fn parse_mat(bytes: &[u8], path: &Path) -> Result<MatFile, MatError> {
    let not_mat = |msg: &str| MatError::NotMat {
        path: path.to_path_buf(),
        msg: msg.into(),
    };
    if bytes.len() >= 520 && &bytes[512..520] == b"\x89HDF\r\n\x1a\n" {
        return v73::parse_v73(bytes, path);
    }
    if bytes.len() < 128 {
        return Err(not_mat("shorter than the 128-byte header"));
    }
    if bytes.starts_with(b"MATLAB 7.3") {
        return Err(MatError::V73 {
            path: path.to_path_buf(),
        });
    }
    if !bytes.starts_with(b"MATLAB 5.0 MAT-file") {
        return Err(not_mat(
            "the header does not start with `MATLAB 5.0 MAT-file` (MAT v4 and other formats are not read)",
        ));
    }
    let big = match &bytes[126..128] {
        b"IM" => false,
        b"MI" => true,
        _ => return Err(not_mat("endian indicator is neither `IM` nor `MI`")),
    };
    let top = Reader {
        bytes,
        base: 0,
        big,
        path,
    };
    let mut variables = Vec::new();
    let mut pos = 128;
    while pos < bytes.len() {
        // Some writers pad the end of the file.
        if bytes[pos..].iter().all(|&b| b == 0) {
            break;
        }
        let tag = top.tag(pos)?;
        let next = if tag.small {
            pos + 8
        } else if tag.ty == MI_COMPRESSED {
            tag.data + tag.len
        } else {
            tag.data + pad8(tag.len)
        };
        match tag.ty {
            MI_COMPRESSED => {
                let inflated = top.inflate(&tag)?;
                let inner = Reader {
                    bytes: &inflated,
                    base: tag.data,
                    big,
                    path,
                };
                let t = inner.tag(0)?;
                if t.ty != MI_MATRIX {
                    return Err(inner.err(
                        0,
                        format!("compressed element of type {} is not a matrix", t.ty),
                    ));
                }
                variables.push(inner.matrix(&t, 0)?);
            }
            MI_MATRIX => variables.push(top.matrix(&tag, 0)?),
            other => {
                return Err(top.err(
                    pos,
                    format!("top-level element of type {other} is not a matrix"),
                ))
            }
        }
        pos = next.min(bytes.len());
    }
    Ok(MatFile { variables })
}

fn pad8(n: usize) -> usize {
    n.div_ceil(8) * 8
}

/// A tag: data type, byte count, where the data start, small-element form.
struct Tag {
    ty: u32,
    len: usize,
    data: usize,
    small: bool,
}

/// A byte buffer (the file, or one inflated variable whose offsets are reported relative to
/// the compressed element at `base`).
struct Reader<'a> {
    bytes: &'a [u8],
    base: usize,
    big: bool,
    path: &'a Path,
}

impl Reader<'_> {
    fn err(&self, at: usize, msg: String) -> MatError {
        MatError::Malformed {
            path: self.path.to_path_buf(),
            offset: self.base + at,
            msg: if self.base > 0 {
                format!("{msg} (at byte {at} of the inflated variable)")
            } else {
                msg
            },
        }
    }

    fn u32_at(&self, at: usize) -> Result<u32, MatError> {
        let b: [u8; 4] = self
            .bytes
            .get(at..at + 4)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| self.err(at, "truncated: the file ends inside a tag".into()))?;
        Ok(if self.big {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    fn tag(&self, at: usize) -> Result<Tag, MatError> {
        let w = self.u32_at(at)?;
        let (ty, len, data, small) = if w >> 16 != 0 {
            (w & 0xFFFF, (w >> 16) as usize, at + 4, true)
        } else {
            (w, self.u32_at(at + 4)? as usize, at + 8, false)
        };
        if small && len > 4 {
            return Err(self.err(
                at,
                format!("small data element declares {len} bytes (at most 4)"),
            ));
        }
        if data + len > self.bytes.len() {
            return Err(self.err(
                at,
                format!(
                    "truncated: element declares {len} bytes, {} remain",
                    self.bytes.len().saturating_sub(data)
                ),
            ));
        }
        Ok(Tag {
            ty,
            len,
            data,
            small,
        })
    }

    fn inflate(&self, tag: &Tag) -> Result<Vec<u8>, MatError> {
        let src = &self.bytes[tag.data..tag.data + tag.len];
        // Deflate cannot expand more than 1032:1.
        let limit = src
            .len()
            .saturating_mul(1032)
            .saturating_add(1024)
            .min(MAX_INFLATED);
        miniz_oxide::inflate::decompress_to_vec_zlib_with_limit(src, limit).map_err(|e| {
            self.err(
                tag.data,
                format!("compressed variable cannot be inflated: {:?}", e.status),
            )
        })
    }

    /// Position after a sub-element.
    fn after(t: &Tag) -> usize {
        if t.small {
            t.data + 4
        } else {
            t.data + pad8(t.len)
        }
    }

    fn ints(&self, t: &Tag, what: &str) -> Result<Vec<i64>, MatError> {
        let vals = self.numbers(t, what)?;
        Ok(vals.iter().map(|&v| v as i64).collect())
    }

    /// The numbers of a numeric element, widened to f64.
    fn numbers(&self, t: &Tag, what: &str) -> Result<Vec<f64>, MatError> {
        let d = &self.bytes[t.data..t.data + t.len];
        let big = self.big;
        macro_rules! conv {
            ($ty:ty, $n:expr) => {{
                if !d.chunks_exact($n).remainder().is_empty() {
                    return Err(self.err(
                        t.data,
                        format!(
                            "{what}: {} bytes is not a whole number of {}-byte values",
                            d.len(),
                            $n
                        ),
                    ));
                }
                d.chunks_exact($n)
                    .map(|c| {
                        let a: [u8; $n] = c.try_into().expect("exact chunk");
                        (if big {
                            <$ty>::from_be_bytes(a)
                        } else {
                            <$ty>::from_le_bytes(a)
                        }) as f64
                    })
                    .collect()
            }};
        }
        Ok(match t.ty {
            MI_INT8 => conv!(i8, 1),
            MI_UINT8 | MI_UTF8 => conv!(u8, 1),
            MI_INT16 => conv!(i16, 2),
            MI_UINT16 | MI_UTF16 => conv!(u16, 2),
            MI_INT32 => conv!(i32, 4),
            MI_UINT32 | MI_UTF32 => conv!(u32, 4),
            MI_SINGLE => conv!(f32, 4),
            MI_DOUBLE => conv!(f64, 8),
            MI_INT64 => conv!(i64, 8),
            MI_UINT64 => conv!(u64, 8),
            other => {
                return Err(self.err(t.data, format!("{what}: data type {other} is not numeric")))
            }
        })
    }

    /// Parse the miMATRIX whose tag is `m`: its name and value.
    fn matrix(&self, m: &Tag, depth: usize) -> Result<(String, MatValue), MatError> {
        if m.ty != MI_MATRIX {
            return Err(self.err(
                m.data,
                format!("expected a matrix element, found type {}", m.ty),
            ));
        }
        if depth > MAX_DEPTH {
            return Err(self.err(
                m.data,
                format!("cells/structs nested deeper than {MAX_DEPTH}"),
            ));
        }
        let end = m.data + m.len;
        // An empty miMATRIX (no bytes) is an empty double array, e.g. an unset struct field.
        if m.len == 0 {
            return Ok((
                String::new(),
                MatValue::Numeric {
                    class: NumericClass::Double,
                    dims: vec![0, 0],
                    re: Vec::new(),
                    im: None,
                },
            ));
        }
        let within = |t: &Tag, what: &str| -> Result<(), MatError> {
            if t.data + t.len > end {
                Err(self.err(t.data, format!("{what} runs past the end of its matrix")))
            } else {
                Ok(())
            }
        };
        let flags_tag = self.tag(m.data)?;
        within(&flags_tag, "array flags")?;
        if flags_tag.len < 4 {
            return Err(self.err(m.data, "array flags shorter than 4 bytes".into()));
        }
        let flags = self.u32_at(flags_tag.data)?;
        let class = (flags & 0xFF) as u8;
        let complex = flags & 0x800 != 0;
        let dims_tag = self.tag(Self::after(&flags_tag))?;
        within(&dims_tag, "dimensions")?;
        let dims_raw = self.ints(&dims_tag, "dimensions")?;
        if dims_raw.len() < 2 || dims_raw.iter().any(|&d| d < 0) {
            return Err(self.err(dims_tag.data, format!("invalid dimensions {dims_raw:?}")));
        }
        let dims: Vec<usize> = dims_raw.iter().map(|&d| d as usize).collect();
        let count = dims
            .iter()
            .try_fold(1usize, |a, &d| a.checked_mul(d))
            .ok_or_else(|| self.err(dims_tag.data, "dimensions overflow".into()))?;
        let name_tag = self.tag(Self::after(&dims_tag))?;
        within(&name_tag, "name")?;
        let name =
            String::from_utf8_lossy(&self.bytes[name_tag.data..name_tag.data + name_tag.len])
                .trim_end_matches('\0')
                .to_string();
        let mut pos = Self::after(&name_tag);
        // Every cell or struct element takes at least its 8-byte tag: refuse counts the
        // matrix cannot hold before allocating for them.
        let check_count = |at: usize| {
            if count > end.saturating_sub(at) / 8 {
                Err(self.err(
                    at,
                    format!(
                        "{count} elements declared, only {} bytes remain in the matrix",
                        end.saturating_sub(at)
                    ),
                ))
            } else {
                Ok(())
            }
        };
        let value = match class {
            1 | 2 => {
                // cell (1) / struct (2)
                if class == 2 {
                    let len_tag = self.tag(pos)?;
                    within(&len_tag, "field name length")?;
                    let flen = *self
                        .ints(&len_tag, "field name length")?
                        .first()
                        .ok_or_else(|| {
                            self.err(len_tag.data, "field name length missing".into())
                        })?;
                    let names_tag = self.tag(Self::after(&len_tag))?;
                    within(&names_tag, "field names")?;
                    pos = Self::after(&names_tag);
                    if flen <= 0 || names_tag.len as i64 % flen != 0 {
                        return Err(self.err(
                            names_tag.data,
                            format!(
                                "field names of {} bytes do not split into names of {flen}",
                                names_tag.len
                            ),
                        ));
                    }
                    let raw = &self.bytes[names_tag.data..names_tag.data + names_tag.len];
                    let fields: Vec<String> = raw
                        .chunks(flen as usize)
                        .map(|c| {
                            String::from_utf8_lossy(c)
                                .trim_end_matches('\0')
                                .to_string()
                        })
                        .collect();
                    if !fields.is_empty() {
                        check_count(pos)?;
                    }
                    let mut elements =
                        Vec::with_capacity(if fields.is_empty() { 0 } else { count });
                    for _ in 0..if fields.is_empty() { 0 } else { count } {
                        let mut e = Vec::with_capacity(fields.len());
                        for _ in &fields {
                            let t = self.tag(pos)?;
                            within(&t, "struct field")?;
                            e.push(self.matrix(&t, depth + 1)?.1);
                            pos = t.data + pad8(t.len);
                        }
                        elements.push(e);
                    }
                    MatValue::Struct {
                        dims,
                        fields,
                        elements,
                    }
                } else {
                    check_count(pos)?;
                    let mut items = Vec::with_capacity(count);
                    for _ in 0..count {
                        let t = self.tag(pos)?;
                        within(&t, "cell")?;
                        items.push(self.matrix(&t, depth + 1)?.1);
                        pos = t.data + pad8(t.len);
                    }
                    MatValue::Cell { dims, items }
                }
            }
            4 => {
                let t = self.tag(pos)?;
                within(&t, "char data")?;
                let text = match t.ty {
                    MI_UTF8 | MI_UINT8 | MI_INT8 => {
                        String::from_utf8_lossy(&self.bytes[t.data..t.data + t.len]).into_owned()
                    }
                    MI_UTF16 | MI_UINT16 | MI_INT16 => {
                        let units: Vec<u16> = self
                            .numbers(&t, "char data")?
                            .iter()
                            .map(|&u| u as u16)
                            .collect();
                        String::from_utf16_lossy(&units)
                    }
                    _ => self
                        .numbers(&t, "char data")?
                        .iter()
                        .map(|&u| char::from_u32(u as u32).unwrap_or('\u{fffd}'))
                        .collect(),
                };
                MatValue::Char { dims, text }
            }
            6..=15 => {
                let class = match class {
                    6 => NumericClass::Double,
                    7 => NumericClass::Single,
                    8 => NumericClass::Int8,
                    9 => NumericClass::Uint8,
                    10 => NumericClass::Int16,
                    11 => NumericClass::Uint16,
                    12 => NumericClass::Int32,
                    13 => NumericClass::Uint32,
                    14 => NumericClass::Int64,
                    _ => NumericClass::Uint64,
                };
                let part = |at: usize, what: &str| -> Result<(Vec<f64>, usize), MatError> {
                    let t = self.tag(at)?;
                    within(&t, what)?;
                    let v = self.numbers(&t, what)?;
                    if v.len() != count {
                        return Err(self.err(
                            t.data,
                            format!("{what}: {} values for {count} elements {dims:?}", v.len()),
                        ));
                    }
                    Ok((v, Self::after(&t)))
                };
                let (re, next) = part(pos, "real part")?;
                let im = if complex {
                    Some(part(next, "imaginary part")?.0)
                } else {
                    None
                };
                MatValue::Numeric {
                    class,
                    dims,
                    re,
                    im,
                }
            }
            c => MatValue::Unsupported { class: c },
        };
        Ok((name, value))
    }
}

#[cfg(test)]
mod tests;
