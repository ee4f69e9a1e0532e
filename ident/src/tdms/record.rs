//! TDMS channels to a [`TimeRecord`]: every numeric channel (of the group `--variable` names,
//! when given), all of one length. The sample rate is `1 / wf_increment` (every channel must
//! agree to 1e-9), or `--fs` when the file has none; the start time is `wf_start_offset`
//! (0 without). A channel is named by its TDMS name made a valid channel name, or by
//! `<group>_<channel>` when two groups hold the same name (what `group/channel` on the command
//! line resolves to). A channel's `unit_string` is its unit.

use super::{Property, TdmsChannel, TdmsFile};
use crate::import::RecordOptions;
use crate::names::{channel_name, unique_names};
use crate::record::TimeRecord;
use crate::units::Unit;

fn number(c: &TdmsChannel, name: &str) -> Option<f64> {
    match c.property(name)? {
        Property::Number(x) => Some(*x),
        _ => None,
    }
}

/// The time record of a TDMS file (see the module documentation).
pub fn record_from_tdms(f: &TdmsFile, opts: &RecordOptions) -> Result<TimeRecord, String> {
    let group = opts.variable.as_deref();
    let chosen: Vec<&TdmsChannel> = f
        .channels
        .iter()
        .filter(|c| c.is_numeric() && !c.values.is_empty())
        .filter(|c| group.is_none_or(|g| c.group == g))
        .collect();
    if chosen.is_empty() {
        let groups: Vec<&str> = f.channels.iter().map(|c| c.group.as_str()).collect();
        return Err(match group {
            Some(g) => format!(
                "no numeric channel with data in group `{g}` (groups: {})",
                groups.join(", ")
            ),
            None => "no numeric channel with data".into(),
        });
    }
    let n = chosen[0].values.len();
    if let Some(c) = chosen.iter().find(|c| c.values.len() != n) {
        return Err(format!(
            "channel `{}/{}` has {} samples, `{}/{}` {n}; choose one group with --variable",
            c.group,
            c.name,
            c.values.len(),
            chosen[0].group,
            chosen[0].name
        ));
    }
    let fs_hz = match opts.fs_hz {
        Some(fs) => fs,
        None => {
            let first = &chosen[0];
            let dt = number(first, "wf_increment").ok_or_else(|| {
                format!(
                    "channel `{}/{}` has no `wf_increment`; give the sample rate (--fs)",
                    first.group, first.name
                )
            })?;
            for c in &chosen {
                let other = number(c, "wf_increment");
                if other.is_none_or(|d| (d - dt).abs() > 1e-9 * dt.abs()) {
                    return Err(format!(
                        "channels `{}/{}` and `{}/{}` have different `wf_increment` ({dt} and {other:?})",
                        first.group, first.name, c.group, c.name
                    ));
                }
            }
            1.0 / dt
        }
    };
    let t0 = number(chosen[0], "wf_start_offset").unwrap_or(0.0);
    let names: Vec<String> = chosen
        .iter()
        .map(|c| {
            let repeated = chosen.iter().filter(|d| d.name == c.name).count() > 1;
            channel_name(&if repeated {
                format!("{}/{}", c.group, c.name)
            } else {
                c.name.clone()
            })
        })
        .collect();
    let units = chosen
        .iter()
        .map(|c| {
            Unit::new(c.unit().unwrap_or(""))
                .map_err(|e| format!("channel `{}/{}`: {e}", c.group, c.name))
        })
        .collect::<Result<Vec<_>, String>>()?;
    TimeRecord::new(
        fs_hz,
        t0,
        unique_names(names),
        chosen.iter().map(|c| c.values.clone()).collect(),
    )
    .map_err(|e| e.to_string())?
    .with_units(units)
    .map_err(|e| e.to_string())
}
