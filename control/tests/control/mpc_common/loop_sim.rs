//! The complete design and an allocation-free plant simulator for the controller tests.

use super::*;
use avc_control::design::{DesignConfig, RepetitiveDesign};

/// The complete design from the Appendix A files (continuous plant with the shaker input).
pub fn full_design(config: &DesignConfig) -> RepetitiveDesign {
    let plant = read_model(&super::dataset("plant.json")).unwrap();
    RepetitiveDesign::new(&plant, &disturbance(), config).unwrap()
}

/// One plant step `x+ = A x + B u + H d`, `y = C x` (allocation-free, fixed-size scratch).
pub struct PlantSim<'a> {
    pub design: &'a RepetitiveDesign,
    pub x: [f64; 6],
}

impl<'a> PlantSim<'a> {
    pub fn new(design: &'a RepetitiveDesign) -> Self {
        assert_eq!(design.plant.sys.nstates(), 6);
        PlantSim {
            design,
            x: [0.0; 6],
        }
    }
    pub fn output(&self) -> f64 {
        let c = self.design.plant.sys.c();
        (0..6).map(|j| c[(0, j)] * self.x[j]).sum()
    }
    pub fn advance(&mut self, u: &[f64], d: f64) {
        let s = &self.design.plant.sys;
        let mut xn = [0.0; 6];
        for (r, xr) in xn.iter_mut().enumerate() {
            let mut v = self.design.plant.h[(r, 0)] * d;
            for j in 0..6 {
                v += s.a()[(r, j)] * self.x[j];
            }
            for (j, uj) in u.iter().enumerate() {
                v += s.b()[(r, j)] * uj;
            }
            *xr = v;
        }
        self.x = xn;
    }
}
