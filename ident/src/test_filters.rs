//! Discrete test filters shared by the unit tests of the FRF estimators: a record through a known
//! `b(q^-1) / a(q^-1)` from rest, and its exact frequency response.

use num_complex::Complex64;

/// `y = (b / a)(q^-1) u` from rest (so the record holds a transient), and `G(e^{j w})`.
pub struct Filter {
    pub b: Vec<f64>,
    pub a: Vec<f64>,
}

impl Filter {
    pub fn run(&self, u: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; u.len()];
        for t in 0..u.len() {
            let mut v = 0.0;
            for (i, bi) in self.b.iter().enumerate() {
                if t >= i {
                    v += bi * u[t - i];
                }
            }
            for (i, ai) in self.a.iter().enumerate().skip(1) {
                if t >= i {
                    v -= ai * y[t - i];
                }
            }
            y[t] = v / self.a[0];
        }
        y
    }
    pub fn g(&self, f_over_fs: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f_over_fs);
        let poly = |c: &[f64]| c.iter().rev().fold(Complex64::ZERO, |acc, &v| acc * z1 + v);
        poly(&self.b) / poly(&self.a)
    }
}

/// A lightly damped resonance at `f` (fraction of fs) with pole radius `r`.
pub fn resonance(f: f64, r: f64, gain: f64) -> Filter {
    let c = (2.0 * std::f64::consts::PI * f).cos();
    Filter {
        b: vec![gain, 0.5 * gain],
        a: vec![1.0, -2.0 * r * c, r * r],
    }
}
