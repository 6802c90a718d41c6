//! `onedemo imitate`: here is one demonstration, imitate it. Encodes the
//! user's demonstration with the run's encoder and runs π(s, z_demo) from
//! seeded resets with the demo's task (onedemo_train::imitate).

use super::eval::Combine;
use anyhow::Context as _;
use onedemo_core::demo::demo_file_name;
use onedemo_train::config::MultiDemo;
use onedemo_train::imitate::{ImitateSettings, imitate, load_user_demos, paths_chart};
use onedemo_train::run::Run;
use std::path::PathBuf;

/// Arguments of `onedemo imitate`.
#[derive(clap::Args)]
pub struct Args {
    /// The run directory (holding checkpoint/) whose encoder and π(s, z) imitate.
    #[arg(long)]
    pub run: PathBuf,
    /// Imitate with the run's best checkpoint (best/, kept with `keep_best = true`) instead of
    /// its latest.
    #[arg(long)]
    pub best: bool,
    /// The demonstration: a file in the demonstration JSON format (what `onedemo demo`
    /// writes), or a directory of demo_*.json of one task (then combined by --combine).
    #[arg(long)]
    pub demo: PathBuf,
    /// Imitation episodes.
    #[arg(long, default_value_t = 5)]
    pub episodes: usize,
    /// Episode i is reset with seed S + i (use a seed other than the demo's to see it
    /// generalise to a new start).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// How several demos combine: context (mean z) or action (mean of π(s, z_i)).
    #[arg(long, value_enum, default_value = "context")]
    pub combine: Combine,
    /// Write the imitation rollouts here (demonstration format, demo_000.json, …) and,
    /// for envs whose observation holds a position, paths.svg / paths.png overlaying
    /// the demo's path and the imitations'.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an earlier imitation's output in a non-empty --out (its demo_*.json and
    /// paths.*); without it a non-empty --out is refused. Never writes over --demo.
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Videos and film strips of the first demo replayed beside the first imitation
    /// episode (NAME = demo_vs_imitation).
    #[command(flatten)]
    pub pictures: super::video::VideoArgs,
}

/// The stem of the video and strip files.
const PICTURES: &str = "demo_vs_imitation";

/// Loads the run and the demo, imitates, prints the scores, writes the outputs.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(out) = &args.out {
        check_out(out, &args.demo, args.force)?;
    }
    let here = PathBuf::from(".");
    let pictures = args.pictures.plan(
        args.out.as_ref().unwrap_or(&here),
        PICTURES,
        args.out.is_some(),
    )?;
    let ckpt = super::checkpoint_dir(&args.run, args.best)?;
    super::check_count("--episodes", args.episodes, 100_000)?;
    super::check_seed_range("--seed", args.seed, args.episodes)?;
    let run = Run::load(&ckpt)?;
    let demos = load_user_demos(&args.demo, run.env_spec())?;
    let settings = ImitateSettings {
        episodes: args.episodes,
        seed: args.seed,
        combine: match args.combine {
            Combine::Context => MultiDemo::Context,
            Combine::Action => MultiDemo::Action,
        },
    };
    let imitation = imitate(&run, &demos, &settings)?;
    let metric = imitation.metric.name();
    let demo_mean = demos.iter().map(|d| d.meta.score).sum::<f64>() / demos.len() as f64;
    println!(
        "{}: {} demonstration(s) of task {:?} ({metric} {demo_mean:.4}); run seed {} after {} iterations",
        run.config().env,
        demos.len(),
        imitation.task,
        run.config().seed,
        run.iterations_done()
    );
    for r in &imitation.rollouts {
        println!(
            "  episode seed {}: {metric} {:.4}",
            r.meta.seed, r.meta.score
        );
    }
    println!(
        "imitation: mean {metric} {:.4} over {} episodes",
        imitation.mean,
        imitation.rollouts.len()
    );
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        // --force replaces the earlier output whole (a longer earlier one
        // would leave its extra rollouts beside the new ones).
        for e in std::fs::read_dir(out)?.filter_map(|e| e.ok()) {
            std::fs::remove_file(e.path())
                .with_context(|| format!("removing {}", e.path().display()))?;
        }
        for (i, r) in imitation.rollouts.iter().enumerate() {
            r.save(&out.join(demo_file_name(i)))?;
        }
        let mut written = format!("{} rollouts", imitation.rollouts.len());
        if let Some(chart) = paths_chart(run.env_spec(), &demos, &imitation) {
            let svg = out.join("paths.svg");
            onedemo_core::io::write_atomic(&svg, chart.to_svg()?.as_bytes())
                .with_context(|| format!("writing {}", svg.display()))?;
            let png = out.join("paths.png");
            onedemo_core::io::write_atomic(&png, &chart.to_png()?)
                .with_context(|| format!("writing {}", png.display()))?;
            written.push_str(", paths.svg, paths.png");
        }
        println!("written to {}: {written}", out.display());
    }
    if let Some(plan) = &pictures {
        let spec = run.env_spec().clone();
        let stride = onedemo_train::video::stride_for(spec.dt);
        let (demo, imitated) =
            onedemo_train::imitate::film(&run, &demos, &settings, &imitation, &plan.size, stride)?;
        for p in plan.write(&[&demo, &imitated], spec.dt, stride)? {
            println!("written {}", p.display());
        }
    }
    Ok(())
}

/// `--out` must be empty or new, or (with `--force`) hold only an earlier
/// imitation's files; it must never hold the demonstration being imitated.
/// Checked before the run is loaded, so nothing is written on refusal.
fn check_out(out: &std::path::Path, demo: &std::path::Path, force: bool) -> anyhow::Result<()> {
    let occupied = std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_some());
    anyhow::ensure!(
        !occupied || force,
        "--out {} is not empty; choose another directory, or pass --force to replace an earlier imitation's output",
        out.display()
    );
    onedemo_train::run_dir::check_out_dir(out, "an imitation's output", &|n| {
        super::demo::is_demo_file(n)
            || matches!(n, "paths.svg" | "paths.png")
            || super::video::VideoArgs::file_names(PICTURES)
                .iter()
                .any(|p| p == n)
    })?;
    super::demo::check_demo_files(out)?;
    let inside = |p: &std::path::Path| {
        let (Ok(p), Ok(o)) = (std::path::absolute(p), std::path::absolute(out)) else {
            return false;
        };
        p.starts_with(&o) || p == o
    };
    anyhow::ensure!(
        !inside(demo),
        "--out {} holds the --demo {}: its files would be overwritten; choose another --out",
        out.display(),
        demo.display()
    );
    Ok(())
}
