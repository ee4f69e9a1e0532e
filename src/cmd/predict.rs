//! `avc predict`: a design and measured FRFs -> the predicted closed loop (prediction.json and
//! a figure), optionally the exact loop on the virtual rig's truth model.

use super::input::{BandArgs, CsvArg, FormatArg};
use super::CmdResult;
use avc_analysis::experiments::{BaselineSettings, ExperimentContext};
use avc_analysis::predict::figure::prediction_figure;
use avc_analysis::predict::{
    model_modes_hz, predict, truth_loop, MeasuredLoop, Outside, PairMetrics, PredictSettings,
    Prediction, Sampling, TruthLoop,
};
use avc_analysis::rig::config::RigConfig;
use avc_control::design_file::read_design;
use avc_control::linear::LinearController;
use avc_ident::band::Band;
use avc_ident::fsio::{ensure_not_input, write_atomic};
use avc_ident::import::read_frf;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Predict the closed loop of a design's unconstrained repetitive MPC from measured FRFs,
/// before any simulation or experiment: per line `T = (I - G_u Z K)^-1 G_d` (Z the DAC's
/// zero-order hold), the attenuation at each mode, the bands where the loop amplifies (with
/// the worst line), the FRF RMS ratio, stability by the generalised Nyquist criterion on the
/// measured loop (the design plant assumed between the measured band and the Nyquist
/// frequency) and the margin min sigma_min(I - L). With `--rig`, the same from the rig's truth
/// model wired as `avc simulate` runs it (exact discrete loop: eigenvalues, spectral radius).
///
/// Writes `prediction.json` and `prediction.png`/`.svg` into the output directory.
///
/// Example: `avc predict --design design.json --frf datasets/rig/plant_frf.csv
/// --disturbance-frf datasets/rig/disturbance_frf.csv --rig -o predict/`
#[derive(clap::Args)]
pub struct Args {
    /// Design JSON written by `avc design`.
    #[arg(long)]
    design: PathBuf,
    /// Plant FRF: every `<output>/<actuator>` pair of the design (CSV or UFF).
    #[arg(long)]
    frf: PathBuf,
    /// Disturbance FRF: every `<output>/<disturbance input>` pair, with every line of the plant
    /// FRF (default: the plant FRF's own disturbance columns).
    #[arg(long)]
    disturbance_frf: Option<PathBuf>,
    #[command(flatten)]
    format: FormatArg,
    /// How the FRFs were measured: analyser (continuous: the loop adds the DAC's hold) or
    /// control-rate (by the controller's DAQ at the design's period, ZOH drive: hold and aliasing
    /// already in them).
    #[arg(long, default_value = "analyser")]
    sampling: Sampling,
    #[command(flatten)]
    csv: CsvArg,
    /// Also close the loop on the rig's truth model: the embedded default rig, or the given
    /// rig configuration TOML.
    #[arg(long, num_args = 0..=1, value_name = "RIG.toml")]
    rig: Option<Option<PathBuf>>,
    /// Modes to judge, Hz, comma-separated (default: the design plant's modes within the lines).
    #[arg(long, value_delimiter = ',')]
    modes: Option<Vec<f64>>,
    /// The judged band (amplification bands, RMS ratio).
    #[command(flatten)]
    band: BandArgs,
    /// `|T| / |G_d|` above this (dB) is reported as an amplification band.
    #[arg(long, default_value_t = PredictSettings::default().amplification_db)]
    amplification_db: f64,
    /// Half-width of the open-loop peak search around each mode, relative.
    #[arg(long, default_value_t = PredictSettings::default().mode_window)]
    mode_window: f64,
    /// Output directory.
    #[arg(short, long)]
    out: PathBuf,
}

/// `prediction.json`.
#[derive(Serialize)]
struct Report<'a> {
    format: &'static str,
    design: String,
    plant_frf: String,
    disturbance_frf: Option<String>,
    settings: &'a PredictSettings,
    controller: ControllerSummary,
    measured: &'a Prediction,
    rig: Option<&'a TruthLoop>,
}

#[derive(Serialize)]
struct ControllerSummary {
    kind: &'static str,
    states: usize,
    poles_outside_unit_circle: usize,
    spectral_radius: f64,
}

fn with_path<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

pub fn run(a: Args) -> CmdResult {
    let band = a.band.band()?;
    let design = read_design(&a.design)?;
    let plant = read_frf(&a.frf, a.format.format, a.csv.delimiter).map_err(with_path(&a.frf))?;
    let dist = match &a.disturbance_frf {
        Some(p) => Some(read_frf(p, a.format.format, a.csv.delimiter).map_err(with_path(p))?),
        None => None,
    };
    let rig = match &a.rig {
        None => None,
        Some(None) => Some(RigConfig::default()),
        Some(Some(p)) => Some(RigConfig::read(p)?),
    };
    let mut inputs: Vec<&Path> = vec![a.design.as_path(), a.frf.as_path()];
    inputs.extend(a.disturbance_frf.as_deref());
    if let Some(Some(p)) = &a.rig {
        inputs.push(p.as_path());
    }
    let json_path = a.out.join("prediction.json");
    let stem = a.out.join("prediction");
    for out in [
        json_path.clone(),
        stem.with_extension("png"),
        stem.with_extension("svg"),
    ] {
        ensure_not_input(&out, &inputs)?;
    }
    let measured =
        MeasuredLoop::for_design(&plant, dist.as_ref(), &design, a.sampling).map_err(|e| {
            let file = match e {
                avc_analysis::predict::PredictError::GridMismatch { .. } => {
                    a.disturbance_frf.as_deref().unwrap_or(a.frf.as_path())
                }
                _ => a.frf.as_path(),
            };
            format!("{}: {e}", file.display())
        })?;
    let lines = measured.freqs_hz();
    let modes_hz = match &a.modes {
        Some(m) => m.clone(),
        None => {
            let span = Band::new(lines[0], lines[lines.len() - 1])?;
            model_modes_hz(&design.plant.sys, span)?
        }
    };
    let settings = PredictSettings {
        modes_hz,
        mode_window: a.mode_window,
        amplification_db: a.amplification_db,
        band_hz: band,
    };
    let k = LinearController::repetitive_mpc(&design)?;
    let prediction = predict(&measured, &k, Outside::Model(&design.plant.sys), &settings)
        .map_err(with_path(&a.design))?;
    let truth = match &rig {
        Some(cfg) => {
            let ctx = ExperimentContext::new(cfg, &design, &BaselineSettings::default())?;
            Some(truth_loop(&ctx, &k, lines, &settings)?)
        }
        None => None,
    };
    std::fs::create_dir_all(&a.out).map_err(with_path(&a.out))?;
    let report = Report {
        format: "avc-prediction-1",
        design: a.design.display().to_string(),
        plant_frf: a.frf.display().to_string(),
        disturbance_frf: a.disturbance_frf.as_ref().map(|p| p.display().to_string()),
        settings: &settings,
        controller: ControllerSummary {
            kind: "repetitive MPC, unconstrained, steady Kalman gain, no DRC",
            states: k.state_space().nstates(),
            poles_outside_unit_circle: k.unstable_poles(),
            spectral_radius: k.poles().first().map_or(0.0, |z| z.norm()),
        },
        measured: &prediction,
        rig: truth.as_ref(),
    };
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    write_atomic(&json_path, json.as_bytes())?;
    prediction_figure(
        &prediction,
        measured.open(),
        truth.as_ref(),
        &settings.modes_hz,
    )?
    .save(&stem)?;
    print_summary(&prediction, truth.as_ref());
    println!(
        "wrote {} and {}.png/.svg",
        json_path.display(),
        stem.display()
    );
    Ok(())
}

fn modes_line(p: &PairMetrics) -> String {
    p.modes
        .iter()
        .map(|m| format!("{:.1} Hz {:+.1}", m.freq_hz, m.attenuation_db))
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_summary(p: &Prediction, truth: Option<&TruthLoop>) {
    let n = &p.nyquist;
    println!(
        "measured loop, {} lines {:.3}..{:.1} Hz: {} (Nyquist: {} encirclements, {} controller \
         poles outside, {} closed-loop poles outside{}); margin min sigma(I - L) = {:.4} at {:.2} Hz",
        p.lines,
        p.lines_hz.0,
        p.lines_hz.1,
        if p.stable { "stable" } else { "UNSTABLE" },
        n.encirclements,
        n.open_loop_unstable_poles,
        n.closed_loop_unstable_poles,
        if n.resolved() {
            String::new()
        } else {
            format!(
                "; a {:.0} deg step at {:.2} Hz: the lines do not resolve the contour, count uncertain",
                n.largest_step_deg, n.largest_step_hz
            )
        },
        p.margin.sigma_min,
        p.margin.freq_hz
    );
    for pair in &p.pairs {
        println!(
            "  {}/{}: attenuation (dB) {}; worst {:+.1} dB at {:.1} Hz; {} amplification band(s); \
             FRF RMS {:.3} x open over {:.1}..{:.1} Hz",
            pair.output,
            pair.disturbance,
            modes_line(pair),
            pair.worst.db,
            pair.worst.freq_hz,
            pair.amplification_bands.len(),
            pair.band_rms_ratio,
            pair.band_hz.lo_hz(),
            pair.band_hz.hi_hz()
        );
    }
    if let Some(t) = truth {
        println!(
            "rig truth loop, {} states: {} (spectral radius {:.6})",
            t.states,
            if t.stable { "stable" } else { "UNSTABLE" },
            t.spectral_radius
        );
        for pair in &t.pairs {
            println!(
                "  {}/{}: attenuation (dB) {}; worst {:+.1} dB at {:.1} Hz",
                pair.output,
                pair.disturbance,
                modes_line(pair),
                pair.worst.db,
                pair.worst.freq_hz
            );
        }
    }
}
