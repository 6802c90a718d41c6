//! A run on disk: the files of a run directory, and how One-Demo's [`Run`]
//! writes them (`crate::run_training` makes it a `Training`).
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
use crate::error::RunError;
use crate::plot::{Chart, Series};
use crate::run::{EvalRecord, References, Run};
use onedemo_core::io::write_atomic;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The files of a run directory.
#[derive(Debug, Clone)]
pub struct RunDir {
    /// The directory.
    pub root: PathBuf,
}

/// The resolved config of an RL baseline run (`crate::rl_baseline`); its
/// presence marks the directory as one.
pub const RL_BASELINE_CONFIG_FILE: &str = "rl_baseline.toml";

/// The file that marks a directory as an `onedemo rl` run (its config).
pub const RL_RUN_FILE: &str = "run.json";

/// The names a One-Demo run writes into its directory.
pub const RUN_FILES: &[&str] = &[
    "config.toml",
    "references.json",
    "metrics.jsonl",
    "metrics.csv",
    "curve.svg",
    "curve.png",
    "endings.svg",
    "locomotion.svg",
    "locomotion.png",
    "explorer",
    "summary.md",
    "checkpoint",
    ".checkpoint.old",
    ".checkpoint.partial",
    "best",
    ".best.old",
    ".best.partial",
    crate::lock::LOCK_FILE,
];

/// Refuses to write into `dir` when it holds anything but what its command
/// writes: every entry's name must pass `own` (a directory that does not
/// exist, or is empty, passes). `kind` names what the command writes ("a
/// One-Demo run"), for the message. Checked before anything is written,
/// so a user's files are never overwritten (docs/reliability.md).
pub fn check_out_dir(dir: &Path, kind: &str, own: &dyn Fn(&str) -> bool) -> Result<(), RunError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(source) => {
            return Err(RunError::Input {
                path: dir.to_path_buf(),
                source,
            });
        }
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // A crash can leave an atomic write's temporary `.<name>.tmp.<pid>`.
    let leftover = |n: &str| {
        n.strip_prefix('.')
            .and_then(|n| n.rsplit_once(".tmp."))
            .is_some_and(|(base, pid)| own(base) && pid.chars().all(|c| c.is_ascii_digit()))
    };
    if let Some(foreign) = names.iter().find(|n| !own(n) && !leftover(n)) {
        return Err(RunError::WrongKind {
            dir: dir.to_path_buf(),
            what: format!(
                "not empty, and `{foreign}` is not part of {kind}: nothing was written; \
                 choose an empty or a new directory"
            ),
        });
    }
    Ok(())
}

/// Whether a fresh One-Demo run may start in `dir` (which holds no
/// checkpoint): it is new or empty, or a run started there and stopped
/// before its first checkpoint — only a run's files, its `config.toml`
/// reading as a config. Anything else of the user's is refused before
/// anything is written.
pub fn check_fresh_run_dir(dir: &RunDir) -> Result<(), RunError> {
    if dir.holds_rl_run() {
        return Err(RunError::WrongKind {
            dir: dir.root.clone(),
            what: "holds an `onedemo rl` run, not a One-Demo run; choose another directory".into(),
        });
    }
    check_out_dir(&dir.root, "a One-Demo run", &|n| RUN_FILES.contains(&n))?;
    let started = std::fs::read_dir(&dir.root).is_ok_and(|d| {
        d.filter_map(|e| e.ok())
            .any(|e| e.file_name() != crate::lock::LOCK_FILE)
    });
    if started {
        // A run writes its whole resolved config first: an empty or partial
        // config.toml (which would parse as the defaults) is not a run's.
        let resolved = std::fs::read_to_string(dir.config())
            .ok()
            .and_then(|t| toml::from_str::<toml::Table>(&t).ok())
            .is_some_and(|t| {
                ["env", "seed", "iterations", "sac", "loop"]
                    .iter()
                    .all(|k| t.contains_key(*k))
            });
        let parsed = TrainConfig::load(&dir.config());
        if !resolved || parsed.is_err() {
            return Err(RunError::WrongKind {
                dir: dir.root.clone(),
                what: format!(
                    "not empty, and not a run's directory (its config.toml {}): nothing was \
                     written; choose an empty or a new directory",
                    match parsed {
                        Err(e) => format!("does not read: {e}"),
                        Ok(_) => "is not a run's resolved config".to_string(),
                    }
                ),
            });
        }
    }
    Ok(())
}

impl RunDir {
    /// Whether the directory holds an `onedemo rl` run (finished or not).
    pub fn holds_rl_run(&self) -> bool {
        self.root.join(RL_RUN_FILE).is_file()
    }

    /// Whether the directory holds an RL baseline run (finished or not), not
    /// a One-Demo run.
    pub fn holds_rl_baseline(&self) -> bool {
        self.root.join(RL_BASELINE_CONFIG_FILE).exists()
    }

    /// A run directory at `root`.
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }
    /// `checkpoint/`.
    pub fn checkpoint(&self) -> PathBuf {
        self.root.join("checkpoint")
    }
    /// `best/`: the checkpoint at the best evaluation so far (`keep_best`).
    pub fn best(&self) -> PathBuf {
        self.root.join("best")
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

    /// `locomotion.svg` (and `.png`): B's forward positions over time
    /// (locomotion tasks).
    pub fn locomotion(&self, ext: &str) -> PathBuf {
        self.root.join(format!("locomotion.{ext}"))
    }

    /// `explorer/iteration_NNNNNN.png`: the strip of B's latest
    /// trajectories at an evaluation (`eval.video`).
    pub fn explorer_strip(&self, iteration: usize) -> PathBuf {
        self.root
            .join("explorer")
            .join(format!("iteration_{iteration:06}.png"))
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

/// Writes an output file atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    write_atomic(path, bytes).map_err(|source| RunError::Output {
        path: path.to_path_buf(),
        source,
    })
}

/// JSON of `value`, or the output error naming `path`.
pub fn to_json<T: serde::Serialize>(
    path: &Path,
    value: &T,
    pretty: bool,
) -> Result<Vec<u8>, RunError> {
    let bytes = if pretty {
        serde_json::to_vec_pretty(value)
    } else {
        serde_json::to_vec(value)
    };
    bytes.map_err(|e| RunError::Output {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })
}

/// Writes metrics.jsonl (one record per line), metrics.csv (`csv`) and the
/// curve (`curve.svg`, `curve.png`) of any training process.
pub(crate) fn write_metrics_and_curve<R: serde::Serialize>(
    dir: &RunDir,
    records: &[R],
    csv: &str,
    chart: &Chart,
) -> Result<(), RunError> {
    let mut jsonl = String::new();
    for r in records {
        let line = to_json(&dir.metrics_jsonl(), r, false)?;
        jsonl.push_str(&String::from_utf8_lossy(&line));
        jsonl.push('\n');
    }
    write(&dir.metrics_jsonl(), jsonl.as_bytes())?;
    write(&dir.metrics_csv(), csv.as_bytes())?;
    write(&dir.curve("svg"), chart.to_svg()?.as_bytes())?;
    write(&dir.curve("png"), &chart.to_png()?)
}

/// Rewrites metrics, plots and the summary from the run's records.
pub fn write_outputs(dir: &RunDir, run: &Run) -> Result<(), RunError> {
    let records = run.records();
    let chart = learning_curve(run.config(), run.references(), records);
    write_metrics_and_curve(dir, records, &metrics_csv(records)?, &chart)?;
    write(&dir.summary(), summary_table(run).as_bytes())?;
    if let Some(e) = run.endings() {
        let title = format!(
            "{}: where B's trajectories end (iteration {})",
            run.config().env,
            run.iterations_done()
        );
        write(&dir.endings(), e.to_svg(&title).as_bytes())?;
    }
    if let Some(chart) = run.positions_chart() {
        write(&dir.locomotion("svg"), chart.to_svg()?.as_bytes())?;
        write(&dir.locomotion("png"), &chart.to_png()?)?;
    }
    if let Some((iteration, strip)) = run.explorer_strip() {
        let path = dir.explorer_strip(iteration);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|source| RunError::Output {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        write(&path, &crate::video::png_bytes(strip)?)?;
    }
    Ok(())
}

/// One row of metrics.csv: the scalar columns of a record.
#[derive(serde::Serialize)]
struct CsvRow {
    iteration: usize,
    env_steps: u64,
    #[serde(serialize_with = "three_decimals")]
    wall_s: f64,
    one_demo: f64,
    one_demo_normalised: f64,
    no_encoder: f64,
    no_encoder_normalised: f64,
    hindsight: f64,
    hindsight_normalised: f64,
    imitation_loss: f64,
    reward_mean: f64,
    reward_max: f64,
    alpha: f64,
    posterior_var: f64,
    mean_spread: f64,
    kl_mean: f64,
    kl_min: f64,
    kl_max: f64,
    loss_own_z: f64,
    loss_shuffled_z: f64,
    loss_no_encoder: f64,
    demo_nearest_kl: f64,
    buffer_nearest_kl: f64,
    demo_nearest_end: f64,
    buffer_nearest_end: f64,
    demos_covered: f64,
    demo_z_neighbour_end: f64,
    goal_own_reached: f64,
    goal_own_miss: f64,
    goal_box_reached: f64,
    goal_box_miss: f64,
    episode_length: f64,
    forward_distance: f64,
    buffer_max_distance: f64,
    velocity_spread: f64,
    #[serde(serialize_with = "three_decimals")]
    t_collect: f64,
    #[serde(serialize_with = "three_decimals")]
    t_imitate: f64,
    #[serde(serialize_with = "three_decimals")]
    t_relabel: f64,
    #[serde(serialize_with = "three_decimals")]
    t_explore: f64,
}

impl From<&EvalRecord> for CsvRow {
    fn from(r: &EvalRecord) -> Self {
        let (d, t) = (&r.diagnostics, &r.phase_times);
        Self {
            iteration: r.iteration,
            env_steps: r.env_steps,
            wall_s: r.wall_s,
            one_demo: r.one_demo,
            one_demo_normalised: r.one_demo_normalised,
            no_encoder: r.no_encoder,
            no_encoder_normalised: r.no_encoder_normalised,
            hindsight: r.hindsight,
            hindsight_normalised: r.hindsight_normalised,
            imitation_loss: r.imitation_loss,
            reward_mean: r.reward_mean,
            reward_max: r.reward_max,
            alpha: r.alpha,
            posterior_var: d.posterior_var,
            mean_spread: d.mean_spread,
            kl_mean: d.kl_mean,
            kl_min: d.kl_min,
            kl_max: d.kl_max,
            loss_own_z: d.loss_own_z,
            loss_shuffled_z: d.loss_shuffled_z,
            loss_no_encoder: d.loss_no_encoder,
            demo_nearest_kl: d.demo_nearest_kl,
            buffer_nearest_kl: d.buffer_nearest_kl,
            demo_nearest_end: d.demo_nearest_end,
            buffer_nearest_end: d.buffer_nearest_end,
            demos_covered: d.demos_covered,
            demo_z_neighbour_end: d.demo_z_neighbour_end,
            goal_own_reached: r.competence.own_reached,
            goal_own_miss: r.competence.own_miss,
            goal_box_reached: r.competence.box_reached,
            goal_box_miss: r.competence.box_miss,
            episode_length: r.locomotion.episode_length,
            forward_distance: r.locomotion.forward_distance,
            buffer_max_distance: r.locomotion.buffer_max_distance,
            velocity_spread: r.locomotion.velocity_spread,
            t_collect: t.collect,
            t_imitate: t.imitate,
            t_relabel: t.relabel,
            t_explore: t.explore,
        }
    }
}

/// Seconds (wall times) to the millisecond in CSV.
pub(crate) fn three_decimals<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{v:.3}"))
}

/// `rows` as CSV with a header from the row type's fields.
pub(crate) fn to_csv<R: serde::Serialize>(
    path: &Path,
    rows: impl IntoIterator<Item = R>,
) -> Result<String, RunError> {
    let err = |e: csv::Error| RunError::Output {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    };
    let mut w = csv::Writer::from_writer(vec![]);
    for r in rows {
        w.serialize(r).map_err(err)?;
    }
    let bytes = w.into_inner().map_err(|e| err(e.into_error().into()))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// metrics.csv: the scalar columns of each record.
pub fn metrics_csv(records: &[EvalRecord]) -> Result<String, RunError> {
    to_csv(Path::new("metrics.csv"), records.iter().map(CsvRow::from))
}

/// How an env's score reads in tables and plots: its metric (docs/evaluation.md).
pub fn score_label(env: &str) -> String {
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
            Series::line(
                "hindsight π(s, g)",
                xs.iter()
                    .copied()
                    .zip(records.iter().map(|r| r.hindsight))
                    .collect(),
            ),
        ],
        references: vec![
            ("expert".into(), refs.expert.mean),
            ("BC (1 demo)".into(), refs.bc.mean),
            ("random".into(), refs.random.mean),
        ],
        plane: false,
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
    let mut scores = crate::table::reference_scores(refs).to_vec();
    if let Some(last) = run.records().last() {
        scores.extend([
            ("no encoder", last.no_encoder),
            ("hindsight π(s, g)", last.hindsight),
            ("One-Demo", last.one_demo),
        ]);
    }
    s.push_str(&crate::table::score_table(refs, &scores));
    s
}
