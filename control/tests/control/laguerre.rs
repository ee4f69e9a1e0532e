//! Wang's Laguerre network against the reference (lagd) and eq. (15).

use crate::mpc_common::*;
use avc_control::laguerre::{Laguerre, LaguerreError};

#[test]
fn network_matches_wang_lagd() {
    let r = reference();
    let l = Laguerre::new(0.76, 5).unwrap();
    let l0 = vec(&r["laguerre"]["L0"]);
    let al = mat(&r["laguerre"]["Al"]);
    for i in 0..5 {
        assert!((l.l0()[i] - l0[i]).abs() < 1e-15);
        for j in 0..5 {
            assert!((l.al(i, j) - al[(i, j)]).abs() < 1e-15);
        }
    }
    let seq = l.sequence(20);
    let want = mat(&r["laguerre"]["L_0_to_19"]);
    for k in 0..20 {
        for i in 0..5 {
            assert!((seq[k][i] - want[(k, i)]).abs() < 1e-14, "k={k} i={i}");
        }
    }
}

#[test]
fn orthonormality_eq15() {
    for (a, n) in [(0.76, 5), (0.3, 8), (0.0, 3)] {
        let l = Laguerre::new(a, n).unwrap();
        let seq = l.sequence(2000);
        for i in 0..n {
            for j in 0..n {
                let s: f64 = seq.iter().map(|v| v[i] * v[j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-13, "a={a} ({i},{j}): {s}");
            }
        }
    }
}

#[test]
fn first_move_is_not_zero() {
    // eq. (13) as printed would give l_i(0) = 0; Wang's network does not.
    assert!(Laguerre::new(0.76, 1).unwrap().l0()[0] > 0.6);
}

#[test]
fn bad_parameters_are_named_errors() {
    assert_eq!(Laguerre::new(1.0, 3), Err(LaguerreError::BadPole(1.0)));
    assert_eq!(Laguerre::new(0.5, 0), Err(LaguerreError::NoTerms));
}
