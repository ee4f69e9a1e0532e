//! `avc analyze`: a runs directory -> the numbers that decide (RESULTS.json and a table).

use super::input::{FormatArg, MatArgs};
use super::CmdResult;
use avc_analysis::evaluate::{evaluate_runs, write_results, AnalyzeSettings, Results};
use avc_analysis::runs::{read_runs, run_file};
use std::path::PathBuf;

/// Evaluate the runs of one scenario (simulated or recorded): output RMS and its ratio to the
/// open loop, saturation per actuator, observer error, closed-loop FRF disturbance -> output
/// (Welch H1, Hann, overlap 2/3) with coherence, attenuation per mode, band RMS ratio and the
/// bands where the closed loop amplifies — the last three only where the disturbance excites
/// (the manifest's `excitation_hz`; without it, modes with open-loop coherence >= 0.25; `-`
/// and null elsewhere).
///
/// Imperfect runs (a recorded lab run with gaps, `avc simulate --fault`): `NaN` samples in a CSV
/// run are missing ones; the manifest's `faults` are reported with their intervals, the
/// time-domain numbers are taken outside them and without the missing samples, and the Welch
/// segments holding a missing sample are left out of the FRFs (the counts are printed).
///
/// Example: `avc analyze runs/random -o results/random.json --nperseg 16384`
#[derive(clap::Args)]
pub struct Args {
    /// Runs directory: `manifest.json` and one time record per controller, `<controller>.csv`,
    /// `.uff`, `.unv` or `.mat` (whichever exists; only one may).
    runs_dir: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    mat: MatArgs,
    /// Welch segment length (default: the largest power of two giving at least 8 averages).
    #[arg(long)]
    nperseg: Option<usize>,
    /// Half-width of the open-loop peak search around each mode, relative (the closed-loop
    /// peak is searched between the neighbouring modes).
    #[arg(long, default_value_t = AnalyzeSettings::default().mode_window)]
    mode_window: f64,
    /// Closed-loop amplification (dB over the open loop) reported as a band.
    #[arg(long, default_value_t = AnalyzeSettings::default().amplification_db)]
    amplification_db: f64,
    /// Output JSON.
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(a: Args) -> CmdResult {
    let set = read_runs(&a.runs_dir, a.format.format, &a.mat.options())?;
    let mut inputs = vec![a.runs_dir.join("manifest.json")];
    for c in &set.manifest.controllers {
        inputs.push(run_file(&a.runs_dir, c, a.format.format)?);
    }
    let refs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    avc_ident::fsio::ensure_not_input(&a.out, &refs)?;
    let settings = AnalyzeSettings {
        nperseg: a.nperseg,
        mode_window: a.mode_window,
        amplification_db: a.amplification_db,
    };
    let results =
        evaluate_runs(&set, &settings).map_err(|e| format!("{}: {e}", a.runs_dir.display()))?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_results(&results, &a.out)?;
    print_table(&results);
    println!("wrote {}", a.out.display());
    Ok(())
}

fn print_table(r: &Results) {
    println!(
        "{}: {} -> {}, H1 nperseg {} ({} averages, df {} Hz), {:.1}..{:.1} Hz; judged over {:.1}..{:.1} Hz{}",
        r.scenario,
        r.disturbance,
        r.output,
        r.nperseg,
        r.averages,
        r.df_hz,
        r.band_hz.lo_hz(),
        r.band_hz.hi_hz(),
        r.judged_band_hz.lo_hz(),
        r.judged_band_hz.hi_hz(),
        if r.excitation_hz.is_some() {
            " (the excitation band)"
        } else {
            " (no excitation band in the manifest: modes judged by open-loop coherence)"
        }
    );
    for f in &r.faults {
        println!(
            "fault {}: {} s .. {} s (left out of the time-domain numbers)",
            f.fault, f.start_s, f.end_s
        );
    }
    for run in r
        .runs
        .iter()
        .filter(|run| run.excluded_samples > 0 || run.dropped_segments > 0)
    {
        println!(
            "{}: {} samples left out of the time-domain numbers, {} Welch segments with a missing sample dropped",
            run.controller, run.excluded_samples, run.dropped_segments
        );
    }
    println!(
        "{:<12} {:>11} {:>9} {:>9} {:>9} {:>9} {:>6}  attenuation per mode (dB)",
        "controller", "rms", "rms/open", "band/open", "sat [s]", "violat.", "coh"
    );
    for run in &r.runs {
        let sat: f64 = run
            .actuators
            .iter()
            .map(|u| u.saturation.time_s)
            .fold(0.0, f64::max);
        let viol: usize = run.actuators.iter().map(|u| u.saturation.violations).sum();
        let (ratio, band, modes) = match &run.versus_open {
            Some(v) => (
                format!("{:.4}", v.rms_ratio),
                format!("{:.4}", v.band_rms_ratio),
                v.modes
                    .iter()
                    .map(|m| match m.attenuation_db() {
                        Some(db) => format!("{:.1} Hz: {db:+.1}", m.freq_hz),
                        None => format!("{:.1} Hz: -", m.freq_hz),
                    })
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            None => ("-".into(), "-".into(), String::new()),
        };
        println!(
            "{:<12} {:>11.4e} {:>9} {:>9} {:>9.3} {:>9} {:>6.3}  {}",
            run.controller, run.output_rms, ratio, band, sat, viol, run.coherence.median, modes
        );
    }
}
