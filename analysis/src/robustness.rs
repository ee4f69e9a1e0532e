//! The robustness scan (the paper's robustness claim, issue 17): the designs of the experiments
//! run on the rig's truth with its modal frequencies shifted and its damping scaled
//! ([`ModalPerturbation`]), without being redesigned.
//!
//! Per case and controller:
//! - **stability**: the spectral radius of the exact linear closed loop on the perturbed truth
//!   ([`crate::predict::truth_closed_loop`]: the unconstrained law `K(z)` of the MPC, the PID
//!   and the LQG, no noise, no limit); the MPC+DRC has no linear law (the RLS estimate is
//!   time-varying): `None`, its run's boundedness is reported instead;
//!   within [`MARGINAL`] of 1 is *marginal* (the PID's integrator on a velocity output: the
//!   plant's zero at DC leaves its eigenvalue at `z = 1`);
//! - **bounded**: the simulated random run kept its commands finite and off the limit over the
//!   last quarter of the run and its output RMS there within twice that of the first quarter
//!   (a diverging loop fails it even when the amplifier's limit holds it);
//! - **attenuation per mode**: `avc analyze`'s attenuation (dB, positive = reduced) of the
//!   simulated random run against the open loop on the same perturbed truth, at the truth's
//!   perturbed natural frequencies.

use crate::evaluate::{evaluate_runs, AnalyzeSettings, EvalError};
use crate::experiments::{
    run_scenario_for, ControllerKind, ExperimentContext, ExperimentError, Scenario,
};
use crate::predict::{truth_closed_loop, PredictError};
use crate::rig::truth::ModalPerturbation;
use avc_control::linear::{LinearController, LinearError};
use avc_control::lqg::EstimateForm;

/// Distance of a spectral radius from 1 within which the loop is called marginal.
pub const MARGINAL: f64 = 1e-6;

/// The verdict on one loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stability {
    /// Radius below `1 - MARGINAL` (or no linear law) and the run bounded.
    Stable,
    /// Radius within [`MARGINAL`] of 1 and the run bounded.
    Marginal,
    /// Radius above `1 + MARGINAL`, or the run not bounded.
    Unstable,
}

/// Why the scan cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum RobustnessError {
    #[error("{0}")]
    Experiment(#[from] ExperimentError),
    #[error("{0}")]
    Evaluation(#[from] EvalError),
    #[error("{0}")]
    Prediction(#[from] PredictError),
    #[error("{0}")]
    Linear(#[from] LinearError),
    /// A case is out of range (the scan is over finite factors > 0).
    #[error("robustness case: {0}")]
    BadCase(String),
}

/// One perturbation of the truth.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RobustnessCase {
    /// Shift of every modal frequency, percent.
    pub frequency_shift_pct: f64,
    /// Factor on every damping ratio.
    pub damping_scale: f64,
}

impl RobustnessCase {
    /// The perturbation of the truth.
    pub fn perturbation(self) -> ModalPerturbation {
        ModalPerturbation {
            frequency_scale: 1.0 + self.frequency_shift_pct / 100.0,
            damping_scale: self.damping_scale,
        }
    }

    /// Issue 17's grid: frequencies shifted by -5, -2.5, 0, +2.5, +5 %, damping scaled by 0.5,
    /// 1, 2 (15 cases).
    pub fn grid() -> Vec<RobustnessCase> {
        let mut cases = Vec::new();
        for frequency_shift_pct in [-5.0, -2.5, 0.0, 2.5, 5.0] {
            for damping_scale in [0.5, 1.0, 2.0] {
                cases.push(RobustnessCase {
                    frequency_shift_pct,
                    damping_scale,
                });
            }
        }
        cases
    }
}

/// The scan's verdict on one controller in one case.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RobustnessRow {
    pub case: RobustnessCase,
    /// The controller's run name (`mpc`, `mpc-drc`, `pid`, `lqg`).
    pub controller: String,
    /// Spectral radius of the linear closed loop on the perturbed truth (`None`: no linear law).
    pub spectral_radius: Option<f64>,
    /// The simulated run stayed bounded (module documentation).
    pub bounded: bool,
    /// The perturbed truth's natural frequencies judged (Hz) and the attenuation at each (dB;
    /// `None`: not excited or not found).
    pub modes_hz: Vec<f64>,
    pub attenuation_db: Vec<Option<f64>>,
}

impl RobustnessRow {
    /// The verdict from the radius (where there is a linear law) and the run.
    pub fn stability(&self) -> Stability {
        match self.spectral_radius {
            _ if !self.bounded => Stability::Unstable,
            Some(r) if r > 1.0 + MARGINAL => Stability::Unstable,
            Some(r) if r >= 1.0 - MARGINAL => Stability::Marginal,
            _ => Stability::Stable,
        }
    }

    /// [`RobustnessRow::stability`] is [`Stability::Stable`].
    pub fn stable(&self) -> bool {
        self.stability() == Stability::Stable
    }
}

/// The unconstrained linear law of `kind` on `ctx` (`None` for the MPC+DRC and the open loop).
fn linear_law(
    ctx: &ExperimentContext,
    kind: ControllerKind,
) -> Result<Option<LinearController>, RobustnessError> {
    let d = ctx.design();
    let sys = &d.plant.sys;
    Ok(match kind {
        ControllerKind::Mpc | ControllerKind::MpcPaper => {
            Some(LinearController::repetitive_mpc(d)?)
        }
        ControllerKind::Pid => Some(LinearController::pid(
            &ctx.pid()?.settings,
            sys.outputs(),
            sys.inputs(),
        )?),
        ControllerKind::Lqg => {
            let lqg = ctx.lqg_controller(ctx.lqg()?.output_weight)?;
            Some(LinearController::lqg(
                sys,
                lqg.design(),
                EstimateForm::default(),
            )?)
        }
        ControllerKind::MpcDrc | ControllerKind::Open => None,
    })
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Run the scan: for every case, the random scenario over `duration_s` seconds with the open
/// loop and every controller of `kinds` on the perturbed truth of `ctx` (its baselines tuned
/// on the nominal rig), evaluated as `avc analyze` does (module documentation).
pub fn robustness_scan(
    ctx: &ExperimentContext,
    cases: &[RobustnessCase],
    kinds: &[ControllerKind],
    duration_s: f64,
) -> Result<Vec<RobustnessRow>, RobustnessError> {
    let mut rows = Vec::new();
    let mut all = vec![ControllerKind::Open];
    all.extend(kinds.iter().filter(|k| **k != ControllerKind::Open));
    for &case in cases {
        let p = case.perturbation();
        if !(p.frequency_scale.is_finite() && p.frequency_scale > 0.0) {
            return Err(RobustnessError::BadCase(format!(
                "frequency shift {} % leaves no positive frequency",
                case.frequency_shift_pct
            )));
        }
        let pctx = ctx.perturbed(p)?;
        let mut set = run_scenario_for(
            &pctx,
            Scenario::Random,
            Some(duration_s),
            &all,
            &mut |_, _| (),
        )?;
        let modes_hz: Vec<f64> = ctx
            .modes_hz()
            .iter()
            .map(|f| f * p.frequency_scale)
            .collect();
        set.manifest.modes_hz = modes_hz.clone();
        let results = evaluate_runs(&set, &AnalyzeSettings::default())?;
        for &kind in all.iter().filter(|k| **k != ControllerKind::Open) {
            let spectral_radius = match linear_law(&pctx, kind)? {
                Some(k) => {
                    let (closed, _) = truth_closed_loop(&pctx, &k)?;
                    let eig = closed
                        .a()
                        .eigenvalues()
                        .map_err(|_| ExperimentError::Lti(avc_ident::lti::LtiError::Eigen))?;
                    Some(eig.iter().fold(0.0f64, |r, z| r.max(z.norm())))
                }
                None => None,
            };
            let run = set.run(kind.name()).expect("every kind was run");
            let y = run
                .channel(&set.manifest.output)
                .expect("the manifest's output is recorded");
            let q = y.len() / 4;
            let u_max = set.manifest.u_max;
            let commands_calm = set.manifest.actuators.iter().all(|a| {
                run.channel(a).is_ok_and(|u| {
                    u.iter().all(|v| v.is_finite())
                        && u[u.len() - q..]
                            .iter()
                            .all(|v| v.abs() < (1.0 - 1e-9) * u_max)
                })
            });
            let bounded = commands_calm && rms(&y[y.len() - q..]) <= 2.0 * rms(&y[..q]);
            let attenuation_db = results
                .runs
                .iter()
                .find(|r| r.controller == kind.name())
                .and_then(|r| r.versus_open.as_ref())
                .map(|v| v.modes.iter().map(|m| m.attenuation_db()).collect())
                .unwrap_or_else(|| vec![None; modes_hz.len()]);
            rows.push(RobustnessRow {
                case,
                controller: kind.name().to_string(),
                spectral_radius,
                bounded,
                modes_hz: modes_hz.clone(),
                attenuation_db,
            });
        }
    }
    Ok(rows)
}

/// The scan as a Markdown table: one row per case and controller, the attenuation of the
/// first `modes` modes.
pub fn markdown_table(rows: &[RobustnessRow], modes: usize) -> String {
    let mut out = String::from("| freq shift | damping | controller | radius | stable |");
    for i in 1..=modes {
        out.push_str(&format!(" mode {i} (dB) |"));
    }
    out.push_str("\n|---:|---:|---|---:|---|");
    out.push_str(&"---:|".repeat(modes));
    out.push('\n');
    for r in rows {
        let radius = r
            .spectral_radius
            .map_or("-".to_string(), |v| format!("{v:.8}"));
        out.push_str(&format!(
            "| {:+.1} % | x{} | {} | {} | {} |",
            r.case.frequency_shift_pct,
            r.case.damping_scale,
            r.controller,
            radius,
            match r.stability() {
                Stability::Stable => "yes",
                Stability::Marginal => "marginal",
                Stability::Unstable => "**no**",
            }
        ));
        for i in 0..modes {
            match (
                r.modes_hz.get(i),
                r.attenuation_db.get(i).copied().flatten(),
            ) {
                (Some(f), Some(db)) => out.push_str(&format!(" {db:+.1} ({f:.1} Hz) |")),
                (Some(f), None) => out.push_str(&format!(" - ({f:.1} Hz) |")),
                _ => out.push_str(" |"),
            }
        }
        out.push('\n');
    }
    out
}
