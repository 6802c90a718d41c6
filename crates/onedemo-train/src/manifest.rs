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
//! use onedemo_train::manifest::{Manifest, Shard};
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

use crate::config::{ConfigError, TrainConfig};
use crate::error::RunError;
use crate::experiment::{
    AgentRow, ExperimentResult, SeedResult, aggregate, check_reusable, criterion_met, fmt,
    seed_result, train_seed,
};
use crate::plot::Chart;
use crate::rl_baseline::{self, RlBaselineResult};
use crate::rl_run::RlRun;
use crate::run::Run;
use crate::run_dir::RunDir;
use onedemo_core::task::Task;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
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
    /// docs/evaluation.md ([`crate::run::Run`]).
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

fn resolve(
    entry: &Entry,
    setting: &Setting,
    env: &str,
    extra: &[String],
) -> Result<TrainConfig, String> {
    let base = match setting.preset {
        Preset::Default => crate::config::default_config(env)
            .map_err(|e| e.to_string())?
            .unwrap_or_default(),
        Preset::Paper => {
            let name = format!("paper/{env}.toml");
            let text = crate::builtin::config(&name)
                .ok_or_else(|| format!("preset = \"paper\": no built-in configs/{name}"))?;
            TrainConfig::from_toml(text, &format!("{}/configs/{name}", crate::builtin::PREFIX))
                .map_err(|e: ConfigError| e.to_string())?
        }
    };
    let mut all = vec![format!("env=\"{env}\"")];
    if let Some(n) = entry.iterations {
        all.push(format!("iterations={n}"));
    }
    all.extend(setting.overrides.iter().cloned());
    all.extend(extra.iter().cloned());
    let config = base.with_overrides(&all).map_err(|e| e.to_string())?;
    onedemo_envs::entry(&config.env).map_err(|e| e.to_string())?;
    Ok(config)
}

/// One run of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// Its entry.
    pub entry: String,
    /// Its setting's label.
    pub setting: String,
    /// What it runs.
    pub kind: RunKind,
    /// Its env.
    pub env: String,
    /// Its master seed.
    pub seed: u64,
    /// Its resolved config (seed included).
    pub config: TrainConfig,
}

impl PlannedRun {
    /// `out/<entry>/<setting>/<env>/seed-<s>`.
    pub fn dir(&self, out: &Path) -> RunDir {
        RunDir::new(
            out.join(&self.entry)
                .join(&self.setting)
                .join(&self.env)
                .join(format!("seed-{}", self.seed)),
        )
    }
}

/// Shard `index` of `count` (`--shard I/N`, 0 ≤ I < N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = ManifestError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ManifestError::Shard(s.into());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Runs k with k mod N = I, in plan order.
    pub fn select(&self, runs: &[PlannedRun]) -> Vec<PlannedRun> {
        runs.iter()
            .enumerate()
            .filter(|(k, _)| k % self.count == self.index)
            .map(|(_, r)| r.clone())
            .collect()
    }
}

/// What a run of the plan reports after each unit of its training.
pub enum Update<'a> {
    /// A One-Demo run after an outer iteration, and whether it was evaluated.
    OneDemo(&'a Run, bool),
    /// One task's SAC of an RL baseline run after an episode, and whether it
    /// was evaluated.
    Rl(Task, &'a RlRun, bool),
}

/// Trains (or resumes, or re-reads) `runs` into `out`, `threads` at a time.
/// Every run directory is checked first: one that holds a different run
/// stops everything before any training.
pub fn run_planned(
    runs: &[PlannedRun],
    out: &Path,
    threads: usize,
    on_progress: &(dyn Fn(&PlannedRun, Update<'_>) + Sync),
) -> Result<(), RunError> {
    for r in runs {
        let dir = r.dir(out);
        match r.kind {
            RunKind::OneDemo => check_reusable(&dir, &r.config, r.seed)?,
            RunKind::Rl => rl_baseline::check_reusable(&dir, &r.config)?,
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| RunError::Diagnostics(format!("thread pool: {e}")))?;
    pool.install(|| {
        runs.par_iter().try_for_each(|r| match r.kind {
            RunKind::OneDemo => train_seed(&r.config, r.seed, &r.dir(out), &|run, evaluated| {
                on_progress(r, Update::OneDemo(run, evaluated))
            })
            .map(|_| ()),
            RunKind::Rl => {
                rl_baseline::run_seed(&r.config, &r.dir(out), &|task, run, evaluated| {
                    on_progress(r, Update::Rl(task, run, evaluated))
                })
                .map(|_| ())
            }
        })
    })
}

/// A planned run filled by copying a finished run of the same config.
#[derive(Debug, Clone, PartialEq)]
pub struct Reused {
    /// The run that was filled.
    pub run: PlannedRun,
    /// Where its copy came from.
    pub from: PathBuf,
    /// Whether the copy was re-scored (its config differs from `from`'s in
    /// `eval.demos` / `eval.combine` only) rather than copied as it is.
    pub rescored: bool,
}

/// The config keys that change only how a finished run is measured, not
/// what it trains: a run differing from another in these alone is that run,
/// evaluated again (paper Fig. 8, §6).
const EVALUATION_ONLY: [&str; 2] = ["eval.demos", "eval.combine"];

/// How `r` can be filled from the finished `c`: `Some(false)` identical
/// configs (copy), `Some(true)` differing in [`EVALUATION_ONLY`] keys
/// alone (copy and re-score), `None` neither.
fn reusable_as(r: &TrainConfig, c: &TrainConfig) -> Option<bool> {
    let differing = crate::config::config_differences(c, r);
    if differing.is_empty() {
        Some(false)
    } else if differing
        .iter()
        .all(|k| EVALUATION_ONLY.contains(&k.as_str()))
    {
        Some(true)
    } else {
        None
    }
}

/// Fills each of `runs` that has not started from a *finished* run of
/// `candidates` (e.g. the whole manifest's plan) under `out`:
/// * whose resolved config, seed and iterations included, is identical —
///   copied: the same config trains to the same bytes on the same build,
///   so training it again would only repeat it (the paper preset on
///   point-multi-goal is Fig. 3's, Fig. 5's, Fig. 7's and Fig. 11's
///   baseline setting alike);
/// * else whose config differs only in `eval.demos` / `eval.combine` —
///   copied and re-scored ([`Run::rescore`]): the final evaluation point is
///   measured again with the planned run's demos per episode, the curve's
///   earlier points stay the source's (Fig. 8's and §6's settings then
///   train once per seed instead of four or five times).
///
/// The copy is written under a temporary name and renamed, so an
/// interrupted copy leaves nothing.
pub fn reuse_finished(
    runs: &[PlannedRun],
    candidates: &[PlannedRun],
    out: &Path,
) -> Result<Vec<Reused>, RunError> {
    let mut reused = vec![];
    // One-Demo runs only: an RL baseline run is another kind of directory.
    let candidates: Vec<&PlannedRun> = candidates
        .iter()
        .filter(|c| c.kind == RunKind::OneDemo)
        .collect();
    for r in runs.iter().filter(|r| r.kind == RunKind::OneDemo) {
        let dir = r.dir(out);
        if dir.root.exists() {
            continue;
        }
        let finished = |c: &&PlannedRun| -> Result<bool, RunError> {
            let from = c.dir(out);
            if from.root == dir.root
                || onedemo_sac::checkpoint::last_complete(&from.checkpoint()).is_none()
            {
                return Ok(false);
            }
            // Only a finished run: one being trained elsewhere is still changing.
            Ok(Run::load(&from.checkpoint())?.iterations_done() == c.config.iterations)
        };
        // An identical run first; a re-scorable one otherwise.
        let mut source = None;
        for rescore in [false, true] {
            for c in &candidates {
                if reusable_as(&r.config, &c.config) == Some(rescore) && finished(c)? {
                    source = Some((c, rescore));
                    break;
                }
            }
            if source.is_some() {
                break;
            }
        }
        let Some((c, rescored)) = source else {
            continue;
        };
        let from = c.dir(out);
        let parent = dir.root.parent().unwrap_or(out);
        let io = |source: std::io::Error| RunError::Output {
            path: dir.root.clone(),
            source,
        };
        std::fs::create_dir_all(parent).map_err(io)?;
        let tmp = RunDir::new(parent.join(format!(
            ".{}.copying",
            dir.root
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("run")
        )));
        if tmp.root.exists() {
            std::fs::remove_dir_all(&tmp.root).map_err(io)?;
        }
        copy_dir(&from.root, &tmp.root).map_err(io)?;
        if rescored {
            let mut run = Run::load(&tmp.checkpoint())?;
            run.rescore(r.config.eval.demos, r.config.eval.combine)?;
            crate::run_training::write_state(&tmp, &run)?;
        }
        std::fs::rename(&tmp.root, &dir.root).map_err(io)?;
        reused.push(Reused {
            run: r.clone(),
            from: from.root.clone(),
            rescored,
        });
    }
    Ok(reused)
}

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let target = to.join(e.file_name());
        if e.file_type()?.is_dir() {
            copy_dir(&e.path(), &target)?;
        } else {
            std::fs::copy(e.path(), target)?;
        }
    }
    Ok(())
}

/// The finished runs of one cell, seeds in order.
#[derive(Debug, Clone)]
pub enum CellRuns {
    /// One-Demo runs (with their baselines).
    OneDemo(Vec<SeedResult>),
    /// RL baseline runs.
    Rl(Vec<RlBaselineResult>),
}

/// The finished runs of one (entry, setting, env).
#[derive(Debug, Clone)]
pub struct Cell {
    /// The entry.
    pub entry: String,
    /// The setting.
    pub setting: String,
    /// The env.
    pub env: String,
    /// The config of its first seed (seed aside, every seed's is the same).
    pub config: TrainConfig,
    /// The seeds' outcomes.
    pub runs: CellRuns,
}

impl Cell {
    /// Its table rows (final evaluation of each seed).
    pub fn rows(&self) -> Vec<AgentRow> {
        match &self.runs {
            CellRuns::OneDemo(seeds) => aggregate(seeds),
            CellRuns::Rl(results) => rl_baseline::aggregate(results),
        }
    }

    /// Its One-Demo runs' outcomes, seeds in order (none for an RL
    /// baseline cell).
    pub fn one_demo_seeds(&self) -> &[SeedResult] {
        match &self.runs {
            CellRuns::OneDemo(seeds) => seeds,
            CellRuns::Rl(_) => &[],
        }
    }

    /// Its seeds, in order.
    pub fn seeds(&self) -> Vec<u64> {
        match &self.runs {
            CellRuns::OneDemo(seeds) => seeds.iter().map(|s| s.seed).collect(),
            CellRuns::Rl(results) => results.iter().map(|r| r.seed).collect(),
        }
    }

    /// The env steps of its first seed's run (an RL baseline's over all its tasks).
    pub fn env_steps(&self) -> u64 {
        match &self.runs {
            CellRuns::OneDemo(seeds) => seeds
                .first()
                .and_then(|s| s.records.last())
                .map_or(0, |r| r.env_steps),
            CellRuns::Rl(results) => results.first().map_or(0, RlBaselineResult::env_steps),
        }
    }

    /// Its One-Demo runs as an experiment (for
    /// [`crate::experiment::curves`]); `None` for an RL baseline cell.
    pub fn as_experiment(&self) -> Option<ExperimentResult> {
        match &self.runs {
            CellRuns::OneDemo(seeds) => Some(self.experiment(seeds)),
            CellRuns::Rl(_) => None,
        }
    }

    fn experiment(&self, seeds: &[SeedResult]) -> ExperimentResult {
        ExperimentResult {
            config: self.config.clone(),
            rows: aggregate(seeds),
            seeds: seeds.to_vec(),
            wall_s: f64::NAN,
        }
    }

    /// Its curve: One-Demo's with its baselines, or the RL line's SACs.
    pub fn chart(&self) -> Chart {
        match &self.runs {
            CellRuns::OneDemo(seeds) => crate::experiment::curves(&self.experiment(seeds)),
            CellRuns::Rl(results) => rl_baseline::curves(&self.env, results),
        }
    }
}

/// One finished run found by [`collect`].
enum Found {
    OneDemo(SeedResult),
    Rl(RlBaselineResult),
}

/// Every finished run under `dirs` (each an `--out` of the manifest runner,
/// e.g. one per shard), grouped into cells; a run that has not reached its
/// configured iterations is left out (the cell's seeds column shows it). The same run found twice (two
/// shard directories that overlap) is an error naming both, as is a cell
/// holding One-Demo and RL baseline runs together.
pub fn collect(dirs: &[PathBuf]) -> Result<Vec<Cell>, RunError> {
    type Key = (String, String, String);
    /// Each seed's result and where it was found.
    type Seeds = BTreeMap<u64, (PathBuf, Found)>;
    let mut cells: BTreeMap<Key, (TrainConfig, Seeds)> = BTreeMap::new();
    for root in dirs {
        for entry in subdirs(root)? {
            for setting in subdirs(&entry)? {
                for env in subdirs(&setting)? {
                    for seed_dir in subdirs(&env)? {
                        let Some(seed) = seed_of(&seed_dir) else {
                            continue;
                        };
                        let dir = RunDir::new(&seed_dir);
                        let (config, found) = if rl_baseline::is_rl_baseline(&dir) {
                            // Written only once every task is done and scored.
                            let Some(result) = rl_baseline::load(&dir)? else {
                                continue;
                            };
                            (rl_baseline::load_config(&dir)?, Found::Rl(result))
                        } else {
                            if onedemo_sac::checkpoint::last_complete(&dir.checkpoint()).is_none() {
                                continue;
                            }
                            let run = Run::load(&dir.checkpoint())?;
                            // A run still training (or stopped early) is not a
                            // result yet: its seed is missing from the cell.
                            if run.iterations_done() < run.config().iterations {
                                continue;
                            }
                            (
                                run.config().clone(),
                                Found::OneDemo(seed_result(seed, &run)),
                            )
                        };
                        let key = (name(&entry), name(&setting), name(&env));
                        let cell = cells
                            .entry(key.clone())
                            .or_insert_with(|| (config, BTreeMap::new()));
                        if let Some((other, _)) = cell.1.get(&seed) {
                            return Err(RunError::Mismatch {
                                path: seed_dir.display().to_string(),
                                what: format!(
                                    "is the same run as {} ({} / {} / {} seed {seed}): report each run once",
                                    other.display(),
                                    key.0,
                                    key.1,
                                    key.2
                                ),
                            });
                        }
                        cell.1.insert(seed, (seed_dir.clone(), found));
                    }
                }
            }
        }
    }
    cells
        .into_iter()
        .map(|((entry, setting, env), (config, seeds))| {
            let mut one_demo = vec![];
            let mut rl = vec![];
            for (path, found) in seeds.into_values() {
                match found {
                    Found::OneDemo(s) => one_demo.push((path, s)),
                    Found::Rl(r) => rl.push((path, r)),
                }
            }
            let runs = match (one_demo.is_empty(), rl.is_empty()) {
                (_, true) => CellRuns::OneDemo(one_demo.into_iter().map(|(_, s)| s).collect()),
                (true, false) => CellRuns::Rl(rl.into_iter().map(|(_, r)| r).collect()),
                (false, false) => {
                    return Err(RunError::Mismatch {
                        path: rl[0].0.display().to_string(),
                        what: format!(
                            "is an RL baseline run, but {} of the same cell ({entry} / {setting} / {env}) is a One-Demo run",
                            one_demo[0].0.display()
                        ),
                    });
                }
            };
            Ok(Cell {
                entry,
                setting,
                env,
                config,
                runs,
            })
        })
        .collect()
}

fn name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn seed_of(p: &Path) -> Option<u64> {
    name(p).strip_prefix("seed-")?.parse().ok()
}

/// The subdirectories of `dir`, sorted (none when `dir` does not exist).
fn subdirs(dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    let read = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(vec![]),
        Err(source) => {
            return Err(RunError::Input {
                path: dir.into(),
                source,
            });
        }
    };
    let mut out = vec![];
    for item in read {
        let item = item.map_err(|source| RunError::Input {
            path: dir.into(),
            source,
        })?;
        let path = item.path();
        if path.is_dir() && !name(&path).starts_with('.') {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}

/// One section per entry: its title and claim (from `manifest`, when
/// given; entries, settings and envs then in its order), and a table of
/// the normalised final scores, mean ± 95% CI over seeds. Nothing in it
/// depends on wall time or on which directory a run was found in.
pub fn report_markdown(cells: &[Cell], manifest: Option<&Manifest>) -> String {
    let order = |c: &Cell| -> (usize, usize, usize) {
        let Some(m) = manifest else {
            return (0, 0, 0);
        };
        let e = m.entries.iter().position(|e| e.name == c.entry);
        let entry = e.map(|i| &m.entries[i]);
        (
            e.unwrap_or(usize::MAX),
            entry
                .and_then(|e| e.settings.iter().position(|s| s.label == c.setting))
                .unwrap_or(usize::MAX),
            entry
                .and_then(|e| e.envs.iter().position(|v| *v == c.env))
                .unwrap_or(usize::MAX),
        )
    };
    let mut sorted: Vec<&Cell> = cells.iter().collect();
    // Stable: cells arrive sorted by name, so ties keep that order.
    sorted.sort_by_key(|c| order(c));
    let mut s = String::new();
    let mut current: Option<&str> = None;
    let mut pooled_column = false;
    let mut rl_column = false;
    for c in &sorted {
        if current != Some(c.entry.as_str()) {
            current = Some(&c.entry);
            let entry = manifest.and_then(|m| m.entries.iter().find(|e| e.name == c.entry));
            let title = entry.map_or(c.entry.as_str(), |e| e.title.as_str());
            s.push_str(&format!("\n## {title} (`{}`)\n\n", c.entry));
            if let Some(claim) = entry.map(|e| e.claim.as_str()).filter(|c| !c.is_empty()) {
                s.push_str(&format!("Claim: {claim}\n\n"));
            }
            // BC (n demos) gets a column where a setting evaluates n > 1 (§6).
            pooled_column = sorted
                .iter()
                .filter(|o| o.entry == c.entry)
                .any(|o| pooled_bc(&o.rows()).is_some());
            // The RL line gets a column where the entry has it (Fig. 3).
            rl_column = sorted
                .iter()
                .any(|o| o.entry == c.entry && matches!(o.runs, CellRuns::Rl(_)));
            s.push_str(&format!(
                "| setting | env | seeds | steps/run | One-Demo | BC (1 demo) |{} no encoder | hindsight π(s, g) |{} criterion |\n\
                 |---|---|---|---:|---:|---:|{}---:|---:|{}---|\n",
                if pooled_column { " BC (n demos) |" } else { "" },
                if rl_column { " RL (true reward) |" } else { "" },
                if pooled_column { "---:|" } else { "" },
                if rl_column { "---:|" } else { "" },
            ));
        }
        let rows = c.rows();
        // A run recorded before an agent existed has NaN for it: "—".
        let get = |agent: &str| {
            rows.iter()
                .find(|r| r.agent == agent)
                .map(|r| &r.normalised)
                .filter(|i| i.mean.is_finite())
        };
        let (od, bc, ne) = (get("One-Demo"), get("BC (1 demo)"), get("no encoder"));
        let hs = get("hindsight π(s, g)");
        let met = match (&c.runs, criterion_met(&rows)) {
            (CellRuns::Rl(_), _) => "—",
            (_, Some(true)) => "met",
            _ => "not met",
        };
        let seeds: Vec<String> = c.seeds().iter().map(u64::to_string).collect();
        let steps = c.env_steps();
        let rl = if rl_column {
            format!(
                " {} |",
                get(rl_baseline::ROW).map_or("—".into(), |i| fmt(i, 3))
            )
        } else {
            String::new()
        };
        let pooled = if pooled_column {
            match pooled_bc(&rows) {
                Some((n, i)) => format!(" {} (n = {n}) |", fmt(i, 3)),
                None => " — |".into(),
            }
        } else {
            String::new()
        };
        s.push_str(&format!(
            "| {} | {} | {} | {steps} | {} | {} |{pooled} {} | {} |{rl} {met} |\n",
            c.setting,
            c.env,
            seeds.join(", "),
            od.map_or("—".into(), |i| fmt(i, 3)),
            bc.map_or("—".into(), |i| fmt(i, 3)),
            ne.map_or("—".into(), |i| fmt(i, 3)),
            hs.map_or("—".into(), |i| fmt(i, 3)),
        ));
    }
    s
}

/// The BC (n demos) row of a table, with its n.
fn pooled_bc(rows: &[AgentRow]) -> Option<(usize, &crate::experiment::Interval)> {
    rows.iter().find_map(|r| {
        let n = r.agent.strip_prefix("BC (")?.strip_suffix(" demos)")?;
        Some((n.parse().ok()?, &r.normalised)).filter(|(_, i)| i.mean.is_finite())
    })
}

/// Writes `report.md` and one curve per cell (`<entry>/<setting>--<env>.svg`
/// and `.png`) under `out`.
pub fn write_report(
    cells: &[Cell],
    manifest: Option<&Manifest>,
    out: &Path,
) -> Result<(), RunError> {
    let text = format!(
        "# Report: {} runs in {} cells\n{}",
        cells.iter().map(|c| c.seeds().len()).sum::<usize>(),
        cells.len(),
        report_markdown(cells, manifest)
    );
    crate::run_dir::write(&out.join("report.md"), text.as_bytes())?;
    for c in cells {
        let mut chart = c.chart();
        // The RL line of the same entry and env, dashed, as in the paper's Fig. 3.
        if matches!(c.runs, CellRuns::OneDemo(_)) {
            let rl = cells.iter().find(|o| {
                o.entry == c.entry && o.env == c.env && matches!(o.runs, CellRuns::Rl(_))
            });
            if let Some(raw) = rl
                .and_then(|o| o.rows().into_iter().find(|r| r.agent == rl_baseline::ROW))
                .map(|r| r.raw.mean)
            {
                chart.references.push((rl_baseline::ROW.into(), raw));
            }
        }
        let base = out.join(&c.entry).join(format!("{}--{}", c.setting, c.env));
        std::fs::create_dir_all(out.join(&c.entry)).map_err(|source| RunError::Output {
            path: out.join(&c.entry),
            source,
        })?;
        crate::run_dir::write(&base.with_extension("svg"), chart.to_svg()?.as_bytes())?;
        crate::run_dir::write(&base.with_extension("png"), &chart.to_png()?)?;
    }
    Ok(())
}
