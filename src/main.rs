//! `avc`: the active-vibration-control workbench command line.
//!
//! The binary only parses arguments, calls the libraries, writes files and prints summaries.
//! Every failure on bad input is one line on stderr and exit code 2.

mod cmd;

use clap::{CommandFactory, Parser, Subcommand};
use std::process::ExitCode;

/// From measured data to a working vibration controller and the proof that it works.
#[derive(Parser)]
#[command(name = "avc", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Inspect(cmd::inspect::Args),
    C2d(cmd::c2d::Args),
    Convert(cmd::convert::Args),
    Frf(cmd::frf::Args),
    Design(cmd::design::Args),
    Identify(cmd::identify::Args),
    Impact(cmd::impact::Args),
    Rig(cmd::rig::Args),
    Analyze(cmd::analyze::Args),
    Paper(cmd::paper::Args),
    Predict(cmd::predict::Args),
    Tune(cmd::tune::Args),
    Report(cmd::report::Args),
    Simulate(cmd::simulate::Args),
    Robustness(cmd::robustness::Args),
    Completions(cmd::completions::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(a) => cmd::inspect::run(a),
        Command::C2d(a) => cmd::c2d::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::Frf(a) => cmd::frf::run(a),
        Command::Design(a) => cmd::design::run(a),
        Command::Identify(a) => cmd::identify::run(a),
        Command::Impact(a) => cmd::impact::run(a),
        Command::Rig(a) => cmd::rig::run(a),
        Command::Analyze(a) => cmd::analyze::run(a),
        Command::Paper(a) => cmd::paper::run(a),
        Command::Predict(a) => cmd::predict::run(a),
        Command::Tune(a) => cmd::tune::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Robustness(a) => cmd::robustness::run(a),
        Command::Completions(a) => cmd::completions::run(a, Cli::command()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("avc: {}", avc_ident::message::one_line(e.as_ref()));
            ExitCode::from(2)
        }
    }
}
