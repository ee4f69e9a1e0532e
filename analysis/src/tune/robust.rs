//! The robustness check of `avc tune`: a design must stay stable when the beam's modes move.
//!
//! A nominal margin `sigma_min(I - L) >= 0.5` covers a loop-gain error of 50 %, but halving a
//! mode's damping doubles the plant's response at its resonance (the residue stays, the peak
//! `|r| / (zeta omega)` doubles): damping is the least certain modal parameter (amplitude,
//! temperature, the clamp) and a 5 % frequency drift moves a sharp resonance many half-power
//! widths. The rig's robustness scan found the nominally tuned MPC unstable at frequencies
//! -5 % with the damping halved (truth-loop spectral radius 1.0009).
//!
//! The measured FRF cannot be re-measured on a perturbed beam, but the identified whole-band
//! model says where its modes are: the perturbed FRF is
//!
//! ```text
//! H'(f) = H(f) + G'(x) - G(x),    G(x) = sum_i R_i / (x - lambda_i),
//! ```
//!
//! with `G'` the model with every structural mode (an oscillatory pole damped at most
//! [`STRUCTURAL_ZETA`]) moved by the [`ModalPerturbation`] (natural frequency times
//! `frequency_scale`, damping ratio times `damping_scale`, residues kept), `x = j 2 pi f` for a continuous model and `e^{j 2 pi f ts}` for a discrete one (its
//! poles mapped through `s = ln(z) / ts`). What the model does not hold (the unmodelled
//! dynamics, the signal chain, the noise) stays as measured. A candidate is robust when the
//! loop predicted on each of [`ROBUST_CASES`] is stable.

use crate::predict::{MeasuredLoop, PredictError, Sampling};
use crate::rig::truth::ModalPerturbation;
use avc_control::design::RepetitiveDesign;
use avc_ident::frf::Frf;
use avc_ident::lti::{Domain, StateSpace};
use avc_ident::pole_residue::PoleResidue;
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The perturbations a tuned design must survive: every damping ratio halved, with the
/// frequencies unchanged and shifted by -5 % and +5 % (the robustness scan's extremes).
pub const ROBUST_CASES: [ModalPerturbation; 3] = [
    ModalPerturbation {
        frequency_scale: 0.95,
        damping_scale: 0.5,
    },
    ModalPerturbation {
        frequency_scale: 1.0,
        damping_scale: 0.5,
    },
    ModalPerturbation {
        frequency_scale: 1.05,
        damping_scale: 0.5,
    },
];

/// Largest perturbed damping ratio (a pole stays oscillatory).
const MAX_ZETA: f64 = 0.999;

/// The largest damping ratio of a pole that counts as a structural mode and is moved. The
/// uncertainty modelled is the beam's (its modes' frequencies and damping move with
/// temperature, clamping, added mass: lightly damped poles, 0.35-0.94 % on the rig, below 5 %
/// on treated structures), not the signal chain's: the identified whole-band model also holds
/// poles for the anti-aliasing filter's phase (a 4th-order Butterworth has damping 0.38 and
/// 0.92) and real poles, whose components do not drift by half. The rig's robustness scan
/// (`rig::truth::ModalPerturbation`) moves the beam's modes only, the same set.
pub const STRUCTURAL_ZETA: f64 = 0.2;

/// A continuous pole `s` moved by `p`: `omega' = f omega`, `zeta' = d zeta` (capped below 1),
/// on the same side of the real axis, when it is a structural mode ([`STRUCTURAL_ZETA`]); a
/// real or a well-damped pole stays.
fn perturbed_pole(s: Complex64, p: ModalPerturbation) -> Complex64 {
    let zeta = -s.re / s.norm();
    if s.im == 0.0 || zeta > STRUCTURAL_ZETA {
        return s;
    }
    let omega = s.norm() * p.frequency_scale;
    let zeta = (zeta * p.damping_scale).min(MAX_ZETA);
    Complex64::new(
        -zeta * omega,
        omega * (1.0 - zeta * zeta).sqrt() * s.im.signum(),
    )
}

/// The poles of `g` (a model in `domain`) moved by `p`; a discrete pole on the negative real
/// axis (no continuous equivalent) stays.
fn perturbed_poles(g: &PoleResidue, domain: Domain, p: ModalPerturbation) -> Vec<Complex64> {
    g.poles()
        .iter()
        .map(|&x| match domain {
            Domain::Continuous => perturbed_pole(x, p),
            Domain::Discrete { ts } => {
                if x.im == 0.0 && x.re <= 0.0 {
                    x
                } else {
                    (perturbed_pole(x.ln() / ts, p) * ts).exp()
                }
            }
        })
        .collect()
}

/// `H'` of the module documentation: `frf` with the modes of `model` (identified on it, its
/// channels by name) moved by `p`. Every channel pair of the FRF the model holds is moved, the
/// others stay.
pub fn perturbed_frf(
    frf: &Frf,
    model: &StateSpace,
    p: ModalPerturbation,
) -> Result<Frf, PredictError> {
    let g = PoleResidue::new(model)?;
    let moved = g
        .with_poles(&perturbed_poles(&g, model.domain(), p))
        .ok_or(PredictError::BadSetting {
            field: "design model",
            problem: "its eigenvectors are too ill-conditioned for a modal perturbation".into(),
        })?;
    let position = |names: &[String], n: &String| names.iter().position(|x| x == n);
    let rows: Vec<Option<usize>> = frf
        .outputs()
        .iter()
        .map(|o| position(model.outputs(), o))
        .collect();
    let cols: Vec<Option<usize>> = frf
        .inputs()
        .iter()
        .map(|i| position(model.inputs(), i))
        .collect();
    let (mp, mm) = (model.noutputs(), model.ninputs());
    let mut before = vec![Complex64::default(); mp * mm];
    let mut after = vec![Complex64::default(); mp * mm];
    let mut h = Vec::with_capacity(frf.nfreqs());
    for (&f, hk) in frf.freqs_hz().iter().zip(frf.h()) {
        let w = 2.0 * PI * f;
        let x = match model.domain() {
            Domain::Continuous => Complex64::new(0.0, w),
            Domain::Discrete { ts } => Complex64::from_polar(1.0, w * ts),
        };
        if !(g.eval_into(x, &mut before) && moved.eval_into(x, &mut after)) {
            return Err(PredictError::SingularLoop { freq_hz: f });
        }
        h.push(Mat::from_fn(hk.nrows(), hk.ncols(), |i, j| {
            match (rows[i], cols[j]) {
                (Some(r), Some(c)) => hk[(i, j)] + after[r * mm + c] - before[r * mm + c],
                _ => hk[(i, j)],
            }
        }));
    }
    Ok(Frf::new(
        frf.freqs_hz().to_vec(),
        frf.outputs().to_vec(),
        frf.inputs().to_vec(),
        h,
        None,
    )?)
}

/// The measured loops of [`ROBUST_CASES`]: the plant FRF perturbed through `model`, the
/// disturbance FRF as measured (only stability is asked of them).
pub fn robust_loops(
    plant: &Frf,
    disturbance: &Frf,
    model: &StateSpace,
    probe: &RepetitiveDesign,
    sampling: Sampling,
) -> Result<Vec<MeasuredLoop>, PredictError> {
    ROBUST_CASES
        .iter()
        .map(|&p| {
            let moved = perturbed_frf(plant, model, p)?;
            MeasuredLoop::for_design(&moved, Some(disturbance), probe, sampling)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::discretize::{c2d, Method};

    /// Two modes (10 Hz, 2 %; 60 Hz, 1 %) of a 1 x 2 continuous model in modal coordinates,
    /// with natural frequencies scaled by `f` and damping by `d`.
    fn two_modes(f: f64, d: f64) -> StateSpace {
        let mut a = Mat::<f64>::zeros(4, 4);
        for (k, (hz, zeta)) in [(10.0, 0.02), (60.0, 0.01)].into_iter().enumerate() {
            let w = 2.0 * PI * hz * f;
            a[(2 * k, 2 * k + 1)] = 1.0;
            a[(2 * k + 1, 2 * k)] = -w * w;
            a[(2 * k + 1, 2 * k + 1)] = -2.0 * zeta * d * w;
        }
        let b = Mat::from_fn(4, 2, |i, j| if i % 2 == 1 { 1.0 + j as f64 } else { 0.0 });
        let c = Mat::from_fn(1, 4, |_, j| if j % 2 == 1 { 0.5 + j as f64 } else { 0.0 });
        StateSpace::new(
            Domain::Continuous,
            a,
            b,
            c,
            Mat::zeros(1, 2),
            vec!["u1".into(), "u2".into()],
            vec!["y".into()],
        )
        .unwrap()
    }

    fn frf_of(sys: &StateSpace, freqs: &[f64]) -> Frf {
        Frf::new(
            freqs.to_vec(),
            sys.outputs().to_vec(),
            sys.inputs().to_vec(),
            sys.freqresp(freqs).unwrap(),
            None,
        )
        .unwrap()
    }

    fn max_relative(a: &Frf, b: &Frf) -> f64 {
        a.h()
            .iter()
            .zip(b.h())
            .flat_map(|(x, y)| {
                (0..x.ncols()).map(move |j| (x[(0, j)] - y[(0, j)]).norm() / y[(0, j)].norm())
            })
            .fold(0.0, f64::max)
    }

    /// The modal perturbation of a model's own FRF is the FRF of the model whose velocity-form
    /// modes are perturbed: exact where the residues do not depend on the poles (a velocity
    /// output of this modal form has residues `c_v b lambda / (lambda - conj lambda)`, which
    /// move with the poles: a few per cent at most), so the test bounds the peaks' heights and
    /// frequencies rather than every line.
    #[test]
    fn halving_the_damping_doubles_each_peak_where_it_moved() {
        let freqs: Vec<f64> = (1..=8000).map(|k| k as f64 * 0.01).collect();
        let nominal = two_modes(1.0, 1.0);
        let p = ModalPerturbation {
            frequency_scale: 0.95,
            damping_scale: 0.5,
        };
        let moved = perturbed_frf(&frf_of(&nominal, &freqs), &nominal, p).unwrap();
        let truth = frf_of(&two_modes(0.95, 0.5), &freqs);
        let peak = |frf: &Frf, lo: f64, hi: f64| {
            frf.freqs_hz()
                .iter()
                .zip(frf.h())
                .filter(|(f, _)| (lo..hi).contains(*f))
                .map(|(&f, h)| (h[(0, 0)].norm(), f))
                .fold((0.0, 0.0), |b, x| if x.0 > b.0 { x } else { b })
        };
        for (lo, hi) in [(5.0, 20.0), (40.0, 80.0)] {
            let (got, f_got) = peak(&moved, lo, hi);
            let (want, f_want) = peak(&truth, lo, hi);
            assert!((f_got - f_want).abs() <= 0.011, "{f_got} vs {f_want}");
            assert!((got / want - 1.0).abs() < 0.05, "{got} vs {want}");
        }
        // no perturbation: the FRF unchanged to rounding
        let same = perturbed_frf(&frf_of(&nominal, &freqs), &nominal, ModalPerturbation::NONE);
        assert!(max_relative(&same.unwrap(), &frf_of(&nominal, &freqs)) < 1e-9);
    }

    /// Only structural modes move: a real pole and a well-damped pair (the signal chain's
    /// kind) stay where they are, a lightly damped pair moves.
    #[test]
    fn only_structural_modes_move() {
        let p = ModalPerturbation {
            frequency_scale: 1.05,
            damping_scale: 0.5,
        };
        let pair = |hz: f64, zeta: f64| {
            let w = 2.0 * PI * hz;
            Complex64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt())
        };
        for s in [
            Complex64::new(-3000.0, 0.0),
            pair(800.0, 0.38),
            pair(800.0, 0.92),
        ] {
            assert_eq!(perturbed_pole(s, p), s);
        }
        let moved = perturbed_pole(pair(16.0, 0.0073), p);
        let want = pair(16.0 * 1.05, 0.0073 * 0.5);
        assert!(
            (moved - want).norm() < 1e-9 * want.norm(),
            "{moved} vs {want}"
        );
    }

    /// A discrete model is perturbed through `s = ln(z) / ts`: its moved FRF equals the FRF of
    /// the moved continuous model, both sampled (the ZOH residues move with the poles a
    /// little, as above).
    #[test]
    fn a_discrete_model_is_perturbed_in_continuous_coordinates() {
        let ts = 5e-4;
        let freqs: Vec<f64> = (1..=4000).map(|k| k as f64 * 0.025).collect();
        let nominal = c2d(&two_modes(1.0, 1.0), ts, Method::Zoh).unwrap();
        let p = ModalPerturbation {
            frequency_scale: 1.05,
            damping_scale: 0.5,
        };
        let moved = perturbed_frf(&frf_of(&nominal, &freqs), &nominal, p).unwrap();
        let truth = frf_of(
            &c2d(&two_modes(1.05, 0.5), ts, Method::Zoh).unwrap(),
            &freqs,
        );
        let at = |frf: &Frf, hz: f64| {
            let k = frf.freqs_hz().partition_point(|&f| f < hz);
            frf.h()[k][(0, 1)].norm()
        };
        for hz in [10.5, 63.0] {
            assert!((at(&moved, hz) / at(&truth, hz) - 1.0).abs() < 0.05);
        }
    }
}
