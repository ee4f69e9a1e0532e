//! Seeded mutation smoke test of every reader (a quick, always-run complement to the cargo-fuzz
//! targets in `fuzz/`): real and generated files with bytes flipped, cut, duplicated or
//! inserted must give a value or an error, never a panic.

use avc_ident::import::RecordOptions;
use avc_ident::{frf, mat, model_io, record, uff};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

fn data(rel: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(rel),
    )
    .unwrap()
}

/// One random edit of `src`.
fn mutate(src: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut v = src.to_vec();
    let edits = rng.random_range(1..6);
    for _ in 0..edits {
        if v.is_empty() {
            v.push(rng.random());
            continue;
        }
        let at = rng.random_range(0..v.len());
        match rng.random_range(0..5) {
            0 => v[at] = rng.random(),
            1 => v.truncate(at),
            2 => v.insert(at, rng.random()),
            3 => {
                let end = (at + rng.random_range(1..64)).min(v.len());
                let chunk = v[at..end].to_vec();
                v.splice(at..at, chunk);
            }
            _ => {
                // Digits are where sizes live: replace one by another digit.
                if let Some(p) = v[at..].iter().position(u8::is_ascii_digit) {
                    v[at + p] = b'0' + rng.random_range(0..10);
                }
            }
        }
    }
    v
}

fn each_mutation(src: &[u8], seed: u64, n: usize, mut f: impl FnMut(&[u8])) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..n {
        f(&mutate(src, &mut rng));
    }
}

#[test]
fn uff_reader_survives_mutations() {
    let p = Path::new("m.uff");
    for (k, file) in ["uff/sample_dataset58_psd.uff", "uff/mpstd_trimmed.uff"]
        .iter()
        .enumerate()
    {
        let src = data(file);
        each_mutation(&src, k as u64, 300, |b| {
            if let Ok(f) = uff::parse_uff(b, p) {
                let _ = uff::frf_from_records(&f.records);
                let _ = uff::record_from_records(&f.records);
            }
        });
    }
}

#[test]
fn mat_reader_survives_mutations() {
    let p = Path::new("m.mat");
    let opts = RecordOptions {
        fs_hz: Some(100.0),
        ..RecordOptions::default()
    };
    for (k, file) in ["mat/dspace_run.mat", "mat/mixed_v5.mat"]
        .iter()
        .enumerate()
    {
        let src = data(file);
        each_mutation(&src, 10 + k as u64, 1000, |b| {
            if let Ok(f) = mat::parse_mat(b, p) {
                let _ = mat::record_from_mat(&f, &opts);
            }
        });
    }
}

#[test]
fn csv_and_json_readers_survive_mutations() {
    let p = Path::new("m.csv");
    let frf_csv = b"# units: m/s/V\nfreq_hz,y/u.re,y/u.im,y/u.coh\n0,1,2,0.5\n1.5,-3e-4,4,NaN\n3,1e300,-0,1.01\n";
    let rec_csv = b"# fs_hz=4\ntime_s,a,b\n0,1,2\n0.25,3,4\n0.5,5,6\n";
    let model = br#"{"domain":"discrete","ts":0.001,"a":[[0.5,0.1],[0,0.2]],"b":[[1],[0]],"c":[[1,0]],"d":[[0]],"inputs":["u"],"outputs":["y"]}"#;
    each_mutation(frf_csv, 20, 2000, |b| {
        if let Ok(t) = std::str::from_utf8(b) {
            let _ = frf::parse_frf(t, p);
        }
    });
    each_mutation(rec_csv, 21, 2000, |b| {
        if let Ok(t) = std::str::from_utf8(b) {
            let _ = record::parse_record(t, p);
        }
    });
    each_mutation(model, 22, 2000, |b| {
        if let Ok(t) = std::str::from_utf8(b) {
            let _ = model_io::parse_model(t, p);
        }
    });
}
