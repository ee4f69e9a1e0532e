//! What the CLI tests share: running `avc`, scratch folders, and the check of a refusal (exit
//! code 2, one line `avc: ...` on stderr naming the problem, no panic).
#![allow(dead_code)] // each module uses a different part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `avc` binary with `args`.
pub fn avc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_avc"))
        .args(args)
        .output()
        .unwrap()
}

/// Run `avc` with `args`: its exit code (-1 if killed), stdout and stderr as text.
pub fn avc_text(args: &[&str]) -> (i32, String, String) {
    let out = avc(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The repository root (datasets, reports).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty folder `avc_<group>_<pid>_<name>` in the temporary directory, removed when
/// the guard is dropped (kept when the test fails, to look at).
pub fn scratch(group: &str, name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("avc_{group}_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// The folder of [`scratch`]; derefs to its path.
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// `path` as a `&str` argument.
pub fn arg(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The refusal of bad input: exit code 2, exactly one line on stderr starting with `avc: ` and
/// containing each of `needles`, no panic. Returns stderr for further checks.
pub fn assert_refused(out: &Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    assert!(err.starts_with("avc: "), "`avc: ` expected: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing in: {err}");
    }
    err
}

/// A run that succeeded (exit 0; its stderr in the message otherwise). Returns stdout.
pub fn assert_ran(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The largest difference between the FRF CSV `ours` and the reference `scipy` over every
/// pair of the reference, relative to the pair's largest |H|; the grids must be equal.
pub fn h1_difference(ours: &Path, scipy: &Path) -> f64 {
    let read =
        |p: &Path| avc_ident::table::Table::parse(&std::fs::read_to_string(p).unwrap()).unwrap();
    let (ours, scipy) = (read(ours), read(scipy));
    let col = |t: &avc_ident::table::Table, n: &str| {
        t.columns[t.header.iter().position(|h| h == n).unwrap()].clone()
    };
    assert_eq!(col(&ours, "freq_hz"), col(&scipy, "freq_hz"));
    let mut worst = 0.0f64;
    for pair in scipy.header.iter().filter_map(|h| h.strip_suffix(".re")) {
        let part = |t: &avc_ident::table::Table, s: &str| col(t, &format!("{pair}.{s}"));
        let (re, im, sre, sim) = (
            part(&ours, "re"),
            part(&ours, "im"),
            part(&scipy, "re"),
            part(&scipy, "im"),
        );
        let scale = sre
            .iter()
            .zip(&sim)
            .map(|(a, b)| a.hypot(*b))
            .fold(0.0, f64::max);
        for k in 0..re.len() {
            worst = worst.max((re[k] - sre[k]).hypot(im[k] - sim[k]) / scale);
        }
    }
    worst
}
