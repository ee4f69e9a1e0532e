//! UFF58 and MAT inputs through `avc frf`, `avc identify` and `avc analyze`: each reads the real
//! files of `ident/tests/data/` (DaISy 96-013 MAT, dSPACE-style MAT, a Simcenter UFF58b) and gives
//! the same result as the CSV route via `avc convert`. Includes the DaISy steel-subframe case of
//! the subspace issue: FRF from the MAT recording, then `identify --order auto`.

use avc_ident::frf::{read_frf, Frf};
use std::path::Path;
use std::process::Command;

fn data(rel: &str) -> String {
    format!("{}/ident/tests/data/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// Run `avc`, assert success, return stdout.
fn avc(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_avc"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "avc {args:?}: {stderr}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Same channels and lines, responses equal to `tol` relative to the largest magnitude.
fn assert_same_frf(a: &Frf, b: &Frf, tol: f64) {
    assert_eq!(a.inputs(), b.inputs());
    assert_eq!(a.outputs(), b.outputs());
    assert_eq!(a.freqs_hz(), b.freqs_hz());
    let pairs = || {
        a.h().iter().zip(b.h()).flat_map(|(ma, mb)| {
            (0..ma.nrows())
                .flat_map(move |i| (0..ma.ncols()).map(move |j| (ma[(i, j)], mb[(i, j)])))
        })
    };
    let scale = pairs().map(|(za, _)| za.norm()).fold(0.0, f64::max);
    for (za, zb) in pairs() {
        assert!((za - zb).norm() <= tol * scale, "{za} vs {zb}");
    }
}

#[test]
fn frf_reads_uff_time_records_like_their_csv() {
    let dir = crate::common::scratch("import", "frf_uff");
    let uff = data("uff/mpstd_trimmed.uff");
    let csv = dir.join("mpstd.csv");
    avc(&["convert", &uff, s(&csv)]);
    let settings = [
        "--excitation",
        "1Z",
        "--response",
        "2Z,3Z",
        "--nperseg",
        "256",
    ];
    let (from_uff, from_csv) = (dir.join("uff_frf.csv"), dir.join("csv_frf.csv"));
    let out = avc(&[
        &["frf", "--input", &uff][..],
        &settings,
        &["-o", s(&from_uff)],
    ]
    .concat());
    assert!(out.contains("2 x 1 FRF"), "{out}");
    avc(&[
        &["frf", "--input", s(&csv)][..],
        &settings,
        &["-o", s(&from_csv)],
    ]
    .concat());
    assert_same_frf(
        &read_frf(&from_uff).unwrap(),
        &read_frf(&from_csv).unwrap(),
        1e-12,
    );
    // `--format` overrides the extension.
    let renamed = dir.join("mpstd.dat");
    std::fs::copy(&uff, &renamed).unwrap();
    let from_dat = dir.join("dat_frf.csv");
    avc(&[
        &["frf", "--input", s(&renamed), "--format", "uff"][..],
        &settings,
        &["-o", s(&from_dat)],
    ]
    .concat());
    assert_same_frf(
        &read_frf(&from_dat).unwrap(),
        &read_frf(&from_uff).unwrap(),
        0.0,
    );
}

#[test]
fn frf_reads_a_dspace_mat_struct() {
    let dir = crate::common::scratch("import", "frf_mat");
    let mat = data("mat/dspace_run.mat");
    let out = dir.join("frf.csv");
    let stdout = avc(&[
        "frf",
        "--input",
        &mat,
        "--excitation",
        "force",
        "--response",
        "ldv,piezo1",
        "--nperseg",
        "64",
        "-o",
        s(&out),
    ]);
    assert!(stdout.contains("2 x 1 FRF"), "{stdout}");
    let frf = read_frf(&out).unwrap();
    assert_eq!(frf.outputs(), ["ldv", "piezo1"]);
    // dSPACE sampling period 0.5 ms: 33 lines from 0 to 1000 Hz.
    assert_eq!(frf.nfreqs(), 33);
    assert_eq!(frf.freqs_hz()[32], 1000.0);
}

/// The 14 modes of the DaISy 96-013 steel subframe below 512 Hz, Hz (this test's own result
/// with all 28 accelerometers; README "DaISy").
const DAISY_MODES_HZ: [f64; 14] = [
    62.2, 119.0, 154.7, 192.6, 215.1, 229.5, 239.4, 286.9, 321.2, 334.0, 352.3, 398.0, 417.5, 467.2,
];

#[test]
fn daisy_subframe_from_mat_to_modes_and_via_uff() {
    let dir = crate::common::scratch("import", "daisy");
    let mat = data("mat/flexible_structure_dat.mat");
    let frf = dir.join("daisy_frf.csv");
    // Columns 1-2: shaker forces; 3-30: accelerations. Five accelerometers spread over the frame.
    avc(&[
        "frf",
        "--input",
        &mat,
        "--fs",
        "1024",
        "--excitation",
        "col1,col2",
        "--response",
        "col3,col8,col15,col22,col29",
        "--nperseg",
        "1024",
        "-o",
        s(&frf),
    ]);
    let model = dir.join("daisy.json");
    let stdout = avc(&[
        "identify",
        "--frf",
        s(&frf),
        "--order",
        "auto",
        "--fmin",
        "1",
        "-o",
        s(&model),
    ]);
    let sys = avc_ident::model_io::read_model(&model).unwrap();
    assert!((28..=30).contains(&sys.nstates()), "{stdout}");
    let modes = sys.modes().unwrap();
    for f in DAISY_MODES_HZ {
        let m = modes
            .iter()
            .filter(|m| !m.real)
            .min_by(|a, b| (a.freq_hz - f).abs().total_cmp(&(b.freq_hz - f).abs()))
            .unwrap();
        assert!(
            (m.freq_hz - f).abs() < 0.005 * f && m.zeta > 0.0 && m.zeta < 0.02,
            "mode near {f} Hz: {:.3} Hz, zeta {:.4}\n{stdout}",
            m.freq_hz,
            m.zeta
        );
    }
    // The same FRF as binary UFF58 (FRF + coherence datasets) identifies the same model.
    let uff = dir.join("daisy_frf.uff");
    avc(&["convert", s(&frf), s(&uff), "--binary"]);
    assert_same_frf(
        &read_frf(&frf).unwrap(),
        &avc_ident::import::read_frf(&uff, avc_ident::import::Format::Auto, Default::default())
            .unwrap(),
        0.0,
    );
    let model_uff = dir.join("daisy_uff.json");
    let settings = [
        "--order",
        "12",
        "--fmin",
        "1",
        "--fmax",
        "250",
        "--weight",
        "coherence",
    ];
    avc(&[
        &["identify", "--frf", s(&uff)][..],
        &settings,
        &["-o", s(&model_uff)],
    ]
    .concat());
    avc(&[
        &["identify", "--frf", s(&frf)][..],
        &settings,
        &["-o", s(&model)],
    ]
    .concat());
    let (a, b) = (
        avc_ident::model_io::read_model(&model_uff).unwrap(),
        avc_ident::model_io::read_model(&model).unwrap(),
    );
    for (ma, mb) in a.modes().unwrap().iter().zip(b.modes().unwrap()) {
        assert!((ma.freq_hz - mb.freq_hz).abs() < 1e-9 * mb.freq_hz);
    }
}

#[test]
fn analyze_reads_mat_and_uff_runs() {
    let dir = crate::common::scratch("import", "analyze");
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    let mat = data("mat/dspace_run.mat");
    std::fs::copy(&mat, runs.join("open.mat")).unwrap();
    avc(&["convert", &mat, s(&runs.join("mpc.uff")), "--binary"]);
    std::fs::write(
        runs.join("manifest.json"),
        r#"{"scenario":"lab","controllers":["open","mpc"],"disturbance":"force","output":"ldv","actuators":["piezo1"],"u_max":200.0}"#,
    )
    .unwrap();
    let res = dir.join("results.json");
    let stdout = avc(&["analyze", s(&runs), "-o", s(&res)]);
    // The UFF run is the MAT run in doubles: the ratio to the open loop is exactly one.
    let mpc = stdout.lines().find(|l| l.starts_with("mpc")).unwrap();
    assert!(mpc.contains(" 1.0000 "), "{stdout}");
    assert!(res.is_file());
}
