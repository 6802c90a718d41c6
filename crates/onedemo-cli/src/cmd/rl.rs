//! `onedemo rl`: SAC on an env's true reward (the paper's RL baseline; how
//! experts without a script are trained), with periodic deterministic
//! evaluation, a progress bar, metrics files, checkpoints and resume.

use anyhow::{Context as _, bail};
use onedemo_core::io::write_atomic;
use onedemo_core::seed::Seeds;
use onedemo_core::task::Task;
use onedemo_sac::{RlTrainer, Sac, SacConfig};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `onedemo rl`.
#[derive(clap::Args)]
pub struct Args {
    /// Env id (see `onedemo envs`). Not needed with --resume.
    #[arg(long)]
    env: Option<String>,
    /// Total environment steps to train for (with --resume: the new total).
    #[arg(long, default_value_t = 20_000)]
    steps: usize,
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

/// What a run directory records about its run.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RunFile {
    env: String,
    seed: u64,
    steps: usize,
    eval_every: usize,
    eval_episodes: usize,
    task: Option<Task>,
    sac: SacConfig,
}

/// One row of metrics.jsonl / metrics.csv.
#[derive(serde::Serialize, serde::Deserialize)]
struct MetricsRow {
    env_steps: usize,
    episodes: usize,
    wall_s: f64,
    eval_score: f64,
    last_episode_return: f64,
    critic_loss: f32,
    actor_loss: f32,
    alpha: f32,
    entropy: f32,
}

const CSV_HEADER: &str =
    "env_steps,episodes,wall_s,eval_score,last_episode_return,critic_loss,actor_loss,alpha,entropy";

fn csv_line(r: &MetricsRow) -> String {
    format!(
        "{},{},{:.3},{},{},{},{},{},{}",
        r.env_steps,
        r.episodes,
        r.wall_s,
        r.eval_score,
        r.last_episode_return,
        r.critic_loss,
        r.actor_loss,
        r.alpha,
        r.entropy
    )
}

/// The learning curve: deterministic evaluation and the last training
/// episode's return against env steps, as curve.svg and curve.png.
fn write_curve(out: &Path, env: &str, metric: &str, rows: &[MetricsRow]) -> anyhow::Result<()> {
    use onedemo_train::plot::{Chart, Series};
    let pts = |f: fn(&MetricsRow) -> f64| rows.iter().map(|r| (r.env_steps as f64, f(r))).collect();
    let chart = Chart {
        title: format!("{env}: SAC on the true reward"),
        x_label: "env steps".into(),
        y_label: metric.into(),
        series: vec![
            Series::line("evaluation", pts(|r| r.eval_score)),
            Series::line("training episode", pts(|r| r.last_episode_return)),
        ],
        references: vec![],
    };
    write_atomic(&out.join("curve.svg"), chart.to_svg().as_bytes())?;
    write_atomic(&out.join("curve.png"), &chart.to_png())?;
    Ok(())
}

/// Rewrites both metrics files with `rows` (atomic: a crash keeps the old ones).
fn write_metrics(out: &Path, rows: &[MetricsRow]) -> anyhow::Result<()> {
    let mut jsonl = String::new();
    let mut csv = format!("{CSV_HEADER}\n");
    for r in rows {
        jsonl.push_str(&serde_json::to_string(r)?);
        jsonl.push('\n');
        csv.push_str(&csv_line(r));
        csv.push('\n');
    }
    write_atomic(&out.join("metrics.jsonl"), jsonl.as_bytes())?;
    write_atomic(&out.join("metrics.csv"), csv.as_bytes())?;
    Ok(())
}

fn read_metrics(out: &Path, up_to_steps: usize) -> anyhow::Result<Vec<MetricsRow>> {
    let path = out.join("metrics.jsonl");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(vec![]);
    };
    let mut rows = vec![];
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let r: MetricsRow = serde_json::from_str(line)
            .with_context(|| format!("{} line {}", path.display(), i + 1))?;
        // Rows past the checkpoint are re-made by the resumed run.
        if r.env_steps <= up_to_steps {
            rows.push(r);
        }
    }
    Ok(rows)
}

/// Writes the deterministic policy as plain numbers (`policy.json`, loadable
/// by [`onedemo_core::mlp_policy::MlpPolicy`] without burn), and again as
/// `best_policy.json` when this evaluation is the run's best so far.
fn export_policies(
    out: &Path,
    run: &RunFile,
    trainer: &RlTrainer,
    rows: &[MetricsRow],
    score: f64,
) -> anyhow::Result<()> {
    let source = format!(
        "onedemo rl --env {} --seed {} (SAC {}×{}, batch {}, γ {}); {} env steps; \
         deterministic evaluation on seeds 500..{}: mean {score:.3}",
        run.env,
        run.seed,
        run.sac.layers,
        run.sac.hidden,
        run.sac.batch_size,
        run.sac.gamma,
        trainer.env_steps(),
        500 + run.eval_episodes,
    );
    let json = serde_json::to_string(&trainer.sac.export_policy(source))?;
    write_atomic(&out.join("policy.json"), json.as_bytes())?;
    if rows.iter().all(|r| r.eval_score < score) {
        write_atomic(&out.join("best_policy.json"), json.as_bytes())?;
    }
    Ok(())
}

/// Runs or resumes SAC training.
pub fn run(args: Args) -> anyhow::Result<()> {
    let ckpt = args.out.join("checkpoint");
    let (mut run, mut trainer, mut rows) = if args.resume {
        let text = std::fs::read_to_string(args.out.join("run.json"))
            .with_context(|| format!("--resume: no run in {}", args.out.display()))?;
        let mut run: RunFile = serde_json::from_str(&text).context("run.json")?;
        let trainer = RlTrainer::load(&ckpt)?;
        run.steps = args.steps.max(trainer.env_steps());
        let rows = read_metrics(&args.out, trainer.env_steps())?;
        (run, trainer, rows)
    } else {
        let Some(env) = args.env.clone() else {
            bail!("--env is required (or --resume to continue a run)");
        };
        if args.out.join("run.json").exists() {
            bail!(
                "{} already holds a run; use --resume or another --out",
                args.out.display()
            );
        }
        anyhow::ensure!(
            args.eval_every > 0 && args.eval_episodes > 0,
            "--eval-every and --eval-episodes must be at least 1"
        );
        let mut sac = match &args.sac {
            None => SacConfig::default(),
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading {}", path.display()))?;
                toml::from_str(&text).with_context(|| format!("{}", path.display()))?
            }
        };
        if let Some(g) = args.gamma {
            anyhow::ensure!((0.0..1.0).contains(&g), "--gamma must be in [0, 1)");
            sac.gamma = g;
        }
        let run = RunFile {
            env,
            seed: args.seed,
            steps: args.steps,
            eval_every: args.eval_every,
            eval_episodes: args.eval_episodes,
            task: args.task.map(|index| Task::Goal { index }),
            sac,
        };
        let spec = onedemo_envs::entry(&run.env)?.spec;
        let seeds = Seeds::new(run.seed);
        let sac = Sac::new(spec.obs_dim, spec.act_dim, run.sac.clone(), &seeds);
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("creating {}", args.out.display()))?;
        let trainer = RlTrainer::new(sac, seeds).with_task(run.task);
        (run, trainer, vec![])
    };
    write_atomic(
        &args.out.join("run.json"),
        serde_json::to_string_pretty(&run)?.as_bytes(),
    )?;
    run.steps = run.steps.max(1);

    let mut env = onedemo_envs::make(&run.env, None)?;
    let eval_seeds: Vec<u64> = (500..500 + run.eval_episodes as u64).collect();
    let wall_before = rows.last().map_or(0.0, |r| r.wall_s);
    let start = Instant::now();
    let bar = super::progress_bar(run.steps as u64, trainer.env_steps() as u64, "steps");
    let mut next_eval = (trainer.env_steps() / run.eval_every + 1) * run.eval_every;
    let mut last = None;
    while trainer.env_steps() < run.steps {
        let report = trainer.episode(env.as_mut())?;
        last = report.last_update.or(last);
        let last_return = report.episode_return;
        bar.set_position(report.env_steps as u64);
        if report.env_steps >= next_eval || report.env_steps >= run.steps {
            next_eval = (report.env_steps / run.eval_every + 1) * run.eval_every;
            let score = trainer.evaluate(env.as_mut(), &eval_seeds)?;
            let u = last.unwrap_or_default();
            let row = MetricsRow {
                env_steps: report.env_steps,
                episodes: report.episodes,
                wall_s: wall_before + start.elapsed().as_secs_f64(),
                eval_score: score,
                last_episode_return: last_return,
                critic_loss: u.critic_loss,
                actor_loss: u.actor_loss,
                alpha: u.alpha,
                entropy: u.entropy,
            };
            let line = format!(
                "{} steps: eval {} {score:.3} (α {:.3}, critic loss {:.3})",
                row.env_steps,
                env.spec().metric.name(),
                row.alpha,
                row.critic_loss
            );
            super::say(&bar, &line);
            // Checkpoint first: metrics never get ahead of a resumable state.
            trainer.save(&ckpt)?;
            export_policies(&args.out, &run, &trainer, &rows, score)?;
            rows.push(row);
            write_metrics(&args.out, &rows)?;
            write_curve(&args.out, &run.env, env.spec().metric.name(), &rows)?;
        }
    }
    bar.finish_and_clear();
    // Also after a resume that had nothing left to train (redraws the curve).
    if !rows.is_empty() {
        write_curve(&args.out, &run.env, env.spec().metric.name(), &rows)?;
    }
    let final_score = rows.last().map_or(f64::NAN, |r| r.eval_score);
    println!(
        "{} SAC, seed {}: {} env steps; final evaluation {} {final_score:.3}; run directory {}",
        run.env,
        run.seed,
        trainer.env_steps(),
        env.spec().metric.name(),
        args.out.display()
    );
    Ok(())
}
