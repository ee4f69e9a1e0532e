//! Faults injected into a closed-loop run (issue 17): what a bench meets and no nominal
//! simulation contains.
//!
//! A fault is written `KIND@START+DURATION` (seconds; `DURATION` may be `inf`), e.g.
//! `ldv-dropout@2+0.05`. The kinds, with `<output>` a measured output and `<actuator>` an
//! actuator of the [`Setup`] (the rig's channel names, not fixed ones):
//! - `<output>-dropout`: the sensor delivers `NaN` (a vibrometer's speckle dropout);
//! - `<output>-stuck`: the sensor holds the last value it delivered before `START` (a frozen
//!   decoder);
//! - `<output>-clip`: the sensor's range is exceeded: it reads its limit
//!   `+-output_range` with the sign of the true value (needs a finite range);
//! - `<actuator>-open`: the actuator line is open: it delivers 0 V whatever the amplifier
//!   outputs (the amplifier itself keeps slewing towards its command);
//! - `plant-shift:PCT`: the truth's modal frequencies shifted by `PCT` percent (temperature,
//!   added mass) during the interval; the plant is provided by the caller
//!   ([`FaultPlan::new`]), in the same state coordinates, so the state carries over.
//!
//! Fault interval: the steps `k` with `START <= k ts < START + DURATION`, i.e. from step
//! `round(START / ts)` for `round(DURATION / ts)` steps. The sensor faults act on the sample
//! after noise and range clip, so the recorded output is what the controller saw.

use super::{PlantMatrices, Setup};
use avc_ident::lti::StateSpace;

/// What goes wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// The sensor delivers `NaN`.
    Dropout,
    /// The sensor holds its last value.
    Stuck,
    /// The sensor reads its range limit.
    Clip,
    /// The actuator delivers 0 V.
    Open,
    /// The truth's modal frequencies shifted by this many percent.
    PlantShift { percent: f64 },
}

impl FaultKind {
    /// The suffix of a channel fault (`dropout`, `stuck`, `clip`, `open`); `None` for the
    /// plant shift.
    pub fn suffix(self) -> Option<&'static str> {
        match self {
            FaultKind::Dropout => Some("dropout"),
            FaultKind::Stuck => Some("stuck"),
            FaultKind::Clip => Some("clip"),
            FaultKind::Open => Some("open"),
            FaultKind::PlantShift { .. } => None,
        }
    }
}

/// One fault as given on the command line: kind, channel, interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Fault {
    /// The channel (a measured output or an actuator); `None` for the plant shift.
    pub channel: Option<String>,
    pub kind: FaultKind,
    /// Start, s (>= 0).
    pub start_s: f64,
    /// Duration, s (>= 0, may be infinite).
    pub duration_s: f64,
}

/// A fault specification that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// Not of the form `KIND@START+DURATION`.
    #[error("fault `{spec}`: expected KIND@START+DURATION (seconds), e.g. ldv-dropout@2+0.05")]
    Syntax { spec: String },
    /// The kind is not one of the known ones.
    #[error(
        "fault `{spec}`: unknown kind `{kind}` (expected <output>-dropout, <output>-stuck, \
         <output>-clip, <actuator>-open or plant-shift:PCT)"
    )]
    UnknownKind { spec: String, kind: String },
    /// A time or the shift is not a number in its range.
    #[error("fault `{spec}`: {field} {problem}, found `{value}`")]
    BadNumber {
        spec: String,
        field: &'static str,
        problem: &'static str,
        value: String,
    },
    /// The channel is not one the rig has for this kind.
    #[error("fault `{spec}`: the rig has no {what} `{channel}` (it has: {available})")]
    UnknownChannel {
        spec: String,
        what: &'static str,
        channel: String,
        available: String,
    },
    /// A clip fault on a sensor without a finite range.
    #[error("fault `{spec}`: the sensor `{channel}` has no finite range to exceed")]
    NoRange { spec: String, channel: String },
    /// The shifted plant does not fit the loop (states, channels).
    #[error("fault `{spec}`: the shifted plant does not fit the loop: {problem}")]
    ShiftedPlant { spec: String, problem: String },
}

fn number(
    spec: &str,
    field: &'static str,
    text: &str,
    ok: impl Fn(f64) -> bool,
    problem: &'static str,
) -> Result<f64, FaultError> {
    match text.trim().parse::<f64>() {
        Ok(v) if ok(v) => Ok(v),
        _ => Err(FaultError::BadNumber {
            spec: spec.to_string(),
            field,
            problem,
            value: text.to_string(),
        }),
    }
}

impl std::str::FromStr for Fault {
    type Err = FaultError;
    /// Parse `KIND@START+DURATION` (module documentation). The channel is checked later,
    /// against the loop ([`FaultPlan::new`]).
    fn from_str(spec: &str) -> Result<Self, FaultError> {
        let syntax = || FaultError::Syntax {
            spec: spec.to_string(),
        };
        let (kind, interval) = spec.split_once('@').ok_or_else(syntax)?;
        let (start, duration) = interval.split_once('+').ok_or_else(syntax)?;
        let start_s = number(
            spec,
            "START",
            start,
            |v| v.is_finite() && v >= 0.0,
            "must be a finite number of seconds >= 0",
        )?;
        let duration_s = number(
            spec,
            "DURATION",
            duration,
            |v| !v.is_nan() && v >= 0.0,
            "must be a number of seconds >= 0 (or inf)",
        )?;
        let unknown = || FaultError::UnknownKind {
            spec: spec.to_string(),
            kind: kind.to_string(),
        };
        let (channel, kind) = if let Some(pct) = kind.strip_prefix("plant-shift:") {
            let percent = number(
                spec,
                "PCT",
                pct,
                |v| v.is_finite() && v > -100.0,
                "must be a finite percentage > -100",
            )?;
            (None, FaultKind::PlantShift { percent })
        } else {
            let (channel, suffix) = kind.rsplit_once('-').ok_or_else(unknown)?;
            let kind = [
                FaultKind::Dropout,
                FaultKind::Stuck,
                FaultKind::Clip,
                FaultKind::Open,
            ]
            .into_iter()
            .find(|k| k.suffix() == Some(suffix))
            .ok_or_else(unknown)?;
            if channel.is_empty() {
                return Err(unknown());
            }
            (Some(channel.to_string()), kind)
        };
        Ok(Fault {
            channel,
            kind,
            start_s,
            duration_s,
        })
    }
}

impl std::fmt::Display for Fault {
    /// The canonical `KIND@START+DURATION` (what the manifest records).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.kind, &self.channel) {
            (FaultKind::PlantShift { percent }, _) => write!(f, "plant-shift:{percent}")?,
            (kind, Some(channel)) => write!(f, "{channel}-{}", kind.suffix().unwrap_or(""))?,
            (kind, None) => write!(f, "{}", kind.suffix().unwrap_or(""))?,
        }
        write!(f, "@{}+{}", self.start_s, self.duration_s)
    }
}

impl Fault {
    /// The fault's interval in steps of `ts`: `[first, end)` (`end` saturating for an
    /// infinite duration).
    pub fn steps(&self, ts: f64) -> (usize, usize) {
        let first = (self.start_s / ts).round() as usize;
        let len = (self.duration_s / ts).round();
        let len = if len.is_finite() && len < usize::MAX as f64 {
            len as usize
        } else {
            usize::MAX
        };
        (first, first.saturating_add(len))
    }
}

/// What a resolved fault acts on.
#[derive(Clone, Debug)]
pub(crate) enum Target {
    /// Measured output `index` (dropout, stuck, clip).
    Sensor { index: usize, kind: FaultKind },
    /// Actuator `index` delivers 0 V.
    Actuator { index: usize },
    /// The plant's matrices replaced.
    Plant(Box<PlantMatrices>),
}

/// A fault checked against the loop, in steps.
#[derive(Clone, Debug)]
pub(crate) struct ActiveFault {
    pub(crate) target: Target,
    pub(crate) first: usize,
    pub(crate) end: usize,
}

impl ActiveFault {
    pub(crate) fn active(&self, k: usize) -> bool {
        self.first <= k && k < self.end
    }
}

/// The faults of one run, checked against the loop ([`super::ClosedLoop::run_with_faults`]).
#[derive(Clone, Debug, Default)]
pub struct FaultPlan {
    pub(crate) faults: Vec<ActiveFault>,
    specs: Vec<Fault>,
}

impl FaultPlan {
    /// No fault.
    pub fn none() -> Self {
        FaultPlan::default()
    }

    /// Check `faults` against `setup` (the channels the rig has, the sensor range) at sample
    /// time `ts`; `shifted(percent)` gives the plant with its modal frequencies shifted, in the
    /// loop's state coordinates (only called for a plant shift).
    pub fn new(
        setup: &Setup,
        ts: f64,
        faults: &[Fault],
        mut shifted: impl FnMut(&Fault, f64) -> Result<PlantMatrices, FaultError>,
    ) -> Result<Self, FaultError> {
        let mut active = Vec::with_capacity(faults.len());
        for f in faults {
            let spec = f.to_string();
            let find = |what: &'static str, names: &[String], channel: &str| {
                names
                    .iter()
                    .position(|n| n == channel)
                    .ok_or_else(|| FaultError::UnknownChannel {
                        spec: spec.clone(),
                        what,
                        channel: channel.to_string(),
                        available: names.join(", "),
                    })
            };
            let channel = f.channel.as_deref().unwrap_or("");
            let target = match f.kind {
                FaultKind::PlantShift { percent } => Target::Plant(Box::new(shifted(f, percent)?)),
                FaultKind::Open => Target::Actuator {
                    index: find("actuator", &setup.actuators, channel)?,
                },
                kind => {
                    let index = find("measured output", &setup.measured, channel)?;
                    if kind == FaultKind::Clip && !setup.output_range.is_finite() {
                        return Err(FaultError::NoRange {
                            spec,
                            channel: channel.to_string(),
                        });
                    }
                    Target::Sensor { index, kind }
                }
            };
            let (first, end) = f.steps(ts);
            active.push(ActiveFault { target, first, end });
        }
        Ok(FaultPlan {
            faults: active,
            specs: faults.to_vec(),
        })
    }

    /// The faults as given, in order.
    pub fn faults(&self) -> &[Fault] {
        &self.specs
    }

    /// Whether there is no fault.
    pub fn is_empty(&self) -> bool {
        self.specs.is_empty()
    }
}

/// The matrices of `plant` wired like `setup` (the shifted plant of a `plant-shift` fault), or
/// why it does not fit a loop of `nstates` states.
pub fn shifted_matrices(
    plant: &StateSpace,
    setup: &Setup,
    nstates: usize,
    spec: &Fault,
) -> Result<PlantMatrices, FaultError> {
    let problem = |problem: String| FaultError::ShiftedPlant {
        spec: spec.to_string(),
        problem,
    };
    if plant.nstates() != nstates {
        return Err(problem(format!(
            "{} states, the loop has {nstates}",
            plant.nstates()
        )));
    }
    PlantMatrices::new(plant, setup).map_err(|e| problem(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_print_back() {
        for (text, channel, kind, start, duration) in [
            (
                "ldv-dropout@2+0.05",
                Some("ldv"),
                FaultKind::Dropout,
                2.0,
                0.05,
            ),
            ("ldv-stuck@1.5+0.2", Some("ldv"), FaultKind::Stuck, 1.5, 0.2),
            (
                "my-sensor-clip@0+1",
                Some("my-sensor"),
                FaultKind::Clip,
                0.0,
                1.0,
            ),
            ("piezo1-open@3+5", Some("piezo1"), FaultKind::Open, 3.0, 5.0),
            (
                "plant-shift:-2.5@10+inf",
                None,
                FaultKind::PlantShift { percent: -2.5 },
                10.0,
                f64::INFINITY,
            ),
        ] {
            let f: Fault = text.parse().unwrap();
            assert_eq!(f.channel.as_deref(), channel, "{text}");
            assert_eq!(f.kind, kind, "{text}");
            assert_eq!((f.start_s, f.duration_s), (start, duration), "{text}");
            assert_eq!(f.to_string(), text);
        }
        let f: Fault = "ldv-dropout@2+0.05".parse().unwrap();
        assert_eq!(f.steps(5e-4), (4000, 4100));
    }

    #[test]
    fn bad_specs_are_named_errors() {
        let err = |s: &str| s.parse::<Fault>().unwrap_err();
        assert!(matches!(err("ldv-dropout"), FaultError::Syntax { .. }));
        assert!(matches!(err("ldv-dropout@2"), FaultError::Syntax { .. }));
        assert!(matches!(
            err("ldv-melt@2+1"),
            FaultError::UnknownKind { .. }
        ));
        assert!(matches!(
            err("-dropout@2+1"),
            FaultError::UnknownKind { .. }
        ));
        assert!(matches!(
            err("ldv-dropout@2+-1"),
            FaultError::BadNumber {
                field: "DURATION",
                ..
            }
        ));
        assert!(matches!(
            err("ldv-dropout@-2+1"),
            FaultError::BadNumber { field: "START", .. }
        ));
        assert!(matches!(
            err("plant-shift:x@0+1"),
            FaultError::BadNumber { field: "PCT", .. }
        ));
        let e = err("ldv-dropout@2+-1").to_string();
        assert!(e.contains("ldv-dropout@2+-1") && e.contains(">= 0"), "{e}");
    }
}
