//! A runs directory: the closed-loop experiments of one scenario, one time record per controller,
//! plus a `manifest.json` saying which channel is what (ARCHITECTURE.md, "Runs directory").
//!
//! The same layout serves simulated runs (`avc simulate`) and a user's recorded lab runs, so
//! both go through the same evaluation (`avc analyze`).

use avc_ident::band::Band;
use avc_ident::import::{self, Format, ImportError, RecordOptions};
use avc_ident::record::{write_record, RecordFileError, TimeRecord};
use std::path::{Path, PathBuf};

/// The reference run's controller name in a [`RunSet`].
pub const OPEN_LOOP: &str = "open";

/// The channel holding the observer output error `y - C x_hat` (as `avc simulate` records it).
pub const OBSERVER_ERROR_CHANNEL: &str = "output_error";

/// The channel of the disturbance estimate `d_hat` (as `avc simulate` records it).
pub const DISTURBANCE_ESTIMATE_CHANNEL: &str = "d_estimate";

/// Suffix of a command channel: `<actuator>_cmd` (as `avc simulate` records it).
pub const COMMAND_SUFFIX: &str = "_cmd";

/// The command channel of `actuator`: the controller's command before delay, noise and limit.
pub fn command_channel(actuator: &str) -> String {
    format!("{actuator}{COMMAND_SUFFIX}")
}

/// Which channel is what, and the settings needed to judge the runs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Scenario name (`pulse`, `chirp`, `random`, `saturation`, or a user's label).
    pub scenario: String,
    /// Controllers, one run file `<name>.csv` (or `.uff`, `.unv`, `.mat`) each; `open` (if
    /// present) is the reference.
    pub controllers: Vec<String>,
    /// The disturbance channel (e.g. `shaker`).
    pub disturbance: String,
    /// The measured output (e.g. `ldv`).
    pub output: String,
    /// The actuator channels (e.g. `piezo1`, `piezo2`), volts at the actuators.
    pub actuators: Vec<String>,
    /// Actuator limit, volts (paper: 200).
    pub u_max: f64,
    /// Natural frequencies (Hz) at which attenuation is reported.
    #[serde(default)]
    pub modes_hz: Vec<f64>,
    /// The band the disturbance excites, `[f0, f1]` Hz (a [`Band`] of positive width, closed) (`avc simulate`: the scenario's, e.g.
    /// `[6, 25]` for the saturation chirp). `avc analyze` judges attenuation per mode, the band
    /// RMS ratio and the amplifying bands only inside it; without it, a mode counts as excited
    /// by the open-loop coherence ([`crate::evaluate::mode_excited`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub excitation_hz: Option<Band>,
    /// Free-form provenance (seed, design file, rig settings...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Faults injected into every run, as `KIND@START+DURATION` (`avc simulate --fault`,
    /// [`crate::sim::faults`]); a lab run may list the faults it knows of. `avc analyze`
    /// reports their intervals and takes its time-domain metrics outside them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<String>,
}

/// Why a runs directory cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum RunsError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: malformed manifest: {msg}")]
    Manifest {
        path: PathBuf,
        line: usize,
        column: usize,
        msg: String,
    },
    #[error("{path}: {msg}")]
    Invalid { path: PathBuf, msg: String },
    #[error(transparent)]
    Import(#[from] ImportError),
    #[error(transparent)]
    Record(#[from] RecordFileError),
    #[error(transparent)]
    Write(#[from] avc_ident::fsio::WriteError),
}

/// A scenario's runs, in manifest order.
#[derive(Clone, Debug)]
pub struct RunSet {
    pub manifest: Manifest,
    pub runs: Vec<(String, TimeRecord)>,
}

impl RunSet {
    /// The run of one controller.
    pub fn run(&self, controller: &str) -> Option<&TimeRecord> {
        self.runs
            .iter()
            .find(|(c, _)| c == controller)
            .map(|(_, r)| r)
    }
}

fn check(manifest: &Manifest, runs: &[(String, TimeRecord)], path: &Path) -> Result<(), RunsError> {
    let invalid = |msg: String| RunsError::Invalid {
        path: path.to_path_buf(),
        msg,
    };
    if !(manifest.u_max.is_finite() && manifest.u_max > 0.0) {
        return Err(invalid(format!(
            "u_max must be > 0 V, found {}",
            manifest.u_max
        )));
    }
    if let Some(band) = manifest.excitation_hz {
        if band.is_open() || band.width() <= 0.0 {
            return Err(invalid(format!(
                "excitation_hz must be [f0, f1] with 0 <= f0 < f1, found {band}"
            )));
        }
    }
    if manifest.controllers.is_empty() {
        return Err(invalid("the manifest lists no controllers".into()));
    }
    for (name, rec) in runs {
        for ch in std::iter::once(&manifest.disturbance)
            .chain(std::iter::once(&manifest.output))
            .chain(&manifest.actuators)
        {
            rec.channel(ch)
                .map_err(|e| invalid(format!("run `{name}`: {e}")))?;
        }
        if (rec.fs_hz() - runs[0].1.fs_hz()).abs() > 1e-9 * rec.fs_hz() {
            return Err(invalid(format!(
                "run `{name}` is sampled at {} Hz, run `{}` at {} Hz",
                rec.fs_hz(),
                runs[0].0,
                runs[0].1.fs_hz()
            )));
        }
    }
    Ok(())
}

/// The extensions a run file may have, in the order they are looked for.
const RUN_EXTENSIONS: [&str; 4] = ["csv", "uff", "unv", "mat"];

/// The run file of `controller` in `dir`: `<controller>.csv`, `.uff`, `.unv` or `.mat`, whichever
/// exists (with `format` other than [`Format::Auto`], only that format's extensions); an error if
/// none or more than one exists.
pub fn run_file(dir: &Path, controller: &str, format: Format) -> Result<PathBuf, RunsError> {
    let candidates: Vec<PathBuf> = RUN_EXTENSIONS
        .iter()
        .map(|ext| dir.join(format!("{controller}.{ext}")))
        .filter(|p| format == Format::Auto || import::resolve(p, Format::Auto).ok() == Some(format))
        .collect();
    let found: Vec<&PathBuf> = candidates.iter().filter(|p| p.is_file()).collect();
    let names = |ps: &[&PathBuf]| {
        ps.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match found.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(RunsError::Invalid {
            path: dir.to_path_buf(),
            msg: format!(
                "no run file for controller `{controller}` (looked for {})",
                names(&candidates.iter().collect::<Vec<_>>())
            ),
        }),
        many => Err(RunsError::Invalid {
            path: dir.to_path_buf(),
            msg: format!(
                "controller `{controller}` has more than one run file ({}); keep one or give --format",
                names(many)
            ),
        }),
    }
}

/// Read `dir/manifest.json` and the run file of every controller it lists (see [`run_file`];
/// `opts` for MAT numeric matrices).
pub fn read_runs(dir: &Path, format: Format, opts: &RecordOptions) -> Result<RunSet, RunsError> {
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath).map_err(|source| RunsError::Io {
        path: mpath.clone(),
        source,
    })?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| RunsError::Manifest {
        path: mpath.clone(),
        line: e.line(),
        column: e.column(),
        msg: e.to_string(),
    })?;
    let runs = manifest
        .controllers
        .iter()
        .map(|c| {
            let path = run_file(dir, c, format)?;
            Ok((
                c.clone(),
                import::read_record_with_gaps(&path, format, opts)?,
            ))
        })
        .collect::<Result<Vec<_>, RunsError>>()?;
    check(&manifest, &runs, &mpath)?;
    Ok(RunSet { manifest, runs })
}

/// Write the runs and the manifest into `dir` (created if needed), each file atomically.
pub fn write_runs(set: &RunSet, dir: &Path) -> Result<(), RunsError> {
    check(&set.manifest, &set.runs, &dir.join("manifest.json"))?;
    std::fs::create_dir_all(dir).map_err(|source| RunsError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    for (name, rec) in &set.runs {
        write_record(
            rec,
            &dir.join(format!("{name}.csv")),
            &[&format!("controller={name}")],
        )?;
    }
    let mut json =
        serde_json::to_string_pretty(&set.manifest).expect("manifest serialisation cannot fail");
    json.push('\n');
    avc_ident::fsio::write_atomic(&dir.join("manifest.json"), json.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use avc_ident::uff::Encoding;

    fn record(scale: f64) -> TimeRecord {
        let n = 100;
        let d: Vec<f64> = (0..n).map(|k| (k as f64 * 0.1).sin()).collect();
        let y: Vec<f64> = d.iter().map(|v| v * scale).collect();
        let u = vec![0.0; n];
        TimeRecord::new(
            2000.0,
            0.0,
            vec![
                "shaker".into(),
                "piezo1".into(),
                "piezo2".into(),
                "ldv".into(),
            ],
            vec![d, u.clone(), u, y],
        )
        .unwrap()
    }

    #[test]
    fn round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("avc_runs_{}", std::process::id()));
        let manifest = Manifest {
            scenario: "pulse".into(),
            controllers: vec!["open".into(), "mpc".into()],
            disturbance: "shaker".into(),
            output: "ldv".into(),
            actuators: vec!["piezo1".into(), "piezo2".into()],
            u_max: 200.0,
            modes_hz: vec![16.1],
            excitation_hz: Band::new(0.0, 500.0).ok(),
            description: None,
            faults: Vec::new(),
        };
        let set = RunSet {
            manifest: manifest.clone(),
            runs: vec![("open".into(), record(1.0)), ("mpc".into(), record(0.5))],
        };
        write_runs(&set, &dir).unwrap();
        let back = read_runs(&dir, Format::Auto, &RecordOptions::default()).unwrap();
        assert_eq!(back.manifest, manifest);
        assert_eq!(back.run("mpc").unwrap(), &record(0.5));
        // A second run file for `mpc` (binary UFF, doubles): ambiguous unless a format is given.
        let auto = RecordOptions::default();
        let uff = dir.join("mpc.uff");
        let data = import::Data::Record(record(0.5));
        import::write_data(&data, &uff, Format::Auto, Encoding::Binary, &[]).unwrap();
        let e = read_runs(&dir, Format::Auto, &auto).unwrap_err();
        assert!(e.to_string().contains("more than one run file"), "{e}");
        let e = read_runs(&dir, Format::Uff, &auto).unwrap_err();
        assert!(
            e.to_string().contains("no run file for controller `open`"),
            "{e}"
        );
        assert_eq!(read_runs(&dir, Format::Csv, &auto).unwrap().runs, back.runs);
        std::fs::remove_file(dir.join("mpc.csv")).unwrap();
        let mixed = read_runs(&dir, Format::Auto, &auto).unwrap();
        assert_eq!(
            mixed.run("mpc").unwrap().channel("ldv").unwrap(),
            record(0.5).channel("ldv").unwrap()
        );
        let bad = RunSet {
            manifest: Manifest {
                output: "acc".into(),
                ..manifest.clone()
            },
            runs: set.runs.clone(),
        };
        let e = write_runs(&bad, &dir).unwrap_err();
        assert!(e.to_string().contains("unknown channel `acc`"), "{e}");
        // a reversed excitation band is refused as the manifest is read, the file named
        let reversed = serde_json::to_string(&manifest)
            .unwrap()
            .replace("[0.0,500.0]", "[500.0,0.0]");
        std::fs::write(dir.join("manifest.json"), reversed).unwrap();
        let e = read_runs(&dir, Format::Auto, &RecordOptions::default()).unwrap_err();
        assert!(matches!(e, RunsError::Manifest { .. }), "{e}");
        assert!(
            e.to_string().contains("manifest.json")
                && e.to_string().contains("lower edge is above"),
            "{e}"
        );
        std::fs::write(dir.join("manifest.json"), "{\"scenario\": 3}").unwrap();
        assert!(matches!(
            read_runs(&dir, Format::Auto, &RecordOptions::default()),
            Err(RunsError::Manifest { line: 1, .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
