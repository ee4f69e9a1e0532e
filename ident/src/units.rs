//! The physical unit of a channel, as a file or an instrument labels it (`m/s`, `V`, `Pa`,
//! `m/s2`): carried from a file to the FRF and record types and back, never converted.
//!
//! A channel's unit is an `Option<Unit>` (`None`: not known). [`Unit`] holds the label, what is
//! measured when the source says (`Acceleration`), and the UFF dataset 58 data characteristics
//! of the axis (records 9/10, fields 1–4: specific data type, length, force and temperature
//! exponents; I-DEAS universal file format, dataset 58 "Function at Nodal DOF"), so that a UFF
//! file read and written again keeps them.
//!
//! CSV form (FRF and time-record files, ARCHITECTURE.md): one comment line per channel whose
//! unit is known, `# <prefix>.<channel>=<label>` (prefix `unit` for a record's channels,
//! `output_unit` / `input_unit` for an FRF's); the quantity and the UFF codes are not written.
//! Files without these lines read with every unit unknown.

/// UFF dataset 58, records 8–11 (`Format(I10,3I5,2(1X,20A1))`), fields 1–4: the specific data
/// type (0 unknown, 1 general, 2 stress, 3 strain, 5 temperature, 6 heat flux, 8 displacement,
/// 9 reaction force, 11 velocity, 12 acceleration, 13 excitation force, 15 pressure, 16 mass,
/// 17 time, 18 frequency, 19 rpm, 20 order; writers use others, e.g. 21 for sound pressure) and
/// the length, force and temperature exponents (which the specification asks for with data
/// type 1, general, only). Fields 5 and 6 are the quantity and the label of [`Unit`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct UffCodes {
    pub data_type: i32,
    pub length_exp: i32,
    pub force_exp: i32,
    pub temperature_exp: i32,
}

/// The unit of one channel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unit {
    label: String,
    quantity: Option<String>,
    codes: UffCodes,
}

/// Why a unit label is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unit `{label}`: {problem}")]
pub struct UnitError {
    pub label: String,
    pub problem: &'static str,
}

/// Whether a label says "no unit": blank, or UFF's `NONE`.
fn is_none(label: &str) -> bool {
    let l = label.trim();
    l.is_empty() || l.eq_ignore_ascii_case("NONE")
}

impl Unit {
    /// A unit labelled `label` (trimmed); `None` for a blank label or `NONE`. A label holding a
    /// control character (a line break) is refused.
    pub fn new(label: &str) -> Result<Option<Unit>, UnitError> {
        if is_none(label) {
            return Ok(None);
        }
        if label.chars().any(char::is_control) {
            return Err(UnitError {
                label: label.escape_debug().to_string(),
                problem: "holds a control character",
            });
        }
        Ok(Some(Unit {
            label: label.trim().to_string(),
            quantity: None,
            codes: UffCodes::default(),
        }))
    }

    /// The same unit saying what is measured (`Acceleration`; blank or `NONE` leaves it unknown).
    pub fn with_quantity(mut self, quantity: &str) -> Unit {
        self.quantity = (!is_none(quantity)).then(|| quantity.trim().to_string());
        self
    }

    /// The same unit with the UFF data characteristics.
    pub fn with_codes(mut self, codes: UffCodes) -> Unit {
        self.codes = codes;
        self
    }

    /// The label, e.g. `m/s`.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// What is measured, when known.
    pub fn quantity(&self) -> Option<&str> {
        self.quantity.as_deref()
    }

    /// The UFF data characteristics (all 0 when the source had none).
    pub fn codes(&self) -> UffCodes {
        self.codes
    }
}

impl std::fmt::Display for Unit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label)
    }
}

/// The unit of a ratio `numerator / denominator` (an FRF's output over its input), e.g.
/// `m/s / V`; `None` unless both are known.
pub fn ratio(numerator: Option<&Unit>, denominator: Option<&Unit>) -> Option<String> {
    Some(format!("{} / {}", numerator?, denominator?))
}

/// The CSV comment lines (without `# `) of the known units of `names`, see the module
/// documentation.
pub fn to_comments(prefix: &str, names: &[String], units: &[Option<Unit>]) -> Vec<String> {
    names
        .iter()
        .zip(units)
        .filter_map(|(n, u)| Some(format!("{prefix}.{n}={}", u.as_ref()?)))
        .collect()
}

/// The units of `names` from CSV comments `(line, text)` of the form `<prefix>.<name>=<label>`.
/// A comment naming another channel, a channel given twice or a bad label is refused with its
/// line.
pub fn from_comments(
    comments: &[(usize, String)],
    prefix: &str,
    names: &[String],
) -> Result<Vec<Option<Unit>>, (usize, String)> {
    let mut units: Vec<Option<Unit>> = vec![None; names.len()];
    for (line, c) in comments {
        let Some((key, label)) = c.split_once('=') else {
            continue;
        };
        let Some(name) = key
            .trim()
            .strip_prefix(prefix)
            .and_then(|k| k.strip_prefix('.'))
        else {
            continue;
        };
        let Some(i) = names.iter().position(|n| n == name) else {
            return Err((
                *line,
                format!(
                    "`# {prefix}.{name}=`: no channel `{name}` (the file has: {})",
                    names.join(", ")
                ),
            ));
        };
        let unit = Unit::new(label).map_err(|e| (*line, e.to_string()))?;
        if units[i].is_some() {
            return Err((*line, format!("`# {prefix}.{name}=` given twice")));
        }
        units[i] = unit;
    }
    Ok(units)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn none_labels_are_unknown_units() {
        assert_eq!(Unit::new("NONE").unwrap(), None);
        assert_eq!(Unit::new("  ").unwrap(), None);
        assert_eq!(Unit::new(" m/s ").unwrap().unwrap().label(), "m/s");
        assert!(Unit::new("m\ns").is_err());
        let u = Unit::new("Pa").unwrap().unwrap().with_quantity("NONE");
        assert_eq!(u.quantity(), None);
    }

    #[test]
    fn ratio_needs_both_units() {
        let (v, ms) = (Unit::new("V").unwrap(), Unit::new("m/s").unwrap());
        assert_eq!(ratio(ms.as_ref(), v.as_ref()).as_deref(), Some("m/s / V"));
        assert_eq!(ratio(ms.as_ref(), None), None);
    }

    #[test]
    fn comments_round_trip_and_refuse_unknown_channels() {
        let n = names(&["ldv", "shaker"]);
        let u = vec![Unit::new("m/s").unwrap(), None];
        let lines = to_comments("unit", &n, &u);
        assert_eq!(lines, ["unit.ldv=m/s"]);
        let comments: Vec<(usize, String)> = vec![(1, "note".into()), (2, lines[0].clone())];
        assert_eq!(from_comments(&comments, "unit", &n).unwrap(), u);
        // A free-text `units:` note (the rig datasets) is not a unit line.
        let free = vec![(1, "units: ldv m/s; shaker N".to_string())];
        assert_eq!(from_comments(&free, "unit", &n).unwrap(), vec![None, None]);
        let bad = vec![(3, "unit.acc=m/s2".to_string())];
        let (line, msg) = from_comments(&bad, "unit", &n).unwrap_err();
        assert_eq!(line, 3);
        assert!(msg.contains("no channel `acc`"), "{msg}");
        let twice = vec![(1, "unit.ldv=m/s".into()), (2, "unit.ldv=V".into())];
        assert_eq!(from_comments(&twice, "unit", &n).unwrap_err().0, 2);
    }
}
