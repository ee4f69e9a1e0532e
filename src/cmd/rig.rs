//! `avc rig`: the virtual smart-beam rig — truth model export, measurement experiments and the
//! embedded dataset.

use super::CmdResult;
use avc_analysis::rig::config::RigConfig;
use avc_analysis::rig::dataset::dataset_files;
use avc_analysis::rig::excitation::Grid;
use avc_analysis::rig::measure::{describe, Estimate, ExcitationPath, Experiment, Rate, Signal};
use avc_analysis::rig::truth::TruthModel;
use avc_ident::frf::write_frf;
use avc_ident::fsio::{ensure_not_input, write_atomic};
use avc_ident::model_io::write_model;
use avc_ident::record::write_record;
use std::path::{Path, PathBuf};

/// The virtual smart-beam rig of the paper's test bench (beam, piezo patches, shaker, LDV).
///
/// Examples:
/// `avc rig export -o truth.json`;
/// `avc rig measure --path disturbance --band 0:800 --averages 60 --seed 1 -o frf.csv`;
/// `avc rig measure --path plant --band 0:800 --excitation multisine --periods 4 -o plant.csv`;
/// `avc rig dataset -o datasets/rig`
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: RigCommand,
}

#[derive(clap::Subcommand)]
enum RigCommand {
    Export(ExportArgs),
    Measure(MeasureArgs),
    Dataset(DatasetArgs),
}

/// Write the continuous truth model (inputs: patches in DAQ V, shaker in N; outputs: ldv m/s,
/// force N, acc m/s^2) as model JSON and print its modes.
///
/// Example: `avc rig export --config rig.toml -o truth.json`
#[derive(clap::Args)]
struct ExportArgs {
    /// Rig configuration (TOML); the calibrated default when omitted (see datasets/rig/rig.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output model JSON.
    #[arg(short, long)]
    out: PathBuf,
}

/// Measure an FRF on the rig at fs = 2048 Hz to the LDV: band-limited random excitation with
/// Welch H1 (Hann, 16384-sample segments: 6400 lines of 0.125 Hz, 66.67 % overlap), or random-phase
/// multisines on the same lines (one block per driven input with orthogonal phases, 1 transient
/// period of 8 s dropped per block, the FRF from the period averages: no leakage, `.std` columns).
///
/// Example: `avc rig measure --path plant --band 0:250 --averages 60 --seed 1 -o plant.csv --record rec.csv`
#[derive(clap::Args)]
struct MeasureArgs {
    /// plant (every patch and the shaker, uncorrelated: multi-reference) or disturbance (shaker).
    #[arg(long)]
    path: ExcitationPath,
    /// Excited band F0:F1 in Hz (DC is never excited).
    #[arg(long, default_value = "0:800")]
    band: String,
    /// random (band-limited Gaussian noise, Welch H1) or multisine (periodic, leakage-free).
    #[arg(long, default_value = "random")]
    excitation: ExcitationArg,
    /// Random: number of Welch averages (sets the record length: 16384 + (N - 1) 5461 samples).
    #[arg(long, default_value_t = 60)]
    averages: usize,
    /// Multisine: periods used per block (each 8 s; one block per driven input, plus one
    /// transient period each).
    #[arg(long, default_value_t = 4)]
    periods: usize,
    /// Multisine: full (every line of the band) or odd (odd lines only) grid.
    #[arg(long, default_value = "full")]
    grid: Grid,
    /// Measure with the controller's own DAQ at this period (s) instead of the 2048 Hz analyser:
    /// commands held (ZOH) and delayed like the controller's, the FRF of the sampled plant up to
    /// 1 / (2 period), with what aliases (give `--sampling control-rate` to tune and predict).
    #[arg(long, value_name = "SECONDS")]
    control_period: Option<f64>,
    /// Seed of the excitation and noise generators.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Rig configuration (TOML); the calibrated default when omitted.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output FRF CSV.
    #[arg(short, long)]
    out: PathBuf,
    /// Also write the whole time record (CSV: commands and measured outputs).
    #[arg(long)]
    record: Option<PathBuf>,
}

/// Regenerate the embedded dataset (default rig, fixed experiments and seeds) into a folder.
///
/// Example: `avc rig dataset -o datasets/rig`
#[derive(clap::Args)]
struct DatasetArgs {
    /// Output folder (created if missing).
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(a: Args) -> CmdResult {
    match a.command {
        RigCommand::Export(a) => export(a),
        RigCommand::Measure(a) => measure(a),
        RigCommand::Dataset(a) => dataset(a),
    }
}

fn load(config: &Option<PathBuf>) -> Result<RigConfig, Box<dyn std::error::Error>> {
    Ok(match config {
        Some(p) => RigConfig::read(p)?,
        None => RigConfig::default(),
    })
}

fn inputs(config: &Option<PathBuf>) -> Vec<&Path> {
    config.iter().map(PathBuf::as_path).collect()
}

fn export(a: ExportArgs) -> CmdResult {
    let config = load(&a.config)?;
    ensure_not_input(&a.out, &inputs(&a.config))?;
    let truth = TruthModel::new(&config)?;
    let freqs = truth.natural_frequencies_hz();
    let desc = format!(
        "avc rig export: virtual rig truth model ({:?} structure, {} modes) from {}",
        config.structure,
        freqs.len(),
        a.config
            .as_ref()
            .map_or("the default configuration".into(), |p| p
                .display()
                .to_string())
    );
    write_model(&truth.sys, &a.out, Some(&desc))?;
    println!(
        "wrote {} ({} states; inputs {}; outputs {})",
        a.out.display(),
        truth.sys.nstates(),
        truth.sys.inputs().join(", "),
        truth.sys.outputs().join(", ")
    );
    println!("mode  freq_hz    zeta");
    for (k, (f, z)) in freqs.iter().zip(&truth.zeta).enumerate() {
        println!("{:>4}  {f:>9.3}  {z:.4}", k + 1);
    }
    Ok(())
}

/// `--excitation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ExcitationArg {
    Random,
    Multisine,
}

impl std::str::FromStr for ExcitationArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "random" => Ok(Self::Random),
            "multisine" => Ok(Self::Multisine),
            _ => Err(format!(
                "unknown excitation `{s}` (expected random or multisine)"
            )),
        }
    }
}

fn measure(a: MeasureArgs) -> CmdResult {
    let config = load(&a.config)?;
    let signal = match a.excitation {
        ExcitationArg::Random => Signal::Random {
            averages: a.averages,
        },
        ExcitationArg::Multisine => Signal::Multisine {
            grid: a.grid,
            periods: a.periods,
        },
    };
    let experiment = Experiment {
        path: a.path,
        band: a.band.parse().map_err(|e| format!("--band: {e}"))?,
        signal,
        rate: match a.control_period {
            Some(ts) => Rate::Control { ts },
            None => Rate::Analyser,
        },
        seed: a.seed,
    };
    let ins = inputs(&a.config);
    ensure_not_input(&a.out, &ins)?;
    if let Some(r) = &a.record {
        ensure_not_input(r, &ins)?;
    }
    let m = experiment.run(&config)?;
    let about = describe(&config, &experiment);
    write_frf(m.estimate.frf(), &a.out, &[&about])?;
    if let Some(r) = &a.record {
        write_record(&m.record, r, &[&about])?;
        println!("wrote {} ({} samples)", r.display(), m.record.len());
    }
    let sorted = |v: &[f64]| {
        let mut s: Vec<f64> = v.iter().copied().filter(|c| c.is_finite()).collect();
        s.sort_by(f64::total_cmp);
        s
    };
    match &m.estimate {
        Estimate::Welch(e) => {
            let coh = sorted(&e.multiple_coherence[0]);
            println!(
                "wrote {} ({} lines, {} averages, df = {} Hz; multiple coherence min {:.3}, median {:.4})",
                a.out.display(),
                e.frf.nfreqs(),
                e.averages,
                e.df_hz,
                coh.first().copied().unwrap_or(f64::NAN),
                coh.get(coh.len() / 2).copied().unwrap_or(f64::NAN)
            );
        }
        Estimate::Periodic(e) => {
            let noise = sorted(&e.relative_noise[0]);
            println!(
                "wrote {} ({} excited lines, {} block(s) of {} periods, df = {} Hz; noise/response median {:.2e}, max {:.2e})",
                a.out.display(),
                e.frf.nfreqs(),
                e.blocks,
                e.periods,
                e.df_hz,
                noise.get(noise.len() / 2).copied().unwrap_or(f64::NAN),
                noise.last().copied().unwrap_or(f64::NAN)
            );
        }
    }
    Ok(())
}

fn dataset(a: DatasetArgs) -> CmdResult {
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("{}: cannot create: {e}", a.out.display()))?;
    for f in dataset_files()? {
        let path = a.out.join(f.name);
        write_atomic(&path, f.contents.as_bytes())?;
        println!("wrote {} ({} bytes)", path.display(), f.contents.len());
    }
    Ok(())
}
