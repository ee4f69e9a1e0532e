//! The simulator's step loop does not allocate: a run allocates the same number of blocks
//! (its workspaces and output buffers) whatever its length.

use avc_analysis::sim::{ClosedLoop, OpenLoop, Setup};
use avc_ident::lti::{Domain, StateSpace};
use faer::Mat;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations of the current thread only (the test harness has its own threads).
struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
        let before = ALLOCATIONS.with(Cell::get);
        let run = sim.run(&mut ctrl, &[&w]).unwrap();
        let n = ALLOCATIONS.with(Cell::get) - before;
        drop(run);
        n
    };
    assert_eq!(count(100), count(20_000));
}
