//! A design as MAT variables, for a Simulink / dSPACE implementation (`avc convert DESIGN.json
//! OUT.mat`, `avc design --mat`): the unconstrained controller as a discrete state space and
//! the repetitive MPC's gain, observer and constraint data, each under its paper name.
//!
//! **The linear controller** ([`crate::linear::LinearController::repetitive_mpc`]; its
//! conventions: `u(k) = K(q) y(k)`, the feedback sign inside `K`): `A`, `B`, `C`, `D` (real,
//! `x(k+1) = A x(k) + B y(k)`, `u(k) = C x(k) + D y(k)`), `ts` (s), `y_names` (its inputs,
//! the measured outputs) and `u_names` (its outputs, the actuator commands), cell arrays.
//!
//! **The MPC** (the online law of [`crate::mpc::controller::RepetitiveMpc`], eq. 6, 8, 16-18
//! of the paper): `A_aug`, `B_aug`, `C_aug` (eq. 6), `Kmpc` (`u_f = -Kmpc X_hat`), `Kf` (the
//! steady predictor gain of eq. 8, `X_hat(k+1) = A_aug X_hat + B_aug u_f + Kf (y - C_aug
//! X_hat)`), `gamma` (`[1, alpha_1, ..., alpha_nw]` of `Gamma(q^-1)`: `u(k) = u_f(k) - sum
//! alpha_i u(k-i)`), `Omega`, `Psi` (the QP `min eta' Omega eta + 2 eta' Psi X_hat`), `Lb0`
//! (`u_f(k) = Lb0 eta`), and the constraints `umax` (per input), `rate` (per input, or empty),
//! `Nc`, `Mu` (`Nc m x n_eta`), `F` (`Nc x n_w`) and `M` (the full row matrix),
//! `drc_gain` (`G`, the DRC feed-forward adds `-G d_hat`), and `description`.

use crate::design::RepetitiveDesign;
use crate::linear::{LinearController, LinearError};
use avc_ident::mat::{MatFile, MatValue};

/// The MAT variables of design `d` (see the module documentation).
pub fn design_to_mat(d: &RepetitiveDesign) -> Result<MatFile, LinearError> {
    let k = LinearController::repetitive_mpc(d)?;
    let sys = k.state_space();
    let c = &d.constraints;
    let text = format!(
        "avc repetitive MPC: K(z) from y_names to u_names (u = K y, feedback sign included), ts = {} s, {} states; MPC data in the paper's names",
        k.ts(),
        sys.nstates()
    );
    let v = |name: &str, value: MatValue| (name.to_string(), value);
    let row = |x: &[f64]| MatValue::real(vec![1, x.len()], x.to_vec());
    Ok(MatFile {
        variables: vec![
            v("A", MatValue::matrix(sys.a())),
            v("B", MatValue::matrix(sys.b())),
            v("C", MatValue::matrix(sys.c())),
            v("D", MatValue::matrix(sys.d())),
            v("ts", row(&[k.ts()])),
            v("y_names", MatValue::names(sys.inputs())),
            v("u_names", MatValue::names(sys.outputs())),
            v("A_aug", MatValue::matrix(&d.aug.a)),
            v("B_aug", MatValue::matrix(&d.aug.b)),
            v("C_aug", MatValue::matrix(&d.aug.c)),
            v("Kmpc", MatValue::matrix(&d.mpc.k)),
            v("Kf", MatValue::matrix(&d.kalman_gain)),
            v("gamma", row(&d.aug.gamma.coeffs)),
            v("Omega", MatValue::matrix(&d.mpc.omega)),
            v("Psi", MatValue::matrix(&d.mpc.psi)),
            v("Lb0", MatValue::matrix(&d.mpc.basis[0])),
            v("umax", row(&c.umax)),
            v("rate", row(c.rate.as_deref().unwrap_or(&[]))),
            v("Nc", row(&[c.horizon as f64])),
            v("Mu", MatValue::matrix(&c.mu)),
            v("F", MatValue::matrix(&c.free)),
            v("M", MatValue::matrix(&c.m)),
            v("drc_gain", MatValue::matrix(&d.drc_gain)),
            v("description", MatValue::text(&text)),
        ],
    })
}
