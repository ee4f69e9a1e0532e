//! Model order from the singular values of the subspace step.
//!
//! The gap rule picks the n with the largest log-gap `log(sigma_n / sigma_{n+1})`, restricted to
//! `sigma_{n+1} < rel_tol sigma_1` and to `sigma_n` above the numerical-rank floor (on exact data
//! the round-off tail has gaps of its own). Without the restriction one dominant mode wins: on noisy MIMO
//! data the largest gap is often right after its two states (the reference found n = 2 for a
//! noisy 8-state system); with `rel_tol = 0.1` the nominal order is found on every reference case.

/// Default `rel_tol` of [`select_order`].
pub const DEFAULT_REL_TOL: f64 = 0.1;

/// The order with the largest gap `sigma_n / sigma_{n+1}` among those with
/// `sigma_{n+1} < rel_tol sigma_1` and `1 <= n <= min(len - 1, rank)`, where the rank counts the
/// `sigma_n > floor sigma_1` ([`round_off_floor`]); `None` if no n qualifies.
pub fn select_order(sv: &[f64], rel_tol: f64, floor: f64) -> Option<usize> {
    let s1 = *sv.first()?;
    let mut best: Option<(usize, f64)> = None;
    for n in 1..sv.len().min(numerical_rank(sv, floor) + 1) {
        let (hi, lo) = (sv[n - 1], sv[n]);
        if lo >= rel_tol * s1 || hi <= 0.0 {
            continue;
        }
        let gap = if lo > 0.0 {
            (hi / lo).ln()
        } else {
            f64::INFINITY
        };
        if best.is_none_or(|(_, g)| gap > g) {
            best = Some((n, gap));
        }
    }
    best.map(|(n, _)| n)
}

/// How many of `len` singular values the automatic order looks at: the upper half (plus one, for
/// the last gap). The lower half is noise, and its last values drop off structurally (the ends of
/// the block-Toeplitz data), which makes gaps unrelated to the model order.
pub fn candidates(len: usize) -> usize {
    (len / 2 + 1).min(len)
}

/// The relative round-off level of singular values computed from a data matrix with `rows` x
/// `cols` entries: `max(rows, cols) eps` (the rank tolerance of LAPACK-based `rank` functions).
pub fn round_off_floor(rows: usize, cols: usize) -> f64 {
    rows.max(cols) as f64 * f64::EPSILON
}

/// Numerical rank: the number of singular values above `floor * sigma_1`.
pub fn numerical_rank(sv: &[f64], floor: f64) -> usize {
    let Some(&s1) = sv.first() else { return 0 };
    sv.iter().take_while(|&&s| s > floor * s1).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_rule_ignores_a_dominant_mode() {
        // One dominant pair: its gap beats the true one after 6 states.
        let sv = [100.0, 99.0, 10.5, 10.0, 9.0, 8.0, 1.2, 1.0];
        let eps = f64::EPSILON;
        assert_eq!(select_order(&sv, 1.0, eps), Some(2));
        assert_eq!(select_order(&sv, DEFAULT_REL_TOL, eps), Some(6));
        assert_eq!(select_order(&[1.0, 0.5], 0.1, eps), None);
        assert_eq!(numerical_rank(&[1.0, 1e-3, 1e-17], eps), 2);
        // The round-off tail's own infinite gap (1e-13 -> 0) does not count: n = 3, not 4.
        let floor = round_off_floor(10_000, 20);
        assert_eq!(
            select_order(&[1.0, 0.9, 1e-3, 1e-13, 0.0], 0.1, floor),
            Some(3)
        );
    }
}
