//! A run on disk: `train` drives a [`Run`] and keeps its directory current.
//!
//! ```text
//! <dir>/config.toml      the resolved configuration
//! <dir>/references.json  random, expert, BC (1 demo) under the protocol
//! <dir>/metrics.jsonl    one evaluation per line (also metrics.csv)
//! <dir>/curve.svg, .png  the learning curve with the baselines as lines
//! <dir>/summary.md       the final table
//! <dir>/checkpoint/      everything needed to resume exactly
//! ```
//! Every file is written atomically (temporary file, then rename), so a
//! crash or Ctrl-C leaves the last complete version of each.

use crate::config::TrainConfig;
use crate::plot::{Chart, Series};
use crate::run::{EvalRecord, References, Run, RunError};
use onedemo_core::algorithm::IterationReport;
use onedemo_core::io::write_atomic;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What [`train`] reports after each iteration.
pub struct Progress<'a> {
    /// Iterations done.
    pub iteration: usize,
    /// Iterations configured.
    pub total: usize,
    /// Environment steps so far.
    pub env_steps: u64,
    /// The iteration just finished.
    pub report: &'a IterationReport,
    /// The evaluation made after it, if one was due.
    pub evaluation: Option<&'a EvalRecord>,
}

/// How `train` starts.
#[derive(Debug, Clone)]
pub enum Start {
    /// A new run into an empty (or absent) directory.
    Fresh(Box<TrainConfig>),
    /// Continue the run in the directory from its checkpoint; optionally
    /// with a new total of iterations.
    Resume {
        /// A new total, or the configured one.
        iterations: Option<usize>,
    },
}

/// The files of a run directory.
#[derive(Debug, Clone)]
pub struct RunDir {
    /// The directory.
    pub root: PathBuf,
}

impl RunDir {
    /// A run directory at `root`.
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }
    /// `checkpoint/`.
    pub fn checkpoint(&self) -> PathBuf {
        self.root.join("checkpoint")
    }
    /// `config.toml`.
    pub fn config(&self) -> PathBuf {
        self.root.join("config.toml")
    }
    /// `metrics.jsonl`.
    pub fn metrics_jsonl(&self) -> PathBuf {
        self.root.join("metrics.jsonl")
    }
    /// `endings.svg`: where B's trajectories and the demos end (goal space).
    pub fn endings(&self) -> PathBuf {
        self.root.join("endings.svg")
    }

    /// `metrics.csv`.
    pub fn metrics_csv(&self) -> PathBuf {
        self.root.join("metrics.csv")
    }
    /// `summary.md`.
    pub fn summary(&self) -> PathBuf {
        self.root.join("summary.md")
    }
    /// `curve.svg` (and `curve.png` beside it).
    pub fn curve(&self, ext: &str) -> PathBuf {
        self.root.join(format!("curve.{ext}"))
    }
}

fn io(path: &Path, e: std::io::Error) -> RunError {
    RunError::Checkpoint(onedemo_sac::checkpoint::io_err(path, e))
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    write_atomic(path, bytes).map_err(|e| io(path, e))
}

/// Trains (or resumes) the run in `dir` to its configured end, writing
/// metrics and plots at every evaluation and a checkpoint when due.
pub fn train(
    dir: &RunDir,
    start: Start,
    on_progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<Run, RunError> {
    let mut run = match start {
        Start::Fresh(config) => {
            if dir.checkpoint().exists() {
                return Err(RunError::Mismatch {
                    path: dir.root.display().to_string(),
                    what: "already holds a run; resume it or choose another directory".into(),
                });
            }
            std::fs::create_dir_all(&dir.root).map_err(|e| io(&dir.root, e))?;
            write(&dir.config(), config.to_toml().as_bytes())?;
            let run = Run::new(*config)?;
            write(
                &dir.root.join("references.json"),
                &serde_json::to_vec_pretty(run.references()).unwrap_or_default(),
            )?;
            run
        }
        Start::Resume { iterations } => {
            let mut run = Run::load(&dir.checkpoint())?;
            if let Some(n) = iterations {
                run.set_iterations(n);
                write(&dir.config(), run.config().to_toml().as_bytes())?;
            }
            // The metrics files restart from the checkpoint's records.
            write_outputs(dir, &run)?;
            run
        }
    };
    tracing::info!(
        env = %run.config().env,
        seed = run.config().seed,
        iterations = run.config().iterations,
        dir = %dir.root.display(),
        "training"
    );
    while !run.finished() {
        let report = run.iterate()?;
        let t = &report.times;
        tracing::info!(
            iteration = run.iterations_done(),
            env_steps = run.env_steps(),
            loss = report.imitation_loss,
            reward_mean = report.reward_mean,
            collect_s = t.collect,
            imitate_s = t.imitate,
            relabel_s = t.relabel,
            explore_s = t.explore,
            "iteration"
        );
        let evaluated = run.evaluation_due();
        if evaluated {
            run.record_evaluation()?;
            write_outputs(dir, &run)?;
        }
        if run.checkpoint_due() {
            run.save(&dir.checkpoint())?;
        }
        on_progress(&Progress {
            iteration: run.iterations_done(),
            total: run.config().iterations,
            env_steps: run.env_steps(),
            report: &report,
            evaluation: evaluated.then(|| run.records().last()).flatten(),
        });
    }
    if run.records().is_empty() {
        run.record_evaluation()?;
        run.save(&dir.checkpoint())?;
    }
    write_outputs(dir, &run)?;
    Ok(run)
}

/// Rewrites metrics, plots and the summary from the run's records.
pub fn write_outputs(dir: &RunDir, run: &Run) -> Result<(), RunError> {
    let records = run.records();
    let mut jsonl = String::new();
    for r in records {
        jsonl.push_str(&serde_json::to_string(r).unwrap_or_default());
        jsonl.push('\n');
    }
    write(&dir.metrics_jsonl(), jsonl.as_bytes())?;
    write(&dir.metrics_csv(), metrics_csv(records).as_bytes())?;
    let chart = learning_curve(run.config(), run.references(), records);
    write(&dir.curve("svg"), chart.to_svg().as_bytes())?;
    write(&dir.curve("png"), &chart.to_png())?;
    write(&dir.summary(), summary_table(run).as_bytes())?;
    if let Some(e) = run.endings() {
        let title = format!(
            "{}: where B's trajectories end (iteration {})",
            run.config().env,
            run.iterations_done()
        );
        write(&dir.endings(), e.to_svg(&title).as_bytes())?;
    }
    Ok(())
}

/// metrics.csv: the scalar columns of each record.
pub fn metrics_csv(records: &[EvalRecord]) -> String {
    let mut s = String::from(
        "iteration,env_steps,wall_s,one_demo,one_demo_normalised,no_encoder,no_encoder_normalised,\
imitation_loss,reward_mean,reward_max,alpha,posterior_var,mean_spread,kl_mean,kl_min,kl_max,\
loss_own_z,loss_shuffled_z,loss_no_encoder,demo_nearest_kl,buffer_nearest_kl,\
demo_nearest_end,buffer_nearest_end,demos_covered,t_collect,t_imitate,t_relabel,t_explore\n",
    );
    for r in records {
        let d = &r.diagnostics;
        let t = &r.phase_times;
        let _ = writeln!(
            s,
            "{},{},{:.3},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.3},{:.3},{:.3},{:.3}",
            r.iteration,
            r.env_steps,
            r.wall_s,
            r.one_demo,
            r.one_demo_normalised,
            r.no_encoder,
            r.no_encoder_normalised,
            r.imitation_loss,
            r.reward_mean,
            r.reward_max,
            r.alpha,
            d.posterior_var,
            d.mean_spread,
            d.kl_mean,
            d.kl_min,
            d.kl_max,
            d.loss_own_z,
            d.loss_shuffled_z,
            d.loss_no_encoder,
            d.demo_nearest_kl,
            d.buffer_nearest_kl,
            d.demo_nearest_end,
            d.buffer_nearest_end,
            d.demos_covered,
            t.collect,
            t.imitate,
            t.relabel,
            t.explore
        );
    }
    s
}

/// How an env's score reads in tables and plots: its metric (evaluation.md).
pub(crate) fn score_label(env: &str) -> String {
    match onedemo_envs::entry(env).map(|e| e.spec.metric) {
        Ok(onedemo_core::env::Metric::Return) => "score (return)".into(),
        _ => "score (final-step reward)".into(),
    }
}

/// One-Demo and no-encoder against env steps, the references as lines.
pub fn learning_curve(config: &TrainConfig, refs: &References, records: &[EvalRecord]) -> Chart {
    let xs: Vec<f64> = records.iter().map(|r| r.env_steps as f64).collect();
    Chart {
        title: format!(
            "{} seed {}: score vs environment steps",
            config.env, config.seed
        ),
        x_label: "environment steps".into(),
        y_label: score_label(&config.env),
        series: vec![
            Series::line(
                "one-demo",
                xs.iter()
                    .copied()
                    .zip(records.iter().map(|r| r.one_demo))
                    .collect(),
            ),
            Series::line(
                "no encoder",
                xs.iter()
                    .copied()
                    .zip(records.iter().map(|r| r.no_encoder))
                    .collect(),
            ),
        ],
        references: vec![
            ("expert".into(), refs.expert.mean),
            ("BC (1 demo)".into(), refs.bc.mean),
            ("random".into(), refs.random.mean),
        ],
    }
}

/// The final table: every agent's raw and normalised score.
pub fn summary_table(run: &Run) -> String {
    let refs = run.references();
    let mut s = String::new();
    let cfg = run.config();
    let _ = writeln!(
        s,
        "# {} — seed {}, {} iterations, {} env steps, {:.0} s training wall time\n",
        cfg.env,
        cfg.seed,
        run.iterations_done(),
        run.env_steps(),
        run.wall_s()
    );
    let _ = writeln!(s, "| agent | score | normalised |\n| --- | ---: | ---: |");
    let mut row = |name: &str, v: f64| {
        let _ = writeln!(s, "| {name} | {v:.4} | {:.3} |", refs.normalise(v));
    };
    row("expert", refs.expert.mean);
    row("random", refs.random.mean);
    row("BC (1 demo)", refs.bc.mean);
    if let Some(last) = run.records().last() {
        row("no encoder", last.no_encoder);
        row("One-Demo", last.one_demo);
    }
    s
}
