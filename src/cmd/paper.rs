//! `avc paper`: the paper's study end to end on the embedded default, with a progress bar per stage.

use super::CmdResult;
use avc_analysis::paper::{run_paper, PaperOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Reproduce the paper end to end on the virtual rig: measurements -> FRFs and coherence ->
/// identification (6-state plant, 12-state disturbance model) -> repetitive MPC design -> every
/// scenario (pulse, chirp, random, saturation) -> evaluation -> figures (PNG + SVG),
/// `summary.md`, `summary.json` (deterministic) and `timing.json` (wall clock, printed too; git
/// ignores it, so the committed report does not change from machine to machine).
///
/// Example: `avc paper -o reports/paper`
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(short, long, default_value = "reports/paper")]
    out: PathBuf,
}

pub fn run(a: Args) -> CmdResult {
    let style = ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} {elapsed}")
        .map_err(|e| e.to_string())?
        .progress_chars("=> ");
    let mut bar: Option<(String, ProgressBar)> = None;
    let mut progress = |stage: &str, done: usize, total: usize| {
        if bar.as_ref().is_none_or(|(s, _)| s != stage) {
            if let Some((_, b)) = bar.take() {
                b.finish();
            }
            let b = ProgressBar::new(total as u64)
                .with_style(style.clone())
                .with_prefix(stage.to_string());
            bar = Some((stage.to_string(), b));
        }
        if let Some((_, b)) = &bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    };
    let run = run_paper(&a.out, &PaperOptions::default(), &mut progress)?;
    if let Some((_, b)) = bar.take() {
        b.finish();
    }
    let total: f64 = run.timing.stages.iter().map(|t| t.seconds).sum();
    for t in &run.timing.stages {
        println!("{:>10}: {:.2} s", t.stage, t.seconds);
    }
    println!("{:>10}: {total:.2} s", "total");
    println!("mean closed-loop step (truth-model update, noise, controller), us:");
    for t in &run.timing.loop_steps {
        println!(
            "{:>10} {:>10}: {:.2} ({} steps)",
            t.scenario, t.controller, t.mean_us, t.steps
        );
    }
    println!(
        "(wall times: this machine, not committed; also in {})",
        a.out.join("timing.json").display()
    );
    println!("wrote {} files to {}", run.files.len(), a.out.display());
    Ok(())
}
