//! `avc frf`: time records -> FRF (Welch H1/H2 with coherence, the Local Polynomial Method, or
//! periodic excitation).

use super::input::{record_channels, BandArgs, CsvArg, FormatArg, MatArgs};
use super::CmdResult;
use avc_ident::band::Band;
use avc_ident::frf::write_frf;
use avc_ident::import::read_record;
use avc_ident::lpm::{estimate_frf_lpm, LpmConfig, DEFAULT_DEGREE};
use avc_ident::periodic::{estimate_frf_periodic, PeriodicConfig};
use avc_ident::record::TimeRecord;
use avc_ident::spectral::{estimate_frf, Detrend, Estimator, Overlap, WelchConfig};
use avc_ident::window::{enbw_bins, Window};
use std::path::PathBuf;

/// Estimate FRFs from a time record: Welch averaging (scipy `csd` conventions) with coherence,
/// the Local Polynomial Method on the whole record (no window, leakage removed, the standard
/// deviation of every line), or periodic excitation (multisines: whole periods, no window, the
/// standard deviation from the spread between periods).
///
/// Examples: `avc frf --input run.csv --excitation shaker --response ldv --nperseg 16384
/// --overlap 0.6667 --window hann --estimator h1 --fmin 0 --fmax 800 -o frf.csv`;
/// `avc frf --input rec.csv --excitation piezo1,piezo2,shaker --response ldv --estimator lpm
/// --fmin 1 --fmax 250 -o frf_lpm.csv`;
/// `avc frf --input ms.csv --excitation piezo1,piezo2,shaker --response ldv --estimator periodic
/// --period 16384 --fmax 800 -o frf_ms.csv`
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
    csv: CsvArg,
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
    /// h1 (output noise), h2 (input noise; one excitation or as many responses as excitations),
    /// lpm: the Local Polynomial Method (Pintelon et al. 2010) on the DFT of the whole record,
    /// every DFT line in the band, with `.std` columns; or periodic: a record of whole periods of
    /// a periodic excitation (`--period`, `--blocks`), the excited lines with `.std` columns. The
    /// Welch settings apply to h1 and h2 only.
    #[arg(long, default_value = "h1")]
    estimator: EstimatorArg,
    /// Periodic: samples per period (the line spacing is fs / period).
    #[arg(long, required_if_eq("estimator", "periodic"))]
    period: Option<usize>,
    /// Periodic: blocks of equal length into which the record divides, each with its own
    /// excitation (at least one per excitation channel; default: one per excitation channel).
    #[arg(long)]
    blocks: Option<usize>,
    /// Periodic: periods dropped at the start of every block (the transient).
    #[arg(long, default_value_t = 1)]
    transient_periods: usize,
    /// LPM: polynomial degree R of the FRF and of the transient over the local window.
    #[arg(long, default_value_t = DEFAULT_DEGREE)]
    lpm_degree: usize,
    /// LPM: half-width n of the local window (2n + 1 lines). Default: the smallest leaving m + 1
    /// degrees of freedom, n = (R + 2)(m + 1) / 2 rounded down (3 inputs: 8).
    #[arg(long)]
    lpm_half_width: Option<usize>,
    /// Welch: also write the standard deviation of every line (`.std`, Bendat & Piersol, from the
    /// multiple coherence and the independent averages). Always written by lpm and periodic.
    #[arg(long)]
    std: bool,
    #[command(flatten)]
    band: BandArgs,
    /// Output FRF CSV (re/im with coherence).
    #[arg(short, long)]
    out: PathBuf,
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// `--estimator`: a Welch estimator, the LPM or periodic excitation.
#[derive(Clone, Copy, Debug)]
enum EstimatorArg {
    Welch(Estimator),
    Lpm,
    Periodic,
}

impl std::str::FromStr for EstimatorArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "lpm" | "LPM" => Ok(Self::Lpm),
            "periodic" => Ok(Self::Periodic),
            _ => s
                .parse()
                .map(Self::Welch)
                .map_err(|_| format!("unknown estimator `{s}` (expected h1, h2, lpm or periodic)")),
        }
    }
}

pub fn run(mut a: Args) -> CmdResult {
    let band = a.band.band()?;
    avc_ident::fsio::ensure_not_input(&a.out, &[&a.input])?;
    let rec = read_record(&a.input, a.format.format, &a.csv.record_options(&a.mat))?;
    a.response = record_channels(&rec, &a.response);
    a.excitation = record_channels(&rec, &a.excitation);
    match a.estimator {
        EstimatorArg::Welch(estimator) => welch(&a, &rec, estimator, band),
        EstimatorArg::Lpm => lpm(&a, &rec, band),
        EstimatorArg::Periodic => periodic(&a, &rec, band),
    }
}

fn periodic(a: &Args, rec: &TimeRecord, band: Band) -> CmdResult {
    let config = PeriodicConfig {
        period: a.period.ok_or("--estimator periodic needs --period")?,
        blocks: a.blocks.unwrap_or(a.excitation.len()),
        transient_periods: a.transient_periods,
    };
    let est = estimate_frf_periodic(rec, &strs(&a.excitation), &strs(&a.response), &config, band)
        .map_err(|e| format!("{}: {e}", a.input.display()))?;
    let f = est.frf.freqs_hz();
    let settings = format!(
        "avc frf: periodic from {}, fs_hz={}, samples={}, period={}, blocks={}, transient_periods={}, periods_used={}",
        a.input.display(),
        rec.fs_hz(),
        rec.len(),
        config.period,
        est.blocks,
        config.transient_periods,
        est.periods
    );
    write_frf(
        &est.frf,
        &a.out,
        &[
            &settings,
            "periodic excitation: period-averaged DFTs, no window; .std = standard deviation of the complex estimate from the spread between periods",
        ],
    )?;
    println!(
        "wrote {}: {} x {} FRF (periodic, {} block(s) of {} periods used), df = {} Hz, {} to {} Hz ({} excited lines, {} unexcited left out)",
        a.out.display(),
        est.frf.noutputs(),
        est.frf.ninputs(),
        est.blocks,
        est.periods,
        est.df_hz,
        f[0],
        f[f.len() - 1],
        f.len(),
        est.unexcited_lines,
    );
    print_noise(est.frf.outputs(), &est.relative_noise);
    Ok(())
}

/// The median and largest noise-to-response ratio of every response.
fn print_noise(outputs: &[String], relative_noise: &[Vec<f64>]) {
    for (y, noise) in outputs.iter().zip(relative_noise) {
        let mut v: Vec<f64> = noise.clone();
        v.sort_by(f64::total_cmp);
        println!(
            "  noise/response {y}: median {:.3e}, max {:.3e}",
            v[v.len() / 2],
            v[v.len() - 1]
        );
    }
}

fn lpm(a: &Args, rec: &TimeRecord, band: Band) -> CmdResult {
    let config = LpmConfig {
        degree: a.lpm_degree,
        half_width: a.lpm_half_width,
    };
    let est = estimate_frf_lpm(rec, &strs(&a.excitation), &strs(&a.response), &config, band)
        .map_err(|e| format!("{}: {e}", a.input.display()))?;
    let f = est.frf.freqs_hz();
    let settings = format!(
        "avc frf: LPM from {}, fs_hz={}, samples={}, degree={}, half_width={}, dof={}",
        a.input.display(),
        rec.fs_hz(),
        rec.len(),
        est.degree,
        est.half_width,
        est.dof
    );
    write_frf(
        &est.frf,
        &a.out,
        &[
            &settings,
            "Local Polynomial Method (Pintelon et al. 2010) on the DFT of the whole record, no window; .std = standard deviation of the complex estimate",
        ],
    )?;
    println!(
        "wrote {}: {} x {} FRF (LPM, degree {}, {} lines per window, {} dof), df = {} Hz, {} to {} Hz ({} lines)",
        a.out.display(),
        est.frf.noutputs(),
        est.frf.ninputs(),
        est.degree,
        2 * est.half_width + 1,
        est.dof,
        est.df_hz,
        f[0],
        f[f.len() - 1],
        f.len(),
    );
    print_noise(est.frf.outputs(), &est.relative_noise);
    Ok(())
}

fn welch(a: &Args, rec: &TimeRecord, estimator: Estimator, band: Band) -> CmdResult {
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
        rec,
        &strs(&a.excitation),
        &strs(&a.response),
        &config,
        estimator,
        band,
    )
    .map_err(|e| format!("{}: {e}", a.input.display()))?;
    let frf = if a.std {
        est.frf.clone().with_std(est.std.clone())?
    } else {
        est.frf.clone()
    };
    let f = est.frf.freqs_hz();
    let settings = format!(
        "avc frf: {:?} from {}, fs_hz={}, nperseg={}, noverlap={}, window={}, detrend={:?}, averages={}",
        estimator,
        a.input.display(),
        rec.fs_hz(),
        a.nperseg,
        est.noverlap,
        a.window,
        a.detrend,
        est.averages
    );
    let about = if a.std {
        format!(
            "one-sided Welch density spectra (scipy csd conventions); .coh = ordinary coherence; .std = standard deviation of H1 (Bendat & Piersol), {:.2} independent averages",
            est.independent_averages
        )
    } else {
        "one-sided Welch density spectra (scipy csd conventions); .coh = ordinary coherence".into()
    };
    write_frf(&frf, &a.out, &[&settings, &about])?;
    println!(
        "wrote {}: {} x {} FRF ({:?}), {} averages, noverlap {} ({:.2} %), df = {} Hz, {} to {} Hz ({} lines), ENBW {:.3} bins",
        a.out.display(),
        est.frf.noutputs(),
        est.frf.ninputs(),
        estimator,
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
