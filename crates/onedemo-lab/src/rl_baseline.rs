//! The RL baseline line of the paper's Fig. 3 as a run of the manifest (a
//! setting with `kind = "rl"`, issue 12): SAC on the env's *true* reward —
//! told the task through its reward, which no imitation agent is — one SAC
//! per task of the evaluation demos. The goal of point-multi-goal is not in
//! the observation, so it trains one SAC per goal; an env whose demos share
//! one task (point-chase: nothing is hidden) trains one.
//!
//! Each SAC is an ordinary [`RlRun`] (`onedemo rl`), resumable, with its own
//! curve on reset seeds 500…509. The line's number is then measured by the
//! evaluation protocol of docs/evaluation.md on *the same episodes* as
//! One-Demo and every baseline (each demo's evaluation seed and task, the
//! final deterministic policy of that task's SAC) and normalised by the same
//! random and expert references (`onedemo_train::run`'s `score_scale`), so it sits
//! on the scale of every row of the table.
//!
//! Budget: `baselines.rl_steps` env steps per task, by default One-Demo's own
//! budget (iterations × loop.trajectories_per_iteration × T). SAC's settings
//! are the config's `sac` (the explorer's: Table 1 under the paper preset).
//! Each task's SAC has its own named stream of the master seed
//! (`rl-<task>`), so tasks are independent and the run reproducible.
//!
//! ```text
//! <dir>/rl_baseline.toml    the resolved config (marks the directory as an RL baseline run)
//! <dir>/<task>/             one `onedemo rl` run directory per task (goal-0, …, or task)
//! <dir>/rl_baseline.json    the outcome, written last (atomically)
//! ```
//!
//! ```no_run
//! use onedemo_train::config::TrainConfig;
//! use onedemo_lab::rl_baseline::run_seed;
//! use onedemo_train::run_dir::RunDir;
//!
//! let config = TrainConfig { env: "point-chase".into(), ..TrainConfig::default() };
//! let result = run_seed(&config, &RunDir::new("runs/rl-chase"), &|_, _, _| {})?;
//! println!("RL line, normalised: {:.3}", result.normalised());
//! # Ok::<(), onedemo_train::error::RunError>(())
//! ```

use crate::experiment::{AgentRow, Interval};
use onedemo_core::algorithm::ComponentError;
use onedemo_core::demo::Demonstration;
use onedemo_core::evaluation::{DemoAgent, EvalReport, EvalSettings, evaluate, normalised_score};
use onedemo_core::mlp_policy::MlpPolicy;
use onedemo_core::policy::Policy;
use onedemo_core::seed::Seeds;
use onedemo_core::task::Task;
use onedemo_train::config::TrainConfig;
use onedemo_train::error::RunError;
use onedemo_train::plot::{Chart, Series};
use onedemo_train::rl_run::{RlConfig, RlRecord, RlRun};
use onedemo_train::run::{load_demos, score_scale};
use onedemo_train::run_dir::{RunDir, to_json, write};
use onedemo_train::training::{Start, train};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The resolved config of an RL baseline run (its presence marks the
/// directory as one).
pub const CONFIG_FILE: &str = onedemo_train::run_dir::RL_BASELINE_CONFIG_FILE;
/// Its outcome, written once every task's SAC is done and scored.
pub const RESULT_FILE: &str = "rl_baseline.json";
/// Evaluation episodes of each SAC's own curve (seeds 500, 501, …).
const CURVE_EPISODES: usize = 10;

/// One task's SAC: which task and its learning curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskCurve {
    /// The task it was trained and scored on.
    pub task: Task,
    /// Its run directory, relative to the seed's.
    pub dir: String,
    /// Its evaluations on reset seeds 500… (the curve, not the score).
    pub records: Vec<RlRecord>,
}

/// One seed's RL baseline: `rl_baseline.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RlBaselineResult {
    /// The master seed.
    pub seed: u64,
    /// Env steps of each task's SAC.
    pub steps_per_task: usize,
    /// One SAC per task, in the order the tasks first appear in the demos.
    pub tasks: Vec<TaskCurve>,
    /// Uniform random actions on the protocol's episodes (the 0 of the scale).
    pub random: EvalReport,
    /// The env's expert on them (the 1).
    pub expert: EvalReport,
    /// The final deterministic policy of each demo's task's SAC on them.
    pub rl: EvalReport,
    /// Training wall time, summed over the tasks.
    pub wall_s: f64,
}

impl RlBaselineResult {
    /// The line's normalised score (NaN when expert ≤ random).
    pub fn normalised(&self) -> f64 {
        normalised_score(self.rl.mean, self.random.mean, self.expert.mean).unwrap_or(f64::NAN)
    }

    /// Env steps taken over all tasks (each SAC ends with the episode that
    /// reaches `steps_per_task`, so a task with early terminations may take
    /// a few more).
    pub fn env_steps(&self) -> u64 {
        self.tasks
            .iter()
            .filter_map(|t| t.records.last())
            .map(|r| r.env_steps as u64)
            .sum()
    }
}

/// The name of the RL baseline's row in tables.
pub const ROW: &str = "RL (true reward)";

/// The table rows of several seeds: expert, random, [`ROW`] (raw and
/// normalised, mean ± 95% CI over seeds), as [`crate::experiment::aggregate`]
/// does for One-Demo's runs.
pub fn aggregate(results: &[RlBaselineResult]) -> Vec<AgentRow> {
    let row = |agent: &str, f: &dyn Fn(&RlBaselineResult) -> f64| {
        let raw: Vec<f64> = results.iter().map(f).collect();
        let norm: Vec<f64> = results
            .iter()
            .map(|r| normalised_score(f(r), r.random.mean, r.expert.mean).unwrap_or(f64::NAN))
            .collect();
        AgentRow {
            agent: agent.into(),
            raw: Interval::of(&raw),
            normalised: Interval::of(&norm),
        }
    };
    vec![
        row("expert", &|r| r.expert.mean),
        row("random", &|r| r.random.mean),
        row(ROW, &|r| r.rl.mean),
    ]
}

/// The env steps each task's SAC takes under `config`.
pub fn steps_per_task(config: &TrainConfig) -> Result<usize, RunError> {
    if let Some(n) = config.baselines.rl_steps {
        return Ok(n);
    }
    let horizon = onedemo_envs::entry(&config.env)?.spec.horizon;
    Ok(config.iterations * config.algorithm.trajectories_per_iteration * horizon)
}

/// The distinct tasks of a demo set, in the order they first appear.
pub fn tasks_of(demos: &[Demonstration]) -> Vec<Task> {
    let mut tasks: Vec<Task> = vec![];
    for d in demos {
        // A drawn task (sawyer-reach's goal) is in the observation: one SAC
        // learns them all, on fresh draws ([`Task::policy_key`]).
        let t = d.trajectory.task().policy_key();
        if !tasks.contains(&t) {
            tasks.push(t);
        }
    }
    tasks
}

/// A task's run directory name.
fn task_dir(task: Task) -> String {
    match task {
        Task::Empty => "task".into(),
        Task::Goal { index } => format!("goal-{index}"),
        Task::Drawn { seed } => format!("drawn-{seed}"),
    }
}

/// Reads the outcome in `dir`, if it is finished.
pub fn load(dir: &RunDir) -> Result<Option<RlBaselineResult>, RunError> {
    let path = dir.root.join(RESULT_FILE);
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some(onedemo_core::checkpoint::read_json(&path)?))
}

/// Whether `dir` holds an RL baseline run (finished or not).
pub fn is_rl_baseline(dir: &RunDir) -> bool {
    dir.holds_rl_baseline()
}

/// The config of the RL baseline run in `dir`.
pub fn load_config(dir: &RunDir) -> Result<TrainConfig, RunError> {
    Ok(TrainConfig::load(&dir.root.join(CONFIG_FILE))?)
}

/// Whether `dir` can hold the RL baseline of `config`: empty, or the same
/// run (its budget may only grow, through `iterations` or
/// `baselines.rl_steps`); anything else is refused before any training.
pub fn check_reusable(dir: &RunDir, config: &TrainConfig) -> Result<(), RunError> {
    let refuse = |what: String| RunError::Mismatch {
        path: dir.root.display().to_string(),
        what,
    };
    if onedemo_core::checkpoint::last_complete(&dir.checkpoint()).is_some() {
        return Err(refuse(
            "holds a One-Demo run, not an RL baseline; use another --out".into(),
        ));
    }
    if !is_rl_baseline(dir) {
        return Ok(());
    }
    let existing = load_config(dir)?;
    let budget: [&str; 2] = ["iterations", "baselines.rl_steps"];
    let differing: Vec<String> = onedemo_train::config::config_differences(&existing, config)
        .into_iter()
        .filter(|k| !budget.contains(&k.as_str()))
        .collect();
    if !differing.is_empty() {
        return Err(refuse(format!(
            "holds an RL baseline with other settings ({}); use another --out",
            differing.join(", ")
        )));
    }
    if steps_per_task(config)? < steps_per_task(&existing)? {
        return Err(refuse(format!(
            "holds an RL baseline of {} steps per task, more than the {} asked for; a run can only be extended",
            steps_per_task(&existing)?,
            steps_per_task(config)?
        )));
    }
    Ok(())
}

/// Trains (or resumes, or re-reads) the RL baseline of `config` into `dir`
/// and scores it. `on_progress` sees each task's SAC after every episode,
/// and whether it was just evaluated.
pub fn run_seed(
    config: &TrainConfig,
    dir: &RunDir,
    on_progress: &(dyn Fn(Task, &RlRun, bool) + Sync),
) -> Result<RlBaselineResult, RunError> {
    config.validate()?;
    check_reusable(dir, config)?;
    let steps = steps_per_task(config)?;
    if let Some(done) = load(dir)?.filter(|r| r.steps_per_task == steps) {
        return Ok(done);
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RunError::Output { path, source }
    };
    std::fs::create_dir_all(&dir.root).map_err(io(&dir.root))?;
    let result_path = dir.root.join(RESULT_FILE);
    if result_path.exists() {
        // A smaller budget's outcome: the tasks are extended below.
        std::fs::remove_file(&result_path).map_err(io(&result_path))?;
    }
    write(&dir.root.join(CONFIG_FILE), config.to_toml().as_bytes())?;
    let spec = onedemo_envs::entry(&config.env)?.spec;
    let demos = load_demos(config, &spec)?;
    let seeds = Seeds::new(config.seed);
    let steps_per_eval =
        config.eval_every * config.algorithm.trajectories_per_iteration * spec.horizon;
    let mut agent = RlAgent { policies: vec![] };
    let mut tasks = vec![];
    let mut wall_s = 0.0;
    for task in tasks_of(&demos) {
        let name = task_dir(task);
        let task_run = RunDir::new(dir.root.join(&name));
        let start = if onedemo_core::checkpoint::last_complete(&task_run.checkpoint()).is_some() {
            Start::Resume {
                total: Some(steps as u64),
            }
        } else {
            // Nothing resumable (e.g. stopped before its first checkpoint).
            if task_run.root.exists() {
                std::fs::remove_dir_all(&task_run.root).map_err(io(&task_run.root))?;
            }
            Start::Fresh(Box::new(RlConfig {
                env: config.env.clone(),
                backend: config.backend,
                seed: seeds.seed(&format!("rl-{name}")),
                steps,
                eval_every: steps_per_eval.clamp(1, steps),
                eval_episodes: CURVE_EPISODES,
                // Empty: nothing to impose (the env's own reset, as `onedemo rl`).
                task: (task != Task::Empty).then_some(task),
                sac: config.sac.clone(),
            }))
        };
        let run: RlRun = train(&task_run, start, &mut |r: &RlRun, evaluated| {
            on_progress(task, r, evaluated)
        })?;
        wall_s += run.records().last().map_or(0.0, |r| r.wall_s);
        agent.policies.push((
            task,
            run.trainer().sac.export_policy(format!(
                "RL baseline: SAC on {}'s true reward, task {task:?}, {steps} env steps",
                config.env
            )),
        ));
        tasks.push(TaskCurve {
            task,
            dir: name,
            records: run.records().to_vec(),
        });
    }
    // The protocol's episodes, one demo per episode: the line never reads a
    // demo, only its task and evaluation seed.
    let one = EvalSettings {
        demos: 1,
        ..config.eval.settings()
    };
    let mut env = onedemo_envs::make(&config.env, config.backend)?;
    let (random, expert) = score_scale(env.as_mut(), &demos, &config.env, &one, &seeds)?;
    let rl = evaluate(env.as_mut(), &demos, &mut agent, &one)?;
    let result = RlBaselineResult {
        seed: config.seed,
        steps_per_task: steps,
        tasks,
        random,
        expert,
        rl,
        wall_s,
    };
    write(&result_path, &to_json(&result_path, &result, true)?)?;
    Ok(result)
}

/// The RL line as an agent of the protocol: the final deterministic policy
/// of the SAC trained on the demo's task.
struct RlAgent {
    policies: Vec<(Task, MlpPolicy)>,
}

impl DemoAgent for RlAgent {
    fn name(&self) -> &str {
        "rl"
    }

    fn policy<'a>(
        &'a mut self,
        demos: &[&Demonstration],
        _index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        let task = demos
            .first()
            .map_or(Task::Empty, |d| d.trajectory.task().policy_key());
        let policy = self
            .policies
            .iter()
            .find(|(t, _)| *t == task)
            .map(|(_, p)| p.clone())
            .ok_or_else(|| format!("no SAC was trained on task {task:?}"))?;
        Ok(Box::new(policy))
    }
}

/// The RL line's curve over seeds: each task's SAC (faint) and their mean
/// with a 95% band over seeds (tasks averaged first), on the SACs' own
/// evaluation seeds against env steps per task; the protocol's expert and
/// random means dashed.
pub fn curves(env: &str, results: &[RlBaselineResult]) -> Chart {
    let mut series = vec![];
    for r in results {
        for t in &r.tasks {
            series.push(Series {
                name: String::new(),
                points: t
                    .records
                    .iter()
                    .map(|x| (x.env_steps as f64, x.eval_score))
                    .collect(),
                band: vec![],
                faint: true,
                colour: 0,
                marker: None,
            });
        }
    }
    // Points every seed's every task has.
    let n_points = results
        .iter()
        .flat_map(|r| r.tasks.iter().map(|t| t.records.len()))
        .min()
        .unwrap_or(0);
    let mean: Vec<(f64, Interval)> = (0..n_points)
        .map(|k| {
            let per_seed: Vec<f64> = results
                .iter()
                .map(|r| {
                    r.tasks.iter().map(|t| t.records[k].eval_score).sum::<f64>()
                        / r.tasks.len() as f64
                })
                .collect();
            (
                results[0].tasks[0].records[k].env_steps as f64,
                Interval::of(&per_seed),
            )
        })
        .collect();
    series.push(Series {
        name: "RL ± 95% CI".into(),
        points: mean.iter().map(|(x, i)| (*x, i.mean)).collect(),
        band: mean
            .iter()
            .filter(|(_, i)| i.half_width.is_finite())
            .map(|(x, i)| (*x, i.mean - i.half_width, i.mean + i.half_width))
            .collect(),
        faint: false,
        colour: 0,
        marker: None,
    });
    let rows = aggregate(results);
    let row = |name: &str| {
        rows.iter()
            .find(|x| x.agent == name)
            .map_or(f64::NAN, |x| x.raw.mean)
    };
    Chart {
        title: format!(
            "{env}: RL baseline (SAC on the true reward) over {} seeds",
            results.len()
        ),
        x_label: "environment steps per task".into(),
        y_label: onedemo_train::run_dir::score_label(env),
        series,
        references: vec![
            ("expert".into(), row("expert")),
            ("random".into(), row("random")),
        ],
        plane: false,
    }
}
