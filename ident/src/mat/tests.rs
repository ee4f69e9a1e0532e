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
    let e = parse_mat(&h5, p()).unwrap_err();
    assert!(matches!(e, MatError::V73 { .. }), "{e}");
    assert!(e.to_string().contains("-v7"));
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
