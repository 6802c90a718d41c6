//! `onedemo rl`: SAC on an env's true reward (the paper's RL baseline; how
//! experts without a script are trained): argument parsing over
//! [`onedemo_train::rl_run::RlRun`], driven like `train` (periodic
//! deterministic evaluation, progress bar, metrics, checkpoints, resume).

use anyhow::{Context as _, bail};
use onedemo_core::task::Task;
use onedemo_sac::SacConfig;
use onedemo_train::rl_run::{RlConfig, RlRun};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::Start;
use std::path::PathBuf;

/// Arguments of `onedemo rl`.
#[derive(clap::Args)]
pub struct Args {
    /// Env id (see `onedemo envs`). Not needed with --resume.
    #[arg(long)]
    env: Option<String>,
    /// Total environment steps to train for (default 20 000; with --resume: a new,
    /// larger total, or the run's own when absent).
    #[arg(long)]
    steps: Option<usize>,
    /// Master seed of the run (network init, exploration, replay sampling, episode resets).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory: run.json, metrics.jsonl, metrics.csv, curve.svg/png, policy.json, best_policy.json, checkpoint/.
    #[arg(long)]
    out: PathBuf,
    /// Evaluate (deterministic policy) and checkpoint every this many env steps.
    #[arg(long, default_value_t = 2_000)]
    eval_every: usize,
    /// Evaluation episodes (seeds 500, 501, …: apart from demo seeds ≥ 1000).
    #[arg(long, default_value_t = 10)]
    eval_episodes: usize,
    /// Train and evaluate on this task index only (for envs whose task is hidden, e.g. point-multi-goal).
    #[arg(long)]
    task: Option<usize>,
    /// SAC settings as a TOML file of `SacConfig` fields (absent ones keep
    /// Table 1's values), e.g. configs/sac/hopper-expert.toml.
    #[arg(long)]
    sac: Option<PathBuf>,
    /// Discount γ (default: the paper's 0.995, or the --sac file's).
    #[arg(long)]
    gamma: Option<f64>,
    /// Continue the run in --out from its last checkpoint, exactly.
    #[arg(long)]
    resume: bool,
}

/// Runs or resumes SAC training.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dir = RunDir::new(&args.out);
    let start = if args.resume {
        anyhow::ensure!(
            dir.holds_rl_run() || dir.config().is_file(),
            "--resume: no run in {}",
            dir.root.display()
        );
        Start::Resume {
            total: args.steps.map(|n| n as u64),
        }
    } else {
        let Some(env) = args.env.clone() else {
            bail!("--env is required (or --resume to continue a run)");
        };
        let mut sac = match &args.sac {
            None => SacConfig::default(),
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading {}", path.display()))?;
                toml::from_str(&text).map_err(|e| {
                    anyhow::anyhow!(
                        "{}: {}",
                        path.display(),
                        onedemo_train::config::toml_message(&e, &text)
                    )
                })?
            }
        };
        if let Some(g) = args.gamma {
            sac.gamma = g;
        }
        Start::Fresh(Box::new(RlConfig {
            env,
            backend: None,
            seed: args.seed,
            steps: args.steps.unwrap_or(20_000),
            eval_every: args.eval_every,
            eval_episodes: args.eval_episodes,
            task: args.task.map(|index| Task::Goal { index }),
            sac,
        }))
    };
    let run: RlRun = super::drive(
        &dir,
        start,
        &format!("onedemo rl --resume --out {}", dir.root.display()),
    )?;
    let final_score = run.records().last().map_or(f64::NAN, |r| r.eval_score);
    println!(
        "{} SAC, seed {}: {} env steps; final evaluation {} {final_score:.3}; run directory {}",
        run.config().env,
        run.config().seed,
        run.trainer().env_steps(),
        run.metric_name(),
        args.out.display()
    );
    Ok(())
}
