//! `onedemo rollout`: score the random or the expert policy.

use onedemo_core::env::Backend;
use onedemo_core::policy::{Policy, RandomPolicy};
use onedemo_core::rollout::rollout;
use onedemo_core::seed::Seeds;

/// Which policy to roll out.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum PolicyKind {
    /// Uniform random actions in [-1, 1].
    Random,
    /// The env's scripted expert (told each episode's task).
    Expert,
}

/// Arguments of `onedemo rollout`.
#[derive(clap::Args)]
pub struct Args {
    /// Env id (see `onedemo envs`).
    #[arg(long)]
    env: String,
    /// The policy to run.
    #[arg(long, value_enum, default_value = "expert")]
    policy: PolicyKind,
    /// Number of episodes.
    #[arg(long, default_value_t = 20)]
    episodes: usize,
    /// Episode i is reset with seed `seed + i`; the random policy's stream derives from it too.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Simulator backend (default: the env's first backend).
    #[arg(long, value_parser = super::parse_backend)]
    backend: Option<Backend>,
    /// A video and/or film strip of the first episode (NAME = rollout_ENV_POLICY), in the
    /// current directory unless --video names a path.
    #[command(flatten)]
    pictures: super::video::VideoArgs,
}

/// Runs the episodes and prints the metric's mean, spread and range.
pub fn run(args: Args) -> anyhow::Result<()> {
    super::check_count("--episodes", args.episodes, 1_000_000)?;
    super::check_seed_range("--seed", args.seed, args.episodes)?;
    let name = match args.policy {
        PolicyKind::Random => "random",
        PolicyKind::Expert => "expert",
    };
    let pictures = args.pictures.plan(
        std::path::Path::new("."),
        &format!("rollout_{}_{name}", args.env),
        false,
    )?;
    let mut env = onedemo_envs::make(&args.env, args.backend)?;
    let mut policy: Box<dyn Policy> = match args.policy {
        PolicyKind::Random => Box::new(RandomPolicy::new(
            Seeds::new(args.seed).rng("random-policy"),
        )),
        PolicyKind::Expert => onedemo_envs::expert(&args.env)?,
    };
    let metric = env.spec().metric;
    let mut scores = vec![];
    let stride = onedemo_train::video::stride_for(env.spec().dt);
    for i in 0..args.episodes {
        let seed = args.seed + i as u64;
        let ep = match &pictures {
            Some(plan) if i == 0 => {
                let (ep, rec) = onedemo_train::video::record_policy(
                    env.as_mut(),
                    &mut policy,
                    seed,
                    None,
                    &plan.size,
                    stride,
                    name,
                )?;
                for p in plan.write(&[&rec], env.spec().dt, stride)? {
                    println!("written {}", p.display());
                }
                ep
            }
            _ => rollout(env.as_mut(), &mut policy, seed, None)?,
        };
        scores.push(ep.trajectory.score(metric));
    }
    let n = scores.len() as f64;
    let mean = scores.iter().sum::<f64>() / n;
    let std = (scores.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n).sqrt();
    let min = scores.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = scores.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "{} {name}: {} over {} episodes (seeds {}..{}): mean {mean:.4} ± {std:.4} (std), min {min:.4}, max {max:.4}",
        args.env,
        metric.name(),
        args.episodes,
        args.seed,
        args.seed + args.episodes as u64 - 1
    );
    Ok(())
}
