//! The one error type of a run's layer: why a One-Demo run, an RL baseline
//! run, an experiment or a report could not be built, stepped, evaluated,
//! saved or restored. Each component's own error (GAIL's, the observation
//! view's, a checkpoint's) converts into it with `?`.

use onedemo_core::algorithm::LoopError;
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::demo::DemoError;
use onedemo_core::evaluation::EvalError;

/// Why a run could not be built, stepped, evaluated or restored.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The config is invalid.
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    /// The env id is unknown or its backend is not built.
    #[error(transparent)]
    Env(#[from] onedemo_envs::MakeError),
    /// The demo set is missing or malformed.
    #[error(transparent)]
    Demos(#[from] DemoError),
    /// The demo set has no demonstration.
    #[error("no demonstrations in {0}")]
    NoDemos(String),
    /// An iteration of Algorithm 1 failed.
    #[error("iteration {iteration}: {source}")]
    Loop {
        /// The failing iteration.
        iteration: usize,
        /// The error.
        source: LoopError,
    },
    /// Evaluation failed.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A diagnostic computation failed.
    #[error("diagnostics: {0}")]
    Diagnostics(String),
    /// The agents' observation view could not be set up (`observation`).
    #[error(transparent)]
    Observation(#[from] crate::observation::ObservationError),
    /// The imitation engine could not be set up (`imitation.engine`).
    #[error("imitation engine: {0}")]
    Imitation(String),
    /// A checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// SAC training on the true reward failed (the env rejected an action,
    /// the buffer a trajectory).
    #[error(transparent)]
    Rl(#[from] onedemo_sac::TrainError),
    /// A number became NaN or infinite: the run stops before it reaches a
    /// metrics file or a checkpoint (the driver says whether a checkpoint
    /// was kept: [`RunError::Diverged`]).
    #[error("iteration {iteration}: {quantity} = {value}: training diverged")]
    NonFinite {
        /// The iteration (or env step, for SAC on the true reward) it appeared at.
        iteration: usize,
        /// What it is.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// A run stopped on an error after its directory was set up
    /// ([`crate::training::train`]): whether a checkpoint to resume from
    /// is kept.
    #[error("{source}; {}", match kept {
        Some(done) => format!("the last checkpoint (after {done}) is kept"),
        None => "no checkpoint had been written yet".to_string(),
    })]
    Diverged {
        /// The divergence.
        source: Box<RunError>,
        /// The units the kept checkpoint holds (`None`: there is none).
        kept: Option<String>,
    },
    /// SIGINT or SIGTERM asked the run to stop: it finished its unit and
    /// wrote a checkpoint ([`crate::training::train`]).
    #[error("{signal} received: stopped after {done} of {total} {unit}; the checkpoint is written")]
    Interrupted {
        /// `SIGINT` or `SIGTERM`.
        signal: &'static str,
        /// Units done (and saved).
        done: u64,
        /// Units configured.
        total: u64,
        /// What a unit is.
        unit: &'static str,
    },
    /// SIGINT or SIGTERM came before the run started: nothing was written.
    #[error("{signal} received before the run started: nothing was written")]
    NotStarted {
        /// `SIGINT` or `SIGTERM`.
        signal: &'static str,
    },
    /// The directory holds another command's output.
    #[error("{}: {what}", dir.display())]
    WrongKind {
        /// The directory.
        dir: std::path::PathBuf,
        /// What it holds and what to do.
        what: String,
    },
    /// The evaluation demo set differs from the one the run started with.
    #[error("demo set {dir}: {what}")]
    DemoSetChanged {
        /// The demo set (a directory, or a built-in set).
        dir: String,
        /// What differs.
        what: String,
    },
    /// Another process holds the run directory.
    #[error("run directory {} is in use by process {holder} (one train/rl/experiment per directory)", dir.display())]
    Locked {
        /// The directory.
        dir: std::path::PathBuf,
        /// The holder's pid, as it recorded it.
        holder: String,
    },
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A picture of the run (`eval.video`) could not be made.
    #[error(transparent)]
    Video(#[from] crate::video::VideoError),
    /// A directory of runs could not be listed (`onedemo report`).
    #[error("reading {}: {source}", path.display())]
    Input {
        /// The directory.
        path: std::path::PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// An output file (metrics, plots, summaries) could not be written.
    #[error("writing {}: {source}", path.display())]
    Output {
        /// The file.
        path: std::path::PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The lockstep shadow could not be attached (issue 24's diagnostic).
    #[error(transparent)]
    Shadow(#[from] onedemo_sac::ShadowError),
    /// The explorer could not be set up or restored (`crate::explorers`).
    #[error(transparent)]
    Explorer(#[from] crate::explorers::ExplorerError),
    /// GAIL's learner could not be restored.
    #[error(transparent)]
    Gail(#[from] crate::gail::GailError),
    /// A checkpoint belongs to another configuration.
    #[error("checkpoint {path}: {what}")]
    Mismatch {
        /// The checkpoint.
        path: String,
        /// What differs.
        what: String,
    },
}
