//! `avc design`: the repetitive Laguerre MPC of the paper, offline design and real-time figure.

use super::CmdResult;
use avc_control::controller::Controller;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions};
use avc_ident::fsio::{ensure_not_input, write_atomic};
use avc_ident::model_io::read_model;
use std::path::PathBuf;
use std::time::Instant;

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
    /// Controller steps timed for the real-time figure.
    #[arg(long, default_value_t = 10_000)]
    timing_steps: usize,
}

fn read_config(path: &PathBuf) -> Result<DesignConfig, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()).into())
}

pub fn run(a: Args) -> CmdResult {
    let mut inputs = vec![a.plant.as_path(), a.disturbance.as_path()];
    if let Some(c) = &a.config {
        inputs.push(c.as_path());
    }
    ensure_not_input(&a.out, &inputs)?;
    let config = match &a.config {
        Some(p) => read_config(p)?,
        None => DesignConfig::default(),
    };
    let plant = read_model(&a.plant)?;
    let dist = read_model(&a.disturbance)?;
    let d = RepetitiveDesign::new(&plant, &dist, &config)?;
    report(&d);
    let (median, p99, worst) = time_steps(&d, a.timing_steps)?;
    println!(
        "real time: step median {:.2} us, 99th percentile {:.2} us, worst {:.2} us over {} steps (period {:.0} us, {:.0}x margin at the median)",
        median * 1e6,
        p99 * 1e6,
        worst * 1e6,
        a.timing_steps,
        config.ts * 1e6,
        config.ts / median.max(1e-12)
    );
    write_atomic(&a.out, d.to_json().as_bytes())?;
    println!("wrote {}", a.out.display());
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

/// Median, 99th-percentile and worst wall time of one controller step in a closed loop with the design's plant
/// driven by a unit 16 Hz disturbance (through H), with the design's constraints and DRC.
fn time_steps(
    d: &RepetitiveDesign,
    steps: usize,
) -> Result<(f64, f64, f64), Box<dyn std::error::Error>> {
    let mut ctl = RepetitiveMpc::new(d, RuntimeOptions::from_design(d))?;
    let sys = &d.plant.sys;
    let (n, m) = (sys.nstates(), sys.ninputs());
    let mut x = vec![0.0; n];
    let mut xn = vec![0.0; n];
    let mut y = vec![0.0; sys.noutputs()];
    let mut u = vec![0.0; m];
    let mut times = Vec::with_capacity(steps);
    for k in 0..steps {
        for (r, yr) in y.iter_mut().enumerate() {
            *yr = (0..n).map(|j| sys.c()[(r, j)] * x[j]).sum();
        }
        let t0 = Instant::now();
        ctl.step(&y, &mut u);
        times.push(t0.elapsed().as_secs_f64());
        let dist = (2.0 * std::f64::consts::PI * 16.0 * k as f64 * d.config.ts).sin();
        for (r, xr) in xn.iter_mut().enumerate() {
            *xr = (0..n).map(|j| sys.a()[(r, j)] * x[j]).sum::<f64>()
                + (0..m).map(|j| sys.b()[(r, j)] * u[j]).sum::<f64>()
                + (0..d.plant.h.ncols())
                    .map(|j| d.plant.h[(r, j)] * dist)
                    .sum::<f64>();
        }
        std::mem::swap(&mut x, &mut xn);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let at = |q: f64| {
        times
            .get((q * steps as f64) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    let worst = times.last().copied().unwrap_or(0.0);
    Ok((at(0.5), at(0.99), worst))
}

#[cfg(test)]
mod tests {
    use avc_control::design::DesignConfig;
    use avc_control::mpc::design::LaguerreBasis;

    #[test]
    fn config_toml_overrides_only_what_it_names() {
        let c: DesignConfig = toml::from_str(
            "internal_model = \"full\"\n[mpc]\nbasis = \"scaled\"\n[constraints]\nhorizon = 20\n",
        )
        .unwrap();
        assert_eq!(c.internal_model, "full");
        assert_eq!(c.mpc.basis, LaguerreBasis::Scaled);
        assert_eq!(c.mpc.horizon, 20);
        assert_eq!(c.constraints.horizon, 20);
        assert_eq!(c.constraints.umax, vec![200.0]);
        assert!(toml::from_str::<DesignConfig>("[mpc]\nhorizn = 3\n").is_err());
    }

    /// `datasets/rig/design.toml` (the README's step-by-step pipeline) holds the rig settings
    /// `avc paper` derives from the rig (`analysis::paper::stages::design`).
    #[test]
    fn the_rig_design_settings_match_avc_paper() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/rig/design.toml");
        let c: DesignConfig = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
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
