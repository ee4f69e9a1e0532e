//! `avc robustness`: the designs of the experiments on the rig's truth with shifted modes and
//! scaled damping -> a Markdown table and a JSON of stability and attenuation per mode.

use super::CmdResult;
use avc_analysis::experiments::{BaselineSettings, ControllerKind, ExperimentContext};
use avc_analysis::rig::config::RigConfig;
use avc_analysis::robustness::{markdown_table, robustness_scan, RobustnessCase};
use avc_control::design_file::read_design;
use avc_ident::fsio::{ensure_not_input, write_atomic};
use std::path::{Path, PathBuf};

/// The robustness scan (issue 17): the truth's modal frequencies shifted by -5 ... +5 % and its
/// damping scaled by 0.5 ... 2 (15 cases), the controllers unchanged (the PID and LQG tuned on
/// the nominal rig first). Per case and controller: the spectral radius of the exact linear
/// loop on the perturbed truth (MPC, PID, LQG; the MPC+DRC has no linear law), whether the
/// simulated random run stayed bounded, and the attenuation per mode of that run against the
/// open loop. Writes `<out>.md` (the table) and `<out>.json`.
///
/// Example: `avc robustness --design design.json -o robustness`
#[derive(clap::Args)]
pub struct Args {
    /// Design JSON written by `avc design`.
    #[arg(long)]
    design: PathBuf,
    /// Controllers, comma-separated (mpc, mpc-drc, pid, lqg, mpc-paper).
    #[arg(long, value_delimiter = ',', default_value = "mpc,mpc-drc,pid,lqg")]
    controllers: Vec<String>,
    /// Rig configuration TOML (default: the embedded default rig).
    #[arg(long)]
    rig: Option<PathBuf>,
    /// Length of each random run, s.
    #[arg(long, default_value_t = 16.0)]
    duration: f64,
    /// Modes shown in the table.
    #[arg(long, default_value_t = 3)]
    modes: usize,
    /// Output stem: `<out>.md` and `<out>.json`.
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(a: Args) -> CmdResult {
    let kinds = a
        .controllers
        .iter()
        .map(|c| c.parse::<ControllerKind>())
        .collect::<Result<Vec<_>, _>>()?;
    if !(a.duration.is_finite() && a.duration > 0.0) {
        return Err(format!("--duration must be > 0 s, found {}", a.duration).into());
    }
    let rig = match &a.rig {
        Some(p) => RigConfig::read(p)?,
        None => RigConfig::default(),
    };
    let design = read_design(&a.design)?;
    let (md, json) = (a.out.with_extension("md"), a.out.with_extension("json"));
    let mut inputs: Vec<&Path> = vec![a.design.as_path()];
    if let Some(r) = &a.rig {
        inputs.push(r.as_path());
    }
    ensure_not_input(&md, &inputs)?;
    ensure_not_input(&json, &inputs)?;
    let ctx = ExperimentContext::new(&rig, &design, &BaselineSettings::default())?;
    let rows = robustness_scan(&ctx, &RobustnessCase::grid(), &kinds, a.duration)?;
    let table = markdown_table(&rows, a.modes);
    print!("{table}");
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_atomic(&md, table.as_bytes())?;
    let mut text = serde_json::to_string_pretty(&rows)?;
    text.push('\n');
    write_atomic(&json, text.as_bytes())?;
    println!("wrote {} and {}", md.display(), json.display());
    Ok(())
}
