//! `avc design`: the repetitive Laguerre MPC of the paper, offline design and real-time figure.

use super::CmdResult;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_control::design_mat::design_to_mat;
use avc_control::step_timing::time_mpc_steps;
use avc_ident::fsio::{ensure_not_input, write_atomic};
use avc_ident::mat::write_mat;
use avc_ident::model_io::read_model;
use std::path::PathBuf;

/// Design the repetitive MPC (+ DRC) for a plant and a disturbance generator.
///
/// Defaults are the paper's (N = 20, a = 0.76, N_i = 5, beta = 2.1, gamma = 0.95,
/// Qbar = 10 C_aug'C_aug, Rbar = 3e-3 I, +-200 V first-move constraints, ts = 500 us, internal
/// model `osc103.86`); `--config` overrides any of them (TOML, same keys as the design JSON's
/// `settings`).
///
/// Example: `avc design --plant datasets/appendix_a/plant.json
/// --disturbance datasets/appendix_a/disturbance.json -o design.json`
#[derive(clap::Args)]
pub struct Args {
    /// Plant model JSON (actuator inputs and the disturbance input(s), continuous or discrete).
    #[arg(long)]
    plant: PathBuf,
    /// Disturbance generator model JSON (its A is S of eq. 2).
    #[arg(long)]
    disturbance: PathBuf,
    /// Optional TOML overriding the defaults (e.g. `internal_model = "full"`, `[mpc] basis = "scaled"`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output design JSON.
    #[arg(short, long)]
    out: PathBuf,
    /// Also write the controller as MAT v5 for Simulink/dSPACE: the unconstrained K(z) as
    /// A, B, C, D, ts and the MPC's gain, observer and constraint data (as `avc convert
    /// DESIGN.json OUT.mat`).
    #[arg(long)]
    mat: Option<PathBuf>,
    /// Controller steps timed for the real-time figure.
    #[arg(long, default_value_t = 10_000)]
    timing_steps: usize,
}

pub fn run(a: Args) -> CmdResult {
    let mut inputs = vec![a.plant.as_path(), a.disturbance.as_path()];
    if let Some(c) = &a.config {
        inputs.push(c.as_path());
    }
    ensure_not_input(&a.out, &inputs)?;
    if let Some(m) = &a.mat {
        ensure_not_input(m, &inputs)?;
    }
    let config = match &a.config {
        Some(p) => DesignConfig::read(p)?,
        None => DesignConfig::default(),
    };
    let plant = read_model(&a.plant)?;
    let dist = read_model(&a.disturbance)?;
    let d = RepetitiveDesign::new(&plant, &dist, &config)?;
    report(&d);
    let t = time_mpc_steps(&d, a.timing_steps)?;
    println!(
        "real time: step median {:.2} us, 99th percentile {:.2} us, worst {:.2} us over {} steps (period {:.0} us, {:.0}x margin at the median)",
        t.median_s * 1e6,
        t.p99_s * 1e6,
        t.worst_s * 1e6,
        t.steps,
        config.ts * 1e6,
        config.ts / t.median_s.max(1e-12)
    );
    write_atomic(&a.out, d.to_json().as_bytes())?;
    println!("wrote {}", a.out.display());
    if let Some(m) = &a.mat {
        write_mat(m, &design_to_mat(&d)?).map_err(|e| format!("{}: {e}", m.display()))?;
        println!("wrote {}: controller state space and MPC data", m.display());
    }
    Ok(())
}

fn report(d: &RepetitiveDesign) {
    let mpc = &d.mpc;
    let s = &mpc.settings;
    let conventional = s.horizon * d.aug.ninputs();
    println!(
        "internal model {}: Gamma order {}, {} augmented states",
        d.aug.gamma.modes.join(","),
        d.aug.gamma.order(),
        d.aug.nstates()
    );
    println!(
        "decision variables: {} (Laguerre) vs N*m = {} (conventional MPC): {:.0} % fewer",
        mpc.decision_variables(),
        conventional,
        100.0 * (1.0 - mpc.decision_variables() as f64 / conventional as f64)
    );
    let rho = |z: &[num_complex::Complex64]| z.first().map_or(0.0, |z| z.norm());
    println!(
        "closed loop A_aug - B_aug K: spectral radius {:.6} (prescribed gamma = {}); gamma-LQR {:.6}",
        rho(&mpc.eigenvalues),
        s.gamma,
        rho(&mpc.lqr_eigenvalues)
    );
    println!(
        "MPC vs gamma-LQR: relative gain error {:.3e}, max eigenvalue distance {:.3e} (basis {:?}, R_L {:?})",
        mpc.gain_error_vs_lqr(),
        mpc.eigenvalue_distance_vs_lqr(),
        s.basis,
        s.r_form
    );
    println!(
        "observer A_aug - Kf C_aug: spectral radius {:.6}",
        rho(&d.observer_eigenvalues)
    );
    println!(
        "complete loop (plant + Kalman + Gamma^-1 filter): spectral radius {:.7} (the roots of Gamma, hidden modes)",
        d.full_loop_radius
    );
}

#[cfg(test)]
mod tests {
    use avc_control::design::DesignConfig;
    use std::path::Path;

    /// `datasets/rig/design.toml` (the README's step-by-step pipeline) holds the rig settings
    /// `avc paper` derives from the rig (`analysis::paper::stages::design`).
    #[test]
    fn the_rig_design_settings_match_avc_paper() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/rig/design.toml");
        let c = DesignConfig::read(&path).unwrap();
        let rig = avc_analysis::rig::config::RigConfig::default();
        let gain = rig.amplifier.gain;
        let defaults = DesignConfig::default();
        assert_eq!(c.constraints.umax, vec![rig.amplifier.limit_v / gain]);
        assert_eq!(c.mpc.r_weight, defaults.mpc.r_weight * gain * gain);
        assert_eq!(
            c.observer.rf,
            avc_analysis::paper::stages::SPILLOVER_SAFE_RF
        );
    }
}
