//! Continuous-to-discrete conversion and the matrix exponential.
//!
//! - **ZOH** (exact for piecewise-constant inputs): `expm([[A, B], [0, 0]] ts) = [[Ad, Bd], [0, I]]`
//!   (Van Loan 1978); `Cd = C`, `Dd = D`.
//! - **Tustin** (bilinear, `s = (2/ts)(z-1)/(z+1)`), the form of scipy's `cont2discrete(method='bilinear')`:
//!   `Ad = (I - A ts/2)^-1 (I + A ts/2)`, `Bd = (I - A ts/2)^-1 B ts`,
//!   `Cd = C (I - A ts/2)^-1`, `Dd = D + C (I - A ts/2)^-1 B ts/2`.

use crate::linalg::{eye, norm1};
use crate::lti::{Domain, LtiError, StateSpace};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Discretisation method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Zero-order hold on the inputs (exact).
    Zoh,
    /// Bilinear (trapezoidal) transform.
    Tustin,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "zoh" => Ok(Method::Zoh),
            "tustin" | "bilinear" => Ok(Method::Tustin),
            _ => Err(format!("unknown method `{s}` (expected zoh or tustin)")),
        }
    }
}

/// Matrix exponential by scaling and squaring with the degree-13 Padé approximant
/// (Higham 2005, "The scaling and squaring method for the matrix exponential revisited").
pub fn expm(a: &Mat<f64>) -> Mat<f64> {
    const B: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA13: f64 = 5.371920351148152;
    let n = a.nrows();
    if n == 0 {
        return Mat::zeros(0, 0);
    }
    let nrm = norm1(a);
    let s = if nrm > THETA13 {
        (nrm / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a1 = a * faer::Scale(scale);
    let i = eye(n);
    let a2 = &a1 * &a1;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let sc = |m: &Mat<f64>, c: f64| m * faer::Scale(c);
    let u_inner = &a6 * (sc(&a6, B[13]) + sc(&a4, B[11]) + sc(&a2, B[9]));
    let u = &a1 * (u_inner + sc(&a6, B[7]) + sc(&a4, B[5]) + sc(&a2, B[3]) + sc(&i, B[1]));
    let v = &a6 * (sc(&a6, B[12]) + sc(&a4, B[10]) + sc(&a2, B[8]))
        + sc(&a6, B[6])
        + sc(&a4, B[4])
        + sc(&a2, B[2])
        + sc(&i, B[0]);
    let p = &v + &u;
    let q = &v - &u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

/// Discretise a continuous model with sample time `ts` seconds.
pub fn c2d(sys: &StateSpace, ts: f64, method: Method) -> Result<StateSpace, LtiError> {
    if sys.domain() != Domain::Continuous {
        return Err(LtiError::WrongDomain {
            operation: "c2d",
            needed: "continuous",
        });
    }
    if !(ts.is_finite() && ts > 0.0) {
        return Err(LtiError::BadSampleTime(ts));
    }
    let n = sys.nstates();
    let m = sys.ninputs();
    let (ad, bd, cd, dd) = match method {
        Method::Zoh => {
            let mut blk = Mat::<f64>::zeros(n + m, n + m);
            for i in 0..n {
                for j in 0..n {
                    blk[(i, j)] = sys.a()[(i, j)] * ts;
                }
                for j in 0..m {
                    blk[(i, n + j)] = sys.b()[(i, j)] * ts;
                }
            }
            let e = expm(&blk);
            let ad = Mat::from_fn(n, n, |i, j| e[(i, j)]);
            let bd = Mat::from_fn(n, m, |i, j| e[(i, n + j)]);
            (ad, bd, sys.c().clone(), sys.d().clone())
        }
        Method::Tustin => {
            let half = sys.a() * faer::Scale(ts / 2.0);
            let ima = eye(n) - &half;
            let lu = ima.partial_piv_lu();
            let ad = lu.solve(eye(n) + &half);
            let bd = lu.solve(sys.b() * faer::Scale(ts));
            // Cd = C (I - A ts/2)^-1  <=>  Cd^T = (I - A ts/2)^-T C^T
            let cd = ima
                .transpose()
                .to_owned()
                .partial_piv_lu()
                .solve(sys.c().transpose().to_owned())
                .transpose()
                .to_owned();
            let dd = sys.d() + (&cd * sys.b()) * faer::Scale(ts / 2.0);
            (ad, bd, cd, dd)
        }
    };
    StateSpace::new(
        Domain::Discrete { ts },
        ad,
        bd,
        cd,
        dd,
        sys.inputs().to_vec(),
        sys.outputs().to_vec(),
    )
}

/// `(Phi(h), Gamma(h)) = (e^{A h}, int_0^h e^{A s} ds B)` by one block exponential (Van Loan).
fn zoh_blocks(a: &Mat<f64>, b: &Mat<f64>, h: f64) -> (Mat<f64>, Mat<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let blk = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)] * h,
        (true, false) => b[(i, j - n)] * h,
        _ => 0.0,
    });
    let e = expm(&blk);
    (
        Mat::from_fn(n, n, |i, j| e[(i, j)]),
        Mat::from_fn(n, m, |i, j| e[(i, n + j)]),
    )
}

/// ZOH discretisation with a fractional delay `tau` (`0 <= tau < ts`) on the inputs listed in
/// `delayed` (Franklin, Powell & Workman, *Digital Control*, sec. 4.3.4): a command written at
/// `k ts` reaches those inputs at `k ts + tau`, the previous one is held until then. One register
/// state per delayed input (its previous command) is appended to the state,
/// `[x(k); u_d(k-1)]`:
/// `x(k+1) = Phi(ts) x + Gamma(ts - tau) u_d(k) + Phi(ts - tau) Gamma(tau) u_d(k-1) + Gamma(ts) u_o(k)`
/// (`u_o` the undelayed inputs). At the sample instant the delayed inputs still hold
/// `u_d(k-1)`, so their feedthrough `D` reads the register. `tau = 0` is plain [`c2d`] ZOH.
pub fn c2d_zoh_delayed(
    sys: &StateSpace,
    ts: f64,
    tau: f64,
    delayed: &[usize],
) -> Result<StateSpace, LtiError> {
    if !(tau.is_finite() && (0.0..ts).contains(&tau)) {
        return Err(LtiError::Dimension {
            field: "delay",
            expected: format!("a delay in [0, {ts}) s"),
            found: format!("{tau}"),
        });
    }
    if let Some(&j) = delayed.iter().find(|&&j| j >= sys.ninputs()) {
        return Err(LtiError::Dimension {
            field: "delayed inputs",
            expected: format!("input indices below {}", sys.ninputs()),
            found: format!("{j}"),
        });
    }
    let plain = c2d(sys, ts, Method::Zoh)?;
    if tau == 0.0 || delayed.is_empty() {
        return Ok(plain);
    }
    let (n, m, p, r) = (sys.nstates(), sys.ninputs(), sys.noutputs(), delayed.len());
    let (phi_late, gamma_late) = zoh_blocks(sys.a(), sys.b(), ts - tau);
    let (_, gamma_early) = zoh_blocks(sys.a(), sys.b(), tau);
    let carried = &phi_late * &gamma_early;
    let reg = |j: usize| delayed.iter().position(|&d| d == j);
    let a = Mat::from_fn(n + r, n + r, |i, j| {
        if i < n && j < n {
            plain.a()[(i, j)]
        } else if i < n {
            carried[(i, delayed[j - n])]
        } else {
            0.0
        }
    });
    let b = Mat::from_fn(n + r, m, |i, j| {
        if i < n {
            if reg(j).is_some() {
                gamma_late[(i, j)]
            } else {
                plain.b()[(i, j)]
            }
        } else if delayed[i - n] == j {
            1.0
        } else {
            0.0
        }
    });
    let c = Mat::from_fn(p, n + r, |i, j| {
        if j < n {
            sys.c()[(i, j)]
        } else {
            sys.d()[(i, delayed[j - n])]
        }
    });
    let d = Mat::from_fn(p, m, |i, j| {
        if reg(j).is_some() {
            0.0
        } else {
            sys.d()[(i, j)]
        }
    });
    StateSpace::new(
        Domain::Discrete { ts },
        a,
        b,
        c,
        d,
        sys.inputs().to_vec(),
        sys.outputs().to_vec(),
    )
}

/// Inverse of the Tustin map (continuous model whose Tustin discretisation is `sys`).
pub fn d2c_tustin(sys: &StateSpace) -> Result<StateSpace, LtiError> {
    let Some(ts) = sys.ts() else {
        return Err(LtiError::WrongDomain {
            operation: "d2c",
            needed: "discrete",
        });
    };
    let n = sys.nstates();
    // z = (1 + s ts/2)/(1 - s ts/2)  =>  A = (2/ts)(Ad + I)^-1 (Ad - I).
    let apl = sys.a() + eye(n);
    let lu = apl.partial_piv_lu();
    let a = lu.solve(sys.a() - eye(n)) * faer::Scale(2.0 / ts);
    // From Bd = (I - A ts/2)^-1 B ts and I - A ts/2 = 2 (Ad + I)^-1:  B = 2 (Ad + I)^-1 Bd / ts.
    let b = lu.solve(sys.b()) * faer::Scale(2.0 / ts);
    // Cd = C (I - A ts/2)^-1 = C (Ad + I)/2  =>  C = 2 Cd (Ad + I)^-1.
    let c = apl
        .transpose()
        .to_owned()
        .partial_piv_lu()
        .solve(sys.c().transpose().to_owned())
        .transpose()
        .to_owned()
        * faer::Scale(2.0);
    // Dd = D + Cd B ts/2 with the continuous B.
    let d = sys.d() - (sys.c() * &b) * faer::Scale(ts / 2.0);
    StateSpace::new(
        Domain::Continuous,
        a,
        b,
        c,
        d,
        sys.inputs().to_vec(),
        sys.outputs().to_vec(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lightly damped oscillator with a feedthrough, two inputs.
    fn oscillator() -> StateSpace {
        let w = 2.0 * std::f64::consts::PI * 80.0;
        StateSpace::new(
            Domain::Continuous,
            Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-w * w, -0.02 * w]][i][j]),
            Mat::from_fn(2, 2, |i, j| [[0.0, 0.0], [1.0, -2.0]][i][j]),
            Mat::from_fn(1, 2, |_, j| [3.0, 0.5][j]),
            Mat::from_fn(1, 2, |_, j| [0.25, 0.1][j]),
            vec!["a".into(), "b".into()],
            vec!["y".into()],
        )
        .unwrap()
    }

    #[test]
    fn delayed_zoh_equals_two_held_pieces_per_sample() {
        let sys = oscillator();
        let (ts, tau) = (500e-6, 130e-6);
        let dz = c2d_zoh_delayed(&sys, ts, tau, &[0]).unwrap();
        assert_eq!(dz.nstates(), 3);
        // the same motion integrated piecewise: input 0 holds u(k-1) for tau, then u(k)
        let early = c2d(&sys, tau, Method::Zoh).unwrap();
        let late = c2d(&sys, ts - tau, Method::Zoh).unwrap();
        let cmd = |k: usize| {
            [
                ((k * 7919) % 13) as f64 - 6.0,
                ((k * 104729) % 5) as f64 - 2.0,
            ]
        };
        let mut x = [0.0; 3];
        let mut xr = [0.0, 0.0];
        let mut prev = [0.0, 0.0];
        for k in 0..200 {
            let u = cmd(k);
            // outputs at the sample instant: input 0 still holds prev[0]
            let y: f64 = (0..3).map(|j| dz.c()[(0, j)] * x[j]).sum::<f64>()
                + (0..2).map(|j| dz.d()[(0, j)] * u[j]).sum::<f64>();
            let yr = (0..2).map(|j| sys.c()[(0, j)] * xr[j]).sum::<f64>()
                + sys.d()[(0, 0)] * prev[0]
                + sys.d()[(0, 1)] * u[1];
            assert!(
                (y - yr).abs() < 1e-9 * (1.0 + yr.abs()),
                "k = {k}: {y} vs {yr}"
            );
            let step = |m: &StateSpace, x: [f64; 2], v: [f64; 2]| {
                let mut out = [0.0; 2];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = (0..2)
                        .map(|j| m.a()[(i, j)] * x[j] + m.b()[(i, j)] * v[j])
                        .sum();
                }
                out
            };
            xr = step(&early, xr, [prev[0], u[1]]);
            xr = step(&late, xr, u);
            let mut xn = [0.0; 3];
            for (i, o) in xn.iter_mut().enumerate() {
                *o = (0..3).map(|j| dz.a()[(i, j)] * x[j]).sum::<f64>()
                    + (0..2).map(|j| dz.b()[(i, j)] * u[j]).sum::<f64>();
            }
            x = xn;
            prev = u;
        }
    }

    #[test]
    fn zero_delay_is_plain_zoh_and_bad_delays_are_refused() {
        let sys = oscillator();
        let plain = c2d(&sys, 1e-3, Method::Zoh).unwrap();
        let same = c2d_zoh_delayed(&sys, 1e-3, 0.0, &[0, 1]).unwrap();
        assert_eq!(plain.a(), same.a());
        assert!(c2d_zoh_delayed(&sys, 1e-3, 1e-3, &[0]).is_err());
        assert!(c2d_zoh_delayed(&sys, 1e-3, -1e-6, &[0]).is_err());
        assert!(c2d_zoh_delayed(&sys, 1e-3, 1e-4, &[2]).is_err());
    }
}
