//! `onedemo train`: One-Demo (Algorithm 1) on one env and seed, evaluated
//! by the protocol of docs/evaluation.md against its baselines.

use onedemo_train::config::{TrainConfig, default_config};
use onedemo_train::run::Run;
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::Start;
use std::path::PathBuf;

/// Arguments of `onedemo train`.
#[derive(clap::Args)]
pub struct Args {
    /// TOML config (see configs/). Default: the env's configs/<env>.toml (built into the binary) when it has one, else the paper's defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Env id (`onedemo envs`); overrides the config's. Default: point-multi-goal.
    #[arg(long)]
    pub env: Option<String>,
    /// Master seed of the run; overrides the config's (at most 2^63 − 1: configs are TOML).
    #[arg(long, value_parser = super::toml_u64)]
    pub seed: Option<u64>,
    /// Outer iterations of Algorithm 1; overrides the config's (with --resume: the new total).
    #[arg(long, value_parser = super::toml_usize)]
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
        None => default_config(&env_id)?.unwrap_or_default(),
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
    let config = base.with_overrides(&all)?.with_absolute_paths();
    onedemo_envs::entry(&config.env)?;
    Ok(config)
}

/// Runs or resumes a training run.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (dir, start) = match &args.resume {
        Some(dir) => (
            RunDir::new(dir),
            Start::Resume {
                total: args.iterations.map(|n| n as u64),
            },
        ),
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
    if matches!(start, Start::Resume { .. }) {
        anyhow::ensure!(
            !dir.holds_rl_run(),
            "{}: this is an `onedemo rl` run, not a One-Demo run: continue it with `onedemo rl --resume --out {}`",
            dir.root.display(),
            dir.root.display()
        );
        anyhow::ensure!(
            onedemo_core::checkpoint::last_complete(&dir.checkpoint()).is_some(),
            "--resume: no checkpoint in {}",
            dir.root.display()
        );
    }
    println!("run directory: {}", dir.root.display());
    let run: Run = super::drive(
        &dir,
        start,
        &format!("onedemo train --resume {}", dir.root.display()),
    )?;
    println!("\n{}", onedemo_train::run_dir::summary_table(&run));
    // What this run wrote, as listed in RUN_FILES (the optional pictures —
    // endings.svg, locomotion.*, explorer/ — only where the run has them).
    let written: Vec<String> = onedemo_train::run_dir::RUN_FILES
        .iter()
        .filter(|n| !n.starts_with('.'))
        .filter_map(|n| {
            let p = dir.root.join(n);
            p.exists().then(|| {
                if p.is_dir() {
                    format!("{n}/")
                } else {
                    n.to_string()
                }
            })
        })
        .collect();
    println!("results: {} ({})", dir.root.display(), written.join(", "));
    Ok(())
}
