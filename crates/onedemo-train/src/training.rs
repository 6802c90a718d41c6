//! One training layer: [`Training`] is what a resumable training process
//! does — one unit of work, an evaluation, a checkpoint, its output files —
//! and [`train`] is the one driver that owns the outer loop, the
//! evaluation/checkpoint schedule, the outputs and resume (as SB3's
//! `OffPolicyAlgorithm.learn` is one collect/train loop for every agent).
//!
//! Implemented by One-Demo's [`crate::run::Run`] (a unit is an outer
//! iteration of Algorithm 1) and by SAC on the true reward,
//! [`crate::rl_run::RlRun`] (a unit is one episode and its updates).
//!
//! ```no_run
//! use onedemo_train::rl_run::{RlConfig, RlRun};
//! use onedemo_train::run_dir::RunDir;
//! use onedemo_train::training::{Start, Training, train};
//!
//! let config = RlConfig { env: "pendulum".into(), steps: 2_000, ..RlConfig::default() };
//! let dir = RunDir::new("runs/pendulum-sac");
//! let run: RlRun = train(&dir, Start::Fresh(Box::new(config)), &mut |run: &RlRun, _| {
//!     println!("{} / {} {}", run.progress().done, run.progress().total, run.progress().unit);
//! })?;
//! println!("{:?}", run.evaluation_line());
//! # Ok::<(), onedemo_train::error::RunError>(())
//! ```

use crate::error::RunError;
use crate::run_dir::RunDir;
use std::path::Path;

/// How far a training process is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Units done (iterations or env steps).
    pub done: u64,
    /// Units configured.
    pub total: u64,
    /// What a unit is, for progress bars ("iterations", "steps").
    pub unit: &'static str,
    /// Environment steps collected so far.
    pub env_steps: u64,
}

/// How [`train`] starts.
#[derive(Debug, Clone)]
pub enum Start<C> {
    /// A new run into an empty (or absent) directory.
    Fresh(Box<C>),
    /// Continue the run in the directory from its checkpoint; optionally
    /// with a new total (of the process's units).
    Resume {
        /// A new total, or the configured one.
        total: Option<u64>,
    },
}

/// A resumable training process driven by [`train`].
pub trait Training: Sized {
    /// What a fresh run is made from.
    type Config;

    /// A fresh run into `dir` (which must not hold one); writes the config file.
    fn create(config: Self::Config, dir: &RunDir) -> Result<Self, RunError>;
    /// The run saved in `dir`'s checkpoint, with a new total if given
    /// (rewriting the config file); it continues exactly as the saved one.
    fn resume(dir: &RunDir, total: Option<u64>) -> Result<Self, RunError>;

    /// How far it is.
    fn progress(&self) -> Progress;
    /// Whether the configured total is done.
    fn finished(&self) -> bool;
    /// One unit of work.
    fn step(&mut self) -> Result<(), RunError>;
    /// Whether an evaluation is due after the unit just done.
    fn evaluation_due(&self) -> bool;
    /// Evaluates now and records a point of the learning curve.
    fn record_evaluation(&mut self) -> Result<(), RunError>;
    /// Whether any evaluation has been recorded.
    fn has_records(&self) -> bool;
    /// Whether a checkpoint is due after the unit just done.
    fn checkpoint_due(&self) -> bool;
    /// Writes everything needed to resume exactly into `dir` (atomically:
    /// the previous checkpoint stays until the new one is complete).
    fn save(&self, dir: &Path) -> Result<(), RunError>;
    /// Rewrites the run directory's outputs (metrics, plots, summaries) from
    /// the records.
    fn write_outputs(&self, dir: &RunDir) -> Result<(), RunError>;
    /// One line on the latest evaluation, for progress output.
    fn evaluation_line(&self) -> Option<String>;
}

/// Trains (or resumes) `T` in `dir` to its configured end, holding the
/// directory's lock ([`crate::lock::RunLock`]): after each unit,
/// evaluate when due, checkpoint when due, then write the outputs — so the
/// metrics never get ahead of a resumable state. `on_progress` sees the run
/// after every unit, and whether it was just evaluated.
pub fn train<T: Training>(
    dir: &RunDir,
    start: Start<T::Config>,
    on_progress: &mut dyn FnMut(&T, bool),
) -> Result<T, RunError> {
    // One process per directory, for the whole run (released on return).
    let _lock = crate::lock::RunLock::acquire(&dir.root)?;
    let mut run = match start {
        Start::Fresh(config) => T::create(*config, dir)?,
        Start::Resume { total } => {
            let run = T::resume(dir, total)?;
            // The outputs restart from the checkpoint's records.
            run.write_outputs(dir)?;
            run
        }
    };
    while !run.finished() {
        run.step()?;
        let evaluated = run.evaluation_due();
        if evaluated {
            run.record_evaluation()?;
        }
        if run.checkpoint_due() {
            run.save(&dir.checkpoint())?;
        }
        if evaluated {
            run.write_outputs(dir)?;
        }
        on_progress(&run, evaluated);
    }
    if !run.has_records() {
        run.record_evaluation()?;
        run.save(&dir.checkpoint())?;
    }
    run.write_outputs(dir)?;
    Ok(run)
}
