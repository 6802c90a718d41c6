//! SAC on an env's true reward (the paper's RL baseline; how experts without
//! a script are trained) as a [`Training`]: the unit is one episode and its
//! updates ([`onedemo_sac::RlTrainer`]); every `eval_every` env steps the
//! deterministic policy is evaluated and the run is checkpointed.
//!
//! ```text
//! <dir>/run.json          the resolved configuration
//! <dir>/metrics.jsonl     one evaluation per line (also metrics.csv)
//! <dir>/curve.svg, .png   evaluation and training-episode return vs env steps
//! <dir>/policy.json       the deterministic policy as plain numbers (and best_policy.json)
//! <dir>/checkpoint/       everything needed to resume exactly
//! ```

use crate::config::ConfigError;
use crate::error::RunError;
use crate::plot::{Chart, Series};
use crate::run_dir::{RunDir, three_decimals, to_csv, to_json, write, write_metrics_and_curve};
use crate::training::{Progress, Training};
use onedemo_core::checkpoint::{read_json, write_dir_atomically, write_json};
use onedemo_core::env::{Backend, Env};
use onedemo_core::seed::Seeds;
use onedemo_core::task::Task;
use onedemo_sac::{RlTrainer, Sac, SacConfig, UpdateStats};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Evaluation episodes reset with seeds 500, 501, … (apart from the demo
/// seeds ≥ 1000 and the training episodes' own stream).
pub const EVAL_SEED_BASE: u64 = 500;

/// What `onedemo rl` trains: written to `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RlConfig {
    /// Env id.
    pub env: String,
    /// The simulator; absent: the env's default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backend: Option<Backend>,
    /// Master seed (network init, exploration, replay sampling, resets).
    pub seed: u64,
    /// Total environment steps.
    pub steps: usize,
    /// Evaluate and checkpoint every this many env steps.
    pub eval_every: usize,
    /// Evaluation episodes.
    pub eval_episodes: usize,
    /// Train and evaluate on this task only (e.g. one goal of point-multi-goal).
    pub task: Option<Task>,
    /// SAC's settings (its schedule included).
    pub sac: SacConfig,
}

impl Default for RlConfig {
    fn default() -> Self {
        Self {
            env: "pendulum".into(),
            backend: None,
            seed: 0,
            steps: 20_000,
            eval_every: 2_000,
            eval_episodes: 10,
            task: None,
            sac: SacConfig::default(),
        }
    }
}

impl RlConfig {
    /// Checks the ranges (one line naming the setting).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |m: &str| Err(ConfigError::Invalid(m.into()));
        if self.steps == 0 {
            return bad("steps must be at least 1");
        }
        if self.eval_every == 0 || self.eval_episodes == 0 {
            return bad("eval_every and eval_episodes must be at least 1");
        }
        self.sac.validate()?;
        let spec = onedemo_envs::entry(&self.env)
            .map_err(|e| ConfigError::Invalid(e.to_string()))?
            .spec;
        // Sizes that pass every range may still exceed the machine (issue 29).
        crate::config::check_memory(crate::config::sac_memory(
            &self.sac,
            spec.obs_dim,
            spec.act_dim,
        ))
    }
}

/// One evaluation: a row of metrics.jsonl / metrics.csv.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RlRecord {
    /// Environment steps so far.
    pub env_steps: usize,
    /// Episodes so far.
    pub episodes: usize,
    /// Training wall time so far (seconds, summed over resumed sessions).
    pub wall_s: f64,
    /// Mean deterministic score (the env's metric).
    pub eval_score: f64,
    /// The last training episode's return.
    pub last_episode_return: f64,
    /// The last update's critic loss.
    pub critic_loss: f32,
    /// Its actor loss.
    pub actor_loss: f32,
    /// α.
    pub alpha: f32,
    /// The policy's entropy estimate.
    pub entropy: f32,
}

/// What a checkpoint holds beyond the trainer's own state.
#[derive(Serialize, Deserialize)]
struct RlRunState {
    records: Vec<RlRecord>,
    wall_s: f64,
    last_update: Option<UpdateStats>,
}

/// SAC training on one env, in memory.
pub struct RlRun {
    config: RlConfig,
    trainer: RlTrainer,
    env: Box<dyn Env>,
    records: Vec<RlRecord>,
    wall_s: f64,
    next_eval: usize,
    last_update: Option<UpdateStats>,
    last_return: f64,
}

use crate::run_dir::RL_RUN_FILE as RUN_FILE;
const STATE_FILE: &str = "run_state.json";

impl RlRun {
    /// The resolved configuration.
    pub fn config(&self) -> &RlConfig {
        &self.config
    }

    /// The trainer (agent, buffer, counters).
    pub fn trainer(&self) -> &RlTrainer {
        &self.trainer
    }

    /// Every evaluation so far.
    pub fn records(&self) -> &[RlRecord] {
        &self.records
    }

    /// The env's metric name ("final reward", "return").
    pub fn metric_name(&self) -> &'static str {
        self.env.spec().metric.name()
    }

    fn in_memory(config: RlConfig, trainer: RlTrainer) -> Result<Self, RunError> {
        let env = onedemo_envs::make(&config.env, config.backend)?;
        let next_eval = (trainer.env_steps() / config.eval_every + 1) * config.eval_every;
        Ok(Self {
            config,
            trainer,
            env,
            records: vec![],
            wall_s: 0.0,
            next_eval,
            last_update: None,
            last_return: f64::NAN,
        })
    }

    fn write_config(&self, dir: &RunDir) -> Result<(), RunError> {
        let path = dir.root.join(RUN_FILE);
        write(&path, &to_json(&path, &self.config, true)?)
    }

    fn eval_seeds(&self) -> Vec<u64> {
        (EVAL_SEED_BASE..EVAL_SEED_BASE + self.config.eval_episodes as u64).collect()
    }

    /// The curve: deterministic evaluation and the last training episode's
    /// return against env steps.
    fn curve(&self) -> Chart {
        let pts = |f: fn(&RlRecord) -> f64| {
            self.records
                .iter()
                .map(|r| (r.env_steps as f64, f(r)))
                .collect()
        };
        Chart {
            title: format!("{}: SAC on the true reward", self.config.env),
            x_label: "env steps".into(),
            y_label: self.metric_name().into(),
            series: vec![
                Series::line("evaluation", pts(|r| r.eval_score)),
                Series::line("training episode", pts(|r| r.last_episode_return)),
            ],
            references: vec![],
            plane: false,
        }
    }

    /// policy.json: the deterministic policy as plain numbers (loadable by
    /// [`onedemo_core::mlp_policy::MlpPolicy`] without burn); best_policy.json
    /// too when the latest evaluation is the run's best so far.
    fn export_policies(&self, dir: &RunDir) -> Result<(), RunError> {
        let Some((last, before)) = self.records.split_last() else {
            return Ok(());
        };
        let c = &self.config;
        let source = format!(
            "onedemo rl --env {} --seed {} (SAC {}×{}, batch {}, γ {}); {} env steps; \
             deterministic evaluation on seeds {EVAL_SEED_BASE}..{}: mean {:.3}",
            c.env,
            c.seed,
            c.sac.layers,
            c.sac.hidden,
            c.sac.batch_size,
            c.sac.gamma,
            last.env_steps,
            EVAL_SEED_BASE + c.eval_episodes as u64,
            last.eval_score,
        );
        let policy = self.trainer.sac.export_policy(source);
        let path = dir.root.join("policy.json");
        let json = to_json(&path, &policy, false)?;
        write(&path, &json)?;
        if before.iter().all(|r| r.eval_score < last.eval_score) {
            write(&dir.root.join("best_policy.json"), &json)?;
        }
        Ok(())
    }
}

impl Training for RlRun {
    type Config = RlConfig;

    fn check_fresh(config: &RlConfig, dir: &RunDir) -> Result<(), RunError> {
        config.validate()?;
        if dir.root.join(RUN_FILE).exists() {
            return Err(RunError::Mismatch {
                path: dir.root.display().to_string(),
                what: "already holds a run; use --resume or another --out".into(),
            });
        }
        // Without its run.json (written first) nothing here is an rl run's
        // but a lock.
        crate::run_dir::check_out_dir(&dir.root, "an `onedemo rl` run", &|n| {
            n == crate::lock::LOCK_FILE
        })
    }

    fn create(config: RlConfig, dir: &RunDir) -> Result<Self, RunError> {
        // Again under the lock: another process may have started since.
        Self::check_fresh(&config, dir)?;
        let spec = onedemo_envs::entry(&config.env)?.spec;
        let seeds = Seeds::new(config.seed);
        let sac = Sac::new(spec.obs_dim, spec.act_dim, config.sac.clone(), &seeds);
        let trainer = RlTrainer::new(sac, seeds).with_task(config.task);
        std::fs::create_dir_all(&dir.root).map_err(|source| RunError::Output {
            path: dir.root.clone(),
            source,
        })?;
        let run = Self::in_memory(config, trainer)?;
        run.write_config(dir)?;
        Ok(run)
    }

    fn resume(dir: &RunDir, total: Option<u64>) -> Result<Self, RunError> {
        if !dir.holds_rl_run() && dir.config().is_file() {
            return Err(RunError::WrongKind {
                dir: dir.root.clone(),
                what: format!(
                    "this is a One-Demo run, not an `onedemo rl` run: continue it with \
                     `onedemo train --resume {}`",
                    dir.root.display()
                ),
            });
        }
        let mut config: RlConfig = read_json(&dir.root.join(RUN_FILE))?;
        let ckpt = onedemo_core::checkpoint::open_checkpoint(&dir.checkpoint())?;
        let trainer = RlTrainer::load(&ckpt)?;
        let done = trainer.env_steps();
        if let Some(steps) = total {
            let steps = usize::try_from(steps).unwrap_or(usize::MAX);
            if steps < done {
                return Err(ConfigError::Invalid(format!(
                    "steps = {steps}, but the run has taken {done} already; a run can only be extended"
                ))
                .into());
            }
            config.steps = steps;
        }
        config.steps = config.steps.max(done);
        let mut run = Self::in_memory(config, trainer)?;
        if ckpt.join(STATE_FILE).exists() {
            let state: RlRunState = read_json(&ckpt.join(STATE_FILE))?;
            run.records = state.records;
            run.wall_s = state.wall_s;
            run.last_update = state.last_update;
        } else {
            // A checkpoint from before the records moved into it: the
            // metrics file's rows up to the checkpoint.
            run.records = read_metrics_rows(&dir.metrics_jsonl(), done)?;
            run.wall_s = run.records.last().map_or(0.0, |r| r.wall_s);
        }
        run.write_config(dir)?;
        Ok(run)
    }

    fn progress(&self) -> Progress {
        Progress {
            done: self.trainer.env_steps() as u64,
            total: self.config.steps as u64,
            unit: "steps",
            env_steps: self.trainer.env_steps() as u64,
        }
    }

    fn finished(&self) -> bool {
        self.trainer.env_steps() >= self.config.steps.max(1)
    }

    fn step(&mut self) -> Result<(), RunError> {
        let start = std::time::Instant::now();
        let report = self.trainer.episode(self.env.as_mut())?;
        let bad = [("episode return", report.episode_return)]
            .into_iter()
            .chain(self.trainer.sac.non_finite())
            .find(|(_, v)| !v.is_finite());
        if let Some((quantity, value)) = bad {
            return Err(RunError::NonFinite {
                iteration: report.env_steps,
                quantity,
                value,
            });
        }
        self.last_update = report.last_update.or(self.last_update);
        self.last_return = report.episode_return;
        self.wall_s += start.elapsed().as_secs_f64();
        Ok(())
    }

    fn evaluation_due(&self) -> bool {
        let steps = self.trainer.env_steps();
        steps >= self.next_eval || steps >= self.config.steps
    }

    fn record_evaluation(&mut self) -> Result<(), RunError> {
        let start = std::time::Instant::now();
        let steps = self.trainer.env_steps();
        self.next_eval = (steps / self.config.eval_every + 1) * self.config.eval_every;
        let seeds = self.eval_seeds();
        let score = self.trainer.evaluate(self.env.as_mut(), &seeds)?;
        self.wall_s += start.elapsed().as_secs_f64();
        let u = self.last_update.unwrap_or_default();
        self.records.push(RlRecord {
            env_steps: steps,
            episodes: self.trainer.episodes(),
            wall_s: self.wall_s,
            eval_score: score,
            last_episode_return: self.last_return,
            critic_loss: u.critic_loss,
            actor_loss: u.actor_loss,
            alpha: u.alpha,
            entropy: u.entropy,
        });
        Ok(())
    }

    fn has_records(&self) -> bool {
        !self.records.is_empty()
    }

    fn checkpoint_due(&self) -> bool {
        // With every evaluation (so metrics never get ahead of a checkpoint).
        self.records
            .last()
            .is_some_and(|r| r.env_steps == self.trainer.env_steps())
    }

    fn save(&self, dir: &Path) -> Result<(), RunError> {
        write_dir_atomically(dir, |tmp| {
            self.trainer.save_into(tmp)?;
            write_json(
                &tmp.join(STATE_FILE),
                &RlRunState {
                    records: self.records.clone(),
                    wall_s: self.wall_s,
                    last_update: self.last_update,
                },
            )
        })?;
        Ok(())
    }

    fn write_outputs(&self, dir: &RunDir) -> Result<(), RunError> {
        if self.records.is_empty() {
            return Ok(());
        }
        self.export_policies(dir)?;
        write_metrics_and_curve(
            dir,
            &self.records,
            &metrics_csv(&self.records)?,
            &self.curve(),
        )
    }

    fn evaluation_line(&self) -> Option<String> {
        let r = self.records.last()?;
        Some(format!(
            "{} steps: eval {} {:.3} (α {:.3}, critic loss {:.3})",
            r.env_steps,
            self.metric_name(),
            r.eval_score,
            r.alpha,
            r.critic_loss
        ))
    }
}

/// metrics.csv of an RL run.
pub fn metrics_csv(records: &[RlRecord]) -> Result<String, RunError> {
    /// The record with its wall time to the millisecond.
    #[derive(Serialize)]
    struct Row {
        env_steps: usize,
        episodes: usize,
        #[serde(serialize_with = "three_decimals")]
        wall_s: f64,
        eval_score: f64,
        last_episode_return: f64,
        critic_loss: f32,
        actor_loss: f32,
        alpha: f32,
        entropy: f32,
    }
    to_csv(
        Path::new("metrics.csv"),
        records.iter().map(|r| Row {
            env_steps: r.env_steps,
            episodes: r.episodes,
            wall_s: r.wall_s,
            eval_score: r.eval_score,
            last_episode_return: r.last_episode_return,
            critic_loss: r.critic_loss,
            actor_loss: r.actor_loss,
            alpha: r.alpha,
            entropy: r.entropy,
        }),
    )
}

/// The rows of an older run's metrics.jsonl up to `up_to_steps`.
fn read_metrics_rows(path: &Path, up_to_steps: usize) -> Result<Vec<RlRecord>, RunError> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(vec![]);
    };
    let mut rows = vec![];
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let r: RlRecord = serde_json::from_str(line).map_err(|e| RunError::Mismatch {
            path: format!("{} line {}", path.display(), i + 1),
            what: e.to_string(),
        })?;
        if r.env_steps <= up_to_steps {
            rows.push(r);
        }
    }
    Ok(rows)
}
