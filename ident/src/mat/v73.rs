//! MATLAB v7.3 MAT files (HDF5 behind a 512-byte userblock), read through the pure-Rust
//! `hdf5-reader` crate (no system HDF5 library) into the same [`MatValue`]s as v5.
//!
//! MATLAB's layout: every variable is a root dataset or group with a `MATLAB_class` attribute.
//! A numeric array (`double`, `single`, `int8` ... `uint64`) is a dataset whose HDF5 shape is
//! the MATLAB dimensions reversed (an `n x c` matrix is stored `c x n`), so the row-major HDF5
//! data are the column-major MATLAB data; `char` arrays are `uint16` code units. A 1 x 1
//! `struct` is a group with one member per field. A struct array (e.g. dSPACE's `Y(k)`) is a
//! group whose fields are datasets of HDF5 object references, shaped as the struct array
//! (dimensions reversed, so element `k` in storage order is MATLAB's linear index `k`), each
//! pointing to that element's value in the root group `#refs#` (a dataset, or a group for a
//! struct); it is read into the same [`MatValue::Struct`] as a v5 struct array, so the record
//! layouts of [`super::record`] serve both versions. Every field of a struct array must hold
//! one reference per element, each to an object of `#refs#`, or the file is refused. Complex
//! arrays (compound `real`/`imag`) and cells (object references with `MATLAB_class` `cell`)
//! are reported as [`MatValue::Unsupported`], with the class code of v5 (`mxCELL` 1,
//! `mxSTRUCT` 2, else 0).

use super::{MatError, MatFile, MatValue, NumericClass};
use hdf5_reader::error::Error as H5Error;
use hdf5_reader::group::Group;
use hdf5_reader::{Dataset, Datatype, Hdf5File, ReferenceType};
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
    let reader = Reader::new(&root).map_err(bad)?;
    let variables = reader.members(&root, 0).map_err(bad)?;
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

fn h5(e: H5Error) -> String {
    e.to_string()
}

/// Whether a dataset is a field of a struct array: object references, not a cell.
fn is_reference_field(d: &Dataset) -> bool {
    matches!(
        d.dtype(),
        Datatype::Reference {
            ref_type: ReferenceType::Object,
            ..
        }
    ) && matlab_class(&d.attributes()) != "cell"
}

/// The file addresses a dataset of object references holds, in storage order.
fn references(d: &Dataset) -> Result<Vec<u64>, String> {
    let Datatype::Reference { size, .. } = d.dtype() else {
        return Err(format!("`{}` does not hold object references", d.name()));
    };
    let raw = d.read_raw_bytes().map_err(h5)?;
    hdf5_reader::reference::read_object_references(&raw, *size).map_err(h5)
}

/// Reads groups and datasets into [`MatValue`]s, resolving object references through the
/// members of `#refs#`.
struct Reader {
    ref_datasets: Vec<Dataset>,
    ref_groups: Vec<Group>,
}

impl Reader {
    fn new(root: &Group) -> Result<Reader, String> {
        let (groups, _) = root.member_names().map_err(h5)?;
        let (ref_groups, ref_datasets) = if groups.iter().any(|g| g == "#refs#") {
            root.group("#refs#").and_then(|g| g.members()).map_err(h5)?
        } else {
            (Vec::new(), Vec::new())
        };
        Ok(Reader {
            ref_datasets,
            ref_groups,
        })
    }

    /// The members of a group as MAT variables (or struct fields), datasets and groups by name.
    fn members(&self, g: &Group, depth: usize) -> Result<Vec<(String, MatValue)>, String> {
        let (groups, datasets) = g.members().map_err(h5)?;
        let mut out = Vec::with_capacity(groups.len() + datasets.len());
        for d in &datasets {
            out.push((d.name().to_string(), dataset(d).map_err(h5)?));
        }
        for sub in &groups {
            out.push((sub.name().to_string(), self.group(sub, depth)?));
        }
        Ok(out)
    }

    /// A group: a struct (1 x 1, or an array when its fields are references), else unsupported.
    fn group(&self, g: &Group, depth: usize) -> Result<MatValue, String> {
        if matlab_class(&g.attributes().map_err(h5)?) != "struct" {
            return Ok(MatValue::Unsupported { class: 2 });
        }
        if depth >= MAX_DEPTH {
            return Err(format!(
                "`{}`: structs nested deeper than {MAX_DEPTH} levels",
                g.name()
            ));
        }
        let (groups, datasets) = g.members().map_err(h5)?;
        if !datasets.iter().any(is_reference_field) {
            let fields = self.members(g, depth + 1)?;
            let (names, values): (Vec<String>, Vec<MatValue>) = fields.into_iter().unzip();
            return Ok(MatValue::Struct {
                dims: vec![1, 1],
                fields: names,
                elements: vec![values],
            });
        }
        let name = g.name();
        if let Some(other) = groups
            .iter()
            .map(|s| s.name())
            .chain(
                datasets
                    .iter()
                    .filter(|d| !is_reference_field(d))
                    .map(|d| d.name()),
            )
            .next()
        {
            return Err(format!(
                "struct array `{name}`: field `{other}` is not a dataset of object references"
            ));
        }
        let dims = matlab_dims(datasets[0].shape());
        let count = dims
            .iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .ok_or_else(|| format!("struct array `{name}`: dimensions {dims:?} overflow"))?;
        // the references are read (and their counts checked) before anything is sized by the
        // header's dimensions, which a damaged file can make arbitrarily large
        let refs: Vec<Vec<u64>> = datasets.iter().map(references).collect::<Result<_, _>>()?;
        for (d, refs) in datasets.iter().zip(&refs) {
            if refs.len() != count {
                return Err(format!(
                    "struct array `{name}`: field `{}` holds {} references, field `{}` {count} (one per element expected)",
                    d.name(),
                    refs.len(),
                    datasets[0].name()
                ));
            }
        }
        let mut elements: Vec<Vec<MatValue>> = (0..count).map(|_| Vec::new()).collect();
        let mut fields = Vec::with_capacity(datasets.len());
        for (d, refs) in datasets.iter().zip(&refs) {
            for (k, &addr) in refs.iter().enumerate() {
                let what = format!("{name}({}).{}", k + 1, d.name());
                elements[k].push(self.target(addr, depth + 1, &what)?);
            }
            fields.push(d.name().to_string());
        }
        Ok(MatValue::Struct {
            dims,
            fields,
            elements,
        })
    }

    /// The value an object reference points to, in `#refs#`.
    fn target(&self, addr: u64, depth: usize, what: &str) -> Result<MatValue, String> {
        if let Some(d) = self.ref_datasets.iter().find(|d| d.address() == addr) {
            return dataset(d).map_err(h5);
        }
        if let Some(g) = self.ref_groups.iter().find(|g| g.address() == addr) {
            return self.group(g, depth);
        }
        Err(format!(
            "{what}: the object reference (address {addr:#x}) points to no member of `#refs#`"
        ))
    }
}

/// MATLAB's dimensions of an HDF5 shape: reversed (HDF5 is row-major, MATLAB column-major) and
/// padded with 1 to at least two (a scalar dataset, shape `[]`, is 1 x 1; a vector `[n]` is
/// n x 1), as every MATLAB array and the v5 format have.
fn matlab_dims(shape: &[u64]) -> Vec<usize> {
    let mut dims: Vec<usize> = shape.iter().rev().map(|&n| n as usize).collect();
    while dims.len() < 2 {
        dims.push(1);
    }
    dims
}

fn dataset(d: &Dataset) -> Result<MatValue, H5Error> {
    let class = matlab_class(&d.attributes());
    let dims = matlab_dims(d.shape());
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
