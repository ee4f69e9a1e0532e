use super::*;

fn data(name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mat")
        .join(name);
    std::fs::read(p).unwrap()
}

fn p() -> &'static Path {
    Path::new("t.mat")
}

fn numeric(v: &MatValue) -> (&[usize], &[f64], Option<&Vec<f64>>) {
    match v {
        MatValue::Numeric { dims, re, im, .. } => (dims, re, im.as_ref()),
        other => panic!("numeric expected, found {other:?}"),
    }
}

#[test]
fn every_class_written_by_scipy() {
    let f = parse_mat(&data("mixed_v5.mat"), p()).unwrap();
    let (d, re, im) = numeric(f.get("m").unwrap());
    assert_eq!(d, [2, 3]);
    assert_eq!(re, [0.0, 3.0, 1.0, 4.0, 2.0, 5.0]); // column-major
    assert!(im.is_none());
    let (_, re, im) = numeric(f.get("z").unwrap());
    assert_eq!(
        (re, im.unwrap().as_slice()),
        (&[1.0, 3.0][..], &[2.0, -4.0][..])
    );
    assert_eq!(numeric(f.get("s").unwrap()).1, [1.5, -2.25]);
    assert_eq!(numeric(f.get("i").unwrap()).1, [-3.0, 7.0]);
    assert_eq!(numeric(f.get("u").unwrap()).1, [250.0]);
    assert_eq!(f.get("c").unwrap().as_text(), Some("hello"));
    let MatValue::Cell { dims, items } = f.get("cell").unwrap() else {
        panic!("cell expected")
    };
    assert_eq!(dims, &[1, 2]);
    assert_eq!(numeric(&items[0]).1, [1.0]);
    assert_eq!(items[1].as_text(), Some("x"));
}

#[test]
fn compressed_dspace_struct() {
    let f = parse_mat(&data("dspace_run.mat"), p()).unwrap();
    let run = f.get("run").unwrap();
    let x = run.field(0, "X").unwrap();
    let (_, t, _) = numeric(x.field(0, "Data").unwrap());
    assert_eq!(t.len(), 200);
    assert!((t[199] - 199.0 * 5e-4).abs() < 1e-15);
    let y = run.field(0, "Y").unwrap();
    assert_eq!(y.dims(), [1, 3]);
    let name = y.field(1, "Name").unwrap().as_text().unwrap();
    assert_eq!(name, "Model Root/Ctrl/piezo1");
    let (_, v, _) = numeric(y.field(2, "Data").unwrap());
    assert_eq!((v[0], v[199]), (-1.0, 1.0));
}

#[test]
fn refuses_v73_v4_truncation_and_bombs() {
    let mut h5 = vec![0u8; 600];
    h5[..19].copy_from_slice(b"MATLAB 7.3 MAT-file");
    h5[512..520].copy_from_slice(b"\x89HDF\r\n\x1a\n");
    // An HDF5 signature and nothing behind it.
    let e = parse_mat(&h5, p()).unwrap_err();
    assert!(matches!(e, MatError::Malformed { .. }), "{e}");
    assert!(e.to_string().contains("v7.3"), "{e}");
    let e = parse_mat(&h5[..300], p()).unwrap_err();
    assert!(matches!(e, MatError::V73 { .. }), "{e}");
    let e = parse_mat(&[0u8; 200], p()).unwrap_err();
    assert!(matches!(e, MatError::NotMat { .. }), "{e}");
    let good = data("mixed_v5.mat");
    for cut in [130, 200, 400, good.len() - 3] {
        let e = parse_mat(&good[..cut], p()).unwrap_err();
        assert!(matches!(e, MatError::Malformed { .. }), "cut {cut}: {e}");
    }
    // A huge declared element length.
    let mut huge = good.clone();
    huge[132..136].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = parse_mat(&huge, p()).unwrap_err().to_string();
    assert!(e.contains("byte 128") && e.contains("truncated"), "{e}");
    // Deep nesting is refused, not a stack overflow: cells inside cells.
    let mut deep = good[..128].to_vec();
    let depth = 40;
    let mut inner: Vec<u8> = Vec::new();
    for _ in 0..depth {
        let mut m = Vec::new();
        m.extend_from_slice(&[6, 0, 0, 0, 8, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]); // flags: cell
        m.extend_from_slice(&[5, 0, 0, 0, 8, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]); // dims 1x1
        m.extend_from_slice(&[1, 0, 0, 0, 0, 0, 0, 0]); // empty name
        m.extend_from_slice(&inner);
        inner = [14u32.to_le_bytes(), (m.len() as u32).to_le_bytes()].concat();
        inner.extend_from_slice(&m);
    }
    deep.extend_from_slice(&inner);
    let e = parse_mat(&deep, p()).unwrap_err().to_string();
    assert!(e.contains("nested deeper"), "{e}");
}

fn num(dims: Vec<usize>, re: Vec<f64>, im: Option<Vec<f64>>) -> MatValue {
    MatValue::Numeric {
        class: NumericClass::Double,
        dims,
        re,
        im,
    }
}

fn text(s: &str) -> MatValue {
    MatValue::Char {
        dims: vec![1, s.chars().count()],
        text: s.into(),
    }
}

#[test]
fn written_files_read_back_as_written() {
    let f = MatFile {
        variables: vec![
            (
                "m".into(),
                num(vec![2, 3], vec![0.0, 3.0, 1.0, 4.0, 2.0, 5.0], None),
            ),
            (
                "z".into(),
                num(vec![1, 2, 1], vec![1.0, f64::NAN], Some(vec![-0.0, 1e-300])),
            ),
            ("empty".into(), num(vec![0, 0], vec![], None)),
            ("c".into(), text("Ünïcode ok")),
            (
                "cell".into(),
                MatValue::Cell {
                    dims: vec![1, 2],
                    items: vec![text("ldv"), num(vec![1, 1], vec![2.5], None)],
                },
            ),
            (
                "s".into(),
                MatValue::Struct {
                    dims: vec![1, 2],
                    fields: vec!["Name".into(), "a_long_field_name".into()],
                    elements: vec![
                        vec![text("x"), num(vec![1, 1], vec![1.0], None)],
                        vec![text("yy"), num(vec![0, 0], vec![], None)],
                    ],
                },
            ),
        ],
    };
    let bytes = mat_to_bytes(&f).unwrap();
    assert_eq!(bytes.len() % 8, 0);
    let back = parse_mat(&bytes, p()).unwrap();
    // NaN != NaN: compare the bit patterns through the debug form.
    assert_eq!(format!("{back:?}"), format!("{f:?}"));
    let bad = |name: &str| MatFile {
        variables: vec![(name.into(), num(vec![1, 1], vec![1.0], None))],
    };
    for name in ["", "1x", "a-b", &"x".repeat(64)] {
        assert!(
            matches!(mat_to_bytes(&bad(name)), Err(MatWriteError::BadName(_))),
            "{name}"
        );
    }
    let short = MatFile {
        variables: vec![("x".into(), num(vec![2, 2], vec![1.0], None))],
    };
    assert!(matches!(
        mat_to_bytes(&short),
        Err(MatWriteError::Shape { .. })
    ));
}

#[test]
fn frf_round_trips_through_mat() {
    use crate::frf::Frf;
    use faer::Mat;
    use num_complex::Complex64;
    let (n, p_, m) = (4, 2, 3);
    let h: Vec<Mat<Complex64>> = (0..n)
        .map(|k| {
            Mat::from_fn(p_, m, |i, j| {
                Complex64::new(k as f64 + 0.1 * i as f64, j as f64 - 1.5)
            })
        })
        .collect();
    let coh: Vec<Mat<f64>> = (0..n)
        .map(|k| Mat::from_fn(p_, m, |i, j| (k + i + j) as f64 / 10.0))
        .collect();
    let frf = Frf::new(
        vec![0.0, 0.5, 1.0, 1.5],
        vec!["ldv".into(), "acc".into()],
        vec!["piezo1".into(), "piezo2".into(), "shaker".into()],
        h,
        Some(coh.clone()),
    )
    .unwrap()
    .with_std(coh)
    .unwrap();
    let mat = frf_to_mat(&frf);
    let back = parse_mat(&mat_to_bytes(&mat).unwrap(), p()).unwrap();
    assert!(holds_frf(&back));
    assert_eq!(back.get("H").unwrap().dims(), [4, 2, 3]);
    // H(k, i, j), column-major: k fastest.
    let (_, re, im) = numeric(back.get("H").unwrap());
    assert_eq!(
        (re[1 + 4 * (1 + 2 * 2)], im.unwrap()[4 * 2 * 2]),
        (1.1, 0.5)
    );
    assert_eq!(frf_from_mat(&back).unwrap(), frf);
}

#[test]
fn v73_matrix_and_struct_written_by_h5py() {
    let f = parse_mat(&data("rec_v73.mat"), p()).unwrap();
    let (dims, re, _) = numeric(f.get("rec").unwrap());
    assert_eq!(dims, [2048, 3]); // MATLAB's n x 3: the HDF5 3 x n reversed
    assert_eq!((re[1], re[2047]), (1.0 / 2048.0, 2047.0 / 2048.0)); // the time column
    let info = f.get("info").unwrap();
    assert_eq!(info.field(0, "unit").unwrap().as_text(), Some("m/s"));
    assert_eq!(numeric(info.field(0, "fs").unwrap()).1, [2048.0]);
    let rec = record_from_mat(
        &f,
        &crate::import::RecordOptions {
            variable: Some("rec".into()),
            time_column: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(rec.names(), ["col2", "col3"]);
    assert!((rec.fs_hz() - 2048.0).abs() < 1e-9);
}

/// A fuzzer's find (session 7, the `mat` target): the dSPACE v7.3 test file with a struct
/// array's dimensions damaged so that their product overflows; it used to size the element
/// list from them before reading a reference and abort on the allocation. Now a named error.
#[test]
fn a_struct_array_with_overflowing_dimensions_is_an_error() {
    let bytes = data("fuzz_struct_dims_overflow.mat");
    match parse_mat(&bytes, p()) {
        Ok(f) => {
            let r = record_from_mat(&f, &crate::import::RecordOptions::default());
            assert!(r.is_err(), "{r:?}");
        }
        Err(e) => assert!(e.to_string().contains("t.mat"), "{e}"),
    }
}

/// The fuzzer's second find: a v7.3 file whose dataset is an HDF5 scalar (shape `[]`) read as
/// a MATLAB array without dimensions, which the writer wrote and the v5 reader refused. MATLAB
/// arrays have at least two dimensions: read as 1 x 1, written and read back.
#[test]
fn a_scalar_dataset_reads_as_one_by_one_and_writes_back() {
    let f = parse_mat(&data("fuzz_scalar_dataset.mat"), p()).unwrap();
    let bytes = mat_to_bytes(&f).unwrap();
    parse_mat(&bytes, p()).unwrap();
}
