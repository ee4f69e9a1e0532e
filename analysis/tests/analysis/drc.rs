//! Issue 7, "DRC that barely acts": MPC vs MPC+DRC (the paper's RLS feed-forward, section 2.6)
//! on the Appendix A plant, pulse (amplitude 1, 2.5 s on) and linear chirp (1 -> 250 Hz in 5 s),
//! and the correlation of the estimate d_hat(k) with d(k-1) (REFERENCE §10.5). Run with
//! `--nocapture` for the numbers; the test pins the finding that the feed-forward changes the
//! RMS by less than 1 % in both scenarios.

use crate::common::{appendix_a_loop, rms, TS};
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions};

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn drc_changes_the_rms_by_under_one_percent() {
    let (sim, design) = appendix_a_loop();
    let n = 10_000;
    let pulse: Vec<f64> = (0..n).map(|k| if k < 5_000 { 1.0 } else { 0.0 }).collect();
    let t_end = n as f64 * TS;
    let chirp: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * TS;
            (2.0 * std::f64::consts::PI * (t + 0.5 * 249.0 * t * t / t_end)).sin()
        })
        .collect();
    for (name, w) in [("pulse", &pulse), ("chirp", &chirp)] {
        let mut y_rms = [0.0; 2];
        for (i, drc) in [false, true].into_iter().enumerate() {
            let mut opts = RuntimeOptions::from_design(&design);
            opts.drc = drc;
            let mut c = RepetitiveMpc::new(&design, opts).unwrap();
            let run = sim.run(&mut c, &[w]).unwrap();
            y_rms[i] = rms(run.channel("ldv").unwrap());
            if drc {
                let d_hat = run.channel("d_estimate").unwrap();
                let r = correlation(&d_hat[1..], &w[..n - 1]);
                println!(
                    "{name}: corr(d_hat(k), d(k-1)) = {r:.4}, RMS d_hat {:.4e}",
                    rms(d_hat)
                );
            }
        }
        let change = y_rms[1] / y_rms[0] - 1.0;
        println!(
            "{name}: RMS y MPC {:.6e}, MPC+DRC {:.6e} ({:+.3} %)",
            y_rms[0],
            y_rms[1],
            100.0 * change
        );
        assert!(
            change.abs() < 0.01,
            "{name}: DRC changed the RMS by {change}"
        );
    }
}
