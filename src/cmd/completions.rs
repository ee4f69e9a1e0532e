//! `avc completions`: the shell completion script (clap_complete) on stdout.

use super::CmdResult;
use clap_complete::Shell;

/// Print the completion script for a shell.
///
/// Examples: `avc completions bash > ~/.local/share/bash-completion/completions/avc`,
/// `avc completions zsh > ~/.zfunc/_avc`, `avc completions fish > ~/.config/fish/completions/avc.fish`.
#[derive(clap::Args)]
pub struct Args {
    /// bash, zsh, fish, elvish or powershell.
    shell: Shell,
}

pub fn run(a: Args, mut command: clap::Command) -> CmdResult {
    clap_complete::generate(a.shell, &mut command, "avc", &mut std::io::stdout());
    Ok(())
}
