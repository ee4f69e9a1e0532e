//! The exact discrete closed loop of a linear controller on the rig's truth model, wired as the
//! simulator runs it ([`crate::sim`], [`crate::experiments::bench::Bench`]): the truth ZOH
//! at the design's period (actuator volts), the controller's commands times the command scale,
//! the output delay `d_y` and input delay `d_u` in whole samples, the feedthrough of the held
//! voltage `v(k-1)`. Per step, from the state `[x; xi; y(k-1..k-d_y); u(k-1..k-d_u); v(k-1)]`:
//!
//! ```text
//! y(k)  = C x + D_u v(k-1) + D_w w(k)        ys(k) = y(k - d_y)
//! u(k)  = C_K xi + D_K ys(k)                 v(k)  = scale u(k - d_u)
//! x(k+1) = A x + B_u v(k) + B_w w(k)         xi(k+1) = A_K xi + B_K ys(k)
//! ```
//!
//! No noise and no amplifier limit: the loop the simulator follows while nothing saturates.

use super::metrics::{pair_metrics, PairMetrics};
use super::{PredictError, PredictSettings};
use crate::experiments::bench::Bench;
use avc_control::linear::LinearController;
use avc_ident::frf::Frf;
use avc_ident::lti::{find_channels, Domain, LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64;
use serde::Serialize;

/// The truth loop's verdict and responses.
#[derive(Clone, Debug, Serialize)]
pub struct TruthLoop {
    /// States of the closed loop (plant, controller, delay lines, held voltage).
    pub states: usize,
    /// Largest eigenvalue modulus of the closed loop.
    pub spectral_radius: f64,
    /// Every eigenvalue strictly inside the unit circle.
    pub stable: bool,
    /// The eigenvalues outside or on the unit circle, `[re, im]`.
    pub unstable_eigenvalues: Vec<[f64; 2]>,
    /// Metrics per output/disturbance pair (closed against the truth's open loop, both the
    /// exact discrete responses).
    pub pairs: Vec<PairMetrics>,
    /// Open- and closed-loop FRF disturbance -> output on the lines.
    #[serde(skip)]
    pub open: Frf,
    #[serde(skip)]
    pub closed: Frf,
}

/// A signal as a linear map of the closed-loop state (`rows x N`) and disturbance (`rows x r`).
struct Signal {
    x: Mat<f64>,
    w: Mat<f64>,
}

impl Signal {
    fn zeros(rows: usize, n: usize, r: usize) -> Self {
        Signal {
            x: Mat::zeros(rows, n),
            w: Mat::zeros(rows, r),
        }
    }
    /// The state block `[at, at + rows)` itself.
    fn state(rows: usize, at: usize, n: usize, r: usize) -> Self {
        let mut s = Self::zeros(rows, n, r);
        for i in 0..rows {
            s.x[(i, at + i)] = 1.0;
        }
        s
    }
    /// `m * self`.
    fn times(&self, m: &Mat<f64>) -> Self {
        Signal {
            x: m * &self.x,
            w: m * &self.w,
        }
    }
    fn plus(&self, o: &Signal) -> Self {
        Signal {
            x: &self.x + &o.x,
            w: &self.w + &o.w,
        }
    }
}

fn columns(m: &Mat<f64>, cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), cols.len(), |i, j| m[(i, cols[j])])
}

fn rows(m: &Mat<f64>, rows: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), m.ncols(), |i, j| m[(rows[i], j)])
}

fn positions(names: &[String], wanted: &[String], what: &str) -> Result<Vec<usize>, PredictError> {
    let wanted: Vec<&str> = wanted.iter().map(String::as_str).collect();
    find_channels(names, &wanted).map_err(|u| PredictError::MissingChannel {
        which: "the rig's truth model",
        pair: format!("{what} {}", u.name),
        available: u.available,
    })
}

/// The closed loop (disturbances -> measured outputs, discrete) and the open loop of the same
/// channels, on the truth model of the bench `ctx` (an `ExperimentContext` dereferences to
/// one) with `controller` (its inputs the measured outputs,
/// its outputs the actuators, in the setup's order).
pub fn truth_closed_loop(
    ctx: &Bench,
    controller: &LinearController,
) -> Result<(StateSpace, StateSpace), PredictError> {
    let plant = ctx.plant();
    let setup = ctx.setup();
    let Domain::Discrete { ts } = plant.domain() else {
        return Err(LtiError::WrongDomain {
            operation: "truth_closed_loop",
            needed: "discrete",
        }
        .into());
    };
    if (controller.ts() - ts).abs() > 1e-12 * ts {
        return Err(PredictError::SampleTime {
            measured: ts,
            controller: controller.ts(),
        });
    }
    let act = positions(plant.inputs(), &setup.actuators, "input")?;
    let dist = positions(plant.inputs(), &setup.disturbances, "input")?;
    let meas = positions(plant.outputs(), &setup.measured, "output")?;
    let k = controller.state_space();
    let (m, p, r) = (act.len(), meas.len(), dist.len());
    if controller.shape() != (m, p) {
        return Err(PredictError::ControllerShape {
            expected: format!("{m} x {p}"),
            found: format!("{} x {}", k.noutputs(), k.ninputs()),
        });
    }
    let (a, b, c, d) = (plant.a(), plant.b(), plant.c(), plant.d());
    let bu = columns(b, &act);
    let bw = columns(b, &dist);
    let cm = rows(c, &meas);
    let du = columns(&rows(d, &meas), &act);
    let dw = columns(&rows(d, &meas), &dist);
    let (dy, dl) = (setup.output_delay, setup.input_delay);
    let held = du.norm_max() > 0.0;
    let (nx, nk) = (plant.nstates(), k.nstates());
    let (o_k, o_y) = (nx, nx + nk);
    let o_u = o_y + dy * p;
    let o_v = o_u + dl * m;
    let n = o_v + if held { m } else { 0 };
    // signals
    let mut y = Signal::state(nx, 0, n, r).times(&cm);
    y.w = dw.clone();
    if held {
        y = y.plus(&Signal::state(m, o_v, n, r).times(&du));
    }
    let ys = if dy == 0 {
        Signal {
            x: y.x.clone(),
            w: y.w.clone(),
        }
    } else {
        Signal::state(p, o_y + (dy - 1) * p, n, r)
    };
    let u = Signal::state(nk, o_k, n, r)
        .times(k.c())
        .plus(&ys.times(k.d()));
    let scale = Mat::<f64>::identity(m, m) * faer::Scale(ctx.command_scale());
    let v = if dl == 0 {
        u.times(&scale)
    } else {
        Signal::state(m, o_u + (dl - 1) * m, n, r).times(&scale)
    };
    // next state, block rows
    let mut next = Signal::zeros(n, n, r);
    let mut put = |at: usize, s: &Signal| {
        for i in 0..s.x.nrows() {
            for j in 0..n {
                next.x[(at + i, j)] += s.x[(i, j)];
            }
            for j in 0..r {
                next.w[(at + i, j)] += s.w[(i, j)];
            }
        }
    };
    let mut xs = Signal::state(nx, 0, n, r).times(a).plus(&v.times(&bu));
    xs.w = &xs.w + &bw;
    put(0, &xs);
    put(
        o_k,
        &Signal::state(nk, o_k, n, r)
            .times(k.a())
            .plus(&ys.times(k.b())),
    );
    for l in 0..dy {
        let s = if l == 0 {
            Signal {
                x: y.x.clone(),
                w: y.w.clone(),
            }
        } else {
            Signal::state(p, o_y + (l - 1) * p, n, r)
        };
        put(o_y + l * p, &s);
    }
    for l in 0..dl {
        let s = if l == 0 {
            Signal {
                x: u.x.clone(),
                w: u.w.clone(),
            }
        } else {
            Signal::state(m, o_u + (l - 1) * m, n, r)
        };
        put(o_u + l * m, &s);
    }
    if held {
        put(o_v, &v);
    }
    let names = |list: &[String]| list.to_vec();
    let closed = StateSpace::new(
        Domain::Discrete { ts },
        next.x,
        next.w,
        y.x,
        y.w,
        names(&setup.disturbances),
        names(&setup.measured),
    )?;
    let open = StateSpace::new(
        Domain::Discrete { ts },
        a.clone(),
        bw,
        cm,
        dw,
        names(&setup.disturbances),
        names(&setup.measured),
    )?;
    Ok((closed, open))
}

fn frf(sys: &StateSpace, freqs_hz: &[f64]) -> Result<Frf, PredictError> {
    let h = sys.freqresp(freqs_hz)?;
    Ok(Frf::new(
        freqs_hz.to_vec(),
        sys.outputs().to_vec(),
        sys.inputs().to_vec(),
        h,
        None,
    )?)
}

/// The truth loop of `controller` on `ctx` (see the module documentation): eigenvalues and, on
/// the lines `freqs_hz` (below the Nyquist frequency), the closed- and open-loop FRF and the
/// metrics of `settings`.
pub fn truth_loop(
    ctx: &Bench,
    controller: &LinearController,
    freqs_hz: &[f64],
    settings: &PredictSettings,
) -> Result<TruthLoop, PredictError> {
    let (closed_sys, open_sys) = truth_closed_loop(ctx, controller)?;
    let eig: Vec<Complex64> = closed_sys
        .a()
        .eigenvalues()
        .map_err(|_| PredictError::Lti(LtiError::Eigen))?;
    let spectral_radius = eig.iter().fold(0.0f64, |r, z| r.max(z.norm()));
    let mut unstable: Vec<Complex64> = eig.into_iter().filter(|z| z.norm() >= 1.0).collect();
    unstable.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(x.im.total_cmp(&y.im)));
    let open = frf(&open_sys, freqs_hz)?;
    let closed = frf(&closed_sys, freqs_hz)?;
    let pairs = pair_metrics(&open, &closed, settings)?;
    Ok(TruthLoop {
        states: closed_sys.nstates(),
        spectral_radius,
        stable: spectral_radius < 1.0,
        unstable_eigenvalues: unstable.iter().map(|z| [z.re, z.im]).collect(),
        pairs,
        open,
        closed,
    })
}
