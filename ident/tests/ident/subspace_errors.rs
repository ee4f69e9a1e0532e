//! Bad input to the subspace identification: each case is a named error, never a panic.

use avc_ident::subspace::{
    identify_continuous, identify_discrete, identify_equidistant, ContinuousOptions, Feedthrough,
    FrfData, Options, Order, Stability, SubspaceError,
};
use faer::Mat;
use num_complex::Complex64;

/// A 1 x 1 FRF of a lightly damped mode on `n` lines from 1 Hz.
fn frf(n: usize) -> (Vec<f64>, Vec<Mat<Complex64>>) {
    let f: Vec<f64> = (1..=n).map(|k| k as f64).collect();
    let g = f
        .iter()
        .map(|&f| {
            let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
            let w = 2.0 * std::f64::consts::PI * 10.0;
            Mat::from_fn(1, 1, |_, _| 1.0 / (s * s + 0.02 * w * s + w * w))
        })
        .collect();
    (f, g)
}

fn opts(order: Order, q: Option<usize>) -> ContinuousOptions {
    ContinuousOptions {
        common: Options {
            order,
            q,
            feedthrough: Feedthrough::Zero,
            stability: Stability::Reflect,
        },
        alpha: None,
    }
}

fn run(f: &[f64], g: &[Mat<Complex64>], o: &ContinuousOptions) -> SubspaceError {
    let data = FrfData {
        freqs_hz: f,
        g,
        weights: None,
    };
    identify_continuous(&data, o).unwrap_err()
}

#[test]
fn good_data_identifies() {
    let (f, g) = frf(40);
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_continuous(&data, &opts(Order::Fixed(2), None)).unwrap();
    let m = id.model.modes().unwrap();
    assert!((m[0].freq_hz - 10.0).abs() < 1e-8 && (m[0].zeta - 0.01).abs() < 1e-8);
    let auto = identify_continuous(&data, &opts(Order::Auto { rel_tol: 0.1 }, Some(8))).unwrap();
    assert_eq!(auto.order, 2);
}

#[test]
fn too_few_frequencies() {
    let (f, g) = frf(4);
    let e = run(&f, &g, &opts(Order::Fixed(2), None));
    assert!(
        matches!(
            e,
            SubspaceError::TooFewFrequencies {
                lines: 4,
                needed: 8,
                order: 2,
                q: 8
            }
        ),
        "{e}"
    );
}

#[test]
fn non_increasing_frequencies() {
    let (mut f, g) = frf(40);
    f[7] = f[6];
    let e = run(&f, &g, &opts(Order::Fixed(2), None));
    assert!(
        matches!(e, SubspaceError::NonIncreasingFrequencies { line: 7, .. }),
        "{e}"
    );
}

#[test]
fn order_zero_and_too_high() {
    let (f, g) = frf(40);
    assert_eq!(
        run(&f, &g, &opts(Order::Fixed(0), None)),
        SubspaceError::ZeroOrder
    );
    let e = run(&f, &g, &opts(Order::Fixed(8), Some(8)));
    assert!(
        matches!(e, SubspaceError::OrderTooHigh { order: 8, .. }),
        "{e}"
    );
    // Exact 2-state data do not support 6 states.
    let e = run(&f, &g, &opts(Order::Fixed(6), Some(10)));
    assert!(
        matches!(e, SubspaceError::OrderTooHigh { order: 6, .. }),
        "{e}"
    );
}

#[test]
fn nan_in_frf() {
    let (f, mut g) = frf(40);
    g[5][(0, 0)] = Complex64::new(f64::NAN, 0.0);
    let e = run(&f, &g, &opts(Order::Fixed(2), None));
    assert!(
        matches!(
            e,
            SubspaceError::NonFiniteFrf {
                line: 5,
                output: 1,
                input: 1,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn missing_channel() {
    let (f, mut g) = frf(40);
    g[3] = Mat::zeros(1, 2);
    let e = run(&f, &g, &opts(Order::Fixed(2), None));
    assert!(
        matches!(e, SubspaceError::ChannelMismatch { line: 3, .. }),
        "{e}"
    );
    let e = run(&f, &g[..39], &opts(Order::Fixed(2), None));
    assert!(matches!(e, SubspaceError::LengthMismatch { .. }), "{e}");
}

#[test]
fn bad_weights_and_settings() {
    let (f, g) = frf(40);
    let mut w = vec![1.0; 40];
    w[2] = -1.0;
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: Some(&w),
    };
    let e = identify_continuous(&data, &opts(Order::Fixed(2), None)).unwrap_err();
    assert!(matches!(e, SubspaceError::BadWeight { line: 2, .. }), "{e}");
    let mut o = opts(Order::Fixed(2), None);
    o.alpha = Some(-1.0);
    assert!(matches!(
        run(&f, &g, &o),
        SubspaceError::BadSetting { name: "alpha", .. }
    ));
    // Discrete: 40 Hz is above Nyquist at ts = 0.0125 s; and the equidistant check.
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let e = identify_discrete(&data, 0.0125, &o.common).unwrap_err();
    assert!(matches!(e, SubspaceError::BadFrequency { .. }), "{e}");
    let e = identify_equidistant(&data, 1.0 / 80.0, None, &o.common).unwrap_err();
    assert!(
        matches!(e, SubspaceError::NotEquidistant { line: 0, .. }),
        "{e}"
    );
}
