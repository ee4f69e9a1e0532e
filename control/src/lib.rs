//! `avc-control`: from models to controllers.
//!
//! Every controller implements [`controller::Controller`], whose online `step` allocates nothing.

pub mod controller;
pub mod internal_model;
pub mod laguerre;
