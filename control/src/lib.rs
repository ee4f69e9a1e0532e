//! `avc-control`: from models to controllers.
//!
//! - [`riccati`]: the discrete algebraic Riccati equation (structure-preserving doubling) and `dlqr`;
//! - [`kalman`]: the Kalman filter of the paper's eq. (8): time-varying and steady gains, observer;
//! - [`qp`]: Hildreth's QP (Wang 2009) with a relative stopping rule and warm start;
//! - [`rls`]: the RLS disturbance estimator and feed-forward of the paper's section 2.6;
//! - [`gramian`]: the observability Gramian (the coordinate-free metric of the DRC's fit);
//! - [`internal_model`]: Gamma(q^-1) from the disturbance generator and the augmented system (eq. 6);
//! - [`laguerre`]: Wang's discrete Laguerre networks (eq. 13-15);
//! - [`modal_weights`]: mode-dependent controller and observer weights (spectral projectors);
//! - [`mpc`]: the repetitive Laguerre MPC: offline design, input constraints, online controller;
//! - [`design`]: the complete design of `avc design` and its JSON;
//! - [`design_config`]: reading the design settings TOML ([`design::DesignConfig::read`]);
//! - [`step_timing`]: the wall time of the MPC's online step (the figure `avc design` prints);
//! - [`design_file`]: reading a design JSON back (rebuilt from its stored models, checked);
//! - [`design_mat`]: a design as MAT variables for Simulink/dSPACE (controller state space, MPC data);
//! - [`lqg`], [`pid`]: the baseline controllers of issue 7;
//! - [`measurement`]: the measurement check every controller applies to each sample (issue 17);
//! - [`linear`]: every controller's unconstrained law as a discrete state-space `K(z)` and its
//!   frequency response (closed-loop prediction);
//! - [`check`]: the shared [`check::MatrixError`] for malformed matrix arguments;
//! - [`controller`]: the real-time [`controller::Controller`] trait;
//! - [`testing`]: the trait's contract as checks (shapes, reset, no allocation) for tests.
//!
//! Every controller implements [`controller::Controller`], whose online `step` allocates nothing.

pub mod check;
pub mod controller;
pub mod design;
pub mod design_config;
pub mod design_file;
pub mod design_mat;
pub mod gramian;
pub mod internal_model;
pub mod kalman;
pub mod laguerre;
pub mod linear;
pub mod lqg;
pub mod measurement;
pub mod modal_weights;
pub mod mpc;
pub mod pid;
pub mod qp;
pub mod riccati;
pub mod rls;
pub mod step_timing;
pub mod testing;
