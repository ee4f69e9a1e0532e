//! Piezo patches as the beam model sees them: added stiffness and mass over their span, and a
//! bending-moment pair as actuation.
//!
//! A patch of effective laminate `E_p, w_p, t_p` bonded on the surface of the beam (`E, b, h`)
//! stiffens the span `[a, b]`; the added bending stiffness is that of the two-layer transformed
//! section about its shifted neutral axis, minus the bare beam's (Gere & Goodno, *Mechanics of
//! Materials*, §6.2, composite beams):
//! `z_bar = sum E_i A_i z_i / sum E_i A_i`, `EI = sum E_i (I_i + A_i (z_i - z_bar)^2)`.
//!
//! The voltage `V` across the patch produces (induced-strain actuation, Crawley & de Luis 1987,
//! in the pin-force/Euler–Bernoulli limit) a pair of opposite moments `k_p V` at the patch ends,
//! i.e. the distributed load `k_p V [delta'(x - b) - delta'(x - a)]`. Its work on a mode shape
//! `phi` gives the generalised force `k_p V [phi'(b) - phi'(a)]`: a positive voltage raises the
//! slope across the patch (positive curvature under the patch).

use super::beam::{CantileverMode, Derivative};
use super::config::{BeamConfig, PatchConfig};

/// One patch: span, added stiffness and mass per length, and its moment per patch volt.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// Input channel name.
    pub name: String,
    /// Span `[start, end]` in metres from the clamp.
    pub start: f64,
    pub end: f64,
    /// Added bending stiffness over the span (N m^2).
    pub added_ei: f64,
    /// Added mass per unit length over the span (kg/m).
    pub added_mass_per_length: f64,
    /// Moment per patch volt k_p (N m / V).
    pub moment_per_volt: f64,
}

impl Patch {
    pub fn new(p: &PatchConfig, beam: &BeamConfig) -> Self {
        Self {
            name: p.name.clone(),
            start: p.start_m,
            end: p.start_m + p.length_m,
            added_ei: added_bending_stiffness(beam, p),
            added_mass_per_length: p.density_kg_m3 * p.width_m * p.thickness_m,
            moment_per_volt: p.coupling_nm_per_v,
        }
    }

    /// Generalised force on a mode per patch volt: `k_p [phi'(end) - phi'(start)]`.
    pub fn modal_force(&self, slope: impl Fn(f64) -> f64) -> f64 {
        self.moment_per_volt * (slope(self.end) - slope(self.start))
    }

    /// `int_start^end f(x) dx` by 4-point Gauss–Legendre on 64 equal panels, exact for polynomials
    /// of degree 7 on each panel (a panel spans well under a tenth of the shortest bending
    /// wavelength of a 40-mode basis, so products of basis functions are integrated to ~1e-12).
    pub fn integrate(&self, mut f: impl FnMut(f64, f64)) {
        const NODES: [f64; 4] = [
            -0.861_136_311_594_052_6,
            -0.339_981_043_584_856_3,
            0.339_981_043_584_856_3,
            0.861_136_311_594_052_6,
        ];
        const WEIGHTS: [f64; 4] = [
            0.347_854_845_137_453_8,
            0.652_145_154_862_546_1,
            0.652_145_154_862_546_1,
            0.347_854_845_137_453_8,
        ];
        const PANELS: usize = 64;
        let h = (self.end - self.start) / PANELS as f64;
        for p in 0..PANELS {
            let mid = self.start + (p as f64 + 0.5) * h;
            for (x, w) in NODES.iter().zip(WEIGHTS) {
                f(mid + 0.5 * h * x, 0.5 * h * w);
            }
        }
    }

    /// The patch's contributions to the Ritz stiffness and mass matrices in a basis of beam modes:
    /// `dK_ij = dEI int phi_i'' phi_j'' dx`, `dM_ij = dm' int phi_i phi_j dx` over the span
    /// (row-major `n x n`, added to `k` and `m`).
    pub fn add_to_ritz(&self, basis: &[CantileverMode], k: &mut [f64], m: &mut [f64]) {
        let n = basis.len();
        let mut curv = vec![0.0; n];
        let mut val = vec![0.0; n];
        self.integrate(|x, w| {
            for (i, mode) in basis.iter().enumerate() {
                curv[i] = mode.eval(x, Derivative::Curvature);
                val[i] = mode.eval(x, Derivative::Value);
            }
            let (wk, wm) = (w * self.added_ei, w * self.added_mass_per_length);
            for i in 0..n {
                for j in 0..n {
                    k[i * n + j] += wk * curv[i] * curv[j];
                    m[i * n + j] += wm * val[i] * val[j];
                }
            }
        });
    }
}

/// Bending stiffness added by a surface layer of width `w_p`, thickness `t_p`, modulus `E_p` on
/// one face of the beam: `EI(beam + layer) - EI(beam)` about the composite neutral axis.
pub fn added_bending_stiffness(beam: &BeamConfig, p: &PatchConfig) -> f64 {
    let h = beam.thickness_m;
    // (modulus, width, bottom, top) of each layer, z from the beam's bottom face
    let layers = [
        (beam.youngs_modulus_pa, beam.width_m, 0.0, h),
        (p.youngs_modulus_pa, p.width_m, h, h + p.thickness_m),
    ];
    let ea: f64 = layers.iter().map(|(e, w, z0, z1)| e * w * (z1 - z0)).sum();
    let z_bar = layers
        .iter()
        .map(|(e, w, z0, z1)| e * w * (z1 - z0) * 0.5 * (z0 + z1))
        .sum::<f64>()
        / ea;
    let composite: f64 = layers
        .iter()
        .map(|(e, w, z0, z1)| e * w * ((z1 - z_bar).powi(3) - (z0 - z_bar).powi(3)) / 3.0)
        .sum();
    let bare = beam.youngs_modulus_pa * beam.width_m * h.powi(3) / 12.0;
    composite - bare
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::config::RigConfig;

    #[test]
    fn added_stiffness_of_a_layer_of_the_beam_material_is_the_thicker_beam() {
        let beam = BeamConfig::default();
        let mut p = RigConfig::default().patches[0].clone();
        p.youngs_modulus_pa = beam.youngs_modulus_pa;
        p.width_m = beam.width_m;
        p.thickness_m = 0.001;
        let e = beam.youngs_modulus_pa;
        let want = e * beam.width_m * (0.004f64.powi(3) - 0.003f64.powi(3)) / 12.0;
        let got = added_bending_stiffness(&beam, &p);
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
    }

    #[test]
    fn quadrature_is_exact_for_a_cubic_and_accurate_for_a_fast_oscillation() {
        let patch = Patch::new(&RigConfig::default().patches[0], &BeamConfig::default());
        let (a, b) = (patch.start, patch.end);
        let mut s = 0.0;
        patch.integrate(|x, w| s += w * x * x * x);
        let want = (b.powi(4) - a.powi(4)) / 4.0;
        assert!((s - want).abs() < 1e-15 * want.abs().max(1e-12));
        // the fastest product in a 40-mode basis oscillates at about 2 beta_40 = 570 rad/m
        let k = 570.0;
        let mut s = 0.0;
        patch.integrate(|x, w| s += w * (k * x).cos());
        let want = ((k * b).sin() - (k * a).sin()) / k;
        assert!((s - want).abs() < 1e-12, "{s} vs {want}");
    }
}
