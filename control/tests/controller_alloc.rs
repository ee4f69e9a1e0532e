//! The controller step allocates nothing on the heap (a counting global allocator).
mod mpc_common;

use avc_control::controller::Controller;
use avc_control::design::DesignConfig;
use avc_control::mpc::controller::{RepetitiveMpc, RuntimeOptions};
use mpc_common::loop_sim::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_allocates_nothing() {
    for (name, amp, nc) in [
        ("osc103.86", 30.0, 1),
        ("full", 3.0, 1),
        ("osc103.86", 30.0, 3),
    ] {
        let mut config = DesignConfig {
            internal_model: name.to_string(),
            ..DesignConfig::default()
        };
        config.constraints.horizon = nc;
        let d = full_design(&config);
        let mut ctl = RepetitiveMpc::new(&d, RuntimeOptions::from_design(&d)).unwrap();
        let mut plant = PlantSim::new(&d);
        let mut u = [0.0; 2];
        ALLOCATIONS.store(0, Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        for k in 0..2000 {
            let dist = amp * (2.0 * std::f64::consts::PI * 16.0 * k as f64 * 5e-4).sin();
            ctl.step(&[plant.output()], &mut u);
            let applied = [u[0].clamp(-200.0, 200.0), u[1].clamp(-200.0, 200.0)];
            ctl.set_applied_input(&applied);
            plant.advance(&applied, dist);
            if k == 1000 {
                ctl.reset();
            }
            let _ = ctl.telemetry();
        }
        COUNTING.with(|c| c.set(false));
        let n = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(ctl.qp_stats().calls > 0, "{name}: constraints never active");
        assert_eq!(
            n, 0,
            "{name}, Nc = {nc}: {n} heap allocations in 2000 steps"
        );
    }
}
