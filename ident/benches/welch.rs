//! Welch FRF at the paper's size: fs = 2048 Hz, nperseg = 16384, 66.67 % overlap (noverlap
//! 10923), 60 averages (338 583 samples), 1 excitation + 3 responses; H1, ordinary and multiple
//! coherence. The record is also written to `target/welch_bench_record.f64` (little-endian f64,
//! channel-major, 4 x 338 583) so that `benches/welch_scipy.py` times scipy on the same data.
//!
//! Run: `cargo bench -p avc-ident --bench welch`, then `python3 ident/benches/welch_scipy.py`.

use avc_ident::band::Band;
use avc_ident::record::TimeRecord;
use avc_ident::spectral::{estimate_frf, Detrend, Estimator, Overlap, WelchConfig};
use avc_ident::window::Window;
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

const FS: f64 = 2048.0;
const NPERSEG: usize = 16384;
const NOVERLAP: usize = 10923;
const AVERAGES: usize = 60;

/// Shaker force (white, seed 2026) and three responses: short FIR filters of it plus noise.
fn paper_record() -> TimeRecord {
    let n = NPERSEG + (AVERAGES - 1) * (NPERSEG - NOVERLAP);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let x: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let taps = [[0.5, 0.3, -0.2], [1.0, -0.9, 0.1], [0.05, 0.0, 0.7]];
    let mut data = vec![x.clone()];
    for t in taps {
        let y = (0..n)
            .map(|i| {
                let past = |d: usize| if i >= d { x[i - d] } else { 0.0 };
                t[0] * past(0)
                    + t[1] * past(1)
                    + t[2] * past(2)
                    + 0.01 * rng.random_range(-1.0..1.0)
            })
            .collect();
        data.push(y);
    }
    let names = ["shaker", "ldv", "acc1", "acc2"].map(String::from).to_vec();
    TimeRecord::new(FS, 0.0, names, data).expect("valid record")
}

fn bench(c: &mut Criterion) {
    let rec = paper_record();
    let bytes: Vec<u8> = rec
        .channels()
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../target/welch_bench_record.f64"
    );
    avc_ident::fsio::write_atomic(std::path::Path::new(path), &bytes).expect("bench data file");
    let config = WelchConfig {
        nperseg: NPERSEG,
        overlap: Overlap::Fraction(0.6667),
        window: Window::Hann,
        detrend: Detrend::Constant,
    };
    let est = estimate_frf(
        &rec,
        &["shaker"],
        &["ldv", "acc1", "acc2"],
        &config,
        Estimator::H1,
        Band::ALL,
    )
    .expect("estimate");
    assert_eq!(est.averages, AVERAGES);
    c.bench_function("welch_h1_coherence_1x3_nperseg16384_k60", |b| {
        b.iter(|| {
            estimate_frf(
                black_box(&rec),
                &["shaker"],
                &["ldv", "acc1", "acc2"],
                &config,
                Estimator::H1,
                Band::ALL,
            )
            .expect("estimate")
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
