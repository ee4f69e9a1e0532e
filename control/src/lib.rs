//! `avc-control`: from models to controllers.
//!
//! Every controller implements [`controller::Controller`], whose online `step` allocates nothing.

pub mod check;
pub mod controller;
pub mod design;
pub mod internal_model;
pub mod kalman;
pub mod laguerre;
pub mod mpc;
pub mod qp;
pub mod riccati;
pub mod rls;
