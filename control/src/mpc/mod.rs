//! Repetitive Laguerre MPC of the paper (sections 2.2-2.5): the offline design ([`design`]), the
//! input constraints on the actual input ([`constraints`]) and the online controller
//! ([`controller`]) with its saturation handling ([`rollout`]). Every interpretation choice is listed in `control/INTERPRETATION.md`.

pub mod constraints;
pub mod controller;
pub mod design;
pub mod rollout;
