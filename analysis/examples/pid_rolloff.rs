//! What the PID's roll-off and its loop limits buy on the rig (issue 17): the PID of the
//! previous tuning (pulse-test RMS only, no roll-off; `reports/paper` before the roll-off) and
//! the PID tuned under the limits of `experiments::tuning` (truth-loop radius, amplification)
//! without a roll-off and with it at each cut-off given (Hz, default 150). Prints per PID its
//! gains, the pulse-test RMS ratio and its loop on the truth (radius without and with the
//! integrators' equilibrium, worst amplification and its line).
//!
//! ```text
//! cargo run --release -p avc-analysis --example pid_rolloff -- 100 150 200
//! ```

use avc_analysis::experiments::tuning::{pid_loop, tune_pid_with, PidTuning};
use avc_analysis::experiments::{BaselineSettings, ExperimentContext};
use avc_analysis::rig::config::RigConfig;
use avc_control::design::{DesignConfig, RepetitiveDesign};
use avc_control::measurement::MeasurementCheck;
use avc_control::pid::{AntiWindup, PidChannel, PidSettings};
use avc_ident::model_io::read_model;
use std::path::Path;

fn print(name: &str, ctx: &ExperimentContext, t: &PidTuning) {
    let l = pid_loop(ctx, &t.settings).unwrap();
    let gains: Vec<String> = t
        .settings
        .channels
        .iter()
        .map(|c| format!("[{:.4e}, {:.4e}, {:.4e}]", c.kp, c.ki, c.kd))
        .collect();
    println!(
        "{name}: {} | pulse RMS / open {} ({} runs) | radius {:.8} (with integrators {:.8}) | \
         worst {:+.1} dB at {:.1} Hz",
        gains.join(" "),
        t.cost_ratio.map_or("-".into(), |r| format!("{r:.4}")),
        t.evaluations,
        l.radius,
        l.full_radius,
        l.worst_db,
        l.worst_hz
    );
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let plant = read_model(&root.join("tests/data/rig_plant.json")).unwrap();
    let dist = read_model(&root.join("../datasets/appendix_a/disturbance.json")).unwrap();
    let config = DesignConfig::read(&root.join("../datasets/rig/design.toml")).unwrap();
    let design = RepetitiveDesign::new(&plant, &dist, &config).unwrap();
    let ctx = ExperimentContext::new(&RigConfig::default(), &design, &BaselineSettings::default())
        .unwrap();
    let channel = |kp, ki| PidChannel {
        output: 0,
        kp,
        ki,
        kd: 0.0,
        derivative_filter: avc_analysis::experiments::tuning::PID_DERIVATIVE_FILTER_S,
        rolloff_hz: None,
        u_max: 2.0,
    };
    let previous = PidSettings {
        ts: 5e-4,
        noutputs: 1,
        channels: vec![channel(2.011006, -528.0478), channel(2.413207, -1868.477)],
        anti_windup: AntiWindup::Clamping,
        measurement: MeasurementCheck::default(),
    };
    print("previous", &ctx, &PidTuning::fixed_gains(previous));
    let cutoffs: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a cut-off in Hz"))
        .collect();
    let cutoffs = if cutoffs.is_empty() {
        vec![150.0]
    } else {
        cutoffs
    };
    for rolloff in std::iter::once(None).chain(cutoffs.into_iter().map(Some)) {
        let name = rolloff.map_or("no roll-off".to_string(), |f| format!("roll-off {f} Hz"));
        match tune_pid_with(&ctx, rolloff) {
            Ok(t) => print(&name, &ctx, &t),
            Err(e) => println!("{name}: {e}"),
        }
    }
}
