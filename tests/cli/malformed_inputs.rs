//! Malformed inputs through the CLI: every case must exit with code 2, print one line
//! `avc: <file>...` on stderr, never panic, and create or change no output file.

use crate::common::{assert_refused, avc};
use std::path::Path;
use std::process::Command;

/// Names of the files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Write `input` as `file`, run `avc <args>` (with `{in}` and `{out}` replaced) in a fresh
/// folder, and check the refusal. `existing_out` is written to the output path first (then it
/// must be unchanged). Returns stderr for case-specific checks.
fn refuse(
    name: &str,
    file: &str,
    input: &[u8],
    args: &[&str],
    out_file: &str,
    existing_out: Option<&[u8]>,
) -> String {
    refuse_files(name, &[(file, input)], file, args, out_file, existing_out)
}

/// [`refuse`] with several input files: `{in}` is the first, `{dir}` the case folder; the
/// message must contain `named` (a file name).
fn refuse_files(
    name: &str,
    files: &[(&str, &[u8])],
    named: &str,
    args: &[&str],
    out_file: &str,
    existing_out: Option<&[u8]>,
) -> String {
    let dir = crate::common::scratch("malformed", name);
    for (file, input) in files {
        std::fs::write(dir.join(file), input).unwrap();
    }
    let inp = dir.join(files[0].0);
    let out = dir.join(out_file);
    if let Some(b) = existing_out {
        std::fs::write(&out, b).unwrap();
    }
    let before = listing(&dir);
    let args: Vec<String> = args
        .iter()
        .map(|a| {
            a.replace("{in}", inp.to_str().unwrap())
                .replace("{out}", out.to_str().unwrap())
                .replace("{dir}", dir.to_str().unwrap())
        })
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let stderr = assert_refused(&avc(&args), &[named]);
    assert_eq!(listing(&dir), before, "{name}: files created or removed");
    if let Some(b) = existing_out {
        assert_eq!(std::fs::read(&out).unwrap(), b, "{name}: output changed");
    }
    for (file, input) in files {
        assert_eq!(
            std::fs::read(dir.join(file)).unwrap(),
            *input,
            "{name}: input {file} changed"
        );
    }
    stderr
}

fn convert(name: &str, file: &str, input: &[u8], out: &str) -> String {
    refuse(name, file, input, &["convert", "{in}", "{out}"], out, None)
}

// ---------------------------------------------------------------- UFF

/// A valid ASCII dataset 58: complex single-precision FRF y/u, 2 lines at 0 and 1 Hz.
fn uff58(function: u32, r7: &str, data: &str) -> String {
    let r6 = format!(
        "{function:>5}{:>10}{:>5}{:>10} {:<10}{:>10}{:>4} {:<10}{:>10}{:>4}",
        1, 0, 0, "y", 1, 3, "u", 1, 3
    );
    let axis = "         0    0    0    0 NONE                 NONE                ";
    format!(
        "    -1\n    58\nFRF\nNONE\nNONE\nNONE\nNONE\n{r6}\n{r7}\n{axis}\n{axis}\n{axis}\n{axis}\n{data}    -1\n"
    )
}

const R7: &str = "         5         2         1  0.00000E+00  1.00000E+00  0.00000E+00";
const DATA: &str = "  1.00000E+00  2.00000E+00  3.00000E+00  4.00000E+00\n";

fn good_uff() -> String {
    uff58(4, R7, DATA)
}

#[test]
fn the_valid_uff_template_converts() {
    let dir = crate::common::scratch("malformed", "good_uff");
    let inp = dir.join("h.uff");
    std::fs::write(&inp, good_uff()).unwrap();
    let out = dir.join("h.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_avc"))
        .args(["convert", inp.to_str().unwrap(), out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(
        csv.starts_with("freq_hz,y/u.re,y/u.im\n0,1,2\n1,3,4\n"),
        "{csv}"
    );
}

#[test]
fn uff_framing_and_headers() {
    let good = good_uff();
    let e = convert("uff_empty", "e.uff", b"", "o.csv");
    assert!(e.contains("no dataset 58"), "{e}");
    let e = convert("uff_text", "t.uff", b"hello world\n", "o.csv");
    assert!(e.contains("expected `-1`"), "{e}");
    let e = convert(
        "uff_only151",
        "s.uff",
        b"    -1\n   151\nmodel\n    -1\n",
        "o.csv",
    );
    assert!(e.contains("skipped datasets: 151"), "{e}");
    let e = convert("uff_open_only", "o1.uff", b"    -1\n", "o.csv");
    assert!(e.contains("after an opening"), "{e}");
    let bad = good.replace(R7, &R7.replacen("         5", "         7", 1));
    let e = convert("uff_ordtype", "d.uff", bad.as_bytes(), "o.csv");
    assert!(e.contains("ordinate data type"), "{e}");
    let bad = good.replace(R7, &R7.replacen("         2", " 999999999", 1));
    let e = convert("uff_huge_count", "h.uff", bad.as_bytes(), "o.csv");
    assert!(e.contains("truncated"), "{e}");
    let bad = good.replace(R7, &R7.replacen("         2", "        -2", 1));
    let e = convert("uff_negative_count", "n.uff", bad.as_bytes(), "o.csv");
    assert!(e.contains("negative"), "{e}");
    let bad = good.replace(R7, &R7.replacen("         1  0", "         3  0", 1));
    let e = convert("uff_spacing", "sp.uff", bad.as_bytes(), "o.csv");
    assert!(e.contains("abscissa spacing"), "{e}");
    let cut: String = good.lines().take(8).map(|l| format!("{l}\n")).collect();
    let e = convert("uff_cut_header", "c.uff", cut.as_bytes(), "o.csv");
    assert!(e.contains("record 7"), "{e}");
    let bad = good.replace("    4         1", "    4        x1");
    let e = convert("uff_r6_field", "r6.uff", bad.as_bytes(), "o.csv");
    assert!(e.contains("function id"), "{e}");
}

#[test]
fn uff_data_records() {
    let e = convert(
        "uff_nan_text",
        "v.uff",
        uff58(4, R7, "  1.00000E+00  abc  3.00000E+00  4.00000E+00\n").as_bytes(),
        "o.csv",
    );
    assert!(e.contains("`abc` is not a number"), "{e}");
    let e = convert(
        "uff_extra",
        "x.uff",
        uff58(4, R7, &format!("{DATA}  5.00000E+00\n")).as_bytes(),
        "o.csv",
    );
    assert!(e.contains("more values"), "{e}");
    let e = convert(
        "uff_short",
        "s.uff",
        uff58(4, R7, "  1.00000E+00  2.00000E+00  3.00000E+00\n").as_bytes(),
        "o.csv",
    );
    assert!(e.contains("3 values"), "{e}");
    let good = good_uff();
    let e = convert(
        "uff_no_close",
        "nc.uff",
        &good.as_bytes()[..good.len() - 7],
        "o.csv",
    );
    assert!(e.contains("no closing"), "{e}");
    let psd = uff58(9, R7, DATA);
    let e = convert("uff_psd_only", "p.uff", psd.as_bytes(), "o.csv");
    assert!(e.contains("neither an FRF"), "{e}");
    // Two outputs, one input, one pair missing.
    let two = format!("{}{}", uff58(4, R7, DATA), uff58(4, R7, DATA));
    let e = convert("uff_dup_pair", "dp.uff", two.as_bytes(), "o.csv");
    assert!(e.contains("two FRF records"), "{e}");
}

/// A 58b header with the given byte order and fp format, then `data` and `tail`.
fn uff58b(order: u32, fp: u32, data: &[u8], tail: &[u8]) -> Vec<u8> {
    let ascii = good_uff();
    let header: Vec<&str> = ascii.lines().skip(2).take(11).collect();
    let mut v = format!(
        "    -1\n{:>6}b{:>6}{:>6}{:>12}{:>12}{:>6}{:>6}{:>12}{:>12}\n{}\n",
        58,
        order,
        fp,
        11,
        data.len(),
        0,
        0,
        0,
        0,
        header.join("\n")
    )
    .into_bytes();
    v.extend_from_slice(data);
    v.extend_from_slice(tail);
    v
}

#[test]
fn uff_binary_records() {
    let data: Vec<u8> = [1f32, 2.0, 3.0, 4.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let e = convert(
        "uffb_truncated",
        "t.uff",
        &uff58b(1, 2, &data[..10], b""),
        "o.csv",
    );
    assert!(e.contains("truncated") && e.contains("binary data"), "{e}");
    let e = convert(
        "uffb_order",
        "bo.uff",
        &uff58b(3, 2, &data, b"    -1\n"),
        "o.csv",
    );
    assert!(e.contains("byte ordering"), "{e}");
    let e = convert(
        "uffb_vax",
        "vax.uff",
        &uff58b(1, 1, &data, b"    -1\n"),
        "o.csv",
    );
    assert!(e.contains("IEEE"), "{e}");
    let e = convert(
        "uffb_junk_end",
        "j.uff",
        &uff58b(1, 2, &data, b"junk\n    -1\n"),
        "o.csv",
    );
    assert!(e.contains("no closing `-1`") && e.contains("byte"), "{e}");
}

// ---------------------------------------------------------------- MAT

fn mat_header(endian: &[u8; 2]) -> Vec<u8> {
    let mut h = format!("{:<116}", "MATLAB 5.0 MAT-file, written by the avc tests").into_bytes();
    h.extend_from_slice(&[0; 8]);
    h.extend_from_slice(&[0, 1]);
    h.extend_from_slice(endian);
    h
}

/// A little-endian 2 x 3 double matrix `x` (uncompressed).
fn mat_matrix() -> Vec<u8> {
    let mut m = Vec::new();
    let tag = |m: &mut Vec<u8>, ty: u32, n: u32| {
        m.extend_from_slice(&ty.to_le_bytes());
        m.extend_from_slice(&n.to_le_bytes());
    };
    tag(&mut m, 6, 8);
    m.extend_from_slice(&[6, 0, 0, 0, 0, 0, 0, 0]);
    tag(&mut m, 5, 8);
    m.extend_from_slice(&2i32.to_le_bytes());
    m.extend_from_slice(&3i32.to_le_bytes());
    m.extend_from_slice(&[1, 0, 1, 0, b'x', 0, 0, 0]); // small element: name "x"
    tag(&mut m, 9, 48);
    for v in 0..6 {
        m.extend_from_slice(&(v as f64).to_le_bytes());
    }
    let mut f = mat_header(b"IM");
    tag(&mut f, 14, m.len() as u32);
    f.extend_from_slice(&m);
    f
}

#[test]
fn mat_files() {
    let e = convert("mat_short", "s.mat", b"MATLAB 5.0", "o.csv");
    assert!(e.contains("128-byte header"), "{e}");
    let mut h5 = vec![0u8; 600];
    h5[..19].copy_from_slice(b"MATLAB 7.3 MAT-file");
    h5[512..520].copy_from_slice(b"\x89HDF\r\n\x1a\n");
    let e = convert("mat_v73", "h.mat", &h5, "o.csv");
    // An HDF5 signature and no HDF5 file behind it.
    assert!(e.contains("v7.3 (HDF5)") && e.contains("byte 512"), "{e}");
    let e = convert("mat_v4", "v4.mat", &[0u8; 300], "o.csv");
    assert!(e.contains("MAT v4"), "{e}");
    let mut bad = mat_header(b"XX");
    bad.extend_from_slice(&[0; 8]);
    let e = convert("mat_endian", "en.mat", &bad, "o.csv");
    assert!(e.contains("endian"), "{e}");
    let mut huge = mat_matrix();
    huge[132..136].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = convert("mat_huge", "hu.mat", &huge, "o.csv");
    assert!(e.contains("byte 128") && e.contains("truncated"), "{e}");
    let mut z = mat_header(b"IM");
    z.extend_from_slice(&15u32.to_le_bytes());
    z.extend_from_slice(&8u32.to_le_bytes());
    z.extend_from_slice(b"notzlib!");
    let e = convert("mat_bad_zlib", "z.mat", &z, "o.csv");
    assert!(e.contains("inflated"), "{e}");
    let good = mat_matrix();
    let e = convert("mat_cut", "cut.mat", &good[..good.len() - 5], "o.csv");
    assert!(e.contains("truncated"), "{e}");
    let e = convert("mat_no_rate", "nr.mat", &good, "o.csv");
    assert!(e.contains("--fs"), "{e}");
    let mut wrong_count = good.clone();
    // dims 2 x 3 -> 2 x 4: 8 elements declared, 6 stored.
    let at = 128 + 8 + 16 + 8 + 4;
    wrong_count[at..at + 4].copy_from_slice(&4i32.to_le_bytes());
    let e = convert("mat_count", "wc.mat", &wrong_count, "o.csv");
    assert!(e.contains("6 values for 8 elements"), "{e}");
}

// ---------------------------------------------------------------- CSV

#[test]
fn frf_csv_files() {
    let cases: [(&str, &str, &str); 8] = [
        (
            "csv_semicolon",
            "freq_hz;y/u.re;y/u.im\n1,5;2,5;0\n",
            "decimal point",
        ),
        (
            "csv_decimal_comma",
            "freq_hz,y/u.re,y/u.im\n1,5,2,5,0,1\n",
            "decimal commas",
        ),
        (
            "csv_not_increasing",
            "freq_hz,y/u.re,y/u.im\n2,1,1\n1,1,1\n",
            "does not increase",
        ),
        (
            "csv_text_value",
            "freq_hz,y/u.re,y/u.im\n1,one,1\n",
            "`one`",
        ),
        (
            "csv_nan_response",
            "freq_hz,y/u.re,y/u.im\n1,NaN,1\n",
            "not finite",
        ),
        (
            "csv_unknown_suffix",
            "freq_hz,y/u.real,y/u.im\n1,1,1\n",
            "unknown suffix",
        ),
        ("csv_missing_im", "freq_hz,y/u.re\n1,1\n", "exactly"),
        ("csv_short_row", "freq_hz,y/u.re,y/u.im\n1,1\n", "missing"),
    ];
    for (name, text, expect) in cases {
        let e = convert(name, "h.csv", text.as_bytes(), "o.uff");
        assert!(e.contains(expect), "{name}: {e}");
    }
}

#[test]
fn record_csv_files() {
    let cases: [(&str, &[u8], &str); 6] = [
        (
            "rec_nonuniform",
            b"time_s,a\n0,1\n0.1,2\n0.35,3\n",
            "uniform grid",
        ),
        ("rec_k_without_fs", b"k,a\n0,1\n1,2\n", "fs_hz"),
        ("rec_not_utf8", b"time_s,a\n0,\xff\n", "UTF-8"),
        ("rec_empty", b"", "no header"),
        ("rec_bad_first_column", b"t,a\n0,1\n1,2\n", "time_s"),
        ("rec_inf_sample", b"time_s,a\n0,1\n1,inf\n", "not finite"),
    ];
    for (name, text, expect) in cases {
        let e = convert(name, "r.csv", text, "o.uff");
        assert!(e.contains(expect), "{name}: {e}");
    }
}

// ---------------------------------------------------------------- model JSON and outputs

#[test]
fn model_json_files() {
    let cases = [
        (
            "json_syntax",
            "{\"domain\": \"continuous\",",
            "malformed model JSON",
        ),
        (
            "json_missing",
            r#"{"domain":"continuous","a":[[1]],"b":[[1]],"c":[[1]]}"#,
            "`d`",
        ),
        (
            "json_dims",
            r#"{"domain":"continuous","a":[[1,2],[3]],"b":[[1],[0]],"c":[[0,1]],"d":[[0]]}"#,
            "a[1]",
        ),
        (
            "json_unknown",
            r#"{"domain":"continuous","a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]],"outptus":[]}"#,
            "outptus",
        ),
        (
            "json_domain",
            r#"{"domain":"z","a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
            "domain",
        ),
    ];
    for (name, text, expect) in cases {
        let e = refuse(
            name,
            "m.json",
            text.as_bytes(),
            &["inspect", "{in}"],
            "none",
            None,
        );
        assert!(e.contains(expect), "{name}: {e}");
    }
    let e = refuse(
        "json_c2d_discrete",
        "m.json",
        br#"{"domain":"discrete","ts":0.1,"a":[[0.5]],"b":[[1]],"c":[[1]],"d":[[0]]}"#,
        &["c2d", "{in}", "--ts", "0.01", "-o", "{out}"],
        "d.json",
        Some(b"earlier output"),
    );
    assert!(e.contains("m.json"), "{e}");
}

#[test]
fn outputs_never_replace_inputs_or_earlier_results() {
    let model = br#"{"domain":"continuous","a":[[-1]],"b":[[1]],"c":[[1]],"d":[[0]]}"#;
    let e = refuse(
        "c2d_onto_input",
        "m.json",
        model,
        &["c2d", "{in}", "--ts", "0.01", "-o", "{in}"],
        "unused",
        None,
    );
    assert!(e.contains("refusing to overwrite an input"), "{e}");
    let e = refuse(
        "convert_onto_input",
        "h.uff",
        good_uff().as_bytes(),
        &["convert", "{in}", "{in}"],
        "unused",
        None,
    );
    assert!(e.contains("refusing to overwrite an input"), "{e}");
    let e = refuse(
        "convert_bad_input_keeps_output",
        "h.uff",
        b"garbage\n",
        &["convert", "{in}", "{out}"],
        "h.csv",
        Some(b"freq_hz,y/u.re,y/u.im\n1,1,1\n"),
    );
    assert!(e.contains("expected `-1`"), "{e}");
    let e = refuse(
        "convert_unknown_extension",
        "h.txt",
        b"freq_hz,y/u.re,y/u.im\n1,1,1\n",
        &["convert", "{in}", "{out}"],
        "o.csv",
        None,
    );
    assert!(e.contains("extension"), "{e}");
}

// ---------------------------------------------------------------- frf, identify, analyze inputs

/// One refusal: `files` (the first is `{in}`), extra arguments, the file the message names and
/// a text it contains.
struct Case<'a> {
    name: &'a str,
    files: Vec<(&'a str, Vec<u8>)>,
    extra: &'a [&'a str],
    named: &'a str,
    expect: &'a str,
}

impl<'a> Case<'a> {
    fn new(
        name: &'a str,
        file: &'a str,
        input: &[u8],
        extra: &'a [&'a str],
        expect: &'a str,
    ) -> Self {
        Case {
            name,
            files: vec![(file, input.to_vec())],
            extra,
            named: file,
            expect,
        }
    }

    /// Run `avc <head> <extra> <tail>` and check the refusal, `earlier` in `out_file` unchanged.
    fn check(&self, head: &[&str], tail: &[&str], out_file: &str, earlier: &[u8]) {
        let files: Vec<(&str, &[u8])> =
            self.files.iter().map(|(f, b)| (*f, b.as_slice())).collect();
        let args = [head, self.extra, tail].concat();
        let e = refuse_files(
            self.name,
            &files,
            self.named,
            &args,
            out_file,
            Some(earlier),
        );
        assert!(e.contains(self.expect), "{}: {e}", self.name);
    }
}

#[test]
fn frf_refuses_bad_time_records_in_any_format() {
    let good = mat_matrix();
    let cut = &good[..good.len() - 5];
    let uff = good_uff().into_bytes();
    let cases = [
        Case::new("frf_uff_holds_an_frf", "r.uff", &uff, &[], "time"),
        Case::new(
            "frf_uff_cut",
            "r.uff",
            b"    -1\n    58\nFRF\n",
            &[],
            "record",
        ),
        Case::new("frf_mat_cut", "r.mat", cut, &[], "truncated"),
        Case::new("frf_mat_no_rate", "r.mat", &good, &[], "--fs"),
        Case::new(
            "frf_mat_unknown_variable",
            "r.mat",
            &good,
            &["--variable", "q", "--fs", "100"],
            "`q`",
        ),
        Case::new(
            "frf_csv_read_as_mat",
            "r.csv",
            b"time_s,u,y\n0,1,2\n1,2,3\n",
            &["--format", "mat"],
            "header",
        ),
    ];
    for c in &cases {
        c.check(
            &[
                "frf",
                "--input",
                "{in}",
                "--excitation",
                "u",
                "--response",
                "y",
            ],
            &["-o", "{out}"],
            "frf.csv",
            b"freq_hz,y/u.re,y/u.im\n1,1,1\n",
        );
    }
}

#[test]
fn identify_refuses_bad_frf_files_in_any_format() {
    let earlier: &[u8] = b"{\"earlier\": true}\n";
    let time = uff58(1, R7, DATA);
    let coh_only = uff58(6, R7, DATA);
    let good = good_uff();
    let record_mat = mat_matrix();
    let cases: [(&str, &str, &[u8], &str); 6] = [
        ("identify_uff_time_only", "h.uff", time.as_bytes(), "FRF"),
        (
            "identify_uff_coherence_only",
            "h.uff",
            coh_only.as_bytes(),
            "FRF",
        ),
        (
            "identify_uff_no_close",
            "h.uff",
            &good.as_bytes()[..good.len() - 7],
            "no closing",
        ),
        ("identify_mat", "h.mat", b"MATLAB 5.0", "128-byte header"),
        ("identify_mat_record", "h.mat", &record_mat, "no FRF"),
        (
            "identify_unknown_extension",
            "h.frf",
            good.as_bytes(),
            "extension",
        ),
    ];
    for (name, file, input, expect) in cases {
        let e = refuse(
            name,
            file,
            input,
            &["identify", "--frf", "{in}", "--order", "2", "-o", "{out}"],
            "model.json",
            Some(earlier),
        );
        assert!(e.contains(expect), "{name}: {e}");
    }
}

#[test]
fn analyze_refuses_ambiguous_or_bad_run_files() {
    let manifest = br#"{"scenario":"lab","controllers":["open"],"disturbance":"u","output":"y","actuators":[],"u_max":200.0}"#;
    let run_csv: &[u8] = b"time_s,u,y\n0,1,2\n0.001,2,3\n0.002,1,1\n";
    let good = mat_matrix();
    let uff = good_uff().into_bytes();
    let mut two = Case::new(
        "analyze_two_run_files",
        "open.uff",
        &uff,
        &[],
        "more than one run file",
    );
    two.files.push(("open.csv", run_csv.to_vec()));
    let mut none = Case::new(
        "analyze_no_run_file",
        "open.csv",
        run_csv,
        &["--format", "mat"],
        "no run file",
    );
    none.named = "open.mat";
    let cases = [
        two,
        none,
        Case::new(
            "analyze_bad_uff_run",
            "open.uff",
            b"garbage\n",
            &[],
            "expected `-1`",
        ),
        Case::new(
            "analyze_mat_run_cut",
            "open.mat",
            &good[..good.len() - 5],
            &[],
            "truncated",
        ),
        Case::new("analyze_uff_run_is_an_frf", "open.unv", &uff, &[], "time"),
    ];
    for mut c in cases {
        c.files.push(("manifest.json", manifest.to_vec()));
        c.check(
            &["analyze", "{dir}"],
            &["-o", "{out}"],
            "results.json",
            b"{\"earlier\": true}\n",
        );
    }
}
