//! Frequency-domain subspace identification after McKelvey, Akçay & Ljung, "Subspace-based
//! multivariable system identification from frequency response data", IEEE TAC 41(7), 1996
//! (below "MAL96"); see also Pintelon & Schoukens, *System Identification: A Frequency Domain
//! Approach* (2nd ed. 2012), §10.
//!
//! Data: `G[k]`, a `p x m` complex matrix (output i, input j) at the frequency `f[k]` in Hz. Three
//! entry points, all returning an [`Identified`] model:
//! - [`identify_equidistant`]: MAL96 Algorithm 1 (IDFT of the FRF to aliased Markov parameters,
//!   block Hankel matrix, SVD), for a discrete grid `f_k = k / (2 M ts)`, `k = 0..=M` (DC to
//!   Nyquist); consistent under noise ([`idft`]);
//! - [`identify_discrete`]: MAL96 Algorithm 2 for arbitrary discrete frequencies
//!   (`z_k = exp(j 2 pi f_k ts)`; LQ of the stacked data, SVD of `L22`) ([`arbitrary`]);
//! - [`identify_continuous`]: Algorithm 2 through the bilinear map `s = alpha (z - 1)/(z + 1)`
//!   (MAL96 §V), returning a continuous model ([`bilinear`]).
//!
//! In every case A and C come from the shift invariance of the extended observability matrix
//! ([`shift`]); B and D then solve a linear least-squares problem on the FRF ([`lsq`]). Unstable
//! poles can be mirrored into the stable region ([`Stability::Reflect`]) or avoided by the
//! zero-padded shift equation ([`Stability::Shift`]). The order can be fixed or chosen from the
//! singular values by a gap rule ([`order`]). Fit measures are in [`fit`].

pub mod arbitrary;
pub mod bilinear;
pub mod fit;
mod householder;
pub mod idft;
mod isometric;
pub mod lsq;
pub mod order;
pub mod shift;
pub mod stability;
pub mod workspace;

use crate::lti::{Domain, LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;
pub use workspace::Workspace;

/// Why an identification cannot be done on the data and settings given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SubspaceError {
    /// The FRF has no inputs or no outputs, or no frequency lines.
    #[error("the FRF has {outputs} output(s), {inputs} input(s) and {lines} line(s); need at least one of each")]
    Empty {
        lines: usize,
        outputs: usize,
        inputs: usize,
    },
    /// The number of FRF matrices differs from the number of frequencies (or weights).
    #[error("{what}: expected {expected} entries (one per frequency), found {found}")]
    LengthMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// An FRF line does not have the shape of the first one (a channel is missing).
    #[error("line {line}: FRF matrix is {found}, expected {expected} (a channel is missing)")]
    ChannelMismatch {
        line: usize,
        expected: String,
        found: String,
    },
    /// A frequency is NaN, infinite or negative, or at/above the Nyquist frequency (discrete).
    #[error("line {line}: frequency {value} Hz {problem}")]
    BadFrequency {
        line: usize,
        value: f64,
        problem: &'static str,
    },
    /// Frequencies must be strictly increasing.
    #[error("line {line}: frequencies are not strictly increasing ({prev} Hz then {value} Hz)")]
    NonIncreasingFrequencies { line: usize, prev: f64, value: f64 },
    /// An FRF entry is NaN or infinite.
    #[error("line {line} ({freq_hz} Hz): FRF entry G{output}{input} is not finite ({value})")]
    NonFiniteFrf {
        line: usize,
        freq_hz: f64,
        output: usize,
        input: usize,
        value: String,
    },
    /// A weight is negative, NaN or infinite, or all weights are zero.
    #[error("line {line}: weight {value} must be finite and >= 0 (and not all zero)")]
    BadWeight { line: usize, value: f64 },
    /// A requested order of zero.
    #[error("model order must be at least 1")]
    ZeroOrder,
    /// The order is larger than the block rows `q` (or the singular values) allow.
    #[error("order {order} is above what the data supports: {reason}")]
    OrderTooHigh { order: usize, reason: String },
    /// Fewer frequency lines than the subspace step needs for the order and `q`.
    #[error("too few frequencies: {lines} line(s), the order {order} with q = {q} block rows needs at least {needed}")]
    TooFewFrequencies {
        lines: usize,
        needed: usize,
        order: usize,
        q: usize,
    },
    /// A setting (q, r, alpha, sample time) is out of range.
    #[error("setting `{name}`: {problem}")]
    BadSetting { name: &'static str, problem: String },
    /// Algorithm 1 needs the grid `f_k = k / (2 M ts)`, `k = 0..=M`.
    #[error("line {line}: {value} Hz is not on the equidistant grid k/(2 M ts) from DC to Nyquist (expected {expected} Hz)")]
    NotEquidistant {
        line: usize,
        value: f64,
        expected: f64,
    },
    /// A pole cannot be moved into the stable region (it lies on the stability boundary).
    #[error("cannot make the model stable: pole {pole} lies on the stability boundary")]
    NotStabilizable { pole: String },
    /// A discrete pole at z = -1 has no continuous image under the bilinear map.
    #[error("the discrete model has a pole at z = -1, which the bilinear map sends to infinity; change alpha")]
    PoleAtMinusOne,
    /// A factorisation failed (SVD or eigenvalues did not converge, singular LS problem).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// The identified matrices do not form a valid model.
    #[error(transparent)]
    Model(#[from] LtiError),
}

/// The model order: fixed, or chosen from the singular values ([`order::select_order`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Order {
    Fixed(usize),
    /// The largest log-gap `sigma_n / sigma_{n+1}` with `sigma_{n+1} < rel_tol sigma_1`.
    Auto {
        rel_tol: f64,
    },
}

/// The direct term D.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedthrough {
    /// D is estimated with B.
    Estimate,
    /// D = 0 in the final least squares. For continuous models the discrete subspace step still
    /// keeps a direct term: a continuous model with D = 0 maps to a discrete one with
    /// `D_d = C (alpha I - A)^-1 B != 0` (see [`bilinear`]).
    Zero,
}

/// Stability enforcement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stability {
    /// The model as estimated (it may be unstable).
    None,
    /// Mirror unstable poles into the stable region (discrete `1/conj(z)`, continuous
    /// `-conj(s)`), then re-solve B and D.
    Reflect,
    /// Zero-padded shift equation (Chui & Maciejowski 1996): stable by construction, but biased
    /// for lightly damped poles.
    Shift,
}

/// Settings shared by the three algorithms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub order: Order,
    /// Block rows of the data matrices. Default `4 n` for a fixed order, 48 for
    /// [`Order::Auto`] (4 x 12 states).
    pub q: Option<usize>,
    pub feedthrough: Feedthrough,
    pub stability: Stability,
}

/// Block rows used with [`Order::Auto`] when `q` is not given.
pub const AUTO_Q: usize = 48;

impl Default for Options {
    fn default() -> Self {
        Self {
            order: Order::Auto { rel_tol: 0.1 },
            q: None,
            feedthrough: Feedthrough::Estimate,
            stability: Stability::Reflect,
        }
    }
}

/// An identified model and the information behind it.
#[derive(Clone, Debug)]
pub struct Identified {
    /// Continuous for [`identify_continuous`], discrete otherwise; default channel names
    /// (`u1..`, `y1..`; rename with [`StateSpace::renamed`]).
    pub model: StateSpace,
    /// Singular values of the subspace step (`L22` or the block Hankel matrix), decreasing.
    pub singular_values: Vec<f64>,
    /// Their relative round-off level ([`order::round_off_floor`]).
    pub floor: f64,
    /// The order used.
    pub order: usize,
    /// The block rows used.
    pub q: usize,
    /// Number of poles mirrored by [`Stability::Reflect`].
    pub reflected: usize,
}

impl Identified {
    /// The model with the data's channel names, in real modal form ([`crate::modal`]) when its A
    /// has one; otherwise as identified, with the reason the modal form failed.
    pub fn named_modal(
        &self,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Result<(StateSpace, Option<LtiError>), LtiError> {
        let named = self.model.renamed(inputs, outputs)?;
        Ok(match crate::modal::modal_form(&named) {
            Ok(m) => (m.sys, None),
            Err(e) => (named, Some(e)),
        })
    }
}

/// Continuous-time settings: the bilinear scaling `alpha` (rad/s), default `omega_max / 3`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousOptions {
    pub common: Options,
    pub alpha: Option<f64>,
}

/// FRF data as given: strictly increasing frequencies (Hz), one `p x m` matrix per line, optional
/// non-negative weights per line (e.g. coherence).
#[derive(Clone, Copy, Debug)]
pub struct FrfData<'a> {
    pub freqs_hz: &'a [f64],
    pub g: &'a [Mat<Complex64>],
    pub weights: Option<&'a [f64]>,
}

impl FrfData<'_> {
    /// Outputs p.
    pub fn noutputs(&self) -> usize {
        self.g.first().map_or(0, |g| g.nrows())
    }
    /// Inputs m.
    pub fn ninputs(&self) -> usize {
        self.g.first().map_or(0, |g| g.ncols())
    }
    /// Frequency lines N.
    pub fn nlines(&self) -> usize {
        self.freqs_hz.len()
    }

    /// Shapes, finiteness, strictly increasing non-negative frequencies, weights.
    pub fn validate(&self) -> Result<(), SubspaceError> {
        let (n, p, m) = (self.nlines(), self.noutputs(), self.ninputs());
        if self.g.len() != n {
            return Err(SubspaceError::LengthMismatch {
                what: "FRF matrices",
                expected: n,
                found: self.g.len(),
            });
        }
        if n == 0 || p == 0 || m == 0 {
            return Err(SubspaceError::Empty {
                lines: n,
                outputs: p,
                inputs: m,
            });
        }
        for (k, (&f, gk)) in self.freqs_hz.iter().zip(self.g).enumerate() {
            if !f.is_finite() || f < 0.0 {
                return Err(SubspaceError::BadFrequency {
                    line: k,
                    value: f,
                    problem: "must be finite and >= 0",
                });
            }
            if k > 0 && f <= self.freqs_hz[k - 1] {
                return Err(SubspaceError::NonIncreasingFrequencies {
                    line: k,
                    prev: self.freqs_hz[k - 1],
                    value: f,
                });
            }
            if gk.nrows() != p || gk.ncols() != m {
                return Err(SubspaceError::ChannelMismatch {
                    line: k,
                    expected: format!("{p} x {m}"),
                    found: format!("{} x {}", gk.nrows(), gk.ncols()),
                });
            }
            for j in 0..m {
                for i in 0..p {
                    let v = gk[(i, j)];
                    if !v.is_finite() {
                        return Err(SubspaceError::NonFiniteFrf {
                            line: k,
                            freq_hz: f,
                            output: i + 1,
                            input: j + 1,
                            value: v.to_string(),
                        });
                    }
                }
            }
        }
        if let Some(w) = self.weights {
            if w.len() != n {
                return Err(SubspaceError::LengthMismatch {
                    what: "weights",
                    expected: n,
                    found: w.len(),
                });
            }
            if let Some(k) = w.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(SubspaceError::BadWeight {
                    line: k,
                    value: w[k],
                });
            }
            if w.iter().all(|&x| x == 0.0) {
                return Err(SubspaceError::BadWeight {
                    line: 0,
                    value: 0.0,
                });
            }
        }
        Ok(())
    }

    /// Weight of line k (1 without weights).
    fn weight(&self, k: usize) -> f64 {
        self.weights.map_or(1.0, |w| w[k])
    }
}

/// The block rows `q` for a fixed order `n` or for automatic selection, checked against the data.
fn block_rows(opts: &Options, data: &FrfData) -> Result<usize, SubspaceError> {
    let q = match (opts.q, opts.order) {
        (Some(q), _) => q,
        (None, Order::Fixed(n)) => 4 * n,
        (None, Order::Auto { .. }) => AUTO_Q,
    };
    if let Order::Fixed(n) = opts.order {
        check_order_for_q(n, q, data.noutputs())?;
    } else if q < 2 {
        return Err(SubspaceError::BadSetting {
            name: "q",
            problem: format!("need at least 2 block rows, found {q}"),
        });
    }
    Ok(q)
}

/// Algorithm 2 factors a real `2 N m x q (m + p)` matrix; it needs at least as many rows as columns.
fn check_enough_lines(data: &FrfData, q: usize, order: Order) -> Result<(), SubspaceError> {
    let (m, p) = (data.ninputs(), data.noutputs());
    let needed = (q * (m + p)).div_ceil(2 * m);
    if data.nlines() < needed {
        return Err(SubspaceError::TooFewFrequencies {
            lines: data.nlines(),
            needed,
            order: match order {
                Order::Fixed(n) => n,
                Order::Auto { .. } => 0,
            },
            q,
        });
    }
    Ok(())
}

/// The shift equation needs `n <= (q - 1) p` and `q > n` (MAL96, Alg. 2 step 4).
fn check_order_for_q(n: usize, q: usize, p: usize) -> Result<(), SubspaceError> {
    if n == 0 {
        return Err(SubspaceError::ZeroOrder);
    }
    if q <= n {
        return Err(SubspaceError::OrderTooHigh {
            order: n,
            reason: format!("the block rows q = {q} must exceed the order"),
        });
    }
    if n > (q - 1) * p {
        return Err(SubspaceError::OrderTooHigh {
            order: n,
            reason: format!("at most (q - 1) p = {} states with q = {q}", (q - 1) * p),
        });
    }
    Ok(())
}

/// The order from the options and the singular values; a fixed order must be supported by the
/// numerical rank (`sigma_n` above the round-off floor of the data matrix).
fn resolve_order(
    order: Order,
    sub: &arbitrary::Subspace,
    q: usize,
    p: usize,
) -> Result<usize, SubspaceError> {
    let sv = &sub.singular_values;
    let n = match order {
        Order::Fixed(n) => n,
        Order::Auto { rel_tol } => {
            order::select_order(&sv[..order::candidates(sv.len())], rel_tol, sub.floor).ok_or_else(
                || SubspaceError::OrderTooHigh {
                    order: 0,
                    reason: "no singular value gap below rel_tol * sigma_1".into(),
                },
            )?
        }
    };
    check_order_for_q(n, q, p)?;
    let rank = order::numerical_rank(sv, sub.floor);
    if n > rank {
        return Err(SubspaceError::OrderTooHigh {
            order: n,
            reason: format!("the singular values have numerical rank {rank}"),
        });
    }
    Ok(n)
}

fn check_ts(ts: f64) -> Result<(), SubspaceError> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(SubspaceError::BadSetting {
            name: "ts",
            problem: format!("sample time must be finite and > 0, found {ts}"),
        })
    }
}

/// Discrete frequencies `omega_k = 2 pi f_k ts` (rad/sample), all below Nyquist (`omega < pi`,
/// or `<= pi` when `allow_nyquist`).
fn discrete_omegas(
    data: &FrfData,
    ts: f64,
    allow_nyquist: bool,
) -> Result<Vec<f64>, SubspaceError> {
    check_ts(ts)?;
    data.freqs_hz
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let w = 2.0 * PI * f * ts;
            let over = if allow_nyquist {
                w > PI * (1.0 + 1e-12)
            } else {
                w >= PI
            };
            if over {
                Err(SubspaceError::BadFrequency {
                    line: k,
                    value: f,
                    problem: "is at or above the Nyquist frequency 1/(2 ts)",
                })
            } else {
                Ok(w)
            }
        })
        .collect()
}

/// The final model and how many poles were mirrored.
struct Fitted {
    model: StateSpace,
    reflected: usize,
}

/// Stability enforcement on A, then B and D by least squares at the points `x_k` (z or s) with
/// per-line weights.
fn finish(
    domain: Domain,
    (a, c): (Mat<f64>, Mat<f64>),
    points: &[Complex64],
    data: &FrfData,
    ls_weights: &[f64],
    opts: &Options,
    ws: &mut Workspace,
) -> Result<Fitted, SubspaceError> {
    let (a, reflected) = match opts.stability {
        Stability::Reflect => stability::reflect(&a, domain)?,
        Stability::None | Stability::Shift => (a, 0),
    };
    let (b, d) = lsq::solve_bd(&a, &c, points, data.g, ls_weights, opts.feedthrough, ws)?;
    let model = StateSpace::with_default_names(domain, a, b, c, d)?;
    if opts.stability != Stability::None {
        stability::check_stable(&model)?;
    }
    Ok(Fitted { model, reflected })
}

/// Per-line LS weights from the data weights.
fn line_weights(data: &FrfData) -> Vec<f64> {
    (0..data.nlines()).map(|k| data.weight(k)).collect()
}

/// MAL96 Algorithm 2 on arbitrary discrete frequencies `f_k` (Hz, `0 <= f_k < 1/(2 ts)`):
/// `z_k = exp(j 2 pi f_k ts)`, LQ of the real-form stacked data (eq. (30)–(33) of MAL96;
/// [`arbitrary`]), SVD of `L22`, A and C by shift invariance, B and D by least squares.
///
/// With [`Feedthrough::Zero`] the last block row of the input matrix is dropped (D = 0 is known
/// for the discrete model itself).
pub fn identify_discrete(
    data: &FrfData,
    ts: f64,
    opts: &Options,
) -> Result<Identified, SubspaceError> {
    identify_discrete_in(&mut Workspace::new(), data, ts, opts)
}

/// [`identify_discrete`] with the large matrices in `ws` (reused across calls).
pub fn identify_discrete_in(
    ws: &mut Workspace,
    data: &FrfData,
    ts: f64,
    opts: &Options,
) -> Result<Identified, SubspaceError> {
    data.validate()?;
    let omegas = discrete_omegas(data, ts, false)?;
    let q = block_rows(opts, data)?;
    check_enough_lines(data, q, opts.order)?;
    let z: Vec<Complex64> = omegas
        .iter()
        .map(|&w| Complex64::from_polar(1.0, w))
        .collect();
    let keep_d = opts.feedthrough == Feedthrough::Estimate;
    let sub = arbitrary::signal_subspace(&z, data, q, keep_d, ws)?;
    let n = resolve_order(opts.order, &sub, q, data.noutputs())?;
    let (a, c) = shift::a_and_c(&sub.basis, n, data.noutputs(), opts.stability)?;
    let fitted = finish(
        Domain::Discrete { ts },
        (a, c),
        &z,
        data,
        &line_weights(data),
        opts,
        ws,
    )?;
    Ok(Identified {
        model: fitted.model,
        floor: sub.floor,
        singular_values: sub.singular_values,
        order: n,
        q,
        reflected: fitted.reflected,
    })
}

/// True if `freqs_hz` is the grid `k / (2 M ts)`, `k = 0..=M` (DC to Nyquist) that
/// [`identify_equidistant`] needs.
pub fn is_full_nyquist_grid(freqs_hz: &[f64], ts: f64) -> bool {
    let omegas: Vec<f64> = freqs_hz.iter().map(|&f| 2.0 * PI * f * ts).collect();
    ts.is_finite() && ts > 0.0 && freqs_hz.len() > 2 && idft::check_grid(&omegas, freqs_hz).is_ok()
}

/// MAL96 Algorithm 1 on the equidistant grid `f_k = k / (2 M ts)`, `k = 0..=M` (DC and Nyquist
/// included): IDFT of the FRF extended to the full circle, block Hankel matrix of `q` block rows
/// and `r` block columns (default `r = 2M - q`, every lag), SVD, shift invariance, then B and D
/// by least squares over the full circle (weight 2 on the interior lines, eq. (19) of MAL96).
///
/// Data weights are not used by this algorithm (its consistency rests on the uniform grid); they
/// are refused.
pub fn identify_equidistant(
    data: &FrfData,
    ts: f64,
    r: Option<usize>,
    opts: &Options,
) -> Result<Identified, SubspaceError> {
    data.validate()?;
    if data.weights.is_some() {
        return Err(SubspaceError::BadSetting {
            name: "weights",
            problem: "Algorithm 1 (equidistant grid) takes no frequency weights; use the arbitrary-grid algorithm".into(),
        });
    }
    let omegas = discrete_omegas(data, ts, true)?;
    idft::check_grid(&omegas, data.freqs_hz)?;
    let big_m = data.nlines() - 1;
    let q = block_rows(opts, data)?;
    let r = r.unwrap_or((2 * big_m).saturating_sub(q));
    if r == 0 || q + r > 2 * big_m {
        return Err(SubspaceError::TooFewFrequencies {
            lines: data.nlines(),
            needed: (q + r.max(1)).div_ceil(2) + 1,
            order: match opts.order {
                Order::Fixed(n) => n,
                Order::Auto { .. } => 0,
            },
            q,
        });
    }
    let sub = idft::signal_subspace(data.g, q, r)?;
    let n = resolve_order(opts.order, &sub, q, data.noutputs())?;
    let (a, c) = shift::a_and_c(&sub.basis, n, data.noutputs(), opts.stability)?;
    let z: Vec<Complex64> = omegas
        .iter()
        .map(|&w| Complex64::from_polar(1.0, w))
        .collect();
    let w: Vec<f64> = (0..=big_m)
        .map(|k| {
            if k == 0 || k == big_m {
                1.0
            } else {
                2f64.sqrt()
            }
        })
        .collect();
    let fitted = finish(
        Domain::Discrete { ts },
        (a, c),
        &z,
        data,
        &w,
        opts,
        &mut Workspace::new(),
    )?;
    Ok(Identified {
        model: fitted.model,
        floor: sub.floor,
        singular_values: sub.singular_values,
        order: n,
        q,
        reflected: fitted.reflected,
    })
}

/// A continuous model from arbitrary frequencies `f_k >= 0` (Hz) through the bilinear map
/// `s = alpha (z - 1)/(z + 1)` (MAL96 §V; [`bilinear`]):
/// 1. `omega_d = 2 atan(2 pi f / alpha)`; `G_d(exp(j omega_d)) = G(j 2 pi f)` is exactly the FRF
///    of an order-n discrete system, so Algorithm 2 gives `A_d`, `C_d` (always with a direct
///    term, whatever [`Feedthrough`] says);
/// 2. `A = alpha (A_d + I)^-1 (A_d - I)`, `C = sqrt(2 alpha) C_d (A_d + I)^-1`;
/// 3. B and D by least squares directly on the continuous data at `s_k = j 2 pi f_k`, where
///    [`Feedthrough::Zero`] applies.
///
/// Default `alpha = omega_max / 3` (rad/s) and `q = 4 n`, robust under noise.
pub fn identify_continuous(
    data: &FrfData,
    opts: &ContinuousOptions,
) -> Result<Identified, SubspaceError> {
    identify_continuous_in(&mut Workspace::new(), data, opts)
}

/// [`identify_continuous`] with the large matrices in `ws` (reused across calls).
pub fn identify_continuous_in(
    ws: &mut Workspace,
    data: &FrfData,
    opts: &ContinuousOptions,
) -> Result<Identified, SubspaceError> {
    data.validate()?;
    let common = &opts.common;
    let omega_max = 2.0 * PI * data.freqs_hz[data.nlines() - 1];
    let alpha = match opts.alpha {
        Some(a) => a,
        None => omega_max / 3.0,
    };
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(SubspaceError::BadSetting {
            name: "alpha",
            problem: format!("must be finite and > 0 rad/s, found {alpha} (a single line at DC gives no default)"),
        });
    }
    let q = block_rows(common, data)?;
    check_enough_lines(data, q, common.order)?;
    let z: Vec<Complex64> = data
        .freqs_hz
        .iter()
        .map(|&f| bilinear::z_of_omega(2.0 * PI * f, alpha))
        .collect();
    let sub = arbitrary::signal_subspace(&z, data, q, true, ws)?;
    let n = resolve_order(common.order, &sub, q, data.noutputs())?;
    let (ad, cd) = shift::a_and_c(&sub.basis, n, data.noutputs(), common.stability)?;
    let (a, c) = bilinear::to_continuous(&ad, &cd, alpha)?;
    let s: Vec<Complex64> = data
        .freqs_hz
        .iter()
        .map(|&f| Complex64::new(0.0, 2.0 * PI * f))
        .collect();
    let fitted = finish(
        Domain::Continuous,
        (a, c),
        &s,
        data,
        &line_weights(data),
        common,
        ws,
    )?;
    Ok(Identified {
        model: fitted.model,
        floor: sub.floor,
        singular_values: sub.singular_values,
        order: n,
        q,
        reflected: fitted.reflected,
    })
}
