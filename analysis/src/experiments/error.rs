//! Why an experiment cannot be set up or run.

/// Why an experiment cannot be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// The rig's truth model cannot be built.
    #[error("rig: {0}")]
    Truth(#[from] crate::rig::truth::TruthError),
    /// A model operation (discretisation, frequency response, channel selection) failed.
    #[error("model: {0}")]
    Lti(#[from] avc_ident::lti::LtiError),
    /// The design and the rig do not share a channel.
    #[error("the rig has no {what} `{name}`")]
    UnknownChannel { what: &'static str, name: String },
    /// The design's actuator gains match the truth's neither in DAQ nor in actuator volts.
    #[error(
        "the design plant's actuator gain is {ratio:.3e} x the rig's per amplifier-input volt \
         (expected about 1, or 1/{gain} for a design in actuator volts): not a model of this rig"
    )]
    Units { ratio: f64, gain: f64 },
    /// The design lets the MPC ask for more than the amplifier delivers.
    #[error(
        "the design constrains `{actuator}` to {design_v} V at the actuator, above the \
         amplifier's {limit_v} V (a design in DAQ volts needs umax = limit / gain)"
    )]
    ConstraintAboveLimit {
        actuator: String,
        design_v: f64,
        limit_v: f64,
    },
    /// The simulator refused the wiring or a run.
    #[error("simulation: {0}")]
    Sim(#[from] crate::sim::SimError),
    /// A fault specification does not fit the bench.
    #[error("{0}")]
    Fault(#[from] crate::sim::FaultError),
    /// A scenario signal cannot be generated.
    #[error("signal: {0}")]
    Signal(#[from] crate::signals::SignalError),
    /// The repetitive MPC cannot be built from the design.
    #[error("mpc: {0}")]
    Mpc(#[from] avc_control::mpc::controller::ControllerBuildError),
    /// The PID settings are invalid.
    #[error("{0}")]
    Pid(#[from] avc_control::pid::PidError),
    /// The LQG cannot be designed.
    #[error("{0}")]
    Lqg(#[from] avc_control::lqg::LqgError),
    /// A run cannot be turned into a time record (it diverged).
    #[error("run `{controller}`: {source}")]
    Record {
        controller: String,
        #[source]
        source: avc_ident::record::RecordError,
    },
    /// An evaluation step of a tuning procedure failed.
    #[error("evaluation: {0}")]
    Eval(#[from] crate::evaluate::EvalError),
    /// A tuning procedure found no admissible setting.
    #[error("tuning: {0}")]
    Tuning(String),
}
