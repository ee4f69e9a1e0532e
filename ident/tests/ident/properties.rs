//! Property tests of numerical invariants: the Tustin c2d/d2c round trip and the frequency
//! response of a modal sum.

use avc_ident::discretize::{c2d, d2c_tustin, Method};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;
use num_complex::Complex64;
use proptest::prelude::*;
use std::f64::consts::PI;

/// A lightly damped mode: natural frequency (Hz), damping ratio, residue.
fn mode() -> impl Strategy<Value = (f64, f64, f64)> {
    (1.0..200.0f64, 0.001..0.2f64, -5.0..5.0f64)
}

/// The modal sum `sum_k r_k / (s^2 + 2 zeta_k w_k s + w_k^2)` as a state-space model:
/// block-diagonal A of companion blocks, B = e_2 per block, C = (r_k, 0) per block.
fn modal_sum(modes: &[(f64, f64, f64)], d: f64) -> StateSpace {
    let n = 2 * modes.len();
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    let mut c = Mat::<f64>::zeros(1, n);
    for (k, &(f, zeta, r)) in modes.iter().enumerate() {
        let w = 2.0 * PI * f;
        a[(2 * k, 2 * k + 1)] = 1.0;
        a[(2 * k + 1, 2 * k)] = -w * w;
        a[(2 * k + 1, 2 * k + 1)] = -2.0 * zeta * w;
        b[(2 * k + 1, 0)] = 1.0;
        c[(0, 2 * k)] = r;
    }
    let dm = Mat::from_fn(1, 1, |_, _| d);
    StateSpace::with_default_names(Domain::Continuous, a, b, c, dm).unwrap()
}

/// The analytic modal sum at `f_hz`, and the sum of the magnitudes of its terms (the scale of
/// the rounding errors when terms cancel).
fn modal_sum_response(modes: &[(f64, f64, f64)], d: f64, f_hz: f64) -> (Complex64, f64) {
    let s = Complex64::new(0.0, 2.0 * PI * f_hz);
    let terms: Vec<Complex64> = modes
        .iter()
        .map(|&(f, zeta, r)| {
            let w = 2.0 * PI * f;
            r / (s * s + 2.0 * zeta * w * s + w * w)
        })
        .collect();
    let scale = terms.iter().map(|t| t.norm()).sum::<f64>() + d.abs();
    (terms.iter().sum::<Complex64>() + d, scale)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// `freqresp` of the block-diagonal realisation equals the analytic modal sum.
    #[test]
    fn frf_of_a_modal_sum(modes in prop::collection::vec(mode(), 1..6),
                          d in -1.0..1.0f64,
                          freqs in prop::collection::vec(0.1..400.0f64, 1..8)) {
        let sys = modal_sum(&modes, d);
        let g = sys.freqresp(&freqs).unwrap();
        for (gk, &f) in g.iter().zip(&freqs) {
            let (want, scale) = modal_sum_response(&modes, d, f);
            prop_assert!((gk[(0, 0)] - want).norm() <= 1e-9 * scale,
                "f = {f}: {} vs {want}", gk[(0, 0)]);
        }
    }

    /// `d2c_tustin(c2d(G, ts, Tustin))` has the frequency response of `G`.
    #[test]
    fn tustin_round_trip(modes in prop::collection::vec(mode(), 1..5),
                         d in -1.0..1.0f64,
                         ts in 1e-4..1e-3f64) {
        let sys = modal_sum(&modes, d);
        let back = d2c_tustin(&c2d(&sys, ts, Method::Tustin).unwrap()).unwrap();
        prop_assert_eq!(back.domain(), Domain::Continuous);
        let freqs: Vec<f64> = modes.iter().flat_map(|m| [m.0 * 0.9, m.0, m.0 * 1.1]).collect();
        let g0 = sys.freqresp(&freqs).unwrap();
        let g1 = back.freqresp(&freqs).unwrap();
        for ((a, b), f) in g0.iter().zip(&g1).zip(&freqs) {
            let e = (a[(0, 0)] - b[(0, 0)]).norm() / a[(0, 0)].norm().max(1e-12);
            prop_assert!(e <= 1e-6, "f = {f}: relative error {e}");
        }
    }
}
