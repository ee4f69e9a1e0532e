//! `avc impact`: a hammer test -> FRF (one record per hit, force and exponential windows, clipped
//! and double hits rejected).

use super::input::{record_channels, BandArgs, CsvArg, FormatArg, MatArgs};
use super::CmdResult;
use avc_ident::frf::write_frf;
use avc_ident::impact::{impact_frf, ImpactConfig};
use avc_ident::import::read_record;
use avc_ident::spectral::Estimator;
use std::path::PathBuf;

/// FRF from an impact (hammer) test: every hit of the force channel starts a record of
/// `--record-samples` samples; records with a clipped channel (>= 3 samples at its maximum) or a
/// second hit are rejected with the reason; the rest are windowed (force window on the force,
/// exponential window on force and responses) and averaged into H1 or H2 with coherence and the
/// H1 standard deviation.
///
/// Example: `avc impact --input hammer.csv --excitation force --response acc --record-samples 2048
/// --pretrigger 20 --force-window 0.05 --exp-window 0.25 -o frf.csv`
#[derive(clap::Args)]
pub struct Args {
    /// Time record (CSV, UFF58 or MAT, as `avc frf` reads).
    #[arg(short, long)]
    input: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    csv: CsvArg,
    #[command(flatten)]
    mat: MatArgs,
    /// The force (hammer) channel.
    #[arg(long)]
    excitation: String,
    /// Response channels (comma-separated).
    #[arg(long, value_delimiter = ',', required = true)]
    response: Vec<String>,
    /// Samples per hit record (fs / N is the resolution).
    #[arg(long)]
    record_samples: usize,
    /// Samples kept before the trigger.
    #[arg(long, default_value_t = 0)]
    pretrigger: usize,
    /// Force window: the fraction of the record kept on the force channel (zero after it).
    #[arg(long)]
    force_window: Option<f64>,
    /// Exponential window time constant in s, on force and responses; it adds the decay rate
    /// 1/TAU to every pole (printed; remove it with `avc identify --exp-decay`).
    #[arg(long)]
    exp_window: Option<f64>,
    /// Trigger level as a fraction of the peak force (at least 5 x the noise rms).
    #[arg(long, default_value_t = 0.05)]
    trigger: f64,
    /// Trigger level in force units above the median (instead of --trigger).
    #[arg(long)]
    trigger_level: Option<f64>,
    /// h1 or h2.
    #[arg(long, default_value = "h1")]
    estimator: Estimator,
    #[command(flatten)]
    band: BandArgs,
    /// Output FRF CSV (re/im, coherence, std).
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(mut a: Args) -> CmdResult {
    let band = a.band.band()?;
    avc_ident::fsio::ensure_not_input(&a.out, &[&a.input])?;
    let rec = read_record(&a.input, a.format.format, &a.csv.record_options(&a.mat))?;
    a.response = record_channels(&rec, &a.response);
    a.excitation = record_channels(&rec, std::slice::from_ref(&a.excitation)).remove(0);
    let config = ImpactConfig {
        pretrigger: a.pretrigger,
        force_window: a.force_window,
        exp_tau_s: a.exp_window,
        trigger_fraction: a.trigger,
        trigger_level: a.trigger_level,
        ..ImpactConfig::new(a.record_samples)
    };
    let responses: Vec<&str> = a.response.iter().map(String::as_str).collect();
    let est = impact_frf(&rec, &a.excitation, &responses, &config, a.estimator, band)
        .map_err(|e| format!("{}: {e}", a.input.display()))?;
    let used = est.hits.iter().filter(|h| h.rejected.is_none()).count();
    println!(
        "{} hit(s) found (trigger {:.4e}), {used} used:",
        est.hits.len(),
        est.trigger
    );
    for (k, h) in est.hits.iter().enumerate() {
        match &h.rejected {
            None => println!(
                "  hit {:>3} at {:>9.4} s, peak {:.4e}: used",
                k + 1,
                h.time_s,
                h.peak
            ),
            Some(r) => println!(
                "  hit {:>3} at {:>9.4} s, peak {:.4e}: rejected, {r}",
                k + 1,
                h.time_s,
                h.peak
            ),
        }
    }
    let mut comments = vec![format!(
        "avc impact: {:?} from {}, fs_hz={}, record_samples={}, pretrigger={}, force_window={}, exp_window_tau_s={}, hits used {used} of {}",
        a.estimator,
        a.input.display(),
        rec.fs_hz(),
        a.record_samples,
        a.pretrigger,
        a.force_window.map_or("none".into(), |v| v.to_string()),
        a.exp_window.map_or("none".into(), |v| v.to_string()),
        est.hits.len()
    )];
    if let Some(rate) = est.exp_decay_per_s {
        let at = |f: f64| 100.0 * rate / (2.0 * std::f64::consts::PI * f);
        let note = format!(
            "exponential window: every pole moved left by {rate} 1/s (added damping ratio 1/(2 pi f tau): {:.4} % at 10 Hz, {:.4} % at 100 Hz); remove it with `avc identify --exp-decay {rate}`",
            at(10.0),
            at(100.0)
        );
        println!("{note}");
        comments.push(note);
    }
    let frf = est
        .estimate
        .frf
        .clone()
        .with_std(est.estimate.std.clone())?;
    let refs: Vec<&str> = comments.iter().map(String::as_str).collect();
    write_frf(&frf, &a.out, &refs)?;
    let f = frf.freqs_hz();
    println!(
        "wrote {}: {} x 1 FRF ({:?}), {used} averages, df = {} Hz, {} to {} Hz ({} lines)",
        a.out.display(),
        frf.noutputs(),
        a.estimator,
        est.estimate.df_hz,
        f[0],
        f[f.len() - 1],
        f.len()
    );
    Ok(())
}
