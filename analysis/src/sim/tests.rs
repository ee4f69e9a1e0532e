//! Unit tests of the closed-loop simulator.

use super::*;
use faer::Mat;

/// `u = -gain * y` on every actuator; reports `y` as its "output error".
struct StaticGain {
    gain: f64,
    ninputs: usize,
    ts: f64,
    last_y: f64,
}

impl Controller for StaticGain {
    fn noutputs(&self) -> usize {
        1
    }
    fn ninputs(&self) -> usize {
        self.ninputs
    }
    fn ts(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.last_y = 0.0;
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        self.last_y = y[0];
        u.fill(-self.gain * y[0]);
    }
    fn telemetry(&self) -> Telemetry {
        Telemetry {
            output_error: Some(self.last_y),
            disturbance_estimate: None,
        }
    }
}

const TS: f64 = 5e-4;
// x+ = A x + b_u v + b_w w,  y = c x + d_u v + d_w w
const A: f64 = 0.95;
const BU: f64 = 0.2;
const BW: f64 = 0.5;
const C: f64 = 1.3;
const DU: f64 = 0.1;
const DW: f64 = 0.05;

fn first_order() -> StateSpace {
    let m = |r: usize, c: usize, v: &[f64]| Mat::from_fn(r, c, |i, j| v[i * c + j]);
    StateSpace::new(
        Domain::Discrete { ts: TS },
        m(1, 1, &[A]),
        m(1, 2, &[BU, BW]),
        m(1, 1, &[C]),
        m(1, 2, &[DU, DW]),
        vec!["u1".into(), "w".into()],
        vec!["y".into()],
    )
    .unwrap()
}

fn setup(u_max: f64, output_delay: usize, input_delay: usize) -> Setup {
    Setup {
        actuators: vec!["u1".into()],
        disturbances: vec!["w".into()],
        measured: vec!["y".into()],
        u_max,
        sensor_noise_rms: 0.0,
        input_noise_rms: 0.0,
        seed: 1,
        output_delay,
        input_delay,
        output_range: f64::INFINITY,
        slew_per_step: f64::INFINITY,
    }
}

fn gain(g: f64) -> StaticGain {
    StaticGain {
        gain: g,
        ninputs: 1,
        ts: TS,
        last_y: 0.0,
    }
}

fn disturbance(steps: usize) -> Vec<f64> {
    (0..steps)
        .map(|k| ((k as f64) * 0.37).sin() + 0.2)
        .collect()
}

/// The loop written out by hand for the scalar plant.
fn by_hand(w: &[f64], g: f64, u_max: f64, dy: usize, du: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut v) = (0.0, 0.0);
    let (mut ys, mut vs, mut us) = (Vec::new(), Vec::new(), Vec::new());
    for &wk in w {
        let y = C * x + DU * v + DW * wk;
        ys.push(y);
        let seen = if ys.len() > dy {
            ys[ys.len() - 1 - dy]
        } else {
            0.0
        };
        us.push(-g * seen);
        v = if us.len() > du {
            us[us.len() - 1 - du]
        } else {
            0.0
        };
        v = v.clamp(-u_max, u_max);
        vs.push(v);
        x = A * x + BU * v + BW * wk;
    }
    (ys, vs)
}

fn close(a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-13 * (1.0 + y.abs()),
            "step {k}: {x} vs {y}"
        );
    }
}

#[test]
fn static_gain_loop_equals_the_hand_recursion() {
    let w = disturbance(400);
    for (dy, du) in [(0, 0), (2, 0), (0, 3), (1, 2)] {
        let sim = ClosedLoop::new(&first_order(), setup(f64::INFINITY, dy, du)).unwrap();
        let run = sim.run(&mut gain(0.8), &[&w]).unwrap();
        let (ys, vs) = by_hand(&w, 0.8, f64::INFINITY, dy, du);
        close(run.channel("y").unwrap(), &ys);
        close(run.channel("u1").unwrap(), &vs);
        assert_eq!(run.channel("w").unwrap(), w.as_slice());
        // telemetry is recorded: the controller reports what it saw
        let seen: Vec<f64> = (0..w.len())
            .map(|k| if k >= dy { ys[k - dy] } else { 0.0 })
            .collect();
        close(run.channel("output_error").unwrap(), &seen);
        assert!(run
            .channel("d_estimate")
            .unwrap()
            .iter()
            .all(|v| v.is_nan()));
        assert_eq!(run.time()[10], 10.0 * TS);
        // as a time record: every channel but the unreported disturbance estimate
        let rec = run.to_record().unwrap();
        assert_eq!(rec.names(), ["w", "u1", "u1_cmd", "y", "output_error"]);
        assert_eq!(rec.fs_hz(), 1.0 / TS);
        assert_eq!(rec.channel("y").unwrap(), run.channel("y").unwrap());
    }
}

#[test]
fn amplifier_limit_is_enforced_whatever_the_controller_asks() {
    let w: Vec<f64> = disturbance(300).iter().map(|v| 10.0 * v).collect();
    let sim = ClosedLoop::new(&first_order(), setup(1.0, 0, 0)).unwrap();
    let run = sim.run(&mut gain(3.0), &[&w]).unwrap();
    let applied = run.channel("u1").unwrap();
    let command = run.channel("u1_cmd").unwrap();
    assert!(applied.iter().all(|v| v.abs() <= 1.0));
    assert!(command.iter().any(|v| v.abs() > 2.0));
    let clipped = applied.iter().filter(|v| v.abs() == 1.0).count();
    assert!(clipped > 50, "only {clipped} samples at the limit");
    let (ys, vs) = by_hand(&w, 3.0, 1.0, 0, 0);
    close(applied, &vs);
    close(run.channel("y").unwrap(), &ys);
}

#[test]
fn noise_is_reproducible_from_the_seed() {
    let w = disturbance(500);
    let noisy = |seed| {
        let s = Setup {
            sensor_noise_rms: 0.01,
            input_noise_rms: 0.02,
            seed,
            ..setup(2.0, 0, 0)
        };
        ClosedLoop::new(&first_order(), s)
            .unwrap()
            .run(&mut gain(0.8), &[&w])
            .unwrap()
    };
    let (r1, r2, r3) = (noisy(5), noisy(5), noisy(6));
    let bits = |r: &Run| -> Vec<u64> {
        r.channels()
            .iter()
            .flat_map(|c| c.data.iter().map(|v| v.to_bits()))
            .collect()
    };
    assert_eq!(bits(&r1), bits(&r2));
    let (y1, y3) = (r1.channel("y").unwrap(), r3.channel("y").unwrap());
    assert!(y1.iter().zip(y3).filter(|(a, b)| a != b).count() > 490);
    // the noise is there, at about the requested level, on top of the clean loop
    let (ys, _) = by_hand(&w, 0.8, 2.0, 0, 0);
    let dev = (y1
        .iter()
        .zip(&ys)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / 500.0)
        .sqrt();
    assert!(dev > 0.005 && dev < 0.2, "noise deviation {dev}");
}

#[test]
fn open_loop_run_is_the_plant_response_to_the_disturbance() {
    let w = disturbance(200);
    let sim = ClosedLoop::new(&first_order(), setup(200.0, 0, 0)).unwrap();
    let run = sim.run(&mut OpenLoop::new(1, 1, TS), &[&w]).unwrap();
    let (ys, _) = by_hand(&w, 0.0, 200.0, 0, 0);
    close(run.channel("y").unwrap(), &ys);
    assert!(run
        .with_role(Role::Applied)
        .all(|c| c.data.iter().all(|&v| v == 0.0)));
}

#[test]
fn wiring_errors_are_named() {
    let plant = first_order();
    let bad = Setup {
        actuators: vec!["u9".into()],
        ..setup(1.0, 0, 0)
    };
    assert!(matches!(
        ClosedLoop::new(&plant, bad),
        Err(SimError::UnknownChannel { .. })
    ));
    let twice = Setup {
        disturbances: vec!["u1".into()],
        ..setup(1.0, 0, 0)
    };
    assert_eq!(
        ClosedLoop::new(&plant, twice).unwrap_err(),
        SimError::DuplicateInput("u1".into())
    );
    assert!(matches!(
        ClosedLoop::new(&plant, setup(0.0, 0, 0)),
        Err(SimError::BadSetting { field: "u_max", .. })
    ));
    let sim = ClosedLoop::new(&plant, setup(1.0, 0, 0)).unwrap();
    let w = disturbance(10);
    assert!(matches!(
        sim.run(&mut OpenLoop::new(2, 1, TS), &[&w]),
        Err(SimError::ControllerShape { what: "inputs", .. })
    ));
    assert!(matches!(
        sim.run(&mut OpenLoop::new(1, 1, 1e-3), &[&w]),
        Err(SimError::SampleTime { .. })
    ));
    let mut nan = w.clone();
    nan[3] = f64::NAN;
    assert!(matches!(
        sim.run(&mut OpenLoop::new(1, 1, TS), &[&nan]),
        Err(SimError::BadDisturbance { .. })
    ));
}
