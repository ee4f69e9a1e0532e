//! `avc frf`: time records -> FRF (Welch H1/H2 with coherence).

use super::input::{FormatArg, MatArgs};
use super::CmdResult;
use avc_ident::frf::write_frf;
use avc_ident::import::read_record;
use avc_ident::spectral::{estimate_frf, Detrend, Estimator, Overlap, WelchConfig};
use avc_ident::window::{enbw_bins, Window};
use std::path::PathBuf;

/// Estimate FRFs and coherence from a time record (Welch averaging, scipy `csd` conventions).
///
/// Example: `avc frf --input run.csv --excitation shaker --response ldv --nperseg 16384
/// --overlap 0.6667 --window hann --estimator h1 --fmin 0 --fmax 800 -o frf.csv`
#[derive(clap::Args)]
pub struct Args {
    /// Time record: CSV (`time_s` or `k` + `# fs_hz=` first column, one column per channel),
    /// UFF58 time responses (function type 1, one dataset per channel) or MAT (dSPACE struct or
    /// numeric matrix).
    #[arg(short, long)]
    input: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    mat: MatArgs,
    /// Excitation channels (comma-separated), the FRF inputs.
    #[arg(long, value_delimiter = ',', required = true)]
    excitation: Vec<String>,
    /// Response channels (comma-separated), the FRF outputs.
    #[arg(long, value_delimiter = ',', required = true)]
    response: Vec<String>,
    /// Segment length in samples (fs / nperseg is the resolution).
    #[arg(long, default_value_t = 16384)]
    nperseg: usize,
    /// Overlap as a fraction of the segment in [0, 1); noverlap = round(fraction * nperseg).
    /// Default 0.5 (scipy's nperseg // 2 for even nperseg).
    #[arg(long, conflicts_with = "noverlap")]
    overlap: Option<f64>,
    /// Overlap in samples (instead of --overlap).
    #[arg(long)]
    noverlap: Option<usize>,
    /// hann (periodic), hann-symmetric (MATLAB/Octave), hamming, flattop or rectangular.
    #[arg(long, default_value = "hann")]
    window: Window,
    /// Per-segment detrend: none, constant (segment mean, scipy's default) or linear.
    #[arg(long, default_value = "constant")]
    detrend: Detrend,
    /// h1 (output noise) or h2 (input noise; one excitation or as many responses as excitations).
    #[arg(long, default_value = "h1")]
    estimator: Estimator,
    /// Lowest frequency kept, Hz.
    #[arg(long)]
    fmin: Option<f64>,
    /// Highest frequency kept, Hz.
    #[arg(long)]
    fmax: Option<f64>,
    /// Output FRF CSV (re/im with coherence).
    #[arg(short, long)]
    out: PathBuf,
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

pub fn run(a: Args) -> CmdResult {
    avc_ident::fsio::ensure_not_input(&a.out, &[&a.input])?;
    let rec = read_record(&a.input, a.format.format, &a.mat.options())?;
    let overlap = match a.noverlap {
        Some(n) => Overlap::Samples(n),
        None => Overlap::Fraction(a.overlap.unwrap_or(0.5)),
    };
    let config = WelchConfig {
        nperseg: a.nperseg,
        overlap,
        window: a.window,
        detrend: a.detrend,
    };
    let est = estimate_frf(
        &rec,
        &strs(&a.excitation),
        &strs(&a.response),
        &config,
        a.estimator,
        a.fmin,
        a.fmax,
    )
    .map_err(|e| format!("{}: {e}", a.input.display()))?;
    let f = est.frf.freqs_hz();
    let settings = format!(
        "avc frf: {:?} from {}, fs_hz={}, nperseg={}, noverlap={}, window={}, detrend={:?}, averages={}",
        a.estimator,
        a.input.display(),
        rec.fs_hz(),
        a.nperseg,
        est.noverlap,
        a.window,
        a.detrend,
        est.averages
    );
    write_frf(
        &est.frf,
        &a.out,
        &[
            &settings,
            "one-sided Welch density spectra (scipy csd conventions); .coh = ordinary coherence",
        ],
    )?;
    println!(
        "wrote {}: {} x {} FRF ({:?}), {} averages, noverlap {} ({:.2} %), df = {} Hz, {} to {} Hz ({} lines), ENBW {:.3} bins",
        a.out.display(),
        est.frf.noutputs(),
        est.frf.ninputs(),
        a.estimator,
        est.averages,
        est.noverlap,
        100.0 * est.noverlap as f64 / a.nperseg as f64,
        est.df_hz,
        f[0],
        f[f.len() - 1],
        f.len(),
        enbw_bins(&a.window.samples(a.nperseg)),
    );
    for (y, mc) in est.frf.outputs().iter().zip(&est.multiple_coherence) {
        let mut v: Vec<f64> = mc.iter().copied().filter(|c| c.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        if let (Some(min), Some(med)) = (v.first(), v.get(v.len() / 2)) {
            println!("  multiple coherence {y}: median {med:.4}, min {min:.4}");
        }
    }
    Ok(())
}
