use super::*;
use crate::test_filters::{resonance, Filter};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// One period of a random-phase multisine with unit amplitude on the lines `lines` (DFT bins of an
/// `n`-sample period), the phase of input `i` in block `b` turned by `2 pi i b / blocks`.
fn multisine(
    n: usize,
    lines: &[usize],
    phases: &[f64],
    i: usize,
    b: usize,
    blocks: usize,
) -> Vec<f64> {
    let turn = 2.0 * std::f64::consts::PI * (i * b) as f64 / blocks as f64;
    (0..n)
        .map(|t| {
            lines
                .iter()
                .zip(phases)
                .map(|(&k, &ph)| {
                    (2.0 * std::f64::consts::PI * (k * t) as f64 / n as f64 + ph + turn).cos()
                })
                .sum()
        })
        .collect()
}

/// `blocks` blocks of `periods` periods; input i's period in block b is the multisine turned by
/// `2 pi i b / blocks`; `y = sum_i G_i u_i + noise`, run from rest (the first period of every
/// block holds a transient).
fn record(
    filters: &[Filter],
    n: usize,
    lines: &[usize],
    blocks: usize,
    periods: usize,
    noise: f64,
    seed: u64,
) -> TimeRecord {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = filters.len();
    let phases: Vec<Vec<f64>> = (0..m)
        .map(|_| {
            lines
                .iter()
                .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
                .collect()
        })
        .collect();
    let inputs: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            (0..blocks)
                .flat_map(|b| multisine(n, lines, &phases[i], i, b, blocks).repeat(periods))
                .collect()
        })
        .collect();
    let len = n * blocks * periods;
    let mut y = vec![0.0; len];
    for (f, u) in filters.iter().zip(&inputs) {
        y.iter_mut().zip(f.run(u)).for_each(|(a, b)| *a += b);
    }
    y.iter_mut()
        .for_each(|v| *v += noise * rng.sample::<f64, _>(StandardNormal));
    let mut names: Vec<String> = (0..m).map(|i| format!("u{}", i + 1)).collect();
    names.push("y".into());
    let mut data = inputs;
    data.push(y);
    TimeRecord::new(1.0, 0.0, names, data).unwrap()
}

fn filters() -> Vec<Filter> {
    vec![resonance(0.05, 0.9, 0.1), resonance(0.12, 0.85, 0.2)]
}

const N: usize = 256;

#[test]
fn noise_free_mimo_multisine_gives_the_exact_frf() {
    let g = filters();
    let lines: Vec<usize> = (1..100).collect();
    let rec = record(&g, N, &lines, 2, 4, 0.0, 1);
    let c = PeriodicConfig {
        period: N,
        blocks: 2,
        transient_periods: 1,
    };
    let e = estimate_frf_periodic(&rec, &["u1", "u2"], &["y"], &c, Band::ALL).unwrap();
    assert_eq!(e.frf.nfreqs(), 99);
    assert_eq!((e.periods, e.blocks, e.df_hz), (3, 2, 1.0 / N as f64));
    // Lines 100..=128 of the band are not excited.
    assert_eq!(e.unexcited_lines, 29);
    for (k, &f) in e.frf.freqs_hz().iter().enumerate() {
        for (j, gj) in g.iter().enumerate() {
            let exact = gj.g(f);
            let err = (e.frf.h()[k][(0, j)] - exact).norm() / exact.norm();
            assert!(err < 1e-9, "line {k} input {j}: relative error {err:.2e}");
        }
    }
    // Noise-free: the period spread is round-off.
    assert!(e.relative_noise[0].iter().all(|&v| v < 1e-10));
}

#[test]
fn without_the_transient_period_the_first_period_biases_the_estimate() {
    let g = filters();
    let lines: Vec<usize> = (1..100).collect();
    let rec = record(&g, N, &lines, 2, 4, 0.0, 1);
    let keep = |t| PeriodicConfig {
        period: N,
        blocks: 2,
        transient_periods: t,
    };
    let worst = |t| {
        let e = estimate_frf_periodic(&rec, &["u1", "u2"], &["y"], &keep(t), Band::ALL).unwrap();
        e.frf
            .freqs_hz()
            .iter()
            .enumerate()
            .map(|(k, &f)| (e.frf.h()[k][(0, 0)] - g[0].g(f)).norm() / g[0].g(f).norm())
            .fold(0.0, f64::max)
    };
    assert!(worst(0) > 1e-4, "{:.2e}", worst(0));
    assert!(worst(1) < 1e-9, "{:.2e}", worst(1));
}

#[test]
fn the_standard_deviation_matches_the_scatter_of_the_estimate() {
    let g = vec![resonance(0.05, 0.9, 0.1)];
    let lines: Vec<usize> = (1..=127).collect();
    let c = PeriodicConfig {
        period: N,
        blocks: 1,
        transient_periods: 1,
    };
    // Normalised squared errors |G^ - G|^2 / var over every line of 20 records: mean 1. The
    // variance itself is estimated from P - 1 = 7 degrees of freedom (complex), so the ratio
    // follows an F(2, 14) law with mean 14 / 12.
    let mut sum = 0.0;
    let mut count = 0;
    for seed in 0..20 {
        let rec = record(&g, N, &lines, 1, 9, 0.02, seed);
        let e = estimate_frf_periodic(&rec, &["u1"], &["y"], &c, Band::ALL).unwrap();
        let std = e.frf.std().unwrap();
        for (k, &f) in e.frf.freqs_hz().iter().enumerate() {
            let err = (e.frf.h()[k][(0, 0)] - g[0].g(f)).norm_sqr();
            sum += err / std[k][(0, 0)].powi(2);
            count += 1;
        }
    }
    let mean = sum / count as f64;
    assert!(
        (mean - 14.0 / 12.0).abs() < 0.1,
        "mean normalised error {mean:.3}"
    );
}

#[test]
fn an_odd_grid_keeps_the_excited_lines_of_the_band() {
    let g = vec![resonance(0.05, 0.9, 0.1)];
    let lines: Vec<usize> = (1..=127).step_by(2).collect();
    let rec = record(&g, N, &lines, 1, 3, 1e-4, 2);
    let c = PeriodicConfig {
        period: N,
        blocks: 1,
        transient_periods: 1,
    };
    let e = estimate_frf_periodic(
        &rec,
        &["u1"],
        &["y"],
        &c,
        Band::new(10.0 / N as f64, 0.25).unwrap(),
    )
    .unwrap();
    let kept: Vec<usize> = e
        .frf
        .freqs_hz()
        .iter()
        .map(|f| (f * N as f64).round() as usize)
        .collect();
    assert_eq!(kept, (11..=63).step_by(2).collect::<Vec<_>>());
    assert_eq!(e.unexcited_lines, 28);
}

#[test]
fn bad_layouts_are_named_errors() {
    let g = filters();
    let lines: Vec<usize> = (1..100).collect();
    let rec = record(&g, N, &lines, 2, 3, 0.0, 1);
    let run = |c: PeriodicConfig, ex: &[&str]| {
        estimate_frf_periodic(&rec, ex, &["y"], &c, Band::ALL).unwrap_err()
    };
    let c = |period, blocks, transient_periods| PeriodicConfig {
        period,
        blocks,
        transient_periods,
    };
    assert_eq!(run(c(1, 2, 1), &["u1"]), PeriodicError::BadPeriod(1));
    assert_eq!(
        run(c(N, 1, 1), &["u1", "u2"]),
        PeriodicError::TooFewBlocks {
            blocks: 1,
            inputs: 2
        }
    );
    assert_eq!(
        run(c(100, 2, 1), &["u1"]),
        PeriodicError::NotWholePeriods {
            len: 6 * N,
            period: 100,
            blocks: 2
        }
    );
    assert_eq!(
        run(c(N, 2, 2), &["u1"]),
        PeriodicError::TooFewPeriods {
            periods: 3,
            transient: 2
        }
    );
    // u1 twice: a record layout error, from the record.
    assert_eq!(
        run(c(N, 2, 1), &["u1", "u1"]),
        PeriodicError::Record(RecordError::DuplicatedChannel("u1".into()))
    );
    // Both blocks the same excitation: two inputs cannot be told apart.
    let same = record(&g, N, &lines, 1, 6, 0.0, 1);
    assert!(matches!(
        estimate_frf_periodic(&same, &["u1", "u2"], &["y"], &c(N, 2, 1), Band::ALL),
        Err(PeriodicError::Singular { .. })
    ));
    assert!(matches!(
        estimate_frf_periodic(
            &rec,
            &["u1"],
            &["y"],
            &c(N, 2, 1),
            Band::above(0.45).unwrap()
        ),
        Err(PeriodicError::NoExcitedLines { .. })
    ));
}
