//! The UFF reader on real instrument files (tests/data/uff, see its README).

use avc_ident::uff::{
    parse_uff, read_uff, record_from_records, record_to_records, uff_bytes, Abscissa, Encoding,
    FunctionType, Ordinate, Precision,
};
use avc_ident::units::UffCodes;
use std::path::Path;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/uff")
        .join(name)
}

fn real(o: &Ordinate) -> &[f64] {
    match o {
        Ordinate::Real(v) => v,
        Ordinate::Complex(_) => panic!("real ordinate expected"),
    }
}

#[test]
fn ascii_and_binary_copies_of_the_microphone_record_agree() {
    let a = read_uff(&data("Sample_UFF58_ascii.uff")).unwrap();
    let b = read_uff(&data("Sample_UFF58b_bin.uff")).unwrap();
    assert_eq!((a.records.len(), b.records.len()), (1, 1));
    let (ra, rb) = (&a.records[0], &b.records[0]);
    for r in [ra, rb] {
        assert_eq!(r.len(), 79292);
        assert_eq!(r.function, FunctionType::Time);
        assert_eq!(r.response.channel_name(), "Mic 01");
        assert_eq!(r.precision, Precision::Single);
        assert_eq!(
            r.abscissa,
            Abscissa::Even {
                start: 0.0,
                step: 1.52588e-5
            }
        );
        assert_eq!(
            (r.axes[1].label.as_str(), r.axes[1].units.as_str()),
            ("Pressure", "Pa")
        );
        assert_eq!(r.id_lines[2], "18-Apr-16 13:49:58");
    }
    let max_diff = real(&ra.ordinate)
        .iter()
        .zip(real(&rb.ordinate))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(max_diff < 5e-7, "ASCII vs binary: {max_diff}");
    assert_eq!(real(&ra.ordinate)[0], -1.47553e-2);
}

#[test]
fn psd_with_explicit_abscissa() {
    let f = read_uff(&data("sample_dataset58_psd.uff")).unwrap();
    let r = &f.records[0];
    assert_eq!(r.function, FunctionType::Psd);
    assert_eq!(r.len(), 3201);
    let x = r.abscissa_values();
    assert!(matches!(r.abscissa, Abscissa::Uneven(_)));
    assert_eq!((x[0], x[1], x[3200]), (0.0, 1.0, 3200.0));
    assert!(x.windows(2).all(|w| (w[1] - w[0] - 1.0).abs() < 1e-9));
    assert_eq!(r.response.channel_name(), "Pilot 1");
    // The Latin-1 superscript two of `g²/Hz` survives.
    assert_eq!(r.axes[1].units, "g\u{b2}/Hz");
    let Ordinate::Complex(v) = &r.ordinate else {
        panic!("complex PSD expected")
    };
    assert_eq!(v[1].re, 1.255863e-6);
}

#[test]
fn mpstd_four_binary_records_with_crlf_quirk() {
    let f = read_uff(&data("mpstd_trimmed.uff")).unwrap();
    assert_eq!(f.records.len(), 4);
    let names: Vec<String> = f
        .records
        .iter()
        .map(|r| r.response.channel_name())
        .collect();
    assert_eq!(names, ["1+Z", "2+Z", "3+Z", "1+Z"]);
    for r in &f.records {
        assert_eq!(r.len(), 2000);
        assert_eq!(
            r.abscissa,
            Abscissa::Even {
                start: 0.0,
                step: 3.125e-4
            }
        );
        assert_eq!(
            (r.response.node, r.response.direction),
            (r.response.node, 3)
        );
        assert_eq!(r.axes[1].units, "m/s2");
    }
    assert_eq!(real(&f.records[0].ordinate)[0], 0.080_148_34_f32 as f64);
}

#[test]
fn real_files_units_reach_the_record_and_are_written_back() {
    let f = read_uff(&data("mpstd_trimmed.uff")).unwrap();
    let r = record_from_records(&f.records).unwrap();
    for u in r.units() {
        let u = u.as_ref().expect("the accelerometers' unit");
        assert_eq!((u.label(), u.quantity()), ("m/s2", Some("Acceleration")));
        assert_eq!(
            u.codes(),
            UffCodes {
                data_type: 12,
                ..UffCodes::default()
            }
        );
    }
    // Written back: records 8-11 as the instrument wrote them, and the same record read again.
    let written = record_to_records(&r, Precision::Single);
    for (w, orig) in written.iter().zip(&f.records) {
        assert_eq!(w.axes[1], orig.axes[1]);
        assert_eq!((w.axes[0].data_type, w.axes[0].units.as_str()), (17, "s"));
    }
    for enc in [Encoding::Ascii, Encoding::Binary] {
        let bytes = uff_bytes(&written, enc).unwrap();
        let back = record_from_records(&parse_uff(&bytes, Path::new("b.uff")).unwrap().records);
        assert_eq!(back.unwrap().units(), r.units(), "{enc:?}");
    }
    let mic = read_uff(&data("Sample_UFF58_ascii.uff")).unwrap();
    let r = record_from_records(&mic.records).unwrap();
    let u = r.units()[0].as_ref().unwrap();
    assert_eq!(
        (u.label(), u.quantity(), u.codes().data_type),
        ("Pa", Some("Pressure"), 21)
    );
}
