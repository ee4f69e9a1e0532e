//! LPM FRF at the paper's record size: 3 excitations (white, seed 2026), 1 response (short FIR
//! filters of each plus noise), 338 583 samples at 2048 Hz (60 Welch averages of the paper's plan),
//! every DFT line from DC to Nyquist (169 291 lines; the rig's 1-250 Hz band is a quarter of that),
//! degree 2, the default 17-line window. Target (issue 15): under 1 s.
//!
//! Run: `cargo bench -p avc-ident --bench lpm`.

use avc_ident::band::Band;
use avc_ident::lpm::{estimate_frf_lpm, LpmConfig};
use avc_ident::record::TimeRecord;
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

const N: usize = 16384 + 59 * 5461;

fn record() -> TimeRecord {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let mut white = || -> Vec<f64> { (0..N).map(|_| rng.random_range(-1.0..1.0)).collect() };
    let u = [white(), white(), white()];
    let noise = white();
    let taps = [[0.5, 0.3, -0.2], [1.0, -0.9, 0.1], [0.05, 0.0, 0.7]];
    let y = (0..N)
        .map(|t| {
            let mut v = 0.01 * noise[t];
            for (ui, ti) in u.iter().zip(&taps) {
                for (d, c) in ti.iter().enumerate() {
                    if t >= d {
                        v += c * ui[t - d];
                    }
                }
            }
            v
        })
        .collect();
    let names = ["piezo1", "piezo2", "shaker", "ldv"]
        .map(String::from)
        .to_vec();
    let [a, b, c] = u;
    TimeRecord::new(2048.0, 0.0, names, vec![a, b, c, y]).expect("valid record")
}

fn bench(c: &mut Criterion) {
    let rec = record();
    let config = LpmConfig::default();
    let mut g = c.benchmark_group("lpm");
    g.sample_size(10);
    g.bench_function("3 inputs, 338583 samples, all lines", |b| {
        b.iter(|| {
            estimate_frf_lpm(
                black_box(&rec),
                &["piezo1", "piezo2", "shaker"],
                &["ldv"],
                &config,
                Band::ALL,
            )
            .expect("lpm")
        })
    });
    g.bench_function("3 inputs, 338583 samples, 1-250 Hz", |b| {
        b.iter(|| {
            estimate_frf_lpm(
                black_box(&rec),
                &["piezo1", "piezo2", "shaker"],
                &["ldv"],
                &config,
                Band::new(1.0, 250.0).unwrap(),
            )
            .expect("lpm")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
