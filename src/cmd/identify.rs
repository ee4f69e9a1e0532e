//! `avc identify`: a state-space model from an FRF by frequency-domain subspace identification.

use super::input::{BandArgs, CsvArg, FormatArg};
use super::CmdResult;
use avc_analysis::report::{write_fit_figures, FitInputs};
use avc_ident::band::Band;
use avc_ident::frf::Frf;
use avc_ident::identify::{coherence_weights, identify, std_weights, Target};
use avc_ident::import::read_frf;
use avc_ident::lti::{Domain, StateSpace};
use avc_ident::model_io::write_model;
use avc_ident::refine::{refine, RefineOptions, Refined};
use avc_ident::subspace::fit::{fit_report, to_db, FitReport};
use avc_ident::subspace::order::DEFAULT_REL_TOL;
use avc_ident::subspace::{Feedthrough, Identified, Options, Order, Stability};
use avc_ident::zeros::channel_zeros;
use std::path::PathBuf;

/// Identify a state-space model from an FRF (McKelvey–Akçay–Ljung subspace method).
///
/// Prints the singular values, the modes (Hz, damping %), the zeros of every channel and the fit
/// per channel; writes the model JSON in real modal form with the FRF's channel names. With
/// `--refine ml` the subspace model is refined by frequency-domain maximum likelihood (weighted
/// nonlinear least squares, Levenberg-Marquardt on the modal form, stable by construction): the
/// cost before and after and every mode's standard deviation are printed.
///
/// Example: `avc identify --frf plant_frf.csv --order 6 --fmax 250 --inputs piezo1,piezo2,shaker
/// --d-zero --refine ml -o plant.json`
#[derive(clap::Args)]
pub struct Args {
    /// FRF: CSV (ARCHITECTURE.md "FRF CSV") or UFF58 (function type 4, coherence type 6).
    #[arg(long)]
    frf: PathBuf,
    #[command(flatten)]
    format: FormatArg,
    #[command(flatten)]
    csv: CsvArg,
    /// Model order, or `auto` (largest singular-value gap below rel. 0.1 of sigma_1).
    #[arg(long, value_parser = parse_order)]
    order: Order,
    #[command(flatten)]
    band: BandArgs,
    /// continuous (bilinear map) or discrete (needs --ts).
    #[arg(long, value_enum, default_value = "continuous")]
    domain: DomainArg,
    /// Sample time in seconds of a discrete model. On the full grid k/(2 M ts), k = 0..M, the
    /// IDFT algorithm is used, otherwise the arbitrary-frequency one.
    #[arg(long)]
    ts: Option<f64>,
    /// Inputs to use, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    inputs: Option<Vec<String>>,
    /// Outputs to use, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    outputs: Option<Vec<String>>,
    /// Block rows (default 4 n; 48 with --order auto).
    #[arg(long)]
    q: Option<usize>,
    /// Bilinear scaling alpha in rad/s (continuous; default omega_max / 3).
    #[arg(long)]
    alpha: Option<f64>,
    /// Fix D = 0 (in the final least squares only, see the bilinear pitfall).
    #[arg(long)]
    d_zero: bool,
    /// Stability enforcement.
    #[arg(long, value_enum, default_value = "reflect")]
    stable: StableArg,
    /// Frequency weighting: none, coherence (mean coherence of the line's channels), or std (the
    /// FRF's `.std` columns: the subspace step weights each line by 1 / rms std of its channels,
    /// the refinement each entry by 1 / std, the maximum-likelihood weighting).
    #[arg(long, value_enum, default_value = "none")]
    weight: WeightArg,
    /// Refine the subspace model: `ml` = frequency-domain maximum likelihood (weighted nonlinear
    /// least squares; unweighted unless --weight std). Continuous models only.
    #[arg(long, value_enum)]
    refine: Option<RefineArg>,
    /// Decay rate (1/s) an exponential window added to the FRF (`avc impact` prints it): every pole
    /// and zero of the model is shifted back by it (A + rate I), which removes the added damping.
    #[arg(long)]
    exp_decay: Option<f64>,
    /// Output model JSON.
    #[arg(short, long)]
    out: PathBuf,
    /// Also draw the fit into this directory: measured vs model FRF per channel (magnitude and
    /// phase), coherence, singular values with the chosen order (PNG + SVG).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum DomainArg {
    Continuous,
    Discrete,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum StableArg {
    Reflect,
    Shift,
    None,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
enum WeightArg {
    None,
    Coherence,
    Std,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum RefineArg {
    Ml,
}

fn parse_order(s: &str) -> Result<Order, String> {
    if s == "auto" {
        return Ok(Order::Auto {
            rel_tol: DEFAULT_REL_TOL,
        });
    }
    s.parse::<usize>()
        .map(Order::Fixed)
        .map_err(|_| format!("expected a positive integer or `auto`, found `{s}`"))
}

fn selected(a: &Args, band: Band, frf: Frf) -> Result<Frf, Box<dyn std::error::Error>> {
    let inputs: Vec<String> = a.inputs.clone().unwrap_or_else(|| frf.inputs().to_vec());
    let outputs: Vec<String> = a.outputs.clone().unwrap_or_else(|| frf.outputs().to_vec());
    let iu: Vec<&str> = inputs.iter().map(String::as_str).collect();
    let iy: Vec<&str> = outputs.iter().map(String::as_str).collect();
    let frf = frf.select(&iu, &iy)?;
    Ok(frf.band(band)?)
}

/// The model wanted, from the arguments (`--domain`, `--ts`, `--alpha`).
fn target(a: &Args) -> Result<Target, String> {
    match (a.domain, a.ts) {
        (DomainArg::Continuous, None) => Ok(Target::Continuous { alpha: a.alpha }),
        (DomainArg::Continuous, Some(_)) => Err("--ts is only for --domain discrete".into()),
        (DomainArg::Discrete, None) => Err("--domain discrete needs --ts".into()),
        (DomainArg::Discrete, Some(_)) if a.alpha.is_some() => {
            Err("--alpha is only for --domain continuous".into())
        }
        (DomainArg::Discrete, Some(ts)) => Ok(Target::Discrete { ts }),
    }
}

fn options(a: &Args) -> Options {
    Options {
        order: a.order,
        q: a.q,
        feedthrough: if a.d_zero {
            Feedthrough::Zero
        } else {
            Feedthrough::Estimate
        },
        stability: match a.stable {
            StableArg::Reflect => Stability::Reflect,
            StableArg::Shift => Stability::Shift,
            StableArg::None => Stability::None,
        },
    }
}

/// The zeros of channel `(i, j)` in the upper half plane and on the real axis: `(|s| / 2 pi` in
/// Hz, in the right half plane`)`.
fn upper_zeros(
    model: &StateSpace,
    i: usize,
    j: usize,
) -> Result<Vec<(f64, bool)>, Box<dyn std::error::Error>> {
    Ok(channel_zeros(model, i, j)?
        .into_iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| (z.norm() / (2.0 * std::f64::consts::PI), z.re >= 0.0))
        .collect())
}

fn print_zeros(model: &StateSpace) -> CmdResult {
    println!("zeros (upper half plane and real; Hz = |s| / 2 pi, LHP/RHP = sign of Re s):");
    for (i, y) in model.outputs().iter().enumerate() {
        for (j, u) in model.inputs().iter().enumerate() {
            let shown: Vec<String> = upper_zeros(model, i, j)?
                .iter()
                .map(|&(hz, rhp)| format!("{hz:.3} Hz {}", if rhp { "RHP" } else { "LHP" }))
                .collect();
            println!("  {y}/{u}: {}", shown.join(", "));
        }
    }
    Ok(())
}

/// Zeros of channel `(i, j)` in the right half plane (upper half plane and real) at most
/// `fmax_hz` from the origin, Hz.
fn rhp_zeros_in_band(
    model: &StateSpace,
    i: usize,
    j: usize,
    fmax_hz: f64,
) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    Ok(upper_zeros(model, i, j)?
        .into_iter()
        .filter(|&(hz, rhp)| rhp && hz <= fmax_hz)
        .map(|(hz, _)| hz)
        .collect())
}

/// With `--d-zero` on a band-limited FRF the model has no place for the residual of the modes
/// outside the band (nearly constant over the band: the D of a model that estimates it), and
/// zeros between the modes can land in the right half plane. Names every channel whose in-band
/// right-half-plane zeros the model with D estimated (`with_d`, same settings) does not have.
fn print_residual_note(model: &StateSpace, with_d: &StateSpace, fmax_hz: f64) -> CmdResult {
    for (i, y) in model.outputs().iter().enumerate() {
        for (j, u) in model.inputs().iter().enumerate() {
            let zero_d = rhp_zeros_in_band(model, i, j, fmax_hz)?;
            let free_d = rhp_zeros_in_band(with_d, i, j, fmax_hz)?;
            if zero_d.len() > free_d.len() {
                let hz: Vec<String> = zero_d.iter().map(|f| format!("{f:.3} Hz")).collect();
                println!(
                    "note: {y}/{u}: right-half-plane zero(s) {} with D = 0; the same fit with D estimated (without --d-zero) has {} in the band: D carries the residual of the modes outside the band (keep --d-zero only for a strictly proper design plant)",
                    hz.join(", "),
                    free_d.len()
                );
            }
        }
    }
    Ok(())
}

fn print_refined(r: &Refined) {
    let dof = (r.residuals - r.params) as f64;
    println!(
        "refinement (ML, Levenberg-Marquardt, {} parameters, {} residuals, {} iterations): cost {:.6e} -> {:.6e} ({:.3e} -> {:.3e} per degree of freedom)",
        r.params,
        r.residuals,
        r.iterations,
        r.cost_before,
        r.cost_after,
        r.cost_before / dof,
        r.cost_after / dof
    );
    println!(
        "  {:>12}  {:>10}  {:>10}  {:>10}",
        "freq [Hz]", "std [Hz]", "damping %", "std %"
    );
    for m in &r.modes {
        println!(
            "  {:>12.4}  {:>10.2e}  {:>10.4}  {:>10.2e}",
            m.freq_hz,
            m.freq_std_hz,
            100.0 * m.zeta,
            100.0 * m.zeta_std
        );
    }
}

fn print_summary(id: &Identified, model: &StateSpace, fit: &FitReport, frf: &Frf) -> CmdResult {
    let s1 = id.singular_values[0];
    let shown = id.singular_values.len().min(2 * id.order + 4);
    println!(
        "singular values (relative to sigma_1 = {s1:.4e}), q = {}:",
        id.q
    );
    for (k, s) in id.singular_values[..shown].iter().enumerate() {
        let mark = if k + 1 == id.order { "  <- order" } else { "" };
        println!("  {:>3}  {:.4e}{mark}", k + 1, s / s1);
    }
    println!(
        "order {} ({} pole(s) mirrored into the stable region)",
        id.order, id.reflected
    );
    println!("modes:");
    println!("  {:>12}  {:>10}  kind", "freq [Hz]", "damping %");
    for md in model.modes()? {
        println!(
            "  {:>12.4}  {:>10.4}  {}",
            md.freq_hz,
            100.0 * md.zeta,
            if md.real { "real" } else { "pair" }
        );
    }
    print_zeros(model)?;
    println!(
        "fit (relative FRF error over {} lines, {}..{} Hz):",
        frf.nfreqs(),
        frf.freqs_hz()[0],
        frf.freqs_hz()[frf.nfreqs() - 1]
    );
    for (i, y) in frf.outputs().iter().enumerate() {
        for (j, u) in frf.inputs().iter().enumerate() {
            let e = fit.per_channel[(i, j)];
            println!("  {y}/{u}: {e:.4e} ({:.1} dB)", to_db(e));
        }
    }
    println!(
        "  overall: {:.4e} ({:.1} dB)",
        fit.overall,
        to_db(fit.overall)
    );
    Ok(())
}

pub fn run(a: Args) -> CmdResult {
    let band = a.band.band()?;
    avc_ident::fsio::ensure_not_input(&a.out, &[&a.frf])?;
    let frf = selected(
        &a,
        band,
        read_frf(&a.frf, a.format.format, a.csv.delimiter)?,
    )?;
    for w in frf.coherence_warnings() {
        println!("warning: {}: {w}", a.frf.display());
    }
    let weights = match a.weight {
        WeightArg::None => None,
        WeightArg::Coherence => Some(
            coherence_weights(&frf)
                .ok_or("--weight coherence: the FRF file has no .coh columns")?,
        ),
        WeightArg::Std => Some(std_weights(&frf).map_err(|e| format!("--weight std: {e}"))?),
    };
    let target = target(&a).map_err(|e| format!("{}: {e}", a.frf.display()))?;
    let found = identify(&frf, target, &options(&a), weights.as_deref())
        .map_err(|e| format!("{}: {e}", a.frf.display()))?;
    println!("algorithm: {}", found.algorithm.describe());
    if let Some(e) = &found.no_modal_form {
        println!("note: no real modal form ({e}); the model is written as identified");
    }
    let id = &found.id;
    let mut model = found.model.clone();
    let mut how = "subspace identification (McKelvey-Akcay-Ljung)".to_string();
    if let Some(RefineArg::Ml) = a.refine {
        let std = (a.weight == WeightArg::Std).then(|| frf.std()).flatten();
        let options = RefineOptions {
            estimate_d: !a.d_zero,
            ..RefineOptions::default()
        };
        let r = refine(&model, frf.freqs_hz(), frf.h(), std, &options)
            .map_err(|e| format!("{}: --refine ml: {e}", a.frf.display()))?;
        println!(
            "subspace model before refinement: fit {:.4e} ({:.1} dB) overall",
            found.fit.overall,
            to_db(found.fit.overall)
        );
        print_refined(&r);
        model = r.model;
        how.push_str(if std.is_some() {
            " + ML refinement weighted by the FRF std"
        } else {
            " + unweighted nonlinear least-squares refinement"
        });
    }
    if let Some(rate) = a.exp_decay {
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(format!("--exp-decay must be finite and >= 0, found {rate}").into());
        }
        model = model.shifted(rate)?;
        println!(
            "exponential window removed: poles and zeros moved right by {rate} 1/s (damping ratio -{:.4} % at 100 Hz)",
            100.0 * rate / (2.0 * std::f64::consts::PI * 100.0)
        );
        how.push_str(&format!(", exponential-window decay {rate} 1/s removed"));
    }
    let fit = if a.refine.is_some() || a.exp_decay.is_some() {
        fit_report(&model, frf.freqs_hz(), frf.h())?
    } else {
        found.fit.clone()
    };
    print_summary(id, &model, &fit, &frf)?;
    if a.d_zero && model.domain() == Domain::Continuous {
        let mut with_d = options(&a);
        with_d.feedthrough = Feedthrough::Estimate;
        if let Ok(free) = identify(&frf, target, &with_d, weights.as_deref()) {
            let fmax = frf.freqs_hz()[frf.nfreqs() - 1];
            print_residual_note(&model, &free.model, fmax)?;
        }
    }
    let desc = format!(
        "{how} of {}: order {}, q = {}",
        a.frf.display(),
        id.order,
        id.q
    );
    write_model(&model, &a.out, Some(&desc))?;
    println!("wrote {}", a.out.display());
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let source = a.frf.display().to_string();
        let what = FitInputs {
            model: Some(&model),
            singular_values: Some((&id.singular_values, id.order)),
            source: &source,
        };
        for f in write_fit_figures(&frf, &what, dir)? {
            println!("wrote {}", f.display());
        }
    }
    Ok(())
}
