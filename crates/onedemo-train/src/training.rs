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

    /// Refuses an invalid config, or a `dir` a fresh run must not write
    /// into (another run, or the user's files); [`train`] asks before it
    /// takes the directory's lock, so a refused start writes nothing.
    fn check_fresh(config: &Self::Config, dir: &RunDir) -> Result<(), RunError>;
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
///
/// When [`stop::requested`] (SIGINT or SIGTERM, where the binary installed
/// [`stop::install`]) the unit in progress is finished, a checkpoint and the
/// outputs are written, and [`RunError::Interrupted`] is returned: resuming
/// continues exactly as the uninterrupted run. A divergence comes back as
/// [`RunError::Diverged`], saying whether a checkpoint is kept.
pub fn train<T: Training>(
    dir: &RunDir,
    start: Start<T::Config>,
    on_progress: &mut dyn FnMut(&T, bool),
) -> Result<T, RunError> {
    // Asked to stop before it began (an experiment's later seeds): touch
    // nothing.
    if let Some(signal) = stop::requested() {
        return Err(RunError::NotStarted { signal });
    }
    if let Start::Fresh(config) = &start {
        T::check_fresh(config, dir)?;
    }
    // One process per directory, for the whole run (released on return).
    let existed = dir.root.exists();
    let lock = crate::lock::RunLock::acquire(&dir.root)?;
    let mut run = match start {
        Start::Fresh(config) => match T::create(*config, dir) {
            Ok(run) => run,
            Err(e) => {
                // A start that failed leaves no directory it made (it holds
                // the lock file and at most a partial start): the retry, or
                // another directory, finds things as they were.
                if !existed {
                    drop(lock);
                    let _ = std::fs::remove_dir_all(&dir.root);
                }
                return Err(e);
            }
        },
        Start::Resume { total } => {
            let run = T::resume(dir, total)?;
            // The outputs restart from the checkpoint's records.
            run.write_outputs(dir)?;
            run
        }
    };
    let mut saved = None;
    while !run.finished() {
        let evaluated = unit(&mut run, dir, &mut saved).map_err(|e| diverged(e, &saved))?;
        on_progress(&run, evaluated);
        if let Some(signal) = stop::requested() {
            let p = run.progress();
            if saved != Some(p.done) {
                run.save(&dir.checkpoint())?;
            }
            run.write_outputs(dir)?;
            return Err(RunError::Interrupted {
                signal,
                done: p.done,
                total: p.total,
                unit: p.unit,
            });
        }
    }
    if !run.has_records() {
        run.record_evaluation().map_err(|e| diverged(e, &saved))?;
        run.save(&dir.checkpoint())?;
    }
    run.write_outputs(dir)?;
    Ok(run)
}

/// One unit, its evaluation and checkpoint when due (`saved`: the units the
/// last checkpoint holds); whether it evaluated.
fn unit<T: Training>(run: &mut T, dir: &RunDir, saved: &mut Option<u64>) -> Result<bool, RunError> {
    run.step()?;
    let evaluated = run.evaluation_due();
    if evaluated {
        run.record_evaluation()?;
    }
    if run.checkpoint_due() {
        run.save(&dir.checkpoint())?;
        *saved = Some(run.progress().done);
    }
    if evaluated {
        run.write_outputs(dir)?;
    }
    Ok(evaluated)
}

/// A divergence, with whether a checkpoint is kept (this session's last,
/// or the one it resumed from).
fn diverged(e: RunError, saved: &Option<u64>) -> RunError {
    match e {
        RunError::NonFinite { .. } => RunError::Diverged {
            source: Box::new(e),
            kept: saved.map(|n| format!("{n} units")),
        },
        other => other,
    }
}

/// Stopping on SIGINT / SIGTERM: the binary installs the handlers
/// ([`install`]); [`train`] asks [`requested`] after every unit. The flag is
/// the process's, as signals are.
pub mod stop {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

    /// The signal asked for, 0 for none.
    static SIGNAL: std::sync::OnceLock<Arc<AtomicUsize>> = std::sync::OnceLock::new();

    fn signal() -> &'static Arc<AtomicUsize> {
        SIGNAL.get_or_init(|| Arc::new(AtomicUsize::new(0)))
    }

    /// The signal that asked the process to stop (`"SIGINT"`, `"SIGTERM"`),
    /// if one did.
    pub fn requested() -> Option<&'static str> {
        match signal().load(Ordering::SeqCst) {
            0 => None,
            n if n == signal_hook::consts::SIGINT as usize => Some("SIGINT"),
            _ => Some("SIGTERM"),
        }
    }

    /// Asks every [`super::train`] of the process to stop after its unit,
    /// as a signal would (for embedding: a GUI's stop button).
    pub fn request() {
        signal().store(signal_hook::consts::SIGTERM as usize, Ordering::SeqCst);
    }

    /// Forgets a request (an embedding program that stopped its runs and
    /// goes on to start others).
    pub fn clear() {
        signal().store(0, Ordering::SeqCst);
    }

    /// The exit status a process stopped by `signal` should return: the
    /// shell's 128 + the signal's number (130 for SIGINT, 143 for SIGTERM).
    pub fn exit_status(signal: &str) -> u8 {
        match signal {
            "SIGINT" => 128 + signal_hook::consts::SIGINT as u8,
            _ => 128 + signal_hook::consts::SIGTERM as u8,
        }
    }

    /// Installs the handlers: the first SIGINT or SIGTERM sets the flag;
    /// a second one ends the process at once (the default action), so a
    /// stuck process can still be stopped.
    pub fn install() -> std::io::Result<()> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let armed = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // Registered first, runs first: with the flag already set, the
            // default action (termination) follows.
            signal_hook::flag::register_conditional_default(sig, Arc::clone(&armed))?;
            signal_hook::flag::register(sig, Arc::clone(&armed))?;
            signal_hook::flag::register_usize(sig, Arc::clone(signal()), sig as usize)?;
        }
        Ok(())
    }
}
