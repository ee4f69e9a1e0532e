//! The integration tests of `avc-analysis`, one module per subject, in one test binary.

/// Counts the heap allocations of each thread (the no-allocation checks).
#[global_allocator]
static ALLOCATOR: avc_control::testing::CountingAllocator = avc_control::testing::CountingAllocator;

mod common;
mod contract;
mod drc;
mod experiments;
mod faults;
mod figures;
mod overload;
mod predict;
mod rig_dataset;
mod sim_alloc;
mod tune;
