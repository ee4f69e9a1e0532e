//! `avc inspect`: what a model is — dimensions, poles, modes, DC gain, FRF peaks; or what a
//! measurement file holds (`inspect_data`).

use super::input::MatArgs;
use super::CmdResult;
use avc_ident::import::{read_data, Format};
use avc_ident::lti::{Domain, Mode, StateSpace};
use avc_ident::model_io::read_model;
use num_complex::Complex64;
use std::path::PathBuf;

/// Print a model's dimensions, poles, modes (Hz, damping), DC gain and FRF peaks; or the size,
/// channels and channel units of an FRF or a time record (CSV, UFF, MAT, TDMS).
///
/// Examples: `avc inspect datasets/appendix_a/plant.json --json`,
/// `avc inspect datasets/rig/plant_frf.csv`
#[derive(clap::Args)]
pub struct Args {
    /// Model JSON (`.json`), or an FRF or time record (.csv, .uff/.unv, .mat, .tdms).
    model: PathBuf,
    #[command(flatten)]
    mat: MatArgs,
    /// Machine-readable JSON on stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Inspect only these inputs (comma-separated names, in this order).
    #[arg(long, value_delimiter = ',')]
    inputs: Option<Vec<String>>,
    /// Inspect only these outputs (comma-separated names, in this order).
    #[arg(long, value_delimiter = ',')]
    outputs: Option<Vec<String>>,
}

/// A local maximum of |G_ij(f)| on the dense evaluation grid.
#[derive(serde::Serialize)]
struct Peak {
    output: String,
    input: String,
    freq_hz: f64,
    magnitude: f64,
    magnitude_db: f64,
}

#[derive(serde::Serialize)]
struct Report {
    domain: &'static str,
    ts: Option<f64>,
    states: usize,
    inputs: Vec<String>,
    outputs: Vec<String>,
    stable: bool,
    poles: Vec<[f64; 2]>,
    modes: Vec<Mode>,
    dc_gain: Option<Vec<Vec<f64>>>,
    peaks: Vec<Peak>,
}

/// Dense log grid around the modes (or up to Nyquist for a discrete model) and the local maxima of each channel.
fn peaks(sys: &StateSpace, modes: &[Mode]) -> Result<Vec<Peak>, avc_ident::lti::LtiError> {
    let fmax_modes = modes.iter().map(|m| m.freq_hz).fold(0.0, f64::max);
    let fmax = match sys.domain() {
        Domain::Continuous => (fmax_modes * 2.0).max(1.0),
        Domain::Discrete { ts } => 0.5 / ts,
    };
    let fmin = modes
        .iter()
        .map(|m| m.freq_hz)
        .filter(|&f| f > 0.0)
        .fold(fmax, f64::min)
        .min(fmax)
        / 10.0;
    let npts = 20_000;
    let grid: Vec<f64> = (0..npts)
        .map(|k| fmin * (fmax / fmin).powf(k as f64 / (npts - 1) as f64))
        .filter(|&f| sys.domain() == Domain::Continuous || f < fmax)
        .collect();
    let g = sys.freqresp(&grid)?;
    let mut out = Vec::new();
    for (i, y) in sys.outputs().iter().enumerate() {
        for (j, u) in sys.inputs().iter().enumerate() {
            let mag: Vec<f64> = g.iter().map(|gk| gk[(i, j)].norm()).collect();
            for k in 1..mag.len().saturating_sub(1) {
                if mag[k] > mag[k - 1] && mag[k] >= mag[k + 1] {
                    out.push(Peak {
                        output: y.clone(),
                        input: u.clone(),
                        freq_hz: grid[k],
                        magnitude: mag[k],
                        magnitude_db: 20.0 * mag[k].log10(),
                    });
                }
            }
        }
    }
    Ok(out)
}

pub fn run(a: Args) -> CmdResult {
    let is_model = a
        .model
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if !is_model {
        let data = read_data(&a.model, Format::Auto, &a.mat.options())?;
        return super::inspect_data::run(&a.model, &data, a.json);
    }
    let ctx = |e: avc_ident::lti::LtiError| format!("{}: {e}", a.model.display());
    let full = read_model(&a.model)?;
    let sys = if a.inputs.is_some() || a.outputs.is_some() {
        let names = |sel: &Option<Vec<String>>, all: &[String]| -> Vec<String> {
            sel.clone().unwrap_or_else(|| all.to_vec())
        };
        let (iu, iy) = (
            names(&a.inputs, full.inputs()),
            names(&a.outputs, full.outputs()),
        );
        let iu: Vec<&str> = iu.iter().map(String::as_str).collect();
        let iy: Vec<&str> = iy.iter().map(String::as_str).collect();
        full.select(&iu, &iy).map_err(ctx)?
    } else {
        full
    };
    let poles: Vec<Complex64> = sys.poles().map_err(ctx)?;
    let modes = sys.modes().map_err(ctx)?;
    let dc = (sys.ninputs() > 0)
        .then(|| sys.dc_gain().ok())
        .flatten()
        .map(|m| {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
                .collect::<Vec<Vec<f64>>>()
        });
    let peaks = if sys.ninputs() > 0 && sys.noutputs() > 0 && sys.nstates() > 0 {
        peaks(&sys, &modes).map_err(ctx)?
    } else {
        Vec::new()
    };
    let report = Report {
        domain: match sys.domain() {
            Domain::Continuous => "continuous",
            Domain::Discrete { .. } => "discrete",
        },
        ts: sys.ts(),
        states: sys.nstates(),
        inputs: sys.inputs().to_vec(),
        outputs: sys.outputs().to_vec(),
        stable: sys.is_stable().map_err(ctx)?,
        poles: poles.iter().map(|p| [p.re, p.im]).collect(),
        modes,
        dc_gain: dc,
        peaks,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("model      {}", a.model.display());
    match report.ts {
        Some(ts) => println!("domain     discrete, ts = {ts} s"),
        None => println!("domain     continuous"),
    }
    println!(
        "size       {} states, {} inputs ({}), {} outputs ({})",
        report.states,
        report.inputs.len(),
        report.inputs.join(", "),
        report.outputs.len(),
        report.outputs.join(", ")
    );
    println!("stable     {}", if report.stable { "yes" } else { "NO" });
    println!("\npoles");
    for p in &report.poles {
        println!("  {:>16.8e} {:+16.8e}j", p[0], p[1]);
    }
    println!("\nmodes      freq [Hz]     damping [%]");
    for m in &report.modes {
        let kind = if m.real { "  (real pole)" } else { "" };
        println!("  {:>16.6} {:>12.5}{kind}", m.freq_hz, 100.0 * m.zeta);
    }
    if let Some(dc) = &report.dc_gain {
        println!(
            "\nDC gain (rows: outputs, columns: inputs {})",
            report.inputs.join(", ")
        );
        for r in dc {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:>14.6e}")).collect();
            println!("  {}", cells.join(" "));
        }
    } else if sys.ninputs() > 0 {
        println!("\nDC gain    undefined (pole at s = 0 / z = 1)");
    }
    if !report.peaks.is_empty() {
        println!("\nFRF peaks  channel               freq [Hz]     |G|            dB");
        for p in &report.peaks {
            println!(
                "  {:<28} {:>12.4} {:>14.6e} {:>8.2}",
                format!("{}/{}", p.output, p.input),
                p.freq_hz,
                p.magnitude,
                p.magnitude_db
            );
        }
    }
    Ok(())
}
