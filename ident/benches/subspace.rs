//! Continuous-time subspace identification at the paper's sizes (same data and algorithm as
//! `benches/subspace_numpy.py`): the App. A plant, 2001 lines, 3 inputs, order 6 (q = 24), and
//! the 12-state S, 6401 lines, 1 input, order 12 (q = 48); D = 0, default alpha. Each case
//! twice: a fresh call (as numpy's) and with a [`Workspace`] reused across calls (as an order
//! scan or a design search would hold one).

use avc_ident::lti::{Domain, StateSpace};
use avc_ident::subspace::{
    identify_continuous, identify_continuous_in, ContinuousOptions, Feedthrough, FrfData, Options,
    Order, Stability, Workspace,
};
use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;
use serde_json::Value;

fn model(key: &str, b_key: &str) -> StateSpace {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/models.json");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mat = |k: &str| {
        let rows: Vec<Vec<f64>> = v[key][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    };
    let b = mat(b_key);
    let c = mat("C");
    let d = Mat::zeros(c.nrows(), b.ncols());
    StateSpace::with_default_names(Domain::Continuous, mat("A"), b, c, d).unwrap()
}

fn bench_case(cr: &mut Criterion, name: &str, sys: &StateSpace, fmax: f64, n: usize) {
    let lines = (fmax / 0.125).round() as usize + 1;
    let f: Vec<f64> = (0..lines).map(|k| 0.125 * k as f64).collect();
    let g = sys.freqresp(&f).unwrap();
    let opts = ContinuousOptions {
        common: Options {
            order: Order::Fixed(n),
            q: None,
            feedthrough: Feedthrough::Zero,
            stability: Stability::Reflect,
        },
        alpha: None,
    };
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    cr.bench_function(name, |b| {
        b.iter(|| identify_continuous(&data, &opts).unwrap())
    });
    let mut ws = Workspace::new();
    cr.bench_function(&format!("{name}, workspace reused"), |b| {
        b.iter(|| identify_continuous_in(&mut ws, &data, &opts).unwrap())
    });
}

fn benches(cr: &mut Criterion) {
    bench_case(
        cr,
        "identify_ct plant 2001 lines 3 inputs n6",
        &model("appendix_a_plant", "B_full_[B_H]"),
        250.0,
        6,
    );
    bench_case(
        cr,
        "identify_ct S 6401 lines 1 input n12",
        &model("appendix_a_S_synthetic", "B"),
        800.0,
        12,
    );
}

criterion_group!(subspace, benches);
criterion_main!(subspace);
