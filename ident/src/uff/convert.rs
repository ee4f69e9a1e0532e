//! Dataset 58 records to and from [`Frf`] and [`TimeRecord`].
//!
//! FRF: one record per output/input pair, function type 4 (FRF), complex ordinate; the
//! coherence of a pair, when present, is a function-type-6 record with the same DOFs. Time
//! records: one function-type-1 record per channel, real ordinate, even abscissa `t0 + k / fs`.
//!
//! Channel names come from the response (output, channel) and reference (input) DOF, see
//! [`Dof::channel_name`], made valid workbench names by [`crate::names::channel_name`]
//! (`Mic 01` -> `Mic_01`, `1+Z` -> `1Z`). The writer keeps the exact names and the exact abscissa
//! start and step (which record 7 rounds to six digits) in ID line 5 as
//! `avc: y=<output> u=<input> x0=<start> dx=<step>`; the reader prefers that line when it agrees
//! with record 7, so workbench files round-trip exactly.
//!
//! Units ([`crate::units`]): an FRF record's ordinate numerator (record 9) is its output's unit,
//! the ordinate denominator (record 10) its input's; a time response's record 9 is its
//! channel's unit. Read: the axis units label (`NONE` or blank: unknown), the axis label as the
//! quantity and the four data characteristics codes; the records of one channel must agree.
//! Written: the same fields back (record 8 is `18 Frequency Hz` or `17 Time s`, record 11
//! `NONE`); a channel without a unit gets units `NONE` as before.

use super::{Abscissa, AxisInfo, Dof, FunctionType, Ordinate, Precision, Record58};
use crate::frf::Frf;
use crate::names::{channel_name, unique_names};
use crate::record::TimeRecord;
use crate::table::fmt_f64;
use crate::units::{UffCodes, Unit};
use faer::Mat;
use num_complex::Complex64;

/// The names and exact abscissa our writer stores in ID line 5.
#[derive(Default)]
struct AvcLine {
    y: Option<String>,
    u: Option<String>,
    x0: Option<f64>,
    dx: Option<f64>,
}

fn avc_line(r: &Record58) -> AvcLine {
    let mut a = AvcLine::default();
    let Some(rest) = r.id_lines[4].strip_prefix("avc:") else {
        return a;
    };
    for kv in rest.split_whitespace() {
        match kv.split_once('=') {
            Some(("y", v)) => a.y = Some(v.to_string()),
            Some(("u", v)) => a.u = Some(v.to_string()),
            Some(("x0", v)) => a.x0 = v.parse().ok(),
            Some(("dx", v)) => a.dx = v.parse().ok(),
            _ => {}
        }
    }
    a
}

/// Start and step of an even abscissa: the exact ones of ID line 5 when they agree with the
/// rounded ones of record 7, else record 7's; `None` when uneven.
fn grid(r: &Record58) -> Option<(f64, f64)> {
    let Abscissa::Even { start, step } = r.abscissa else {
        return None;
    };
    let a = avc_line(r);
    match (a.x0, a.dx) {
        (Some(x0), Some(dx))
            if (x0 - start).abs() <= 1e-5 * dx.abs().max(x0.abs())
                && (dx - step).abs() <= 1e-5 * dx.abs() =>
        {
            Some((x0, dx))
        }
        _ => Some((start, step)),
    }
}

/// The abscissa value of every point (see [`grid`]).
fn abscissa(r: &Record58) -> Vec<f64> {
    match grid(r) {
        Some((x0, dx)) => (0..r.len()).map(|k| x0 + k as f64 * dx).collect(),
        None => r.abscissa_values(),
    }
}

fn output_name(r: &Record58) -> String {
    avc_line(r)
        .y
        .unwrap_or_else(|| channel_name(&r.response.channel_name()))
}

fn input_name(r: &Record58) -> String {
    avc_line(r)
        .u
        .unwrap_or_else(|| channel_name(&r.reference.channel_name()))
}

/// The unit an axis describes (see the module documentation).
fn axis_unit(a: &AxisInfo) -> Result<Option<Unit>, String> {
    let unit = Unit::new(&a.units).map_err(|e| e.to_string())?;
    Ok(unit.map(|u| {
        u.with_quantity(&a.label).with_codes(UffCodes {
            data_type: a.data_type,
            length_exp: a.length_exp,
            force_exp: a.force_exp,
            temperature_exp: a.temperature_exp,
        })
    }))
}

/// Record `axis` (1 numerator, 2 denominator) of every record as the unit of channel
/// `index(r)`: the known ones must agree.
fn channel_units(
    records: &[&Record58],
    axis: usize,
    names: &[String],
    index: impl Fn(&Record58) -> usize,
) -> Result<Vec<Option<Unit>>, String> {
    let mut units: Vec<Option<Unit>> = vec![None; names.len()];
    for r in records {
        let Some(u) = axis_unit(&r.axes[axis])? else {
            continue;
        };
        let i = index(r);
        match &units[i] {
            Some(known) if known.label() != u.label() => {
                return Err(format!(
                    "channel `{}`: record {} of its datasets 58 gives the unit `{known}` in one and `{u}` in another",
                    names[i],
                    8 + axis
                ))
            }
            Some(_) => {}
            None => units[i] = Some(u),
        }
    }
    Ok(units)
}

fn summary(records: &[Record58]) -> String {
    let mut kinds: Vec<(i32, usize)> = Vec::new();
    for r in records {
        let c = r.function.code();
        match kinds.iter_mut().find(|(k, _)| *k == c) {
            Some(e) => e.1 += 1,
            None => kinds.push((c, 1)),
        }
    }
    let parts: Vec<String> = kinds
        .iter()
        .map(|(c, n)| format!("{n} of function type {c}"))
        .collect();
    parts.join(", ")
}

/// The FRF of the function-type-4 records (and their type-6 coherence). Every pair of the
/// outputs and inputs found must be present once, on one common abscissa.
pub fn frf_from_records(records: &[Record58]) -> Result<Frf, String> {
    let frfs: Vec<&Record58> = records
        .iter()
        .filter(|r| r.function == FunctionType::Frf)
        .collect();
    let Some(first) = frfs.first() else {
        return Err(format!(
            "no FRF (function type 4) among the datasets 58: {}",
            summary(records)
        ));
    };
    let freqs = abscissa(first);
    let same_grid = |r: &Record58| {
        let x = abscissa(r);
        x.len() == freqs.len()
            && x.iter()
                .zip(&freqs)
                .all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs().max(1e-300))
    };
    let mut outputs: Vec<String> = Vec::new();
    let mut inputs: Vec<String> = Vec::new();
    let index = |names: &mut Vec<String>, n: String| match names.iter().position(|x| *x == n) {
        Some(i) => i,
        None => {
            names.push(n);
            names.len() - 1
        }
    };
    let mut pairs: Vec<((usize, usize), &Record58)> = Vec::new();
    for r in &frfs {
        let key = (
            index(&mut outputs, output_name(r)),
            index(&mut inputs, input_name(r)),
        );
        if pairs.iter().any(|(k, _)| *k == key) {
            return Err(format!(
                "two FRF records for {}/{}",
                outputs[key.0], inputs[key.1]
            ));
        }
        if !same_grid(r) {
            return Err(format!(
                "FRF {}/{} has another frequency grid than {}/{}",
                outputs[key.0], inputs[key.1], outputs[0], inputs[0]
            ));
        }
        pairs.push((key, r));
    }
    let (p, m, n) = (outputs.len(), inputs.len(), freqs.len());
    let mut h = vec![Mat::<Complex64>::zeros(p, m); n];
    for i in 0..p {
        for j in 0..m {
            let Some((_, r)) = pairs.iter().find(|(k, _)| *k == (i, j)) else {
                return Err(format!(
                    "FRF {}/{} is missing (every output needs a record for every input)",
                    outputs[i], inputs[j]
                ));
            };
            for (k, hk) in h.iter_mut().enumerate() {
                hk[(i, j)] = match &r.ordinate {
                    Ordinate::Complex(v) => v[k],
                    Ordinate::Real(v) => Complex64::new(v[k], 0.0),
                };
            }
        }
    }
    let cohs: Vec<&Record58> = records
        .iter()
        .filter(|r| r.function == FunctionType::Coherence)
        .collect();
    let coherence = if cohs.is_empty() {
        None
    } else {
        let mut c = vec![Mat::<f64>::zeros(p, m); n];
        let mut seen = vec![false; p * m];
        for r in &cohs {
            let (y, u) = (output_name(r), input_name(r));
            let (Some(i), Some(j)) = (
                outputs.iter().position(|o| *o == y),
                inputs.iter().position(|x| *x == u),
            ) else {
                return Err(format!("coherence {y}/{u} has no FRF record"));
            };
            if !same_grid(r) {
                return Err(format!(
                    "coherence {y}/{u} has another frequency grid than the FRFs"
                ));
            }
            for (k, ck) in c.iter_mut().enumerate() {
                ck[(i, j)] = match &r.ordinate {
                    Ordinate::Real(v) => v[k],
                    Ordinate::Complex(v) => v[k].re,
                };
            }
            seen[i * m + j] = true;
        }
        if let Some(ij) = seen.iter().position(|s| !s) {
            return Err(format!(
                "coherence is given for some pairs but not for {}/{}",
                outputs[ij / m],
                inputs[ij % m]
            ));
        }
        Some(c)
    };
    let position = |names: &[String], n: String| names.iter().position(|x| *x == n).unwrap_or(0);
    let output_units = channel_units(&frfs, 1, &outputs, |r| position(&outputs, output_name(r)))?;
    let input_units = channel_units(&frfs, 2, &inputs, |r| position(&inputs, input_name(r)))?;
    Frf::new(freqs, outputs, inputs, h, coherence)
        .and_then(|f| f.with_units(output_units, input_units))
        .map_err(|e| e.to_string())
}

/// The time record of the function-type-1 records: one channel each, common length and rate.
/// Duplicated channel names get a `_2`, `_3`, ... suffix.
pub fn record_from_records(records: &[Record58]) -> Result<TimeRecord, String> {
    let times: Vec<&Record58> = records
        .iter()
        .filter(|r| r.function == FunctionType::Time)
        .collect();
    let Some(first) = times.first() else {
        return Err(format!(
            "no time response (function type 1) among the datasets 58: {}",
            summary(records)
        ));
    };
    let Some((t0, dt)) = grid(first) else {
        return Err("time response with an uneven abscissa: not a uniformly sampled record".into());
    };
    let mut data = Vec::with_capacity(times.len());
    for r in &times {
        let ok = r.len() == first.len()
            && grid(r).is_some_and(|(x0, dx)| {
                (x0 - t0).abs() <= 1e-9 * dt && (dx - dt).abs() <= 1e-9 * dt
            });
        if !ok {
            return Err(format!(
                "channel `{}` has another length, start or sample time than `{}`",
                output_name(r),
                output_name(first)
            ));
        }
        data.push(match &r.ordinate {
            Ordinate::Real(v) => v.clone(),
            Ordinate::Complex(_) => {
                return Err(format!(
                    "time response `{}` has complex values",
                    output_name(r)
                ))
            }
        });
    }
    let names = unique_names(times.iter().map(|r| output_name(r)).collect());
    let units = times
        .iter()
        .map(|r| axis_unit(&r.axes[1]))
        .collect::<Result<Vec<_>, String>>()?;
    TimeRecord::new(1.0 / dt, t0, names, data)
        .and_then(|r| r.with_units(units))
        .map_err(|e| e.to_string())
}

fn id_lines(description: String, avc: String) -> [String; 5] {
    [
        description,
        "NONE".into(),
        "NONE".into(),
        "NONE".into(),
        format!("avc: {avc}"),
    ]
}

fn dof(name: &str, node: usize) -> Dof {
    Dof {
        entity: name.chars().take(10).collect(),
        node: node as i32,
        direction: 0,
    }
}

/// Even abscissa `(start, step)` when `x` is uniform to 1e-9 of the step, else `None`.
fn even(x: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let step = (x[n - 1] - x[0]) / (n - 1) as f64;
    let uniform = step > 0.0
        && x.iter()
            .enumerate()
            .all(|(k, &v)| (v - (x[0] + k as f64 * step)).abs() <= 1e-9 * step);
    uniform.then_some((x[0], step))
}

fn axis(data_type: i32, label: &str, units: &str) -> AxisInfo {
    AxisInfo {
        data_type,
        label: label.into(),
        units: units.into(),
        ..AxisInfo::default()
    }
}

/// The axis of a channel's unit; `unknown_label` and units `NONE` without one.
fn unit_axis(unit: Option<&Unit>, unknown_label: &str) -> AxisInfo {
    let Some(u) = unit else {
        return axis(0, unknown_label, "NONE");
    };
    let c = u.codes();
    AxisInfo {
        data_type: c.data_type,
        length_exp: c.length_exp,
        force_exp: c.force_exp,
        temperature_exp: c.temperature_exp,
        label: u.quantity().unwrap_or("NONE").into(),
        units: u.label().into(),
    }
}

/// One FRF record per pair (output-major), then one coherence record per pair when present.
pub fn frf_to_records(frf: &Frf, precision: Precision) -> Vec<Record58> {
    let f = frf.freqs_hz();
    let (abscissa, xs) = match even(f) {
        Some((start, step)) => (
            Abscissa::Even { start, step },
            format!(" x0={} dx={}", fmt_f64(start), fmt_f64(step)),
        ),
        None => (Abscissa::Uneven(f.to_vec()), String::new()),
    };
    let mut out = Vec::new();
    let mut push = |function, i: usize, j: usize, ordinate, label: &str| {
        let (y, u) = (&frf.outputs()[i], &frf.inputs()[j]);
        let (numerator, denominator) = if function == FunctionType::Frf {
            (
                unit_axis(frf.output_units()[i].as_ref(), label),
                unit_axis(frf.input_units()[j].as_ref(), "NONE"),
            )
        } else {
            (axis(0, label, "NONE"), axis(0, "NONE", "NONE"))
        };
        out.push(Record58 {
            id_lines: id_lines(format!("{label} {y}/{u}"), format!("y={y} u={u}{xs}")),
            function,
            function_id: pair_id(i, j, frf) as i32,
            version: 0,
            load_case: 0,
            response: dof(y, i + 1),
            reference: dof(u, j + 1),
            precision,
            abscissa: abscissa.clone(),
            z_value: 0.0,
            axes: [
                axis(18, "Frequency", "Hz"),
                numerator,
                denominator,
                axis(0, "NONE", "NONE"),
            ],
            ordinate,
        });
    };
    for i in 0..frf.noutputs() {
        for j in 0..frf.ninputs() {
            let h = frf.h().iter().map(|hk| hk[(i, j)]).collect();
            push(FunctionType::Frf, i, j, Ordinate::Complex(h), "FRF");
        }
    }
    if let Some(c) = frf.coherence() {
        for i in 0..frf.noutputs() {
            for j in 0..frf.ninputs() {
                let v = c.iter().map(|ck| ck[(i, j)]).collect();
                push(
                    FunctionType::Coherence,
                    i,
                    j,
                    Ordinate::Real(v),
                    "Coherence",
                );
            }
        }
    }
    out
}

/// Function id of pair (i, j): 1-based, output-major.
fn pair_id(i: usize, j: usize, frf: &Frf) -> usize {
    i * frf.ninputs() + j + 1
}

/// One time-response record per channel.
pub fn record_to_records(rec: &TimeRecord, precision: Precision) -> Vec<Record58> {
    let dt = 1.0 / rec.fs_hz();
    rec.names()
        .iter()
        .zip(rec.channels())
        .zip(rec.units())
        .enumerate()
        .map(|(i, ((name, x), unit))| Record58 {
            id_lines: id_lines(
                format!("Time {name}"),
                format!("y={name} x0={} dx={}", fmt_f64(rec.t0_s()), fmt_f64(dt)),
            ),
            function: FunctionType::Time,
            function_id: i as i32 + 1,
            version: 0,
            load_case: 0,
            response: dof(name, i + 1),
            reference: Dof {
                entity: "NONE".into(),
                ..Dof::default()
            },
            precision,
            abscissa: Abscissa::Even {
                start: rec.t0_s(),
                step: dt,
            },
            z_value: 0.0,
            axes: [
                axis(17, "Time", "s"),
                unit_axis(
                    unit.as_ref(),
                    name.chars().take(20).collect::<String>().as_str(),
                ),
                axis(0, "NONE", "NONE"),
                axis(0, "NONE", "NONE"),
            ],
            ordinate: Ordinate::Real(x.clone()),
        })
        .collect()
}
