//! `onedemo demo`: record expert demonstrations.

use anyhow::Context as _;
use onedemo_core::demo::{Demonstration, demo_file_name};
use onedemo_core::env::Backend;
use onedemo_core::rollout::rollout;
use onedemo_core::task::Task;
use std::path::PathBuf;

/// Arguments of `onedemo demo`.
#[derive(clap::Args)]
pub struct Args {
    /// Env id (see `onedemo envs`).
    #[arg(long)]
    env: String,
    /// Number of demonstrations to record.
    #[arg(long, default_value_t = 10)]
    n: usize,
    /// Output directory (created if missing); files are demo_000.json, demo_001.json, …
    #[arg(long)]
    out: PathBuf,
    /// Demonstration i is reset with seed `seed_base + i`. Evaluation seeds must differ.
    #[arg(long, default_value_t = 1000)]
    seed_base: u64,
    /// Replace the demo set in a non-empty --out: the new set's files are written and the
    /// old set's other demo_*.json removed (a directory holding anything but demo files is
    /// still refused). Without it a non-empty directory is refused, so an existing set is
    /// never overwritten by accident.
    #[arg(long)]
    force: bool,
    /// Simulator backend (default: the env's first backend).
    #[arg(long, value_parser = super::parse_backend)]
    backend: Option<Backend>,
}

/// A demo set's file name (`demo_000.json`, …: what `load_demo_dir` reads).
pub fn is_demo_file(name: &str) -> bool {
    name.strip_prefix("demo_")
        .and_then(|n| n.strip_suffix(".json"))
        .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
}

/// Every demo_*.json in `dir` reads as a demonstration: a file of that
/// name that is not one is the user's, not a set `--force` may replace.
pub fn check_demo_files(dir: &std::path::Path) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for path in entries.filter_map(|e| e.ok().map(|e| e.path())) {
        if path
            .file_name()
            .is_some_and(|n| is_demo_file(&n.to_string_lossy()))
        {
            Demonstration::load(&path, None).map_err(|e| {
                anyhow::anyhow!(
                    "{}: not a demonstration ({e}): nothing was written; choose an empty or a new directory",
                    path.display()
                )
            })?;
        }
    }
    Ok(())
}

/// Records `n` demonstrations. For envs with several tasks, demonstration
/// i gets task i mod num_tasks, so every task is demonstrated.
pub fn run(args: Args) -> anyhow::Result<()> {
    super::check_count("--n", args.n, 100_000)?;
    super::check_seed_range("--seed-base", args.seed_base, args.n)?;
    let entry = onedemo_envs::entry(&args.env)?;
    let mut env = onedemo_envs::make(&args.env, args.backend)?;
    let mut expert = onedemo_envs::expert(&args.env)?;
    let spec = env.spec().clone();
    let occupied = std::fs::read_dir(&args.out).is_ok_and(|mut d| d.next().is_some());
    anyhow::ensure!(
        !occupied || args.force,
        "--out {} is not empty (it may hold another demo set); choose another directory or pass --force",
        args.out.display()
    );
    // --force replaces a demo set, never anything else.
    onedemo_train::run_dir::check_out_dir(&args.out, "a demo set", &is_demo_file)?;
    check_demo_files(&args.out)?;
    let old_set: Vec<PathBuf> = std::fs::read_dir(&args.out)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name()
                        .is_some_and(|n| is_demo_file(&n.to_string_lossy()))
                })
                .collect()
        })
        .unwrap_or_default();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut scores = vec![];
    for i in 0..args.n {
        let seed = args.seed_base + i as u64;
        let task = (spec.num_tasks > 1).then_some(Task::Goal {
            index: i % spec.num_tasks,
        });
        let ep = rollout(env.as_mut(), &mut expert, seed, task)?;
        let score = ep.trajectory.score(spec.metric);
        let demo = Demonstration {
            meta: onedemo_envs::demo_meta(
                &spec,
                entry.expert,
                seed,
                score,
                format!("onedemo {}", env!("CARGO_PKG_VERSION")),
            ),
            trajectory: ep.trajectory,
        };
        let path = args.out.join(demo_file_name(i));
        demo.save(&path)?;
        println!(
            "{}  seed {seed}  task {:?}  {} {score:.4}",
            path.display(),
            demo.trajectory.task(),
            spec.metric.name()
        );
        scores.push(score);
    }
    // The old set's files the new one did not overwrite: a mixed set would
    // be evaluated as one.
    let written: Vec<PathBuf> = (0..args.n)
        .map(|i| args.out.join(demo_file_name(i)))
        .collect();
    for stale in old_set.iter().filter(|p| !written.contains(p)) {
        std::fs::remove_file(stale).with_context(|| format!("removing {}", stale.display()))?;
    }
    let mean = scores.iter().sum::<f64>() / scores.len() as f64;
    println!(
        "{} demonstrations of {} written to {}; mean {} {mean:.4}",
        args.n,
        spec.id,
        args.out.display(),
        spec.metric.name()
    );
    Ok(())
}
