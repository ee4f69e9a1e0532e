//! TDMS time records through `avc frf`: the H1 equals scipy's on the same file (npTDMS), the
//! channels are chosen by name or `group/channel`; malformed files exit 2 without output.

use crate::common::{arg, assert_ran, assert_refused, avc, h1_difference, root, scratch};
use avc_ident::table::Table;
use std::path::PathBuf;

fn tdms(name: &str) -> PathBuf {
    root().join("ident/tests/data/tdms").join(name)
}

#[test]
fn frf_of_a_tdms_record_equals_scipy_h1() {
    let dir = scratch("tdms", "h1");
    let out = dir.join("frf.csv");
    let run = avc(&[
        "frf",
        "--input",
        arg(&tdms("rig.tdms")),
        "--excitation",
        "Measurement/shaker",
        "--response",
        "ldv,acc",
        "--nperseg",
        "256",
        "-o",
        arg(&out),
    ]);
    assert_ran(&run);
    let worst = h1_difference(&out, &tdms("rig_h1.csv"));
    assert!(
        worst < 1e-9,
        "largest difference {worst:e} of the largest |H1|"
    );
}

#[test]
fn group_slash_channel_picks_among_groups() {
    let dir = scratch("tdms", "groups");
    let out = dir.join("frf.csv");
    let run = avc(&[
        "frf",
        "--input",
        arg(&tdms("two_groups.tdms")),
        "--excitation",
        "A/x",
        "--response",
        "B/x,y",
        "--nperseg",
        "4",
        "-o",
        arg(&out),
    ]);
    assert_ran(&run);
    let t = Table::parse(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(
        t.header.contains(&"B_x/A_x.re".to_string()),
        "{:?}",
        t.header
    );
    // Without the group the name is ambiguous: the record has A_x and B_x.
    let out2 = dir.join("never.csv");
    let run = avc(&[
        "frf",
        "--input",
        arg(&tdms("two_groups.tdms")),
        "--excitation",
        "x",
        "--response",
        "y",
        "--nperseg",
        "4",
        "-o",
        arg(&out2),
    ]);
    assert_refused(&run, &["A_x", "B_x"]);
    assert!(!out2.exists());
}

#[test]
fn malformed_tdms_files_exit_2_without_output() {
    let dir = scratch("tdms", "malformed");
    let good = std::fs::read(tdms("crafted_be.tdms")).unwrap();
    let mut daqmx = good.clone();
    daqmx[4] |= 1 << 7;
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("not_tdms", b"hello world, not a TDMS file".to_vec(), "TDSm"),
        ("truncated", good[..40].to_vec(), "byte"),
        ("daqmx", daqmx, "DAQmx"),
        (
            "no_rate",
            std::fs::read(tdms("crafted_be.tdms")).unwrap()[..good.len() - 300].to_vec(),
            "t",
        ),
    ];
    for (name, bytes, expect) in cases {
        let input = dir.join(format!("{name}.tdms"));
        std::fs::write(&input, bytes).unwrap();
        let out = dir.join(format!("{name}.csv"));
        std::fs::write(&out, b"earlier").unwrap();
        let run = avc(&[
            "frf",
            "--input",
            arg(&input),
            "--excitation",
            "a",
            "--response",
            "b",
            "-o",
            arg(&out),
        ]);
        assert_refused(&run, &[&format!("{name}.tdms"), expect]);
        assert_eq!(
            std::fs::read(&out).unwrap(),
            b"earlier",
            "{name}: output touched"
        );
    }
}
