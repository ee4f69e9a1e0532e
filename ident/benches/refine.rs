//! `--refine ml` on the rig plant (issue 15 target: under 1 s): the embedded
//! `datasets/rig/plant_frf.csv` (Hann H1, 2000 lines to 250 Hz, 3 inputs), the order-6 subspace
//! model with D = 0 as the start, unweighted Levenberg–Marquardt to convergence with the mode
//! standard deviations.
//!
//! Run: `cargo bench -p avc-ident --bench refine`.

use avc_ident::band::Band;
use avc_ident::frf::read_frf;
use avc_ident::refine::{refine, RefineOptions};
use avc_ident::subspace::{
    identify_continuous, ContinuousOptions, Feedthrough, FrfData, Options, Order, Stability,
};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../datasets/rig/plant_frf.csv");
    let frf = read_frf(std::path::Path::new(path))
        .expect("plant FRF")
        .band(Band::new(0.0, 250.0).unwrap())
        .expect("band");
    let data = FrfData {
        freqs_hz: frf.freqs_hz(),
        g: frf.h(),
        weights: None,
    };
    let id = identify_continuous(
        &data,
        &ContinuousOptions {
            common: Options {
                order: Order::Fixed(6),
                q: None,
                feedthrough: Feedthrough::Zero,
                stability: Stability::Reflect,
            },
            alpha: None,
        },
    )
    .expect("subspace model");
    let options = RefineOptions::default();
    let mut g = c.benchmark_group("refine");
    g.sample_size(10);
    g.bench_function("rig plant, order 6, 2000 lines x 3 inputs", |b| {
        b.iter(|| {
            refine(
                black_box(&id.model),
                frf.freqs_hz(),
                frf.h(),
                None,
                &options,
            )
            .expect("refine")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
