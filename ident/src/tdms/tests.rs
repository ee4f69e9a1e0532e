use super::*;

fn data(name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/tdms")
        .join(name);
    std::fs::read(p).unwrap()
}

fn p() -> &'static Path {
    Path::new("t.tdms")
}

#[test]
fn paths_split_with_quotes() {
    assert_eq!(split_path("/"), Some(vec![]));
    assert_eq!(
        split_path("/'g'/'it''s'"),
        Some(vec!["g".to_string(), "it's".to_string()])
    );
    assert_eq!(split_path(""), None);
    assert_eq!(split_path("/g"), None);
    assert_eq!(split_path("/'g"), None);
}

#[test]
fn nptdms_file_in_two_segments_with_skipped_channels() {
    let f = parse_tdms(&data("rig.tdms"), p()).unwrap();
    let names: Vec<(&str, &str)> = f
        .channels
        .iter()
        .map(|c| (c.group.as_str(), c.name.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("Measurement", "shaker"),
            ("Measurement", "ldv"),
            ("Measurement", "acc"),
            ("Notes", "comment"),
            ("Notes", "stamp")
        ]
    );
    let rec = crate::record::read_record(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/rig/plant_record.csv"),
    )
    .unwrap();
    let shaker = f.channel(None, "shaker").unwrap();
    assert_eq!(shaker.values, rec.channel("shaker").unwrap()[..2048]);
    assert_eq!(shaker.unit(), Some("N"));
    assert_eq!(
        shaker.property("wf_increment"),
        Some(&Property::Number(1.0 / 2048.0))
    );
    let acc = f.channel(Some("Measurement"), "acc").unwrap();
    let acc32: Vec<f64> = rec.channel("acc").unwrap()[..2048]
        .iter()
        .map(|&v| v as f32 as f64)
        .collect();
    assert_eq!(acc.values, acc32);
    let stamp = f.channel(None, "stamp").unwrap();
    assert!(!stamp.is_numeric() && stamp.values.is_empty() && stamp.count == 2);
    assert_eq!(f.channel(None, "comment").unwrap().count, 2);
    let r = record_from_tdms(&f, &Default::default()).unwrap();
    assert_eq!(r.names(), ["shaker", "ldv", "acc"]);
    assert_eq!(r.fs_hz(), 2048.0);
    // `unit_string` is the channel's unit, and an FRF estimated from the record carries it.
    let labels: Vec<&str> = r
        .units()
        .iter()
        .map(|u| u.as_ref().unwrap().label())
        .collect();
    assert_eq!(labels, ["N", "m/s", "m/s^2"]);
    let config = crate::spectral::WelchConfig {
        nperseg: 256,
        overlap: crate::spectral::Overlap::Fraction(0.5),
        window: crate::window::Window::Hann,
        detrend: crate::spectral::Detrend::Constant,
    };
    let est = crate::spectral::estimate_frf(
        &r,
        &["shaker"],
        &["ldv", "acc"],
        &config,
        crate::spectral::Estimator::H1,
        crate::band::Band::ALL,
    )
    .unwrap();
    assert_eq!(est.frf.pair_unit(1, 0).as_deref(), Some("m/s^2 / N"));
}

#[test]
fn big_endian_interleaved_and_incremental_segments() {
    let f = parse_tdms(&data("crafted_be.tdms"), p()).unwrap();
    let v = |n: &str| f.channel(Some("g"), n).unwrap().values.clone();
    assert_eq!(
        v("a"),
        [1.0, -2.0, 3.0, -4.0, -1.0, 2.0, -3.0, 4.0, 10.0, -20.0, 30.0, -40.0]
    );
    assert_eq!(
        v("b"),
        [0.5, 1.5, -2.5, 1e-3, 1.0, 3.0, -5.0, 2e-3, 1.5, 4.5, -7.5, 3e-3]
    );
    assert_eq!(v("c"), [7.0, 8.0, 9.0, 250.0]);
    assert_eq!(f.channel(None, "b").unwrap().unit(), Some("m/s"));
    // Channels of different lengths make no record.
    let e = record_from_tdms(&f, &Default::default()).unwrap_err();
    assert!(e.contains("samples"), "{e}");
}

#[test]
fn groups_sharing_a_channel_name() {
    let f = parse_tdms(&data("two_groups.tdms"), p()).unwrap();
    assert!(f.channel(None, "x").is_none(), "ambiguous");
    assert_eq!(f.channel(Some("B"), "x").unwrap().values.len(), 256);
    let r = record_from_tdms(&f, &Default::default()).unwrap();
    assert_eq!(r.names(), ["A_x", "y", "B_x"]);
    assert!((r.fs_hz() - 1000.0).abs() < 1e-9);
    let only_b = crate::import::RecordOptions {
        variable: Some("B".into()),
        ..Default::default()
    };
    assert_eq!(record_from_tdms(&f, &only_b).unwrap().names(), ["x"]);
}

#[test]
fn malformed_files_are_refused_never_read_out_of_bounds() {
    let good = data("crafted_be.tdms");
    assert!(matches!(
        parse_tdms(b"TDSh", p()),
        Err(TdmsError::NotTdms { .. })
    ));
    assert!(matches!(
        parse_tdms(b"PK\x03\x04", p()),
        Err(TdmsError::NotTdms { .. })
    ));
    // Every truncation is refused or reads a prefix: never a panic.
    for n in 0..good.len() {
        let _ = parse_tdms(&good[..n], p());
    }
    // Every single-byte corruption likewise.
    for k in 0..good.len() {
        let mut b = good.clone();
        b[k] ^= 0xA5;
        let _ = parse_tdms(&b, p());
    }
    let mut bad_version = good.clone();
    bad_version[8..12].copy_from_slice(&[0, 0, 0, 1]);
    let e = parse_tdms(&bad_version, p()).unwrap_err().to_string();
    assert!(e.contains("version"), "{e}");
    let mut daqmx = good.clone();
    daqmx[4] |= 1 << 7;
    let e = parse_tdms(&daqmx, p()).unwrap_err().to_string();
    assert!(e.contains("DAQmx"), "{e}");
}
