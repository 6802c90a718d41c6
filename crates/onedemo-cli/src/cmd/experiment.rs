//! `onedemo experiment`: one configuration over several seeds in parallel,
//! aggregated into a results table (mean ± 95% CI over seeds) and a plot.

use onedemo_lab::experiment::{results_markdown, run_experiment};
use onedemo_lab::manifest::{Manifest, Shard, Update, reuse_finished, run_planned};
use onedemo_train::training::Training as _;
use std::path::PathBuf;

/// Arguments of `onedemo experiment`.
#[derive(clap::Args)]
pub struct Args {
    /// TOML config (see configs/). Default: configs/<env>.toml when it exists, else the paper's defaults.
    #[arg(long, conflicts_with = "manifest")]
    pub config: Option<PathBuf>,
    /// Run a manifest of experiments instead (e.g. experiments/paper.toml): every
    /// entry's settings × envs × seeds into OUT/<entry>/<setting>/<env>/seed-<s>/;
    /// `onedemo report OUT` makes the tables. --set and --iterations apply to every run.
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// With --manifest: only these entries (comma-separated names; `entry/setting` picks one setting of an entry, e.g. fig5/random).
    #[arg(long, value_delimiter = ',', requires = "manifest")]
    pub only: Vec<String>,
    /// With --manifest: run only shard I of N (0 ≤ I < N; run k of the plan goes to
    /// shard k mod N). Shards write disjoint run directories and can run anywhere.
    #[arg(long, requires = "manifest")]
    pub shard: Option<String>,
    /// With --manifest: only the runs on these envs (comma-separated ids), e.g. to run a
    /// cheap env's runs first. Applied before --shard.
    #[arg(long, value_delimiter = ',', requires = "manifest")]
    pub only_env: Vec<String>,
    /// With --manifest: 2 iterations and tiny networks for every run, to check in seconds that
    /// each run of the plan works end to end (its scores mean nothing).
    #[arg(long, requires = "manifest")]
    pub smoke: bool,
    /// With --manifest: print the plan (the runs after --only, --only-env and --shard, one per
    /// line with its index k and shard k mod N), its size and its kinds, and exit without running.
    /// Size a job array from it: N shards of R runs take `--array=0-(N-1)`, ⌈R/N⌉ runs each.
    #[arg(long, requires = "manifest")]
    pub plan: bool,
    /// Env id; overrides the config's.
    #[arg(long, conflicts_with = "manifest")]
    pub env: Option<String>,
    /// Number of seeds: first, first+1, …, first+N−1 (1 to 10 000; docs/evaluation.md: at least 5).
    #[arg(long, default_value_t = 5, conflicts_with = "manifest")]
    pub seeds: u64,
    /// First seed (seeds are first, first+1, …; the last at most 2^63 − 1: configs are TOML).
    #[arg(long, default_value_t = 0, conflicts_with = "manifest")]
    pub first_seed: u64,
    /// Outer iterations per run; overrides the config's.
    #[arg(long, value_parser = super::toml_usize)]
    pub iterations: Option<usize>,
    /// Any config key, as key.path=value (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Runs at a time (1 to 1024). Default: one per core.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Experiment directory: seed-<s>/ per run, results.md, results.json, curves.png, curves.svg
    /// (with --manifest: <entry>/<setting>/<env>/seed-<s>/). Re-running the same command resumes
    /// unfinished seeds.
    #[arg(long, required_unless_present = "plan")]
    pub out: Option<PathBuf>,
}

/// `--out`, which every mode but `--plan` requires (clap enforces it).
fn out_dir(args: &Args) -> anyhow::Result<&PathBuf> {
    args.out
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("--out is required (only --plan runs without one)"))
}

/// Runs the experiment and prints the table.
pub fn run(args: Args) -> anyhow::Result<()> {
    super::check_count(
        "--seeds",
        usize::try_from(args.seeds).unwrap_or(usize::MAX),
        10_000,
    )?;
    if let Some(t) = args.threads {
        super::check_count("--threads", t, 1024)?;
    }
    if let Some(path) = &args.manifest {
        return run_manifest(path, &args);
    }
    let config = super::train::resolve(
        args.config.as_ref(),
        args.env.as_ref(),
        None,
        args.iterations,
        &args.overrides,
    )?;
    // Seeds go into each run's config.toml: TOML integers, at most 2^63 − 1.
    let last = args
        .first_seed
        .checked_add(args.seeds - 1)
        .filter(|&l| l <= i64::MAX as u64);
    anyhow::ensure!(
        last.is_some(),
        "--first-seed {} with --seeds {} runs past the largest seed a config can hold ({})",
        args.first_seed,
        args.seeds,
        i64::MAX
    );
    let seeds: Vec<u64> = (args.first_seed..=last.unwrap_or(args.first_seed)).collect();
    let threads = threads(&args);
    std::fs::create_dir_all(out_dir(&args)?)?;
    println!(
        "{}: {} seeds, {} iterations each, {threads} at a time, into {}",
        config.env,
        seeds.len(),
        config.iterations,
        out_dir(&args)?.display()
    );
    let result = resumable(run_experiment(
        &config,
        &seeds,
        out_dir(&args)?,
        threads,
        &|seed, run, evaluated| {
            if let Some(e) = run.records().last().filter(|_| evaluated) {
                println!(
                    "seed {seed}: iteration {}/{} ({} env steps): one-demo {:.4} (normalised {:.2}), no encoder {:.4}",
                    e.iteration,
                    run.config().iterations,
                    e.env_steps,
                    e.one_demo,
                    e.one_demo_normalised,
                    e.no_encoder
                );
            }
        },
    ))?;
    println!("\n{}", results_markdown(&result));
    println!(
        "written: {}/results.md, results.json, curves.png, curves.svg",
        out_dir(&args)?.display()
    );
    Ok(())
}

/// An experiment stopped by a signal says how to go on: every seed saved
/// its checkpoint, and the same command resumes them.
fn resumable<T>(r: Result<T, onedemo_train::error::RunError>) -> anyhow::Result<T> {
    use onedemo_train::error::RunError;
    r.map_err(|e| match e {
        RunError::Interrupted { .. } | RunError::NotStarted { .. } => {
            let text = e.to_string();
            anyhow::Error::new(e).context(format!(
                "experiment: {text}; every started seed is checkpointed: run the same command again to resume"
            ))
        }
        other => other.into(),
    })
}

fn threads(args: &Args) -> usize {
    args.threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `--manifest`: plan, select the shard, run (resuming what is done).
fn run_manifest(path: &std::path::Path, args: &Args) -> anyhow::Result<()> {
    let manifest = Manifest::load(path)?;
    let mut extra = if args.smoke {
        onedemo_lab::manifest::smoke_overrides()
    } else {
        vec![]
    };
    if let Some(n) = args.iterations {
        extra.push(format!("iterations={n}"));
    }
    extra.extend(args.overrides.iter().cloned());
    let mut plan = manifest.plan(&args.only, &extra)?;
    if !args.only_env.is_empty() {
        if let Some(e) = args
            .only_env
            .iter()
            .find(|e| !plan.iter().any(|r| r.env == **e))
        {
            anyhow::bail!("--only-env {e}: no selected entry runs on env `{e}`");
        }
        plan.retain(|r| args.only_env.contains(&r.env));
    }
    let shard = args.shard.as_deref().map(str::parse::<Shard>).transpose()?;
    let runs = match &shard {
        Some(s) => s.select(&plan),
        None => plan.clone(),
    };
    if args.plan {
        print_plan(path, &plan, shard.as_ref());
        return Ok(());
    }
    std::fs::create_dir_all(out_dir(args)?)?;
    // Runs identical to a finished one of any entry are copied, not retrained.
    let every: Vec<_> = manifest
        .entries
        .iter()
        .filter_map(|e| manifest.plan(std::slice::from_ref(&e.name), &extra).ok())
        .flatten()
        .collect();
    for r in reuse_finished(&runs, &every, out_dir(args)?)? {
        let from = r.from.display();
        let how = if r.rescored {
            format!("{from} but for eval.demos / eval.combine: copied, final evaluation re-scored")
        } else {
            format!("identical to the finished {from}, copied")
        };
        println!(
            "{}/{}/{} seed {}: {how}",
            r.run.entry, r.run.setting, r.run.env, r.run.seed
        );
    }
    println!(
        "{}: {} of {} runs{}, {} at a time, into {}",
        path.display(),
        runs.len(),
        plan.len(),
        args.shard
            .as_ref()
            .map_or(String::new(), |s| format!(" (shard {s})")),
        threads(args),
        out_dir(args)?.display()
    );
    resumable(run_planned(
        &runs,
        out_dir(args)?,
        threads(args),
        &|r, update| match update {
            Update::OneDemo(run, true) => {
                if let Some(e) = run.records().last() {
                    println!(
                        "{}/{}/{} seed {}: iteration {}/{}: one-demo normalised {:.2}",
                        r.entry,
                        r.setting,
                        r.env,
                        r.seed,
                        e.iteration,
                        run.config().iterations,
                        e.one_demo_normalised
                    );
                }
            }
            Update::Rl(task, run, true) => {
                if let Some(line) = run.evaluation_line() {
                    println!(
                        "{}/{}/{} seed {}: RL baseline, task {task:?}: {line}",
                        r.entry, r.setting, r.env, r.seed
                    );
                }
            }
            _ => {}
        },
    ))?;
    println!(
        "done: {} runs; `onedemo report --manifest {} {}` writes the tables",
        runs.len(),
        path.display(),
        out_dir(args)?.display()
    );
    Ok(())
}

/// `--plan`: the selected runs, numbered as the shards number them.
fn print_plan(
    path: &std::path::Path,
    plan: &[onedemo_lab::manifest::PlannedRun],
    shard: Option<&Shard>,
) {
    let n = shard.map_or(1, |s| s.count);
    let mut kinds = std::collections::BTreeMap::<String, usize>::new();
    let mut selected = 0;
    for (k, r) in plan.iter().enumerate() {
        if shard.is_some_and(|s| !s.owns(k)) {
            continue;
        }
        selected += 1;
        *kinds.entry(format!("{:?}", r.kind)).or_default() += 1;
        println!(
            "{k:>5}  shard {:>3}/{n}  {}/{}/{} seed {}  ({:?}, {} iterations)",
            k % n,
            r.entry,
            r.setting,
            r.env,
            r.seed,
            r.kind,
            r.config.iterations
        );
    }
    let kinds: Vec<String> = kinds.iter().map(|(k, c)| format!("{c} {k}")).collect();
    println!(
        "{}: {selected} of {} runs ({}){}",
        path.display(),
        plan.len(),
        kinds.join(", "),
        shard.map_or(String::new(), |s| format!(
            " in shard {}/{}",
            s.index, s.count
        ))
    );
}
