use super::*;
use num_complex::Complex64;

fn p() -> &'static Path {
    Path::new("t.uff")
}

fn frf_record(precision: Precision, abscissa: Abscissa, n: usize) -> Record58 {
    Record58 {
        id_lines: [
            "FRF".into(),
            "NONE".into(),
            "13-Dec-26 06:00:00".into(),
            "NONE".into(),
            "NONE".into(),
        ],
        function: FunctionType::Frf,
        function_id: 1,
        version: 0,
        load_case: 0,
        response: Dof {
            entity: "ldv".into(),
            node: 3,
            direction: 3,
        },
        reference: Dof {
            entity: "piezo1".into(),
            node: 1,
            direction: 0,
        },
        precision,
        abscissa,
        z_value: 0.0,
        axes: [
            AxisInfo {
                data_type: 18,
                label: "Frequency".into(),
                units: "Hz".into(),
                ..Default::default()
            },
            AxisInfo {
                data_type: 11,
                label: "Velocity".into(),
                units: "m/s".into(),
                ..Default::default()
            },
            AxisInfo {
                data_type: 0,
                label: "Voltage".into(),
                units: "V".into(),
                ..Default::default()
            },
            AxisInfo::default(),
        ],
        ordinate: Ordinate::Complex(
            (0..n)
                .map(|k| Complex64::new((k as f64 * 0.37).sin() * 1e-3, -(k as f64).sqrt()))
                .collect(),
        ),
    }
}

fn max_rel_err(a: &Ordinate, b: &Ordinate) -> f64 {
    match (a, b) {
        (Ordinate::Complex(a), Ordinate::Complex(b)) => a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm() / x.norm().max(1e-300))
            .fold(0.0, f64::max),
        (Ordinate::Real(a), Ordinate::Real(b)) => a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() / x.abs().max(1e-300))
            .fold(0.0, f64::max),
        _ => f64::INFINITY,
    }
}

#[test]
fn round_trips_every_form_to_its_written_precision() {
    let even = Abscissa::Even {
        start: 0.0,
        step: 0.25,
    };
    let uneven = Abscissa::Uneven((0..7).map(|k| 1.5 * (k as f64 + 1.0).powi(2)).collect());
    for precision in [Precision::Single, Precision::Double] {
        for abscissa in [even.clone(), uneven.clone()] {
            for complex in [true, false] {
                let mut r = frf_record(precision, abscissa.clone(), 7);
                if !complex {
                    r.function = FunctionType::Time;
                    r.ordinate = Ordinate::Real(
                        (0..7).map(|k| -(k as f64 + 0.5) * 1.234567891e-4).collect(),
                    );
                }
                for enc in [Encoding::Ascii, Encoding::Binary] {
                    let bytes = uff_bytes(std::slice::from_ref(&r), enc).unwrap();
                    let back = parse_uff(&bytes, p()).unwrap();
                    let b = &back.records[0];
                    let tol = match (enc, precision) {
                        (Encoding::Binary, Precision::Double) => 0.0,
                        (Encoding::Binary, Precision::Single) => 6e-8,
                        (Encoding::Ascii, Precision::Single) => 5e-6,
                        (Encoding::Ascii, Precision::Double) => 5e-13,
                    };
                    let e = max_rel_err(&r.ordinate, &b.ordinate);
                    assert!(e <= tol, "{precision:?} {enc:?} complex={complex}: {e}");
                    assert_eq!(b.abscissa_values().len(), 7);
                    for (x, y) in r.abscissa_values().iter().zip(b.abscissa_values()) {
                        assert!((x - y).abs() <= 5e-6 * x.abs(), "{x} {y}");
                    }
                    assert_eq!(b.response, r.response);
                    assert_eq!(b.reference, r.reference);
                    assert_eq!(b.axes, r.axes);
                    assert_eq!(b.function, r.function);
                    assert_eq!(b.precision, precision);
                }
            }
        }
    }
}

#[test]
fn skips_other_datasets_and_tolerates_glued_fields_and_d_exponents() {
    let r = frf_record(
        Precision::Single,
        Abscissa::Even {
            start: 0.0,
            step: 1.0,
        },
        2,
    );
    let body = String::from_utf8(uff_bytes(&[r], Encoding::Ascii).unwrap()).unwrap();
    let mut lines: Vec<&str> = body.lines().collect();
    let n = lines.len();
    lines[n - 2] = " 1.0D-03-2.5E+00-3.0E+00 4.0E+00";
    let mut text = String::from("    -1\n   151\nmodel\n    -1\n    -1\n   164\n    1SI\n    -1\n");
    text.push_str(&lines.join("\r\n"));
    let f = parse_uff(text.as_bytes(), p()).unwrap();
    assert_eq!(
        f.skipped
            .iter()
            .map(|s| s.dataset.as_str())
            .collect::<Vec<_>>(),
        ["151", "164"]
    );
    let Ordinate::Complex(v) = &f.records[0].ordinate else {
        panic!("complex expected")
    };
    assert_eq!(v[0], Complex64::new(1e-3, -2.5));
    assert_eq!(v[1], Complex64::new(-3.0, 4.0));
}

#[test]
fn binary_quirks_crlf_before_closing_and_wrong_byte_count() {
    let r = frf_record(
        Precision::Double,
        Abscissa::Even {
            start: 0.0,
            step: 1.0,
        },
        3,
    );
    let clean = uff_bytes(std::slice::from_ref(&r), Encoding::Binary).unwrap();
    let split = clean.len() - "    -1\n".len();
    let mut crlf = clean[..split].to_vec();
    crlf.extend_from_slice(b"\r\n    -1\r\n");
    assert_eq!(parse_uff(&crlf, p()).unwrap().records[0], r);
    // A byte count larger than the data, padding after the data: count and type win.
    let text = String::from_utf8_lossy(&clean[..120]).to_string();
    let declared = text.replace("          48", "          56");
    assert_ne!(declared, text);
    let mut padded = declared.as_bytes().to_vec();
    padded.extend_from_slice(&clean[120..split]);
    padded.extend_from_slice(&[0u8; 8]);
    padded.extend_from_slice(b"    -1\n");
    assert_eq!(parse_uff(&padded, p()).unwrap().records[0], r);
    // A byte count smaller than the data: count and type win again.
    let mut short = text.replace("          48", "          40").into_bytes();
    short.extend_from_slice(&clean[120..]);
    assert_eq!(parse_uff(&short, p()).unwrap().records[0], r);
    // Junk where the closing -1 should be: refused with the byte offset.
    let mut junk = clean[..split].to_vec();
    junk.extend_from_slice(b"xx    -1\n");
    let e = parse_uff(&junk, p()).unwrap_err().to_string();
    assert!(e.contains("no closing `-1`") && e.contains("byte"), "{e}");
}

#[test]
fn refuses_bad_headers_and_impossible_sizes() {
    let r = frf_record(
        Precision::Single,
        Abscissa::Even {
            start: 0.0,
            step: 1.0,
        },
        3,
    );
    let good = String::from_utf8(uff_bytes(&[r], Encoding::Ascii).unwrap()).unwrap();
    let cases = [
        (
            "         5         3",
            "         7         3",
            "ordinate data type",
        ),
        ("         5         3", "         5 999999999", "truncated"),
        ("         5         3", "         5        -3", "negative"),
        (
            "         5         3         1",
            "         5         3         7",
            "abscissa spacing",
        ),
        ("  1.00000E+00", "  0.00000E+00", "positive increment"),
        ("    4         1", "    x         1", "function type"),
    ];
    for (from, to, expect) in cases {
        let bad = good.replacen(from, to, 1);
        assert_ne!(bad, good, "{from}");
        let e = parse_uff(bad.as_bytes(), p()).unwrap_err().to_string();
        assert!(
            e.contains(expect) && e.starts_with("t.uff"),
            "{expect}: {e}"
        );
    }
    let e = parse_uff(b"    -1\n   151\n x\n    -1\n", p()).unwrap_err();
    assert!(matches!(e, UffError::NoFunctions { .. }), "{e}");
    let e = parse_uff(&good.as_bytes()[..good.len() - 20], p()).unwrap_err();
    assert!(e.to_string().contains("closing `-1`"), "{e}");
}

#[test]
fn writer_refuses_what_uff58_cannot_hold() {
    let mut r = frf_record(Precision::Single, Abscissa::Uneven(vec![1.0]), 2);
    assert!(uff_bytes(std::slice::from_ref(&r), Encoding::Binary).is_err());
    r.response.entity = "eleven_char".into();
    r.abscissa = Abscissa::Uneven(vec![1.0, 2.0]);
    let e = uff_bytes(&[r], Encoding::Ascii).unwrap_err();
    assert!(e.to_string().contains("longer than 10"), "{e}");
}
