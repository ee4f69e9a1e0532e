//! Linear time-invariant state-space models.
//!
//! Conventions:
//! - continuous time: `dx/dt = A x + B u`, `y = C x + D u`, frequency response at `s = j 2 pi f`;
//! - discrete time (sample time `ts` seconds): `x(k+1) = A x(k) + B u(k)`, `y(k) = C x(k) + D u(k)`,
//!   frequency response at `z = exp(j 2 pi f ts)`.
//!
//! A [`StateSpace`] is validated on construction (dimensions, finiteness, names), so every
//! later computation can rely on a consistent model.

use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Continuous time, or discrete time with its sample time in seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Domain {
    /// `dx/dt = A x + B u`.
    Continuous,
    /// `x(k+1) = A x(k) + B u(k)` with sample time `ts` (seconds, finite, > 0).
    Discrete { ts: f64 },
}

/// Why a model is not acceptable, or an operation on it is not defined.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LtiError {
    /// A matrix has the wrong shape for the others.
    #[error("field `{field}`: expected {expected}, found {found}")]
    Dimension {
        field: &'static str,
        expected: String,
        found: String,
    },
    /// A matrix entry is NaN or infinite.
    #[error("field `{field}`: entry [{row}][{col}] is not finite ({value})")]
    NonFinite {
        field: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// The sample time of a discrete model is not a finite positive number.
    #[error("field `ts`: sample time must be finite and > 0, found {0}")]
    BadSampleTime(f64),
    /// A channel name list has the wrong length, an empty or an invalid name, or a duplicate.
    #[error("field `{field}`: {problem}")]
    BadNames {
        field: &'static str,
        problem: String,
    },
    /// A requested input or output does not exist.
    #[error("unknown {kind} `{name}` (the model has: {available})")]
    UnknownChannel {
        kind: &'static str,
        name: String,
        available: String,
    },
    /// The operation needs a model in the other domain.
    #[error("{operation} needs a {needed}-time model")]
    WrongDomain {
        operation: &'static str,
        needed: &'static str,
    },
    /// A linear system that the operation must solve is singular (e.g. DC gain with a pole at s = 0).
    #[error("{0}")]
    Singular(String),
    /// The eigenvalue solver failed to converge.
    #[error("eigenvalue computation did not converge")]
    Eigen,
}

/// A state-space model with named inputs and outputs.
#[derive(Clone, Debug)]
pub struct StateSpace {
    domain: Domain,
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    inputs: Vec<String>,
    outputs: Vec<String>,
}

/// A natural frequency and damping ratio, as a modal analyser reports them.
///
/// A complex pair `s = -zeta w_n +- j w_n sqrt(1 - zeta^2)` gives `freq_hz = w_n / 2 pi` and `zeta`;
/// a real pole `s = -sigma` gives `freq_hz = |sigma| / 2 pi` and `zeta = +1` (stable) or `-1`
/// (unstable). Discrete poles are mapped first through `s = ln(z) / ts`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Undamped natural frequency in Hz.
    pub freq_hz: f64,
    /// Damping ratio (dimensionless; negative for an unstable mode).
    pub zeta: f64,
    /// True for a real pole (no oscillation).
    pub real: bool,
}

fn check_finite(field: &'static str, m: &Mat<f64>) -> Result<(), LtiError> {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(LtiError::NonFinite {
                    field,
                    row: i,
                    col: j,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

fn check_shape(
    field: &'static str,
    m: &Mat<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LtiError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::Dimension {
            field,
            expected: format!("{rows} x {cols}"),
            found: format!("{} x {}", m.nrows(), m.ncols()),
        });
    }
    Ok(())
}

/// Channel names: letters, digits, `_` and `-` (the FRF CSV contract), unique.
pub fn validate_names(field: &'static str, names: &[String], count: usize) -> Result<(), LtiError> {
    if names.len() != count {
        return Err(LtiError::BadNames {
            field,
            problem: format!("expected {count} names, found {}", names.len()),
        });
    }
    for (i, n) in names.iter().enumerate() {
        if n.is_empty()
            || !n
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(LtiError::BadNames {
                field,
                problem: format!("name `{n}` must be non-empty letters, digits, `_` or `-`"),
            });
        }
        if names[..i].contains(n) {
            return Err(LtiError::BadNames {
                field,
                problem: format!("duplicated name `{n}`"),
            });
        }
    }
    Ok(())
}

impl crate::freqresp::Realization for StateSpace {
    fn a(&self) -> &Mat<f64> {
        StateSpace::a(self)
    }
    fn b(&self) -> &Mat<f64> {
        StateSpace::b(self)
    }
    fn c(&self) -> &Mat<f64> {
        StateSpace::c(self)
    }
    fn d(&self) -> &Mat<f64> {
        StateSpace::d(self)
    }
}

impl StateSpace {
    /// A validated model. `a` is n x n, `b` n x m, `c` p x n, `d` p x m; all entries finite;
    /// `inputs` has m names and `outputs` p names.
    pub fn new(
        domain: Domain,
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Result<Self, LtiError> {
        if let Domain::Discrete { ts } = domain {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(LtiError::BadSampleTime(ts));
            }
        }
        let n = a.nrows();
        check_shape("a", &a, n, n)?;
        let m = b.ncols();
        check_shape("b", &b, n, m)?;
        let p = c.nrows();
        check_shape("c", &c, p, n)?;
        check_shape("d", &d, p, m)?;
        for (f, mat) in [("a", &a), ("b", &b), ("c", &c), ("d", &d)] {
            check_finite(f, mat)?;
        }
        validate_names("inputs", &inputs, m)?;
        validate_names("outputs", &outputs, p)?;
        Ok(Self {
            domain,
            a,
            b,
            c,
            d,
            inputs,
            outputs,
        })
    }

    /// The model with `A + shift I`: every pole and every zero moves by `shift` (continuous:
    /// `H(s) -> H(s - shift)`). `shift > 0` undoes an exponential window `e^{-shift t}` on force
    /// and response, which turns `H(s)` into `H(s + shift)`.
    pub fn shifted(&self, shift: f64) -> Result<StateSpace, LtiError> {
        let a = &self.a + faer::Scale(shift) * crate::linalg::eye(self.nstates());
        Self::new(
            self.domain,
            a,
            self.b.clone(),
            self.c.clone(),
            self.d.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
        )
    }

    /// A model with default names `u1..um`, `y1..yp`.
    pub fn with_default_names(
        domain: Domain,
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
    ) -> Result<Self, LtiError> {
        let inputs = (1..=b.ncols()).map(|i| format!("u{i}")).collect();
        let outputs = (1..=c.nrows()).map(|i| format!("y{i}")).collect();
        Self::new(domain, a, b, c, d, inputs, outputs)
    }

    pub fn domain(&self) -> Domain {
        self.domain
    }
    /// Sample time for a discrete model, `None` for a continuous one.
    pub fn ts(&self) -> Option<f64> {
        match self.domain {
            Domain::Continuous => None,
            Domain::Discrete { ts } => Some(ts),
        }
    }
    pub fn a(&self) -> &Mat<f64> {
        &self.a
    }
    pub fn b(&self) -> &Mat<f64> {
        &self.b
    }
    pub fn c(&self) -> &Mat<f64> {
        &self.c
    }
    pub fn d(&self) -> &Mat<f64> {
        &self.d
    }
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }
    /// Number of states n.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }

    /// Eigenvalues of A, sorted by increasing |imaginary part| then real part (continuous)
    /// or by increasing angle then modulus (discrete): the modal order a reader expects.
    pub fn poles(&self) -> Result<Vec<Complex64>, LtiError> {
        if self.nstates() == 0 {
            return Ok(Vec::new());
        }
        let mut p = self.a.eigenvalues().map_err(|_| LtiError::Eigen)?;
        let key = |z: &Complex64| match self.domain {
            Domain::Continuous => (z.im.abs(), z.re, z.im),
            Domain::Discrete { .. } => (z.arg().abs(), z.norm(), z.im),
        };
        p.sort_by(|x, y| {
            key(x)
                .partial_cmp(&key(y))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        Ok(p)
    }

    /// Continuous-time equivalent of each pole: itself, or `ln(z) / ts` for a discrete model.
    pub fn continuous_poles(&self) -> Result<Vec<Complex64>, LtiError> {
        let p = self.poles()?;
        Ok(match self.domain {
            Domain::Continuous => p,
            Domain::Discrete { ts } => p.into_iter().map(|z| z.ln() / ts).collect(),
        })
    }

    /// Modes (one per complex pair, one per real pole), sorted by frequency.
    pub fn modes(&self) -> Result<Vec<Mode>, LtiError> {
        Ok(modes_from_poles(&self.continuous_poles()?))
    }

    /// True if every pole is strictly inside the stability region.
    pub fn is_stable(&self) -> Result<bool, LtiError> {
        let p = self.poles()?;
        Ok(match self.domain {
            Domain::Continuous => p.iter().all(|z| z.re < 0.0),
            Domain::Discrete { .. } => p.iter().all(|z| z.norm() < 1.0),
        })
    }

    /// Keep only the named inputs and outputs (in the order given); states unchanged.
    pub fn select(&self, inputs: &[&str], outputs: &[&str]) -> Result<StateSpace, LtiError> {
        let find = |kind, names: &[String], wanted: &[&str]| {
            find_channels(names, wanted).map_err(|u| LtiError::UnknownChannel {
                kind,
                name: u.name,
                available: u.available,
            })
        };
        let iu = find("input", &self.inputs, inputs)?;
        let iy = find("output", &self.outputs, outputs)?;
        let n = self.nstates();
        let b = Mat::from_fn(n, iu.len(), |i, j| self.b[(i, iu[j])]);
        let c = Mat::from_fn(iy.len(), n, |i, j| self.c[(iy[i], j)]);
        let d = Mat::from_fn(iy.len(), iu.len(), |i, j| self.d[(iy[i], iu[j])]);
        StateSpace::new(
            self.domain,
            self.a.clone(),
            b,
            c,
            d,
            iu.iter().map(|&i| self.inputs[i].clone()).collect(),
            iy.iter().map(|&i| self.outputs[i].clone()).collect(),
        )
    }

    /// Same model with other channel names.
    pub fn renamed(
        &self,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Result<StateSpace, LtiError> {
        StateSpace::new(
            self.domain,
            self.a.clone(),
            self.b.clone(),
            self.c.clone(),
            self.d.clone(),
            inputs,
            outputs,
        )
    }

    /// Same model after the state transformation `x = T z`: `(T^-1 A T, T^-1 B, C T, D)`.
    pub fn transformed(&self, t: &Mat<f64>) -> Result<StateSpace, LtiError> {
        use faer::linalg::solvers::Solve;
        let n = self.nstates();
        check_shape("t", t, n, n)?;
        let lu = t.partial_piv_lu();
        let a = lu.solve(&self.a * t);
        let b = lu.solve(&self.b);
        let c = &self.c * t;
        let out = StateSpace::new(
            self.domain,
            a,
            b,
            c,
            self.d.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
        );
        out.map_err(|_| LtiError::Singular("state transformation is singular".into()))
    }

    /// Steady-state gain: `D - C A^-1 B` (continuous) or `D + C (I - A)^-1 B` (discrete).
    pub fn dc_gain(&self) -> Result<Mat<f64>, LtiError> {
        let g = self.freqresp(&[0.0])?;
        let g0 = &g[0];
        let m = Mat::from_fn(g0.nrows(), g0.ncols(), |i, j| g0[(i, j)].re);
        Ok(m)
    }

    /// Frequency response `G(f) = D + C (xI - A)^-1 B` at each frequency in Hz, with
    /// `x = j 2 pi f` (continuous) or `x = exp(j 2 pi f ts)` (discrete).
    ///
    /// A is reduced once to Hessenberg form (`A = Q H Q^T`, Householder), so each frequency
    /// costs one O(n^2) Hessenberg solve instead of an O(n^3) factorisation.
    /// Fails with [`LtiError::Singular`] when a frequency hits a pole exactly.
    pub fn freqresp(&self, freqs_hz: &[f64]) -> Result<Vec<Mat<Complex64>>, LtiError> {
        let resolvent = crate::freqresp::Resolvent::new(self);
        let mut scratch = resolvent.scratch();
        freqs_hz
            .iter()
            .map(|&f| {
                let x = match self.domain {
                    Domain::Continuous => Complex64::new(0.0, 2.0 * PI * f),
                    Domain::Discrete { ts } => Complex64::from_polar(1.0, 2.0 * PI * f * ts),
                };
                let mut g = Mat::zeros(self.c.nrows(), self.b.ncols());
                if resolvent.eval_into(x, &mut scratch, g.as_mut()) {
                    Ok(g)
                } else {
                    Err(LtiError::Singular(format!(
                        "frequency {f} Hz coincides with a pole"
                    )))
                }
            })
            .collect()
    }
}

/// A channel name that a list does not contain, with the names it does contain.
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownName {
    pub name: String,
    pub available: String,
}

/// Positions of the `wanted` channel names in `names`, in the order wanted.
pub fn find_channels(names: &[String], wanted: &[&str]) -> Result<Vec<usize>, UnknownName> {
    wanted
        .iter()
        .map(|w| {
            names
                .iter()
                .position(|n| n == w)
                .ok_or_else(|| UnknownName {
                    name: w.to_string(),
                    available: names.join(", "),
                })
        })
        .collect()
}

/// Group poles into modes: one [`Mode`] per conjugate pair (taken from the member with
/// positive imaginary part) and one per real pole; sorted by frequency.
pub fn modes_from_poles(poles: &[Complex64]) -> Vec<Mode> {
    let scale = poles
        .iter()
        .map(|p| p.norm())
        .fold(0.0, f64::max)
        .max(1e-300);
    let mut modes: Vec<Mode> = poles
        .iter()
        .filter_map(|p| {
            let wn = p.norm();
            if p.im.abs() <= 1e-10 * scale {
                Some(Mode {
                    freq_hz: wn / (2.0 * PI),
                    zeta: if p.re <= 0.0 { 1.0 } else { -1.0 },
                    real: true,
                })
            } else if p.im > 0.0 {
                Some(Mode {
                    freq_hz: wn / (2.0 * PI),
                    zeta: -p.re / wn,
                    real: false,
                })
            } else {
                None
            }
        })
        .collect();
    modes.sort_by(|a, b| {
        a.freq_hz
            .partial_cmp(&b.freq_hz)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    modes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eye;

    #[test]
    fn rejects_bad_dimensions_nan_and_names() {
        let a = eye(2);
        let b = Mat::zeros(2, 1);
        let c = Mat::zeros(1, 3);
        let d = Mat::zeros(1, 1);
        let e =
            StateSpace::with_default_names(Domain::Continuous, a.clone(), b.clone(), c, d.clone())
                .unwrap_err();
        assert!(matches!(e, LtiError::Dimension { field: "c", .. }));
        let mut bad = a.clone();
        bad[(1, 0)] = f64::NAN;
        let e = StateSpace::with_default_names(
            Domain::Continuous,
            bad,
            b.clone(),
            Mat::zeros(1, 2),
            d.clone(),
        )
        .unwrap_err();
        assert!(matches!(
            e,
            LtiError::NonFinite {
                field: "a",
                row: 1,
                col: 0,
                ..
            }
        ));
        let e = StateSpace::new(
            Domain::Discrete { ts: 0.0 },
            a.clone(),
            b.clone(),
            Mat::zeros(1, 2),
            d.clone(),
            vec!["u".into()],
            vec!["y".into()],
        )
        .unwrap_err();
        assert_eq!(e, LtiError::BadSampleTime(0.0));
        let e = StateSpace::new(
            Domain::Continuous,
            a,
            b,
            Mat::zeros(1, 2),
            d,
            vec!["u 1".into()],
            vec!["y".into()],
        )
        .unwrap_err();
        assert!(matches!(
            e,
            LtiError::BadNames {
                field: "inputs",
                ..
            }
        ));
    }

    #[test]
    fn modes_of_pairs_and_real_poles() {
        let wn = 2.0 * PI * 10.0;
        let z: f64 = 0.02;
        let s = Complex64::new(-z * wn, wn * (1.0 - z * z).sqrt());
        let m = modes_from_poles(&[s, s.conj(), Complex64::new(-3.0, 0.0)]);
        assert_eq!(m.len(), 2);
        assert!(m[0].real && (m[0].freq_hz - 3.0 / (2.0 * PI)).abs() < 1e-12 && m[0].zeta == 1.0);
        assert!((m[1].freq_hz - 10.0).abs() < 1e-12 && (m[1].zeta - z).abs() < 1e-14 && !m[1].real);
    }
}
