//! The rig's truth model: the continuous-time modal state-space model of the beam with its
//! actuators and sensors.
//!
//! Modal coordinates `q_k` of the [`RitzModes`] obey
//! `q_k'' + 2 zeta_k omega_k q_k' + omega_k^2 q_k = sum_j b_kj u_j` with the generalised forces
//! - patch `j` (input in DAQ volts, amplifier gain `g`): `b_kj = g k_p [psi_k'(end_j) - psi_k'(start_j)]`
//!   ([`Patch::modal_force`]);
//! - shaker (input in newtons): `b_k = psi_k(x_s)`. The input is the band force the shaker would
//!   exert on a motionless beam (band stiffness times armature stroke); the band's stiffness itself
//!   is part of the structure (Calibrated), so the beam feels `shaker - k_band w(x_s)`.
//!
//! State `x = [q_1, q_1', q_2, q_2', ...]`, one `[[0, 1], [-omega^2, -2 zeta omega]]` block per mode.
//! Outputs:
//! - `ldv`: velocity at the laser spot `sum psi_k(x_ldv) q_k'` (m/s);
//! - `force`: the force sensor between band and beam, `shaker - k_band w(x_s)` (N, feedthrough 1 from
//!   the shaker);
//! - `acc`: acceleration at the attachment `sum psi_k(x_s) q_k''` (m/s^2, with feedthrough).
//!
//! [`TruthModel::beam`] is this structural model alone; [`TruthModel::sys`] is the bench: the
//! structure inside its linear signal chain ([`super::chain`]: amplifier bandwidth, vibrometer
//! decoder, anti-aliasing filters), with the same channel names. The model is linear: the
//! amplifier limit and slew rate, the converters, the sensor range, the noise and the delays are
//! applied by the experiments ([`super::measure`], [`crate::sim`]), not here.

use super::beam::{Cantilever, Derivative};
use super::chain::with_signal_chain;
use super::config::{Problem, RigConfig, Structure};
use super::patches::Patch;
use super::ritz::{Attachment, RitzError, RitzModes};
use avc_ident::connect::ConnectError;
use avc_ident::lti::{Domain, LtiError, StateSpace};
use faer::Mat;

pub use super::channels::{ACC, FORCE, LDV, SHAKER};

/// Why the truth model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    #[error("configuration field `{field}`: {problem}")]
    Config { field: String, problem: Problem },
    #[error(transparent)]
    Ritz(#[from] RitzError),
    #[error(transparent)]
    Lti(#[from] LtiError),
    #[error("signal chain: {0}")]
    Chain(#[from] ConnectError),
    /// A modal perturbation out of range (a factor not > 0, a damping ratio leaving (0, 1)).
    #[error("modal perturbation `{field}` out of range ({value})")]
    Perturbation { field: &'static str, value: f64 },
}

/// The truth model and what it was made of.
#[derive(Clone, Debug)]
pub struct TruthModel {
    /// The bench: the structure inside its signal chain (continuous; inputs = patches (DAQ V)
    /// then `shaker` (N); outputs `ldv`, `force`, `acc` as they reach the ADC).
    pub sys: StateSpace,
    /// The structure alone (same channels, no signal chain).
    pub beam: StateSpace,
    /// The structural modes.
    pub modes: RitzModes,
    /// Damping ratio of each mode.
    pub zeta: Vec<f64>,
}

/// A change of the structure's modes against the configuration: every natural frequency
/// multiplied by `frequency_scale`, every damping ratio by `damping_scale` (temperature, added
/// mass, ageing; the robustness scan and the `plant-shift` fault). Mode shapes, gains and the
/// signal chain stay, so the perturbed model has the same states, in the same coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModalPerturbation {
    /// Factor on every natural frequency (> 0).
    pub frequency_scale: f64,
    /// Factor on every damping ratio (> 0; the result must stay below 1).
    pub damping_scale: f64,
}

impl ModalPerturbation {
    /// No change.
    pub const NONE: ModalPerturbation = ModalPerturbation {
        frequency_scale: 1.0,
        damping_scale: 1.0,
    };

    /// Frequencies shifted by `percent` %, damping unchanged.
    pub fn frequency_shift(percent: f64) -> Self {
        ModalPerturbation {
            frequency_scale: 1.0 + percent / 100.0,
            damping_scale: 1.0,
        }
    }
}

impl TruthModel {
    /// Build the model of a configuration (validated again here).
    pub fn new(config: &RigConfig) -> Result<Self, TruthError> {
        Self::perturbed(config, ModalPerturbation::NONE)
    }

    /// The model of a configuration with its modes perturbed ([`ModalPerturbation`]; `zeta`
    /// holds the perturbed damping ratios, `modes` the configuration's Ritz modes).
    pub fn perturbed(
        config: &RigConfig,
        perturbation: ModalPerturbation,
    ) -> Result<Self, TruthError> {
        let ModalPerturbation {
            frequency_scale,
            damping_scale,
        } = perturbation;
        if !(frequency_scale.is_finite() && frequency_scale > 0.0) {
            return Err(TruthError::Perturbation {
                field: "frequency_scale",
                value: frequency_scale,
            });
        }
        config
            .validate()
            .map_err(|(field, problem)| TruthError::Config { field, problem })?;
        let b = &config.beam;
        let beam = Cantilever::rectangular(
            b.length_m,
            b.width_m,
            b.thickness_m,
            b.youngs_modulus_pa,
            b.density_kg_m3,
        );
        let patches: Vec<Patch> = config.patches.iter().map(|p| Patch::new(p, b)).collect();
        let s = &config.shaker;
        let modes = match config.structure {
            Structure::Calibrated => RitzModes::compute(
                &beam,
                &patches,
                Some(Attachment {
                    position: s.position_m,
                    stiffness: s.band_stiffness_n_m,
                    mass: s.sensor_mass_kg,
                }),
                config.modes.basis,
                config.modes.count,
            )?,
            Structure::Ideal => {
                RitzModes::compute(&beam, &[], None, config.modes.basis, config.modes.count)?
            }
        };
        let band = match config.structure {
            Structure::Calibrated => s.band_stiffness_n_m,
            Structure::Ideal => 0.0,
        };
        let nm = modes.count();
        let zeta: Vec<f64> = (0..nm)
            .map(|k| {
                config
                    .modes
                    .damping
                    .get(k)
                    .copied()
                    .unwrap_or(config.modes.damping_rest)
                    * damping_scale
            })
            .collect();
        if let Some(&z) = zeta
            .iter()
            .find(|z| !(z.is_finite() && **z > 0.0 && **z < 1.0))
        {
            return Err(TruthError::Perturbation {
                field: "damping_scale",
                value: z,
            });
        }

        // generalised forces, nm x ninputs
        let ni = patches.len() + 1;
        let mut bq = Mat::<f64>::zeros(nm, ni);
        for (j, p) in patches.iter().enumerate() {
            for k in 0..nm {
                bq[(k, j)] =
                    config.amplifier.gain * p.modal_force(|x| modes.shape(k, x, Derivative::Slope));
            }
        }
        let at_shaker = modes.shapes(s.position_m, Derivative::Value);
        let at_ldv = modes.shapes(config.sensors.ldv_position_m, Derivative::Value);
        for k in 0..nm {
            bq[(k, ni - 1)] = at_shaker[k];
        }

        let n = 2 * nm;
        let mut a = Mat::<f64>::zeros(n, n);
        let mut bm = Mat::<f64>::zeros(n, ni);
        let mut c = Mat::<f64>::zeros(3, n);
        let mut d = Mat::<f64>::zeros(3, ni);
        for k in 0..nm {
            let (w, z) = (frequency_scale * modes.omega()[k], zeta[k]);
            let (iq, iv) = (2 * k, 2 * k + 1);
            a[(iq, iv)] = 1.0;
            a[(iv, iq)] = -w * w;
            a[(iv, iv)] = -2.0 * z * w;
            for j in 0..ni {
                bm[(iv, j)] = bq[(k, j)];
            }
            c[(0, iv)] = at_ldv[k];
            c[(1, iq)] = -band * at_shaker[k];
            c[(2, iq)] = -w * w * at_shaker[k];
            c[(2, iv)] = -2.0 * z * w * at_shaker[k];
            for j in 0..ni {
                d[(2, j)] += at_shaker[k] * bq[(k, j)];
            }
        }
        d[(1, ni - 1)] = 1.0;
        let mut inputs: Vec<String> = patches.iter().map(|p| p.name.clone()).collect();
        inputs.push(SHAKER.into());
        let outputs = vec![LDV.into(), FORCE.into(), ACC.into()];
        let beam = StateSpace::new(Domain::Continuous, a, bm, c, d, inputs, outputs)?;
        let sys = with_signal_chain(&beam, config)?;
        Ok(Self {
            sys,
            beam,
            modes,
            zeta,
        })
    }

    /// Natural frequencies of the kept modes (Hz).
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        self.modes
            .omega()
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::discretize::{c2d, Method};

    /// beta_n L of the clamped-free beam (Meirovitch, table 8.1).
    const BETA_L: [f64; 5] = [1.87510, 4.69409, 7.85476, 10.99554, 14.13717];

    #[test]
    fn ideal_beam_frequencies_match_the_analytic_cantilever() {
        let config = RigConfig {
            structure: Structure::Ideal,
            ..RigConfig::default()
        };
        let truth = TruthModel::new(&config).unwrap();
        let b = &config.beam;
        let ei = b.youngs_modulus_pa * b.width_m * b.thickness_m.powi(3) / 12.0;
        let m = b.density_kg_m3 * b.width_m * b.thickness_m;
        // the state-space poles, not only the Ritz eigenvalues
        let modes = truth.beam.modes().unwrap();
        assert_eq!(modes.len(), config.modes.count);
        for (n, bl) in BETA_L.iter().enumerate() {
            let f = bl * bl / (2.0 * std::f64::consts::PI) * (ei / (m * b.length_m.powi(4))).sqrt();
            let got = modes[n].freq_hz;
            assert!(
                (got / f - 1.0).abs() < 1e-3,
                "mode {}: {got} vs {f} Hz",
                n + 1
            );
            assert!((modes[n].zeta - truth.zeta[n]).abs() < 1e-9);
        }
    }

    /// Paper section 3 / Appendix A (plant, 6 states) and the 12-state disturbance model S.
    const PLANT_HZ: [f64; 3] = [16.1, 77.1, 209.6];

    #[test]
    fn calibrated_rig_resembles_the_paper_bench() {
        let truth = TruthModel::new(&RigConfig::default()).unwrap();
        let f = truth.natural_frequencies_hz();
        for (k, want) in PLANT_HZ.iter().enumerate() {
            assert!(
                (f[k] / want - 1.0).abs() < 0.03,
                "mode {}: {} vs {want}",
                k + 1,
                f[k]
            );
        }
        // modes 3-5 against the disturbance model's 210 / 414 / 681 Hz: a few per cent
        for (k, want) in [(2, 210.0), (3, 414.0), (4, 681.0)] {
            assert!(
                (f[k] / want - 1.0).abs() < 0.03,
                "mode {}: {} vs {want}",
                k + 1,
                f[k]
            );
        }
        // every mode to 1.5 kHz, with a factor two of margin
        assert!(f[f.len() - 1] > 3000.0, "{f:?}");
    }

    #[test]
    fn ritz_basis_is_converged() {
        let coarse = TruthModel::new(&RigConfig::default()).unwrap();
        let mut config = RigConfig::default();
        config.modes.basis = 80;
        let fine = TruthModel::new(&config).unwrap();
        let (fc, ff) = (
            coarse.natural_frequencies_hz(),
            fine.natural_frequencies_hz(),
        );
        for k in 0..5 {
            // Ritz converges from above, about as 1/basis (the curvature jumps at the patch ends
            // are not in the span of the cantilever modes): 40 modes are within 0.07 % of 80
            assert!(fc[k] >= ff[k] * (1.0 - 1e-12), "Ritz converges from above");
            assert!(
                (fc[k] / ff[k] - 1.0).abs() < 1e-3,
                "mode {}: {} vs {}",
                k + 1,
                fc[k],
                ff[k]
            );
        }
    }

    #[test]
    fn actuator_gains_are_of_the_order_of_appendix_a() {
        // Appendix A plant |G(j w)| at its first two resonances, piezo1 and piezo2 to the LDV
        let truth = TruthModel::new(&RigConfig::default()).unwrap();
        let f = truth.natural_frequencies_hz();
        let g = truth.beam.freqresp(&[f[0], f[1]]).unwrap();
        for (k, want) in [(0, [0.48, 0.35]), (1, [0.96, 0.30])] {
            for j in 0..2 {
                let ratio = g[k][(0, j)].norm() / want[j];
                assert!(
                    (0.3..3.0).contains(&ratio),
                    "mode {} piezo{}: {ratio}",
                    k + 1,
                    j + 1
                );
            }
        }
    }

    #[test]
    fn sensor_outputs_are_consistent() {
        let truth = TruthModel::new(&RigConfig::default()).unwrap();
        let freq = [3.0, 50.0, 400.0];
        let g = truth.beam.freqresp(&freq).unwrap();
        let cfg = RigConfig::default();
        let s = &cfg.shaker;
        let disp_at_shaker = |gk: &Mat<num_complex::Complex64>, f: f64, j: usize| {
            // acceleration / (j w)^2
            let jw = num_complex::Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
            gk[(2, j)] / (jw * jw)
        };
        for (gk, &f) in g.iter().zip(&freq) {
            // force = shaker - k_band w(x_s)
            let w = disp_at_shaker(gk, f, 2);
            let want = num_complex::Complex64::new(1.0, 0.0) - s.band_stiffness_n_m * w;
            assert!((gk[(1, 2)] - want).norm() < 1e-9 * want.norm(), "{f} Hz");
        }
        // the ZOH model has the poles exp(p ts)
        let ts = 1.0 / 2048.0;
        let dsys = c2d(&truth.beam, ts, Method::Zoh).unwrap();
        let zd = dsys.poles().unwrap();
        for p in truth.beam.poles().unwrap() {
            let z = (p * ts).exp();
            let nearest = zd
                .iter()
                .map(|q| (q - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "pole {p}: {nearest}");
        }
    }
}
