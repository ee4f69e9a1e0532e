//! `avc report`: the scenario figures of a runs directory (simulated or recorded).

use super::input::{FormatArg, MatArgs};
use super::CmdResult;
use avc_analysis::evaluate::AnalyzeSettings;
use avc_analysis::paper::scenario_figures::{default_window, write_report};
use avc_analysis::runs::read_runs;
use std::path::PathBuf;

/// Draw the figures of one scenario's runs: output, applied voltages (with the limit),
/// commands, observer output error, disturbance estimation error, closed-loop FRF
/// disturbance -> output with its coherence, and the controllers' FRF output -> actuators (H2).
/// PNG and SVG of each in the output directory.
///
/// The argument must be a runs directory (ARCHITECTURE.md "Runs directory"): a RESULTS.json
/// of `avc analyze` holds neither the time records nor the FRFs the figures are drawn from, and
/// is refused with a pointer to its runs directory.
///
/// Example: `avc report runs/pulse -o report/pulse --window 0.3:2`
#[derive(clap::Args)]
pub struct Args {
    /// Runs directory: `manifest.json` and one time record per controller, `<controller>.csv`,
    /// `.uff`, `.unv` or `.mat` (whichever exists; only one may).
    runs: PathBuf,
    #[command(flatten)]
    format: FormatArg,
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
    if a.runs.is_file() {
        return Err(format!(
            "{}: avc report draws a runs directory (RESULTS.json holds no time records or FRFs); \
             give the runs directory it was analysed from",
            a.runs.display()
        )
        .into());
    }
    let set = read_runs(&a.runs, a.format.format, &a.mat.options())?;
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
            .map_or(nyquist, |[_, f1]| f1.min(nyquist))
    });
    let window = a.window.or_else(|| default_window(&set));
    let files = write_report(&set, &settings, window, fmax, &a.out)
        .map_err(|e| format!("{}: {e}", a.runs.display()))?;
    for f in &files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
