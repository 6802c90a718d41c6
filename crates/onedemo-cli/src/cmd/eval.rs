//! `onedemo eval`: re-evaluates a run's checkpoint by the protocol of
//! docs/evaluation.md, optionally with several demonstrations per episode.

use onedemo_train::config::MultiDemo;
use onedemo_train::run::Run;
use onedemo_train::table::{reference_scores, score_table};
use std::path::PathBuf;

/// Arguments of `onedemo eval`.
#[derive(clap::Args)]
pub struct Args {
    /// The run directory (holding checkpoint/).
    #[arg(long)]
    pub run: PathBuf,
    /// Demonstrations per evaluation episode, of the same task (paper Q5). Default: the run's config (1).
    #[arg(long)]
    pub demos: Option<usize>,
    /// How several demos combine: context (mean z, the paper's Fig. 8) or action (mean of π(s, z_i)).
    #[arg(long, value_enum)]
    pub combine: Option<Combine>,
    /// Evaluate on this demo set instead of the run's (e.g. a held-out set recorded with other
    /// reset seeds by `onedemo demo --seed-base`); random, expert and BC (1 demo) are re-computed on it.
    #[arg(long)]
    pub demo_dir: Option<PathBuf>,
    /// Evaluate the run's best checkpoint (best/: the state at its best One-Demo record on its
    /// own demo set, kept with `keep_best = true`) instead of its latest; with --demo-dir, a
    /// validation-chosen checkpoint scored on held-out demos.
    #[arg(long)]
    pub best: bool,
    /// Also roll out each axis skill ±e_i of the explorer ρ (METRA) with its mean action, this
    /// many episodes each (seeds 4 000 000, …), scored by the env's metric: how good the skill
    /// π learns to reproduce is. 0: skip; explorers without skills have none.
    #[arg(long, default_value_t = 5)]
    pub skill_episodes: usize,
}

/// `--combine` values.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Combine {
    /// z = mean of the demos' z_i.
    Context,
    /// a = mean of π(s, z_i).
    Action,
}

/// Loads the checkpoint and prints One-Demo's and the baselines' scores.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut run = Run::load(&super::checkpoint_dir(&args.run, args.best)?)?;
    if let Some(dir) = &args.demo_dir {
        run.use_demos(dir)?;
    }
    if let Some(c) = args.combine {
        run.set_combine(match c {
            Combine::Context => MultiDemo::Context,
            Combine::Action => MultiDemo::Action,
        });
    }
    let demos = args.demos.unwrap_or(run.config().eval.demos);
    let e = run.evaluate_now(demos)?;
    let refs = run.references().clone();
    println!(
        "{} seed {}: {}checkpoint after {} iterations ({} env steps), {demos} demo(s) per episode",
        run.config().env,
        run.config().seed,
        if args.best { "best " } else { "" },
        run.iterations_done(),
        run.env_steps()
    );
    let mut scores = reference_scores(&refs).to_vec();
    scores.extend([
        ("no encoder", e.no_encoder.mean),
        ("hindsight π(s, g)", e.hindsight.mean),
        ("One-Demo", e.one_demo.mean),
    ]);
    print!("{}", score_table(&refs, &scores));
    let d = run.diagnostics_now()?;
    println!(
        "\ndiagnostics: imitation loss own z {:.4}, shuffled z {:.4}, no encoder {:.4}; μ spread {:.4}; \
nearest-neighbour KL: demo→buffer {:.2}, buffer→buffer {:.2}; endings (÷ diagonal): demo→buffer {:.3}, \
buffer→buffer {:.3}, demos covered {:.2}",
        d.loss_own_z,
        d.loss_shuffled_z,
        d.loss_no_encoder,
        d.mean_spread,
        d.demo_nearest_kl,
        d.buffer_nearest_kl,
        d.demo_nearest_end,
        d.buffer_nearest_end,
        d.demos_covered
    );
    if args.skill_episodes > 0 {
        super::check_count("--skill-episodes", args.skill_episodes, 100_000)?;
        let skills = run.skill_scores_now(args.skill_episodes)?;
        if !skills.is_empty() {
            println!(
                "\nρ's skills (mean action, {} episode(s) each from seed {}):",
                args.skill_episodes,
                onedemo_train::skills::SKILL_SEED_BASE
            );
        }
        for s in &skills {
            println!(
                "  z {:?}: {} {:.4} (normalised {:.3}), length {:.1}, forward {:.3}",
                s.skill,
                run.spec().metric.name(),
                s.score,
                refs.normalise(s.score),
                s.length,
                s.forward
            );
        }
    }
    println!("\nOne-Demo per demo:");
    for ep in &e.one_demo.episodes {
        println!(
            "  demo {:2} task {:?} seed {}: {:.4}",
            ep.demo, ep.task, ep.seed, ep.score
        );
    }
    Ok(())
}
