//! NI TDMS (LabVIEW Technical Data Management Streaming) reader: groups, channels, their
//! properties and numeric raw data.
//!
//! Layout (NI, "TDMS File Format Internal Structure", 2023): a sequence of segments. Each
//! starts with a 28-byte lead-in: the tag `TDSm`, the table-of-contents mask (little-endian;
//! bit 1 metadata, 2 new object list, 3 raw data, 5 interleaved, 6 big-endian, 7 DAQmx),
//! then in the segment's byte order (as npTDMS reads it) the version (4712 or 4713), the
//! offset of the next segment and the length of the metadata, both counted from the end of
//! the lead-in (`0xFFFF_FFFF_FFFF_FFFF` for a segment the writer
//! did not finish: it runs to the end of the file). The metadata, in the segment's byte
//! order, list objects by path (`/'group'/'channel'`, `''` for a quote), each with its raw data
//! index (`0xFFFF_FFFF`: no data; `0`: the same as in the previous segment; otherwise data
//! type, dimension 1, value count and, for strings, the byte count) and properties (name,
//! type, value). Without the new-object-list bit a segment's objects update or extend the
//! previous segment's list; without the metadata bit the previous list is used as it is.
//! The raw data are one or more chunks of the listed channels' values, channel after channel
//! (contiguous) or value by value across the channels (interleaved).
//!
//! Numeric channels (signed and unsigned 8-64 bit integers, single and double floats, with or
//! without units) are widened to `f64`; strings, booleans, timestamps and complex values are
//! skipped (their count is kept), DAQmx raw data and extended floats are refused. Every count
//! and offset is checked against the bytes present, so a hostile file neither reads out of
//! bounds nor allocates more than its size allows.

mod record;
#[cfg(test)]
mod tests;

pub use record::record_from_tdms;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What went wrong reading a TDMS file; always names the file, with a byte offset where it
/// applies.
#[derive(Debug, thiserror::Error)]
pub enum TdmsError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a TDMS file: {msg}")]
    NotTdms { path: PathBuf, msg: String },
    #[error("{path}: byte {offset}: {msg}")]
    Malformed {
        path: PathBuf,
        offset: usize,
        msg: String,
    },
}

/// A property value.
#[derive(Clone, Debug, PartialEq)]
pub enum Property {
    Number(f64),
    Text(String),
    Bool(bool),
    /// Seconds since 1904-01-01 UTC and the positive fraction in units of 2^-64 s.
    Time {
        seconds: i64,
        fraction: u64,
    },
}

/// One channel: its group, name, properties, and its values when numeric.
#[derive(Clone, Debug, PartialEq)]
pub struct TdmsChannel {
    pub group: String,
    pub name: String,
    pub properties: Vec<(String, Property)>,
    /// The TDMS data type code of the raw data (0 for a channel without data).
    pub data_type: u32,
    /// The values, widened to `f64` (numeric channels only).
    pub values: Vec<f64>,
    /// How many values the file holds (also for skipped, non-numeric channels).
    pub count: u64,
}

impl TdmsChannel {
    /// The property `name`.
    pub fn property(&self, name: &str) -> Option<&Property> {
        self.properties
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }

    /// The unit (`unit_string`), if the channel has one.
    pub fn unit(&self) -> Option<&str> {
        match self.property("unit_string")? {
            Property::Text(s) if !s.is_empty() => Some(s),
            _ => None,
        }
    }

    /// Whether the raw data are numeric (read into `values`).
    pub fn is_numeric(&self) -> bool {
        value_size(self.data_type).is_some_and(|(_, numeric)| numeric)
    }
}

/// The channels of a TDMS file, in the order they first appear.
#[derive(Clone, Debug, PartialEq)]
pub struct TdmsFile {
    pub channels: Vec<TdmsChannel>,
}

impl TdmsFile {
    /// The channel `group/name`, or the only channel called `name`.
    pub fn channel(&self, group: Option<&str>, name: &str) -> Option<&TdmsChannel> {
        let mut hits = self
            .channels
            .iter()
            .filter(|c| c.name == name && group.is_none_or(|g| c.group == g));
        let first = hits.next()?;
        hits.next().is_none().then_some(first)
    }
}

/// Read a TDMS file.
pub fn read_tdms(path: &Path) -> Result<TdmsFile, TdmsError> {
    let bytes = std::fs::read(path).map_err(|source| TdmsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_tdms(&bytes, path)
}

const TOC_META: u32 = 1 << 1;
const TOC_NEW_LIST: u32 = 1 << 2;
const TOC_RAW: u32 = 1 << 3;
const TOC_INTERLEAVED: u32 = 1 << 5;
const TOC_BIG_ENDIAN: u32 = 1 << 6;
const TOC_DAQMX: u32 = 1 << 7;
const LEAD_IN: usize = 28;
const TY_STRING: u32 = 0x20;
const NO_DATA: u32 = 0xFFFF_FFFF;
const SAME_AS_BEFORE: u32 = 0;

/// Byte size of one value of a data type, and whether it is numeric (read as `f64`).
fn value_size(ty: u32) -> Option<(usize, bool)> {
    Some(match ty {
        1 | 5 => (1, true),
        2 | 6 => (2, true),
        3 | 7 | 9 | 0x19 => (4, true),
        4 | 8 | 10 | 0x1A => (8, true),
        0x21 => (1, false),
        0x44 => (16, false),
        0x08_000C => (8, false),
        0x10_000D => (16, false),
        _ => return None,
    })
}

/// The raw data of one object in one chunk.
#[derive(Clone, Copy, Debug)]
struct RawIndex {
    ty: u32,
    count: u64,
    bytes: u64,
}

/// An object of the file: its path components, properties and data.
struct Object {
    path: Vec<String>,
    properties: Vec<(String, Property)>,
    last_index: Option<RawIndex>,
    data_type: u32,
    values: Vec<f64>,
    count: u64,
}

/// A cursor over one segment's bytes in its byte order.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    end: usize,
    big: bool,
    path: &'a Path,
}

impl Cursor<'_> {
    fn err(&self, at: usize, msg: String) -> TdmsError {
        TdmsError::Malformed {
            path: self.path.to_path_buf(),
            offset: at,
            msg,
        }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], TdmsError> {
        if self.end - self.pos < N {
            return Err(self.err(
                self.pos,
                "truncated: the metadata end inside a value".into(),
            ));
        }
        let mut b: [u8; N] = self.bytes[self.pos..self.pos + N]
            .try_into()
            .unwrap_or([0; N]);
        if self.big {
            b.reverse();
        }
        self.pos += N;
        Ok(b)
    }

    fn u32(&mut self) -> Result<u32, TdmsError> {
        Ok(u32::from_le_bytes(self.take()?))
    }

    fn u64(&mut self) -> Result<u64, TdmsError> {
        Ok(u64::from_le_bytes(self.take()?))
    }

    fn string(&mut self) -> Result<String, TdmsError> {
        let at = self.pos;
        let n = self.u32()? as usize;
        if self.end - self.pos < n {
            return Err(self.err(at, format!("string of {n} bytes runs past the metadata")));
        }
        let s = String::from_utf8_lossy(&self.bytes[self.pos..self.pos + n]).into_owned();
        self.pos += n;
        Ok(s)
    }

    fn property(&mut self) -> Result<Property, TdmsError> {
        let at = self.pos;
        let ty = self.u32()?;
        Ok(match ty {
            TY_STRING => Property::Text(self.string()?),
            0x21 => Property::Bool(self.take::<1>()?[0] != 0),
            0x44 => {
                let fraction = self.u64()?;
                let seconds = self.u64()? as i64;
                Property::Time { seconds, fraction }
            }
            _ => match value_size(ty) {
                Some((n, true)) => {
                    let b = self.bytes_of(n)?;
                    Property::Number(decode(ty, &b, false))
                }
                _ => return Err(self.err(at, format!("property of unsupported type {ty:#x}"))),
            },
        })
    }

    /// `n` bytes in little-endian order (swapped if the segment is big-endian).
    fn bytes_of(&mut self, n: usize) -> Result<Vec<u8>, TdmsError> {
        Ok(match n {
            1 => self.take::<1>()?.to_vec(),
            2 => self.take::<2>()?.to_vec(),
            4 => self.take::<4>()?.to_vec(),
            _ => self.take::<8>()?.to_vec(),
        })
    }
}

/// One value of numeric type `ty` from its bytes (`big`: in big-endian order).
fn decode(ty: u32, b: &[u8], big: bool) -> f64 {
    macro_rules! num {
        ($t:ty) => {{
            const N: usize = std::mem::size_of::<$t>();
            let mut a = [0u8; N];
            a.copy_from_slice(&b[..N]);
            if big {
                <$t>::from_be_bytes(a) as f64
            } else {
                <$t>::from_le_bytes(a) as f64
            }
        }};
    }
    match ty {
        1 => num!(i8),
        2 => num!(i16),
        3 => num!(i32),
        4 => num!(i64),
        5 => num!(u8),
        6 => num!(u16),
        7 => num!(u32),
        8 => num!(u64),
        9 | 0x19 => num!(f32),
        _ => num!(f64),
    }
}

/// `/'group'/'channel'` -> `["group", "channel"]`, `/` -> `[]`.
fn split_path(p: &str) -> Option<Vec<String>> {
    let mut parts = Vec::new();
    if p == "/" {
        return Some(parts);
    }
    let mut chars = p.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '/' || chars.next() != Some('\'') {
            return None;
        }
        let mut s = String::new();
        loop {
            match chars.next()? {
                '\'' if chars.peek() == Some(&'\'') => {
                    chars.next();
                    s.push('\'');
                }
                '\'' => break,
                c => s.push(c),
            }
        }
        parts.push(s);
    }
    (!p.is_empty()).then_some(parts)
}

/// Parse TDMS bytes; `path` is used in messages only.
pub fn parse_tdms(bytes: &[u8], path: &Path) -> Result<TdmsFile, TdmsError> {
    if !bytes.starts_with(b"TDSm") {
        return Err(TdmsError::NotTdms {
            path: path.to_path_buf(),
            msg: "the file does not start with the segment tag `TDSm`".into(),
        });
    }
    let mut objects: Vec<Object> = Vec::new();
    let mut by_path: HashMap<String, usize> = HashMap::new();
    // The current object list: object index and its raw data index in this segment.
    let mut list: Vec<(usize, Option<RawIndex>)> = Vec::new();
    let mut pos = 0;
    let malformed = |offset: usize, msg: String| TdmsError::Malformed {
        path: path.to_path_buf(),
        offset,
        msg,
    };
    while pos < bytes.len() {
        if bytes.len() - pos < LEAD_IN {
            return Err(malformed(
                pos,
                "truncated segment lead-in (28 bytes)".into(),
            ));
        }
        if &bytes[pos..pos + 4] != b"TDSm" {
            return Err(malformed(pos, "expected the segment tag `TDSm`".into()));
        }
        let toc = u32::from_le_bytes(bytes[pos + 4..pos + 8].try_into().unwrap_or([0; 4]));
        let mut lead = Cursor {
            bytes,
            pos: pos + 8,
            end: pos + LEAD_IN,
            big: toc & TOC_BIG_ENDIAN != 0,
            path,
        };
        let version = lead.u32()?;
        if version != 4712 && version != 4713 {
            return Err(malformed(
                pos + 8,
                format!("version {version} (4712 or 4713 expected)"),
            ));
        }
        if toc & TOC_DAQMX != 0 {
            return Err(malformed(
                pos + 4,
                "DAQmx raw data are not supported".into(),
            ));
        }
        let body = pos + LEAD_IN;
        let remaining = (bytes.len() - body) as u64;
        let next = lead.u64()?;
        let seg_len = if next == u64::MAX || next > remaining {
            remaining
        } else {
            next
        } as usize;
        let meta_len = lead.u64()?;
        if meta_len > seg_len as u64 {
            return Err(malformed(
                pos + 20,
                format!("metadata of {meta_len} bytes in a segment of {seg_len}"),
            ));
        }
        let seg_end = body + seg_len;
        let raw_start = body + meta_len as usize;
        let mut cur = Cursor {
            bytes,
            pos: body,
            end: raw_start,
            big: toc & TOC_BIG_ENDIAN != 0,
            path,
        };
        if toc & TOC_META != 0 {
            if toc & TOC_NEW_LIST != 0 {
                list.clear();
            }
            let n = cur.u32()? as usize;
            // Each object takes at least 12 bytes: no allocation beyond what the bytes hold.
            if n > (cur.end - cur.pos) / 12 {
                return Err(cur.err(cur.pos - 4, format!("{n} objects do not fit the metadata")));
            }
            for _ in 0..n {
                let at = cur.pos;
                let p = cur.string()?;
                let parts = split_path(&p).ok_or_else(|| {
                    cur.err(at, format!("object path `{p}` is not `/'group'/'channel'`"))
                })?;
                let o = *by_path.entry(p).or_insert_with(|| {
                    objects.push(Object {
                        path: parts,
                        properties: Vec::new(),
                        last_index: None,
                        data_type: 0,
                        values: Vec::new(),
                        count: 0,
                    });
                    objects.len() - 1
                });
                let at = cur.pos;
                let index = match cur.u32()? {
                    NO_DATA => None,
                    SAME_AS_BEFORE => Some(objects[o].last_index.ok_or_else(|| {
                        cur.err(
                            at,
                            "raw data index `same as before` for an object without one".into(),
                        )
                    })?),
                    0x6912_0000 | 0x6913_0000 => {
                        return Err(cur.err(at, "DAQmx raw data are not supported".into()))
                    }
                    _ => {
                        let ty = cur.u32()?;
                        let dim = cur.u32()?;
                        let count = cur.u64()?;
                        if dim != 1 {
                            return Err(cur.err(at, format!("array dimension {dim} (1 expected)")));
                        }
                        let bytes = if ty == TY_STRING {
                            cur.u64()?
                        } else {
                            let (size, _) = value_size(ty).ok_or_else(|| {
                                cur.err(at, format!("raw data of unsupported type {ty:#x}"))
                            })?;
                            count.checked_mul(size as u64).ok_or_else(|| {
                                cur.err(at, format!("{count} values overflow the size"))
                            })?
                        };
                        Some(RawIndex { ty, count, bytes })
                    }
                };
                if let Some(ix) = index {
                    let obj = &mut objects[o];
                    if obj.data_type != 0 && obj.data_type != ix.ty {
                        return Err(cur.err(
                            at,
                            format!(
                                "data type changes from {:#x} to {:#x}",
                                obj.data_type, ix.ty
                            ),
                        ));
                    }
                    obj.data_type = ix.ty;
                    obj.last_index = Some(ix);
                }
                match list.iter_mut().find(|(k, _)| *k == o) {
                    Some(entry) => entry.1 = index,
                    None => list.push((o, index)),
                }
                let np = cur.u32()? as usize;
                if np > (cur.end - cur.pos) / 8 {
                    return Err(cur.err(
                        cur.pos - 4,
                        format!("{np} properties do not fit the metadata"),
                    ));
                }
                for _ in 0..np {
                    let name = cur.string()?;
                    let value = cur.property()?;
                    let props = &mut objects[o].properties;
                    match props.iter_mut().find(|(n, _)| *n == name) {
                        Some(p) => p.1 = value,
                        None => props.push((name, value)),
                    }
                }
            }
        }
        if toc & TOC_RAW != 0 {
            read_raw(bytes, raw_start, seg_end, toc, &list, &mut objects, path)?;
        }
        pos = seg_end;
    }
    let channels = objects
        .into_iter()
        .filter(|o| o.path.len() == 2)
        .map(|o| {
            let mut it = o.path.into_iter();
            TdmsChannel {
                group: it.next().unwrap_or_default(),
                name: it.next().unwrap_or_default(),
                properties: o.properties,
                data_type: o.data_type,
                values: o.values,
                count: o.count,
            }
        })
        .collect();
    Ok(TdmsFile { channels })
}

/// Read the raw data chunks of one segment into the listed objects.
fn read_raw(
    bytes: &[u8],
    start: usize,
    end: usize,
    toc: u32,
    list: &[(usize, Option<RawIndex>)],
    objects: &mut [Object],
    path: &Path,
) -> Result<(), TdmsError> {
    let err = |msg: String| TdmsError::Malformed {
        path: path.to_path_buf(),
        offset: start,
        msg,
    };
    let active: Vec<(usize, RawIndex)> = list
        .iter()
        .filter_map(|&(o, ix)| ix.filter(|ix| ix.count > 0).map(|ix| (o, ix)))
        .collect();
    let chunk = active
        .iter()
        .try_fold(0u64, |s, (_, ix)| s.checked_add(ix.bytes))
        .ok_or_else(|| err("raw data chunk size overflows".into()))?;
    if chunk == 0 {
        return Ok(());
    }
    let region = (end - start) as u64;
    let chunks = region / chunk;
    if chunks == 0 {
        return Err(err(format!(
            "{region} bytes of raw data, one chunk needs {chunk}"
        )));
    }
    let big = toc & TOC_BIG_ENDIAN != 0;
    let interleaved = toc & TOC_INTERLEAVED != 0;
    if interleaved {
        let n = active[0].1.count;
        if active
            .iter()
            .any(|(_, ix)| ix.count != n || ix.ty == TY_STRING)
        {
            return Err(err(
                "interleaved data need numeric channels of equal length".into(),
            ));
        }
    }
    let size = |ix: &RawIndex| value_size(ix.ty).map_or(0, |(s, _)| s);
    let stride: usize = active.iter().map(|(_, ix)| size(ix)).sum();
    let mut at = start;
    for _ in 0..chunks {
        if interleaved {
            let n = active[0].1.count as usize;
            let mut offset = 0;
            for (o, ix) in &active {
                let s = size(ix);
                let obj = &mut objects[*o];
                obj.count += ix.count;
                if value_size(ix.ty).is_some_and(|(_, num)| num) {
                    obj.values.extend((0..n).map(|i| {
                        let p = at + offset + i * stride;
                        decode(ix.ty, &bytes[p..p + s], big)
                    }));
                }
                offset += s;
            }
            at += chunk as usize;
        } else {
            for (o, ix) in &active {
                let obj = &mut objects[*o];
                obj.count += ix.count;
                if let Some((s, true)) = value_size(ix.ty) {
                    let data = &bytes[at..at + ix.bytes as usize];
                    obj.values
                        .extend(data.chunks_exact(s).map(|b| decode(ix.ty, b, big)));
                }
                at += ix.bytes as usize;
            }
        }
    }
    Ok(())
}
