//! The simulator's step loop does not allocate: a run allocates the same number of blocks
//! (its workspaces and output buffers) whatever its length.

use avc_analysis::sim::{ClosedLoop, OpenLoop, Setup};
use avc_control::testing::{allocations_in, counting_is_installed};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;

#[test]
fn allocations_do_not_grow_with_the_number_of_steps() {
    let ts = 5e-4;
    let plant = StateSpace::new(
        Domain::Discrete { ts },
        Mat::from_fn(2, 2, |i, j| [[0.9, 0.1], [-0.1, 0.9]][i][j]),
        Mat::from_fn(2, 2, |i, j| [[0.1, 0.2], [0.0, 0.3]][i][j]),
        Mat::from_fn(1, 2, |_, j| [1.0, 0.5][j]),
        Mat::zeros(1, 2),
        vec!["u1".into(), "w".into()],
        vec!["y".into()],
    )
    .unwrap();
    let setup = Setup {
        actuators: vec!["u1".into()],
        disturbances: vec!["w".into()],
        measured: vec!["y".into()],
        u_max: 1.0,
        sensor_noise_rms: 0.01,
        input_noise_rms: 0.01,
        seed: 3,
        output_delay: 2,
        input_delay: 1,
        output_range: f64::INFINITY,
        slew_per_step: f64::INFINITY,
    };
    let sim = ClosedLoop::new(&plant, setup).unwrap();
    let count = |steps: usize| {
        let w = vec![1.0; steps];
        let mut ctrl = OpenLoop::new(1, 1, ts);
        let mut run = None;
        let n = allocations_in(|| run = Some(sim.run(&mut ctrl, &[&w]).unwrap()));
        drop(run);
        n
    };
    assert!(counting_is_installed());
    assert_eq!(count(100), count(20_000));
}
