//! # onedemo-train
//!
//! A One-Demo training run as a library: the configuration tree (paper
//! Table 1 defaults), Algorithm 1 with the real components, the evaluation
//! protocol with its baselines, run directories (resolved config, metrics,
//! plots, checkpoints, exact resume), multi-seed experiments and manifests
//! of them (shardable across machines). The
//! `onedemo` CLI is a thin shell over this crate.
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
//! Where to read next: [`run::Run`] (a run in memory), [`run_dir`] (the
//! files of a run directory), [`agents`] (what the protocol scores),
//! [`experiment`] (seeds, confidence intervals, the results table),
//! [`manifest`] (the paper's experiments as one manifest: plan, shards,
//! report), [`rl_baseline`] (Fig. 3's RL line: SAC on the true reward, scored
//! by the same protocol).

pub mod agents;
pub mod builtin;
pub mod competence;
pub mod config;
pub mod coverage;
pub mod diagnostics;
pub mod error;
pub mod experiment;
pub mod explorers;
pub mod gail;
pub mod imitate;
pub mod imitator;
pub mod lock;
pub mod manifest;
pub mod nan_json;
pub mod observation;
pub mod plot;
pub mod rl_baseline;
pub mod rl_run;
pub mod run;
pub mod run_dir;
pub mod run_training;
pub mod table;
pub mod training;
