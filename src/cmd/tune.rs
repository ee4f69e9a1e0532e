//! `avc tune`: measured FRFs -> a repetitive-MPC design searched for the largest attenuation of
//! the target modes under a bounded amplification (analysis::tune).

use super::input::{CsvArg, FormatArg};
use super::CmdResult;
use avc_analysis::predict::figure::prediction_figure;
use avc_analysis::predict::{predict_design, MeasuredLoop, PredictSettings, Sampling};
use avc_analysis::tune::{
    robust::ROBUST_CASES, tune, DesignBands, Evaluation, Knobs, Reach, TuneResult, TuneSettings,
    REACH_DB,
};
use avc_control::design::DesignConfig;
use avc_ident::band::Band;
use avc_ident::fsio::{ensure_not_input, write_atomic};
use avc_ident::import::read_frf;
use avc_ident::model_io::model_to_json;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Search a repetitive-MPC design from measured FRFs only: identify the design plant (on the
/// target band and on the whole measured band) and the disturbance generator, then search gamma,
/// the input weight, the observer's measurement weight and one output weight per mode, with and
/// without the repetitive internal model, for the largest smallest attenuation of the lowest
/// resonances (`--target-modes`), subject to a stable predicted loop (generalised Nyquist), a return-
/// difference margin and a bound on the predicted amplification over the judged band (the
/// waterbed). Deterministic; the candidates of a sweep run on every core.
///
/// Writes the design JSON (`avc simulate` takes it) and beside it `<stem>.toml` (the settings),
/// `<stem>.plant.json` and `<stem>.generator.json`, so that `avc design --plant <stem>.plant.json
/// --disturbance <stem>.generator.json --config <stem>.toml` reproduces it. With `--report DIR`:
/// `tune.json` (the best design with and without the internal model, their predicted metrics)
/// and the predicted closed-loop figure of each.
///
/// Example: `avc tune --plant-frf plant.csv --disturbance-frf dist.csv --config
/// datasets/rig/design.toml -o tuned.json --report tune/`
#[derive(clap::Args)]
pub struct Args {
    /// Plant FRF: the output over every actuator (and the disturbance input), CSV or UFF.
    #[arg(long)]
    plant_frf: PathBuf,
    /// Disturbance FRF: the output over the disturbance input, on the plant FRF's lines.
    #[arg(long)]
    disturbance_frf: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    csv: CsvArg,
    /// Base design settings (TOML, as `avc design --config`): units, constraints, horizon,
    /// Laguerre network, r_weight the search scales.
    #[arg(long)]
    config: Option<PathBuf>,
    /// How many of the plant FRF's lowest resonances are the modes maximised.
    #[arg(long, default_value_t = TuneSettings::default().target_modes)]
    target_modes: usize,
    /// Largest predicted amplification allowed over the judged band, dB.
    #[arg(long, default_value_t = TuneSettings::default().amplification_db)]
    max_amplification_db: f64,
    /// Smallest return-difference margin sigma_min(I - L) allowed.
    #[arg(long, default_value_t = TuneSettings::default().margin)]
    margin: f64,
    /// Judged band (amplification bound, RMS ratio), `lo:hi` Hz.
    #[arg(long, default_value = "5:800")]
    judged: String,
    /// How the FRFs were measured: analyser (continuous FRFs; continuous design models, the loop
    /// adds the DAC's hold) or control-rate (by the controller's DAQ at the design's period with
    /// a ZOH drive, `avc rig measure --control-period`: discrete design models that contain what
    /// aliases).
    #[arg(long, default_value = "analyser")]
    sampling: Sampling,
    /// Design-plant models tried: target (the target band only: the paper's 0-250 Hz model),
    /// whole (the whole measured band only) or both.
    #[arg(long, default_value = "both")]
    design_band: DesignBands,
    /// Keep the paper's output weight (no mode-dependent weights in the search).
    #[arg(long)]
    no_mode_weights: bool,
    /// Require the design to stay stable on the measured FRF with every mode's damping halved
    /// and its frequency shifted by -5 / 0 / +5 % (through the whole-band model); without it
    /// the verdict is printed, not required.
    #[arg(long)]
    robust: bool,
    /// Output design JSON.
    #[arg(short, long)]
    out: PathBuf,
    /// Directory for tune.json and the prediction figures.
    #[arg(long)]
    report: Option<PathBuf>,
}

#[derive(Serialize)]
struct ChoiceReport<'a> {
    internal_model: &'a str,
    plant_model: Option<&'a str>,
    knobs: Option<&'a Knobs>,
    settings: Option<&'a DesignConfig>,
    predicted: Option<&'a Evaluation>,
}

#[derive(Serialize)]
struct Report<'a> {
    format: &'static str,
    settings: &'a TuneSettings,
    target_modes_hz: &'a [f64],
    plant_modes_hz: &'a [f64],
    plant_models: Vec<String>,
    evaluations: usize,
    best: &'a str,
    choices: Vec<ChoiceReport<'a>>,
    /// The target modes the best design attenuates by less than 6 dB, each searched alone.
    reach: &'a [Reach],
}

fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}{suffix}"))
}

pub fn run(a: Args) -> CmdResult {
    let settings = TuneSettings {
        target_modes: a.target_modes,
        judged_hz: a
            .judged
            .parse::<Band>()
            .map_err(|e| format!("--judged: {e}"))?,
        amplification_db: a.max_amplification_db,
        margin: a.margin,
        sampling: a.sampling,
        design_bands: a.design_band,
        mode_weights: !a.no_mode_weights,
        robust: a.robust,
    };
    let read = |p: &Path| {
        read_frf(p, a.format.format, a.csv.delimiter).map_err(|e| format!("{}: {e}", p.display()))
    };
    let plant = read(&a.plant_frf)?;
    let dist = read(&a.disturbance_frf)?;
    let base = match &a.config {
        Some(p) => DesignConfig::read(p)?,
        None => DesignConfig::default(),
    };
    let toml_path = sibling(&a.out, ".toml");
    let plant_path = sibling(&a.out, ".plant.json");
    let gen_path = sibling(&a.out, ".generator.json");
    let mut inputs: Vec<&Path> = vec![a.plant_frf.as_path(), a.disturbance_frf.as_path()];
    inputs.extend(a.config.as_deref());
    for out in [&a.out, &toml_path, &plant_path, &gen_path] {
        ensure_not_input(out, &inputs)?;
    }
    let bar = ProgressBar::new(1).with_style(
        ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} sweeps {elapsed}")
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
    );
    bar.set_prefix("tune");
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let result = tune(&plant, &dist, &base, &settings, &progress)?;
    bar.finish();
    let best = result.best();
    let d = &best.design;
    write_atomic(&a.out, d.to_json().as_bytes())?;
    let config_text = format!(
        "# avc tune: reproduce with `avc design --plant {} --disturbance {} --config {}`\n{}",
        plant_path.display(),
        gen_path.display(),
        toml_path.display(),
        toml::to_string(&d.config)?
    );
    write_atomic(&toml_path, config_text.as_bytes())?;
    write_atomic(
        &plant_path,
        model_to_json(&d.sources.plant, None).as_bytes(),
    )?;
    write_atomic(
        &gen_path,
        model_to_json(&d.sources.disturbance, None).as_bytes(),
    )?;
    print_result(&result);
    if let Some(dir) = &a.report {
        write_report(dir, &result, &settings, &plant, &dist)?;
    }
    println!(
        "wrote {} ({}, internal model `{}`), {}, {}, {}",
        a.out.display(),
        result.models.plants[best.knobs.plant].label,
        best.knobs.internal_model,
        toml_path.display(),
        plant_path.display(),
        gen_path.display()
    );
    Ok(())
}

/// What the search found for a mode the best design attenuates by less than [`REACH_DB`].
fn reach_line(m: &Reach) -> String {
    let alone = m
        .alone_modes_db
        .iter()
        .map(|v| format!("{v:+.1}"))
        .collect::<Vec<_>>()
        .join(" / ");
    if m.out_of_reach() {
        format!(
            "  mode at {:.1} Hz: {:+.1} dB; out of reach within these bounds: the same search \
             maximising it alone finds at most {:+.1} dB (target modes then {alone} dB); relax \
             --max-amplification-db or --margin, or change the bench where it limits the loop \
             (actuator placement, the anti-aliasing corner, the delay)",
            m.mode_hz, m.attenuation_db, m.alone_db
        )
    } else {
        format!(
            "  mode at {:.1} Hz: {:+.1} dB, below {REACH_DB} dB by a trade-off: a design \
             maximising it alone gives {:+.1} dB (target modes then {alone} dB); fewer \
             --target-modes attenuate it more",
            m.mode_hz, m.attenuation_db, m.alone_db
        )
    }
}

/// The robustness verdict of a design ([`Evaluation::unstable_perturbed`]).
fn robustness(unstable: Option<usize>, cases: usize) -> String {
    match unstable {
        None => "robustness not checked".into(),
        Some(0) => "stays stable with the damping halved at -5 / 0 / +5 % frequency".into(),
        Some(n) => format!(
            "predicted UNSTABLE in {n} of {cases} cases with the damping halved at -5 / 0 / +5 % \
             frequency (--robust asks for a design that is not)"
        ),
    }
}

fn print_result(r: &TuneResult) {
    println!(
        "target modes (Hz): {}; {} candidates evaluated",
        r.models
            .target_modes_hz
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        r.evaluations
    );
    for (im, t) in &r.per_internal_model {
        match t {
            None => println!("  internal model `{im}`: no design"),
            Some(t) => {
                let e = &t.evaluation;
                let k = &t.knobs;
                println!(
                    "  internal model `{im}`{}: {} | gamma {}, r x{}, rf {:e}, mode weights {:?}, observer weights {:?} (x qf_b) | \
                     attenuation (dB) {} | worst {:+.1} dB at {:.1} Hz, margin {:.3}, FRF RMS {:.3} x open | \
                     {}",
                    if e.feasible { "" } else { " (INFEASIBLE)" },
                    r.models.plants[k.plant].label,
                    k.gamma,
                    k.r_scale,
                    k.rf,
                    k.mode_weights,
                    k.observer_weights,
                    e.attenuation_db
                        .iter()
                        .map(|v| format!("{v:+.1}"))
                        .collect::<Vec<_>>()
                        .join(" / "),
                    e.worst_db,
                    e.worst_hz,
                    e.margin,
                    e.rms_ratio,
                    robustness(e.unstable_perturbed, ROBUST_CASES.len())
                );
            }
        }
    }
    for m in &r.reach {
        println!("{}", reach_line(m));
    }
}

fn write_report(
    dir: &Path,
    r: &TuneResult,
    settings: &TuneSettings,
    plant: &avc_ident::frf::Frf,
    dist: &avc_ident::frf::Frf,
) -> CmdResult {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let choices = r
        .per_internal_model
        .iter()
        .map(|(im, t)| ChoiceReport {
            internal_model: im,
            plant_model: t
                .as_ref()
                .map(|t| r.models.plants[t.knobs.plant].label.as_str()),
            knobs: t.as_ref().map(|t| &t.knobs),
            settings: t.as_ref().map(|t| &t.design.config),
            predicted: t.as_ref().map(|t| &t.evaluation),
        })
        .collect();
    let report = Report {
        format: "avc-tune-4",
        settings,
        target_modes_hz: &r.models.target_modes_hz,
        plant_modes_hz: &r.models.plant_modes_hz,
        plant_models: r.models.plants.iter().map(|p| p.label.clone()).collect(),
        evaluations: r.evaluations,
        best: &r.per_internal_model[r.best].0,
        choices,
        reach: &r.reach,
    };
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    write_atomic(&dir.join("tune.json"), json.as_bytes())?;
    for (im, t) in &r.per_internal_model {
        let Some(t) = t else { continue };
        let measured = MeasuredLoop::for_design(plant, Some(dist), &t.design, settings.sampling)?;
        let ps = PredictSettings {
            modes_hz: r.models.target_modes_hz.clone(),
            band_hz: settings.judged_hz,
            ..PredictSettings::default()
        };
        let p = predict_design(&measured, &t.design, &ps)?;
        prediction_figure(&p, measured.open(), None, &ps.modes_hz)?
            .save(&dir.join(format!("prediction_{im}")))?;
    }
    println!(
        "wrote {}/tune.json and the prediction figures",
        dir.display()
    );
    Ok(())
}
