//! What every [`Controller`] must do, as checks a test can run on any implementation: the
//! shapes it declares, a `reset` that brings back the very same commands, and an online `step`
//! that allocates nothing on the heap (the trait's contract).
//!
//! The allocation check needs [`CountingAllocator`] as the test binary's global allocator:
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOCATOR: avc_control::testing::CountingAllocator = avc_control::testing::CountingAllocator;
//! ```
//!
//! It counts the allocations of the calling thread only, so tests running in parallel threads
//! of one binary do not see each other's.

use crate::controller::Controller;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting the allocations (and reallocations) of each thread.
pub struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a
// thread-local `Cell` without destructor, which allocates nothing itself.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Heap allocations made by `f` on this thread (0 whatever `f` does when [`CountingAllocator`]
/// is not the global allocator: see [`counting_is_installed`]).
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|c| c.get());
    f();
    ALLOCATIONS.with(|c| c.get()) - before
}

/// Whether [`CountingAllocator`] is the global allocator (a zero of [`allocations_in`] then
/// means something).
pub fn counting_is_installed() -> bool {
    allocations_in(|| drop(std::hint::black_box(vec![0u8; 16]))) > 0
}

/// Why a controller fails [`check_controller`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContractError {
    #[error("{name}: declares {what} = {value}")]
    Shape {
        name: String,
        what: &'static str,
        value: f64,
    },
    #[error("{name}: command {index} at step {step} is {value} (not finite)")]
    NotFinite {
        name: String,
        step: usize,
        index: usize,
        value: f64,
    },
    #[error("{name}: after reset, step {step} commands {again:?} instead of {first:?}")]
    NotReproducible {
        name: String,
        step: usize,
        first: Vec<f64>,
        again: Vec<f64>,
    },
    #[error("{name}: {count} heap allocations in {steps} steps")]
    Allocates {
        name: String,
        count: usize,
        steps: usize,
    },
    #[error("the counting allocator is not the global allocator: allocations cannot be checked")]
    NotCounting,
}

/// Check the [`Controller`] contract on `controller`, fed `steps` measurements `y(k)`
/// (`measurement(k, output)`):
/// 1. shapes: at least one output and one input, a finite sample time > 0;
/// 2. every command finite;
/// 3. `reset` then the same measurements give bit-identical commands;
/// 4. the steps after `reset` (and `telemetry`) allocate nothing ([`CountingAllocator`] must be
///    the global allocator).
pub fn check_controller(
    name: &str,
    controller: &mut dyn Controller,
    steps: usize,
    measurement: impl Fn(usize, usize) -> f64,
) -> Result<(), ContractError> {
    let shape = |what, value: f64, ok: bool| {
        if ok {
            Ok(())
        } else {
            Err(ContractError::Shape {
                name: name.into(),
                what,
                value,
            })
        }
    };
    let (p, m, ts) = (controller.noutputs(), controller.ninputs(), controller.ts());
    shape("noutputs", p as f64, p > 0)?;
    shape("ninputs", m as f64, m > 0)?;
    shape("ts", ts, ts.is_finite() && ts > 0.0)?;
    if !counting_is_installed() {
        return Err(ContractError::NotCounting);
    }
    let mut y = vec![0.0; p];
    let mut u = vec![0.0; m];
    let mut first = vec![0.0; m * steps];
    controller.reset();
    for k in 0..steps {
        for (i, v) in y.iter_mut().enumerate() {
            *v = measurement(k, i);
        }
        controller.step(&y, &mut u);
        if let Some((index, &value)) = u.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ContractError::NotFinite {
                name: name.into(),
                step: k,
                index,
                value,
            });
        }
        first[k * m..(k + 1) * m].copy_from_slice(&u);
    }
    let mut again = vec![0.0; m * steps];
    controller.reset();
    let count = allocations_in(|| {
        for k in 0..steps {
            for (i, v) in y.iter_mut().enumerate() {
                *v = measurement(k, i);
            }
            controller.step(&y, &mut u);
            let _ = std::hint::black_box(controller.telemetry());
            again[k * m..(k + 1) * m].copy_from_slice(&u);
        }
    });
    if let Some(k) = (0..steps).find(|&k| first[k * m..(k + 1) * m] != again[k * m..(k + 1) * m]) {
        return Err(ContractError::NotReproducible {
            name: name.into(),
            step: k,
            first: first[k * m..(k + 1) * m].to_vec(),
            again: again[k * m..(k + 1) * m].to_vec(),
        });
    }
    if count > 0 {
        return Err(ContractError::Allocates {
            name: name.into(),
            count,
            steps,
        });
    }
    Ok(())
}
