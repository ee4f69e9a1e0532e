//! The repetitive internal model of the paper (section 2.1): the operator `Gamma(q^-1)` built from
//! the disturbance generator, and the augmented system of eq. (6) that it produces.
//!
//! Conventions:
//! - the disturbance generator is `w(k+1) = Sd w(k)`, `d(k) = E w(k)` (eq. 2). A continuous
//!   generator `dw/dt = S w` (the paper's Appendix A prints S this way) is discretised as
//!   `Sd = expm(S ts)` (REFERENCE §9 item 12);
//! - `Gamma(q^-1) = 1 + sum_{i=1}^{n_w} alpha_i q^-i` (eq. 3), the characteristic polynomial of the
//!   selected modes of `Sd`, so `Gamma(q^-1) d(k) = 0` for every d the selected modes generate;
//! - the augmented state is `X(k) = [x_f(k); y(k-1); ...; y(k-n_w)]` with `x_f = Gamma(q^-1) x`
//!   and the input is `u_f = Gamma(q^-1) u` (eq. 4-6).
//!
//! A subset of the generator's modes may be selected (REFERENCE §9 item 10: the paper's 8-state
//! Kalman covariance implies a 2-state internal model, the 16.53 Hz pair `osc103.86`).

use avc_ident::discretize::expm;
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;
use num_complex::Complex64;

/// Relative smallest singular value below which a rank test fails.
pub const RANK_TOL: f64 = 1e-10;

/// Why an internal model or its augmented system cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InternalModelError {
    /// The plant must be discrete for the augmented system.
    #[error("the plant must be a discrete-time model (discretise it first)")]
    PlantNotDiscrete,
    /// A discrete disturbance generator has another sample time than the plant.
    #[error("disturbance generator sample time {found} s differs from the plant's {expected} s")]
    SampleTimeMismatch { expected: f64, found: f64 },
    /// A mode label that matches no mode of the generator.
    #[error("internal-model mode `{label}` not found (the generator has: {available})")]
    UnknownMode { label: String, available: String },
    /// A mode label that is not `osc<rad/s>` or `real<rad/s>`.
    #[error("internal-model mode `{0}`: expected `osc<rad/s>` (oscillatory pair) or `real<rad/s>` (real pole)")]
    BadModeLabel(String),
    /// No mode selected.
    #[error("the internal model selects no mode")]
    Empty,
    /// `first-mode` must be resolved against the plant before the generator is searched.
    #[error("internal model `first-mode` needs the design plant's first mode (resolve it first)")]
    Unresolved,
    /// The plant has no oscillatory mode to place the internal model at.
    #[error("internal model `first-mode`: the plant has no oscillatory mode")]
    NoPlantMode,
    /// The eigenvalue or singular value solver failed.
    #[error("{0}: eigenvalue/singular value computation did not converge")]
    Numerics(&'static str),
    /// Remark 2 violated: the plant has a transmission zero at a root of Gamma.
    #[error("Remark 2 violated: the plant has a transmission zero at the Gamma root z = {root} (relative sigma_min {sigma_min:.3e})")]
    TransmissionZeroAtGammaRoot { root: Complex64, sigma_min: f64 },
    /// The augmented pair (A_aug, B_aug) loses controllability at an eigenvalue (PBH test).
    #[error("augmented system not controllable at z = {eigenvalue} (PBH relative sigma_min {sigma_min:.3e})")]
    NotControllable {
        eigenvalue: Complex64,
        sigma_min: f64,
    },
    /// The augmented pair (C_aug, A_aug) loses observability at an eigenvalue (PBH test).
    #[error("augmented system not observable at z = {eigenvalue} (PBH relative sigma_min {sigma_min:.3e})")]
    NotObservable {
        eigenvalue: Complex64,
        sigma_min: f64,
    },
}

/// Which modes of the disturbance generator the internal model contains.
#[derive(Clone, Debug, PartialEq)]
pub enum ModeSelection {
    /// Every mode (`full`, the paper's 12th-order generator: 18 augmented states).
    Full,
    /// The listed modes, by label: `osc<w>` for the pair with continuous poles `s = sigma +- j w`
    /// (w in rad/s), `real<sigma>` for the real pole `s = -sigma`. A label matches within 0.5 %.
    /// Labels name one generator's modes: use them for a design on a known generator.
    Modes(Vec<String>),
    /// The oscillatory pairs nearest the given frequencies (Hz; `nearest:16.1,77`), one pair per
    /// frequency: a selection that carries to another beam's generator.
    Nearest(Vec<f64>),
    /// The oscillatory pair nearest the design plant's first (lowest) oscillatory mode
    /// (`first-mode`, the default): the design resolves it to [`ModeSelection::Nearest`].
    FirstPlantMode,
    /// No internal model (`none`): `Gamma = 1`, the augmented system is the plant itself.
    None,
}

impl ModeSelection {
    /// The reference's default (REFERENCE §9 item 10): the 103.86 rad/s (16.53 Hz) pair.
    pub fn paper_default() -> Self {
        ModeSelection::Modes(vec!["osc103.86".to_string()])
    }

    /// Parse `full`, `none`, `first-mode`, `nearest:<Hz>[,<Hz>...]` or a comma-separated list of
    /// labels.
    pub fn parse(s: &str) -> Result<Self, InternalModelError> {
        let s = s.trim();
        match s {
            "full" => return Ok(ModeSelection::Full),
            "none" => return Ok(ModeSelection::None),
            "first-mode" => return Ok(ModeSelection::FirstPlantMode),
            _ => {}
        }
        if let Some(list) = s.strip_prefix("nearest:") {
            let freqs: Vec<f64> = list
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| InternalModelError::BadModeLabel(s.to_string()))?;
            if freqs.is_empty() || freqs.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
                return Err(InternalModelError::BadModeLabel(s.to_string()));
            }
            return Ok(ModeSelection::Nearest(freqs));
        }
        let labels: Vec<String> = s
            .split(',')
            .map(|t| t.trim().to_string())
            .filter(|t| !t.is_empty())
            .collect();
        for l in &labels {
            parse_label(l)?;
        }
        if labels.is_empty() {
            return Err(InternalModelError::Empty);
        }
        Ok(ModeSelection::Modes(labels))
    }

    /// The text form (the inverse of [`ModeSelection::parse`]).
    pub fn label(&self) -> String {
        match self {
            ModeSelection::Full => "full".to_string(),
            ModeSelection::Modes(l) => l.join(","),
            ModeSelection::Nearest(f) => format!(
                "nearest:{}",
                f.iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            ),
            ModeSelection::FirstPlantMode => "first-mode".to_string(),
            ModeSelection::None => "none".to_string(),
        }
    }
}

/// A mode of the discretised generator: its discrete poles (one or a conjugate pair).
#[derive(Clone, Debug)]
pub struct GeneratorMode {
    /// `osc<w>` or `real<sigma>` with w, sigma in rad/s (2 decimals, trailing zeros trimmed).
    pub label: String,
    /// The discrete poles `z = exp(s ts)` (one real pole, or `z` and its conjugate).
    pub poles: Vec<Complex64>,
}

enum LabelKind {
    Osc(f64),
    Real(f64),
}

fn parse_label(l: &str) -> Result<LabelKind, InternalModelError> {
    let bad = || InternalModelError::BadModeLabel(l.to_string());
    let (kind, num): (fn(f64) -> LabelKind, &str) = if let Some(r) = l.strip_prefix("osc") {
        (LabelKind::Osc, r)
    } else if let Some(r) = l.strip_prefix("real") {
        (LabelKind::Real, r)
    } else {
        return Err(bad());
    };
    let v: f64 = num.parse().map_err(|_| bad())?;
    if !(v.is_finite() && v > 0.0) {
        return Err(bad());
    }
    Ok(kind(v))
}

fn trim_number(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// The modes of a discrete generator matrix `sd` (sample time `ts`): real poles first, then
/// the oscillatory pairs, each by increasing continuous frequency.
pub fn generator_modes(sd: &Mat<f64>, ts: f64) -> Result<Vec<GeneratorMode>, InternalModelError> {
    let mut z = sd
        .eigenvalues()
        .map_err(|_| InternalModelError::Numerics("generator eigenvalues"))?;
    z.sort_by(|a, b| {
        let (sa, sb) = (a.ln() / ts, b.ln() / ts);
        (sa.im.abs(), sa.norm(), sa.im)
            .partial_cmp(&(sb.im.abs(), sb.norm(), sb.im))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut modes = Vec::new();
    let mut used = vec![false; z.len()];
    for i in 0..z.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let s = z[i].ln() / ts;
        if z[i].im.abs() <= 1e-12 * z[i].norm().max(1e-300) {
            modes.push(GeneratorMode {
                label: format!("real{}", trim_number(-s.re)),
                poles: vec![Complex64::new(z[i].re, 0.0)],
            });
        } else {
            // the conjugate partner: the closest unused eigenvalue to conj(z)
            let partner = (0..z.len()).filter(|&j| !used[j]).min_by(|&a, &b| {
                (z[a] - z[i].conj())
                    .norm()
                    .partial_cmp(&(z[b] - z[i].conj()).norm())
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            if let Some(j) = partner {
                used[j] = true;
            }
            let zp = if z[i].im > 0.0 { z[i] } else { z[i].conj() };
            modes.push(GeneratorMode {
                label: format!("osc{}", trim_number(s.im.abs())),
                poles: vec![zp, zp.conj()],
            });
        }
    }
    Ok(modes)
}

/// `Gamma(q^-1) = 1 + sum alpha_i q^-i` (eq. 3) of a set of discrete modes.
#[derive(Clone, Debug, PartialEq)]
pub struct InternalModel {
    /// `[1, alpha_1, ..., alpha_{n_w}]`.
    pub coeffs: Vec<f64>,
    /// The roots of `Gamma(z) = z^{n_w} + sum alpha_i z^{n_w-i}`.
    pub roots: Vec<Complex64>,
    /// Labels of the selected modes.
    pub modes: Vec<String>,
}

impl InternalModel {
    /// Build Gamma from the disturbance generator `dist` (continuous: `Sd = expm(S ts)`;
    /// discrete: its own A, sample time `ts`) and a mode selection.
    pub fn from_generator(
        dist: &StateSpace,
        ts: f64,
        selection: &ModeSelection,
    ) -> Result<Self, InternalModelError> {
        let sd = match dist.domain() {
            Domain::Continuous => expm(&(dist.a() * faer::Scale(ts))),
            Domain::Discrete { ts: t } => {
                if (t - ts).abs() > 1e-12 * ts {
                    return Err(InternalModelError::SampleTimeMismatch {
                        expected: ts,
                        found: t,
                    });
                }
                dist.a().clone()
            }
        };
        let all = generator_modes(&sd, ts)?;
        let chosen: Vec<&GeneratorMode> = match selection {
            ModeSelection::None => {
                return Ok(InternalModel {
                    coeffs: vec![1.0],
                    roots: Vec::new(),
                    modes: Vec::new(),
                })
            }
            ModeSelection::Full => all.iter().collect(),
            ModeSelection::Modes(labels) => labels
                .iter()
                .map(|l| find_mode(&all, l))
                .collect::<Result<_, _>>()?,
            ModeSelection::Nearest(freqs) => {
                let mut chosen: Vec<&GeneratorMode> = Vec::new();
                for &f in freqs {
                    let m = nearest_pair(&all, f, ts).ok_or_else(|| {
                        InternalModelError::UnknownMode {
                            label: format!("nearest:{f}"),
                            available: labels(&all),
                        }
                    })?;
                    if !chosen.iter().any(|c| c.label == m.label) {
                        chosen.push(m);
                    }
                }
                chosen
            }
            ModeSelection::FirstPlantMode => return Err(InternalModelError::Unresolved),
        };
        if chosen.is_empty() {
            return Err(InternalModelError::Empty);
        }
        let roots: Vec<Complex64> = chosen.iter().flat_map(|m| m.poles.clone()).collect();
        Ok(InternalModel {
            coeffs: poly_from_roots(&roots),
            roots,
            modes: chosen.iter().map(|m| m.label.clone()).collect(),
        })
    }

    /// Order n_w of Gamma.
    pub fn order(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// Impulse response `g_0 = 1, g_1, ...` of `1 / Gamma(q^-1)`, `len` samples:
    /// `g_j = -sum_{i=1}^{min(j, n_w)} alpha_i g_{j-i}`.
    pub fn inverse_impulse_response(&self, len: usize) -> Vec<f64> {
        let mut g = vec![0.0; len];
        for j in 0..len {
            let mut v = if j == 0 { 1.0 } else { 0.0 };
            for i in 1..=self.order().min(j) {
                v -= self.coeffs[i] * g[j - i];
            }
            g[j] = v;
        }
        g
    }
}

fn find_mode<'a>(
    all: &'a [GeneratorMode],
    label: &str,
) -> Result<&'a GeneratorMode, InternalModelError> {
    let want = parse_label(label)?;
    let value = |m: &GeneratorMode| -> Option<f64> {
        match (&want, parse_label(&m.label).ok()?) {
            (LabelKind::Osc(_), LabelKind::Osc(v)) | (LabelKind::Real(_), LabelKind::Real(v)) => {
                Some(v)
            }
            _ => None,
        }
    };
    let target = match want {
        LabelKind::Osc(v) | LabelKind::Real(v) => v,
    };
    all.iter()
        .filter_map(|m| value(m).map(|v| (m, (v - target).abs())))
        .filter(|(_, d)| *d <= 5e-3 * target)
        .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal))
        .map(|(m, _)| m)
        .ok_or_else(|| InternalModelError::UnknownMode {
            label: label.to_string(),
            available: labels(all),
        })
}

fn labels(all: &[GeneratorMode]) -> String {
    all.iter()
        .map(|m| m.label.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The oscillatory pair whose continuous frequency `|Im s| / 2 pi` is nearest `f_hz`.
fn nearest_pair(all: &[GeneratorMode], f_hz: f64, ts: f64) -> Option<&GeneratorMode> {
    let freq = |m: &GeneratorMode| (m.poles[0].ln() / ts).im.abs() / (2.0 * std::f64::consts::PI);
    all.iter()
        .filter(|m| m.poles.len() == 2)
        .min_by(|a, b| (freq(a) - f_hz).abs().total_cmp(&(freq(b) - f_hz).abs()))
}

/// Real coefficients `[1, c_1, ..., c_n]` of `prod (z - r_i)` (roots closed under conjugation).
fn poly_from_roots(roots: &[Complex64]) -> Vec<f64> {
    let mut c = vec![Complex64::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// The augmented system of eq. (6): `X(k+1) = A_aug X(k) + B_aug u_f(k)`, `y(k) = C_aug X(k)`.
#[derive(Clone, Debug)]
pub struct AugmentedSystem {
    /// `(n + p n_w) x (n + p n_w)`.
    pub a: Mat<f64>,
    /// `(n + p n_w) x m`.
    pub b: Mat<f64>,
    /// `p x (n + p n_w)`.
    pub c: Mat<f64>,
    /// Plant state count n.
    pub n_plant: usize,
    /// The internal model it embeds.
    pub gamma: InternalModel,
    /// Smallest relative PBH singular values found (controllability, observability).
    pub pbh_margins: (f64, f64),
}

impl AugmentedSystem {
    /// Build eq. (6) from a discrete plant (inputs = the control inputs only, `D = 0` assumed) and
    /// Gamma, checking Remark 2 and the PBH controllability/observability of the result.
    pub fn new(plant: &StateSpace, gamma: InternalModel) -> Result<Self, InternalModelError> {
        if !matches!(plant.domain(), Domain::Discrete { .. }) {
            return Err(InternalModelError::PlantNotDiscrete);
        }
        check_remark2(plant, &gamma)?;
        let (n, m, p, nw) = (
            plant.nstates(),
            plant.ninputs(),
            plant.noutputs(),
            gamma.order(),
        );
        let na = n + p * nw;
        let mut a = Mat::<f64>::zeros(na, na);
        let mut c = Mat::<f64>::zeros(p, na);
        for i in 0..n {
            for j in 0..n {
                a[(i, j)] = plant.a()[(i, j)];
            }
        }
        for r in 0..p {
            for j in 0..n {
                if nw > 0 {
                    a[(n + r, j)] = plant.c()[(r, j)];
                }
                c[(r, j)] = plant.c()[(r, j)];
            }
            for i in 1..=nw {
                a[(n + r, n + (i - 1) * p + r)] = -gamma.coeffs[i];
                c[(r, n + (i - 1) * p + r)] = -gamma.coeffs[i];
            }
        }
        for blk in 1..nw {
            for r in 0..p {
                a[(n + blk * p + r, n + (blk - 1) * p + r)] = 1.0;
            }
        }
        let b = Mat::from_fn(na, m, |i, j| if i < n { plant.b()[(i, j)] } else { 0.0 });
        let pbh_margins = pbh_check(&a, &b, &c)?;
        Ok(AugmentedSystem {
            a,
            b,
            c,
            n_plant: n,
            gamma,
            pbh_margins,
        })
    }

    /// Number of augmented states `n + p n_w`.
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
}

fn to_complex(m: &Mat<f64>) -> Mat<Complex64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| Complex64::new(m[(i, j)], 0.0))
}

/// Smallest singular value of `m` divided by its largest (0 for a zero matrix).
fn relative_sigma_min(m: &Mat<Complex64>) -> Result<f64, InternalModelError> {
    let s = m
        .singular_values()
        .map_err(|_| InternalModelError::Numerics("rank test"))?;
    let max = s.iter().cloned().fold(0.0, f64::max);
    let min = s.iter().cloned().fold(f64::INFINITY, f64::min);
    Ok(if max > 0.0 { min / max } else { 0.0 })
}

/// Remark 2: `[[zI - A, B], [-C, 0]]` has full rank at every root z of Gamma.
fn check_remark2(plant: &StateSpace, gamma: &InternalModel) -> Result<(), InternalModelError> {
    let (n, m, p) = (plant.nstates(), plant.ninputs(), plant.noutputs());
    let a = to_complex(plant.a());
    for &z in &gamma.roots {
        let r = Mat::from_fn(n + p, n + m, |i, j| match (i < n, j < n) {
            (true, true) => (if i == j { z } else { Complex64::new(0.0, 0.0) }) - a[(i, j)],
            (true, false) => Complex64::new(plant.b()[(i, j - n)], 0.0),
            (false, true) => Complex64::new(-plant.c()[(i - n, j)], 0.0),
            (false, false) => Complex64::new(0.0, 0.0),
        });
        let s = relative_sigma_min(&r)?;
        if s < RANK_TOL {
            return Err(InternalModelError::TransmissionZeroAtGammaRoot {
                root: z,
                sigma_min: s,
            });
        }
    }
    Ok(())
}

/// PBH tests at every eigenvalue of A: rank `[zI - A, B]` and rank `[zI - A; C]` equal to n.
/// Returns the smallest relative sigma_min of each.
fn pbh_check(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> Result<(f64, f64), InternalModelError> {
    let n = a.nrows();
    let eig = a
        .eigenvalues()
        .map_err(|_| InternalModelError::Numerics("augmented eigenvalues"))?;
    let ac = to_complex(a);
    let shifted = |z: Complex64, i: usize, j: usize| {
        (if i == j { z } else { Complex64::new(0.0, 0.0) }) - ac[(i, j)]
    };
    let (mut ctrb, mut obsv) = (f64::INFINITY, f64::INFINITY);
    for &z in &eig {
        let mc = Mat::from_fn(n, n + b.ncols(), |i, j| {
            if j < n {
                shifted(z, i, j)
            } else {
                Complex64::new(b[(i, j - n)], 0.0)
            }
        });
        let s = relative_sigma_min(&mc)?;
        if s < RANK_TOL {
            return Err(InternalModelError::NotControllable {
                eigenvalue: z,
                sigma_min: s,
            });
        }
        ctrb = ctrb.min(s);
        let mo = Mat::from_fn(n + c.nrows(), n, |i, j| {
            if i < n {
                shifted(z, i, j)
            } else {
                Complex64::new(c[(i - n, j)], 0.0)
            }
        });
        let s = relative_sigma_min(&mo)?;
        if s < RANK_TOL {
            return Err(InternalModelError::NotObservable {
                eigenvalue: z,
                sigma_min: s,
            });
        }
        obsv = obsv.min(s);
    }
    Ok((ctrb, obsv))
}
