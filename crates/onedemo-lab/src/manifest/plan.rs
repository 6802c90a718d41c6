//! A manifest's plan run: its runs in shards, each resumed or reused
//! (identical runs copied instead of retrained, settings differing only in
//! evaluation re-scored from the finished run).

use super::{ManifestError, RunKind};
use crate::experiment::{check_reusable, train_seed};
use crate::rl_baseline::{self};
use onedemo_core::task::Task;
use onedemo_train::config::TrainConfig;
use onedemo_train::error::RunError;
use onedemo_train::rl_run::RlRun;
use onedemo_train::run::Run;
use onedemo_train::run_dir::RunDir;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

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
    /// Whether run k of the plan belongs to this shard: k mod N = I.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// Runs k with k mod N = I, in plan order.
    pub fn select(&self, runs: &[PlannedRun]) -> Vec<PlannedRun> {
        runs.iter()
            .enumerate()
            .filter(|(k, _)| self.owns(*k))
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
    let differing = onedemo_train::config::config_differences(c, r);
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
                || onedemo_core::checkpoint::last_complete(&from.checkpoint()).is_none()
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
            onedemo_train::run_training::write_state(&tmp, &run)?;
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
