//! The generalised Nyquist count of a sampled loop from `F(theta) = det(I - L(e^{j theta}))`
//! on an ordered set of points `0 = theta_0 < ... < theta_N = pi` (MacFarlane & Postlethwaite
//! 1977; discrete form: the unit circle as the contour).
//!
//! `F` is the ratio of the closed- and open-loop characteristic polynomials (same degree), so
//! its argument grows by `2 pi (P - Z)` once around the unit circle counter-clockwise, `P` and
//! `Z` the open- and closed-loop poles outside. For a real loop `F(e^{-j theta}) =
//! conj(F(e^{j theta}))`: the growth over `0..pi` is half of it, and `Z = P - W` with
//! `W = Delta_arg(0..pi) / pi`. Between two points the argument is taken to change by its
//! principal value (the points must resolve `F`); [`Nyquist::largest_step_deg`] tells how well
//! they did, [`Nyquist::residual`] how far `W` is from an integer (nonzero when the end points
//! are not real, e.g. a measured line at 0 Hz carries noise).

use num_complex::Complex64;
use serde::Serialize;

/// Largest argument step (degrees) between two points for the count to be trusted.
pub const MAX_STEP_DEG: f64 = 90.0;

/// The result of the count.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Nyquist {
    /// `W`: counter-clockwise encirclements of the origin by `det(I - L)` over the unit circle.
    pub encirclements: i64,
    /// `P`: the controller's poles outside the unit circle (the plant is taken as stable).
    pub open_loop_unstable_poles: usize,
    /// `Z = P - W`: closed-loop poles outside the unit circle.
    pub closed_loop_unstable_poles: i64,
    /// `|Delta_arg / pi - W|`.
    pub residual: f64,
    /// The largest argument change between neighbouring points, degrees, and the frequency
    /// (Hz) of the later point.
    pub largest_step_deg: f64,
    pub largest_step_hz: f64,
    /// Points of the contour (0..pi).
    pub points: usize,
    /// Whether a model filled the contour outside the measured lines (else no loop there).
    pub model_outside: bool,
    /// The smallest `|det(I - L)|` on the contour.
    pub min_abs_det: f64,
}

impl Nyquist {
    /// Count over the points `(f_hz, det(I - L))` from `theta = 0` to `pi`, in order, with
    /// `p` open-loop poles outside the unit circle.
    pub fn count(f: impl Iterator<Item = (f64, Complex64)>, p: usize, model_outside: bool) -> Self {
        let mut prev: Option<Complex64> = None;
        let mut total = 0.0;
        let (mut largest, mut largest_hz) = (0.0f64, f64::NAN);
        let mut points = 0;
        let mut min_abs = f64::INFINITY;
        for (hz, z) in f {
            points += 1;
            min_abs = min_abs.min(z.norm());
            if let Some(q) = prev {
                let step = (z / q).arg();
                total += step;
                if step.abs() > largest {
                    (largest, largest_hz) = (step.abs(), hz);
                }
            }
            prev = Some(z);
        }
        let w_real = total / std::f64::consts::PI;
        let w = w_real.round() as i64;
        Nyquist {
            encirclements: w,
            open_loop_unstable_poles: p,
            closed_loop_unstable_poles: p as i64 - w,
            residual: (w_real - w as f64).abs(),
            largest_step_deg: largest.to_degrees(),
            largest_step_hz: largest_hz,
            points,
            model_outside,
            min_abs_det: min_abs,
        }
    }

    /// No closed-loop pole outside the unit circle.
    pub fn stable(&self) -> bool {
        self.closed_loop_unstable_poles == 0
    }

    /// Whether the points resolved the argument ([`MAX_STEP_DEG`]) and the ends were real to
    /// within a tenth of a half turn.
    pub fn resolved(&self) -> bool {
        self.largest_step_deg <= MAX_STEP_DEG && self.residual < 0.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `det(I - L)` of `L(z) = g / (z - a)` on the upper half circle: one closed-loop pole at
    /// `a + g`, one open-loop pole at `a`.
    fn first_order(a: f64, g: f64, p: usize) -> Nyquist {
        let pts = (0..=2000).map(|k| {
            let z = Complex64::from_polar(1.0, PI * k as f64 / 2000.0);
            (k as f64, Complex64::new(1.0, 0.0) - g / (z - a))
        });
        Nyquist::count(pts, p, false)
    }

    #[test]
    fn counts_closed_loop_poles_outside_the_circle() {
        // stable open loop, stable closed loop (a + g = 0.7)
        let n = first_order(0.5, 0.2, 0);
        assert_eq!((n.encirclements, n.closed_loop_unstable_poles), (0, 0));
        assert!(n.stable() && n.resolved());
        // stable open loop, unstable closed loop (a + g = 1.3)
        let n = first_order(0.5, 0.8, 0);
        assert_eq!((n.encirclements, n.closed_loop_unstable_poles), (-1, 1));
        assert!(!n.stable());
        // unstable open loop (a = 1.5) stabilised (a + g = 0.5): one counter-clockwise turn
        let n = first_order(1.5, -1.0, 1);
        assert_eq!((n.encirclements, n.closed_loop_unstable_poles), (1, 0));
        assert!(n.stable());
        // unstable open loop left unstable (a + g = 1.7)
        let n = first_order(1.5, 0.2, 1);
        assert_eq!(n.closed_loop_unstable_poles, 1);
        assert!(n.residual < 1e-9 && n.largest_step_deg < 1.0);
    }
}
