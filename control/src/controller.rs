//! The real-time controller interface shared by every controller of the workbench
//! (repetitive MPC, MPC + DRC, PID, LQG) and driven by the closed-loop simulator.

/// What a controller exposes besides its commands, for the run files and the figures.
///
/// The paper's rig has one output and one disturbance channel; these refer to the first output
/// and the scalar disturbance estimate. `None` where the controller has no such quantity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Telemetry {
    /// Observer output error `y(k) - C x_hat(k)` of the first output.
    pub output_error: Option<f64>,
    /// Disturbance estimate `d_hat(k)` (RLS, paper section 2.6).
    pub disturbance_estimate: Option<f64>,
}

/// A discrete-time controller running at a fixed sample time.
///
/// `step` is the online path: implementations must not allocate on the heap in it (all
/// workspaces are sized at construction), so it can run inside a hard real-time loop.
pub trait Controller {
    /// Number of measured outputs read by [`Controller::step`].
    fn noutputs(&self) -> usize;
    /// Number of actuator commands written by [`Controller::step`].
    fn ninputs(&self) -> usize;
    /// Sample time in seconds.
    fn ts(&self) -> f64;
    /// Back to the initial state (observer, integrators, warm starts, estimator).
    fn reset(&mut self);
    /// One control period: read the measurement `y` (length `noutputs`), write the actuator
    /// commands `u` (length `ninputs`, volts at the actuators) to apply until the next step.
    fn step(&mut self, y: &[f64], u: &mut [f64]);
    /// Internal signals of the last step.
    fn telemetry(&self) -> Telemetry {
        Telemetry::default()
    }
}
