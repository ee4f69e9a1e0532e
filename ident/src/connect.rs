//! Interconnections of state-space models of one domain: the series connection and the block
//! diagonal (parallel, unconnected) append.
//!
//! Conventions: in `series(first, then)` the outputs of `first` drive the inputs of `then`
//! one to one (`then.ninputs() == first.noutputs()`); the state is `[x_first; x_then]`:
//! `A = [[A1, 0], [B2 C1, A2]]`, `B = [B1; B2 D1]`, `C = [D2 C1, C2]`, `D = D2 D1`
//! (the product `G2(s) G1(s)`). The result carries the inputs of `first` and the outputs of
//! `then`.

use crate::lti::{Domain, LtiError, StateSpace};
use faer::Mat;

/// Why two models cannot be connected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConnectError {
    /// The models live in different domains or at different sample times.
    #[error("cannot connect a {0} model to a {1} model")]
    Domain(String, String),
    /// The outputs of the first model do not match the inputs of the second.
    #[error(
        "series connection: the first model has {outputs} outputs, the second {inputs} inputs"
    )]
    Size { outputs: usize, inputs: usize },
    /// The result is not a valid model.
    #[error(transparent)]
    Lti(#[from] LtiError),
}

fn domain_name(d: Domain) -> String {
    match d {
        Domain::Continuous => "continuous".into(),
        Domain::Discrete { ts } => format!("discrete (ts = {ts} s)"),
    }
}

fn same_domain(a: &StateSpace, b: &StateSpace) -> Result<(), ConnectError> {
    let same = match (a.domain(), b.domain()) {
        (Domain::Continuous, Domain::Continuous) => true,
        (Domain::Discrete { ts: t1 }, Domain::Discrete { ts: t2 }) => {
            (t1 - t2).abs() <= 1e-12 * t1.abs()
        }
        _ => false,
    };
    if same {
        Ok(())
    } else {
        Err(ConnectError::Domain(
            domain_name(a.domain()),
            domain_name(b.domain()),
        ))
    }
}

/// `then(first(u))`: the outputs of `first` into the inputs of `then` (module documentation).
pub fn series(first: &StateSpace, then: &StateSpace) -> Result<StateSpace, ConnectError> {
    same_domain(first, then)?;
    if first.noutputs() != then.ninputs() {
        return Err(ConnectError::Size {
            outputs: first.noutputs(),
            inputs: then.ninputs(),
        });
    }
    let (n1, n2) = (first.nstates(), then.nstates());
    let (m, p) = (first.ninputs(), then.noutputs());
    let (a1, b1, c1, d1) = (first.a(), first.b(), first.c(), first.d());
    let (a2, b2, c2, d2) = (then.a(), then.b(), then.c(), then.d());
    let b2c1 = b2 * c1;
    let b2d1 = b2 * d1;
    let d2c1 = d2 * c1;
    let a = Mat::from_fn(n1 + n2, n1 + n2, |i, j| match (i < n1, j < n1) {
        (true, true) => a1[(i, j)],
        (true, false) => 0.0,
        (false, true) => b2c1[(i - n1, j)],
        (false, false) => a2[(i - n1, j - n1)],
    });
    let b = Mat::from_fn(n1 + n2, m, |i, j| {
        if i < n1 {
            b1[(i, j)]
        } else {
            b2d1[(i - n1, j)]
        }
    });
    let c = Mat::from_fn(p, n1 + n2, |i, j| {
        if j < n1 {
            d2c1[(i, j)]
        } else {
            c2[(i, j - n1)]
        }
    });
    let d = d2 * d1;
    Ok(StateSpace::new(
        first.domain(),
        a,
        b,
        c,
        d,
        first.inputs().to_vec(),
        then.outputs().to_vec(),
    )?)
}

/// The block-diagonal append of `parts`: inputs and outputs concatenated in order, no coupling.
/// Channel names are those of the parts (they must stay distinct).
pub fn append(parts: &[StateSpace]) -> Result<StateSpace, ConnectError> {
    let Some(first) = parts.first() else {
        return Err(ConnectError::Size {
            outputs: 0,
            inputs: 0,
        });
    };
    for p in &parts[1..] {
        same_domain(first, p)?;
    }
    let n: usize = parts.iter().map(StateSpace::nstates).sum();
    let m: usize = parts.iter().map(StateSpace::ninputs).sum();
    let p: usize = parts.iter().map(StateSpace::noutputs).sum();
    let (mut a, mut b) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, m));
    let (mut c, mut d) = (Mat::<f64>::zeros(p, n), Mat::<f64>::zeros(p, m));
    let (mut r, mut s, mut q) = (0, 0, 0);
    let mut inputs = Vec::with_capacity(m);
    let mut outputs = Vec::with_capacity(p);
    for part in parts {
        let (ni, mi, pi) = (part.nstates(), part.ninputs(), part.noutputs());
        for i in 0..ni {
            for j in 0..ni {
                a[(r + i, r + j)] = part.a()[(i, j)];
            }
            for j in 0..mi {
                b[(r + i, s + j)] = part.b()[(i, j)];
            }
        }
        for i in 0..pi {
            for j in 0..ni {
                c[(q + i, r + j)] = part.c()[(i, j)];
            }
            for j in 0..mi {
                d[(q + i, s + j)] = part.d()[(i, j)];
            }
        }
        inputs.extend_from_slice(part.inputs());
        outputs.extend_from_slice(part.outputs());
        (r, s, q) = (r + ni, s + mi, q + pi);
    }
    Ok(StateSpace::new(
        first.domain(),
        a,
        b,
        c,
        d,
        inputs,
        outputs,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    fn first_order(pole: f64, gain: f64, name_in: &str, name_out: &str) -> StateSpace {
        StateSpace::new(
            Domain::Continuous,
            Mat::from_fn(1, 1, |_, _| -pole),
            Mat::from_fn(1, 1, |_, _| pole * gain),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::zeros(1, 1),
            vec![name_in.into()],
            vec![name_out.into()],
        )
        .unwrap()
    }

    #[test]
    fn series_is_the_product_of_the_frequency_responses() {
        let g1 = first_order(10.0, 2.0, "u", "v");
        let mut g2 = first_order(100.0, 0.5, "v", "y");
        // a feedthrough in the second model
        g2 = StateSpace::new(
            Domain::Continuous,
            g2.a().clone(),
            g2.b().clone(),
            g2.c().clone(),
            Mat::from_fn(1, 1, |_, _| 0.3),
            vec!["v".into()],
            vec!["y".into()],
        )
        .unwrap();
        let s = series(&g1, &g2).unwrap();
        assert_eq!(s.inputs(), ["u"]);
        assert_eq!(s.outputs(), ["y"]);
        let f = [0.5, 3.0, 40.0];
        let (h1, h2, hs) = (
            g1.freqresp(&f).unwrap(),
            g2.freqresp(&f).unwrap(),
            s.freqresp(&f).unwrap(),
        );
        for k in 0..f.len() {
            let want: Complex64 = h2[k][(0, 0)] * h1[k][(0, 0)];
            assert!((hs[k][(0, 0)] - want).norm() < 1e-12 * want.norm());
        }
    }

    #[test]
    fn append_keeps_the_parts_apart_and_sizes_are_checked() {
        let g = append(&[
            first_order(1.0, 1.0, "a", "x"),
            first_order(2.0, 3.0, "b", "y"),
        ])
        .unwrap();
        assert_eq!((g.nstates(), g.ninputs(), g.noutputs()), (2, 2, 2));
        let h = g.freqresp(&[0.0]).unwrap();
        assert!((h[0][(1, 1)].re - 3.0).abs() < 1e-12 && h[0][(0, 1)].norm() == 0.0);
        let two = g.clone();
        assert!(matches!(
            series(&first_order(1.0, 1.0, "u", "v"), &two),
            Err(ConnectError::Size { .. })
        ));
    }
}
