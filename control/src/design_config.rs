//! Reading the design settings TOML of `avc design --config` ([`DesignConfig::read`]): the keys
//! are those of the design JSON's `settings`, every one optional (the paper's defaults fill the
//! rest), unknown keys refused. `[measurement]` is the check of every measurement sample
//! ([`crate::measurement::MeasurementCheck`]: `range` none, `frozen_samples = 20`,
//! `innovation_sigmas = 50`, `short_gap = 0.1` s, `ramp = 0.1` s). The one reader of that file: the CLI, the examples and the tests
//! that use `datasets/rig/design.toml` all go through it.

use crate::design::DesignConfig;
use std::path::{Path, PathBuf};

/// Why a design settings file cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignConfigError {
    /// The file cannot be read.
    #[error("{path}: cannot read: {message}")]
    Read { path: PathBuf, message: String },
    /// Not TOML, an unknown key, or a value of the wrong type (1-based line and column).
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
}

impl DesignConfig {
    /// Read the design settings TOML at `path`.
    pub fn read(path: &Path) -> Result<Self, DesignConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| DesignConfigError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, path)
    }

    /// Parse design settings from TOML `text`; `path` names the source in errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, DesignConfigError> {
        toml::from_str(text).map_err(|e: toml::de::Error| {
            let at = e.span().map_or(0, |s| s.start).min(text.len());
            let before = &text[..at];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            DesignConfigError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().replace('\n', " ").trim().to_string(),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mpc::design::LaguerreBasis;

    #[test]
    fn overrides_only_what_it_names() {
        let c = DesignConfig::from_toml(
            "internal_model = \"full\"\n[mpc]\nbasis = \"scaled\"\n[constraints]\nhorizon = 20\n",
            Path::new("c.toml"),
        )
        .unwrap();
        assert_eq!(c.internal_model, "full");
        assert_eq!(c.mpc.basis, LaguerreBasis::Scaled);
        assert_eq!(c.mpc.horizon, 20);
        assert_eq!(c.constraints.horizon, 20);
        assert_eq!(c.constraints.umax, vec![200.0]);
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let e = DesignConfig::from_toml("ts = 5e-4\n[mpc]\nhorizn = 3\n", Path::new("c.toml"))
            .unwrap_err();
        match &e {
            DesignConfigError::Syntax { line, column, .. } => assert_eq!((*line, *column), (3, 1)),
            other => panic!("{other:?}"),
        }
        let text = e.to_string();
        assert!(
            text.starts_with("c.toml:3:1: ") && text.contains("horizn"),
            "{text}"
        );
        let e = DesignConfig::from_toml("ts = \"fast\"\n", Path::new("c.toml")).unwrap_err();
        assert!(e.to_string().starts_with("c.toml:1:6: "), "{e}");
        let e = DesignConfig::read(Path::new("/nonexistent/c.toml")).unwrap_err();
        assert!(matches!(e, DesignConfigError::Read { .. }), "{e}");
    }

    #[test]
    fn the_measurement_check_reads_with_its_defaults() {
        let c = DesignConfig::from_toml(
            "[measurement]\nrange = 0.2\nfrozen_samples = 0\n",
            Path::new("c.toml"),
        )
        .unwrap();
        let m = &c.measurement;
        assert_eq!((m.range, m.frozen_samples), (Some(0.2), 0));
        assert_eq!((m.innovation_sigmas, m.short_gap, m.ramp), (50.0, 0.1, 0.1));
        assert_eq!(DesignConfig::default().measurement.range, None);
        let e = DesignConfig::from_toml("[measurement]\nfrozen = 3\n", Path::new("c.toml"));
        assert!(e.unwrap_err().to_string().contains("frozen"));
    }

    #[test]
    fn the_rig_settings_read() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/rig/design.toml");
        let c = DesignConfig::read(&path).unwrap();
        assert_eq!(c.constraints.umax, vec![2.0]);
    }
}
