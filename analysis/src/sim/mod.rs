//! Closed-loop simulation of a discrete plant with a [`Controller`] in the loop.
//!
//! The plant is a discrete [`StateSpace`] at the control rate whose inputs are the actuators
//! (driven by the controller through the amplifier) and the disturbance channel(s) (driven by the
//! given signals); the measured outputs are what the controller sees. Per step `k`
//! (`t_k = k ts`, state `x(0) = 0`, controller reset at the start of every run):
//!
//! 1. `y(k) = C x(k) + D_u v(k-1) + D_w w(k) + n_m(k)`: the sensor samples before the new
//!    command goes out, so a feedthrough `D_u` sees the voltage `v(k-1)` still held by the DAC
//!    (`v(-1) = 0`); `n_m` is white Gaussian sensor noise; the result is clipped to the sensors'
//!    range `output_range`.
//! 2. The controller reads `y(k - d_y)` (output delay `d_y` whole samples, zeros before the
//!    start) and writes its command `u(k)`.
//! 3. The amplifier applies `v(k) = clamp(u(k - d_u) + n_i(k), -u_max, u_max)` (input delay `d_u`
//!    samples, white Gaussian input noise `n_i`, paper Fig. 2), moved by at most `slew_per_step`
//!    from `v(k-1)`: the limit holds whatever the controller asks for.
//! 4. `x(k+1) = A x(k) + B_u v(k) + B_w w(k)`.
//!
//! Noise is seeded: ChaCha8 (`seed_from_u64(seed)`) with stream 1 for the sensor and stream 2
//! for the input noise, `rand_distr::StandardNormal` scaled by the RMS. Same setup, signals and
//! seed give the same [`Run`] bit for bit.
//!
//! The step loop does not allocate: every workspace and output buffer is sized before it starts.
//!
//! Faults ([`faults`], [`ClosedLoop::run_with_faults`]): during a fault's interval a sensor
//! fault replaces the sample of step 1 after its noise and clip (so the controller and the
//! recording see it), an open actuator line delivers `v_j = 0` to the plant in steps 3-4 (the
//! amplifier's own state keeps slewing), a plant shift replaces the plant's matrices.

pub mod faults;

pub use faults::{Fault, FaultError, FaultKind, FaultPlan};

use crate::runs::{command_channel, DISTURBANCE_ESTIMATE_CHANNEL, OBSERVER_ERROR_CHANNEL};
use avc_control::controller::{Controller, Telemetry};
use avc_ident::lti::{Domain, StateSpace};
use avc_ident::record::{RecordError, TimeRecord};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Why a simulation cannot be set up or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The plant is continuous; the simulator needs it discretised at the control rate.
    #[error("the plant must be discrete-time at the control rate (discretise it first)")]
    ContinuousPlant,
    /// A named actuator, disturbance or output is not a channel of the plant.
    #[error("unknown plant {kind} `{name}` (the plant has: {available})")]
    UnknownChannel {
        kind: &'static str,
        name: String,
        available: String,
    },
    /// A plant input is listed twice (as actuator and disturbance, or twice in one list).
    #[error("plant input `{0}` is assigned twice")]
    DuplicateInput(String),
    /// Two recorded channels would carry the same name.
    #[error("recorded channel name `{0}` is used twice; rename the plant channel")]
    DuplicateChannel(String),
    /// The setup has no disturbance channel (the run length comes from the disturbance).
    #[error("at least one disturbance channel is needed")]
    NoDisturbance,
    /// The controller's input or output count differs from the setup's.
    #[error("controller has {found} {what}, the setup has {expected}")]
    ControllerShape {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// The controller runs at another sample time than the plant.
    #[error("controller sample time {controller} s differs from the plant's {plant} s")]
    SampleTime { plant: f64, controller: f64 },
    /// A scalar setting is out of range.
    #[error("field `{field}`: {problem}, found {value}")]
    BadSetting {
        field: &'static str,
        problem: &'static str,
        value: f64,
    },
    /// The number of disturbance signals differs from the setup's disturbance channels.
    #[error("{found} disturbance signals given, the setup has {expected} channels")]
    DisturbanceCount { expected: usize, found: usize },
    /// A disturbance signal is empty, has another length than the first, or a non-finite sample.
    #[error("disturbance `{channel}`: {problem}")]
    BadDisturbance { channel: String, problem: String },
}

/// How the controller, the disturbance and the noise are connected to the plant.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// Plant inputs driven by the controller, in the controller's command order.
    pub actuators: Vec<String>,
    /// Plant inputs driven by the disturbance signals, in signal order. Plant inputs in
    /// neither list are held at 0.
    pub disturbances: Vec<String>,
    /// Plant outputs the controller measures, in the controller's measurement order.
    pub measured: Vec<String>,
    /// Amplifier limit: the applied voltage is clamped to `[-u_max, u_max]` (V, > 0; may be
    /// `f64::INFINITY` for an ideal amplifier).
    pub u_max: f64,
    /// RMS of the white sensor noise added to each measured output (>= 0).
    pub sensor_noise_rms: f64,
    /// RMS of the white noise added to each actuator command before the amplifier limit (>= 0).
    pub input_noise_rms: f64,
    /// Seed of the noise generators.
    pub seed: u64,
    /// Whole samples between the sensor and the controller.
    pub output_delay: usize,
    /// Whole samples between the controller and the amplifier.
    pub input_delay: usize,
    /// Measuring range of the sensors: each measured output is clipped to
    /// `[-output_range, output_range]` after its noise (> 0; `f64::INFINITY`: no clip).
    pub output_range: f64,
    /// Slew limit of the amplifier: the applied voltage changes by at most this much from one
    /// step to the next (V per step, > 0; `f64::INFINITY`: none). The shape of the slewing edge
    /// inside the sample is not modelled: the limit matters when it is below the largest step a
    /// command makes.
    pub slew_per_step: f64,
}

/// What a recorded channel holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// A disturbance signal `w` (plant input name).
    Disturbance,
    /// The voltage applied to an actuator after noise and the amplifier limit, `v` (plant input name).
    Applied,
    /// The controller's command before delay, noise and limit, `u` (`<actuator>_cmd`).
    Command,
    /// A measured output, noise included, as the controller's sensor sees it (plant output name).
    Output,
    /// The controller's observer output error ([`Telemetry::output_error`]; `output_error`).
    OutputError,
    /// The controller's disturbance estimate ([`Telemetry::disturbance_estimate`]; `d_estimate`).
    DisturbanceEstimate,
}

/// One recorded signal of a [`Run`].
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Channel name, unique in the run.
    pub name: String,
    /// What the channel holds.
    pub role: Role,
    /// One sample per step; NaN where the controller reports no such quantity.
    pub data: Vec<f64>,
}

/// A recorded simulation: the time axis and named channels of equal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    ts: f64,
    time: Vec<f64>,
    channels: Vec<Channel>,
}

impl Run {
    /// Sample time in seconds.
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Time of each step, `k ts` seconds.
    pub fn time(&self) -> &[f64] {
        &self.time
    }
    /// All channels in recording order: disturbances, applied voltages, commands, outputs,
    /// output error, disturbance estimate.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }
    /// The data of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.data.as_slice())
    }
    /// The channels with the given role, in recording order.
    pub fn with_role(&self, role: Role) -> impl Iterator<Item = &Channel> {
        self.channels.iter().filter(move |c| c.role == role)
    }

    /// The run as a time record (`fs = 1 / ts`, start 0 s) with every channel in recording
    /// order, except the telemetry channels the controller never reported (all NaN, e.g. the
    /// open loop's observer error). `NaN` elsewhere is a missing sample (a sensor dropout,
    /// telemetry of a rejected sample: a record with gaps, [`TimeRecord::with_gaps`]); an
    /// infinite sample (a diverged run) is an error.
    pub fn to_record(&self) -> Result<TimeRecord, RecordError> {
        let kept: Vec<&Channel> = self
            .channels
            .iter()
            .filter(|c| {
                let telemetry = matches!(c.role, Role::OutputError | Role::DisturbanceEstimate);
                !(telemetry && c.data.iter().all(|v| v.is_nan()))
            })
            .collect();
        TimeRecord::with_gaps(
            1.0 / self.ts,
            0.0,
            kept.iter().map(|c| c.name.clone()).collect(),
            kept.iter().map(|c| c.data.clone()).collect(),
        )
    }
}

/// A controller that never acts (all commands 0): the open-loop reference run.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenLoop {
    ninputs: usize,
    noutputs: usize,
    ts: f64,
}

impl OpenLoop {
    /// Zero commands on `ninputs` actuators, reading `noutputs` outputs every `ts` seconds.
    pub fn new(ninputs: usize, noutputs: usize, ts: f64) -> Self {
        Self {
            ninputs,
            noutputs,
            ts,
        }
    }
}

impl Controller for OpenLoop {
    fn noutputs(&self) -> usize {
        self.noutputs
    }
    fn ninputs(&self) -> usize {
        self.ninputs
    }
    fn ts(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {}
    fn step(&mut self, _y: &[f64], u: &mut [f64]) {
        u.fill(0.0);
    }
}

/// A dense row-major block of a plant matrix: the rows `rows` and columns `cols` of `m`.
fn block(m: &faer::Mat<f64>, rows: &[usize], cols: &[usize]) -> Vec<f64> {
    rows.iter()
        .flat_map(|&i| cols.iter().map(move |&j| m[(i, j)]))
        .collect()
}

/// `out += M v` for a dense row-major `M` with `v.len()` columns.
#[inline]
fn add_mul(out: &mut [f64], m: &[f64], v: &[f64]) {
    if v.is_empty() {
        return;
    }
    for (o, row) in out.iter_mut().zip(m.chunks_exact(v.len())) {
        *o += row.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    }
}

/// A plant's matrices as the loop uses them: dense row-major blocks of the wired channels.
#[derive(Clone, Debug)]
pub struct PlantMatrices {
    a: Vec<f64>,
    bu: Vec<f64>,
    bw: Vec<f64>,
    c: Vec<f64>,
    du: Vec<f64>,
    dw: Vec<f64>,
}

impl PlantMatrices {
    /// The blocks of `plant` for the actuators, disturbances and measured outputs of `setup`.
    pub fn new(plant: &StateSpace, setup: &Setup) -> Result<Self, SimError> {
        let act = index_of("input", plant.inputs(), &setup.actuators)?;
        let dist = index_of("input", plant.inputs(), &setup.disturbances)?;
        let meas = index_of("output", plant.outputs(), &setup.measured)?;
        let states: Vec<usize> = (0..plant.nstates()).collect();
        Ok(PlantMatrices {
            a: block(plant.a(), &states, &states),
            bu: block(plant.b(), &states, &act),
            bw: block(plant.b(), &states, &dist),
            c: block(plant.c(), &meas, &states),
            du: block(plant.d(), &meas, &act),
            dw: block(plant.d(), &meas, &dist),
        })
    }
}

/// The plant and its wiring, ready to run closed loops.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    setup: Setup,
    ts: f64,
    nstates: usize,
    plant: PlantMatrices,
}

fn index_of(
    kind: &'static str,
    names: &[String],
    wanted: &[String],
) -> Result<Vec<usize>, SimError> {
    wanted
        .iter()
        .map(|w| {
            names
                .iter()
                .position(|n| n == w)
                .ok_or_else(|| SimError::UnknownChannel {
                    kind,
                    name: w.clone(),
                    available: names.join(", "),
                })
        })
        .collect()
}

impl ClosedLoop {
    /// Validate the wiring of `setup` against the discrete `plant`.
    pub fn new(plant: &StateSpace, setup: Setup) -> Result<Self, SimError> {
        let Domain::Discrete { ts } = plant.domain() else {
            return Err(SimError::ContinuousPlant);
        };
        if setup.disturbances.is_empty() {
            return Err(SimError::NoDisturbance);
        }
        let matrices = PlantMatrices::new(plant, &setup)?;
        let assigned: Vec<&String> = setup.actuators.iter().chain(&setup.disturbances).collect();
        for (i, name) in assigned.iter().enumerate() {
            if assigned[..i].contains(name) {
                return Err(SimError::DuplicateInput((*name).clone()));
            }
        }
        for (field, value) in [
            ("u_max", setup.u_max),
            ("output_range", setup.output_range),
            ("slew_per_step", setup.slew_per_step),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(SimError::BadSetting {
                    field,
                    problem: "must be > 0",
                    value,
                });
            }
        }
        for (field, value) in [
            ("sensor_noise_rms", setup.sensor_noise_rms),
            ("input_noise_rms", setup.input_noise_rms),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::BadSetting {
                    field,
                    problem: "must be finite and >= 0",
                    value,
                });
            }
        }
        let mut names: Vec<String> = setup.disturbances.clone();
        names.extend(setup.actuators.iter().cloned());
        names.extend(setup.actuators.iter().map(|a| command_channel(a)));
        names.extend(setup.measured.iter().cloned());
        names.extend([
            OBSERVER_ERROR_CHANNEL.to_string(),
            DISTURBANCE_ESTIMATE_CHANNEL.to_string(),
        ]);
        for (i, name) in names.iter().enumerate() {
            if names[..i].contains(name) {
                return Err(SimError::DuplicateChannel(name.clone()));
            }
        }
        Ok(Self {
            ts,
            nstates: plant.nstates(),
            plant: matrices,
            setup,
        })
    }

    /// Number of plant states.
    pub fn nstates(&self) -> usize {
        self.nstates
    }

    /// The wiring this loop was built with.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Sample time of the plant in seconds.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    fn check(
        &self,
        controller: &dyn Controller,
        disturbance: &[&[f64]],
    ) -> Result<usize, SimError> {
        let s = &self.setup;
        for (what, expected, found) in [
            ("inputs", s.actuators.len(), controller.ninputs()),
            ("outputs", s.measured.len(), controller.noutputs()),
        ] {
            if expected != found {
                return Err(SimError::ControllerShape {
                    what,
                    expected,
                    found,
                });
            }
        }
        let cts = controller.ts();
        let same_rate = (cts - self.ts).abs() <= 1e-9 * self.ts;
        if !same_rate {
            return Err(SimError::SampleTime {
                plant: self.ts,
                controller: cts,
            });
        }
        if disturbance.len() != s.disturbances.len() {
            return Err(SimError::DisturbanceCount {
                expected: s.disturbances.len(),
                found: disturbance.len(),
            });
        }
        let steps = disturbance[0].len();
        for (name, w) in s.disturbances.iter().zip(disturbance) {
            let problem = if steps == 0 {
                Some("is empty".to_string())
            } else if w.len() != steps {
                Some(format!("has {} samples, the first has {steps}", w.len()))
            } else {
                w.iter()
                    .position(|v| !v.is_finite())
                    .map(|k| format!("sample {k} is not finite"))
            };
            if let Some(problem) = problem {
                return Err(SimError::BadDisturbance {
                    channel: name.clone(),
                    problem,
                });
            }
        }
        Ok(steps)
    }

    /// Simulate one run: as many steps as the disturbance signals have samples (one signal per
    /// disturbance channel of the setup, in its order). The controller is reset first.
    pub fn run(
        &self,
        controller: &mut dyn Controller,
        disturbance: &[&[f64]],
    ) -> Result<Run, SimError> {
        self.run_with_faults(controller, disturbance, &FaultPlan::none())
    }

    /// [`ClosedLoop::run`] with the faults of `plan` injected (module documentation).
    pub fn run_with_faults(
        &self,
        controller: &mut dyn Controller,
        disturbance: &[&[f64]],
        plan: &FaultPlan,
    ) -> Result<Run, SimError> {
        let steps = self.check(controller, disturbance)?;
        let s = &self.setup;
        let (n, mu, mw, p) = (
            self.nstates,
            s.actuators.len(),
            s.disturbances.len(),
            s.measured.len(),
        );
        let (dy, du) = (s.output_delay, s.input_delay);

        // workspaces
        let mut x = vec![0.0; n];
        let mut x_next = vec![0.0; n];
        let mut w = vec![0.0; mw];
        let mut y = vec![0.0; p];
        let mut y_line = vec![0.0; p * (dy + 1)]; // ring of measured outputs
        let mut u_line = vec![0.0; mu * (du + 1)]; // ring of commands
        let mut amp = vec![0.0f64; mu]; // amplifier output, held until the next step
        let mut v = vec![0.0; mu]; // voltage delivered to the actuators
        let mut held = vec![0.0; p]; // the last sample delivered, for a stuck sensor
        let mut rng_sensor = ChaCha8Rng::seed_from_u64(s.seed);
        rng_sensor.set_stream(1);
        let mut rng_input = ChaCha8Rng::seed_from_u64(s.seed);
        rng_input.set_stream(2);

        // recordings
        let mut rec_w = vec![vec![0.0; steps]; mw];
        let mut rec_v = vec![vec![0.0; steps]; mu];
        let mut rec_u = vec![vec![0.0; steps]; mu];
        let mut rec_y = vec![vec![0.0; steps]; p];
        let mut rec_err = vec![0.0; steps];
        let mut rec_dhat = vec![0.0; steps];

        controller.reset();
        for k in 0..steps {
            for (wj, sig) in w.iter_mut().zip(disturbance) {
                *wj = sig[k];
            }
            let mut pm = &self.plant;
            for f in plan.faults.iter().filter(|f| f.active(k)) {
                if let faults::Target::Plant(shifted) = &f.target {
                    pm = shifted;
                }
            }
            // 1. measurement, with the previously applied voltage on the feedthrough
            y.fill(0.0);
            add_mul(&mut y, &pm.c, &x);
            add_mul(&mut y, &pm.du, &v);
            add_mul(&mut y, &pm.dw, &w);
            if s.sensor_noise_rms > 0.0 {
                for yi in y.iter_mut() {
                    *yi += s.sensor_noise_rms * rng_sensor.sample::<f64, _>(StandardNormal);
                }
            }
            for yi in y.iter_mut() {
                *yi = yi.clamp(-s.output_range, s.output_range);
            }
            for f in plan.faults.iter().filter(|f| f.active(k)) {
                if let faults::Target::Sensor { index, kind } = f.target {
                    y[index] = match kind {
                        FaultKind::Dropout => f64::NAN,
                        FaultKind::Stuck => held[index],
                        _ => s.output_range.copysign(y[index]),
                    };
                }
            }
            held.copy_from_slice(&y);
            // 2. the controller sees y(k - d_y): the ring's oldest slot (zeros before the start)
            let slot_y = k % (dy + 1);
            y_line[slot_y * p..(slot_y + 1) * p].copy_from_slice(&y);
            let seen_y = (k + 1) % (dy + 1);
            let slot_u = k % (du + 1);
            controller.step(
                &y_line[seen_y * p..(seen_y + 1) * p],
                &mut u_line[slot_u * mu..(slot_u + 1) * mu],
            );
            let Telemetry {
                output_error,
                disturbance_estimate,
            } = controller.telemetry();
            for (j, rec) in rec_u.iter_mut().enumerate() {
                rec[k] = u_line[slot_u * mu + j];
            }
            // 3. amplifier: the command u(k - d_u) (the ring's oldest slot), input noise, limit
            let seen_u = (k + 1) % (du + 1);
            for (j, aj) in amp.iter_mut().enumerate() {
                let cmd = u_line[seen_u * mu + j];
                let noise = if s.input_noise_rms > 0.0 {
                    s.input_noise_rms * rng_input.sample::<f64, _>(StandardNormal)
                } else {
                    0.0
                };
                let limited = (cmd + noise).clamp(-s.u_max, s.u_max);
                *aj = if s.slew_per_step.is_finite() && aj.is_finite() {
                    limited.clamp(*aj - s.slew_per_step, *aj + s.slew_per_step)
                } else {
                    limited
                };
            }
            v.copy_from_slice(&amp);
            for f in plan.faults.iter().filter(|f| f.active(k)) {
                if let faults::Target::Actuator { index } = f.target {
                    v[index] = 0.0;
                }
            }
            // 4. state update
            x_next.fill(0.0);
            add_mul(&mut x_next, &pm.a, &x);
            add_mul(&mut x_next, &pm.bu, &v);
            add_mul(&mut x_next, &pm.bw, &w);
            std::mem::swap(&mut x, &mut x_next);

            for (rec, wj) in rec_w.iter_mut().zip(&w) {
                rec[k] = *wj;
            }
            for (rec, vj) in rec_v.iter_mut().zip(&v) {
                rec[k] = *vj;
            }
            for (rec, yi) in rec_y.iter_mut().zip(&y) {
                rec[k] = *yi;
            }
            rec_err[k] = output_error.unwrap_or(f64::NAN);
            rec_dhat[k] = disturbance_estimate.unwrap_or(f64::NAN);
        }

        let mut channels = Vec::with_capacity(2 * mu + mw + p + 2);
        let mut push = |name: String, role, data| channels.push(Channel { name, role, data });
        for (name, data) in s.disturbances.iter().zip(rec_w) {
            push(name.clone(), Role::Disturbance, data);
        }
        for (name, data) in s.actuators.iter().zip(rec_v) {
            push(name.clone(), Role::Applied, data);
        }
        for (name, data) in s.actuators.iter().zip(rec_u) {
            push(command_channel(name), Role::Command, data);
        }
        for (name, data) in s.measured.iter().zip(rec_y) {
            push(name.clone(), Role::Output, data);
        }
        push(OBSERVER_ERROR_CHANNEL.into(), Role::OutputError, rec_err);
        push(
            DISTURBANCE_ESTIMATE_CHANNEL.into(),
            Role::DisturbanceEstimate,
            rec_dhat,
        );
        Ok(Run {
            ts: self.ts,
            time: (0..steps).map(|k| k as f64 * self.ts).collect(),
            channels,
        })
    }
}

#[cfg(test)]
mod tests;
