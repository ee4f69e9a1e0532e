//! MAT v5 out: an FRF written as MAT reads back (through the project's reader) as the same
//! FRF in MATLAB's n x p x m layout; a design becomes the controller's state space and the
//! MPC data, equal to the design JSON's.

use crate::common::{arg, assert_refused, avc, root, scratch};
use avc_ident::mat::{read_mat, MatValue};

fn run_ok(args: &[&str]) -> String {
    let out = avc(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn frf_round_trips_through_mat_in_matlab_layout() {
    let dir = scratch("mat_out", "frf");
    let csv = root().join("datasets/rig/plant_frf.csv");
    let mat = dir.join("plant.mat");
    run_ok(&["convert", arg(&csv), arg(&mat)]);
    let f = read_mat(&mat).unwrap();
    assert_eq!(f.get("H").unwrap().dims(), [2000, 1, 3]);
    assert_eq!(f.get("coherence").unwrap().dims(), [2000, 1, 3]);
    assert_eq!(f.get("freq_hz").unwrap().dims(), [2000, 1]);
    let MatValue::Cell { items, .. } = f.get("inputs").unwrap() else {
        panic!("inputs: a cell array")
    };
    assert_eq!(items[2].as_text(), Some("shaker"));
    // And back: the same FRF, bit for bit.
    let back = dir.join("back.csv");
    run_ok(&["convert", arg(&mat), arg(&back)]);
    let a = avc_ident::frf::read_frf(&csv).unwrap();
    assert!(avc_ident::frf::read_frf(&back).unwrap() == a);
    // identify reads the MAT FRF directly.
    run_ok(&[
        "identify",
        "--frf",
        arg(&mat),
        "--order",
        "6",
        "--fmax",
        "250",
        "-o",
        arg(&dir.join("m.json")),
    ]);
}

#[test]
fn design_becomes_the_controller_state_space_and_mpc_data() {
    let dir = scratch("mat_out", "design");
    let data = root().join("datasets/appendix_a");
    let (json, mat, mat2) = (dir.join("d.json"), dir.join("d.mat"), dir.join("c.mat"));
    run_ok(&[
        "design",
        "--plant",
        arg(&data.join("plant.json")),
        "--disturbance",
        arg(&data.join("disturbance.json")),
        "--timing-steps",
        "10",
        "-o",
        arg(&json),
        "--mat",
        arg(&mat),
    ]);
    run_ok(&["convert", arg(&json), arg(&mat2)]);
    assert_eq!(std::fs::read(&mat).unwrap(), std::fs::read(&mat2).unwrap());
    let f = read_mat(&mat).unwrap();
    let design: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let MatValue::Numeric { dims, re, .. } = f.get("Kmpc").unwrap() else {
        panic!("Kmpc numeric")
    };
    let k = design["mpc"]["k"].as_array().unwrap();
    let (m, n) = (k.len(), k[0].as_array().unwrap().len());
    assert_eq!(dims, &[m, n]);
    for (i, row) in k.iter().enumerate() {
        for (j, v) in row.as_array().unwrap().iter().enumerate() {
            // serde_json's default float parser may be one ulp off the shortest decimal.
            let v = v.as_f64().unwrap();
            assert!(
                (re[i + m * j] - v).abs() <= 1e-14 * v.abs(),
                "Kmpc({i},{j})"
            );
        }
    }
    let a = f.get("A").unwrap().dims();
    assert_eq!(f.get("B").unwrap().dims(), [a[0], 1]);
    assert_eq!(f.get("C").unwrap().dims(), [m, a[0]]);
    for name in [
        "ts", "Kf", "A_aug", "gamma", "Omega", "Psi", "umax", "Mu", "M", "y_names", "u_names",
    ] {
        assert!(f.get(name).is_some(), "{name}");
    }
    // A design is written as MAT only.
    let out = avc(&["convert", arg(&json), arg(&dir.join("d.csv"))]);
    assert_refused(&out, &["d.csv", "MAT"]);
    assert!(!dir.join("d.csv").exists());
}
