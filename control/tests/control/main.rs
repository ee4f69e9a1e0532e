//! The integration tests of `avc-control`, one module per subject, in one test binary.

/// Counts the heap allocations of each thread (the no-allocation checks).
#[global_allocator]
static ALLOCATOR: avc_control::testing::CountingAllocator = avc_control::testing::CountingAllocator;

mod common;
mod contract;
mod controller;
mod controller_alloc;
mod faults;
mod internal_model;
mod kalman_reference;
mod laguerre;
mod lqg_baseline;
mod mpc_common;
mod mpc_design;
mod no_alloc;
mod qp_reference;
mod riccati_reference;
mod rls_reference;
