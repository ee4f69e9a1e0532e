//! `avc completions`: a script for each shell naming the subcommands and their options.

use crate::common::avc;

#[test]
fn completion_scripts_for_bash_zsh_and_fish() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef avc"),
        ("fish", "complete -c avc"),
    ] {
        let out = avc(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let script = String::from_utf8(out.stdout).unwrap();
        assert!(script.contains(marker), "{shell}: {marker}");
        for word in ["convert", "identify", "delimiter", "completions"] {
            assert!(script.contains(word), "{shell}: {word}");
        }
    }
    let out = avc(&["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(2));
}
