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
