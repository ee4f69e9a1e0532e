//! The committed `reports/paper/` is the output of the current code: the pipeline of `avc paper`
//! (without the figures, which do not change the numbers) reproduces `summary.json` and
//! `summary.md` byte for byte (neither holds a wall-clock number), every figure file the summary
//! lists is committed, and `timing.json` is not. Regenerate with `cargo run --release -- paper`.

use avc_analysis::paper::{run_paper, PaperOptions};
use std::path::Path;

#[test]
fn committed_report_is_current() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/paper");
    let out = std::env::temp_dir().join(format!("avc_paper_current_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    run_paper(&out, &PaperOptions { figures: false }, &mut |_, _, _| {}).unwrap();
    let fresh = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let kept = std::fs::read_to_string(committed.join("summary.json")).unwrap();
    assert!(
        fresh == kept,
        "reports/paper/summary.json is stale: run `cargo run --release -- paper`"
    );
    let fresh_md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let kept_md = std::fs::read_to_string(committed.join("summary.md")).unwrap();
    assert!(
        fresh_md == kept_md,
        "reports/paper/summary.md is stale: run `cargo run --release -- paper`"
    );
    assert!(!fresh_md.contains("µs") && !fresh_md.contains("seconds |"));
    let summary: serde_json::Value = serde_json::from_str(&fresh).unwrap();
    let figures = summary["figures"].as_array().unwrap();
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
