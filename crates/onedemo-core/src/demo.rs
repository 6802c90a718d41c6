//! Expert demonstrations on disk.
//!
//! # Format (version 1)
//! One JSON file per demonstration, `demo_NNN.json`, readable with any JSON
//! library (Python: `json.load(open(p))`):
//!
//! ```text
//! {
//!   "format": "onedemo-demo", "format_version": 1,
//!   "meta": { "env_id": "point-multi-goal", "env_version": 1, "backend": "rapier",
//!             "mujoco_version": null, "expert": "pd-to-goal", "seed": 1000,
//!             "metric": "final_reward", "score": -0.003, "created_by": "onedemo 0.1.0" },
//!   "task": { "kind": "goal", "index": 2 },        // or { "kind": "empty" }
//!   "obs_dim": 12, "act_dim": 2,
//!   "observations": [[...12 numbers...], ...],     // T + 1 rows
//!   "actions": [[...2 numbers in [-1, 1]...], ...], // T rows
//!   "rewards": [...],                              // T numbers
//!   "terminated": false, "truncated": true
//! }
//! ```
//! Loading validates the format tag and version, row widths, the T+1/T/T
//! lengths, finite values (JSON has no NaN: a `null` is reported as a
//! non-finite value), actions within [-1, 1], the recorded score against the
//! rewards, and — given the env's spec — the env id, version, sizes and
//! horizon. Every error names the file.

use crate::env::{Backend, EnvSpec, Metric};
use crate::task::Task;
use crate::trajectory::{Trajectory, TrajectoryError, TrajectoryParts};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` tag of a demonstration file.
pub const DEMO_FORMAT: &str = "onedemo-demo";
/// The current format version.
pub const DEMO_FORMAT_VERSION: u32 = 1;

/// Where a demonstration came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoMeta {
    /// Env id.
    pub env_id: String,
    /// [`EnvSpec::version`] at recording time.
    pub env_version: u32,
    /// The simulator.
    pub backend: Backend,
    /// MuJoCo's version string, where MuJoCo was used.
    pub mujoco_version: Option<String>,
    /// The expert's name.
    pub expert: String,
    /// The env reset seed.
    pub seed: u64,
    /// The env's metric.
    pub metric: Metric,
    /// The metric's value on this demonstration.
    pub score: f64,
    /// The program that wrote the file.
    pub created_by: String,
}

/// A demonstration: its trajectory and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// Provenance.
    pub meta: DemoMeta,
    /// The expert's episode (its task is the demo's task).
    pub trajectory: Trajectory,
}

/// What is wrong with a demonstration file.
#[derive(Debug, thiserror::Error)]
pub enum DemoErrorKind {
    /// It could not be read or written.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// It is not valid JSON of the expected shape (a truncated file ends up here).
    #[error("not a valid demonstration file: {0}")]
    Parse(String),
    /// The format tag or version is not one this build reads.
    #[error(
        "format `{format}` version {version} is not supported (expected `{DEMO_FORMAT}` version {DEMO_FORMAT_VERSION})"
    )]
    Format {
        /// The tag found.
        format: String,
        /// The version found.
        version: u32,
    },
    /// A row has the wrong width.
    #[error("{what} row {row} has {found} values, expected {expected}")]
    RowWidth {
        /// `observations` or `actions`.
        what: &'static str,
        /// Row index.
        row: usize,
        /// The declared width.
        expected: usize,
        /// The actual width.
        found: usize,
    },
    /// A value is null, NaN or infinite.
    #[error("{what} row {row} column {col} is not a finite number")]
    NonFinite {
        /// Which array.
        what: &'static str,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// An action lies outside [-1, 1].
    #[error("action row {row} column {col} is {value}, outside the normalised range [-1, 1]")]
    ActionRange {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// The value.
        value: f32,
    },
    /// Lengths or flags are inconsistent.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// The recorded score does not match the rewards.
    #[error("recorded score {recorded} differs from the rewards' {metric:?} {computed}")]
    Score {
        /// Stored.
        recorded: f64,
        /// Recomputed.
        computed: f64,
        /// The metric.
        metric: Metric,
    },
    /// The file belongs to another env, version or size.
    #[error("{what}: file has {found}, env has {expected}")]
    EnvMismatch {
        /// Which field.
        what: &'static str,
        /// The env's value.
        expected: String,
        /// The file's value.
        found: String,
    },
    /// A directory holds no `demo_*.json` file.
    #[error("no demo_*.json files found")]
    EmptyDir,
}

/// A [`DemoErrorKind`] with the file it concerns.
#[derive(Debug, thiserror::Error)]
#[error("demonstration {}: {kind}", path.display())]
pub struct DemoError {
    /// The file (or directory).
    pub path: PathBuf,
    /// The problem.
    pub kind: DemoErrorKind,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DemoFile {
    format: String,
    format_version: u32,
    meta: DemoMeta,
    task: Task,
    obs_dim: usize,
    act_dim: usize,
    observations: Vec<Vec<Option<f32>>>,
    actions: Vec<Vec<Option<f32>>>,
    rewards: Vec<Option<f32>>,
    terminated: bool,
    truncated: bool,
}

fn flatten(
    rows: Vec<Vec<Option<f32>>>,
    width: usize,
    what: &'static str,
) -> Result<Vec<f32>, DemoErrorKind> {
    // Sized by the data present, never by the file's declared width (a
    // hostile `obs_dim` would otherwise ask for terabytes).
    let mut out = Vec::with_capacity(rows.iter().map(Vec::len).sum());
    for (row, values) in rows.into_iter().enumerate() {
        if values.len() != width {
            return Err(DemoErrorKind::RowWidth {
                what,
                row,
                expected: width,
                found: values.len(),
            });
        }
        for (col, v) in values.into_iter().enumerate() {
            match v {
                Some(x) if x.is_finite() => out.push(x),
                _ => return Err(DemoErrorKind::NonFinite { what, row, col }),
            }
        }
    }
    Ok(out)
}

impl Demonstration {
    /// Parses and validates a demonstration from JSON text.
    pub fn from_json(text: &str, spec: Option<&EnvSpec>) -> Result<Self, DemoErrorKind> {
        let f: DemoFile =
            serde_json::from_str(text).map_err(|e| DemoErrorKind::Parse(e.to_string()))?;
        if f.format != DEMO_FORMAT || f.format_version != DEMO_FORMAT_VERSION {
            return Err(DemoErrorKind::Format {
                format: f.format,
                version: f.format_version,
            });
        }
        let observations = flatten(f.observations, f.obs_dim, "observations")?;
        let actions = flatten(f.actions, f.act_dim, "actions")?;
        if let Some(i) = actions.iter().position(|a| a.abs() > 1.0) {
            return Err(DemoErrorKind::ActionRange {
                row: i / f.act_dim,
                col: i % f.act_dim,
                value: actions[i],
            });
        }
        let mut rewards = Vec::with_capacity(f.rewards.len());
        for (col, r) in f.rewards.into_iter().enumerate() {
            match r {
                Some(x) if x.is_finite() => rewards.push(x),
                _ => {
                    return Err(DemoErrorKind::NonFinite {
                        what: "rewards",
                        row: 0,
                        col,
                    });
                }
            }
        }
        let trajectory = Trajectory::new(TrajectoryParts {
            obs_dim: f.obs_dim,
            act_dim: f.act_dim,
            observations,
            actions,
            rewards,
            terminated: f.terminated,
            truncated: f.truncated,
            task: f.task,
        })?;
        let demo = Demonstration {
            meta: f.meta,
            trajectory,
        };
        demo.check(spec)?;
        Ok(demo)
    }

    /// Checks the recorded score and, given a spec, that the demo belongs to it.
    pub fn check(&self, spec: Option<&EnvSpec>) -> Result<(), DemoErrorKind> {
        let tr = &self.trajectory;
        let computed = tr.score(self.meta.metric);
        let tol = 1e-4 * computed.abs().max(1.0);
        let consistent = (self.meta.score - computed).abs() <= tol; // false for NaN
        if !consistent {
            return Err(DemoErrorKind::Score {
                recorded: self.meta.score,
                computed,
                metric: self.meta.metric,
            });
        }
        let Some(spec) = spec else { return Ok(()) };
        let mismatch = |what, expected: String, found: String| {
            (expected != found).then_some(DemoErrorKind::EnvMismatch {
                what,
                expected,
                found,
            })
        };
        let checks = [
            mismatch("env id", spec.id.clone(), self.meta.env_id.clone()),
            mismatch(
                "env version",
                spec.version.to_string(),
                self.meta.env_version.to_string(),
            ),
            mismatch(
                "observation size",
                spec.obs_dim.to_string(),
                tr.obs_dim().to_string(),
            ),
            mismatch(
                "action size",
                spec.act_dim.to_string(),
                tr.act_dim().to_string(),
            ),
            mismatch(
                "metric",
                spec.metric.name().into(),
                self.meta.metric.name().into(),
            ),
        ];
        if let Some(e) = checks.into_iter().flatten().next() {
            return Err(e);
        }
        if tr.len() > spec.horizon {
            return Err(DemoErrorKind::EnvMismatch {
                what: "length",
                expected: format!("at most {} steps", spec.horizon),
                found: format!("{} steps", tr.len()),
            });
        }
        Ok(())
    }

    /// Serialises to the documented JSON format.
    pub fn to_json(&self) -> Result<String, DemoErrorKind> {
        let tr = &self.trajectory;
        let rows = |flat: &[f32], w: usize| -> Vec<Vec<Option<f32>>> {
            flat.chunks_exact(w)
                .map(|r| r.iter().map(|x| Some(*x)).collect())
                .collect()
        };
        let f = DemoFile {
            format: DEMO_FORMAT.into(),
            format_version: DEMO_FORMAT_VERSION,
            meta: self.meta.clone(),
            task: tr.task(),
            obs_dim: tr.obs_dim(),
            act_dim: tr.act_dim(),
            observations: rows(tr.observations(), tr.obs_dim()),
            actions: rows(tr.actions(), tr.act_dim()),
            rewards: tr.rewards().iter().map(|x| Some(*x)).collect(),
            terminated: tr.terminated(),
            truncated: tr.truncated(),
        };
        serde_json::to_string(&f).map_err(|e| DemoErrorKind::Io(std::io::Error::other(e)))
    }

    /// Reads and validates one file.
    pub fn load(path: &Path, spec: Option<&EnvSpec>) -> Result<Self, DemoError> {
        let err = |kind| DemoError {
            path: path.to_path_buf(),
            kind,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.into()))?;
        Self::from_json(&text, spec).map_err(err)
    }

    /// Writes one file atomically.
    pub fn save(&self, path: &Path) -> Result<(), DemoError> {
        let err = |kind| DemoError {
            path: path.to_path_buf(),
            kind,
        };
        let text = self.to_json().map_err(err)?;
        crate::io::write_atomic(path, text.as_bytes()).map_err(|e| err(e.into()))
    }
}

/// The file name of demonstration `i` in a set.
pub fn demo_file_name(i: usize) -> String {
    format!("demo_{i:03}.json")
}

/// Loads every `demo_*.json` of `dir`, in name order, validating each.
pub fn load_demo_dir(dir: &Path, spec: Option<&EnvSpec>) -> Result<Vec<Demonstration>, DemoError> {
    let err = |kind| DemoError {
        path: dir.to_path_buf(),
        kind,
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| err(e.into()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("demo_") && n.ends_with(".json"))
        })
        .collect();
    if paths.is_empty() {
        return Err(err(DemoErrorKind::EmptyDir));
    }
    paths.sort();
    paths.iter().map(|p| Demonstration::load(p, spec)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::tests::toy;

    fn demo() -> Demonstration {
        let trajectory = toy(4, 3, 2);
        let score = trajectory.score(Metric::FinalReward);
        Demonstration {
            meta: DemoMeta {
                env_id: "toy".into(),
                env_version: 1,
                backend: Backend::Analytic,
                mujoco_version: None,
                expert: "test".into(),
                seed: 5,
                metric: Metric::FinalReward,
                score,
                created_by: "test".into(),
            },
            trajectory,
        }
    }

    #[test]
    fn json_round_trip_is_exact() {
        let d = demo();
        let back = Demonstration::from_json(&d.to_json().expect("json"), None).expect("parse");
        assert_eq!(back, d);
        let v: serde_json::Value =
            serde_json::from_str(&d.to_json().expect("json")).expect("plain json");
        assert_eq!(v["observations"].as_array().map(|a| a.len()), Some(5));
    }

    #[test]
    fn bad_files_give_clear_errors() {
        let text = demo().to_json().expect("json");
        let truncated = &text[..text.len() / 2];
        assert!(matches!(
            Demonstration::from_json(truncated, None),
            Err(DemoErrorKind::Parse(_))
        ));
        let nan = text.replacen("[0.0,1.0,2.0]", "[0.0,null,2.0]", 1);
        assert!(matches!(
            Demonstration::from_json(&nan, None),
            Err(DemoErrorKind::NonFinite {
                what: "observations",
                row: 0,
                col: 1
            })
        ));
        let narrow = text.replacen("[0.0,1.0,2.0]", "[0.0,1.0]", 1);
        assert!(matches!(
            Demonstration::from_json(&narrow, None),
            Err(DemoErrorKind::RowWidth {
                row: 0,
                expected: 3,
                found: 2,
                ..
            })
        ));
        let score = text.replacen("\"score\":-3.0", "\"score\":5.0", 1);
        assert!(matches!(
            Demonstration::from_json(&score, None),
            Err(DemoErrorKind::Score { .. })
        ));
    }
}
