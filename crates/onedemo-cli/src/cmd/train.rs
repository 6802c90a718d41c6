//! `onedemo train`: One-Demo (Algorithm 1) on one env and seed, evaluated
//! by the protocol of evaluation.md against its baselines.

use anyhow::Context as _;
use onedemo_train::config::{TrainConfig, default_config_path};
use onedemo_train::run_dir::{Progress, RunDir, Start, train};
use std::path::PathBuf;

/// Arguments of `onedemo train`.
#[derive(clap::Args)]
pub struct Args {
    /// TOML config (see configs/). Default: configs/<env>.toml when it exists, else the paper's defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Env id (`onedemo envs`); overrides the config's. Default: point-multi-goal.
    #[arg(long)]
    pub env: Option<String>,
    /// Master seed of the run; overrides the config's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Outer iterations of Algorithm 1; overrides the config's (with --resume: the new total).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Any config key, as key.path=value (repeatable), e.g. --set sac.gamma=0.99 --set loop.reward_scale=5.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Run directory. Default: runs/<env>-seed<seed>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run in this directory from its last checkpoint, exactly as if uninterrupted.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "env", "seed", "overrides", "out"])]
    pub resume: Option<PathBuf>,
}

/// Resolves the configuration: file (or the env's default file), then flags, then --set.
pub fn resolve(
    config: Option<&PathBuf>,
    env: Option<&String>,
    seed: Option<u64>,
    iterations: Option<usize>,
    overrides: &[String],
) -> anyhow::Result<TrainConfig> {
    let env_id = env.cloned().unwrap_or_else(|| TrainConfig::default().env);
    let base = match config {
        Some(path) => TrainConfig::load(path)?,
        None => {
            let path = default_config_path(&env_id);
            if path.exists() {
                TrainConfig::load(&path)?
            } else {
                TrainConfig::default()
            }
        }
    };
    let mut all = vec![];
    if let Some(e) = env {
        all.push(format!("env=\"{e}\""));
    }
    if let Some(s) = seed {
        all.push(format!("seed={s}"));
    }
    if let Some(n) = iterations {
        all.push(format!("iterations={n}"));
    }
    all.extend(overrides.iter().cloned());
    let config = base.with_overrides(&all)?;
    onedemo_envs::entry(&config.env)?;
    Ok(config)
}

/// Runs or resumes a training run.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (dir, start) = match &args.resume {
        Some(dir) => {
            anyhow::ensure!(
                dir.join("checkpoint").exists(),
                "--resume: no checkpoint in {}",
                dir.display()
            );
            (
                RunDir::new(dir),
                Start::Resume {
                    iterations: args.iterations,
                },
            )
        }
        None => {
            let config = resolve(
                args.config.as_ref(),
                args.env.as_ref(),
                args.seed,
                args.iterations,
                &args.overrides,
            )?;
            let out = args.out.clone().unwrap_or_else(|| {
                PathBuf::from("runs").join(format!("{}-seed{}", config.env, config.seed))
            });
            (RunDir::new(out), Start::Fresh(Box::new(config)))
        }
    };
    let total = match &start {
        Start::Fresh(c) => c.iterations,
        Start::Resume { iterations } => iterations.unwrap_or(0),
    };
    println!("run directory: {}", dir.root.display());
    let bar = super::progress_bar(total as u64, 0, "iterations");
    let run = train(&dir, start, &mut |p: &Progress<'_>| {
        bar.set_length(p.total as u64);
        bar.set_position(p.iteration as u64);
        bar.set_message(format!("{} env steps", p.env_steps));
        if let Some(e) = p.evaluation {
            super::say(
                &bar,
                &format!(
                    "iteration {}/{} ({} env steps, {:.0} s): one-demo {:.4} (normalised {:.2}), no encoder {:.4}, imitation loss {:.4}, μ spread {:.3}",
                    p.iteration,
                    p.total,
                    p.env_steps,
                    e.wall_s,
                    e.one_demo,
                    e.one_demo_normalised,
                    e.no_encoder,
                    e.imitation_loss,
                    e.diagnostics.mean_spread
                ),
            );
        }
    })
    .with_context(|| format!("run {}", dir.root.display()))?;
    bar.finish_and_clear();
    println!("\n{}", onedemo_train::run_dir::summary_table(&run));
    println!(
        "results: {} (metrics.jsonl, metrics.csv, curve.png, curve.svg, summary.md, checkpoint/)",
        dir.root.display()
    );
    Ok(())
}
