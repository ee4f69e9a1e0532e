//! MATLAB v7.3 MAT files (HDF5 behind a 512-byte userblock), read through the pure-Rust
//! `hdf5-reader` crate (no system HDF5 library) into the same [`MatValue`]s as v5.
//!
//! MATLAB's layout: every variable is a root dataset or group with a `MATLAB_class` attribute.
//! A numeric array (`double`, `single`, `int8` ... `uint64`) is a dataset whose HDF5 shape is
//! the MATLAB dimensions reversed (an `n x c` matrix is stored `c x n`), so the row-major HDF5
//! data are the column-major MATLAB data; `char` arrays are `uint16` code units. A 1 x 1
//! `struct` is a group with one member per field. Complex arrays (compound `real`/`imag`),
//! struct arrays and cells (object references into `#refs#`) are reported as
//! [`MatValue::Unsupported`], with the class code of v5 (`mxCELL` 1, `mxSTRUCT` 2, else 0).

use super::{MatError, MatFile, MatValue, NumericClass};
use hdf5_reader::error::Error as H5Error;
use hdf5_reader::group::Group;
use hdf5_reader::{Dataset, Hdf5File};
use std::path::Path;

/// Largest decoded size of one variable (1 GiB), as for compressed v5 variables.
const MAX_BYTES: usize = 1 << 30;
/// Deepest nesting of structs.
const MAX_DEPTH: usize = 32;

fn class_of(name: &str) -> Option<NumericClass> {
    Some(match name {
        "double" => NumericClass::Double,
        "single" => NumericClass::Single,
        "int8" => NumericClass::Int8,
        "uint8" => NumericClass::Uint8,
        "int16" => NumericClass::Int16,
        "uint16" => NumericClass::Uint16,
        "int32" => NumericClass::Int32,
        "uint32" => NumericClass::Uint32,
        "int64" => NumericClass::Int64,
        "uint64" => NumericClass::Uint64,
        _ => return None,
    })
}

/// The values of a dataset widened to `f64`, in storage order.
fn values(d: &Dataset) -> Result<Vec<f64>, H5Error> {
    macro_rules! try_as {
        ($($t:ty),*) => {$(
            if let Ok(a) = d.read_array::<$t>() {
                return Ok(a.iter().map(|&v| v as f64).collect());
            }
        )*};
    }
    try_as!(f64, f32, i8, u8, i16, u16, i32, u32, i64, u64);
    d.read_array::<f64>().map(|a| a.iter().copied().collect())
}

/// Parse v7.3 bytes (the userblock included); `path` names the file in messages.
pub fn parse_v73(bytes: &[u8], path: &Path) -> Result<MatFile, MatError> {
    let bad = |msg: String| MatError::Malformed {
        path: path.to_path_buf(),
        offset: 512,
        msg: format!("v7.3 (HDF5): {msg}"),
    };
    let options = hdf5_reader::OpenOptions {
        max_read_bytes: MAX_BYTES,
        ..Default::default()
    };
    let file = Hdf5File::from_bytes_with_options(bytes, options).map_err(|e| bad(e.to_string()))?;
    let root = file.root_group().map_err(|e| bad(e.to_string()))?;
    let variables = members(&root, 0).map_err(|e| bad(e.to_string()))?;
    Ok(MatFile {
        variables: variables
            .into_iter()
            .filter(|(name, _)| !name.starts_with('#'))
            .collect(),
    })
}

/// The `MATLAB_class` of a dataset or group attribute list.
fn matlab_class(attrs: &[hdf5_reader::Attribute]) -> String {
    attrs
        .iter()
        .find(|a| a.name == "MATLAB_class")
        .and_then(|a| a.read_string().ok())
        .unwrap_or_default()
}

/// The members of a group as MAT variables (or struct fields), datasets and groups by name.
fn members(g: &Group, depth: usize) -> Result<Vec<(String, MatValue)>, H5Error> {
    let (groups, datasets) = g.members()?;
    let mut out = Vec::with_capacity(groups.len() + datasets.len());
    for d in &datasets {
        out.push((d.name().to_string(), dataset(d)?));
    }
    for sub in &groups {
        let class = matlab_class(&sub.attributes()?);
        let value = if class == "struct" && depth < MAX_DEPTH {
            let fields = members(sub, depth + 1)?;
            let (names, values): (Vec<String>, Vec<MatValue>) = fields.into_iter().unzip();
            MatValue::Struct {
                dims: vec![1, 1],
                fields: names,
                elements: vec![values],
            }
        } else {
            MatValue::Unsupported { class: 2 }
        };
        out.push((sub.name().to_string(), value));
    }
    Ok(out)
}

fn dataset(d: &Dataset) -> Result<MatValue, H5Error> {
    let class = matlab_class(&d.attributes());
    let dims: Vec<usize> = d.shape().iter().rev().map(|&n| n as usize).collect();
    // An empty MATLAB array is stored as its dimensions, flagged `MATLAB_empty`.
    if d.attributes().iter().any(|a| a.name == "MATLAB_empty") {
        return Ok(MatValue::Numeric {
            class: class_of(&class).unwrap_or(NumericClass::Double),
            dims: vec![0, 0],
            re: vec![],
            im: None,
        });
    }
    Ok(match (class.as_str(), class_of(&class)) {
        ("char", _) => {
            let units: Vec<u16> = values(d)?.iter().map(|&v| v as u16).collect();
            MatValue::Char {
                dims,
                text: String::from_utf16_lossy(&units),
            }
        }
        (_, Some(numeric)) => match values(d) {
            Ok(re) => MatValue::Numeric {
                class: numeric,
                dims,
                re,
                im: None,
            },
            // Complex (compound real/imag) data.
            Err(_) => MatValue::Unsupported { class: 0 },
        },
        ("cell", _) => MatValue::Unsupported { class: 1 },
        _ => MatValue::Unsupported { class: 0 },
    })
}
