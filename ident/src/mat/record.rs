//! MAT variables to a [`TimeRecord`]: the dSPACE ControlDesk struct, or a numeric matrix.
//!
//! dSPACE layout: a 1x1 struct with fields `X` and `Y`; `X(1).Data` is the time vector (uniform,
//! within [`TIME_TOLERANCE`](crate::record::TIME_TOLERANCE) sample periods), `Y(k).Name` and
//! `Y(k).Data` the signals, of the time vector's length. A signal name is its last `/`-separated
//! component (`Model Root/Plant/ldv` -> `ldv`), made a valid channel name; `Y(k).Unit`, when
//! text, the signal's unit. The same layout read from a v5 file or from a v7.3 file (whose
//! struct arrays `super::v73` reads into the same values).
//!
//! Numeric matrix (e.g. DaISy data): samples along the longer dimension, one channel per column
//! named `col<k>` (1-based column of the file). The sample rate is given, or derived from a
//! chosen time column.

use super::{MatFile, MatValue};
use crate::import::RecordOptions;
use crate::names::{channel_name, unique_names};
use crate::record::{TimeRecord, TIME_TOLERANCE};
use crate::units::Unit;

/// A real numeric vector (any orientation), or why not.
fn vector<'a>(v: &'a MatValue, what: &str) -> Result<&'a [f64], String> {
    match v {
        MatValue::Numeric { dims, re, im, .. } => {
            if im.is_some() {
                return Err(format!("{what} is complex"));
            }
            if dims.iter().filter(|&&d| d > 1).count() > 1 {
                return Err(format!("{what} is a {dims:?} array, not a vector"));
            }
            Ok(re)
        }
        _ => Err(format!("{what} is not a numeric array")),
    }
}

/// The sample rate of a uniform, increasing time vector.
fn rate(t: &[f64], what: &str) -> Result<f64, String> {
    let n = t.len();
    if n < 2 {
        return Err(format!(
            "{what} has {n} sample(s); two are needed for the rate"
        ));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("{what} does not increase"));
    }
    if let Some(k) = (0..n).find(|&k| (t[k] - (t[0] + k as f64 * dt)).abs() > TIME_TOLERANCE * dt) {
        return Err(format!(
            "{what}: sample {} ({} s) is off the uniform grid of step {dt} s",
            k + 1,
            t[k]
        ));
    }
    Ok(1.0 / dt)
}

fn is_dspace(v: &MatValue) -> bool {
    matches!(v, MatValue::Struct { fields, elements, .. }
        if elements.len() == 1 && fields.iter().any(|f| f == "X") && fields.iter().any(|f| f == "Y"))
}

/// The record of a dSPACE struct variable.
fn dspace(v: &MatValue, var: &str) -> Result<TimeRecord, String> {
    let x = v.field(0, "X").expect("checked by is_dspace");
    let y = v.field(0, "Y").expect("checked by is_dspace");
    let t = vector(
        x.field(0, "Data")
            .ok_or_else(|| format!("{var}.X(1) has no field `Data`"))?,
        &format!("{var}.X(1).Data"),
    )?;
    let fs = rate(t, &format!("{var}.X(1).Data"))?;
    let count = match y {
        MatValue::Struct { elements, .. } => elements.len(),
        _ => return Err(format!("{var}.Y is not a struct array")),
    };
    let mut names = Vec::with_capacity(count);
    let mut data = Vec::with_capacity(count);
    let mut units = Vec::with_capacity(count);
    for k in 0..count {
        let what = format!("{var}.Y({})", k + 1);
        let name = y
            .field(k, "Name")
            .and_then(MatValue::as_text)
            .ok_or_else(|| format!("{what}.Name is missing or not text"))?;
        let d = vector(
            y.field(k, "Data")
                .ok_or_else(|| format!("{what} has no field `Data`"))?,
            &format!("{what}.Data"),
        )?;
        if d.len() != t.len() {
            return Err(format!(
                "{what}.Data has {} samples, the time vector {}",
                d.len(),
                t.len()
            ));
        }
        names.push(channel_name(name.rsplit('/').next().unwrap_or(name)));
        data.push(d.to_vec());
        let unit = y.field(k, "Unit").and_then(MatValue::as_text).unwrap_or("");
        units.push(Unit::new(unit).map_err(|e| format!("{what}.Unit: {e}"))?);
    }
    TimeRecord::new(fs, t[0], unique_names(names), data)
        .and_then(|r| r.with_units(units))
        .map_err(|e| e.to_string())
}

/// The record of a 2-D numeric matrix.
fn matrix(v: &MatValue, var: &str, opts: &RecordOptions) -> Result<TimeRecord, String> {
    let MatValue::Numeric { dims, re, im, .. } = v else {
        return Err(format!("`{var}` is not a numeric matrix"));
    };
    if im.is_some() {
        return Err(format!("`{var}` is complex"));
    }
    if dims.len() != 2 {
        return Err(format!("`{var}` has {} dimensions, not 2", dims.len()));
    }
    let (r, c) = (dims[0], dims[1]);
    // Column-major storage; samples along the longer dimension.
    let (nsamples, nchan) = if r >= c { (r, c) } else { (c, r) };
    let at = |k: usize, ch: usize| {
        if r >= c {
            re[ch * r + k]
        } else {
            re[k * r + ch]
        }
    };
    let channel = |ch: usize| (0..nsamples).map(|k| at(k, ch)).collect::<Vec<f64>>();
    let (fs, t0, skip) = match (opts.time_column, opts.fs_hz) {
        (Some(tc), _) => {
            if tc == 0 || tc > nchan {
                return Err(format!("time column {tc} outside 1..={nchan}"));
            }
            let t = channel(tc - 1);
            let fs = rate(&t, &format!("`{var}` column {tc}"))?;
            (fs, t[0], Some(tc - 1))
        }
        (None, Some(fs)) => (fs, 0.0, None),
        (None, None) => {
            return Err(format!(
                "`{var}` ({r} x {c}) has no time information: give the sample rate (--fs) or a time column (--time-column)"
            ))
        }
    };
    let cols: Vec<usize> = (0..nchan).filter(|&ch| Some(ch) != skip).collect();
    let names = cols.iter().map(|ch| format!("col{}", ch + 1)).collect();
    let data = cols.iter().map(|&ch| channel(ch)).collect();
    TimeRecord::new(fs, t0, names, data).map_err(|e| e.to_string())
}

/// The record of the chosen variable, or of the only dSPACE struct / 2-D numeric matrix.
pub fn record_from_mat(f: &MatFile, opts: &RecordOptions) -> Result<TimeRecord, String> {
    let candidates: Vec<&(String, MatValue)> = match &opts.variable {
        Some(name) => vec![f
            .variables
            .iter()
            .find(|(n, _)| n == name)
            .ok_or_else(|| {
                let names: Vec<&str> = f.variables.iter().map(|(n, _)| n.as_str()).collect();
                format!("no variable `{name}` (the file has: {})", names.join(", "))
            })?],
        None => f
            .variables
            .iter()
            .filter(|(_, v)| {
                is_dspace(v) || matches!(v, MatValue::Numeric { dims, .. } if dims.len() == 2 && dims.iter().all(|&d| d > 1))
            })
            .collect(),
    };
    match candidates.as_slice() {
        [(name, v)] if is_dspace(v) => dspace(v, name),
        [(name, v)] => matrix(v, name, opts),
        [] => Err(
            "no dSPACE recording (struct with X and Y) and no numeric matrix in the file".into(),
        ),
        many => {
            let names: Vec<&str> = many.iter().map(|(n, _)| n.as_str()).collect();
            Err(format!(
                "several variables could be the record ({}); choose one (--variable)",
                names.join(", ")
            ))
        }
    }
}
