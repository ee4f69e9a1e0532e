//! `avc inspect` of a measurement file: what an FRF or a time record holds — size, channels and
//! their units.

use super::CmdResult;
use avc_ident::import::Data;
use avc_ident::units::Unit;
use std::path::Path;

/// A channel with its unit, when known.
#[derive(serde::Serialize)]
struct Channel {
    name: String,
    unit: Option<String>,
    quantity: Option<String>,
}

fn channels(names: &[String], units: &[Option<Unit>]) -> Vec<Channel> {
    names
        .iter()
        .zip(units)
        .map(|(name, u)| Channel {
            name: name.clone(),
            unit: u.as_ref().map(|u| u.label().to_string()),
            quantity: u.as_ref().and_then(|u| u.quantity().map(str::to_string)),
        })
        .collect()
}

#[derive(serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum Report {
    Frf {
        lines: usize,
        freq_hz: [f64; 2],
        coherence: bool,
        std: bool,
        outputs: Vec<Channel>,
        inputs: Vec<Channel>,
    },
    Record {
        fs_hz: f64,
        t0_s: f64,
        samples: usize,
        channels: Vec<Channel>,
    },
}

/// `ldv (m/s, Velocity)`, or `ldv (unit not known)`.
fn listed(channels: &[Channel]) -> String {
    let one = |c: &Channel| match (&c.unit, &c.quantity) {
        (Some(u), Some(q)) => format!("{} ({u}, {q})", c.name),
        (Some(u), None) => format!("{} ({u})", c.name),
        _ => format!("{} (unit not known)", c.name),
    };
    channels.iter().map(one).collect::<Vec<_>>().join(", ")
}

/// Print what `data` (read from `path`) holds, as text or JSON.
pub fn run(path: &Path, data: &Data, json: bool) -> CmdResult {
    let report = match data {
        Data::Frf(f) => Report::Frf {
            lines: f.nfreqs(),
            freq_hz: [f.freqs_hz()[0], f.freqs_hz()[f.nfreqs() - 1]],
            coherence: f.coherence().is_some(),
            std: f.std().is_some(),
            outputs: channels(f.outputs(), f.output_units()),
            inputs: channels(f.inputs(), f.input_units()),
        },
        Data::Record(r) => Report::Record {
            fs_hz: r.fs_hz(),
            t0_s: r.t0_s(),
            samples: r.len(),
            channels: channels(r.names(), r.units()),
        },
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("file       {}", path.display());
    match &report {
        Report::Frf {
            lines,
            freq_hz,
            coherence,
            std,
            outputs,
            inputs,
        } => {
            let extra: Vec<&str> = [(*coherence, "coherence"), (*std, "std")]
                .iter()
                .filter_map(|&(has, what)| has.then_some(what))
                .collect();
            println!(
                "content    FRF, {} outputs x {} inputs, {lines} lines from {} to {} Hz{}",
                outputs.len(),
                inputs.len(),
                freq_hz[0],
                freq_hz[1],
                if extra.is_empty() {
                    String::new()
                } else {
                    format!(", with {}", extra.join(" and "))
                }
            );
            println!("outputs    {}", listed(outputs));
            println!("inputs     {}", listed(inputs));
        }
        Report::Record {
            fs_hz,
            t0_s,
            samples,
            channels,
        } => {
            println!(
                "content    time record, {} channels, {samples} samples at {fs_hz} Hz from t = {t0_s} s",
                channels.len()
            );
            println!("channels   {}", listed(channels));
        }
    }
    Ok(())
}
