//! The uniform Euler–Bernoulli clamped-free beam and its analytic bending modes.
//!
//! `EI w'''' + m' w_tt = f(x, t)` on `0 <= x <= L`, clamped at `x = 0` (`w = w' = 0`) and free at
//! `x = L` (`w'' = w''' = 0`). The natural frequencies are `omega_n = (beta_n L)^2 sqrt(EI / (m' L^4))`
//! with `cos(beta L) cosh(beta L) = -1` (Meirovitch, *Fundamentals of Vibrations*, 2001, §8.6;
//! `beta_n L = 1.87510, 4.69409, 7.85476, 10.99554, 14.13717, ...`).
//!
//! The mode shapes are `phi_n(x) = [cosh z - cos z - sigma_n (sinh z - sin z)] / sqrt(m' L)` with
//! `z = beta_n x` and `sigma_n = (cosh beta_n L + cos beta_n L) / (sinh beta_n L + sin beta_n L)`,
//! which are mass-normalised: `int_0^L m' phi_i phi_j dx = delta_ij` and
//! `int_0^L EI phi_i'' phi_j'' dx = omega_i^2 delta_ij`. Written this way the hyperbolic terms cancel
//! catastrophically for high modes (`cosh z - sigma sinh z` with both terms ~ `e^{beta L}`), so they are
//! evaluated in the cancellation-free form `cosh z -+ sigma sinh z = [(1 - sigma) e^z +- (1 + sigma) e^-z] / 2`
//! with `(1 - sigma) e^z` expanded in powers of `e^{-beta L}` (see [`CantileverMode::eval`]).

/// Geometry and material of a uniform rectangular beam.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cantilever {
    /// Free length L (m).
    pub length: f64,
    /// Bending stiffness EI (N m^2).
    pub ei: f64,
    /// Mass per unit length m' (kg/m).
    pub mass_per_length: f64,
}

/// Which derivative of a mode shape to evaluate: `phi`, `phi'`, `phi''` (per metre each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivative {
    Value,
    Slope,
    Curvature,
}

/// One analytic bending mode of a [`Cantilever`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CantileverMode {
    /// `beta_n L`, the n-th root of `cos x cosh x = -1`.
    pub beta_l: f64,
    /// `beta_n` (1/m).
    beta: f64,
    /// `sigma_n`, computed without overflow.
    sigma: f64,
    /// `(sin bL - cos bL - e^-bL) / (1 - e^-2bL + 2 sin bL e^-bL)`: `(1 - sigma) e^z = 2 r e^(z - bL)`.
    r: f64,
    /// `1 / sqrt(m' L)`, the mass normalisation.
    scale: f64,
    /// Natural frequency (rad/s).
    pub omega: f64,
}

/// The n-th root (n = 1, 2, ...) of the clamped-free frequency equation `cos x cosh x = -1`,
/// solved as `f(x) = cos x + 1 / cosh x = 0` by Newton's method from the asymptote
/// `(2n - 1) pi / 2`, to machine precision.
pub fn beta_l(n: usize) -> f64 {
    let mut x = if n == 1 {
        1.875
    } else {
        (2.0 * n as f64 - 1.0) * std::f64::consts::FRAC_PI_2
    };
    for _ in 0..50 {
        let sech = 1.0 / x.cosh();
        let f = x.cos() + sech;
        let df = -x.sin() - sech * x.tanh();
        let dx = f / df;
        x -= dx;
        if dx.abs() <= 1e-15 * x {
            break;
        }
    }
    x
}

impl Cantilever {
    /// Uniform rectangular cross-section `width x thickness` of a material with Young's modulus
    /// `e` (Pa) and density `rho` (kg/m^3): `EI = e b h^3 / 12`, `m' = rho b h`.
    pub fn rectangular(length: f64, width: f64, thickness: f64, e: f64, rho: f64) -> Self {
        Self {
            length,
            ei: e * width * thickness.powi(3) / 12.0,
            mass_per_length: rho * width * thickness,
        }
    }

    /// The n-th mode (n = 1, 2, ...).
    pub fn mode(&self, n: usize) -> CantileverMode {
        let bl = beta_l(n);
        let em = (-bl).exp();
        let den = 1.0 - em * em + 2.0 * bl.sin() * em;
        let r = (bl.sin() - bl.cos() - em) / den;
        CantileverMode {
            beta_l: bl,
            beta: bl / self.length,
            sigma: 1.0 - 2.0 * r * em,
            r,
            scale: 1.0 / (self.mass_per_length * self.length).sqrt(),
            omega: bl * bl * (self.ei / (self.mass_per_length * self.length.powi(4))).sqrt(),
        }
    }

    /// The first `count` modes.
    pub fn modes(&self, count: usize) -> Vec<CantileverMode> {
        (1..=count).map(|n| self.mode(n)).collect()
    }
}

impl CantileverMode {
    /// `phi_n(x)`, `phi_n'(x)` or `phi_n''(x)` (mass-normalised, units kg^-1/2 m^-1/2 per derivative
    /// order of 1/m), for `0 <= x <= L`.
    ///
    /// `sigma = 1 - 2 r e^{-bL}` with `r` from the frequency equation, hence
    /// `(1 - sigma) e^z = 2 r e^{z - bL}` and `(1 + sigma) e^{-z}` are both bounded by 2: the hyperbolic
    /// part `H+- = [(1 - sigma) e^z +- (1 + sigma) e^-z] / 2` never cancels large numbers.
    pub fn eval(&self, x: f64, derivative: Derivative) -> f64 {
        let z = self.beta * x;
        let grow = self.r * (z - self.beta_l).exp(); // (1 - sigma) e^z / 2
        let decay = 0.5 * (1.0 + self.sigma) * (-z).exp(); // (1 + sigma) e^-z / 2
        let (h_plus, h_minus) = (grow + decay, grow - decay);
        let (c, s) = (z.cos(), z.sin());
        let v = match derivative {
            Derivative::Value => h_plus - c + self.sigma * s,
            Derivative::Slope => self.beta * (h_minus + s + self.sigma * c),
            Derivative::Curvature => self.beta * self.beta * (h_plus + c - self.sigma * s),
        };
        v * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam() -> Cantilever {
        Cantilever::rectangular(0.44, 0.04, 0.003, 70e9, 2700.0)
    }

    #[test]
    fn frequency_equation_roots() {
        let table = [
            1.875104069,
            4.694091133,
            7.854757438,
            10.99554073,
            14.13716839,
        ];
        for (n, want) in table.iter().enumerate() {
            assert!((beta_l(n + 1) - want).abs() < 1e-8, "n = {}", n + 1);
        }
        for n in 1..=60 {
            let x = beta_l(n);
            assert!(
                (x.cos() * x.cosh() + 1.0).abs() < 1e-9 * x.cosh(),
                "n = {n}"
            );
        }
    }

    /// Composite Simpson on [0, L] with 4000 panels.
    fn integrate(f: impl Fn(f64) -> f64, l: f64) -> f64 {
        let n = 4000;
        let h = l / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0
    }

    #[test]
    fn modes_are_mass_and_stiffness_orthonormal() {
        let b = beam();
        let modes = b.modes(12);
        for (i, p) in modes.iter().enumerate() {
            for (j, q) in modes.iter().enumerate().skip(i) {
                let m = integrate(
                    |x| {
                        b.mass_per_length
                            * p.eval(x, Derivative::Value)
                            * q.eval(x, Derivative::Value)
                    },
                    b.length,
                );
                let k = integrate(
                    |x| b.ei * p.eval(x, Derivative::Curvature) * q.eval(x, Derivative::Curvature),
                    b.length,
                );
                let (m_want, k_want) = if i == j {
                    (1.0, p.omega * p.omega)
                } else {
                    (0.0, 0.0)
                };
                assert!((m - m_want).abs() < 1e-9, "M[{i}][{j}] = {m}");
                let k_scale = p.omega * q.omega;
                assert!((k - k_want).abs() < 1e-8 * k_scale, "K[{i}][{j}] = {k}");
            }
        }
    }

    #[test]
    fn boundary_conditions_hold_for_high_modes() {
        let b = beam();
        for n in [1, 5, 20, 40, 80] {
            let m = b.mode(n);
            let tip = m.eval(b.length, Derivative::Value).abs();
            assert!(
                m.eval(0.0, Derivative::Value).abs() < 1e-12 * tip,
                "n = {n}"
            );
            assert!(
                m.eval(0.0, Derivative::Slope).abs() < 1e-10 * tip * m.beta,
                "n = {n}"
            );
            let curv = m.eval(b.length, Derivative::Curvature).abs();
            assert!(curv < 1e-9 * tip * m.beta * m.beta, "n = {n}: {curv}");
            // the free-end amplitude of every mass-normalised cantilever mode is 2 / sqrt(m' L)
            let want = 2.0 / (b.mass_per_length * b.length).sqrt();
            assert!((tip - want).abs() < 1e-9 * want, "n = {n}: {tip} vs {want}");
        }
    }
}
