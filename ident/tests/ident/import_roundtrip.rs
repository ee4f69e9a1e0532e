//! FRFs and time records through CSV, UFF58 (ASCII and binary) and MAT.

use avc_ident::frf::{parse_frf, Frf};
use avc_ident::import::{
    read_data, read_frf, read_record, write_data, Data, Format, RecordOptions,
};
use avc_ident::record::TimeRecord;
use avc_ident::uff::{frf_from_records, frf_to_records, parse_uff, uff_bytes, Encoding, Precision};
use avc_ident::units::{UffCodes, Unit};
use faer::Mat;
use num_complex::Complex64;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("avc_import_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn sample_frf(freqs: Vec<f64>) -> Frf {
    let h = freqs
        .iter()
        .map(|&f| {
            Mat::from_fn(2, 3, |i, j| {
                let s = Complex64::new(0.0, f);
                (1.0 + i as f64) / (s * s + 0.3 * s + 40.0 + j as f64) * 1.2345678901234567
            })
        })
        .collect();
    let coh = freqs
        .iter()
        .map(|&f| Mat::from_fn(2, 3, |i, j| 1.0 - 0.001 * f * (1 + i + j) as f64))
        .collect();
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    Frf::new(
        freqs,
        names(&["ldv_tip", "accelerometer_12"]),
        names(&["piezo1", "piezo2", "shaker"]),
        h,
        Some(coh),
    )
    .unwrap()
    .with_units(
        vec![
            Some(unit("m/s").with_quantity("Velocity").with_codes(UffCodes {
                data_type: 11,
                length_exp: 1,
                ..UffCodes::default()
            })),
            None,
        ],
        vec![Some(unit("V")), Some(unit("V")), Some(unit("N"))],
    )
    .unwrap()
}

fn unit(label: &str) -> Unit {
    Unit::new(label).unwrap().unwrap()
}

/// The unit labels (what CSV keeps of a unit).
fn labels(units: &[Option<Unit>]) -> Vec<Option<&str>> {
    units.iter().map(|u| u.as_ref().map(Unit::label)).collect()
}

fn max_rel(a: &Frf, b: &Frf) -> f64 {
    let mut e: f64 = 0.0;
    for (x, y) in a.h().iter().zip(b.h()) {
        for j in 0..x.ncols() {
            for i in 0..x.nrows() {
                e = e.max((x[(i, j)] - y[(i, j)]).norm() / x[(i, j)].norm());
            }
        }
    }
    e
}

#[test]
fn frf_csv_uff_round_trips() {
    // Even grid with a step record 7 cannot hold exactly (1000/4096 Hz), and an uneven grid.
    for freqs in [
        (0..300)
            .map(|k| k as f64 * 1000.0 / 4096.0)
            .collect::<Vec<_>>(),
        (1..60).map(|k| (k as f64).powf(1.5)).collect(),
    ] {
        let a = sample_frf(freqs);
        let csv = tmp("a.csv");
        avc_ident::frf::write_frf(&a, &csv, &[]).unwrap();
        for (enc, tol) in [(Encoding::Ascii, 5e-13), (Encoding::Binary, 0.0)] {
            let uff = tmp(&format!("a_{enc:?}.uff"));
            let d = read_data(&csv, Format::Auto, &RecordOptions::default()).unwrap();
            write_data(&d, &uff, Format::Auto, enc, &[&csv]).unwrap();
            let b = read_frf(&uff, Format::Auto, Default::default()).unwrap();
            assert_eq!(b.outputs(), a.outputs());
            assert_eq!(b.inputs(), a.inputs());
            // CSV keeps the unit labels, UFF what CSV gave it.
            let Data::Frf(d) = &d else { panic!("an FRF") };
            assert_eq!(labels(d.output_units()), [Some("m/s"), None]);
            assert_eq!(labels(d.input_units()), [Some("V"), Some("V"), Some("N")]);
            assert_eq!(
                (b.output_units(), b.input_units()),
                (d.output_units(), d.input_units())
            );
            assert_eq!(b.pair_unit(0, 2).as_deref(), Some("m/s / N"));
            assert_eq!(b.pair_unit(1, 0), None);
            let e = max_rel(&a, &b);
            assert!(e <= tol, "{enc:?}: {e}");
            let even = a.freqs_hz()[2] - a.freqs_hz()[1] == a.freqs_hz()[1] - a.freqs_hz()[0];
            for (x, y) in a.freqs_hz().iter().zip(b.freqs_hz()) {
                // Uneven ASCII abscissae are E13.5 by the format; even ones are kept exactly.
                let ftol = if even || enc == Encoding::Binary {
                    1e-12
                } else {
                    5e-6
                };
                assert!(
                    (x - y).abs() <= ftol * x.abs().max(1.0),
                    "{enc:?}: {x} vs {y}"
                );
            }
            let (ca, cb) = (a.coherence().unwrap(), b.coherence().unwrap());
            assert!((ca[7][(1, 2)] - cb[7][(1, 2)]).abs() <= 1e-12);
            // Back to CSV: same FRF as the UFF.
            let csv2 = tmp(&format!("b_{enc:?}.csv"));
            write_data(&Data::Frf(b.clone()), &csv2, Format::Auto, enc, &[&uff]).unwrap();
            let c = parse_frf(&std::fs::read_to_string(&csv2).unwrap(), &csv2).unwrap();
            assert_eq!(c, b);
        }
    }
}

#[test]
fn frf_units_round_trip_through_uff58_records_8_to_11() {
    let a = sample_frf((1..40).map(|k| k as f64).collect());
    for precision in [Precision::Single, Precision::Double] {
        let records = frf_to_records(&a, precision);
        // Record 9: the output's unit, record 10: the input's.
        let ax = &records[2].axes;
        assert_eq!((ax[1].data_type, ax[1].length_exp), (11, 1));
        assert_eq!(
            (ax[1].label.as_str(), ax[1].units.as_str()),
            ("Velocity", "m/s")
        );
        assert_eq!((ax[2].label.as_str(), ax[2].units.as_str()), ("NONE", "N"));
        assert_eq!(records[3].axes[1].units, "NONE");
        for enc in [Encoding::Ascii, Encoding::Binary] {
            let bytes = uff_bytes(&records, enc).unwrap();
            let back = parse_uff(&bytes, Path::new("a.uff")).unwrap();
            let b = frf_from_records(&back.records).unwrap();
            assert_eq!(b.output_units(), a.output_units(), "{enc:?}");
            assert_eq!(b.input_units(), a.input_units(), "{enc:?}");
        }
    }
    // Two records of one output with other units are refused, naming the channel.
    let mut records = frf_to_records(&a, Precision::Double);
    records[1].axes[1].units = "mm/s".into();
    let e = frf_from_records(&records).unwrap_err();
    assert!(e.contains("`ldv_tip`") && e.contains("`mm/s`"), "{e}");
}

#[test]
fn record_csv_uff_round_trip_is_exact_in_binary() {
    let x: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            (0..500)
                .map(|k| ((k * (c + 1)) as f64 * 0.01).sin() / 3.0)
                .collect()
        })
        .collect();
    let names = vec!["shaker".to_string(), "piezo1".into(), "ldv".into()];
    let r = TimeRecord::new(2048.0, 0.25, names, x)
        .unwrap()
        .with_units(vec![Some(unit("N")), None, Some(unit("m/s"))])
        .unwrap();
    let csv = tmp("r.csv");
    avc_ident::record::write_record(&r, &csv, &[]).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("# unit.shaker=N\n# unit.ldv=m/s\n# fs_hz="),
        "{text}"
    );
    assert_eq!(
        read_record(&csv, Format::Csv, &RecordOptions::default()).unwrap(),
        r
    );
    let uff = tmp("r.uff");
    write_data(
        &Data::Record(r.clone()),
        &uff,
        Format::Auto,
        Encoding::Binary,
        &[&csv],
    )
    .unwrap();
    let back = read_record(&uff, Format::Uff, &RecordOptions::default()).unwrap();
    assert_eq!(back, r);
}

#[test]
fn real_uff_time_record_and_frf_refusal() {
    let r = read_record(
        &data("uff/Sample_UFF58b_bin.uff"),
        Format::Auto,
        &RecordOptions::default(),
    )
    .unwrap();
    assert_eq!(r.names(), ["Mic_01"]);
    assert_eq!(r.len(), 79292);
    assert!((r.fs_hz() - 1.0 / 1.52588e-5).abs() < 1e-9 * r.fs_hz());
    let m = read_record(
        &data("uff/mpstd_trimmed.uff"),
        Format::Auto,
        &RecordOptions::default(),
    )
    .unwrap();
    assert_eq!(m.names(), ["1Z", "2Z", "3Z", "1Z_2"]);
    assert!((m.fs_hz() - 3200.0).abs() < 1e-9);
    let e = read_frf(
        &data("uff/sample_dataset58_psd.uff"),
        Format::Auto,
        Default::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no FRF"), "{e}");
}

#[test]
fn daisy_matrix_and_dspace_struct() {
    let p = data("mat/flexible_structure_dat.mat");
    let e = read_record(&p, Format::Auto, &RecordOptions::default()).unwrap_err();
    assert!(e.to_string().contains("--fs"), "{e}");
    let opts = RecordOptions {
        fs_hz: Some(1024.0),
        ..RecordOptions::default()
    };
    let r = read_record(&p, Format::Auto, &opts).unwrap();
    assert_eq!((r.len(), r.names().len()), (8523, 30));
    assert_eq!(r.names()[0], "col1");
    assert_eq!(r.fs_hz(), 1024.0);
    // The values SciPy reads (loadmat) for rows 0 and 8522 of columns 1 and 30.
    let want = scipy_corners();
    assert_eq!(r.channels()[0][0], want[0]);
    assert_eq!(r.channels()[29][8522], want[1]);
    let d = read_record(
        &data("mat/dspace_run.mat"),
        Format::Mat,
        &RecordOptions::default(),
    )
    .unwrap();
    assert_eq!(d.names(), ["ldv", "piezo1", "force"]);
    assert!((d.fs_hz() - 2000.0).abs() < 1e-6, "{}", d.fs_hz());
    assert_eq!(d.len(), 200);
    assert_eq!(d.channels()[2][0], -1.0);
    assert_eq!(labels(d.units()), [Some("V"); 3]);
}

#[test]
fn dspace_struct_array_reads_the_same_from_v73_as_from_v5() {
    let v5 = read_record(
        &data("mat/dspace_run.mat"),
        Format::Mat,
        &Default::default(),
    )
    .unwrap();
    let v73 = data("mat/dspace_v73.mat");
    assert_eq!(
        read_record(&v73, Format::Mat, &Default::default()).unwrap(),
        v5
    );
    // The same selection flags: the variable by name, a missing one named.
    let named = RecordOptions {
        variable: Some("run".into()),
        ..RecordOptions::default()
    };
    assert_eq!(read_record(&v73, Format::Auto, &named).unwrap(), v5);
    let missing = RecordOptions {
        variable: Some("walk".into()),
        ..RecordOptions::default()
    };
    let e = read_record(&v73, Format::Auto, &missing)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no variable `walk`") && e.contains("run"), "{e}");
    // A struct array whose fields disagree in length is refused, naming the field.
    let e = read_record(
        &data("mat/dspace_v73_bad.mat"),
        Format::Mat,
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("struct array `Y`") && e.contains("field `Data` 2"),
        "{e}"
    );
}

fn scipy_corners() -> [f64; 2] {
    include!("../data/mat/flexible_structure_corners.txt")
}
