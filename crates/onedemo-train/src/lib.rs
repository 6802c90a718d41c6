//! # onedemo-train
//!
//! A One-Demo training run as a library: the configuration tree (paper
//! Table 1 defaults), Algorithm 1 with the real components, the evaluation
//! protocol with its baselines, run directories (resolved config, metrics,
//! plots, checkpoints, exact resume), and the components a run composes
//! ([`explorers`], [`imitator`], [`gail`]). Multi-seed experiments, the
//! paper's manifest and the RL baseline line are the laboratory above it
//! (`onedemo-lab`); the `onedemo` CLI is a thin shell over both.
//!
//! ## A tour
//! ```no_run
//! use onedemo_train::config::TrainConfig;
//! use onedemo_train::run::Run;
//!
//! // The paper's defaults on point-multi-goal, shortened.
//! let config = TrainConfig::default().with_overrides(&["iterations=2".into()])?;
//! let mut run = Run::new(config)?; // loads the demo set, scores the baselines
//! while !run.finished() {
//!     run.iterate()?; // one outer iteration of Algorithm 1
//! }
//! let record = run.record_evaluation()?; // the protocol of docs/evaluation.md
//! println!("one-demo {:.3} (normalised {:.2})", record.one_demo, record.one_demo_normalised);
//! run.save(std::path::Path::new("checkpoint"))?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Where to read next: [`run::Run`] (a run in memory), [`explorers`] (ρ as
//! a component: one file per explorer, and how to add one), [`run_dir`] (the
//! files of a run directory), [`agents`] (what the protocol scores),
//! [`training`] (the one driver of One-Demo runs and SAC on the true reward).

pub mod agents;
pub mod baselines;
pub mod builtin;
pub mod competence;
pub mod config;
pub mod coverage;
pub mod diagnostics;
pub mod error;
pub mod explorers;
pub mod gail;
pub mod imitate;
pub mod imitator;
pub mod learner;
pub mod lock;
pub mod locomotion;
pub mod nan_json;
pub mod observation;
pub mod plot;
pub mod rl_run;
pub mod run;
pub mod run_dir;
pub mod run_training;
pub mod skills;
pub mod table;
pub mod training;
pub mod video;
