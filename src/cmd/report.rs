//! `avc report`: the scenario figures of a runs directory (simulated or recorded), or the
//! figures of the numbers in a RESULTS.json of `avc analyze`.

use super::input::{CsvArg, FormatArg, MatArgs};
use super::CmdResult;
use avc_analysis::evaluate::read_results;
use avc_analysis::evaluate::AnalyzeSettings;
use avc_analysis::report::{
    default_window, write_fit_figures, write_report, write_results_figures, FitInputs,
};
use avc_analysis::runs::read_runs;
use avc_ident::import::read_frf;
use avc_ident::model_io::read_model;
use std::path::PathBuf;

/// Draw the figures of one scenario's runs: output, applied voltages (with the limit),
/// commands, observer output error, disturbance estimation error, closed-loop FRF
/// disturbance -> output with its coherence, and the controllers' FRF output -> actuators (H2).
/// PNG and SVG of each in the output directory.
///
/// Given a RESULTS.json of `avc analyze` instead (a file, not a directory), draw what its
/// numbers support: attenuation per mode per controller, output RMS over the open loop, time at
/// the limit and largest |u| per actuator.
///
/// Given an FRF file, draw it (magnitude, phase, coherence), against `--model` when given.
///
/// Examples: `avc report runs/pulse -o report/pulse --window 0.3:2`,
/// `avc report results/pulse.json -o report/pulse-results`,
/// `avc report plant_frf.csv --model plant.json -o report/plant`
#[derive(clap::Args)]
pub struct Args {
    /// Runs directory: `manifest.json` and one time record per controller, `<controller>.csv`,
    /// `.uff`, `.unv` or `.mat` (whichever exists; only one may); or a RESULTS.json file of
    /// `avc analyze`; or an FRF (.csv, .uff, .mat): its measured FRF and coherence, against
    /// `--model` when given.
    runs: PathBuf,
    /// With an FRF: the model (JSON) drawn against it.
    #[arg(long)]
    model: Option<PathBuf>,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    csv: CsvArg,
    #[command(flatten)]
    mat: MatArgs,
    /// Time window of the time-domain figures, `START:END` in seconds (default: for the runs of
    /// an `avc simulate` scenario the paper's window — pulse 0.3:2, saturation 4:7, random 10:11,
    /// the whole chirp —, else the whole record).
    #[arg(long, value_parser = parse_window)]
    window: Option<(f64, f64)>,
    /// Welch segment length of the FRFs (default: the largest power of two giving 8 averages).
    #[arg(long)]
    nperseg: Option<usize>,
    /// Highest frequency of the FRF figures, Hz (default: the upper end of the manifest's
    /// `excitation_hz`, else the Nyquist frequency). Above the disturbance's band the estimates
    /// are noise.
    #[arg(long)]
    fmax: Option<f64>,
    /// Output directory.
    #[arg(short, long)]
    out: PathBuf,
}

fn parse_window(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("expected START:END in seconds with START < END, found `{s}`");
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    (a.is_finite() && b.is_finite() && a < b)
        .then_some((a, b))
        .ok_or_else(bad)
}

pub fn run(a: Args) -> CmdResult {
    let is_json = a
        .runs
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if a.runs.is_file() && !is_json {
        return report_frf(&a);
    }
    if a.model.is_some() {
        return Err(format!("{}: --model applies to an FRF file", a.runs.display()).into());
    }
    if a.runs.is_file() {
        return report_results(&a);
    }
    let set = read_runs(&a.runs, a.format.format, &a.csv.record_options(&a.mat))?;
    if a.out == a.runs {
        return Err(format!(
            "{}: the output directory is the runs directory",
            a.out.display()
        )
        .into());
    }
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let settings = AnalyzeSettings {
        nperseg: a.nperseg,
        ..AnalyzeSettings::default()
    };
    let nyquist = set
        .runs
        .first()
        .map_or(f64::INFINITY, |(_, r)| 0.5 * r.fs_hz());
    let fmax = a.fmax.unwrap_or_else(|| {
        set.manifest
            .excitation_hz
            .map_or(nyquist, |band| band.hi_hz().min(nyquist))
    });
    let window = a.window.or_else(|| default_window(&set));
    let files = write_report(&set, &settings, window, fmax, &a.out)
        .map_err(|e| format!("{}: {e}", a.runs.display()))?;
    print_written(&files);
    Ok(())
}

/// `avc report RESULTS.json`: the figures of the numbers of `avc analyze`.
fn report_results(a: &Args) -> CmdResult {
    if a.window.is_some() || a.nperseg.is_some() || a.fmax.is_some() {
        return Err(format!(
            "{}: --window, --nperseg and --fmax apply to a runs directory, not to a RESULTS.json",
            a.runs.display()
        )
        .into());
    }
    let results = read_results(&a.runs)?;
    avc_ident::fsio::ensure_not_input(&a.out, &[a.runs.as_path()])?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let files = write_results_figures(&results, &a.out)
        .map_err(|e| format!("{}: {e}", a.runs.display()))?;
    print_written(&files);
    Ok(())
}

/// The figures of an FRF file, against a model when given.
fn report_frf(a: &Args) -> CmdResult {
    let frf = read_frf(&a.runs, a.format.format, a.csv.delimiter)?;
    let model = a.model.as_deref().map(read_model).transpose()?;
    let mut inputs = vec![a.runs.as_path()];
    inputs.extend(a.model.as_deref());
    avc_ident::fsio::ensure_not_input(&a.out, &inputs)?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let source = a.runs.display().to_string();
    let what = FitInputs {
        model: model.as_ref(),
        singular_values: None,
        source: &source,
    };
    print_written(&write_fit_figures(&frf, &what, &a.out)?);
    Ok(())
}

fn print_written(files: &[PathBuf]) {
    for f in files {
        println!("wrote {}", f.display());
    }
}
