//! The paper's experiments as one manifest (`experiments/paper.toml`, issue
//! 12): each entry is a figure or table — settings × envs × seeds — run on
//! one machine or split into independent shards, and reported by merging any
//! set of shard directories.
//!
//! * **Plan.** [`Manifest::plan`] expands the selected entries into runs in
//!   one fixed order (entry, setting, env, seed, as written). Each run's
//!   config is the env's built-in config (`preset = "default"`, the config
//!   `onedemo train` uses) or its paper preset (`preset = "paper"`), then the
//!   setting's overrides, then the caller's.
//! * **Shards.** Run k of the plan belongs to shard k mod N ([`Shard`]), so
//!   the assignment depends only on the manifest and N. A run writes only
//!   its own directory, `OUT/<entry>/<setting>/<env>/seed-<s>/`, so shards can
//!   share an output volume or not.
//! * **Resume.** A run directory that already holds this run is resumed (a
//!   finished one is only re-read); one that holds another run is refused
//!   before anything trains, naming the differing keys.
//! * **Report.** [`collect`] reads every finished run under any number of
//!   directories, [`report_markdown`] writes one table per entry (normalised
//!   final scores, mean ± 95% CI over seeds) — the same bytes whether the
//!   runs came from one process or from N shards.
//!
//! ```
//! use onedemo_lab::manifest::{Manifest, Shard};
//! let m = Manifest::from_toml(
//!     r#"
//!     [[entry]]
//!     name = "fig9"
//!     title = "Fig. 9: how π is conditioned on z"
//!     envs = ["point-multi-goal"]
//!     seeds = 2
//!     [[entry.setting]]
//!     label = "concat"
//!     [[entry.setting]]
//!     label = "cbn"
//!     overrides = ['policy.conditioning = "cbn"']
//!     "#,
//!     "example",
//! )
//! .expect("valid manifest");
//! let runs = m.plan(&[], &[]).expect("plan");
//! assert_eq!(runs.len(), 4);
//! let shard: Shard = "1/3".parse().expect("shard");
//! assert_eq!(shard.select(&runs).len(), 1); // runs 1 of 0..4
//! ```

mod plan;
mod report;

pub use plan::{PlannedRun, Reused, Shard, Update, reuse_finished, run_planned};
pub use report::{Cell, CellRuns, collect, report_markdown, write_report};

use onedemo_train::config::{ConfigError, TrainConfig};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A manifest: its entries, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// `[[entry]]` tables.
    #[serde(rename = "entry")]
    pub entries: Vec<Entry>,
}

/// One figure or table of the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Its directory name and `--only` key (letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// The heading of its report section.
    pub title: String,
    /// The paper's claim the entry tests (printed under the heading).
    #[serde(default)]
    pub claim: String,
    /// The envs it runs on.
    pub envs: Vec<String>,
    /// Seeds first_seed, …, first_seed + seeds − 1 (docs/evaluation.md: 5).
    #[serde(default = "five")]
    pub seeds: u64,
    /// The first seed.
    #[serde(default)]
    pub first_seed: u64,
    /// Outer iterations per run (default: the config's).
    #[serde(default)]
    pub iterations: Option<usize>,
    /// `[[entry.setting]]`: the agents or settings compared.
    #[serde(rename = "setting")]
    pub settings: Vec<Setting>,
}

fn five() -> u64 {
    5
}

/// Which built-in config a setting starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// `configs/<env>.toml` (what `onedemo train` uses), or the paper's
    /// Table 1 defaults for an env without one.
    #[default]
    Default,
    /// `configs/paper/<env>.toml`: the paper's exact setting.
    Paper,
}

/// What a setting runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// One-Demo (Algorithm 1), scored with every baseline of
    /// docs/evaluation.md ([`onedemo_train::run::Run`]).
    #[default]
    OneDemo,
    /// The RL baseline line of Fig. 3: SAC on the true reward, one per task,
    /// scored by the same protocol ([`crate::rl_baseline`]).
    Rl,
}

/// One compared agent or setting of an entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setting {
    /// Its directory name and table label (letters, digits, `-`, `_`, `.`).
    pub label: String,
    /// What it runs (`kind = "rl"`: the RL baseline line; default One-Demo).
    #[serde(default)]
    pub kind: RunKind,
    /// The config it starts from.
    #[serde(default)]
    pub preset: Preset,
    /// Config overrides, `key.path = value` as for `--set`.
    #[serde(default)]
    pub overrides: Vec<String>,
}

/// Overrides that make every run of a plan take seconds (2 iterations,
/// tiny networks and batches; `onedemo experiment --smoke`): they check that
/// each run works end to end; its scores mean nothing.
pub fn smoke_overrides() -> Vec<String> {
    [
        "iterations=2",
        "eval_every=2",
        "checkpoint_every=2",
        "loop.trajectories_per_iteration=2",
        "loop.imitation_steps=3",
        "sac.batch_size=16",
        "sac.hidden=16",
        "sac.layers=2",
        "encoder.hidden=16",
        "encoder.latent=4",
        "policy.hidden=16",
        "baselines.bc_steps=5",
        // The RL line's SACs (`kind = "rl"`), whatever budget a setting names.
        "baselines.rl_steps=400",
    ]
    .map(String::from)
    .to_vec()
}

/// Errors of a manifest: each names the file, entry or key.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file could not be read.
    #[error("manifest {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Malformed TOML, an unknown key or a value of the wrong type.
    #[error("manifest {origin}: {message}")]
    Parse {
        /// The file.
        origin: String,
        /// The parser's message (it names the key).
        message: String,
    },
    /// An entry is inconsistent or one of its configs is invalid.
    #[error("manifest entry `{entry}`: {message}")]
    Entry {
        /// The entry's name.
        entry: String,
        /// What is wrong.
        message: String,
    },
    /// `--only` names no entry (or no setting of it).
    #[error("manifest has no entry `{name}` (there are: {available})")]
    UnknownEntry {
        /// The name asked for.
        name: String,
        /// The names it has.
        available: String,
    },
    /// A malformed `--shard`.
    #[error("--shard {0}: expected I/N with 0 ≤ I < N (e.g. 0/4)")]
    Shard(String),
}

fn is_slug(s: &str) -> bool {
    !s.is_empty()
        && s != "."
        && s != ".."
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

impl Manifest {
    /// Parses and checks a manifest's text (`origin` names it in errors).
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ManifestError> {
        let m: Manifest = toml::from_str(text).map_err(|e| ManifestError::Parse {
            origin: origin.into(),
            message: e.message().to_string() + &key_hint(&e, text),
        })?;
        m.validate()?;
        Ok(m)
    }

    /// Reads and checks a manifest file.
    pub fn load(path: &Path) -> Result<Self, ManifestError> {
        let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Read {
            path: path.into(),
            source,
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    fn validate(&self) -> Result<(), ManifestError> {
        if self.entries.is_empty() {
            return Err(ManifestError::Parse {
                origin: "manifest".into(),
                message: "no [[entry]]".into(),
            });
        }
        let mut names = std::collections::BTreeSet::new();
        for e in &self.entries {
            let bad = |message: String| ManifestError::Entry {
                entry: e.name.clone(),
                message,
            };
            if !is_slug(&e.name) {
                return Err(bad("name must be letters, digits, '-', '_' or '.'".into()));
            }
            if !names.insert(e.name.as_str()) {
                return Err(bad("name appears twice".into()));
            }
            if e.envs.is_empty() {
                return Err(bad("envs is empty".into()));
            }
            if e.settings.is_empty() {
                return Err(bad("no [[entry.setting]]".into()));
            }
            if !(1..=1000).contains(&e.seeds) || e.first_seed.checked_add(e.seeds).is_none() {
                return Err(bad(format!("seeds = {} must be in 1..=1000", e.seeds)));
            }
            if e.iterations == Some(0) {
                return Err(bad("iterations must be at least 1".into()));
            }
            let mut labels = std::collections::BTreeSet::new();
            for s in &e.settings {
                if !is_slug(&s.label) {
                    return Err(bad(format!(
                        "setting label `{}` must be letters, digits, '-', '_' or '.'",
                        s.label
                    )));
                }
                if !labels.insert(s.label.as_str()) {
                    return Err(bad(format!("setting label `{}` appears twice", s.label)));
                }
            }
            let mut envs = std::collections::BTreeSet::new();
            for env in &e.envs {
                if !envs.insert(env.as_str()) {
                    return Err(bad(format!("env `{env}` appears twice")));
                }
            }
        }
        Ok(())
    }

    /// The entries named in `only` (all when empty), in manifest order; a
    /// name `entry/setting` selects one setting of an entry.
    pub fn select(&self, only: &[String]) -> Result<Vec<&Entry>, ManifestError> {
        for name in only {
            let (entry, setting) = split_only(name);
            let Some(e) = self.entries.iter().find(|e| e.name == entry) else {
                return Err(ManifestError::UnknownEntry {
                    name: name.clone(),
                    available: self
                        .entries
                        .iter()
                        .map(|e| e.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            };
            if let Some(label) = setting.filter(|l| !e.settings.iter().any(|s| s.label == *l)) {
                return Err(ManifestError::UnknownEntry {
                    name: format!("{entry}/{label}"),
                    available: e
                        .settings
                        .iter()
                        .map(|s| format!("{entry}/{}", s.label))
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
        Ok(self
            .entries
            .iter()
            .filter(|e| only.is_empty() || only.iter().any(|n| split_only(n).0 == e.name))
            .collect())
    }

    /// Every run of the selected entries, in the manifest's order; each
    /// config resolved (preset, the setting's overrides, then `extra`) and
    /// validated, so a bad key fails here, before anything trains.
    pub fn plan(
        &self,
        only: &[String],
        extra: &[String],
    ) -> Result<Vec<PlannedRun>, ManifestError> {
        let mut runs = vec![];
        for e in self.select(only)? {
            // `entry` selects every setting; `entry/setting` names one.
            let whole = only.is_empty() || only.contains(&e.name);
            let picked = |label: &str| {
                whole
                    || only
                        .iter()
                        .any(|n| split_only(n) == (e.name.as_str(), Some(label)))
            };
            for s in e.settings.iter().filter(|s| picked(&s.label)) {
                for env in &e.envs {
                    let config = resolve(e, s, env, extra).map_err(|err| ManifestError::Entry {
                        entry: e.name.clone(),
                        message: format!("setting `{}`, env `{env}`: {err}", s.label),
                    })?;
                    for seed in e.first_seed..e.first_seed + e.seeds {
                        runs.push(PlannedRun {
                            entry: e.name.clone(),
                            setting: s.label.clone(),
                            kind: s.kind,
                            env: env.clone(),
                            seed,
                            config: TrainConfig {
                                seed,
                                ..config.clone()
                            },
                        });
                    }
                }
            }
        }
        Ok(runs)
    }
}

/// `entry` or `entry/setting` of `--only`.
fn split_only(name: &str) -> (&str, Option<&str>) {
    match name.split_once('/') {
        Some((entry, setting)) => (entry, Some(setting)),
        None => (name, None),
    }
}

/// The TOML error's key path, when the parser's message lacks it.
fn key_hint(e: &toml::de::Error, text: &str) -> String {
    e.span()
        .and_then(|s| text.get(s))
        .map(|t| t.lines().next().unwrap_or("").trim())
        .filter(|t| !t.is_empty())
        .map(|t| format!(" (at `{t}`)"))
        .unwrap_or_default()
}

/// Why a setting's config could not be resolved for an env.
#[derive(Debug, thiserror::Error)]
enum ResolveError {
    /// The built-in config or an override is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// `preset = "paper"` for an env without a paper preset.
    #[error("preset = \"paper\": no built-in configs/{0}")]
    NoPaperPreset(String),
    /// The env is unknown or its backend is not built.
    #[error(transparent)]
    Env(#[from] onedemo_envs::MakeError),
}

fn resolve(
    entry: &Entry,
    setting: &Setting,
    env: &str,
    extra: &[String],
) -> Result<TrainConfig, ResolveError> {
    let base = match setting.preset {
        Preset::Default => onedemo_train::config::default_config(env)?.unwrap_or_default(),
        Preset::Paper => {
            let name = format!("paper/{env}.toml");
            let text = onedemo_train::builtin::config(&name)
                .ok_or_else(|| ResolveError::NoPaperPreset(name.clone()))?;
            TrainConfig::from_toml(
                text,
                &format!("{}/configs/{name}", onedemo_train::builtin::PREFIX),
            )?
        }
    };
    let mut all = vec![format!("env=\"{env}\"")];
    if let Some(n) = entry.iterations {
        all.push(format!("iterations={n}"));
    }
    all.extend(setting.overrides.iter().cloned());
    all.extend(extra.iter().cloned());
    let config = base.with_overrides(&all)?;
    onedemo_envs::entry(&config.env)?;
    Ok(config)
}
