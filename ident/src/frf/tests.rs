//! Unit tests of the FRF type and its CSV file.

use super::*;

fn p() -> &'static Path {
    Path::new("h.csv")
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn sample(coh: bool) -> Frf {
    let f = vec![0.0, 0.125, 0.25, 1.0];
    let h = f
        .iter()
        .map(|&x| {
            Mat::from_fn(2, 3, |i, j| {
                Complex64::new(x + i as f64 / 3.0, -(j as f64) * 1e-9 + 0.1)
            })
        })
        .collect();
    let c = coh.then(|| {
        f.iter()
            .map(|&x| Mat::from_fn(2, 3, |i, j| x * 0.5 + (i + j) as f64 * 0.1))
            .collect()
    });
    Frf::new(
        f,
        names(&["ldv", "acc"]),
        names(&["piezo1", "piezo2", "shaker"]),
        h,
        c,
    )
    .unwrap()
}

#[test]
fn round_trip_re_im_is_exact() {
    for coh in [false, true] {
        let a = sample(coh);
        let text = frf_to_csv(&a, &["units: m/s/V"]);
        assert!(text.starts_with("# units: m/s/V\nfreq_hz,ldv/piezo1.re,ldv/piezo1.im"));
        let b = parse_frf(&text, p()).unwrap();
        assert_eq!(a, b);
        assert_eq!(frf_to_csv(&b, &["units: m/s/V"]), text);
    }
}

#[test]
fn std_columns_round_trip_and_follow_select_and_band() {
    let a = sample(true);
    let sd = (0..a.nfreqs())
        .map(|k| {
            Mat::from_fn(2, 3, |i, j| {
                if k == 0 {
                    f64::INFINITY
                } else {
                    (i + j) as f64 * 0.01
                }
            })
        })
        .collect();
    let a = a.with_std(sd).unwrap();
    let text = frf_to_csv(&a, &[]);
    assert!(text.starts_with("freq_hz,ldv/piezo1.re,ldv/piezo1.im,ldv/piezo1.coh,ldv/piezo1.std"));
    let b = parse_frf(&text, p()).unwrap();
    assert_eq!(a, b);
    let s = a
        .select(&["shaker"], &["acc"])
        .unwrap()
        .band(Band::new(0.1, 1.0).unwrap())
        .unwrap();
    assert_eq!(s.std().unwrap()[0][(0, 0)], 0.03);
    // Old files (no .std) read as before.
    assert!(parse_frf(&frf_to_csv(&sample(false), &[]), p())
        .unwrap()
        .std()
        .is_none());
    let e = err("freq_hz,y/u.re,y/u.im,y/u.std\n1,1,1,-1\n");
    assert!(e.starts_with("h.csv:2:4:") && e.contains(">= 0"), "{e}");
    let e = err("freq_hz,y/u.re,y/u.im,y/u.std,y/v.re,y/v.im\n1,1,1,1,1,1\n");
    assert!(e.contains("y/v.std"), "{e}");
}

#[test]
fn reads_mag_phase_forms() {
    let text = "# x\nfreq_hz,y/u.mag_db,y/u.phase_deg,z/u.phase_deg,z/u.mag,y/u.coh,z/u.coh\n\
                1,20,90,-180,0.5,1.01,NaN\n2,0,0,0,2,0.5,0.5\n";
    let f = parse_frf(text, p()).unwrap();
    assert_eq!(f.outputs(), ["y", "z"]);
    let h = &f.h()[0];
    assert!((h[(0, 0)] - Complex64::new(0.0, 10.0)).norm() < 1e-14);
    assert!((h[(1, 0)] - Complex64::new(-0.5, 0.0)).norm() < 1e-14);
    let w = f.coherence_warnings();
    assert_eq!(w.len(), 2);
    assert_eq!((w[0].above_one, w[0].invalid), (1, 0));
    assert_eq!((w[1].above_one, w[1].invalid), (0, 1));
    assert!(w[0].to_string().contains("y/u"));
}

#[test]
fn select_and_band() {
    let a = sample(true);
    let s = a.select(&["shaker", "piezo1"], &["acc"]).unwrap();
    assert_eq!((s.noutputs(), s.ninputs()), (1, 2));
    assert_eq!(s.h()[1][(0, 0)], a.h()[1][(1, 2)]);
    assert_eq!(
        s.coherence().unwrap()[3][(0, 1)],
        a.coherence().unwrap()[3][(1, 0)]
    );
    assert!(matches!(
        a.select(&["nope"], &["acc"]),
        Err(FrfError::UnknownChannel { .. })
    ));
    let b = a.band(Band::new(0.1, 0.25).unwrap()).unwrap();
    assert_eq!(b.freqs_hz(), [0.125, 0.25]);
    assert_eq!(b.h()[0], a.h()[1]);
    assert!(matches!(
        a.band(Band::new(2.0, 3.0).unwrap()),
        Err(FrfError::EmptyBand { .. })
    ));
}

fn err(text: &str) -> String {
    parse_frf(text, p()).unwrap_err().to_string()
}

#[test]
fn bad_files_name_the_place() {
    let e = err("f,y/u.re,y/u.im\n1,1,1\n");
    assert!(e.starts_with("h.csv:1:1:"), "{e}");
    let e = err("freq_hz,y/u.re,y/u.im\n1,1,1\n1,1,1\n");
    assert!(
        e.starts_with("h.csv:3:1:") && e.contains("does not increase"),
        "{e}"
    );
    let e = err("freq_hz,y/u.re,y/u.im\n1,1,1\n2,NaN,1\n");
    assert!(e.starts_with("h.csv:3:2:"), "{e}");
    let e = err("freq_hz,y/u.re\n1,1\n");
    assert!(e.contains("exactly"), "{e}");
    let e = err("freq_hz,y/u.re,y/u.im,y/u.re\n1,1,1,1\n");
    assert!(
        e.starts_with("h.csv:1:4:") && e.contains("duplicated"),
        "{e}"
    );
    let e = err("freq_hz,y/u.re,y/u.im,y/v.re,z/v.im\n1,1,1,1,1\n");
    assert!(e.contains("missing") || e.contains("exactly"), "{e}");
    let e = err("freq_hz,yu.re,y/u.im\n1,1,1\n");
    assert!(e.starts_with("h.csv:1:2:"), "{e}");
    let e = err("freq_hz,y/u.real,y/u.im\n1,1,1\n");
    assert!(e.contains("unknown suffix"), "{e}");
    let e = err("freq_hz,y/u.re,y/u.im,y/v.re,y/v.im,y/u.coh\n1,1,1,1,1,1\n");
    assert!(e.contains("y/v.coh"), "{e}");
    let e = err("freq_hz,y y/u.re,y y/u.im\n1,1,1\n");
    assert!(e.contains("outputs"), "{e}");
    let e = err("freq_hz,y/u.re,y/u.im\n-1,1,1\n");
    assert!(e.starts_with("h.csv:2:1:") && e.contains("negative"), "{e}");
}

#[test]
fn units_round_trip_in_comments_and_old_files_have_none() {
    let old = parse_frf(
        "# units: m/s/V\nfreq_hz,ldv/piezo1.re,ldv/piezo1.im\n1,1,0\n",
        p(),
    )
    .unwrap();
    assert_eq!(
        (old.output_units(), old.input_units()),
        (&[None][..], &[None][..])
    );
    assert_eq!(old.pair_unit(0, 0), None);
    let unit = |s: &str| crate::units::Unit::new(s).unwrap();
    let a = sample(true)
        .with_units(vec![unit("m/s"), None], vec![unit("V"), None, unit("N")])
        .unwrap();
    let text = frf_to_csv(&a, &["made by a test"]);
    assert!(
        text.starts_with(
            "# made by a test\n# output_unit.ldv=m/s\n# input_unit.piezo1=V\n# input_unit.shaker=N\nfreq_hz,"
        ),
        "{text}"
    );
    let b = parse_frf(&text, p()).unwrap();
    assert_eq!(b, a);
    assert_eq!(b.pair_unit(0, 2).as_deref(), Some("m/s / N"));
    // Units follow select (by name) and band.
    let s = b
        .select(&["shaker", "piezo1"], &["ldv"])
        .unwrap()
        .band(crate::band::Band::new(0.1, 0.3).unwrap())
        .unwrap();
    assert_eq!(s.input_units(), [unit("N"), unit("V")]);
    assert_eq!(s.pair_unit(0, 0).as_deref(), Some("m/s / N"));
    let e = err("# input_unit.piezo9=V\nfreq_hz,ldv/piezo1.re,ldv/piezo1.im\n1,1,0\n");
    assert!(
        e.starts_with("h.csv:1:1:") && e.contains("no channel `piezo9`"),
        "{e}"
    );
    assert!(a.clone().with_units(vec![None], vec![]).is_err());
}
