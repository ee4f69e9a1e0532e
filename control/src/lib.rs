//! `avc-control`: from models to controllers.
//!
//! - [`riccati`]: the discrete algebraic Riccati equation (structure-preserving doubling) and `dlqr`;
//! - [`kalman`]: the Kalman filter of the paper's eq. (8): time-varying and steady gains, observer;
//! - [`qp`]: Hildreth's QP (Wang 2009) with a relative stopping rule and warm start;
//! - [`rls`]: the RLS disturbance estimator and feed-forward of the paper's section 2.6;
//! - [`lqg`], [`pid`]: the baseline controllers of issue 7;
//! - [`check`]: the shared [`check::MatrixError`] for malformed matrix arguments;
//! - [`controller`]: the real-time [`controller::Controller`] trait.
//!
//! Every controller implements [`controller::Controller`], whose online `step` allocates nothing.

pub mod check;
pub mod controller;
pub mod kalman;
pub mod lqg;
pub mod pid;
pub mod qp;
pub mod riccati;
pub mod rls;
