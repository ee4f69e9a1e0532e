//! CSV dialects end to end: the rig's FRF and time record rewritten tab- and
//! semicolon-separated with quoted headers give the same model and the same FRF as the comma
//! files; decimal commas are refused with the hint.

use crate::common::{arg, assert_refused, avc, root, scratch};
use std::path::{Path, PathBuf};

/// `src` rewritten with `sep` between fields and every header name quoted (comments kept).
fn rewrite(src: &Path, dir: &Path, name: &str, sep: &str) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let mut out = String::new();
    let mut header_done = false;
    for line in text.lines() {
        if line.starts_with('#') {
            out.push_str(line);
        } else if !header_done {
            let quoted: Vec<String> = line.split(',').map(|h| format!("\"{h}\"")).collect();
            out.push_str(&quoted.join(sep));
            header_done = true;
        } else {
            out.push_str(&line.replace(',', sep));
        }
        out.push_str("\r\n");
    }
    let path = dir.join(name);
    std::fs::write(&path, out).unwrap();
    path
}

fn run_ok(args: &[&str]) {
    let out = avc(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn tab_and_semicolon_frf_tables_give_the_comma_model() {
    let dir = scratch("dialects", "frf");
    let comma = root().join("datasets/rig/plant_frf.csv");
    let model = |frf: &Path, extra: &[&str], name: &str| {
        let out = dir.join(name);
        let mut args = vec![
            "identify",
            "--frf",
            arg(frf),
            "--order",
            "6",
            "--fmax",
            "250",
            "--d-zero",
            "-o",
            arg(&out),
        ];
        args.extend_from_slice(extra);
        run_ok(&args);
        let mut m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
        m["description"] = serde_json::Value::Null; // names the input file
        m
    };
    let reference = model(&comma, &[], "comma.json");
    let tab = rewrite(&comma, &dir, "tab.tsv.csv", "\t");
    let semi = rewrite(&comma, &dir, "semi.csv", ";");
    // Bit for bit: the same numbers reach the identification.
    assert!(model(&tab, &[], "tab.json") == reference);
    assert!(model(&semi, &[], "semi.json") == reference);
    assert!(model(&semi, &["--delimiter", "semicolon"], "semi_given.json") == reference);
    // Read as comma-separated, the semicolon file is one column: refused, not misread.
    let out = avc(&[
        "identify",
        "--frf",
        arg(&semi),
        "--order",
        "6",
        "--delimiter",
        "comma",
        "-o",
        arg(&dir.join("never.json")),
    ]);
    assert_refused(&out, &["semi.csv:6:1", "separated by ';'"]);
    assert!(!dir.join("never.json").exists());
}

#[test]
fn tab_separated_record_gives_the_comma_frf() {
    let dir = scratch("dialects", "record");
    let comma = root().join("datasets/rig/plant_record.csv");
    let tab = rewrite(&comma, &dir, "rec.csv", "\t");
    let frf = |rec: &Path, name: &str| {
        let out = dir.join(name);
        run_ok(&[
            "frf",
            "--input",
            arg(rec),
            "--excitation",
            "piezo1,piezo2,shaker",
            "--response",
            "ldv",
            "--nperseg",
            "1024",
            "-o",
            arg(&out),
        ]);
        let text = std::fs::read_to_string(out).unwrap();
        // Without the comments (the first names the input file).
        let rows: Vec<String> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect();
        rows
    };
    let (a, b) = (frf(&tab, "tab.csv"), frf(&comma, "comma.csv"));
    assert!(a.len() > 500 && a == b, "{} vs {} rows", a.len(), b.len());
}

#[test]
fn decimal_commas_are_refused_with_the_hint() {
    let dir = scratch("dialects", "decimal");
    let rec = dir.join("rec.csv");
    std::fs::write(&rec, "time_s;a;b\n0;1,5;2\n0,5;1;2\n").unwrap();
    let out_path = dir.join("out.csv");
    let out = avc(&["convert", arg(&rec), arg(&out_path)]);
    assert_refused(&out, &["rec.csv:2:2", "decimal comma"]);
    assert!(!out_path.exists());
}
