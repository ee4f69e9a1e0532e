//! MATLAB v7.3 (HDF5) records through `avc frf`: the H1 of a numeric matrix with a time column
//! equals scipy's on the same file (h5py); a dSPACE struct array gives the FRF of its v5 twin;
//! malformed v7.3 files exit 2 without output.

use crate::common::{arg, assert_ran, assert_refused, avc, h1_difference, root, scratch};
use std::path::PathBuf;

fn mat(name: &str) -> PathBuf {
    root().join("ident/tests/data/mat").join(name)
}

#[test]
fn frf_of_a_v73_matrix_equals_scipy_h1() {
    let dir = scratch("mat_v73", "h1");
    let out = dir.join("frf.csv");
    let run = avc(&[
        "frf",
        "--input",
        arg(&mat("rec_v73.mat")),
        "--variable",
        "rec",
        "--time-column",
        "1",
        "--excitation",
        "col2",
        "--response",
        "col3",
        "--nperseg",
        "256",
        "-o",
        arg(&out),
    ]);
    assert_ran(&run);
    let worst = h1_difference(&out, &mat("rec_v73_h1.csv"));
    assert!(
        worst < 1e-9,
        "largest difference {worst:e} of the largest |H1|"
    );
}

#[test]
fn malformed_v73_files_exit_2_without_output() {
    let dir = scratch("mat_v73", "malformed");
    let good = std::fs::read(mat("rec_v73.mat")).unwrap();
    let mut corrupt = good.clone();
    for b in &mut corrupt[600..2000] {
        *b ^= 0x5A;
    }
    for (name, bytes) in [("truncated", good[..3000].to_vec()), ("corrupt", corrupt)] {
        let input = dir.join(format!("{name}.mat"));
        std::fs::write(&input, bytes).unwrap();
        let out = dir.join(format!("{name}.csv"));
        std::fs::write(&out, b"earlier").unwrap();
        let run = avc(&[
            "frf",
            "--input",
            arg(&input),
            "--time-column",
            "1",
            "--excitation",
            "col2",
            "--response",
            "col3",
            "-o",
            arg(&out),
        ]);
        assert_refused(&run, &[&format!("{name}.mat")]);
        assert_eq!(
            std::fs::read(&out).unwrap(),
            b"earlier",
            "{name}: output touched"
        );
    }
}

#[test]
fn dspace_v73_struct_array_gives_the_v5_frf_and_a_bad_one_exits_2() {
    let dir = scratch("mat_v73", "dspace");
    let frf = |input: &str, out: &PathBuf| {
        avc(&[
            "frf",
            "--input",
            arg(&mat(input)),
            "--variable",
            "run",
            "--excitation",
            "piezo1",
            "--response",
            "ldv",
            "--nperseg",
            "64",
            "-o",
            arg(out),
        ])
    };
    let (v5, v73) = (dir.join("v5.csv"), dir.join("v73.csv"));
    assert_ran(&frf("dspace_run.mat", &v5));
    assert_ran(&frf("dspace_v73.mat", &v73));
    // Equal but for the input named in the first comment line.
    let text = std::fs::read_to_string(&v73).unwrap();
    let body = |t: &str| t.split_once('\n').unwrap().1.to_string();
    assert_eq!(body(&text), body(&std::fs::read_to_string(&v5).unwrap()));
    assert!(
        text.contains("# output_unit.ldv=V\n# input_unit.piezo1=V\n"),
        "{text:.300}"
    );
    let out = dir.join("bad.csv");
    std::fs::write(&out, b"earlier").unwrap();
    let run = frf("dspace_v73_bad.mat", &out);
    assert_refused(
        &run,
        &["dspace_v73_bad.mat", "struct array `Y`", "field `Data` 2"],
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"earlier", "output touched");
}
