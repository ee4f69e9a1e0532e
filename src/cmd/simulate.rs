//! `avc simulate`: a design and the virtual rig -> a runs directory of one scenario.

use super::CmdResult;
use avc_analysis::experiments::{
    run_scenario_with_faults, BaselineSettings, ControllerKind, ExperimentContext, Scenario,
};
use avc_analysis::rig::config::RigConfig;
use avc_analysis::runs::write_runs;
use avc_analysis::sim::Fault;
use avc_control::design_file::read_design;
use avc_ident::fsio::ensure_not_input;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// Run one of the paper's experiments on the virtual rig's truth model, every controller in
/// turn, and write the runs directory (`manifest.json` + `<controller>.csv`) for `avc analyze`.
///
/// Scenarios: `pulse` (5 s period, 50 % duty, 10 s), `chirp` (1–250 Hz, 20 s), `random`
/// (0–800 Hz, 20 averages of the paper's 0.125 Hz Welch plan, 58.7 s), `saturation` (6–25 Hz
/// chirp, 10 s, past the 200 V limit). The PID is tuned on the pulse test and the LQG weight
/// matched to the MPC's time in saturation, both printed.
///
/// Faults (`--fault KIND@START+DURATION`, seconds, repeatable): `ldv-dropout` (NaN samples),
/// `ldv-stuck` (the last value held), `ldv-clip` (the sensor's range exceeded), `piezo1-open`
/// (that actuator delivers 0 V), `plant-shift:PCT` (the truth's modal frequencies shifted by
/// PCT %); the channel is any measured output or actuator of the rig. The manifest lists them.
///
/// Example: `avc simulate --design design.json --scenario random --controllers
/// open,mpc,mpc-drc,pid,lqg -o runs/random`
///
/// Example: `avc simulate --design design.json --scenario random --fault ldv-dropout@5+0.05
/// --fault piezo1-open@10+5 -o runs/faulted`
#[derive(clap::Args)]
pub struct Args {
    /// Design JSON written by `avc design`.
    #[arg(long)]
    design: PathBuf,
    /// pulse, chirp, random or saturation.
    /// (Parsed by `run`, so that a bad name is a one-line error like every other.)
    #[arg(long)]
    scenario: String,
    /// Controllers, comma-separated: open, mpc, mpc-drc, pid, lqg, mpc-paper (the MPC with the
    /// paper's saturation handling).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "open,mpc,mpc-drc,pid,lqg"
    )]
    controllers: Vec<String>,
    /// Rig configuration TOML (default: the embedded default rig, `datasets/rig/rig.toml`).
    #[arg(long)]
    rig: Option<PathBuf>,
    /// Run length in seconds instead of the scenario's (for previews).
    #[arg(long)]
    duration: Option<f64>,
    /// A fault injected into every run, `KIND@START+DURATION` (repeatable; see above).
    #[arg(long = "fault")]
    faults: Vec<String>,
    /// Output runs directory.
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(a: Args) -> CmdResult {
    let scenario: Scenario = a.scenario.parse()?;
    let controllers = a
        .controllers
        .iter()
        .map(|c| c.parse::<ControllerKind>())
        .collect::<Result<Vec<_>, _>>()?;
    let rig = match &a.rig {
        Some(p) => RigConfig::read(p)?,
        None => RigConfig::default(),
    };
    let faults = a
        .faults
        .iter()
        .map(|f| f.parse::<Fault>())
        .collect::<Result<Vec<_>, _>>()?;
    let design = read_design(&a.design)?;
    let mut inputs: Vec<&Path> = vec![a.design.as_path()];
    if let Some(r) = &a.rig {
        inputs.push(r.as_path());
    }
    for name in std::iter::once("manifest.json".to_string())
        .chain(controllers.iter().map(|c| format!("{c}.csv")))
    {
        ensure_not_input(&a.out.join(name), &inputs)?;
    }
    let ctx = ExperimentContext::new(&rig, &design, &BaselineSettings::default())?;
    // the channels and the sensor range are the rig's: check the faults before any tuning
    avc_analysis::experiments::fault_plan(&ctx, &faults)?;
    println!(
        "{}: shaker amplitude {:.4e} N, commands x{} to actuator volts, limit {} V",
        scenario,
        ctx.amplitude(scenario),
        ctx.command_scale(),
        ctx.setup().u_max
    );
    if controllers.contains(&ControllerKind::Pid) {
        let t = ctx.pid()?;
        for (i, c) in t.settings.channels.iter().enumerate() {
            println!(
                "pid {}: Kp {:.6e}, Ki {:.6e}, Kd {:.6e} (Tf {:.3e} s, roll-off {})",
                design.plant.sys.inputs()[i],
                c.kp,
                c.ki,
                c.kd,
                c.derivative_filter,
                c.rolloff_hz
                    .map_or("none".to_string(), |f| format!("{f} Hz"))
            );
        }
        if let Some(r) = t.cost_ratio {
            println!(
                "pid tuning: pulse-test RMS {:.4} x open loop on the rig, {} evaluations",
                r, t.evaluations
            );
        }
    }
    if controllers.contains(&ControllerKind::Lqg) {
        let t = ctx.lqg()?;
        match (t.target_saturation_s, t.saturation_s) {
            (Some(target), Some(got)) => println!(
                "lqg: output weight {:.6e} ({:.4} s in saturation, MPC {:.4} s; {} runs)",
                t.output_weight, got, target, t.evaluations
            ),
            _ => println!("lqg: output weight {:.6e}", t.output_weight),
        }
    }
    let bar = ProgressBar::new(controllers.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} controllers ({elapsed})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("simulating {}", scenario));
    let set = run_scenario_with_faults(
        &ctx,
        scenario,
        a.duration,
        &controllers,
        &faults,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    write_runs(&set, &a.out)?;
    println!(
        "wrote {} ({} runs of {} samples)",
        a.out.display(),
        set.runs.len(),
        set.runs.first().map_or(0, |(_, r)| r.len())
    );
    Ok(())
}
