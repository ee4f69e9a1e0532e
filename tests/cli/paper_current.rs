//! The committed `reports/paper/` is the output of the current code: the pipeline of `avc paper`
//! (without the figures, which do not change the numbers) reproduces `summary.json` and
//! `summary.md`, every figure file the summary lists is committed, and `timing.json` is not.
//! Regenerate with `cargo run --release -- paper`.
//!
//! **Two properties** (ARCHITECTURE.md, "Paper report"):
//! - *reproducible on any machine* (always checked): the same text and structure, every number
//!   within a relative [`REL_TOL`] (plus [`ABS_TOL`] for numbers near zero) of the committed
//!   one. faer and realfft choose SIMD code paths at run time, so another CPU may sum in
//!   another order and move the last of the 7 significant digits;
//! - *byte-identical on one machine* (checked with `AVC_REPORT_BYTES=1`): a rerun gives the
//!   same bytes.

use avc_analysis::paper::{run_paper, PaperOptions};
use serde_json::Value;
use std::path::Path;

/// Relative tolerance on every number of the summary.
const REL_TOL: f64 = 1e-4;
/// Absolute tolerance for numbers near zero.
const ABS_TOL: f64 = 1e-9;

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= REL_TOL * a.abs().max(b.abs()) + ABS_TOL
}

/// The first difference of two JSON values beyond the tolerance, as its path.
fn json_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (!close(x, y)).then(|| format!("{path}: {x} vs {y}"))
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (x, y))| json_difference(x, y, &format!("{path}[{i}]"))),
        (Value::Object(x), Value::Object(y)) if x.keys().eq(y.keys()) => x
            .iter()
            .find_map(|(k, v)| json_difference(v, &y[k], &format!("{path}.{k}"))),
        _ => (a != b).then(|| format!("{path}: {a} vs {b}")),
    }
}

/// The text split into number and other tokens.
fn tokens(text: &str) -> Vec<Result<f64, String>> {
    let mut out = Vec::new();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut Vec<Result<f64, String>>| {
        if !word.is_empty() {
            out.push(word.parse::<f64>().map_err(|_| word.clone()));
            word.clear();
        }
    };
    for c in text.chars() {
        if c.is_ascii_digit() || matches!(c, '.' | 'e' | '-' | '+') {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(Err(c.to_string()));
        }
    }
    flush(&mut word, &mut out);
    out
}

/// The first token of `a` that differs from `b` beyond the tolerance.
fn text_difference(a: &str, b: &str) -> Option<String> {
    let (ta, tb) = (tokens(a), tokens(b));
    if ta.len() != tb.len() {
        return Some(format!("{} tokens vs {}", ta.len(), tb.len()));
    }
    ta.iter().zip(&tb).find_map(|(x, y)| match (x, y) {
        (Ok(x), Ok(y)) if close(*x, *y) => None,
        (Err(x), Err(y)) if x == y => None,
        _ => Some(format!("{x:?} vs {y:?}")),
    })
}

#[test]
fn tolerant_comparison_sees_what_it_must() {
    let a: Value = serde_json::from_str(r#"{"x": [1.0, 2.5], "s": "mpc"}"#).unwrap();
    let near: Value = serde_json::from_str(r#"{"x": [1.00001, 2.5], "s": "mpc"}"#).unwrap();
    let far: Value = serde_json::from_str(r#"{"x": [1.001, 2.5], "s": "mpc"}"#).unwrap();
    let renamed: Value = serde_json::from_str(r#"{"x": [1.0, 2.5], "s": "pid"}"#).unwrap();
    assert_eq!(json_difference(&a, &near, ""), None);
    assert_eq!(json_difference(&a, &far, "").unwrap(), ".x[0]: 1 vs 1.001");
    assert!(json_difference(&a, &renamed, "").is_some());
    assert_eq!(
        text_difference("| mpc | 0.8586 |", "| mpc | 0.85861 |"),
        None
    );
    assert!(text_difference("| mpc | 0.8586 |", "| mpc | 0.8686 |").is_some());
    assert!(text_difference("| mpc | yes |", "| mpc | no |").is_some());
}

/// Issue 14's saturation criterion on a fresh run: the tuned design with the repetitive internal
/// model (`tuned-repetitive`, or `tuned` when its best has the internal model itself) keeps the
/// limit in the saturation event, its rollout remedy beats the paper's first-move QP (the limit
/// cycle), and its MPC beats the clipped LQG matched to it: the saturation claim reproduced.
fn assert_remedy_works_with_the_tuned_design(summary: &Value) {
    let designs = summary["designs"].as_array().unwrap();
    let has_internal_model = |d: &&Value| {
        !d["summary"]["internal_model"]
            .as_array()
            .unwrap()
            .is_empty()
    };
    let tuned = ["tuned-repetitive", "tuned"]
        .iter()
        .find_map(|name| {
            designs
                .iter()
                .filter(has_internal_model)
                .find(|d| d["design"] == *name)
        })
        .expect("a tuned design with the internal model");
    let saturation = tuned["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["scenario"] == "saturation")
        .unwrap();
    let rms = |controller: &str| {
        saturation["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["controller"] == controller)
            .and_then(|c| c["rms_ratio"].as_f64())
            .unwrap()
    };
    let (mpc, paper, lqg) = (rms("mpc"), rms("mpc-paper"), rms("lqg"));
    assert!(
        mpc < paper && mpc < lqg,
        "saturation, {}: MPC {mpc}, paper's QP {paper}, clipped LQG {lqg}",
        tuned["design"]
    );
    let claim = tuned["claims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["claim"].as_str().unwrap().contains("saturation event"))
        .unwrap();
    assert_eq!(claim["reproduced"], true, "{claim}");
}

#[test]
fn committed_report_is_current() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/paper");
    let out = std::env::temp_dir().join(format!("avc_paper_current_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    run_paper(&out, &PaperOptions { figures: false }, &mut |_, _, _| {}).unwrap();
    let stale = "is stale: run `cargo run --release -- paper`";
    let fresh = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let kept = std::fs::read_to_string(committed.join("summary.json")).unwrap();
    let (fv, kv): (Value, Value) = (
        serde_json::from_str(&fresh).unwrap(),
        serde_json::from_str(&kept).unwrap(),
    );
    assert_remedy_works_with_the_tuned_design(&fv);
    if let Some(d) = json_difference(&fv, &kv, "") {
        panic!("reports/paper/summary.json {stale} (first difference {d})");
    }
    let fresh_md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let kept_md = std::fs::read_to_string(committed.join("summary.md")).unwrap();
    if let Some(d) = text_difference(&fresh_md, &kept_md) {
        panic!("reports/paper/summary.md {stale} (first difference {d})");
    }
    if std::env::var_os("AVC_REPORT_BYTES").is_some_and(|v| v == "1") {
        assert!(fresh == kept, "summary.json is not byte-identical here");
        assert!(fresh_md == kept_md, "summary.md is not byte-identical here");
    }
    assert!(!fresh_md.contains("µs") && !fresh_md.contains("seconds |"));
    let figures = fv["figures"].as_array().unwrap();
    assert!(!figures.is_empty());
    for f in figures {
        let f = committed.join(f.as_str().unwrap());
        assert!(f.is_file(), "{} is not committed", f.display());
    }
    let ignored = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(".gitignore"));
    assert!(ignored
        .unwrap()
        .lines()
        .any(|l| l == "/reports/paper/timing.json"));
    std::fs::remove_dir_all(&out).unwrap();
}
